//! The 3-D seta (`cgcm::seta::geometry3d`, `cgcm::seta::pulloff3d`) and the pieces of the 3-D rod
//! dynamics it needs (prescribed motion, effects on translational dofs, the paper's constant
//! Rayleigh damping, the sparse solver), checked against the verified planar seta.
//!
//! The spatula law of every run here is the one `figures/fig5/summary.json` commits (the law
//! fitted to Fig. 3's curves, the same in the planar variant's `figures/fig5/planar`): an input,
//! not a result under test.

use cgcm::model::{Effect, Motion};
use cgcm::rod3d::dynamics::{Dyn3Settings, Extras3, Prescribed3, StiffnessDamping};
use cgcm::rod3d::element::NODE_DOFS;
use cgcm::rod3d::Rod3Dynamics;
use cgcm::seta::geometry::{first_frequency, SetaGeometry, TipSupport};
use cgcm::seta::geometry3d::{calibrate_stalk_diameter3, Fan, Seta3Geometry};
use cgcm::seta::pulloff::{run_seta_pulloff, SetaPullOffSettings, EVENT_DISPLACEMENT_TOL};
use cgcm::seta::pulloff3d::{
    run_seta3_protocol, run_seta3_pulloff, Seta3PullOffSettings, SetaProtocol,
};
use cgcm::seta::tip_law::{SpatulaLaw, SpatulaTipLaw, TipFrictionLaw, TipNode};
use cgcm::solve::{DynamicSettings, Integrator};
use nalgebra::Vector3;

fn fig5_law() -> SpatulaLaw {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/figures/fig5/summary.json");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("fig5 summary")).unwrap();
    serde_json::from_value(j["law"].clone()).expect("the fig5 law")
}

/// The reference tree, coarsely meshed (order 2, 4 stalk elements, 1 per branch) for speed.
fn coarse_tree() -> SetaGeometry {
    SetaGeometry {
        // the planar calibration's stalk diameter (figures/fig5/planar/summary.json: 2.2037 um)
        stalk_diameter: 2.2037e-6,
        stalk_elements: 4,
        branch_elements: 1,
        ..SetaGeometry::reference()
    }
}

// Goal: the 3-D builder with every fan in plane is the planar tree: the same tip and top
// positions, and the same first frequency.
// Setup: the reference tree (calibrated planar stalk diameter), built by `SetaGeometry::build`
// and by `Seta3Geometry::planar(..).build()`; the 3-D reference (fans alternating) for the patch.
// Reference: the planar tree (tests/seta.rs verifies it). omega_1: the planar `first_frequency`
// (its own modal solver) against the 3-D `modes` (dense, nalgebra).
// Tolerance: positions 1e-15 m (both follow the same formulas; 1e-10 of the size); omega_1 1e-8
// relative (two eigensolvers on matrices equal to round-off; measured 9e-10). The 3-D tips must
// cover a patch: spread in z over at least 1 um (measured 5.0 um).
#[test]
fn planar_fans_build_the_planar_tree() {
    let tree = SetaGeometry {
        stalk_diameter: 2.2037335e-6,
        ..SetaGeometry::reference()
    };
    let s2 = tree.build().unwrap();
    let s3 = Seta3Geometry::planar(tree.clone()).build().unwrap();
    assert_eq!(s2.tip_nodes.len(), s3.tip_nodes.len());
    let pairs = std::iter::once((s2.top_node, s3.top_node)).chain(
        s2.tip_nodes
            .iter()
            .copied()
            .zip(s3.tip_nodes.iter().copied()),
    );
    for (a, b) in pairs {
        let (x2, x3) = (s2.mesh.nodes[a], s3.model.reference.x[b]);
        assert!(
            (x2.x - x3.x).abs() < 1e-15 && (x2.y - x3.y).abs() < 1e-15 && x3.z == 0.0,
            "node {a}/{b}: {x2} vs {x3}"
        );
    }
    let w2 = first_frequency(&s2, TipSupport::Free).unwrap();
    let w3 = s3.frequencies(TipSupport::Free, 1).unwrap()[0];
    assert!(
        (w3 / w2 - 1.0).abs() < 1e-8,
        "omega_1: 3-D {w3}, planar {w2}"
    );

    let r = Seta3Geometry {
        tree,
        ..Seta3Geometry::reference()
    }
    .build()
    .unwrap();
    let z: Vec<f64> = r
        .tip_nodes
        .iter()
        .map(|&i| r.model.reference.x[i].z)
        .collect();
    let spread =
        z.iter().cloned().fold(f64::MIN, f64::max) - z.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread > 1e-6, "tips spread {spread:e} m laterally");
    for &i in &r.tip_nodes {
        assert_eq!(r.model.reference.x[i].y, 0.0, "tip {i} on the substrate");
    }
}

