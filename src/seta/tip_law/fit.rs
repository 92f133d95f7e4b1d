//! The data a spatula law is fitted to ([`PullOffCurve`]), its checks, and the least-squares
//! solve both forms use.

use crate::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// One spatula pull-off curve at a constant pull-off velocity (the data of paper Fig. 3a).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PullOffCurve {
    /// Pull-off velocity v [m/s].
    pub velocity: f64,
    /// `(u [m], P [N])` samples, u strictly increasing, `0 <= u <= u_jump`.
    pub points: Vec<(f64, f64)>,
    /// Maximum pull-off force P_max(v) \[N\].
    pub p_max: f64,
    /// Jump-off displacement u_jump(v) \[m\].
    pub u_jump: f64,
}

/// The least-squares solution of `a x = b` by SVD, refusing a rank-deficient design (`field` and
/// `degree` name the setting to lower in the error).
pub(super) fn solve_least_squares(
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

/// The checks of the data that every form makes: per curve a finite velocity, >= 0 (> 0 when
/// `positive_velocity`), distinct from the others; `p_max`, `u_jump` > 0; at least 2 points, finite,
/// inside `[0, u_jump]` and increasing in u; and one positive velocity at least.
pub(super) fn validate_curves(curves: &[PullOffCurve], positive_velocity: bool) -> Result<()> {
    for (ci, c) in curves.iter().enumerate() {
        let f = format!("curves[{ci}]");
        let positive_v = c.velocity.is_finite()
            && if positive_velocity {
                c.velocity > 0.0
            } else {
                c.velocity >= 0.0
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
    if curves.iter().map(|c| c.velocity).fold(0.0, f64::max) <= 0.0 {
        return Err(Error::invalid(
            "curves",
            "all v = 0",
            "needs a positive velocity",
        ));
    }
    Ok(())
}
