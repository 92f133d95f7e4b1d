//! The short form of [`crate::plot`] used by the paper-figure modules: series coloured by their
//! position in the panel, lines or markers, panels side by side in one row. Drawing, fonts, log axes
//! and the atomic write are [`crate::plot`]'s.

use crate::plot;
use std::path::Path;

/// One curve or point set of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points (x, y) in plot units.
    pub points: Vec<(f64, f64)>,
    /// Draw markers instead of a line.
    pub markers: bool,
}

impl Series {
    /// A line.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            points,
            markers: false,
        }
    }
    /// Markers only.
    pub fn markers(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            points,
            markers: true,
        }
    }
}

/// A chart panel.
#[derive(Debug, Clone, Default)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// Equal axis scaling (for shapes).
    pub equal_aspect: bool,
}

impl From<&Chart> for plot::Chart {
    fn from(c: &Chart) -> Self {
        plot::Chart {
            title: c.title.clone(),
            x_label: c.x_label.clone(),
            y_label: c.y_label.clone(),
            equal_aspect: c.equal_aspect,
            series: c
                .series
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    let style = if s.markers {
                        plot::Style::markers(i)
                    } else {
                        plot::Style::line(i)
                    };
                    plot::Series::new(s.label.clone(), s.points.clone(), style)
                })
                .collect(),
            ..plot::Chart::default()
        }
    }
}

/// Draw `charts` side by side (one row) into an SVG file of `width x height` pixels per panel.
pub fn write_svg(path: &Path, charts: &[Chart], width: u32, height: u32) -> anyhow::Result<()> {
    let charts: Vec<plot::Chart> = charts.iter().map(plot::Chart::from).collect();
    plot::panels(path, &charts, charts.len().max(1), (width, height))
}