// Goal: the 3-D pull-off chain (prescribed motion and its reaction, the tip law through the
// translational view, the paper's constant Rayleigh damping, Newmark with gamma = 0.6, the
// sparse solver, the location of tip releases in time) reproduces the verified planar seta on the
// planar tree, detachments included; and its energy ledger closes.
// Setup: the coarse reference tree, v = 1 m/s, to u = 4 um (the first tips detach near 3 um),
// steps of 20 nm / v; the planar run with Newmark (beta 0.3025, gamma 0.6) and the same step
// (dt_initial = dt_max), so both solve the same discrete problem step by step; once with the
// releases at the end of the step that passes them (`event_displacement_tol = None`), once with
// them located to the default 0.01 nm (the step bisected at each release, 37 bisection steps
// here).
// Reference: the planar seta pull-off (src/seta/pulloff.rs, verified in reproduce/tests).
// Tolerance: P within 1e-6 of P_max at every step without location (both Newton solves stop at
// 1e-9 of their force scales; measured 2.5e-9), 2e-5 with it (measured 4.4e-6, at the first full
// step after a release: the bisection ends in a step of 1e-11 s whose accelerations,
// (u1 - u0 - ...) / (beta dt^2), magnify the round-off of the positions by 1/dt^2, and the 3-D
// rod carries absolute positions (1e-5 m), the planar one displacements); identical steps and
// detachments (tips, times); ledger: |T + U + D + W_eff - W_sup| below 5e-3 of the support's work
// (measured 6.3e-4 without location): the work against the tip forces is booked by the trapezoid
// of the step's end forces, second order while the tips hold but first order across a release,
// where a tip's force N P drops to zero within one step (about N P du_tip / 2 per release, 6
// releases here).
#[test]
fn planar_tree_in_3d_reproduces_the_planar_pulloff() {
    planar_tree_in_3d(None, 1e-6);
}

/// The same with the releases located (the two runs are separate tests, so that they share the
/// cores).
#[test]
fn planar_tree_in_3d_reproduces_the_located_releases() {
    planar_tree_in_3d(Some(EVENT_DISPLACEMENT_TOL), 2e-5);
}

