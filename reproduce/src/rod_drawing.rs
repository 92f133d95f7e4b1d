//! Deformed rods drawn as the paper draws them (Fig. 2): each segment a filled outline of its real
//! thickness, on a hatched substrate, at equal scales on both axes, with the peel front marked and
//! an enlargement of the thin pad below each frame.
//!
//! The outline of a segment follows from its nodes: the centreline point `x`, the section rotation
//! `theta` (thickness direction `a2 = (-sin theta, cos theta)`) and the thickness `h` give the edges
//! `x +- (h/2) a2`; the polygon runs along the upper edge and back along the lower one. Drawing is
//! plotters' (through [`crate::plot::render_svg`], so coordinates carry sub-pixel precision). Plotters
//! clamps each vertex to the plotting area instead of clipping, so the parts of a polygon outside an
//! enlargement are clipped here first ([`clip_polygon`]).

use crate::plot::{px, render_svg, SUBPIXEL};
use anyhow::{anyhow, Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// One node of a deformed rod segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Centreline point.
    pub x: [f64; 2],
    /// Rotation of the section \[rad\]: its thickness direction is (-sin theta, cos theta).
    pub theta: f64,
    /// Thickness (same unit as `x`).
    pub thickness: f64,
}

impl Section {
    /// The section's two edge points `x + (h/2) a2` (upper) and `x - (h/2) a2` (lower).
    pub fn edges(&self) -> ([f64; 2], [f64; 2]) {
        let a2 = [-self.theta.sin(), self.theta.cos()];
        let d = 0.5 * self.thickness;
        (
            [self.x[0] + d * a2[0], self.x[1] + d * a2[1]],
            [self.x[0] - d * a2[0], self.x[1] - d * a2[1]],
        )
    }

    /// Gap between the section's lowest point and the substrate at height `substrate` (as
    /// `cgcm::pulloff` measures it: `y - (h/2) |cos theta|`).
    pub fn gap(&self, substrate: f64) -> f64 {
        self.x[1] - 0.5 * self.thickness * self.theta.cos().abs() - substrate
    }
}

/// The filled outline of a segment: the upper edge from first to last node, then the lower edge
/// back.
pub fn outline(sections: &[Section]) -> Vec<(f64, f64)> {
    let (upper, lower): (Vec<_>, Vec<_>) = sections.iter().map(Section::edges).unzip();
    upper
        .iter()
        .chain(lower.iter().rev())
        .map(|p| (p[0], p[1]))
        .collect()
}

/// The outline of the whole rod: the upper edges of every segment in order, then the lower edges
/// back. Where two segments meet at an angle, it runs straight across the open wedge between their
/// end sections on one side (a bevel, the edge of their [`joint`]) and through the crossing of the
/// two edges on the other, so it bounds the segments' [`outline`]s and joints together.
pub fn body_outline(segments: &[Vec<Section>]) -> Vec<(f64, f64)> {
    let side = |upper: bool| {
        let mut line: Vec<(f64, f64)> = Vec::new();
        for seg in segments {
            let edge: Vec<(f64, f64)> = seg
                .iter()
                .map(|s| {
                    let e = s.edges();
                    let p = if upper { e.0 } else { e.1 };
                    (p[0], p[1])
                })
                .collect();
            let n = line.len();
            let crossing = (n >= 2 && edge.len() >= 2)
                .then(|| crossing(line[n - 2], line[n - 1], edge[0], edge[1]))
                .flatten();
            match crossing {
                Some(c) => {
                    line[n - 1] = c;
                    line.extend_from_slice(&edge[1..]);
                }
                None => line.extend_from_slice(&edge),
            }
        }
        line
    };
    let mut out = side(true);
    out.extend(side(false).into_iter().rev());
    out
}

/// The crossing point of the segments `a-b` and `c-d`, if they cross.
fn crossing(a: (f64, f64), b: (f64, f64), c: (f64, f64), d: (f64, f64)) -> Option<(f64, f64)> {
    let (r, s) = ((b.0 - a.0, b.1 - a.1), (d.0 - c.0, d.1 - c.1));
    let den = r.0 * s.1 - r.1 * s.0;
    if den == 0.0 {
        return None;
    }
    let (qx, qy) = (c.0 - a.0, c.1 - a.1);
    let t = (qx * s.1 - qy * s.0) / den;
    let u = (qx * r.1 - qy * r.0) / den;
    ((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u)).then_some((a.0 + t * r.0, a.1 + t * r.1))
}

