//! The piecewise form of the spatula law: one least-squares cubic spline in `u` per data velocity,
//! on a coordinate that puts every curve's peak at the same place, interpolated linearly in
//! `log10 v` between the data velocities.
//!
//! # Why a second form
//! The spatula pull-off curves of this reproduction (figures/fig3) rise almost linearly to a peak
//! where the pad's heel starts to peel, drop within a few nm (slow rates) to a peeling plateau, and
//! vanish at jump-off. A global polynomial in `(u, v)` (the [`super::SpatulaLaw::fit`] form) cannot
//! follow a drop of 60 % within 3 % of the curve's span: it rings around the peak and misses both
//! the peak and the plateau (its residuals are reported beside this form's in figures/fig5). The
//! peak also moves with the rate (u_p = 125 nm at 0.01 m/s, 135 nm at 1 m/s) and the drop becomes
//! gentler, so a fixed knot grid in `u` would smear the peak when interpolating in `v`.
//!
//! # The form
//! For data curve `k` (velocity `v_k`, peak displacement `u_p,k`, jump-off `u_J,k`) the coordinate
//!
//! ```text
//! xi = u / u_p                            0 <= u <= u_p    (rise,  xi in [0, 1])
//! xi = 1 + (u - u_p) / (u_J - u_p)        u_p <= u <= u_J  (decay, xi in [1, 2])
//! ```
//!
//! maps the peak to `xi = 1` on every curve. `P_k(xi) = sum_b c_kb N_b(xi)` is a cubic B-spline
//! with uniform knots in the rise (`rise_intervals`), knots graded towards the peak in the decay
//! (`decay_intervals`, `xi = 1 + (i / n)^decay_grading`, so the sharp drop right after the peak is
//! resolved), and a triple knot at `xi = 1`: the spline is C0 there, a kink, as the peel onset is.
//! The first B-spline is left out so `P(0) = 0` (the undeformed state is in equilibrium). The
//! coefficients minimise `(1/span) int (P_k - P_data)^2 du` with trapezoid weights (as the
//! polynomial form), solved by SVD; a rank-deficient design is refused.
//!
//! Between data velocities, with `t = (log10 v - log10 v_k) / (log10 v_(k+1) - log10 v_k)`, the
//! coefficients, `u_p` and `u_J` are interpolated linearly in `t`: the law is exact on each data
//! velocity's spline, continuous in `v`, and `dP/du_dot` is piecewise smooth (it jumps at the data
//! velocities). Outside `[v_min, v_max]` the rate is clamped (`dP/du_dot = 0`): a rate below the
//! slowest data curve (also a tip moving towards the substrate) uses the slowest curve, the
//! quasi-static end of the data. Compression `u <= 0` continues linearly with the initial slope and
//! `P = 0` for `u >= u_J(u_dot)`, as in the polynomial form.
//!
//! # The peak displacement
//! `u_p,k` is where the data curve, smoothed by the three-point filter `(1/4, 1/2, 1/4)`, is
//! largest (among the samples up to `u_J - release_window`, so that a ringing final snap is not
//! taken for the peak). The filter removes an odd-even (two-step) oscillation that the fastest
//! spatula runs carry in their reaction force (an unresolved stiff mode of the trapezoidal rule),
//! which would otherwise put the peak on a single spike; it only locates the knot, the fit uses the raw data.

use super::fit::{solve_least_squares, validate_curves, PullOffCurve};
use super::LawValue;
use crate::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// Spline resolution of the piecewise form (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PiecewiseSettings {
    /// Knot intervals of the rise `0 <= u <= u_p` (uniform in u).
    pub rise_intervals: usize,
    /// Knot intervals of the decay `u_p <= u <= u_J`.
    pub decay_intervals: usize,
    /// Grading exponent of the decay knots (1 = uniform; 2 = quadratic towards the peak).
    pub decay_grading: f64,
    /// The peak `u_p` is looked for only up to `u_J - release_window` \[m\] (module docs; 0: up to
    /// `u_J`). The spatula pull-off's own P_max leaves out the last 2.5 r0 before jump-off, where
    /// the pad's final snap rings (`cgcm::spatula::pulloff::RELEASE_WINDOW_R0`); the fit should put its
    /// peak knot where that P_max is.
    pub release_window: f64,
}

impl Default for PiecewiseSettings {
    fn default() -> Self {
        PiecewiseSettings {
            rise_intervals: 4,
            decay_intervals: 8,
            decay_grading: 2.0,
            release_window: 0.0,
        }
    }
}

