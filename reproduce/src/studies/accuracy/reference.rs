//! The references of the study: Richardson extrapolation from the last three levels of a ladder,
//! and the curve-error grid (see the study's module docs).

use super::family::{Families, Family};

/// A scalar's reference from the last three levels of a ladder (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Extrapolated {
    /// The reference value.
    #[serde(deserialize_with = "nan_from_null")]
    pub value: f64,
    /// The finest level's value.
    #[serde(deserialize_with = "nan_from_null")]
    pub finest: f64,
    /// Observed order (NaN if not asymptotic).
    #[serde(deserialize_with = "nan_from_null")]
    pub order: f64,
    /// Estimated error of the reference value (absolute).
    #[serde(deserialize_with = "nan_from_null")]
    pub error: f64,
    /// Whether the Richardson extrapolation was applied.
    pub extrapolated: bool,
}

/// Richardson extrapolation from `q1, q2, q3` (refinement ratio 2), guarded as in the module docs.
pub fn richardson(q1: f64, q2: f64, q3: f64) -> Extrapolated {
    let (d1, d2) = (q1 - q2, q2 - q3);
    let p = (d1.abs() / d2.abs()).log2();
    if d1 * d2 > 0.0 && (0.5..=8.0).contains(&p) {
        let e = d2 / (2f64.powf(p) - 1.0);
        Extrapolated {
            value: q3 - e,
            finest: q3,
            order: p,
            error: e.abs(),
            extrapolated: true,
        }
    } else {
        Extrapolated {
            value: q3,
            finest: q3,
            order: f64::NAN,
            error: d2.abs(),
            extrapolated: false,
        }
    }
}

/// JSON has no NaN: serde_json writes it as `null`; read `null` back as NaN.
fn nan_from_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    use serde::Deserialize;
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// The reference of one velocity.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Reference {
    /// Velocity [m/s].
    #[serde(deserialize_with = "nan_from_null")]
    pub velocity: f64,
    /// The finest configuration.
    pub config: String,
    /// P_max \[N\].
    pub p_max: Extrapolated,
    /// u_jump \[m\].
    pub u_jump: Extrapolated,
    /// Estimated RMS error of the finest curve relative to P_max.
    #[serde(deserialize_with = "nan_from_null")]
    pub curve_error: f64,
    /// Observed order of the curve norm.
    #[serde(deserialize_with = "nan_from_null")]
    pub curve_order: f64,
}

/// Spacing of the curve-error grid \[m\].
pub const CURVE_GRID: f64 = 0.25e-9;

pub(crate) fn curve_grid(u_end: f64) -> Vec<f64> {
    let n = (u_end / CURVE_GRID).floor() as usize;
    (0..=n).map(|i| i as f64 * CURVE_GRID).collect()
}

pub(crate) fn rms_diff(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}

/// The last three levels of the `together` ladder among `runs` (one velocity's), coarsest first:
/// the levels a [`Reference`] is extrapolated from. `families` gives a run's memberships; `what`
/// names the velocity in the error when the ladder has fewer than three levels.
pub(crate) fn ladder_top<'a, T>(
    runs: &[&'a T],
    families: impl Fn(&T) -> &Families,
    what: &str,
) -> anyhow::Result<[&'a T; 3]> {
    let mut ladder: Vec<(f64, &'a T)> = runs
        .iter()
        .filter_map(|&r| families(r).value(Family::Together).map(|k| (k, r)))
        .collect();
    ladder.sort_by(|a, b| a.0.total_cmp(&b.0));
    let n = ladder.len();
    anyhow::ensure!(
        n >= 3,
        "{what}: the together ladder needs 3 levels, has {n}"
    );
    Ok([ladder[n - 3].1, ladder[n - 2].1, ladder[n - 1].1])
}