fn planar_tree_in_3d(events: Option<f64>, tol: f64) {
    let law = fig5_law();
    let tree = coarse_tree();
    let (v, end, step) = (1.0, 4e-6, 20e-9);
    let dt = step / v;
    let s2 = SetaPullOffSettings {
        velocity: v,
        end_displacement: end,
        max_displacement_step: step,
        event_displacement_tol: events,
        dynamics: DynamicSettings {
            integrator: Integrator::Newmark {
                beta: 0.3025,
                gamma: 0.6,
            },
            dt_initial: dt,
            dt_max: dt,
            ..SetaPullOffSettings::default().dynamics
        },
        ..SetaPullOffSettings::default()
    };
    let r2 = run_seta_pulloff(&tree, &law, &s2, &mut |_| {}).unwrap();
    let s3 = Seta3PullOffSettings {
        velocity: v,
        end_displacement: end,
        max_displacement_step: step,
        gamma: 0.6,
        event_displacement_tol: events,
        ..Seta3PullOffSettings::default()
    };
    let r3 =
        run_seta3_pulloff(&Seta3Geometry::planar(tree.clone()), &law, &s3, &mut |_| {}).unwrap();
    assert!((r3.omega1 / r2.omega1 - 1.0).abs() < 1e-8);
    let (c2, c3) = (&r2.curve.samples, &r3.curve.samples);
    assert_eq!(c2.len(), c3.len(), "the same steps");
    assert_eq!(r2.stats.event_rejected, r3.stats.event_rejected);
    assert_eq!(r2.stats.events, r3.stats.events);
    assert_eq!(r2.stats.events, r2.curve.detachments.len());
    if events.is_some() {
        assert!(r2.stats.event_rejected > 0, "the releases must be located");
    }
    let p_max = r2.analysis.p_max;
    let mut worst = 0.0f64;
    for (a, b) in c2.iter().zip(c3) {
        assert!((a.time - b.time).abs() < 1e-12 * a.time.max(1e-9));
        worst = worst.max((a.p - b.p).abs() / p_max);
    }
    println!(
        "events {events:?}: P_max {p_max:e} N, {} steps ({} event rejections), {} detachments, \
         worst |dP|/P_max = {worst:e}",
        c2.len(),
        r2.stats.event_rejected,
        r2.curve.detachments.len()
    );
    assert!(worst < tol, "P differs by {worst:e} of P_max");
    assert!(
        !r2.curve.detachments.is_empty(),
        "the run must include releases"
    );
    assert_eq!(r2.curve.detachments.len(), r3.curve.detachments.len());
    for (a, b) in r2.curve.detachments.iter().zip(&r3.curve.detachments) {
        assert_eq!(a.tip, b.tip);
        assert!((a.time - b.time).abs() < 1e-12 * a.time);
    }
    let l = r3.ledger;
    let rel = l.balance().abs() / l.support_work;
    println!("ledger {l:?}: balance / W_sup = {rel:e}");
    assert!(l.support_work > 0.0 && rel < 5e-3, "ledger {l:?}");
}

// Goal: the sparse solver and the dense LU give the same steps (with the tip law, the prescribed
// motion and the paper's damping form).
// Setup: the coarse 3-D reference tree, stalk top clamped and pulled at 1 m/s, tips free but
// loaded by the tip law, 15 steps of 20 ns with both solvers.
// Reference: the dense LU run (nalgebra) for the sparse one (faer / banded).
// Tolerance: positions 1e-12 of the stalk length (two LU factorisations of the same matrices,
// Newton stopped at 1e-10 of the force scale: measured below); reactions 1e-9 relative.
#[test]
fn sparse_and_dense_steps_agree() {
    let law = fig5_law();
    let seta = Seta3Geometry {
        tree: coarse_tree(),
        ..Seta3Geometry::reference()
    }
    .build()
    .unwrap();
    let run = |sparse: bool| {
        let mut model = seta.model.clone();
        model.clamp(seta.top_node);
        let tips = seta
            .tip_nodes
            .iter()
            .map(|&node| TipNode {
                node,
                normal_dof: NODE_DOFS * node + 1,
                u0: 0.0,
            })
            .collect();
        let tip_law = SpatulaTipLaw::new(tips, law.clone(), seta.group_size).unwrap();
        let n = model.n_nodes();
        let settings = Dyn3Settings {
            beta: 0.3025,
            gamma: 0.6,
            dt: 2e-8,
            dt_max: 2e-8,
            beta_k: 4.4e-7, // about the seta's c_s = 2 (0.05) / 2.29e5 s
            stiffness_damping: StiffnessDamping::ReferenceTangent,
            rel_tol: 1e-10,
            ..Dyn3Settings::default()
        };
        let extras = Extras3 {
            prescribed: vec![Prescribed3 {
                dof: NODE_DOFS * seta.top_node + 1,
                // a short ramp, so 15 steps of 20 ns already pull at the full 1 m/s
                motion: Motion::pull_off_ramp(1.0, 1e-7),
            }],
            effects: vec![Box::new(tip_law) as Box<dyn Effect>],
            sparse,
            ..Extras3::default()
        };
        let mut d = Rod3Dynamics::with_extras(
            &model,
            model.reference.clone(),
            vec![Vector3::zeros(); n],
            vec![Vector3::zeros(); n],
            settings,
            extras,
        )
        .unwrap();
        for _ in 0..15 {
            d.step(f64::INFINITY).unwrap();
        }
        (d.state.clone(), d.reaction(NODE_DOFS * seta.top_node + 1))
    };
    let (sd, pd) = run(false);
    let (ss, ps) = run(true);
    let worst =
        sd.x.iter()
            .zip(&ss.x)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
    println!("sparse vs dense: positions {worst:e} m, reactions {pd:e} / {ps:e} N");
    assert!(worst < 1e-12 * 65e-6, "positions differ by {worst:e} m");
    assert!(
        (pd - ps).abs() < 1e-9 * pd.abs(),
        "reactions {pd:e} / {ps:e}"
    );
    assert!(sd.x[seta.top_node].y > seta.model.reference.x[seta.top_node].y);
}