/// The parts of the closed polygon `poly`'s edges inside the box `[x0, x1] x [y0, y1]`, as
/// polylines (Liang-Barsky per edge; consecutive pieces are joined).
pub fn clip_closed_path(poly: &[(f64, f64)], x: (f64, f64), y: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    for (i, a) in poly.iter().enumerate() {
        let b = poly[(i + 1) % poly.len()];
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let mut visible = true;
        for (p, q) in [
            (-dx, a.0 - x.0),
            (dx, x.1 - a.0),
            (-dy, a.1 - y.0),
            (dy, y.1 - a.1),
        ] {
            if p == 0.0 {
                visible &= q >= 0.0;
            } else if p < 0.0 {
                t0 = t0.max(q / p);
            } else {
                t1 = t1.min(q / p);
            }
        }
        if !visible || t0 > t1 {
            continue;
        }
        let (pa, pb) = (
            (a.0 + t0 * dx, a.1 + t0 * dy),
            (a.0 + t1 * dx, a.1 + t1 * dy),
        );
        match out.last_mut() {
            Some(line) if t0 == 0.0 && line.last() == Some(&pa) => line.push(pb),
            _ => out.push(vec![pa, pb]),
        }
    }
    out
}

/// The joint between two consecutive segments sharing a node: the quadrilateral between the end
/// section of `a` and the start section of `b`. Segments meeting at an angle in the reference
/// shape rotate their sections together, so their ends differ by that angle and their outlines
/// leave a wedge open on one side; the joint fills it. `None` if the segments do not meet.
pub fn joint(a: &[Section], b: &[Section]) -> Option<Vec<(f64, f64)>> {
    let (end, start) = (a.last()?, b.first()?);
    let d = (end.x[0] - start.x[0]).hypot(end.x[1] - start.x[1]);
    if d > 1e-9 * (end.thickness + start.thickness) {
        return None;
    }
    let ((ua, la), (ub, lb)) = (end.edges(), start.edges());
    Some(vec![
        (ua[0], ua[1]),
        (ub[0], ub[1]),
        (lb[0], lb[1]),
        (la[0], la[1]),
    ])
}

/// The peel front: the index of the first section (from the heel, `pad[0]`) whose gap to the
/// substrate is below `attached_gap`, i.e. the heel-most point still attached; `None` if the pad
/// has let go everywhere.
pub fn peel_front(pad: &[Section], substrate: f64, attached_gap: f64) -> Option<usize> {
    pad.iter().position(|s| s.gap(substrate) < attached_gap)
}

/// Clip a polygon to the box `[x0, x1] x [y0, y1]` (Sutherland-Hodgman; exact for any polygon whose
/// clipped part is connected, such as a rod segment crossing a window).
pub fn clip_polygon(poly: &[(f64, f64)], x: (f64, f64), y: (f64, f64)) -> Vec<(f64, f64)> {
    // Each boundary as (coordinate index, bound, keep the side below the bound).
    let planes = [
        (0, x.0, false),
        (0, x.1, true),
        (1, y.0, false),
        (1, y.1, true),
    ];
    let mut out = poly.to_vec();
    for (axis, bound, below) in planes {
        let inside = |p: &(f64, f64)| {
            let v = if axis == 0 { p.0 } else { p.1 };
            if below {
                v <= bound
            } else {
                v >= bound
            }
        };
        let cross = |a: &(f64, f64), b: &(f64, f64)| {
            let (va, vb) = if axis == 0 { (a.0, b.0) } else { (a.1, b.1) };
            let t = (bound - va) / (vb - va);
            (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
        };
        let input = std::mem::take(&mut out);
        for (i, b) in input.iter().enumerate() {
            let a = &input[(i + input.len() - 1) % input.len()];
            match (inside(a), inside(b)) {
                (true, true) => out.push(*b),
                (true, false) => out.push(cross(a, b)),
                (false, true) => {
                    out.push(cross(a, b));
                    out.push(*b);
                }
                (false, false) => {}
            }
        }
        if out.is_empty() {
            break;
        }
    }
    out
}

/// One frame of the figure (all lengths in the drawing's unit, e.g. nm).
#[derive(Debug, Clone)]
pub struct Frame {
    /// Frame title.
    pub title: String,
    /// The segments, each as its sections in order along it.
    pub segments: Vec<Vec<Section>>,
    /// Index into `segments` of the thin segment the enlargement shows (the pad).
    pub zoom_segment: usize,
    /// Peel front (a point on the substrate), if part of the pad is attached.
    pub peel_front: Option<[f64; 2]>,
}

/// Layout of a figure: frames in columns, each a whole-rod panel above an enlargement.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    /// Frames per row.
    pub columns: usize,
    /// Width of a frame [px].
    pub width: u32,
    /// Height of the whole-rod panel [px].
    pub main_height: u32,
    /// Height of the enlargement [px].
    pub zoom_height: u32,
    /// Axis label (both axes carry the same unit), e.g. "nm".
    pub unit: &'static str,
}