const DEGREE: usize = 3;

/// The piecewise form of the law (the [`super::SpatulaLaw::Piecewise`] form; module docs).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PiecewiseLaw {
    /// Knot vector on `xi in [0, 2]`.
    knots: Vec<f64>,
    /// Data velocities [m/s], increasing.
    velocities: Vec<f64>,
    /// Peak displacement u_p per data velocity [m].
    u_peak: Vec<f64>,
    /// Jump-off displacement u_J per data velocity [m].
    u_jump: Vec<f64>,
    /// Spline coefficients per data velocity [N] (`coef[k][0] = 0`: P(0) = 0).
    coef: Vec<Vec<f64>>,
}

/// Index of the knot span holding `x` (the right one at an interior knot).
fn find_span(t: &[f64], x: f64) -> usize {
    let n = t.len() - DEGREE - 1;
    if x >= t[n] {
        return n - 1;
    }
    let mut i = DEGREE;
    while i + 1 < n && t[i + 1] <= x {
        i += 1;
    }
    i
}

/// The non-zero cubic B-splines at `x` and their derivatives: `(span, N, N')`, with
/// `N[r] = N_(span - 3 + r)(x)` (The NURBS Book, A2.2 and eq. 2.7).
fn basis(t: &[f64], x: f64) -> (usize, [f64; 4], [f64; 4]) {
    let i = find_span(t, x);
    let mut n = [0.0; DEGREE + 1];
    let mut lower = [0.0; DEGREE]; // degree-2 values, for the derivative
    let (mut left, mut right) = ([0.0; DEGREE + 1], [0.0; DEGREE + 1]);
    n[0] = 1.0;
    for j in 1..=DEGREE {
        if j == DEGREE {
            lower.copy_from_slice(&n[..DEGREE]);
        }
        left[j] = x - t[i + 1 - j];
        right[j] = t[i + j] - x;
        let mut saved = 0.0;
        for r in 0..j {
            let temp = n[r] / (right[r + 1] + left[j - r]);
            n[r] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        n[j] = saved;
    }
    let mut d = [0.0; DEGREE + 1];
    let p = DEGREE as f64;
    for (r, dr) in d.iter_mut().enumerate() {
        let k = i - DEGREE + r;
        let a = if r >= 1 {
            let h = t[k + DEGREE] - t[k];
            if h > 0.0 {
                lower[r - 1] / h
            } else {
                0.0
            }
        } else {
            0.0
        };
        let b = if r < DEGREE {
            let h = t[k + DEGREE + 1] - t[k + 1];
            if h > 0.0 {
                lower[r] / h
            } else {
                0.0
            }
        } else {
            0.0
        };
        *dr = p * (a - b);
    }
    (i, n, d)
}

fn knot_vector(s: &PiecewiseSettings) -> Vec<f64> {
    let mut t = vec![0.0; DEGREE + 1];
    for i in 1..s.rise_intervals {
        t.push(i as f64 / s.rise_intervals as f64);
    }
    t.extend([1.0; DEGREE]);
    for i in 1..s.decay_intervals {
        t.push(1.0 + (i as f64 / s.decay_intervals as f64).powf(s.decay_grading));
    }
    t.extend([2.0; DEGREE + 1]);
    t
}

/// Where the three-point-smoothed curve is largest among the samples at `u <= u_limit` (all of
/// them if none is).
fn peak_displacement(points: &[(f64, f64)], u_limit: f64) -> f64 {
    let n = points.len();
    let m = points.iter().take_while(|p| p.0 <= u_limit).count();
    let m = if m == 0 { n } else { m };
    let smooth = |k: usize| {
        let a = points[k.saturating_sub(1)].1;
        let c = points[(k + 1).min(n - 1)].1;
        0.25 * a + 0.5 * points[k].1 + 0.25 * c
    };
    let mut best = (f64::NEG_INFINITY, points[0].0);
    for k in 0..m {
        let p = smooth(k);
        if p > best.0 {
            best = (p, points[k].0);
        }
    }
    best.1
}

impl PiecewiseLaw {
    fn spline(&self, c: &[f64], xi: f64) -> (f64, f64) {
        let (i, n, d) = basis(&self.knots, xi);
        let (mut s, mut ds) = (0.0, 0.0);
        for r in 0..=DEGREE {
            let b = i - DEGREE + r;
            s += c[b] * n[r];
            ds += c[b] * d[r];
        }
        (s, ds)
    }

    /// `(k, t, dt/dv)`: the data interval holding `v` and the position in it (clamped outside).
    fn locate(&self, v: f64) -> (usize, f64, f64) {
        let vs = &self.velocities;
        let m = vs.len();
        if v.is_nan() || v <= vs[0] {
            return (0, 0.0, 0.0);
        }
        if v >= vs[m - 1] {
            return (m - 2, 1.0, 0.0);
        }
        let k = (0..m - 1).find(|&k| v < vs[k + 1]).unwrap_or(m - 2);
        let (z0, z1) = (vs[k].log10(), vs[k + 1].log10());
        let t = (v.log10() - z0) / (z1 - z0);
        (k, t, 1.0 / ((z1 - z0) * v * std::f64::consts::LN_10))
    }

    fn lerp(a: &[f64], k: usize, t: f64, dt: f64) -> (f64, f64) {
        (a[k] + t * (a[k + 1] - a[k]), (a[k + 1] - a[k]) * dt)
    }

    pub(super) fn u_jump(&self, v: f64) -> (f64, f64) {
        let (k, t, dt) = self.locate(v);
        Self::lerp(&self.u_jump, k, t, dt)
    }

    pub(super) fn rate_range(&self) -> (f64, f64) {
        (self.velocities[0], *self.velocities.last().unwrap())
    }

    /// The law at `(u, v)`; `cut` replaces the jump-off `u_jump(v)` (see
    /// [`SpatulaLaw::eval_with_jump_at`]).
    pub(super) fn eval(&self, u: f64, v: f64, cut: Option<f64>) -> LawValue {
        let (k, t, dt) = self.locate(v);
        let (uj_v, _) = Self::lerp(&self.u_jump, k, t, dt);
        let uj = cut.unwrap_or(uj_v);
        if u >= uj {
            return LawValue {
                p: 0.0,
                dp_du: 0.0,
                dp_dv: 0.0,
                u_jump: uj,
            };
        }
        let (up, dup) = Self::lerp(&self.u_peak, k, t, dt);
        let duj = (self.u_jump[k + 1] - self.u_jump[k]) * dt;
        let c: Vec<f64> = self.coef[k]
            .iter()
            .zip(&self.coef[k + 1])
            .map(|(a, b)| a + t * (b - a))
            .collect();
        let dc: Vec<f64> = self.coef[k]
            .iter()
            .zip(&self.coef[k + 1])
            .map(|(a, b)| (b - a) * dt)
            .collect();
        if u <= 0.0 {
            // P = k0 u, k0 = S'(0) / u_p
            let (_, s1) = self.spline(&c, 0.0);
            let (_, ds1) = self.spline(&dc, 0.0);
            let k0 = s1 / up;
            let dk0 = ds1 / up - s1 * dup / (up * up);
            return LawValue {
                p: k0 * u,
                dp_du: k0,
                dp_dv: u * dk0,
                u_jump: uj,
            };
        }
        let (xi, dxi_du, dxi_dv) = if u <= up {
            (u / up, 1.0 / up, -u * dup / (up * up))
        } else if u < uj_v {
            let span = uj_v - up;
            (
                1.0 + (u - up) / span,
                1.0 / span,
                (-dup * span - (u - up) * (duj - dup)) / (span * span),
            )
        } else {
            // past this rate's jump-off but before the given cut: held at xi = 2
            (2.0, 0.0, 0.0)
        };
        let (s, ds) = self.spline(&c, xi);
        let (sv, _) = self.spline(&dc, xi);
        LawValue {
            p: s,
            dp_du: ds * dxi_du,
            dp_dv: sv + ds * dxi_dv,
            u_jump: uj,
        }
    }
}

impl PiecewiseLaw {
    /// Fit the piecewise form (module docs) to pull-off curves at two or more positive
    /// velocities.
    pub(super) fn fit(curves: &[PullOffCurve], settings: &PiecewiseSettings) -> Result<Self> {
        if settings.rise_intervals == 0 || settings.decay_intervals == 0 {
            return Err(Error::invalid(
                "fit.rise_intervals / fit.decay_intervals",
                format!("{} / {}", settings.rise_intervals, settings.decay_intervals),
                "must be at least 1",
            ));
        }
        if !(settings.decay_grading.is_finite() && settings.decay_grading > 0.0) {
            return Err(Error::invalid(
                "fit.decay_grading",
                settings.decay_grading,
                "must be positive",
            ));
        }
        if !(settings.release_window.is_finite() && settings.release_window >= 0.0) {
            return Err(Error::invalid(
                "fit.release_window",
                settings.release_window,
                "must be finite and >= 0 [m]",
            ));
        }
        // at least two curves, to interpolate between; then the checks of every form, with v > 0
        // (the interpolation is in log10 v)
        if curves.len() < 2 {
            return Err(Error::invalid(
                "curves",
                format!("{} curves", curves.len()),
                "needs at least 2 velocities for the piecewise form",
            ));
        }
        validate_curves(curves, true)?;
        let mut sorted: Vec<&PullOffCurve> = curves.iter().collect();
        sorted.sort_by(|a, b| a.velocity.total_cmp(&b.velocity));
        let knots = knot_vector(settings);
        let nb = knots.len() - DEGREE - 1;
        let mut law = PiecewiseLaw {
            knots,
            velocities: sorted.iter().map(|c| c.velocity).collect(),
            u_peak: Vec::new(),
            u_jump: sorted.iter().map(|c| c.u_jump).collect(),
            coef: Vec::new(),
        };
        for (ci, c) in sorted.iter().enumerate() {
            let pts = &c.points;
            let up = peak_displacement(pts, c.u_jump - settings.release_window);
            if !(up > 0.0 && up < c.u_jump) {
                return Err(Error::invalid(
                    format!("curves[{ci}].points"),
                    format!("peak at u = {up:e} m"),
                    format!(
                        "the peak must lie inside (0, u_jump = {:e} m) for the piecewise form",
                        c.u_jump
                    ),
                ));
            }
            let span = pts.last().unwrap().0 - pts[0].0;
            let mut a = DMatrix::<f64>::zeros(pts.len(), nb - 1);
            let mut b = DVector::<f64>::zeros(pts.len());
            for k in 0..pts.len() {
                let lo = pts[k.saturating_sub(1)].0;
                let hi = pts[(k + 1).min(pts.len() - 1)].0;
                let w = (0.5 * (hi - lo) / span).sqrt();
                let u = pts[k].0;
                let xi = if u <= up {
                    u / up
                } else {
                    (1.0 + (u - up) / (c.u_jump - up)).min(2.0)
                };
                let (i, n, _) = basis(&law.knots, xi);
                for r in 0..=DEGREE {
                    let col = i - DEGREE + r;
                    if col >= 1 {
                        a[(k, col - 1)] = w * n[r];
                    }
                }
                b[k] = w * pts[k].1 / c.p_max;
            }
            let x = solve_least_squares(a, b, "fit.decay_intervals", settings.decay_intervals)?;
            let mut coef = vec![0.0];
            coef.extend(x.iter().map(|x| x * c.p_max));
            law.coef.push(coef);
            law.u_peak.push(up);
        }
        Ok(law)
    }

    /// The peak displacements u_p of the data curves, in increasing velocity order with the
    /// velocities: `(v, u_p)`.
    pub(super) fn peak_knots(&self) -> Vec<(f64, f64)> {
        self.velocities
            .iter()
            .copied()
            .zip(self.u_peak.iter().copied())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// B-splines on the knot vector form a partition of unity and the derivative matches a
    /// central difference (1e-6 relative: O(h^2) with h = 1e-6 on an O(1) spline).
    #[test]
    fn basis_partition_of_unity_and_derivative() {
        let t = knot_vector(&PiecewiseSettings::default());
        for k in 0..=400 {
            let x = 2.0 * k as f64 / 400.0;
            let (_, n, d) = basis(&t, x);
            assert!((n.iter().sum::<f64>() - 1.0).abs() < 1e-14, "x = {x}");
            assert!(d.iter().sum::<f64>().abs() < 1e-11, "x = {x}");
        }
        let nb = t.len() - DEGREE - 1;
        let c: Vec<f64> = (0..nb).map(|b| ((b * 7 + 3) % 5) as f64 - 2.0).collect();
        let law = PiecewiseLaw {
            knots: t,
            velocities: vec![1.0, 2.0],
            u_peak: vec![1.0, 1.0],
            u_jump: vec![2.0, 2.0],
            coef: vec![c.clone(), c.clone()],
        };
        for x in [0.13, 0.5, 0.97, 1.003, 1.3, 1.77, 1.99] {
            let h = 1e-6;
            let fd = (law.spline(&c, x + h).0 - law.spline(&c, x - h).0) / (2.0 * h);
            let (_, d) = law.spline(&c, x);
            assert!(
                (fd - d).abs() < 1e-6 * (1.0 + d.abs()),
                "x = {x}: {fd} vs {d}"
            );
        }
    }
}
