//! Arc-length continuation (`cgcm::solve::continuation`) on a problem with known limit points.
//!
//! The test-local effect `MisesTruss` is the von Mises truss (two linear bars from the supports
//! `(-a, 0)`, `(a, 0)` to the apex at height `h + u_a`, axial stiffness `k_b` each) pushed down
//! through a soft series spring `k_s` whose far end is the control dof `u_c` (node 1, y). The apex's
//! vertical force from the bars is `F(u_a) = 2 k_b (L - L0) y_a / L` (`y_a = h + u_a`,
//! `L = sqrt(a^2 + y_a^2)`), and equilibrium gives, for every apex position, the closed form
//! `P = F(u_a)`, `u_c = u_a + F(u_a) / k_s` (`P` the reaction on the control dof). With
//! `k_s < 2 k_b (L0/a - 1)` the path snaps back: `u_c(u_a)` has a maximum and a minimum, so plain
//! displacement control of `u_c` cannot follow it, while the continuation must. The references
//! (the limit load `min F` and the two turning points of `u_c`) are found by golden-section search on
//! the closed forms, independently of the solver.

use cgcm::model::{dof, Constraint, Effect, EnergyKind, MatrixSink, Model, Motion, State};
use cgcm::solve::{
    continuation, solve_static, ContinuationSettings, Control, LimitKind, NewtonSettings,
    StaticSettings,
};
use nalgebra::Vector2;

const A: f64 = 1.0;
const H: f64 = 0.3;
const KB: f64 = 1.0;
const KS: f64 = 0.02;

#[derive(Debug)]
struct MisesTruss;

fn bar_force(ua: f64) -> (f64, f64) {
    // F and dF/du_a.
    let l0 = (A * A + H * H).sqrt();
    let y = H + ua;
    let l = (A * A + y * y).sqrt();
    let f = 2.0 * KB * (l - l0) * y / l;
    let df = 2.0 * KB * ((y / l).powi(2) + (l - l0) * (1.0 / l - y * y / l.powi(3)));
    (f, df)
}

impl Effect for MisesTruss {
    fn name(&self) -> &str {
        "mises_truss"
    }
    fn connectivity(&self, groups: &mut Vec<Vec<usize>>) {
        groups.push(vec![dof(0, 1), dof(1, 1)]);
    }
    fn assemble(&self, s: &State, r: &mut [f64], k: Option<&mut MatrixSink>) -> cgcm::Result<()> {
        let (ua, uc) = (s.u[dof(0, 1)], s.u[dof(1, 1)]);
        let (f, df) = bar_force(ua);
        r[dof(0, 1)] += f - KS * (uc - ua);
        r[dof(1, 1)] += KS * (uc - ua);
        if let Some(k) = k {
            k.add_block(&[dof(0, 1), dof(1, 1)], &[df + KS, -KS, -KS, KS]);
        }
        Ok(())
    }
    fn energy(&self, s: &State) -> Option<(EnergyKind, f64)> {
        let (ua, uc) = (s.u[dof(0, 1)], s.u[dof(1, 1)]);
        let l0 = (A * A + H * H).sqrt();
        let l = (A * A + (H + ua).powi(2)).sqrt();
        Some((
            EnergyKind::Strain,
            KB * (l - l0).powi(2) + 0.5 * KS * (uc - ua).powi(2),
        ))
    }
}

fn model(control: Motion) -> Model {
    let nodes = vec![Vector2::new(0.0, H), Vector2::new(0.0, H)];
    let mut cons = vec![Constraint {
        dof: dof(1, 1),
        motion: control,
    }];
    for n in 0..2 {
        for c in [0, 2] {
            cons.push(Constraint {
                dof: dof(n, c),
                motion: Motion::Fixed,
            });
        }
    }
    Model::new(nodes, vec![Box::new(MisesTruss)], cons).unwrap()
}

