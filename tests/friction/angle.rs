//! The spatula pulled at an angle (`PullOffSettings::pull_angle`), with and without friction.
//!
//! # Frictionless: a pull at an angle is the normal pull, translated
//!
//! Setup: the figures' tape-neck spatula, its shaft end moved at theta = 30 deg to the substrate
//! with v = 0.2 m/s, frictionless. Reference (derived in `reproduce/src/friction.rs`'s caption):
//! without friction nothing resists the tangential part of the motion, which moves the spatula
//! as a rigid translation. A translation changes neither the strain, nor the
//! stiffness-proportional damping force (`c_s K v`, and `K` annihilates it), nor the gap-only
//! adhesion, so the run is the normal pull at `v sin(theta)` = 0.1 m/s plus a translation:
//! `P_max(theta) = sin(theta) P_max,normal`, `u_jump = u_jump,normal / sin(theta)`. The pull's
//! step cap is scaled by `1 / sin(theta)` so that both runs take the same steps in time.
//! What is not the same: the ramp accelerates the spatula tangentially (inertial force of order
//! m a, 1e-17 N here) and the time-step error estimate sees the translation's displacement.
//! Tolerance 2e-3 on both (measured at commit time: see the assertion message).
//!
//! # With friction the tangential reaction is the friction's
//!
//! The same spatula pulled normal to the substrate (theta = 90 deg): without friction the
//! pad slides and the shaft end's horizontal reaction stays below 1 % of P; with the shifted
//! Amontons law (mu = 0.3) the pad is held and the horizontal reaction at P_max is of the order
//! of P (the spatula is bent between the shaft end and the held pad). And a run without
//! `friction` builds no friction effect: its result carries no friction record.
//!
//! # The energy ledger with friction
//!
//! Kinetic + strain (the stick springs' energy included) + adhesion + dissipated (damping and
//! the friction's trapezoidal dissipation) - external work is constant in an exact run. The
//! paper's line load neglects the moment and is not conservative, so the ledger is checked with
//! the consistent moment: over the whole run within 1e-3 of the largest external work without
//! friction and 5e-3 with it (measured at commit time: see the message; the friction adds the
//! trapezoidal rule's error and the kinks of the stick-slip transitions, module docs of
//! `cgcm::adhesion::friction`).

use cgcm::adhesion::friction::{FrictionLaw, SlidingThreshold};
use cgcm::pulloff::{run_pulloff, PullOffSettings};
use cgcm::spatula::geometry::SpatulaGeometry;

#[test]
fn frictionless_pull_at_an_angle_is_the_normal_pull_translated() {
    let g = SpatulaGeometry::tape_neck();
    let normal = PullOffSettings {
        velocity: 0.1,
        stop_at_jump_off: true,
        ..PullOffSettings::default()
    };
    let theta = 30f64.to_radians();
    let angled = PullOffSettings {
        velocity: 0.1 / theta.sin(),
        pull_angle: theta,
        end_displacement: normal.end_displacement / theta.sin(),
        max_displacement_step: normal.max_displacement_step / theta.sin(),
        ..normal.clone()
    };
    let a = run_pulloff(&g, &normal, &mut |_| {}).unwrap();
    let b = run_pulloff(&g, &angled, &mut |_| {}).unwrap();
    assert!(b.friction.is_none() && a.friction.is_none());
    let p = b.analysis.p_max / theta.sin() / a.analysis.p_max - 1.0;
    let u = b.analysis.u_jump * theta.sin() / a.analysis.u_jump - 1.0;
    println!(
        "normal: P_max {:.5e} N, u_jump {:.5e} m; at 30 deg: P_max / sin {:.5e}, u_jump sin {:.5e}; \
         relative differences {p:.2e}, {u:.2e}",
        a.analysis.p_max,
        a.analysis.u_jump,
        b.analysis.p_max / theta.sin(),
        b.analysis.u_jump * theta.sin()
    );
    assert!(p.abs() < 2e-3 && u.abs() < 2e-3, "P {p:e}, u_jump {u:e}");
    // The tangential reaction stays small where the pad slides freely.
    let at = b
        .curve
        .samples
        .iter()
        .find(|s| s.u == b.analysis.u_at_p_max)
        .unwrap();
    assert!(
        at.reaction[0].abs() < 1e-2 * b.analysis.p_max,
        "{:?}",
        at.reaction
    );
}

