//! Access to the committed reference data in `verification/data/`.
//!
//! Every Rust test finds reference data through [`data_path`] and reads it with [`read_table`], never
//! through scattered relative paths. Data files are CSV with `#` comment lines at the top (the header
//! names the generator, package versions and parameters); the first non-comment line holds the column
//! names.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Absolute path of a file below `verification/data/`.
pub fn data_path(relative: impl AsRef<Path>) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join(relative)
}

/// A numeric table read from a reference CSV file: the `#` comment lines and the named columns.
#[derive(Debug, Clone)]
pub struct Table {
    /// The comment lines (without the leading `#`), in file order.
    pub comments: Vec<String>,
    /// Column name -> values, in row order.
    pub columns: BTreeMap<String, Vec<f64>>,
}

impl Table {
    /// The column `name`; panics with the file's columns listed if it is missing (test helper).
    pub fn col(&self, name: &str) -> &[f64] {
        self.columns.get(name).unwrap_or_else(|| {
            panic!(
                "column `{name}` not found; columns are {:?}",
                self.columns.keys().collect::<Vec<_>>()
            )
        })
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.columns.values().next().map_or(0, Vec::len)
    }

    /// True if the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Read a reference table below `verification/data/`. Panics with the path on any error (test helper).
pub fn read_table(relative: impl AsRef<Path>) -> Table {
    let path = data_path(relative);
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read reference data {}: {e}", path.display()));
    let mut comments = Vec::new();
    let mut body = String::new();
    for line in text.lines() {
        if let Some(c) = line.strip_prefix('#') {
            comments.push(c.trim().to_string());
        } else if !line.trim().is_empty() {
            body.push_str(line);
            body.push('\n');
        }
    }
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .from_reader(body.as_bytes());
    let headers: Vec<String> = reader
        .headers()
        .unwrap_or_else(|e| panic!("{}: bad header: {e}", path.display()))
        .iter()
        .map(str::to_string)
        .collect();
    let mut columns: BTreeMap<String, Vec<f64>> =
        headers.iter().map(|h| (h.clone(), Vec::new())).collect();
    for (row, record) in reader.records().enumerate() {
        let record = record.unwrap_or_else(|e| panic!("{}: row {row}: {e}", path.display()));
        for (h, field) in headers.iter().zip(record.iter()) {
            let v: f64 = field.parse().unwrap_or_else(|e| {
                panic!("{}: row {row}, column {h}: `{field}`: {e}", path.display())
            });
            columns.get_mut(h).expect("header").push(v);
        }
    }
    Table { comments, columns }
}
