//! The polynomial form of the spatula law (module docs of [`super`]: one polynomial in `u` and the
//! velocity variable, fitted by least squares).

use super::fit::{solve_least_squares, validate_curves, PullOffCurve};
use super::LawValue;
use crate::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// The velocity variable of the fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VelocityAxis {
    /// Polynomial in v (default; finite at v = 0; the paper's quadratic P_max(v)).
    Linear,
    /// Polynomial in log10 v (for data spanning decades; needs v > 0).
    Log10,
}

/// Degrees and velocity axis of the fit.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FitSettings {
    /// Degree m in u (>= 1; no constant term).
    pub degree_u: usize,
    /// Degree n in the velocity variable.
    pub degree_v: usize,
    /// Degree n_J of u_jump in the velocity variable.
    pub jump_degree: usize,
    /// The velocity variable.
    pub velocity_axis: VelocityAxis,
}

impl Default for FitSettings {
    fn default() -> Self {
        FitSettings {
            degree_u: 6,
            degree_v: 2,
            jump_degree: 2,
            velocity_axis: VelocityAxis::Linear,
        }
    }
}

/// The polynomial form of the law (the [`SpatulaLaw::Polynomial`](super::SpatulaLaw::Polynomial)
/// form; module docs).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PolynomialLaw {
    axis: VelocityAxis,
    degree_u: usize,
    degree_v: usize,
    /// Length scale u_ref [m].
    u_ref: f64,
    /// Force scale P_ref [N].
    p_ref: f64,
    /// Rate clamp range [m/s].
    v_lo: f64,
    v_hi: f64,
    /// Velocity variable map: eta = (z - z_c) / z_h.
    z_c: f64,
    z_h: f64,
    /// c_ij, index (i - 1) (degree_v + 1) + j.
    coef: Vec<f64>,
    /// d_j.
    jump_coef: Vec<f64>,
}

impl PolynomialLaw {
    fn z(&self, v: f64) -> (f64, f64) {
        match self.axis {
            VelocityAxis::Linear => (v, 1.0),
            VelocityAxis::Log10 => (v.log10(), 1.0 / (v * std::f64::consts::LN_10)),
        }
    }

    /// `(eta, d eta / d u_dot)` at the rate `v`, after clamping to the data range.
    fn eta(&self, v: f64) -> (f64, f64) {
        let inside = v > self.v_lo && v < self.v_hi;
        let ve = v.clamp(self.v_lo, self.v_hi);
        let (z, dz) = self.z(ve);
        (
            (z - self.z_c) / self.z_h,
            if inside { dz / self.z_h } else { 0.0 },
        )
    }

    fn powers(x: f64, n: usize) -> Vec<f64> {
        let mut p = Vec::with_capacity(n + 1);
        let mut t = 1.0;
        for _ in 0..=n {
            p.push(t);
            t *= x;
        }
        p
    }

    /// `(sum_j a_j eta^j, d/d eta)` for coefficients `a`.
    fn poly_eta(a: &[f64], eta: f64) -> (f64, f64) {
        let (mut f, mut df) = (0.0, 0.0);
        for &c in a.iter().rev() {
            df = df * eta + f;
            f = f * eta + c;
        }
        (f, df)
    }

    /// The jump-off displacement u_jump(u_dot) [m] and its rate derivative.
    pub(super) fn u_jump(&self, v: f64) -> (f64, f64) {
        let (eta, deta) = self.eta(v);
        let (f, df) = Self::poly_eta(&self.jump_coef, eta);
        (self.u_ref * f, self.u_ref * df * deta)
    }

    /// The law at `(u, v)`, with its jump-off at `cut` instead of `u_jump(v)` if given (the
    /// polynomial is continued between the two).
    pub(super) fn eval(&self, u: f64, v: f64, cut: Option<f64>) -> LawValue {
        let (eta, deta) = self.eta(v);
        let u_jump = cut.unwrap_or_else(|| self.u_ref * Self::poly_eta(&self.jump_coef, eta).0);
        if u >= u_jump {
            return LawValue {
                p: 0.0,
                dp_du: 0.0,
                dp_dv: 0.0,
                u_jump,
            };
        }
        let nv = self.degree_v + 1;
        // b_i(eta) = sum_j c_ij eta^j and its eta derivative
        let b: Vec<(f64, f64)> = (0..self.degree_u)
            .map(|i| Self::poly_eta(&self.coef[i * nv..(i + 1) * nv], eta))
            .collect();
        let (pr, ur) = (self.p_ref, self.u_ref);
        if u <= 0.0 {
            let (k, dk) = (pr / ur * b[0].0, pr / ur * b[0].1);
            return LawValue {
                p: k * u,
                dp_du: k,
                dp_dv: u * dk * deta,
                u_jump,
            };
        }
        let xi = u / ur;
        let xp = Self::powers(xi, self.degree_u);
        let (mut p, mut dpu, mut dpe) = (0.0, 0.0, 0.0);
        for (i0, &(bi, dbi)) in b.iter().enumerate() {
            let i = i0 + 1;
            p += bi * xp[i];
            dpu += i as f64 * bi * xp[i - 1];
            dpe += dbi * xp[i];
        }
        LawValue {
            p: pr * p,
            dp_du: pr / ur * dpu,
            dp_dv: pr * dpe * deta,
            u_jump,
        }
    }