const ROD_FILL: RGBColor = RGBColor(120, 160, 205);
const ROD_EDGE: RGBColor = RGBColor(20, 40, 80);
const GROUND_FILL: RGBColor = RGBColor(225, 225, 225);
const GROUND_HATCH: RGBColor = RGBColor(120, 120, 120);
const FRONT: RGBColor = RGBColor(213, 94, 0);
const ZOOM_BOX: RGBColor = RGBColor(110, 110, 110);

// Panel geometry in displayed pixels.
const TITLE_H: u32 = 24;
const MARGIN: u32 = 10;
const X_LABEL_AREA: u32 = 36;
const Y_LABEL_AREA: u32 = 52;

/// The bounding box of points: ((xmin, xmax), (ymin, ymax)).
fn bbox<'a>(points: impl IntoIterator<Item = &'a (f64, f64)>) -> ((f64, f64), (f64, f64)) {
    let mut b = (
        (f64::INFINITY, f64::NEG_INFINITY),
        (f64::INFINITY, f64::NEG_INFINITY),
    );
    for p in points {
        b.0 = (b.0 .0.min(p.0), b.0 .1.max(p.0));
        b.1 = (b.1 .0.min(p.1), b.1 .1.max(p.1));
    }
    b
}

/// Widen `(x, y)` about their centres so that one unit has the same length on both axes in a
/// plotting area of `w x h` pixels; returns the ranges and the units per pixel.
fn equal_aspect(x: (f64, f64), y: (f64, f64), w: f64, h: f64) -> ((f64, f64), (f64, f64), f64) {
    let scale = ((x.1 - x.0) / w).max((y.1 - y.0) / h);
    let (cx, cy) = (0.5 * (x.0 + x.1), 0.5 * (y.0 + y.1));
    (
        (cx - 0.5 * scale * w, cx + 0.5 * scale * w),
        (cy - 0.5 * scale * h, cy + 0.5 * scale * h),
        scale,
    )
}

/// Plotting-area size [displayed px] of a panel of `w x h` px (title, margins, label areas off).
fn plot_area(w: u32, h: u32) -> (f64, f64) {
    (
        (w as f64 - 2.0 * MARGIN as f64 - Y_LABEL_AREA as f64).max(1.0),
        (h as f64 - TITLE_H as f64 - 2.0 * MARGIN as f64 - X_LABEL_AREA as f64).max(1.0),
    )
}

/// What one panel shows.
struct View<'a> {
    frame: &'a Frame,
    title: String,
    x: (f64, f64),
    y: (f64, f64),
    /// Units per displayed pixel.
    scale: f64,
    /// Outline the enlargement's window (whole-rod panel).
    zoom_box: Option<((f64, f64), (f64, f64))>,
    /// Label the peel front.
    label_front: bool,
}

