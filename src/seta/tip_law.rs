//! The spatula law `P(u, u_dot)` of paper eq. (15), fitted to spatula pull-off curves and applied
//! to the tip nodes of the seta model.
//!
//! # The law
//! A seta tip carries a group of N spatulae. Each pulls the tip back toward the substrate with the
//! force `P(u, u_dot)` [N] that the spatula model needs to be pulled off at displacement `u` and
//! velocity `u_dot` (paper Sec. 4-5): `f_c = P(u, u_dot) n_s` (paper eq. 15) with `u` the tip's
//! displacement along the substrate normal `n_s` measured from the unloaded state, and `u_dot` its
//! rate. The N spatulae of a group act in parallel and share the tip's motion, so the tip force is
//! `N P` and its stiffness `N dP/du` (the group scaling; [`crate::seta::geometry`] explains how
//! many spatulae a planar model tip stands for).
//!
//! # The fit (paper Sec. 5: "approximated by a polynomial on a least squares basis")
//! Input: pull-off curves `(v, [(u, P)])` at several velocities, each up to its jump-off displacement
//! `u_jump(v)`, with `P_max(v)` and `u_jump(v)` ([`PullOffCurve`]). The form is one polynomial in
//! two variables,
//!
//! ```text
//! P(u, v) = P_ref sum_{i=1..m} sum_{j=0..n} c_ij xi^i eta^j,   xi = u / u_ref,
//! eta = (z(v) - z_c) / z_h,   z(v) = v (VelocityAxis::Linear) or log10 v (VelocityAxis::Log10),
//! u_jump(v) = u_ref sum_{j=0..n_J} d_j eta^j,
//! ```
//!
//! with `u_ref = max u_jump`, `P_ref = max P_max`, and `eta` mapping the data velocities onto
//! `[-1, 1]` (scales only for conditioning: the fitted function does not depend on them). Why this
//! form: (i) there is no `i = 0` term, so `P(0, v) = 0` for every rate and the undeformed adhering
//! state is an equilibrium; (ii) one polynomial in `(u, v)` is smooth in the rate, so its tangent
//! `dP/du_dot` is defined everywhere, which per-velocity fits interpolated in `v` would only give
//! piecewise; (iii) the paper notes that `P_max(v)` is "approximated very well by a quadratic
//! function" of v (Sec. 5), so `n = 2` on the linear axis (the default) represents it, and the
//! linear axis stays finite at `v = 0` (a log axis cannot reach the quasi-static limit). Degree in
//! `u`: 6 by default (the pull-off curve rises, bends and peaks before the jump). The least-squares
//! problem minimises `sum_curves (1/span) int (P_fit - P_data)^2 du`, discretised with trapezoid
//! weights along each curve, so each curve counts equally and the time steps at which the dynamic
//! spatula run happened to record points (dense near the jump-off) do not bias the fit. It is
//! solved by SVD (nalgebra; backward stable, no squared condition number as with the normal
//! equations), and a rank-deficient design (degrees too high for the data) is refused.
//! `u_jump(v)` is fitted by plain least squares over the curves (default `n_J = 2`). [`FitReport`]
//! gives the residuals per curve (RMS and max, absolute and relative to `P_max`), the fitted
//! `P_max` and `u_jump`, and the totals.
//!
//! **Piecewise form** ([`SpatulaLaw::fit_piecewise`], module [`piecewise`]): curves that peak
//! sharply and fall to a plateau (the spatula's heel peeling) are beyond a global polynomial; the
//! piecewise form fits one cubic spline per data velocity on a coordinate with the peak at a fixed
//! place and interpolates in `log10 v`. Both forms share [`SpatulaLaw`], [`FitReport`] and
//! [`SpatulaTipLaw`].
//!
//! # Outside the data
//! - Rate: `u_dot` is clamped to `[v_lo, v_max]` before evaluation (so `dP/du_dot = 0` outside),
//!   with `v_max` the fastest data velocity and `v_lo = 0` on the linear axis (the polynomial is
//!   continued down to the quasi-static limit; a tip moving toward the substrate is treated as
//!   quasi-static) or the slowest data velocity on the log axis.
//! - Compression, `u <= 0`: `P = k0(v) u` with `k0 = dP/du(0+, v)`, the initial slope: a linear
//!   continuation, C1 at `u = 0`, that resists the tip being pushed into the substrate with the
//!   spatulae's initial stiffness instead of extrapolating the polynomial.
//! - Jump-off: `P = 0` for `u >= u_jump(u_dot)`.
//!
//! # Irreversibility and state
//! A tip that has jumped off stays detached: [`SpatulaTipLaw`] keeps a flag per tip, updated in
//! `commit` only (an accepted step with `u >= u_jump(u_dot)` detaches the tip), never in
//! `assemble`, so rejected Newton iterates and steps leave no trace.
//!
//! # Friction along the substrate (beyond the paper)
//! [`SpatulaTipLaw::with_friction`] adds a tangential stick/slip law per tip ([`friction`]): the
//! tips are otherwise free along the substrate, as in the paper. Only runs that ask for it build it.
//!
//! # Residual, tangent, energy
//! Sign convention of [`crate::model::Effect`] (internal minus external): the force on the structure
//! at the tip is `-N P n_s` (toward the substrate), so the effect adds `+N P` to the residual at the
//! tip's normal dof; the reaction at the pulled stalk top then balances `sum N P` in a static pull.
//! The total tangent is `N (dP/du + c_v dP/du_dot)` on that diagonal entry; the jump itself (a step
//! in `u`) has no tangent. The law is rate dependent and history dependent, hence not conservative:
//! it has **no stored energy** (`energy` is `None`). Its power `sum N P u_dot`, the rate at which
//! the structure does work on the spatulae (stored in them, dissipated, or lost at jump-off), is
//! reported as `dissipation_power` so the energy balance of the dynamics driver closes.

