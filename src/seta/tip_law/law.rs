//! The spatula law as one type over its forms, its evaluation, fits and fit report.

use super::fit::PullOffCurve;
use super::piecewise::{PiecewiseLaw, PiecewiseSettings};
use super::polynomial::{FitSettings, PolynomialLaw};
use crate::Result;

/// The fitted spatula law `P(u, v)` and `u_jump(v)` for one spatula, in one of its forms (module
/// docs of [`super`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpatulaLaw {
    /// One polynomial in `u` and the velocity variable ([`SpatulaLaw::fit`]).
    Polynomial(PolynomialLaw),
    /// One cubic spline per data velocity, interpolated in `log10 v`
    /// ([`SpatulaLaw::fit_piecewise`]).
    Piecewise(PiecewiseLaw),
}

/// The law and its derivatives at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawValue {
    /// P \[N\] (0 past jump-off).
    pub p: f64,
    /// dP/du [N/m].
    pub dp_du: f64,
    /// dP/du_dot [N s/m].
    pub dp_dv: f64,
    /// u_jump at this rate \[m\].
    pub u_jump: f64,
}

impl SpatulaLaw {
    /// Fit the polynomial form to pull-off curves (module docs). Returns the law and the residuals.
    pub fn fit(curves: &[PullOffCurve], settings: &FitSettings) -> Result<(Self, FitReport)> {
        let law = SpatulaLaw::Polynomial(PolynomialLaw::fit(curves, settings)?);
        let report = FitReport::new(&law, curves);
        Ok((law, report))
    }

    /// Fit the piecewise form (module [`super::piecewise`]) to pull-off curves at two or more
    /// positive velocities. Returns the law and its residuals, as [`SpatulaLaw::fit`].
    pub fn fit_piecewise(
        curves: &[PullOffCurve],
        settings: &PiecewiseSettings,
    ) -> Result<(Self, FitReport)> {
        let law = SpatulaLaw::Piecewise(PiecewiseLaw::fit(curves, settings)?);
        let report = FitReport::new(&law, curves);
        Ok((law, report))
    }

    /// The jump-off displacement u_jump(u_dot) \[m\] and its rate derivative.
    pub fn u_jump(&self, v: f64) -> (f64, f64) {
        match self {
            SpatulaLaw::Polynomial(p) => p.u_jump(v),
            SpatulaLaw::Piecewise(p) => p.u_jump(v),
        }
    }

    /// The law of one spatula at displacement `u` \[m\] and rate `v` [m/s], with its derivatives.
    pub fn eval(&self, u: f64, v: f64) -> LawValue {
        self.eval_cut(u, v, None)
    }

    /// The law at `(u, v)` with its jump-off at `u_jump` \[m\] instead of `u_jump(v)`: `P = 0` for
    /// `u >= u_jump`; below, the law at `(u, v)`, held at its value at `u_jump(v)` where
    /// `u_jump(v) <= u < u_jump` (piecewise form; the polynomial form is continued).
    pub fn eval_with_jump_at(&self, u: f64, v: f64, u_jump: f64) -> LawValue {
        self.eval_cut(u, v, Some(u_jump))
    }

    fn eval_cut(&self, u: f64, v: f64, cut: Option<f64>) -> LawValue {
        match self {
            SpatulaLaw::Polynomial(p) => p.eval(u, v, cut),
            SpatulaLaw::Piecewise(p) => p.eval(u, v, cut),
        }
    }

    /// The rate clamp range `[v_lo, v_max]` [m/s].
    pub fn rate_range(&self) -> (f64, f64) {
        match self {
            SpatulaLaw::Polynomial(p) => p.rate_range(),
            SpatulaLaw::Piecewise(p) => p.rate_range(),
        }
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

    /// The peak displacements u_p of the data curves of a piecewise law (None for the polynomial
    /// form), in increasing velocity order with the velocities: `(v, u_p)`.
    pub fn peak_knots(&self) -> Option<Vec<(f64, f64)>> {
        match self {
            SpatulaLaw::Polynomial(_) => None,
            SpatulaLaw::Piecewise(p) => Some(p.peak_knots()),
        }
    }
}

/// Residuals of the fit for one curve.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CurveResidual {
    /// Velocity [m/s].
    pub velocity: f64,
    /// Number of points.
    pub points: usize,
    /// RMS of `P_fit - P_data` over the points \[N\].
    pub rms: f64,
    /// Max of `|P_fit - P_data|` \[N\].
    pub max_abs: f64,
    /// `rms / P_max` [-].
    pub rms_rel: f64,
    /// `max_abs / P_max` [-].
    pub max_rel: f64,
    /// P_max of the data \[N\].
    pub p_max_data: f64,
    /// P_max of the fitted law \[N\] (sampled, [`SpatulaLaw::peak`]).
    pub p_max_fit: f64,
    /// u_jump of the data \[m\].
    pub u_jump_data: f64,
    /// u_jump of the fitted law \[m\].
    pub u_jump_fit: f64,
}

/// Residuals of the whole fit.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FitReport {
    /// Per curve.
    pub curves: Vec<CurveResidual>,
    /// RMS over all points \[N\].
    pub rms: f64,
    /// Max over all points \[N\].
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
                // the data's own last point may sit at the fitted u_jump: evaluate the law's
                // branch there, just below the jump
                let uj = law.u_jump(c.velocity).0;
                for &(u, p) in &c.points {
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
                let u_jump_fit = uj;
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
