//! A small SVG plotting helper on `plotters`, shared by the figure binaries.
//!
//! A figure is a grid of [`Chart`] panels, each with any number of [`Series`] (lines and/or markers),
//! optional logarithmic axes and a legend. [`line_chart`] draws one panel, [`panels`] a grid.
//!
//! Fonts: plotters is built with `default-features = false` and the features `svg_backend`,
//! `line_series`, `point_series` only. Without the `ttf` or `ab_glyph` features plotters uses its
//! "naive" font module, which estimates text extents and lets the SVG backend emit `<text>` elements;
//! the viewer renders them with its own sans-serif font. So titles, labels and legends work without
//! any system font library (checked: the SVGs written by `verify_potential` contain their labels).
//!
//! Logarithmic axes are drawn by plotting `log10` of the data on a linear axis and labelling the
//! ticks with `10^k` values; non-positive values are dropped from log-scaled series.
//!
//! Sub-pixel precision: plotters' backends work in integer pixels (`BackendCoord = (i32, i32)`), so
//! the SVG backend writes every coordinate rounded to a whole pixel and thin curves look jagged.
//! [`render_svg`] therefore lets plotters draw on a canvas [`SUBPIXEL`] times the displayed size and
//! nests that document in an outer `<svg>` of the displayed size whose `viewBox` maps it back: the
//! integers plotters writes are hundredths of a displayed pixel. Every size given to plotters in
//! pixels (fonts, margins, stroke widths, markers, ticks) is scaled with [`px`], so the charts look
//! as they would at the displayed size.

use std::path::Path;

use anyhow::{anyhow, Context, Result};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Internal drawing units per displayed pixel (see the module docs): 100 gives coordinates to
/// 0.01 px.
pub const SUBPIXEL: u32 = 100;

/// `v` displayed pixels in internal drawing units ([`SUBPIXEL`]).
pub const fn px(v: u32) -> u32 {
    v * SUBPIXEL
}

/// Render an SVG document of `size` displayed pixels: `draw` gets plotters' root drawing area of
/// `SUBPIXEL * size` internal units, and the result is that document nested in an outer `<svg>`
/// whose `viewBox` maps it back to `size` (see the module docs).
pub fn render_svg(
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> Result<()>,
) -> Result<String> {
    let inner_size = (px(size.0), px(size.1));
    let mut inner = String::new();
    {
        let root = SVGBackend::with_string(&mut inner, inner_size).into_drawing_area();
        draw(&root)?;
        root.present().map_err(|e| anyhow!("{e:?}"))?;
    }
    if !inner.starts_with("<svg") {
        return Err(anyhow!(
            "plotters' SVG does not start with an <svg> element"
        ));
    }
    // plotters writes no `stroke-width` on rectangles (legend borders, outlined boxes): they inherit
    // it, so the outer element sets one displayed pixel, the width they have without the scaling.
    Ok(format!(
        "<svg width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" stroke-width=\"{SUBPIXEL}\" xmlns=\"http://www.w3.org/2000/svg\">\n{inner}</svg>\n",
        size.0, size.1, inner_size.0, inner_size.1
    ))
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Style {
    /// RGB colour.
    pub color: (u8, u8, u8),
    /// Draw a polyline through the points.
    pub line: bool,
    /// Draw a circle marker at each point.
    pub markers: bool,
    /// Line width in pixels.
    pub width: u32,
}

impl Style {
    /// A solid line in colour number `i` of [`PALETTE`].
    pub fn line(i: usize) -> Self {
        Self {
            color: PALETTE[i % PALETTE.len()],
            line: true,
            markers: false,
            width: 2,
        }
    }

    /// Markers only, colour `i`.
    pub fn markers(i: usize) -> Self {
        Self {
            line: false,
            markers: true,
            ..Self::line(i)
        }
    }

    /// Line and markers, colour `i`.
    pub fn line_markers(i: usize) -> Self {
        Self {
            markers: true,
            ..Self::line(i)
        }
    }
}

/// A colour-blind-friendly palette (Okabe-Ito).
pub const PALETTE: [(u8, u8, u8); 8] = [
    (0, 114, 178),
    (213, 94, 0),
    (0, 158, 115),
    (204, 121, 167),
    (230, 159, 0),
    (86, 180, 233),
    (0, 0, 0),
    (240, 228, 66),
];

/// One data series of a panel.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend entry (empty: no legend entry).
    pub name: String,
    /// `(x, y)` points in drawing order.
    pub points: Vec<(f64, f64)>,
    pub style: Style,
}

impl Series {
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Self {
        Self {
            name: name.into(),
            points,
            style,
        }
    }
}

/// One panel.
#[derive(Debug, Clone, Default)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    /// Axis ranges in data units; `None`: from the data with a 5 % margin (a decade fraction on log axes).
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    pub series: Vec<Series>,
    /// Equal scaling of both axes (for shapes): the ranges are widened about their centres so that
    /// a data unit has the same length in x and y. Ignored on log axes.
    pub equal_aspect: bool,
}

fn transform(v: f64, log: bool) -> Option<f64> {
    if log {
        (v > 0.0 && v.is_finite()).then(|| v.log10())
    } else {
        v.is_finite().then_some(v)
    }
}