use crate::model::{Effect, MatrixSink, State};
use crate::{Error, Result};
use nalgebra::{DMatrix, DVector};

pub mod friction;
pub mod piecewise;
pub use friction::{TipFriction, TipFrictionLaw, TipFrictionMeter, TipFrictionRecord};
pub use piecewise::PiecewiseSettings;

/// One spatula pull-off curve at a constant pull-off velocity (the data of paper Fig. 3a).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PullOffCurve {
    /// Pull-off velocity v [m/s].
    pub velocity: f64,
    /// `(u [m], P [N])` samples, u strictly increasing, `0 <= u <= u_jump`.
    pub points: Vec<(f64, f64)>,
    /// Maximum pull-off force P_max(v) [N].
    pub p_max: f64,
    /// Jump-off displacement u_jump(v) [m].
    pub u_jump: f64,
}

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

/// The fitted spatula law `P(u, v)` and `u_jump(v)` for one spatula (see the module docs).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpatulaLaw {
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
    /// The piecewise form, if the law was fitted by [`SpatulaLaw::fit_piecewise`] (then the
    /// polynomial fields above are unused).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    piecewise: Option<piecewise::PiecewiseLaw>,
}

/// The law and its derivatives at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawValue {
    /// P [N] (0 past jump-off).
    pub p: f64,
    /// dP/du [N/m].
    pub dp_du: f64,
    /// dP/du_dot [N s/m].
    pub dp_dv: f64,
    /// u_jump at this rate [m].
    pub u_jump: f64,
}

impl SpatulaLaw {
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
    pub fn u_jump(&self, v: f64) -> (f64, f64) {
        if let Some(p) = &self.piecewise {
            return p.u_jump(v);
        }
        let (eta, deta) = self.eta(v);
        let (f, df) = Self::poly_eta(&self.jump_coef, eta);
        (self.u_ref * f, self.u_ref * df * deta)
    }

    /// The law of one spatula at displacement `u` [m] and rate `v` [m/s], with its derivatives.
    pub fn eval(&self, u: f64, v: f64) -> LawValue {
        self.eval_cut(u, v, None)
    }

    /// The law at `(u, v)` with its jump-off at `u_jump` [m] instead of `u_jump(v)`: `P = 0` for
    /// `u >= u_jump`; below, the law at `(u, v)`, held at its value at `u_jump(v)` where
    /// `u_jump(v) <= u < u_jump` (piecewise form; the polynomial form is continued).
    pub fn eval_with_jump_at(&self, u: f64, v: f64, u_jump: f64) -> LawValue {
        self.eval_cut(u, v, Some(u_jump))
    }