fn err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("{e:?}")
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, v: &View, unit: &str) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (title_area, area) = area.split_vertically(px(TITLE_H));
    let (tw, th) = title_area.dim_in_pixel();
    title_area
        .draw_text(
            &v.title,
            &("sans-serif", px(15))
                .into_text_style(&title_area)
                .pos(Pos::new(HPos::Center, VPos::Center)),
            (tw as i32 / 2, th as i32 / 2),
        )
        .map_err(err)?;
    let mut ctx = ChartBuilder::on(&area)
        .margin(px(MARGIN))
        .x_label_area_size(px(X_LABEL_AREA))
        .y_label_area_size(px(Y_LABEL_AREA))
        .build_cartesian_2d(v.x.0..v.x.1, v.y.0..v.y.1)
        .map_err(err)?;
    let fmt = |t: &f64| format!("{t:.0}");
    ctx.configure_mesh()
        .disable_mesh()
        .x_desc(format!("x [{unit}]"))
        .y_desc(format!("y [{unit}]"))
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&fmt)
        .y_label_formatter(&fmt)
        .label_style(("sans-serif", px(11)))
        .axis_desc_style(("sans-serif", px(12)))
        .set_all_tick_mark_size(px(4))
        .axis_style(BLACK.stroke_width(px(1)))
        .draw()
        .map_err(err)?;
    // Units per internal drawing unit, and a length of `n` displayed pixels in data units.
    let d = |n: f64| n * v.scale;

    // The substrate: a filled, hatched band below y = 0 down to the panel's bottom.
    if v.y.0 < 0.0 {
        let depth = (-v.y.0).min(v.y.1 - v.y.0);
        let top = 0.0f64.min(v.y.1);
        ctx.draw_series(std::iter::once(Rectangle::new(
            [(v.x.0, -depth), (v.x.1, top)],
            GROUND_FILL.filled(),
        )))
        .map_err(err)?;
        let step = d(7.0);
        let hatch = GROUND_HATCH.stroke_width(px(1));
        let mut c = v.x.0;
        let mut lines = Vec::new();
        while c < v.x.1 + depth {
            // The line through (c, 0) going down-left at 45 deg: (c - t, -t), t in [0, depth].
            let (t0, t1) = ((c - v.x.1).max(0.0), (c - v.x.0).min(depth));
            if t0 < t1 && top >= 0.0 {
                lines.push(PathElement::new(vec![(c - t0, -t0), (c - t1, -t1)], hatch));
            }
            c += step;
        }
        ctx.draw_series(lines).map_err(err)?;
        if top >= 0.0 {
            ctx.draw_series(std::iter::once(PathElement::new(
                vec![(v.x.0, 0.0), (v.x.1, 0.0)],
                BLACK.stroke_width(px(1)),
            )))
            .map_err(err)?;
        }
    }

    // The rod: each segment's outline and each joint, filled and clipped to the window, then the
    // outline of the whole rod (not the sections where segments meet), clipped to the window too.
    // The whole outline is filled first, underneath, so that no anti-aliasing seam shows where
    // the pieces meet.
    let segs = &v.frame.segments;
    let body = body_outline(segs);
    let joints = segs.windows(2).filter_map(|p| joint(&p[0], &p[1]));
    let pieces = std::iter::once(body.clone()).chain(segs.iter().map(|s| outline(s)));
    for poly in pieces.chain(joints) {
        let poly = clip_polygon(&poly, v.x, v.y);
        if poly.len() >= 3 {
            ctx.draw_series(std::iter::once(Polygon::new(poly, ROD_FILL.filled())))
                .map_err(err)?;
        }
    }
    let edge = ROD_EDGE.stroke_width(SUBPIXEL * 3 / 4);
    ctx.draw_series(
        clip_closed_path(&body, v.x, v.y)
            .into_iter()
            .map(|line| PathElement::new(line, edge)),
    )
    .map_err(err)?;

    if let Some((bx, by)) = v.zoom_box {
        ctx.draw_series(std::iter::once(Rectangle::new(
            [(bx.0, by.0), (bx.1, by.1)],
            ZOOM_BOX.stroke_width(px(1)),
        )))
        .map_err(err)?;
    }

    // The peel front: a triangle standing on the substrate, pointing at the last attached point.
    if let Some(p) = v.frame.peel_front {
        let (w, h) = (d(5.0), d(9.0));
        if p[0] > v.x.0 && p[0] < v.x.1 {
            ctx.draw_series(std::iter::once(Polygon::new(
                vec![(p[0], p[1]), (p[0] - w, p[1] - h), (p[0] + w, p[1] - h)],
                FRONT.filled(),
            )))
            .map_err(err)?;
            if v.label_front {
                let style = ("sans-serif", px(11))
                    .into_font()
                    .color(&BLACK)
                    .pos(Pos::new(HPos::Left, VPos::Center));
                let label = "peel front";
                let at = (p[0] + 1.6 * w, p[1] - 0.55 * h);
                // on a light box, so that the hatching does not run through the text
                let (tw, th) = ctx
                    .plotting_area()
                    .estimate_text_size(label, &style)
                    .map_err(err)?;
                let (tw, th) = (
                    d(tw as f64) / SUBPIXEL as f64,
                    d(th as f64) / SUBPIXEL as f64,
                );
                ctx.draw_series(std::iter::once(Rectangle::new(
                    [
                        (at.0 - d(2.0), at.1 - 0.6 * th),
                        (at.0 + tw + d(2.0), at.1 + 0.6 * th),
                    ],
                    WHITE.mix(0.85).filled(),
                )))
                .map_err(err)?;
                ctx.draw_series(std::iter::once(Text::new(label, at, style)))
                    .map_err(err)?;
            }
        }
    }
    Ok(())
}