fn range(chart: &Chart, axis: usize) -> Result<(f64, f64)> {
    let (log, fixed) = if axis == 0 {
        (chart.log_x, chart.x_range)
    } else {
        (chart.log_y, chart.y_range)
    };
    if let Some((a, b)) = fixed {
        let (a, b) = (transform(a, log), transform(b, log));
        return a
            .zip(b)
            .ok_or_else(|| anyhow!("invalid fixed range for a log axis"));
    }
    let values: Vec<f64> = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter_map(|p| transform(if axis == 0 { p.0 } else { p.1 }, log))
        .collect();
    let lo = values.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = values.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() || !hi.is_finite() {
        return Err(anyhow!("panel `{}` has no drawable points", chart.title));
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1.0)
    };
    Ok((lo - pad, hi + pad))
}

fn tick_label(v: f64, log: bool) -> String {
    if log {
        format!("1e{}", v.round() as i64)
    } else if v != 0.0 && (v.abs() < 1e-2 || v.abs() >= 1e4) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    chart: &Chart,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (mut x0, mut x1) = range(chart, 0)?;
    let (mut y0, mut y1) = range(chart, 1)?;
    if chart.equal_aspect && !chart.log_x && !chart.log_y {
        // Plot area: the panel less the margins and label areas of the builder below.
        let (w, h) = area.dim_in_pixel();
        let k = SUBPIXEL as f64;
        let (w, h) = (
            (w as f64 / k - 24.0 - 64.0).max(1.0),
            (h as f64 / k - 24.0 - 40.0 - 24.0).max(1.0),
        );
        let scale = ((x1 - x0) / w).max((y1 - y0) / h);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        (x0, x1) = (cx - 0.5 * scale * w, cx + 0.5 * scale * w);
        (y0, y1) = (cy - 0.5 * scale * h, cy + 0.5 * scale * h);
    }
    // The margin, then the caption as `ChartBuilder::caption` draws it but with its padding (5 px)
    // in displayed pixels: plotters' own is a fixed 5 units, which the sub-pixel scaling would shrink.
    let m = px(12);
    let area = area.margin(m, m, m, m);
    let area = &area;
    let title_style = ("sans-serif", px(18)).into_text_style(area);
    let (_, title_h) = area
        .estimate_text_size(&chart.title, &title_style)
        .map_err(|e| anyhow!("{e:?}"))?;
    let pad = (title_h / 2).min(px(5));
    let (w, _) = area.dim_in_pixel();
    area.draw_text(
        &chart.title,
        &title_style.pos(Pos::new(HPos::Center, VPos::Top)),
        ((w / 2) as i32, pad as i32),
    )
    .map_err(|e| anyhow!("{e:?}"))?;
    let (_, area) = area.split_vertically(2 * pad + title_h);
    let mut ctx = ChartBuilder::on(&area)
        .x_label_area_size(px(40))
        .y_label_area_size(px(64))
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| anyhow!("{e:?}"))?;
    let (lx, ly) = (chart.log_x, chart.log_y);
    let fx = move |v: &f64| tick_label(*v, lx);
    let fy = move |v: &f64| tick_label(*v, ly);
    let nx = if lx {
        ((x1 - x0).ceil() as usize + 1).max(2)
    } else {
        8
    };
    let ny = if ly {
        ((y1 - y0).ceil() as usize + 1).max(2)
    } else {
        8
    };
    ctx.configure_mesh()
        .x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .x_labels(nx)
        .y_labels(ny)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style(("sans-serif", px(12)))
        .axis_desc_style(("sans-serif", px(12)))
        .set_all_tick_mark_size(px(5))
        .axis_style(BLACK.stroke_width(px(1)))
        .bold_line_style(BLACK.mix(0.2).stroke_width(px(1)))
        .light_line_style(RGBColor(235, 235, 235).stroke_width(px(1)))
        .draw()
        .map_err(|e| anyhow!("{e:?}"))?;
    let mut legend = Vec::new();
    for s in &chart.series {
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .filter_map(|&(x, y)| Some((transform(x, lx)?, transform(y, ly)?)))
            .collect();
        let color = RGBColor(s.style.color.0, s.style.color.1, s.style.color.2);
        let stroke = color.stroke_width(px(s.style.width));
        let mut legend_drawn = false;
        if s.style.line {
            let ann = ctx
                .draw_series(LineSeries::new(pts.clone(), stroke))
                .map_err(|e| anyhow!("{e:?}"))?;
            if !s.name.is_empty() {
                ann.label(s.name.as_str()).legend(move |(x, y)| {
                    PathElement::new(
                        vec![(x, y), (x + px(20) as i32, y)],
                        color.stroke_width(px(2)),
                    )
                });
                legend_drawn = true;
            }
        }
        if s.style.markers {
            let ann = ctx
                .draw_series(pts.iter().map(|&p| Circle::new(p, px(3), color.filled())))
                .map_err(|e| anyhow!("{e:?}"))?;
            if !s.name.is_empty() && !legend_drawn {
                ann.label(s.name.as_str()).legend(move |(x, y)| {
                    Circle::new((x + px(10) as i32, y), px(3), color.filled())
                });
                legend_drawn = true;
            }
        }
        if legend_drawn {
            legend.push(s.name.as_str());
        }
    }
    if !legend.is_empty() {
        // In the upper right corner, 5 px from it: plotters' `UpperRight` keeps a fixed 5 units,
        // so the box is placed here with plotters' own estimate of its size.
        let font = ("sans-serif", px(13)).into_font();
        let (margin, sample) = (px(10) as i32, px(30) as i32);
        let mut text = MultiLineText::<_, &str>::new((0, 0), font.clone());
        for l in &legend {
            text.push_line(*l);
        }
        let (tw, _) = text.estimate_dimension().map_err(|e| anyhow!("{e:?}"))?;
        let (aw, _) = ctx.plotting_area().dim_in_pixel();
        let corner = (
            aw as i32 - (tw + sample + 2 * margin) - px(5) as i32,
            px(5) as i32,
        );
        ctx.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180).stroke_width(px(1)))
            .label_font(font)
            .margin(px(10))
            .legend_area_size(px(30))
            .position(SeriesLabelPosition::Coordinate(corner.0, corner.1))
            .draw()
            .map_err(|e| anyhow!("{e:?}"))?;
    }
    Ok(())
}