    fn eval_cut(&self, u: f64, v: f64, cut: Option<f64>) -> LawValue {
        if let Some(p) = &self.piecewise {
            return p.eval(u, v, cut);
        }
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
    pub fn rate_range(&self) -> (f64, f64) {
        if let Some(p) = &self.piecewise {
            return p.rate_range();
        }
        (self.v_lo, self.v_hi)
    }

    /// The largest force of the fitted curve at rate `v` and where it occurs, `(P_max, u)`, by
    /// sampling `[0, u_jump(v)]` at `samples` points.
    pub fn peak(&self, v: f64, samples: usize) -> (f64, f64) {
        let (uj, _) = self.u_jump(v);
        let n = samples.max(2);
        (0..n)
            .map(|k| {
                // stay just below the jump (the law is 0 at u_jump itself)
                let u = uj * k as f64 / (n - 1) as f64 * (1.0 - 1e-12);
                (self.eval(u, v).p, u)
            })
            .fold(
                (f64::NEG_INFINITY, 0.0),
                |a, b| if b.0 > a.0 { b } else { a },
            )
    }

    /// Fit the law to pull-off curves (see the module docs). Returns the law and the residuals.
    pub fn fit(curves: &[PullOffCurve], settings: &FitSettings) -> Result<(Self, FitReport)> {
        validate_curves(curves, settings)?;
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
        let mut law = SpatulaLaw {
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
            piecewise: None,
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
        let report = FitReport::new(&law, curves);
        Ok((law, report))
    }
}

fn solve_least_squares(
    a: DMatrix<f64>,
    b: DVector<f64>,
    field: &str,
    degree: usize,
) -> Result<Vec<f64>> {
    let cols = a.ncols();
    let svd = a.svd(true, true);
    let smax = svd.singular_values.max();
    let smin = svd.singular_values.min();
    if smin.is_nan() || smin <= 1e-12 * smax {
        return Err(Error::invalid(
            field,
            degree,
            format!(
                "the least-squares design is rank deficient (singular values {smin:.3e} / \
                 {smax:.3e}): lower the degree or add data ({cols} coefficients)"
            ),
        ));
    }
    let x = svd
        .solve(&b, 0.0)
        .map_err(|e| Error::invalid(field, degree, format!("least-squares solve failed: {e}")))?;
    Ok(x.iter().copied().collect())
}

fn validate_curves(curves: &[PullOffCurve], s: &FitSettings) -> Result<()> {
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
    for (ci, c) in curves.iter().enumerate() {
        let f = format!("curves[{ci}]");
        let positive_v = match s.velocity_axis {
            VelocityAxis::Linear => c.velocity.is_finite() && c.velocity >= 0.0,
            VelocityAxis::Log10 => c.velocity.is_finite() && c.velocity > 0.0,
        };
        if !positive_v {
            return Err(Error::invalid(
                format!("{f}.velocity"),
                c.velocity,
                "must be finite and >= 0 [m/s] (> 0 on the log10 axis)",
            ));
        }
        if curves[..ci].iter().any(|d| d.velocity == c.velocity) {
            return Err(Error::invalid(
                format!("{f}.velocity"),
                c.velocity,
                "each curve needs its own velocity",
            ));
        }
        crate::error::require_positive(&format!("{f}.p_max"), c.p_max, "N")?;
        crate::error::require_positive(&format!("{f}.u_jump"), c.u_jump, "m")?;
        if c.points.len() < 2 {
            return Err(Error::invalid(
                format!("{f}.points"),
                c.points.len(),
                "needs at least 2 points",
            ));
        }
        for (k, &(u, p)) in c.points.iter().enumerate() {
            if !(u.is_finite() && p.is_finite() && u >= 0.0 && u <= c.u_jump * (1.0 + 1e-9)) {
                return Err(Error::invalid(
                    format!("{f}.points[{k}]"),
                    format!("({u:e}, {p:e})"),
                    format!("must be finite with 0 <= u <= u_jump = {:e} m", c.u_jump),
                ));
            }
            if k > 0 && u <= c.points[k - 1].0 {
                return Err(Error::invalid(
                    format!("{f}.points[{k}]"),
                    format!("({u:e}, {p:e})"),
                    "u must be strictly increasing along a curve",
                ));
            }
        }
    }
    if s.velocity_axis == VelocityAxis::Linear
        && curves.iter().map(|c| c.velocity).fold(0.0, f64::max) <= 0.0
    {
        return Err(Error::invalid(
            "curves",
            "all v = 0",
            "needs a positive velocity",
        ));
    }
    Ok(())
}

/// Residuals of the fit for one curve.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CurveResidual {
    /// Velocity [m/s].
    pub velocity: f64,
    /// Number of points.
    pub points: usize,
    /// RMS of `P_fit - P_data` over the points [N].
    pub rms: f64,
    /// Max of `|P_fit - P_data|` [N].
    pub max_abs: f64,
    /// `rms / P_max` [-].
    pub rms_rel: f64,
    /// `max_abs / P_max` [-].
    pub max_rel: f64,
    /// P_max of the data [N].
    pub p_max_data: f64,
    /// P_max of the fitted law [N] (sampled, [`SpatulaLaw::peak`]).
    pub p_max_fit: f64,
    /// u_jump of the data [m].
    pub u_jump_data: f64,
    /// u_jump of the fitted law [m].
    pub u_jump_fit: f64,
}

/// Residuals of the whole fit.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FitReport {
    /// Per curve.
    pub curves: Vec<CurveResidual>,
    /// RMS over all points [N].
    pub rms: f64,
    /// Max over all points [N].
    pub max_abs: f64,
    /// RMS over all points of `(P_fit - P_data) / P_max(curve)` [-].
    pub rms_rel: f64,
    /// Max over all points of `|P_fit - P_data| / P_max(curve)` [-].
    pub max_rel: f64,
    /// Max over curves of `|P_max fit - P_max data| / P_max data` [-].
    pub p_max_rel: f64,
    /// Max over curves of `|u_jump fit - u_jump data| / u_jump data` [-].
    pub u_jump_rel: f64,
}

