//! Writing figure folders: every file is written atomically (a temporary file in the same folder,
//! then a rename), so an interrupted run never leaves a file that looks complete.

use anyhow::Context;
use std::path::{Path, PathBuf};

/// The workspace's `figures/` folder.
pub fn figures_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("figures")
}

/// Write `bytes` to `path` atomically, creating the parent folder.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let dir = path.parent().context("path has no parent")?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        path.file_name().and_then(|s| s.to_str()).unwrap_or("out"),
        std::process::id()
    ));
    std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("renaming to {}", path.display()))?;
    Ok(())
}

/// A number as a CSV field: a whole number below 2^53 (a count, an index, an integral value) as
/// an integer (`702`, not `7.02e2`; `-0` as `0`), every other value in shortest round-trip exponent
/// form (`2.5e-10`, `NaN`, `inf`).
pub fn number(v: f64) -> String {
    whole(v).map_or_else(|| format!("{v:e}"), |n| n.to_string())
}

/// `v` as an integer if it is a whole number below 2^53 (where every integer is exact), the rule
/// by which the CSV writers print counts as integers.
pub fn whole(v: f64) -> Option<i64> {
    (v.fract() == 0.0 && v.abs() < 9_007_199_254_740_992.0).then_some(v as i64)
}

/// A CSV table as text: a header line then rows, numbers as [`number`] writes them.
pub fn csv_text(header: &[&str], rows: &[Vec<f64>]) -> String {
    let mut s = header.join(",");
    s.push('\n');
    for r in rows {
        let line: Vec<String> = r.iter().map(|&v| number(v)).collect();
        s.push_str(&line.join(","));
        s.push('\n');
    }
    s
}

/// Write an SVG atomically via a temporary file drawn by `draw`.
pub fn write_svg_atomic(
    path: &Path,
    draw: impl FnOnce(&Path) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let dir = path.parent().context("path has no parent")?;
    std::fs::create_dir_all(dir)?;
    let tmp = dir.join(format!(
        ".{}.tmp.svg",
        path.file_name().and_then(|s| s.to_str()).unwrap_or("plot")
    ));
    draw(&tmp)?;
    std::fs::rename(&tmp, path)?;
    Ok(())
}

/// Round to `digits` significant digits (for snapshots that must not flap on round-off).
pub fn sig(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let e = x.abs().log10().floor() as i32;
    let f = 10f64.powi(digits - 1 - e);
    (x * f).round() / f
}

/// Read a numeric CSV written by [`csv_text`] (one header line, then rows of numbers). Panics with
/// the path on any error (a helper for tests and figure commands that read committed figure data).
pub fn read_numeric_csv(path: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|x| {
                    x.parse()
                        .unwrap_or_else(|e| panic!("{}: `{x}`: {e}", path.display()))
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_write_counts_as_integers_and_the_rest_round_trip() {
        for (v, text) in [
            (702.0, "702"),
            (1.0, "1"),
            (0.0, "0"),
            (-0.0, "0"),
            (-16.0, "-16"),
            (2.5e-10, "2.5e-10"),
            (0.5, "5e-1"),
            (1e20, "1e20"),
            (f64::NAN, "NaN"),
        ] {
            assert_eq!(number(v), text, "{v:e}");
        }
        for v in [1.0 / 3.0, 1.826523016391054e-7, 9.285870789538265e-5, 1e300] {
            assert_eq!(number(v).parse::<f64>().unwrap(), v);
        }
        assert_eq!(
            csv_text(&["tip", "u_m"], &[vec![7.0, 5.17e-6]]),
            "tip,u_m\n7,5.17e-6\n"
        );
    }
}