    /// The rate clamp range `[v_lo, v_max]` [m/s].
    pub(super) fn rate_range(&self) -> (f64, f64) {
        (self.v_lo, self.v_hi)
    }

    /// Fit the polynomial form to pull-off curves (module docs).
    pub(super) fn fit(curves: &[PullOffCurve], settings: &FitSettings) -> Result<Self> {
        validate_settings(curves, settings)?;
        validate_curves(curves, settings.velocity_axis == VelocityAxis::Log10)?;
        let axis = settings.velocity_axis;
        let (m, n, nj) = (settings.degree_u, settings.degree_v, settings.jump_degree);
        let u_ref = curves.iter().map(|c| c.u_jump).fold(0.0, f64::max);
        let p_ref = curves.iter().map(|c| c.p_max).fold(0.0, f64::max);
        let v_min = curves
            .iter()
            .map(|c| c.velocity)
            .fold(f64::INFINITY, f64::min);
        let v_max = curves.iter().map(|c| c.velocity).fold(0.0, f64::max);
        let z = |v: f64| match axis {
            VelocityAxis::Linear => v,
            VelocityAxis::Log10 => v.log10(),
        };
        let (z0, z1) = (z(v_min), z(v_max));
        let mut law = PolynomialLaw {
            axis,
            degree_u: m,
            degree_v: n,
            u_ref,
            p_ref,
            v_lo: match axis {
                VelocityAxis::Linear => 0.0,
                VelocityAxis::Log10 => v_min,
            },
            v_hi: v_max,
            z_c: 0.5 * (z0 + z1),
            z_h: 0.5 * (z1 - z0),
            coef: vec![0.0; m * (n + 1)],
            jump_coef: vec![0.0; nj + 1],
        };
        // Force: weighted rows, weight = trapezoid share of the curve's u-span.
        let rows: usize = curves.iter().map(|c| c.points.len()).sum();
        let cols = m * (n + 1);
        let mut a = DMatrix::<f64>::zeros(rows, cols);
        let mut b = DVector::<f64>::zeros(rows);
        let mut r = 0;
        for c in curves {
            let eta = (z(c.velocity) - law.z_c) / law.z_h;
            let ep = Self::powers(eta, n);
            let pts = &c.points;
            let span = pts.last().unwrap().0 - pts[0].0;
            for k in 0..pts.len() {
                let lo = pts[k.saturating_sub(1)].0;
                let hi = pts[(k + 1).min(pts.len() - 1)].0;
                let w = (0.5 * (hi - lo) / span).sqrt();
                let xp = Self::powers(pts[k].0 / u_ref, m);
                for i in 1..=m {
                    for j in 0..=n {
                        a[(r, (i - 1) * (n + 1) + j)] = w * xp[i] * ep[j];
                    }
                }
                b[r] = w * pts[k].1 / p_ref;
                r += 1;
            }
        }
        law.coef = solve_least_squares(a, b, "fit.degree_u", m)?;
        // Jump-off displacement.
        let mut a = DMatrix::<f64>::zeros(curves.len(), nj + 1);
        let mut b = DVector::<f64>::zeros(curves.len());
        for (r, c) in curves.iter().enumerate() {
            let ep = Self::powers((z(c.velocity) - law.z_c) / law.z_h, nj);
            for j in 0..=nj {
                a[(r, j)] = ep[j];
            }
            b[r] = c.u_jump / u_ref;
        }
        law.jump_coef = solve_least_squares(a, b, "fit.jump_degree", nj)?;
        // u_jump must stay positive over the whole rate range.
        for k in 0..=200 {
            let v = law.v_lo + (law.v_hi - law.v_lo) * k as f64 / 200.0;
            let uj = law.u_jump(v).0;
            if uj.is_nan() || uj <= 0.0 {
                return Err(Error::invalid(
                    "fit.jump_degree",
                    nj,
                    format!("the fitted u_jump({v:.4e} m/s) = {uj:.4e} m is not positive"),
                ));
            }
        }
        Ok(law)
    }
}

/// The polynomial form's checks of its settings against the data: `degree_u >= 1` and enough
/// curves for the velocity degrees.
fn validate_settings(curves: &[PullOffCurve], s: &FitSettings) -> Result<()> {
    if s.degree_u == 0 {
        return Err(Error::invalid(
            "fit.degree_u",
            0,
            "must be at least 1 (P(0) = 0: no constant term)",
        ));
    }
    let need_v = (s.degree_v + 1).max(s.jump_degree + 1).max(2);
    if curves.len() < need_v {
        return Err(Error::invalid(
            "curves",
            format!("{} curves", curves.len()),
            format!(
                "needs at least {need_v} velocities for degree_v = {} and jump_degree = {}",
                s.degree_v, s.jump_degree
            ),
        ));
    }
    Ok(())
}