// Goal: the 3-D tree's stalk diameter calibrated to the paper's omega_1 (Sec. 5).
// Setup: the 3-D reference (fans alternating), stalk top clamped, tips free (the planar
// calibration's modal conditions), secant iteration from the literature 4.2 um.
// Reference: omega_1 = 2.29e5 rad/s (paper Sec. 5).
// Tolerance: 1e-4 relative (the iteration's own tolerance), in at most 6 modal analyses.
#[test]
fn calibration_3d_to_paper_first_mode() {
    let c = calibrate_stalk_diameter3(&Seta3Geometry::reference(), 2.29e5, TipSupport::Free, 1e-4)
        .unwrap();
    println!(
        "d_0 = {:.5e} m, omega_1 = {:.6e} rad/s after {} modal analyses",
        c.geometry.tree.stalk_diameter,
        c.omega1,
        c.history.len()
    );
    assert!((c.omega1 / 2.29e5 - 1.0).abs() < 1e-4);
    assert!(c.history.len() <= 6);
    let d = c.geometry.tree.stalk_diameter;
    assert!(d > 1e-6 && d < 4.2e-6, "d_0 = {d:e}");
}

/// The coarse 3-D reference tree at 1 m/s with 20 nm steps, releases located, ending at `end`.
fn coarse_settings(end: f64) -> Seta3PullOffSettings {
    Seta3PullOffSettings {
        velocity: 1.0,
        end_displacement: end,
        max_displacement_step: 20e-9,
        ..Seta3PullOffSettings::default()
    }
}

fn coarse_tree3() -> Seta3Geometry {
    Seta3Geometry {
        tree: coarse_tree(),
        ..Seta3Geometry::reference()
    }
}