#[test]
fn friction_holds_the_pad_against_the_tangential_pull() {
    let g = SpatulaGeometry::tape_neck();
    let free = PullOffSettings {
        velocity: 0.1,
        stop_at_jump_off: true,
        ..PullOffSettings::default()
    };
    let held = PullOffSettings {
        friction: Some(FrictionLaw {
            threshold: SlidingThreshold::ShiftedAmontons {
                friction_coefficient: 0.3,
            },
            penalty: 1e19,
        }),
        ..free.clone()
    };
    let a = run_pulloff(&g, &free, &mut |_| {}).unwrap();
    let b = run_pulloff(&g, &held, &mut |_| {}).unwrap();
    let reaction_at_peak = |r: &cgcm::pulloff::PullOffResult| {
        r.curve
            .samples
            .iter()
            .find(|s| s.u == r.analysis.u_at_p_max)
            .unwrap()
            .reaction
    };
    let (ra, rb) = (reaction_at_peak(&a), reaction_at_peak(&b));
    println!(
        "frictionless: P_max {:.4e} N, reaction {ra:?}; mu = 0.3: P_max {:.4e} N, reaction {rb:?}, \
         dissipated {:.3e} J",
        a.analysis.p_max,
        b.analysis.p_max,
        b.friction.unwrap().dissipated
    );
    assert!(a.friction.is_none());
    assert!(ra[0].abs() < 1e-2 * a.analysis.p_max);
    assert!(rb[0].abs() > 0.5 * b.analysis.p_max, "{rb:?}");
    assert!(b.analysis.p_max > a.analysis.p_max);
    let record = b.friction.unwrap();
    assert!(record.dissipated > 0.0 && record.commits > 0, "{record:?}");
    // The energy ledger with the friction's dissipation. With the paper's line load (moment
    // neglected) the model is not conservative and no ledger closes (measured: 4.7e-2 of the
    // external work up to P_max, with and without friction); with the consistent moment it does.
    let consistent = |s: &PullOffSettings| PullOffSettings {
        moment: cgcm::adhesion::MomentTreatment::Consistent,
        ..s.clone()
    };
    let c = run_pulloff(&g, &consistent(&free), &mut |_| {}).unwrap();
    let d = run_pulloff(&g, &consistent(&held), &mut |_| {}).unwrap();
    let share = d.friction.unwrap().dissipated / max_work(&d);
    println!(
        "paper's line load, ledger to P_max: {:.2e} frictionless, {:.2e} with friction; \
         consistent moment: to P_max {:.2e} and {:.2e}, whole run {:.2e} and {:.2e}; \
         friction dissipation / external work {share:.2e}",
        ledger_to_peak(&a),
        ledger_to_peak(&b),
        ledger_to_peak(&c),
        ledger_to_peak(&d),
        whole_run_ledger(&c),
        whole_run_ledger(&d)
    );
    // Sensitive: a ledger that left the friction's dissipation out would miss by `share`.
    assert!(share > 0.1, "{share}");
    assert!(whole_run_ledger(&c) < 1e-3, "{}", whole_run_ledger(&c));
    assert!(whole_run_ledger(&d) < 5e-3, "{}", whole_run_ledger(&d));
}

/// The largest external work of a run [J].
fn max_work(r: &cgcm::pulloff::PullOffResult) -> f64 {
    r.curve
        .samples
        .iter()
        .map(|x| x.energies.external_work.abs())
        .fold(0.0, f64::max)
}