/// Minimiser of `f` on `[a, b]` by golden-section search (to round-off).
fn golden_min(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..200 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if f(c) < f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}

fn settings(ds: f64) -> ContinuationSettings {
    ContinuationSettings {
        initial_arc_length: ds,
        max_arc_length: ds,
        min_arc_length: 1e-12,
        initial_direction: -1.0,
        newton: NewtonSettings {
            rel_tol: 1e-12,
            max_iterations: 20,
            ..NewtonSettings::default()
        },
        ..ContinuationSettings::default()
    }
}

// Goal: the continuation follows the snap-back path of the truss through its limit load and both
// turning points of the control, onto the inverted stable branch.
// Setup: a = 1, h = 0.3, k_b = 1, k_s = 0.02 (snap-back: k_s < 2 k_b (L0/a - 1) = 0.088), pushed
// down from rest with arc length 0.005 until the apex is 2.5 h below its start.
// Reference: closed forms of the module docs; limit load and turning points by golden section.
// Tolerances: every point on the closed-form path to 1e-9 (corrector tolerance 1e-12 times the
// force scale, amplified by 1/k_s); the limit points within 2e-5 (relative to the limit load and
// to the span of the turning points): they are interpolated (Hermite cubic, parabola), with errors
// O(ds^4) and O(ds^3) at ds = 5e-3 (measured 1.4e-6 and 5e-6); the largest sampled value alone errs
// by 3e-5 at this ds.
#[test]
fn mises_truss_snap_back_is_traced_through_its_limit_points() {
    let m = model(Motion::Fixed);
    let u0 = vec![0.0; m.n_dofs()];
    let path = continuation(&m, dof(1, 1), &u0, &settings(5e-3), &mut |p, _| {
        if p.u[dof(0, 1)] < -2.5 * H {
            Control::Stop
        } else {
            Control::Continue
        }
    })
    .unwrap();
    let n = path.points.len();
    eprintln!(
        "{n} points, {} rejected, {} solves, limit points {:?}",
        path.rejected, path.linear_solves, path.limit_points
    );
    assert!(n > 100 && n < 2000, "{n} points");
    for p in &path.points {
        let ua = p.u[dof(0, 1)];
        let (f, _) = bar_force(ua);
        assert!(p.reaction.is_finite() && p.control.is_finite());
        assert!(
            (p.reaction - f).abs() < 1e-9,
            "P off the path at u_a = {ua}"
        );
        assert!(
            (p.control - (ua + f / KS)).abs() < 1e-9,
            "u_c off the path at u_a = {ua}"
        );
    }
    // References.
    let ua_lim = golden_min(|u| bar_force(u).0, -H, 0.0);
    let p_lim = bar_force(ua_lim).0;
    let uc = |u: f64| u + bar_force(u).0 / KS;
    // u_c first reaches a minimum (the push turns back), then a maximum on the way to inversion.
    let ua_min = golden_min(uc, -H, 0.0);
    let ua_max = golden_min(|u| -uc(u), -2.0 * H, -H);
    eprintln!(
        "limit load {p_lim:.6} at u_a = {ua_lim:.5}; u_c turns at {:.5} and {:.5}",
        uc(ua_min),
        uc(ua_max)
    );
    // The first reaction extremum (pushing: P < 0) is the limit load.
    let first = path
        .limit_points
        .iter()
        .find(|l| l.kind == LimitKind::ReactionExtremum)
        .unwrap();
    assert!(
        (first.reaction - p_lim).abs() < 2e-5 * p_lim.abs(),
        "{} vs {p_lim}",
        first.reaction
    );
    // Two turning points of the control, in order: first u_c stops decreasing (turns back up),
    // then it turns down again.
    let turns: Vec<_> = path
        .limit_points
        .iter()
        .filter(|l| l.kind == LimitKind::ControlTurningPoint)
        .collect();
    assert_eq!(turns.len(), 2, "{turns:?}");
    let span = uc(ua_max) - uc(ua_min);
    assert!(
        (turns[0].control - uc(ua_min)).abs() < 2e-5 * span,
        "{} vs {}",
        turns[0].control,
        uc(ua_min)
    );
    assert!(
        (turns[1].control - uc(ua_max)).abs() < 2e-5 * span,
        "{} vs {}",
        turns[1].control,
        uc(ua_max)
    );
    // Reaction extrema: the limit load, then the maximum on the inverted side.
    let extrema = path
        .limit_points
        .iter()
        .filter(|l| l.kind == LimitKind::ReactionExtremum)
        .count();
    assert_eq!(extrema, 2);
    // The end lies on the inverted stable branch (apex below the supports, P < 0 again).
    let last = path.points.last().unwrap();
    assert!(last.u[dof(0, 1)] < -2.0 * H && last.reaction < 0.0);
    assert!(last.tangent_control < 0.0);
}