/// The enlargement's window around segment `zoom_segment` of `frame`, and the substrate below it
/// when the segment is near it, for a plotting area of `(w, h)` px.
fn zoom_window(frame: &Frame, w: f64, h: f64) -> ((f64, f64), (f64, f64), f64) {
    let pad = outline(&frame.segments[frame.zoom_segment]);
    let ((x0, x1), (y0, y1)) = bbox(&pad);
    let len = (x1 - x0).max(y1 - y0);
    let m = 0.06 * len;
    let (lo, hi) = (y0 - m, y1 + m);
    // Show the substrate, a band of 16 px at the bottom, when the pad is within 20 % of its length
    // of it; the window then grows upwards from there.
    if y0 < 0.2 * len {
        let (_, _, s) = equal_aspect((x0 - m, x1 + m), (lo.min(0.0), hi), w, h);
        let lo = lo.min(-16.0 * s);
        let (x, y, s) = equal_aspect((x0 - m, x1 + m), (lo, hi), w, h);
        return (x, (lo, lo + (y.1 - y.0)), s);
    }
    equal_aspect((x0 - m, x1 + m), (lo, hi), w, h)
}

/// The bounding box of every outline of `frames` and the substrate: the data the whole-rod panels
/// of [`write_frames`] show (pass the box of all frames to draw several files at one scale).
pub fn extent(frames: &[Frame]) -> ((f64, f64), (f64, f64)) {
    let all: Vec<(f64, f64)> = frames
        .iter()
        .flat_map(|f| f.segments.iter().flat_map(|s| outline(s)))
        .collect();
    let (x, y) = bbox(&all);
    (x, (y.0.min(0.0), y.1))
}