impl FitReport {
    fn new(law: &SpatulaLaw, curves: &[PullOffCurve]) -> Self {
        let (mut s2, mut s2r, mut mx, mut mxr, mut np) = (0.0, 0.0, 0.0f64, 0.0f64, 0usize);
        let (mut pmr, mut ujr) = (0.0f64, 0.0f64);
        let per = curves
            .iter()
            .map(|c| {
                let (mut c2, mut cm) = (0.0, 0.0f64);
                for &(u, p) in &c.points {
                    // the data's own last point may sit at the fitted u_jump: evaluate the polynomial
                    // branch there, just below the jump
                    let uj = law.u_jump(c.velocity).0;
                    let e = law.eval(u.min(uj * (1.0 - 1e-12)), c.velocity).p - p;
                    c2 += e * e;
                    cm = cm.max(e.abs());
                    s2r += (e / c.p_max).powi(2);
                }
                s2 += c2;
                mx = mx.max(cm);
                mxr = mxr.max(cm / c.p_max);
                np += c.points.len();
                let rms = (c2 / c.points.len() as f64).sqrt();
                let p_max_fit = law.peak(c.velocity, 4001).0;
                let u_jump_fit = law.u_jump(c.velocity).0;
                pmr = pmr.max((p_max_fit / c.p_max - 1.0).abs());
                ujr = ujr.max((u_jump_fit / c.u_jump - 1.0).abs());
                CurveResidual {
                    velocity: c.velocity,
                    points: c.points.len(),
                    rms,
                    max_abs: cm,
                    rms_rel: rms / c.p_max,
                    max_rel: cm / c.p_max,
                    p_max_data: c.p_max,
                    p_max_fit,
                    u_jump_data: c.u_jump,
                    u_jump_fit,
                }
            })
            .collect();
        FitReport {
            curves: per,
            rms: (s2 / np as f64).sqrt(),
            max_abs: mx,
            rms_rel: (s2r / np as f64).sqrt(),
            max_rel: mxr,
            p_max_rel: pmr,
            u_jump_rel: ujr,
        }
    }
}

/// A seta tip node the law acts on.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TipNode {
    /// Mesh node.
    pub node: usize,
    /// Global dof along the substrate normal n_s (its positive direction points away from the
    /// substrate), e.g. `dof(node, 1)` for a substrate `y = const` below the seta.
    pub normal_dof: usize,
    /// Value of the normal dof at which the spatulae are unloaded (`u = 0` of the law) [m]; 0 for a
    /// seta that starts undeformed on the substrate.
    pub u0: f64,
}

