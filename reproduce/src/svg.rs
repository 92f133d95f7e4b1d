//! Line charts as SVG with plotters' SVG backend (no system fonts needed: the SVG backend writes
//! text as `<text>` elements and the viewer renders it).

use plotters::prelude::*;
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

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

fn bounds(chart: &Chart) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for s in &chart.series {
        for &(x, y) in &s.points {
            if x.is_finite() && y.is_finite() {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    }
    if !x0.is_finite() {
        return (0.0, 1.0, 0.0, 1.0);
    }
    let px = 0.04 * (x1 - x0).max(1e-300);
    let py = 0.06 * (y1 - y0).max(1e-300);
    (x0 - px, x1 + px, y0 - py, y1 + py)
}

/// Draw `charts` side by side (one row) into an SVG file of `width x height` pixels per panel.
pub fn write_svg(path: &Path, charts: &[Chart], width: u32, height: u32) -> anyhow::Result<()> {
    let root = SVGBackend::new(path, (width * charts.len() as u32, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, charts.len()));
    for (chart, area) in charts.iter().zip(panels.iter()) {
        let (mut x0, mut x1, mut y0, mut y1) = bounds(chart);
        if chart.equal_aspect {
            let (w, h) = (width as f64 - 80.0, height as f64 - 90.0);
            let scale = ((x1 - x0) / w).max((y1 - y0) / h);
            let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
            x0 = cx - 0.5 * scale * w;
            x1 = cx + 0.5 * scale * w;
            y0 = cy - 0.5 * scale * h;
            y1 = cy + 0.5 * scale * h;
        }
        let mut ctx = ChartBuilder::on(area)
            .caption(&chart.title, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        ctx.configure_mesh()
            .x_desc(&chart.x_label)
            .y_desc(&chart.y_label)
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        for (i, s) in chart.series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect();
            if s.markers {
                ctx.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))?
                    .label(&s.label)
                    .legend(move |(x, y)| Circle::new((x + 10, y), 3, color.filled()));
            } else {
                ctx.draw_series(LineSeries::new(pts, color.stroke_width(2)))?
                    .label(&s.label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                    });
            }
        }
        if chart.series.iter().any(|s| !s.label.is_empty()) {
            ctx.configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperRight)
                .draw()?;
        }
    }
    root.present()?;
    Ok(())
}