// Goal: a protocol without preload and drag is the paper's pull: the velocity path through
// (0, 0), (T_ramp, v) is the velocity ramp.
// Setup: the coarse 3-D tree pulled at up to 1 m/s (ramped over 20 um, so 0.71 m/s at the end) to
// 5 um (releases located), by `run_seta3_pulloff`
// and by `run_seta3_protocol` with no preload, no drag, no friction.
// Reference: the plain pull (tests above check it against the planar seta).
// Tolerance: the same steps and releases; P within 1e-9 of P_max before the first release (the two
// motions are the same formula evaluated in a different order, 1e-16 apart, and Newton stops at
// 1e-9 of the residual); each release within the event tolerance (bisection brackets that
// round-off moves), P_max within 1e-6.
#[test]
fn plain_protocol_is_the_plain_pull() {
    let law = fig5_law();
    // the ramp outlasts the run (the plain pull's steps do not stop at its end; a protocol's do)
    let settings = Seta3PullOffSettings {
        ramp_distance: 20e-6,
        max_displacement_step: 40e-9, // equality, not accuracy, is tested: coarse steps suffice
        ..coarse_settings(5e-6)
    };
    let plain = run_seta3_pulloff(&coarse_tree3(), &law, &settings, &mut |_| {}).unwrap();
    let protocol = SetaProtocol {
        preload: 0.0,
        drag: 0.0,
        leg_velocity: 1.0,
        leg_ramp: 0.1e-6,
    };
    let p = run_seta3_protocol(
        &coarse_tree3(),
        &law,
        None,
        &settings,
        &protocol,
        &mut |_| {},
    )
    .unwrap();
    let (a, b) = (&plain.curve.samples, &p.curve.samples);
    assert_eq!(a.len(), b.len());
    assert_eq!(plain.curve.detachments.len(), p.curve.detachments.len());
    assert!(
        !p.curve.detachments.is_empty(),
        "the run must include releases"
    );
    // before the first release the two runs are the same sums in another order; a release is
    // located by bisection, whose brackets round-off can move within the event tolerance
    let t_first = plain.curve.detachments[0].time;
    let worst = a
        .iter()
        .zip(b)
        .filter(|(x, _)| x.time < t_first)
        .map(|(x, y)| (x.p - y.p).abs())
        .fold(0.0, f64::max)
        / plain.analysis.p_max;
    let dp = (p.analysis.p_max / plain.analysis.p_max - 1.0).abs();
    let du = plain
        .curve
        .detachments
        .iter()
        .zip(&p.curve.detachments)
        .map(|(x, y)| (x.u - y.u).abs())
        .fold(0.0, f64::max);
    println!(
        "plain protocol vs pull: {} steps, {} releases, before the first release |dP| / P_max = \
         {worst:e}; P_max {dp:e}; releases {du:e} m apart",
        a.len(),
        p.curve.detachments.len()
    );
    assert!(worst < 1e-9, "{worst:e}");
    assert!(dp < 1e-6, "P_max differs by {dp:e}");
    assert!(du <= EVENT_DISPLACEMENT_TOL, "releases {du:e} m apart");
    // the protocol record: the normal force is the pull-off force, the top does not move along x
    // (its shear reaction is the clamp's: the tree is not symmetric)
    for (s, q) in p.protocol.iter().zip(b) {
        assert_eq!(s.normal, q.p);
        assert_eq!(s.u_x, 0.0);
    }
}