/// Which rate a tip's jump-off `u_jump(u_dot)` is evaluated at (the force `P(u, u_dot)` always
/// takes the current rate).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JumpOffRate {
    /// The current rate `u_dot` (default).
    Current,
    /// The rate of the last accepted state, held during a step, so the jump-off sits at a fixed
    /// `u` within a Newton solve. With the current rate, `u_dot = v* + c_v (u - u*)` with
    /// `c_v = gamma / (beta dt)` makes `u_jump(u_dot)` sweep the data's spread of u_jump while `u`
    /// changes by `(rate range) / c_v`, so at small steps Newton cannot settle a tip hovering at
    /// its jump-off (measured on the seta at 0.01 m/s: steps shrinking to 1e-11 s without end).
    /// Lagging the whole rate argument instead makes the law's rate part an explicit damper, which
    /// is unstable above `dt ~ 2 m_tip / (N dP/du_dot)` (measured: steps stalling at 0.1 m/s); so
    /// only the jump-off lags, by one step. Between the current and the lagged jump-off the force
    /// is held at its value at the current rate's jump-off.
    Committed,
    /// The current rate, decided on converged states only: within a step an attached tip's force
    /// is the law continued past its jump-off (held at its value at the jump-off, as between the
    /// two jump-offs of `Committed`), so Newton never meets the jump, and a tip lets go when an
    /// accepted state has `u >= u_jump(u_dot)`. Meant for runs that locate releases in time
    /// ([`crate::solve::DynamicSettings::event_time_tol`]: the step in which a tip passes its
    /// jump-off is bisected until it is within the tolerance), where the continued force acts
    /// for at most the tolerance; without location it acts to the end of the step. Unlike the
    /// lagged jump-off of `Committed`, whose event time moves with the step that sees it (a tip
    /// whose rate rises as it nears its jump-off keeps its lagged jump-off one step ahead, so a
    /// bisection never closes on it: measured on the seta at 0.1 m/s, the first release took
    /// 240 attempts), this criterion is a function of the state alone.
    Located,
}

/// The spatula law on the tips of a seta model (see the module docs): an [`Effect`].
#[derive(Debug, Clone)]
pub struct SpatulaTipLaw {
    tips: Vec<TipNode>,
    law: SpatulaLaw,
    group_size: f64,
    attached: Vec<bool>,
    detached_at: Vec<Option<f64>>,
    jump_rate: JumpOffRate,
    /// Per tip: the rate of the last accepted state (0 at the start: the seta starts at rest).
    committed_rate: Vec<f64>,
    /// Tangential stick and slip of the attached tips ([`friction`]), if asked for.
    friction: Option<TipFriction>,
}

impl SpatulaTipLaw {
    /// The law acting on `tips`, each standing for `group_size` = N spatulae (N > 0). All tips
    /// start attached. Fails on a non-positive N, no tips, or a normal dof used twice.
    pub fn new(tips: Vec<TipNode>, law: SpatulaLaw, group_size: f64) -> Result<Self> {
        crate::error::require_positive("tip_law.group_size", group_size, "spatulae per tip")?;
        if tips.is_empty() {
            return Err(Error::invalid(
                "tip_law.tips",
                "[]",
                "needs at least one tip",
            ));
        }
        for (i, t) in tips.iter().enumerate() {
            if tips[..i].iter().any(|s| s.normal_dof == t.normal_dof) {
                return Err(Error::invalid(
                    format!("tip_law.tips[{i}].normal_dof"),
                    t.normal_dof,
                    "each tip needs its own normal dof",
                ));
            }
            if !t.u0.is_finite() {
                return Err(Error::invalid(
                    format!("tip_law.tips[{i}].u0"),
                    t.u0,
                    "must be finite [m]",
                ));
            }
        }
        let n = tips.len();
        Ok(SpatulaTipLaw {
            tips,
            law,
            group_size,
            attached: vec![true; n],
            detached_at: vec![None; n],
            jump_rate: JumpOffRate::Current,
            committed_rate: vec![0.0; n],
            friction: None,
        })
    }