// Goal: plain displacement control cannot follow the unstable branch (the paper's remark on v = 0):
// load stepping of u_c fails at the first turning point of the control.
// Setup: as above, u_c stepped from 0 to the continuation's end value in 400 equal steps with
// cut-backs down to 1e-9 of the load factor.
// Reference: the turning point u_c,min of the closed form. Tolerance: the failure lies within one
// planned increment (|target| / 400) of it, and every converged state is on a stable branch
// (dF/du_a >= -k_s).
#[test]
fn displacement_control_fails_at_the_turning_point() {
    let target = -2.5 * H + bar_force(-2.5 * H).0 / KS;
    let mut m = model(Motion::Value { value: target });
    let settings = StaticSettings {
        steps: 400,
        min_increment: 1e-9,
        newton: NewtonSettings {
            // Round-off in L - L0 limits the static residual to ~1e-16 at tiny loads.
            rel_tol: 1e-10,
            max_iterations: 50,
            ..NewtonSettings::default()
        },
    };
    let uc = |u: f64| u + bar_force(u).0 / KS;
    let turn = uc(golden_min(uc, -H, 0.0));
    match solve_static(&mut m, None, &settings) {
        Err(cgcm::Error::StepTooSmall { load_factor, .. }) => {
            let at = load_factor * target;
            eprintln!("displacement control stopped at u_c = {at:.5} (turning point {turn:.5})");
            assert!((at - turn).abs() < target.abs() / 400.0, "{at} vs {turn}");
        }
        other => panic!("displacement control passed the snap-back: {other:?}"),
    }
    // The converged states before the failure are stable.
    m = model(Motion::Value { value: turn * 0.99 });
    let path = solve_static(&mut m, None, &settings).unwrap();
    assert!(path
        .steps
        .iter()
        .all(|s| bar_force(s.u[dof(0, 1)]).1 >= -KS));
}

// Goal: bad input to the continuation is an `InvalidInput` naming the field.
#[test]
fn continuation_rejects_bad_input() {
    let m = model(Motion::Fixed);
    let u0 = vec![0.0; m.n_dofs()];
    let free_dof = dof(0, 1);
    let err = continuation(&m, free_dof, &u0, &settings(1e-2), &mut |_, _| {
        Control::Stop
    })
    .unwrap_err();
    assert!(
        matches!(&err, cgcm::Error::InvalidInput { field, .. } if field == "continuation.control_dof"),
        "{err}"
    );
    let mut s = settings(1e-2);
    s.min_arc_length = 1.0;
    let err = continuation(&m, dof(1, 1), &u0, &s, &mut |_, _| Control::Stop).unwrap_err();
    assert!(
        matches!(&err, cgcm::Error::InvalidInput { field, .. } if field == "continuation.min_arc_length"),
        "{err}"
    );
    let err = continuation(&m, dof(1, 1), &u0[1..], &settings(1e-2), &mut |_, _| {
        Control::Stop
    })
    .unwrap_err();
    assert!(matches!(err, cgcm::Error::InvalidInput { .. }), "{err}");
}
