//! The spatula study's cases: every knob refined on its own from the figures' fidelity, and the
//! `together` ladder.

use super::family::{add_member, Config, Family, StudyCase};
use super::TOLERANCES;
use cgcm::adhesion::LineLoadQuadrature;
use cgcm::geometry::spatula::SpatulaGeometry;
use cgcm::pulloff::{PullOffResult, PullOffSettings};
use cgcm::solve::Integrator;

/// One configuration of the spatula study.
pub type Case = StudyCase<SpatulaGeometry, PullOffSettings>;

impl Config for Case {
    fn config(&self) -> String {
        let g = &self.geometry;
        let s = &self.settings;
        let quad = match s.quadrature {
            LineLoadQuadrature::Gauss { points } => format!("gauss{points}"),
            LineLoadQuadrature::Adaptive {
                points, gap_ratio, ..
            } => format!("adaptive{points}/{gap_ratio}"),
        };
        let integ = match s.dynamics.integrator {
            Integrator::Newmark { .. } => "newmark".to_string(),
            Integrator::GeneralizedAlpha { rho_inf } => format!("ga{rho_inf}"),
        };
        let tol = s
            .dynamics
            .displacement_tol
            .map_or(String::new(), |t| format!(" tol{t:e}"));
        format!(
            "p{}e{}n{}s{} o{} {} step{}nm {}{}",
            g.pad_elements,
            g.pad_end_elements,
            g.neck_elements,
            g.shaft_elements,
            g.order,
            quad,
            s.max_displacement_step * 1e9,
            integ,
            tol
        )
    }
}

pub(crate) fn scaled(n: usize, f: f64) -> usize {
    ((n as f64 * f).round() as usize).max(1)
}

/// The default mesh with every element count (the pad's rounded end's too) scaled by `f` and
/// order `order`.
pub fn mesh(f: f64, order: usize) -> SpatulaGeometry {
    let d = SpatulaGeometry::default();
    SpatulaGeometry {
        pad_elements: scaled(d.pad_elements, f),
        pad_end_elements: scaled(d.pad_end_elements, f),
        neck_elements: scaled(d.neck_elements, f),
        shaft_elements: scaled(d.shaft_elements, f),
        order,
        ..d
    }
}

/// Lagrange order `order` on the default mesh with its element counts scaled by
/// `f x (default order) / order`: at `f = 1` every order has about the default's dofs, so the
/// order families compare orders at equal work.
pub fn mesh_of_order(f: f64, order: usize) -> SpatulaGeometry {
    mesh(
        f * SpatulaGeometry::default().order as f64 / order as f64,
        order,
    )
}

fn adaptive(points: usize, gap_ratio: f64) -> LineLoadQuadrature {
    LineLoadQuadrature::Adaptive {
        points,
        gap_ratio,
        max_subintervals: 64,
    }
}

/// Fixed step of the `together` ladder's level 1 \[m\].
pub const LADDER_STEP: f64 = 0.125e-9;

/// Level `k` of the `together` ladder (level 1 is the default mesh and quadrature with fixed
/// [`LADDER_STEP`] steps).
fn together(v: f64, k: i32) -> (SpatulaGeometry, PullOffSettings) {
    let f = 2f64.powi(k - 1);
    let d = PullOffSettings::default();
    (
        mesh(f, SpatulaGeometry::default().order),
        fixed_steps(PullOffSettings {
            velocity: v,
            max_displacement_step: LADDER_STEP / f,
            quadrature: adaptive(8, 1.0 / f),
            ..d
        }),
    )
}

/// `s` with fixed steps (no error control): every step pulls `s.max_displacement_step`.
fn fixed_steps(mut s: PullOffSettings) -> PullOffSettings {
    s.dynamics.displacement_tol = None;
    s
}