    /// The same law with friction along the substrate ([`friction`]): `tangential_dofs[i]` are
    /// tip `i`'s 1 (planar) or 2 (3-D) tangential dofs. Fails on a bad law (naming
    /// `tip_law.friction.capacity` or `.stiffness`) or dofs that are missing, shared or normal.
    pub fn with_friction(
        mut self,
        law: TipFrictionLaw,
        tangential_dofs: Vec<Vec<usize>>,
    ) -> Result<Self> {
        let normal: Vec<usize> = self.tips.iter().map(|t| t.normal_dof).collect();
        self.friction = Some(TipFriction::new(law, tangential_dofs, &normal)?);
        Ok(self)
    }

    /// The tangential law, if any.
    pub fn friction_law(&self) -> Option<TipFrictionLaw> {
        self.friction.as_ref().map(|f| f.law)
    }

    /// Per tip: the tangential force `N f` [N] at `s` (zero for a detached tip, or without
    /// friction); the structure feels its negative.
    pub fn tangential_forces(&self, s: &State) -> Vec<[f64; 2]> {
        (0..self.tips.len())
            .map(|i| match &self.friction {
                Some(f) if self.attached[i] => {
                    let fv = f.value(i, s.u);
                    [self.group_size * fv.force[0], self.group_size * fv.force[1]]
                }
                _ => [0.0; 2],
            })
            .collect()
    }

    /// Number of attached tips that slipped in the last committed step (0 without friction).
    pub fn slipping_count(&self) -> usize {
        self.friction.as_ref().map_or(0, |f| {
            f.slipping
                .iter()
                .zip(&self.attached)
                .filter(|(&s, &a)| s && a)
                .count()
        })
    }

    /// A handle on the tip friction's record of its last commit (None without friction).
    pub fn friction_meter(&self) -> Option<TipFrictionMeter> {
        self.friction.as_ref().map(|f| f.meter.clone())
    }

    /// Work dissipated by the tips' slip over the committed steps [J] (0 without friction).
    pub fn friction_dissipated(&self) -> f64 {
        self.friction.as_ref().map_or(0.0, |f| f.dissipated)
    }

    /// The same law with the jump-off evaluated at `rate` ([`JumpOffRate`]).
    pub fn with_jump_off_rate(mut self, rate: JumpOffRate) -> Self {
        self.jump_rate = rate;
        self
    }

    /// The jump-off rate in use.
    pub fn jump_off_rate(&self) -> JumpOffRate {
        self.jump_rate
    }

    /// The law of tip `i` (its own attached state not checked) at `s`.
    fn tip_value(&self, i: usize, s: &State) -> LawValue {
        let t = &self.tips[i];
        let (u, v) = (s.u[t.normal_dof] - t.u0, s.v[t.normal_dof]);
        match self.jump_rate {
            JumpOffRate::Current => self.law.eval(u, v),
            JumpOffRate::Committed => {
                let uj = self.law.u_jump(self.committed_rate[i]).0;
                self.law.eval_with_jump_at(u, v, uj)
            }
            JumpOffRate::Located => self.law.eval_with_jump_at(u, v, f64::INFINITY),
        }
    }

    /// Would tip `i` let go if `s` were committed? (Attached, and at or beyond its jump-off: the
    /// one the step was solved with, or for [`JumpOffRate::Located`] the one at the rate of `s`.)
    fn releases(&self, i: usize, s: &State) -> bool {
        if !self.attached[i] {
            return false;
        }
        let t = &self.tips[i];
        let u = s.u[t.normal_dof] - t.u0;
        let u_jump = match self.jump_rate {
            JumpOffRate::Located => self.law.u_jump(s.v[t.normal_dof]).0,
            _ => self.tip_value(i, s).u_jump,
        };
        u >= u_jump
    }

    /// The tips.
    pub fn tips(&self) -> &[TipNode] {
        &self.tips
    }

    /// The law of one spatula.
    pub fn law(&self) -> &SpatulaLaw {
        &self.law
    }

    /// Spatulae per tip N.
    pub fn group_size(&self) -> f64 {
        self.group_size
    }

    /// Per tip: still attached?
    pub fn attached(&self) -> &[bool] {
        &self.attached
    }

    /// Number of attached tips.
    pub fn attached_count(&self) -> usize {
        self.attached.iter().filter(|&&a| a).count()
    }

    /// Per tip: the time of the committed state at which it detached [s].
    pub fn detached_at(&self) -> &[Option<f64>] {
        &self.detached_at
    }