/// Largest |balance - balance after the first step| up to P_max, relative to the largest
/// external work of the run.
fn ledger_to_peak(r: &cgcm::pulloff::PullOffResult) -> f64 {
    let s = &r.curve.samples;
    let w = max_work(r);
    let b1 = s[1].energies.balance();
    s.iter()
        .skip(1)
        .filter(|x| x.u <= r.analysis.u_at_p_max)
        .map(|x| (x.energies.balance() - b1).abs())
        .fold(0.0, f64::max)
        / w
}

/// The integrator's largest balance error over the whole run, relative to the largest external
/// work.
fn whole_run_ledger(r: &cgcm::pulloff::PullOffResult) -> f64 {
    r.stats.max_balance_error / max_work(r)
}

#[test]
fn bad_pull_angle_and_friction_are_named() {
    for angle in [0.0, std::f64::consts::PI, -0.1, f64::NAN] {
        let s = PullOffSettings {
            pull_angle: angle,
            ..PullOffSettings::default()
        };
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("pulloff.pull_angle"), "{e}");
    }
    let s = PullOffSettings {
        friction: Some(FrictionLaw {
            threshold: SlidingThreshold::ShiftedAmontons {
                friction_coefficient: 0.3,
            },
            penalty: -1.0,
        }),
        ..PullOffSettings::default()
    };
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("pulloff.friction.penalty"), "{e}");
}

/// Hard cases with friction stay numerically sound: the fastest and slowest of the paper's
/// velocities at the sweep's extreme pull angles (15 deg drags the pad, 150 deg pulls over it),
/// mu = 0.3, the figure's penalty. Every run must end at jump-off with every sample finite, the
/// pad never through the substrate, and a friction record that committed every accepted step and
/// dissipated work. Measured at commit time (release): P_max 135.7 / 17.5 nN at 1 m/s and 92.3 nN
/// at 15 deg and 0.01 m/s, 1581-7350 steps.
#[test]
fn friction_fast_and_slow_pulls_at_extreme_angles_stay_sound() {
    let g = SpatulaGeometry::tape_neck();
    for (v, deg) in [(1.0, 15.0), (1.0, 150.0), (0.01, 15.0)] {
        let s = PullOffSettings {
            velocity: v,
            pull_angle: f64::to_radians(deg),
            end_displacement: 2000e-9,
            stop_at_jump_off: true,
            friction: Some(FrictionLaw {
                threshold: SlidingThreshold::ShiftedAmontons {
                    friction_coefficient: 0.3,
                },
                penalty: 1e19,
            }),
            ..PullOffSettings::default()
        };
        let r = run_pulloff(&g, &s, &mut |_| {})
            .unwrap_or_else(|e| panic!("v = {v} m/s, {deg} deg: {e}"));
        println!(
            "v = {v} m/s, {deg} deg: P_max {:.4e} N at {:.4e} m, u_jump {:.4e} m, {} steps",
            r.analysis.p_max, r.analysis.u_at_p_max, r.analysis.u_jump, r.stats.steps
        );
        assert!(
            r.analysis.u_jump.is_finite(),
            "v = {v}, {deg} deg: no jump-off"
        );
        for x in &r.curve.samples {
            let e = x.energies;
            assert!(
                [x.time, x.u, x.p, x.reaction[0], x.reaction[1], x.min_gap]
                    .iter()
                    .chain(&[
                        e.kinetic,
                        e.strain,
                        e.adhesion,
                        e.dissipated,
                        e.external_work
                    ])
                    .all(|q| q.is_finite()),
                "v = {v}, {deg} deg: a non-finite sample {x:?}"
            );
            assert!(x.min_gap > 0.0, "v = {v}, {deg} deg: gap {:e}", x.min_gap);
        }
        let f = r.friction.unwrap();
        assert!(f.dissipated > 0.0, "{f:?}");
        assert!(
            f.commits >= r.stats.steps,
            "{} commits for {} steps",
            f.commits,
            r.stats.steps
        );
    }
}