// Goal: the preload-drag-pull protocol with friction at the tips: a seta dragged along the
// substrate far enough that every tip slides carries the tips' summed capacity as shear; without
// friction it carries none; the energy ledger closes with the friction's work in it.
// Setup: the coarse 3-D tree, a preload of 0.2 um and a drag of 4 um at 0.1 m/s with 0.1 um
// ramps, a pull to 0.3 um (0.1 um ramp); the tip law of Fig. 5 along the normal and, for the friction run, a
// small capacity T = 1 nN per spatula (k = 3 N/m), so all 16 tips of 32 spatulae slip early in
// the drag.
// Reference: in steady sliding at constant speed the seta translates rigidly under the sliding
// tips, so inertia (no acceleration) and the stiffness-proportional damping (C v = c_s K_el,0 v,
// zero for a rigid translation) vanish and the shear is 16 x 32 x T = 0.512 uN.
// Tolerance: 1 % of it at the end of the steady drag (before the leg's ramp-down: the seta's
// transients after the last tip starts to slide decay at the 5 % modal damping; measured below);
// frictionless shear below 1 % of it; ledger |balance| / W_sup < 5e-3 (the other runs' bound; the
// frictionless run with the trapezoidal rule, gamma = 1/2, see there).
#[test]
fn drag_with_tip_friction_carries_the_tips_capacity() {
    let law = fig5_law();
    let settings = Seta3PullOffSettings {
        velocity: 0.1,
        ramp_distance: 0.1e-6,
        end_displacement: 0.3e-6,
        ..Seta3PullOffSettings::default()
    };
    let protocol = SetaProtocol {
        preload: 0.2e-6,
        drag: 4e-6,
        leg_velocity: 0.1,
        leg_ramp: 0.1e-6,
    };
    let friction = TipFrictionLaw {
        capacity: 1e-9,
        stiffness: 3.0,
    };
    let ([_, _], [t_preload, t_drag], _) = protocol.motions(&settings).unwrap();
    let t_steady = t_drag - protocol.leg_ramp / protocol.leg_velocity;
    let steady = |r: &cgcm::seta::pulloff3d::Seta3PullOffResult| {
        *r.protocol
            .iter()
            .rev()
            .find(|s| s.time <= t_steady * (1.0 + 1e-9))
            .unwrap()
    };
    let with = run_seta3_protocol(
        &coarse_tree3(),
        &law,
        Some(friction),
        &settings,
        &protocol,
        &mut |_| {},
    )
    .unwrap();
    // the frictionless run with the trapezoidal rule: its work is small and mostly kinetic, and
    // Newmark's gamma = 0.6 dissipates 5.5 % of it numerically (measured), outside the ledger
    let trapezoidal = Seta3PullOffSettings {
        gamma: 0.5,
        ..settings.clone()
    };
    let without = run_seta3_protocol(
        &coarse_tree3(),
        &law,
        None,
        &trapezoidal,
        &protocol,
        &mut |_| {},
    )
    .unwrap();
    let capacity = 16.0 * 32.0 * friction.capacity;
    let (s, s0) = (steady(&with), steady(&without));
    for q in with.protocol.iter().step_by(10) {
        println!(
            "t {:e} u_x {:e} shear {:e} slipping {}",
            q.time, q.u_x, q.shear, q.slipping
        );
    }
    println!(
        "steady drag at t = {:e} s (u_x = {:e} m): shear {:e} N with friction ({} slipping), {:e} N without; capacity {capacity:e} N",
        s.time, s.u_x, s.shear, s.slipping, s0.shear
    );
    assert_eq!(s.slipping, 16);
    assert!((s.shear / capacity - 1.0).abs() < 1e-2, "{:e}", s.shear);
    assert!(s0.shear.abs() < 1e-2 * capacity, "{:e}", s0.shear);
    // the top has dragged about drag - ramp / 2 by then (the last step ends within one step of it)
    assert!(
        (s.u_x + protocol.drag - protocol.leg_ramp / 2.0).abs()
            <= settings.max_displacement_step * 1.001,
        "u_x {:e}",
        s.u_x
    );
    // the preload pushes: the normal force is negative at its end
    let pre = with
        .protocol
        .iter()
        .rev()
        .find(|q| q.time <= t_preload * (1.0 + 1e-9))
        .unwrap();
    assert!(pre.normal < 0.0 && (pre.u_y + protocol.preload).abs() < 1e-12);
    assert!(with.protocol.last().unwrap().slip_dissipated > 0.0);
    for r in [&with, &without] {
        let l = r.ledger;
        let rel = l.balance().abs() / l.support_work.abs();
        println!("ledger {l:?}: |balance| / W_sup = {rel:e}");
        assert!(rel < 5e-3, "ledger {l:?}");
    }
}