    /// The adhesion force magnitude `N P` [N] of every tip at `s` (0 for a detached tip); the force
    /// on the structure is `-N P n_s`.
    pub fn tip_forces(&self, s: &State) -> Vec<f64> {
        self.tips
            .iter()
            .zip(&self.attached)
            .enumerate()
            .map(|(i, (_, &a))| {
                if a {
                    self.group_size * self.tip_value(i, s).p
                } else {
                    0.0
                }
            })
            .collect()
    }
}

impl Effect for SpatulaTipLaw {
    fn name(&self) -> &str {
        "spatula_tip_law"
    }

    fn connectivity(&self, groups: &mut Vec<Vec<usize>>) {
        groups.extend(self.tips.iter().map(|t| vec![t.normal_dof]));
        if let Some(f) = &self.friction {
            groups.extend(f.dofs.iter().cloned());
        }
    }

    fn assemble(&self, s: &State, r: &mut [f64], mut k: Option<&mut MatrixSink>) -> Result<()> {
        for (i, (t, &a)) in self.tips.iter().zip(&self.attached).enumerate() {
            if !a {
                continue;
            }
            let d = t.normal_dof;
            let lv = self.tip_value(i, s);
            r[d] += self.group_size * lv.p;
            if let Some(k) = k.as_deref_mut() {
                k.add(d, d, self.group_size * (lv.dp_du + s.c_v * lv.dp_dv));
            }
            if let Some(f) = &self.friction {
                let fv = f.value(i, s.u);
                let dofs = &f.dofs[i];
                for (c, &g) in dofs.iter().enumerate() {
                    r[g] += self.group_size * fv.force[c];
                    if let Some(k) = k.as_deref_mut() {
                        for (e, &h) in dofs.iter().enumerate() {
                            k.add(g, h, self.group_size * fv.tangent[c][e]);
                        }
                    }
                }
            }
        }
        Ok(())
    }

    fn dissipation_power(&self, s: &State) -> f64 {
        let normal: f64 = self
            .tips
            .iter()
            .zip(self.tip_forces(s))
            .map(|(t, f)| f * s.v[t.normal_dof])
            .sum();
        let tangential: f64 = match &self.friction {
            Some(f) => self
                .tangential_forces(s)
                .iter()
                .zip(&f.dofs)
                .map(|(force, dofs)| {
                    dofs.iter()
                        .enumerate()
                        .map(|(c, &g)| force[c] * s.v[g])
                        .sum::<f64>()
                })
                .sum(),
            None => 0.0,
        };
        normal + tangential
    }

    fn commit(&mut self, s: &State) {
        if let Some(f) = self.friction.as_mut() {
            for i in 0..self.tips.len() {
                if !self.attached[i] {
                    continue;
                }
                let fv = f.value(i, s.u);
                let da = [
                    fv.anchor[0] - f.anchors[i][0],
                    fv.anchor[1] - f.anchors[i][1],
                ];
                f.dissipated += self.group_size * (fv.force[0] * da[0] + fv.force[1] * da[1]);
                f.anchors[i] = fv.anchor;
                f.slipping[i] = fv.slipping;
            }
            let slipping = (0..self.tips.len())
                .filter(|&i| self.attached[i] && f.slipping[i])
                .count();
            let old = f.meter.read();
            f.meter.write(TipFrictionRecord {
                slipping,
                dissipated: f.dissipated,
                commits: old.commits + 1,
            });
        }
        for i in 0..self.tips.len() {
            if self.releases(i, s) {
                self.attached[i] = false;
                self.detached_at[i] = Some(s.time);
            }
            self.committed_rate[i] = s.v[self.tips[i].normal_dof];
        }
    }

    fn pending_events(&self, s: &State) -> usize {
        (0..self.tips.len())
            .filter(|&i| self.releases(i, s))
            .count()
    }

    fn status(&self) -> Option<String> {
        let sliding = match &self.friction {
            Some(f) => format!(
                ", {} slipping; slip dissipated {:.4e} J",
                self.slipping_count(),
                f.dissipated
            ),
            None => String::new(),
        };
        Some(format!(
            "{} of {} tips attached{sliding}",
            self.attached_count(),
            self.tips.len()
        ))
    }

    fn active_count(&self) -> Option<usize> {
        Some(self.attached_count())
    }
}