/// Draw one panel into the SVG file `path` (`size` in pixels).
pub fn line_chart(path: &Path, chart: &Chart, size: (u32, u32)) -> Result<()> {
    panels(path, std::slice::from_ref(chart), 1, size)
}

/// Draw `charts` as a grid with `columns` columns into the SVG file `path`; `panel_size` is the size
/// of one panel in pixels. The SVG is rendered in memory and written atomically
/// ([`crate::output::write_atomic`]), so a failed plot never leaves a truncated file.
pub fn panels(path: &Path, charts: &[Chart], columns: usize, panel_size: (u32, u32)) -> Result<()> {
    if charts.is_empty() || columns == 0 {
        return Err(anyhow!("no panels to draw"));
    }
    let rows = charts.len().div_ceil(columns);
    let size = (panel_size.0 * columns as u32, panel_size.1 * rows as u32);
    let svg = render_svg(size, |root| {
        root.fill(&WHITE).map_err(|e| anyhow!("{e:?}"))?;
        let areas = root.split_evenly((rows, columns));
        for (chart, area) in charts.iter().zip(areas.iter()) {
            draw(area, chart).with_context(|| format!("panel `{}`", chart.title))?;
        }
        Ok(())
    })?;
    crate::output::write_atomic(path, svg.as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}

/// Write a CSV file atomically: `#` comment lines, a header and numeric rows (figure data next to
/// its plot; 10 significant digits, whole numbers as integers).
pub fn write_csv(
    path: &Path,
    comments: &[&str],
    columns: &[&str],
    rows: &[Vec<f64>],
) -> Result<()> {
    use std::fmt::Write as _;
    let mut s = String::new();
    for c in comments {
        writeln!(s, "# {c}")?;
    }
    writeln!(s, "{}", columns.join(","))?;
    for r in rows {
        let line: Vec<String> = r
            .iter()
            .map(|&v| crate::output::whole(v).map_or_else(|| format!("{v:.9e}"), |n| n.to_string()))
            .collect();
        writeln!(s, "{}", line.join(","))?;
    }
    crate::output::write_atomic(path, s.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn charts_are_drawn_at_sub_pixel_resolution_under_a_viewbox() {
        let chart = Chart {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![Series::new(
                "sine",
                (0..=100)
                    .map(|i| (i as f64 / 100.0, (6.0 * i as f64 / 100.0).sin()))
                    .collect(),
                Style::line(0),
            )],
            ..Chart::default()
        };
        let dir = std::env::temp_dir().join(format!("plot_subpixel_{}", std::process::id()));
        let path = dir.join("chart.svg");
        line_chart(&path, &chart, (300, 200)).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_dir_all(&dir).ok();
        // displayed size 300 x 200, drawn on a grid SUBPIXEL times finer
        assert!(svg.starts_with(&format!(
            "<svg width=\"300\" height=\"200\" viewBox=\"0 0 {} {}\"",
            300 * SUBPIXEL,
            200 * SUBPIXEL
        )));
        assert_eq!(svg.matches("<svg").count(), 2);
        assert_eq!(svg.matches("</svg>").count(), 2);
        // the 2 px line keeps its displayed width, and its points are not on whole pixels
        assert!(svg.contains(&format!("stroke-width=\"{}\"", 2 * SUBPIXEL)));
        let line = svg
            .lines()
            .find(|l| l.contains("<polyline") && l.contains("#0072B2"))
            .expect("the series' polyline");
        let points = line.split("points=\"").nth(1).unwrap();
        let off_grid = points
            .split_whitespace()
            .flat_map(|p| p.split(','))
            .filter_map(|v| v.parse::<i64>().ok())
            .filter(|v| v % SUBPIXEL as i64 != 0)
            .count();
        assert!(off_grid > 100, "{off_grid} sub-pixel coordinates");
    }
}