/// Every case of the study at velocity `v` (duplicates merged, the default first).
pub fn cases(v: f64, quick: bool) -> Vec<Case> {
    let base = PullOffSettings {
        velocity: v,
        ..PullOffSettings::default()
    };
    let g0 = SpatulaGeometry::default();
    let pick = |full: &[f64], q: &[f64]| if quick { q.to_vec() } else { full.to_vec() };
    let mut out: Vec<Case> = Vec::new();
    let mut add = |family: Family, param: f64, g: SpatulaGeometry, s: PullOffSettings| {
        add_member(&mut out, v, (family, param), g, s)
    };
    add(Family::Default, 1.0, g0, base.clone());
    for f in pick(&[0.25, 0.5, 1.0, 2.0, 4.0], &[0.5, 1.0, 2.0]) {
        add(Family::Mesh, f, mesh(f, g0.order), base.clone());
    }
    for f in pick(&[0.25, 0.5, 1.0, 2.0, 4.0], &[0.5, 1.0, 2.0]) {
        // The pad with its rounded end: both refined together (the end's 20 nm, narrowing to
        // 5 nm, need their own elements: 5 of them put P_max 0.24 % high, 10 and more agree to
        // 1e-6, figures/accuracy).
        let g = SpatulaGeometry {
            pad_elements: scaled(g0.pad_elements, f),
            pad_end_elements: scaled(g0.pad_end_elements, f),
            ..g0
        };
        add(Family::Pad, g.pad_elements as f64, g, base.clone());
    }
    for f in pick(&[0.25, 0.5, 1.0, 2.0], &[0.5, 1.0, 2.0]) {
        let g = SpatulaGeometry {
            neck_elements: scaled(g0.neck_elements, f),
            shaft_elements: scaled(g0.shaft_elements, f),
            ..g0
        };
        add(
            Family::Shaft,
            scaled(g0.shaft_elements, f) as f64,
            g,
            base.clone(),
        );
    }
    // The orders other than the default's, at the default's dofs and around them (order 1 from
    // there up: it is the least accurate per dof; the higher orders from there down).
    for (family, order) in [
        (Family::Order1, 1),
        (Family::Order2, 2),
        (Family::Order3, 3),
    ] {
        if order == g0.order {
            continue;
        }
        let factors: &[f64] = if order < g0.order {
            &[0.5, 1.0, 2.0, 4.0]
        } else {
            &[0.25, 0.5, 1.0]
        };
        let factors = if quick { &factors[1..3] } else { factors };
        for &f in factors {
            add(family, f, mesh_of_order(f, order), base.clone());
        }
    }
    for p in pick(&[4.0, 6.0, 8.0, 12.0, 16.0], &[4.0, 8.0, 16.0]) {
        let s = PullOffSettings {
            quadrature: LineLoadQuadrature::Gauss { points: p as usize },
            ..base.clone()
        };
        add(Family::Gauss, p, g0, s);
    }
    // 2 points per sub-interval is left out: on the tape-neck spatula its run at 0.1 m/s does not
    // finish within 35 min (the step control grinds at the thin pad), where every other case takes
    // seconds.
    for p in pick(&[3.0, 4.0, 6.0, 8.0, 12.0], &[3.0, 8.0]) {
        let s = PullOffSettings {
            quadrature: adaptive(p as usize, 1.0),
            ..base.clone()
        };
        add(Family::AdaptivePoints, p, g0, s);
    }
    for r in pick(&[4.0, 2.0, 1.0, 0.5, 0.25], &[2.0, 1.0, 0.5]) {
        let s = PullOffSettings {
            quadrature: adaptive(8, r),
            ..base.clone()
        };
        add(Family::GapRatio, r, g0, s);
    }
    let integrators = [
        (Family::NewmarkDt, Integrator::default()),
        (
            Family::Ga09Dt,
            Integrator::GeneralizedAlpha { rho_inf: 0.9 },
        ),
        (
            Family::Ga05Dt,
            Integrator::GeneralizedAlpha { rho_inf: 0.5 },
        ),
    ];
    for (family, integrator) in integrators {
        for step_nm in pick(&[2.0, 1.0, 0.5, 0.25, 0.125], &[1.0, 0.5, 0.25]) {
            let mut s = fixed_steps(PullOffSettings {
                max_displacement_step: step_nm * 1e-9,
                ..base.clone()
            });
            s.dynamics.integrator = integrator;
            add(family, step_nm, g0, s);
        }
    }
    let tols: &[f64] = if quick { &TOLERANCES[..2] } else { &TOLERANCES };
    for &tol in tols {
        let mut s = base.clone();
        s.dynamics.displacement_tol = Some(tol);
        add(Family::Tol, tol, g0, s);
    }
    let levels = if quick { 0..=2 } else { 0..=3 };
    for k in levels {
        let (g, s) = together(v, k);
        add(Family::Together, k as f64, g, s);
    }
    out
}

/// The adhesive peak of a run, `(P_max, u_at_P_max)`: the library's analysis
/// ([`cgcm::pulloff::SpatulaPullOffCurve::analyse`]: the largest reaction up to the release window before
/// jump-off, the whole run if the pad never detached), so the study measures the figures' P_max.
pub fn adhesive_peak(result: &PullOffResult) -> (f64, f64) {
    (result.analysis.p_max, result.analysis.u_at_p_max)
}