// Goal: the protocol's motions are the legs it declares, and bad protocols or velocity paths are
// refused naming the field.
// Setup: preload 0.5 um, drag 5 um at 0.1 m/s with 0.25 um ramps, the pull at 0.1 m/s (10 um ramp)
// to 32 um.
// Reference: each leg's distance (trapezoidal velocity: d = v_l (T - t_r)); the pull's height
// -preload + v t_ramp / 2 + v (t - t_2 - t_ramp) after its ramp.
// Tolerance: 1e-12 m on distances of um (a few sums of products).
#[test]
fn protocol_motions_and_errors() {
    let settings = Seta3PullOffSettings::default();
    let p = SetaProtocol {
        preload: 0.5e-6,
        drag: 5e-6,
        leg_velocity: 0.1,
        leg_ramp: 0.25e-6,
    };
    let ([x, y], [t1, t2], t_end) = p.motions(&settings).unwrap();
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(close(y.at_time(t1).0, -p.preload) && y.at_time(t1).1 == 0.0);
    assert!(close(y.at_time(t2).0, -p.preload) && close(x.at_time(t1).0, 0.0));
    assert!(close(x.at_time(t2).0, -p.drag) && x.at_time(t2).1 == 0.0);
    assert!(close(x.at_time(t_end).0, -p.drag));
    assert!(close(y.at_time(t_end).0, settings.end_displacement));
    assert!(close(y.at_time(t_end).1, settings.velocity));
    // leg speeds and the pull's speed are reached
    assert!(close(y.at_time(0.5 * t1).1, -p.leg_velocity));
    assert!(close(x.at_time(0.5 * (t1 + t2)).1, -p.leg_velocity));
    let bad = |q: SetaProtocol| q.motions(&settings).unwrap_err().to_string();
    let e = bad(SetaProtocol {
        preload: -1e-6,
        ..p
    });
    assert!(e.contains("`seta_protocol.preload`"), "{e}");
    let e = bad(SetaProtocol { drag: 0.1e-6, ..p });
    assert!(
        e.contains("`seta_protocol.drag`") && e.contains("leg_ramp"),
        "{e}"
    );
    let e = bad(SetaProtocol {
        leg_velocity: 0.0,
        ..p
    });
    assert!(e.contains("`seta_protocol.leg_velocity`"), "{e}");
    let e = Motion::velocity_path(&[(0.0, 0.0), (1e-6, 1.0), (1e-6, 2.0)])
        .unwrap_err()
        .to_string();
    assert!(e.contains("`velocity_path.knots[2]`"), "{e}");
    let e = Motion::velocity_path(&[(1e-6, 0.0)])
        .unwrap_err()
        .to_string();
    assert!(e.contains("`velocity_path.knots[0]`"), "{e}");
    let e = Motion::velocity_path(&[]).unwrap_err().to_string();
    assert!(e.contains("`velocity_path.knots`"), "{e}");
}

// Goal: bad input names the field, its value and the rule.
#[test]
fn bad_input_is_named() {
    let mut g = Seta3Geometry::reference();
    g.fans = vec![Fan::InPlane];
    let e = g.build().unwrap_err().to_string();
    assert!(
        e.contains("seta3.fans") && e.contains("one fan plane per level"),
        "{e}"
    );

    let s = Seta3PullOffSettings {
        gamma: 0.4,
        ..Seta3PullOffSettings::default()
    };
    let e = s.validate().unwrap_err().to_string();
    assert!(
        e.contains("seta3_pulloff.gamma") && e.contains("0.4"),
        "{e}"
    );

    let seta = Seta3Geometry {
        tree: coarse_tree(),
        ..Seta3Geometry::reference()
    }
    .build()
    .unwrap();
    let mut model = seta.model.clone();
    model.clamp(seta.top_node);
    let n = model.n_nodes();
    let zeros = vec![Vector3::zeros(); n];
    // a prescribed rotation dof
    let extras = Extras3 {
        prescribed: vec![Prescribed3 {
            dof: NODE_DOFS * seta.top_node + 4,
            motion: Motion::pull_off_ramp(1.0, 1e-7),
        }],
        ..Extras3::default()
    };
    let e = Rod3Dynamics::with_extras(
        &model,
        model.reference.clone(),
        zeros.clone(),
        zeros.clone(),
        Dyn3Settings::default(),
        extras,
    )
    .err()
    .expect("a rotation dof cannot be prescribed")
    .to_string();
    assert!(
        e.contains("prescribed[0].dof") && e.contains("translational"),
        "{e}"
    );
    // an effect on a rotation dof
    let tips = vec![TipNode {
        node: seta.tip_nodes[0],
        normal_dof: NODE_DOFS * seta.tip_nodes[0] + 5,
        u0: 0.0,
    }];
    let tip_law = SpatulaTipLaw::new(tips, fig5_law(), 1.0).unwrap();
    let extras = Extras3 {
        effects: vec![Box::new(tip_law) as Box<dyn Effect>],
        ..Extras3::default()
    };
    let e = Rod3Dynamics::with_extras(
        &model,
        model.reference.clone(),
        zeros.clone(),
        zeros,
        Dyn3Settings::default(),
        extras,
    )
    .err()
    .expect("an effect on a rotation dof is refused")
    .to_string();
    assert!(
        e.contains("effects.connectivity") && e.contains("translational"),
        "{e}"
    );
}