/// Draw `frames` into the SVG file `path`: per frame the whole rod, the box `extent` (from
/// [`extent`]) at one equal scale for every frame, with the enlargement's window outlined, above
/// the enlargement of its thin segment (equal scale too).
pub fn write_frames(
    path: &Path,
    frames: &[Frame],
    extent: ((f64, f64), (f64, f64)),
    layout: Layout,
) -> Result<()> {
    if frames.is_empty() || layout.columns == 0 {
        return Err(anyhow!("no frames to draw"));
    }
    let (mw, mh) = plot_area(layout.width, layout.main_height);
    let (zw, zh) = plot_area(layout.width, layout.zoom_height);
    let ((x0, x1), (y0, y1)) = extent;
    let m = 0.04 * (x1 - x0).max(y1 - y0);
    let (_, _, s) = equal_aspect((x0 - m, x1 + m), (y0.min(0.0) - m, y1 + m), mw, mh);
    let (mx, my, ms) = equal_aspect(
        (x0 - m, x1 + m),
        ((y0.min(0.0) - m).min(-14.0 * s), y1 + m),
        mw,
        mh,
    );
    let rows = frames.len().div_ceil(layout.columns);
    let frame_h = layout.main_height + layout.zoom_height;
    let size = (layout.width * layout.columns as u32, frame_h * rows as u32);
    let svg = render_svg(size, |root| {
        root.fill(&WHITE).map_err(err)?;
        let cells = root.split_evenly((rows, layout.columns));
        for (frame, cell) in frames.iter().zip(cells.iter()) {
            let (top, bottom) = cell.split_vertically(px(layout.main_height));
            let (zx, zy, zs) = zoom_window(frame, zw, zh);
            let main = View {
                frame,
                title: frame.title.clone(),
                x: mx,
                y: my,
                scale: ms,
                zoom_box: Some((zx, zy)),
                label_front: false,
            };
            draw_panel(&top, &main, layout.unit).with_context(|| frame.title.clone())?;
            let zoom = View {
                frame,
                title: format!("{}: pad enlarged {:.1}x", frame.title, ms / zs),
                x: zx,
                y: zy,
                scale: zs,
                zoom_box: None,
                label_front: true,
            };
            draw_panel(&bottom, &zoom, layout.unit).with_context(|| frame.title.clone())?;
        }
        Ok(())
    })?;
    crate::output::write_atomic(path, svg.as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight(n: usize, length: f64, h: f64, theta: f64, y: f64) -> Vec<Section> {
        (0..n)
            .map(|i| {
                let s = length * i as f64 / (n - 1) as f64;
                Section {
                    x: [s * theta.cos(), y + s * theta.sin()],
                    theta,
                    thickness: h,
                }
            })
            .collect()
    }

    fn close(a: (f64, f64), b: (f64, f64)) -> bool {
        (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12
    }

    #[test]
    fn a_straight_horizontal_rod_is_a_rectangle() {
        let o = outline(&straight(5, 200.0, 10.0, 0.0, 0.0));
        assert_eq!(o.len(), 10);
        // upper edge left to right, then lower edge right to left
        assert!(close(o[0], (0.0, 5.0)));
        assert!(close(o[4], (200.0, 5.0)));
        assert!(close(o[5], (200.0, -5.0)));
        assert!(close(o[9], (0.0, -5.0)));
        assert!(o[..5].iter().all(|p| (p.1 - 5.0).abs() < 1e-12));
        assert!(o[5..].iter().all(|p| (p.1 + 5.0).abs() < 1e-12));
    }

    #[test]
    fn an_inclined_rod_keeps_its_thickness_normal_to_the_centreline() {
        let theta = 30f64.to_radians();
        let o = outline(&straight(2, 100.0, 4.0, theta, 0.0));
        let (a2x, a2y) = (-theta.sin(), theta.cos());
        assert!(close(o[0], (2.0 * a2x, 2.0 * a2y)));
        assert!(close(o[3], (-2.0 * a2x, -2.0 * a2y)));
        // the corners of one end are h apart
        let d = ((o[0].0 - o[3].0).powi(2) + (o[0].1 - o[3].1).powi(2)).sqrt();
        assert!((d - 4.0).abs() < 1e-12);
    }

    #[test]
    fn a_joint_fills_the_wedge_between_two_segments() {
        let a = straight(2, 10.0, 2.0, 0.5, 0.0);
        let end = a[1].x;
        let b: Vec<Section> = (0..2)
            .map(|i| Section {
                x: [end[0] + 10.0 * i as f64, end[1]],
                theta: 0.0,
                thickness: 2.0,
            })
            .collect();
        let j = joint(&a, &b).unwrap();
        let (ua, la) = a[1].edges();
        assert!(close(j[0], (ua[0], ua[1])));
        assert!(close(j[1], (end[0], end[1] + 1.0)));
        assert!(close(j[2], (end[0], end[1] - 1.0)));
        assert!(close(j[3], (la[0], la[1])));
        assert!(joint(&b, &a).is_none());
    }

    #[test]
    fn the_body_outline_runs_along_every_segment_and_back() {
        let a = straight(3, 10.0, 2.0, 0.0, 0.0);
        let b: Vec<Section> = straight(2, 5.0, 2.0, 0.0, 0.0)
            .into_iter()
            .map(|mut s| {
                s.x[0] += 10.0;
                s
            })
            .collect();
        let o = body_outline(&[a.clone(), b]);
        assert_eq!(o.len(), 10);
        assert!(close(o[0], (0.0, 1.0)) && close(o[4], (15.0, 1.0)));
        assert!(close(o[5], (15.0, -1.0)) && close(o[9], (0.0, -1.0)));
        // A kink of 90 deg to the left: the upper (inner) edges cross at (9, 1), the lower (outer)
        // side is bevelled from (10, -1) to (11, 0).
        let up: Vec<Section> = (0..3)
            .map(|i| Section {
                x: [10.0, 5.0 * i as f64],
                theta: std::f64::consts::FRAC_PI_2,
                thickness: 2.0,
            })
            .collect();
        let o = body_outline(&[a, up]);
        assert!(o.iter().any(|&p| close(p, (9.0, 1.0))));
        assert!(!o.iter().any(|&p| close(p, (10.0, 1.0))));
        let i = o.iter().position(|&p| close(p, (11.0, 0.0))).unwrap();
        assert!(close(o[i + 1], (10.0, -1.0)));
    }

    #[test]
    fn closed_paths_are_clipped_to_the_window() {
        let square = [(-1.0, -1.0), (3.0, -1.0), (3.0, 3.0), (-1.0, 3.0)];
        let lines = clip_closed_path(&square, (0.0, 2.0), (-2.0, 1.0));
        // only the bottom edge crosses the window
        assert_eq!(lines, vec![vec![(0.0, -1.0), (2.0, -1.0)]]);
        let inside = clip_closed_path(&square, (-5.0, 5.0), (-5.0, 5.0));
        assert_eq!(inside.len(), 1);
        assert_eq!(inside[0].len(), 5);
    }

    #[test]
    fn the_peel_front_is_the_heel_most_attached_point() {
        // A pad 10 thick whose first three nodes are lifted: its lower edge is at y - 5.
        let mut pad = straight(6, 50.0, 10.0, 0.0, 5.3);
        for (i, s) in pad.iter_mut().take(3).enumerate() {
            s.x[1] += 4.0 - i as f64;
        }
        assert_eq!(peel_front(&pad, 0.0, 1.0), Some(3));
        for s in &mut pad {
            s.x[1] += 2.0;
        }
        assert_eq!(peel_front(&pad, 0.0, 1.0), None);
    }

    #[test]
    fn clipping_keeps_the_part_inside_the_window() {
        let square = [(-1.0, -1.0), (3.0, -1.0), (3.0, 3.0), (-1.0, 3.0)];
        let c = clip_polygon(&square, (0.0, 2.0), (0.0, 1.0));
        let ((x0, x1), (y0, y1)) = bbox(&c);
        assert_eq!((x0, x1, y0, y1), (0.0, 2.0, 0.0, 1.0));
        assert!(clip_polygon(&square, (5.0, 6.0), (0.0, 1.0)).is_empty());
    }

    #[test]
    fn frames_render_to_a_valid_scaled_svg() {
        let frame = Frame {
            title: "u = 0 nm".into(),
            segments: vec![
                straight(3, 300.0, 20.0, 2.5, 5.0),
                straight(9, 200.0, 8.0, 0.0, 5.0),
            ],
            zoom_segment: 1,
            peel_front: Some([40.0, 0.0]),
        };
        let dir = std::env::temp_dir().join(format!("rod_drawing_{}", std::process::id()));
        let path = dir.join("frames.svg");
        let layout = Layout {
            columns: 1,
            width: 400,
            main_height: 300,
            zoom_height: 200,
            unit: "nm",
        };
        let frames = [frame];
        write_frames(&path, &frames, extent(&frames), layout).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_dir_all(&dir).ok();
        assert!(svg.starts_with("<svg width=\"400\" height=\"500\" viewBox=\"0 0 40000 50000\""));
        // a straight pad at the substrate: attached, with the ground below it in the enlargement
        assert!(svg.contains(&format!("stroke=\"#{:02X}{:02X}{:02X}\"", 120, 120, 120)));
        assert_eq!(svg.matches("<svg").count(), 2);
        assert_eq!(svg.matches("</svg>").count(), 2);
        assert!(svg.contains("<polygon"));
        assert!(svg.contains("peel front"));
    }
}
