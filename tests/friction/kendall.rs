//! Peeling a thin strip off the substrate: Kendall's equation with the elastic term, for the
//! frictionless (sliding) strip and for the strip held by friction (stuck far from the front).
//!
//! # Setup
//!
//! A strip (`L` = 60 nm, w = 50 nm, thickness h, the paper's material E = 2 GPa, quadratic
//! elements) lies on the substrate, lower face at g0 = 15^(-1/6) r0, with the normal line load
//! (paper eq. 10-13, consistent moment, so without friction the model is conservative). Its end
//! x = L is pulled by static displacement control along a fixed direction (rotation free, so no
//! end moment) until a length p = 30 nm has peeled; the direction is the steady arm's end
//! displacement for the peel angle theta predicted by the sliding force below, so the measured
//! arm angle phi = atan2(R_y, R_x) of the end reaction R ends near theta (the tests use the
//! measured phi and F = |R| in the closed forms). The detached arm carries no distributed load
//! and no end moment, so far from the front it is straight and its tension is F along phi.
//!
//! Δγ is the strip's work of adhesion per reference area, `Δγ = -min_g [W(g) - W(g + h)]` with
//! the half-space energy `W` of docs/physics.md Sec. 2: the section's energy per area at rest
//! (paper eq. 10-13, cos α = 1, both faces) against the arm's, which is 0 beyond the cutoff. For
//! h = 0.5 nm, Δγ = 26.0198 mJ/m² at the rest gap 0.256399 nm (the half-space value
//! A_H/(16 π g0²) = 30.6648 mJ/m² less the far face's share). The line load and its energy are per reference length, so Δγ is per
//! reference area also where the strip is stretched (a stretched attached strip gains no
//! adhesion).
//!
//! # The closed forms
//!
//! The rod's axial force is N = EA Γ1, Γ1 = stretch − 1, A = w h, and its strain energy per
//! reference length EA Γ1²/2: exactly the linear spring of Kendall's derivation (Kendall 1975,
//! "Thin-film peeling — the elastic term", J. Phys. D 8:1449), at any strain. The arm's strain
//! is ε = F/(E w h).
//!
//! **Frictionless, far end held in x** (the anchor at x = 0 takes the horizontal force; the
//! adhesion acts along the substrate normal only, so the attached part carries the uniform
//! tension F cos θ and strain ε_a = F cos θ/(E w h)). With a attached and b peeled reference
//! length (a + b fixed), the load point's displacement along the force is
//! a(1 + ε_a) cos θ + b(1 + ε); at fixed F the potential energy is
//!
//! ```text
//! Π = (EA/2)(a ε_a² + b ε²) − F [a (1 + ε_a) cos θ + b (1 + ε)] − w Δγ a,
//! ```
//!
//! and the steady front is where −∂Π/∂b = 0 (the peel zone's bending and adhesion energy travel
//! with the front and do not change with b):
//!
//! ```text
//! F(1 + ε) − F cos θ (1 + ε_a) − (EA/2)(ε² − ε_a²) = w Δγ
//!   =>  F (1 − cos θ) + F² sin²θ / (2 E w h) = w Δγ          (sliding)
//! ```
//!
//! Kendall's complete equation for the stuck strip, F(1 − cos θ) + F²/(2 E w h) = w Δγ, is the
//! same balance with ε_a = 0. The two agree at 90°; at 30° and 45° the sliding strip needs a
//! larger force.
//!
//! **Held by friction** (shifted Amontons, μ = 0.3, penalty 1e18 Pa/m, no anchor; the attached
//! part far from the front does not move, ε_a = 0). Per peeled reference length the load point
//! moves (1 + ε) − cos θ along F, the arm gains EA ε²/2 and the adhesion loses w Δγ, so the
//! steady energy balance is exact:
//!
//! ```text
//! F (1 − cos θ) + F² / (2 E w h) = w Δγ + D',
//! ```
//!
//! D' the friction's dissipation per peeled length (the effect's `FrictionMeter`, trapezoidal
//! dissipation, measured as its increase over the second half of the peel divided by p/2, the
//! front taken to advance with the load factor; the spring energy travels with the front). Kendall's stuck equation assumes
//! D' = 0: that the tangential bond gives its energy to the fracture. In this model it cannot,
//! and D' has a part that no friction law removes: ahead of the front the tension drops from
//! N0 = F cos θ to 0 by the tangential traction t = EA u'' (the flat attached part is a bar;
//! u the strip's displacement
//! relative to the substrate, ξ the distance ahead of the front), and a material point that
//! passes through this zone takes up the work ∫ t du = ∫ EA u'' u' dξ = N0²/(2EA) from the
//! traction, whatever the traction law, which the friction dissipates when the point lifts off
//! (its threshold drops to 0 at g_max, so its spring force is released by slip). With
//! D' = F² cos²θ/(2 E w h) the balance above is exactly the **sliding** equation: in this model
//! a strip held by friction peels at the frictionless strip's force, plus the slip that the
//! face's rotation at the front forces while the face is still in contact (of order μ |T_min|
//! times a slip of order h per peeled length, so it vanishes as μ h → 0).
//!
//! # What the tests check (numbers measured at commit time)
//!
//! Residuals are relative to w Δγ, at the measured F and phi, h = 0.5 nm unless stated; the
//! times are one thread of the optimized test profile on the shared 2-core machine.
//!
//! - `frictionless_strip_peels_at_the_sliding_force` (240 elements, 0.25 nm): the sliding
//!   equation at phi = 30.06°, 45.26°, 91.44° to −2.8e-5, −4.3e-5, +7.3e-5 (`TOL_SLIDING` 1e-4);
//!   Kendall's stuck equation at the same force misses by +0.403 and +0.064 at 30° and 45°
//!   (the predicted F² cos²phi/(2 E w h) / (w Δγ)), so the test tells the two apart; at 90°
//!   they coincide. Strains 0.167, 0.082, 0.025. About 16 s, 11 s of it the 90° peel.
//! - `sliding_force_converges_under_refinement` (ignored, ~70 s): 120 / 240 / 480 elements:
//!   30°: +2.0e-4, −2.8e-5, −2.4e-5; 45°: −5.7e-4, −4.3e-5, −2.4e-5; 90°: +8.5e-3, +7.3e-5,
//!   −2.4e-5. The error falls by 7-100x per halving (the peel zone is under-resolved by 0.5 nm
//!   elements, not in the asymptotic range) to a floor of −2.4e-5, the same at the three
//!   angles and at 240 and 480 elements at 30°, so it is not the mesh. Its origin is not
//!   identified: without the law's cutoff (40 r0) the 240-element residuals are −2.2e-5,
//!   −2.7e-5, +9.2e-5, so the cutoff is not it either.
//! - `strip_held_by_friction_dissipates_the_shear_lag_energy` (240 elements): phi = 31.03°,
//!   45.88°, 91.47°; the balance with the measured D' (over the second half of the peel) to
//!   +1.2e-2, +1.1e-3, +2.2e-3 (`TOL_BALANCE` 2e-2: at 30° D' and F still drift over the
//!   averaging stretch); D' / [(F cos phi)²/(2 E w h)] = 1.063 and 1.78 at 30° and 45° (at
//!   least 0.95 asserted; the excess over 1 is the face slip); the force above the sliding
//!   equation's by +3.6e-2, +5.2e-2, +3.1e-2 (`TOL_FACE_SLIP` 6e-2); Kendall's stuck
//!   equation, D' = 0, missed by +0.41 at 30° (more than 0.25 asserted). About 16 s.
//! - `friction_excess_shrinks_with_the_thickness` (ignored, ~70 s): the excess over the
//!   sliding equation at h = 1, 0.5, 0.25 nm: 30°: 7.5e-2, 3.6e-2, 1.5e-2 (rates 1.06, 1.26 in
//!   h); 90°: 5.3e-2, 3.1e-2, 1.6e-2 (rates 0.78, 0.92); D' at 90° (no shear lag there) 5.2e-2,
//!   2.8e-2, 1.2e-2 of w Δγ. At 30° and h = 0.25 nm D'/shear-lag = 1.003.
//!
//! So the model reproduces the frictionless strip's equation to 2.4e-5, and the held strip
//! obeys Kendall's complete equation only with the friction's loss D' on its right: its force
//! tends to the frictionless strip's as μ h → 0, not to the force of Kendall's stuck equation,
//! which is 22 % lower at 30° (F/w = 0.131 against 0.168 N/m at h = 0.5 nm, from the two
//! equations at exactly 30°).
//! Kendall's stuck force needs a tangential bond whose energy goes to the fracture, which
//! this friction model (normal adhesion and friction separate, the threshold vanishing at
//! lift-off) does not have.

use super::common::*;
use cgcm::adhesion::friction::{FrictionMeter, SlidingThreshold};
use cgcm::adhesion::MomentTreatment;
use cgcm::model::{dof, Constraint, Effect, Model, Motion};
use cgcm::solve::statics::{load_steps, LoadStep, StaticObserver};
use cgcm::solve::{Control, StaticSettings};
use nalgebra::Vector2;

/// Work of adhesion per reference area of a strip of thickness `h`: `-min_g [W(g) - W(g + h)]`
/// (module docs), by golden-section search on [0.2, 0.35] nm (200 steps: to round-off).
fn work_of_adhesion(h: f64) -> f64 {
    let e = |g: f64| LAW.energy_per_area(g) - LAW.energy_per_area(g + h);
    let (mut a, mut b) = (0.2 * NM, 0.35 * NM);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..200 {
        let c = b - r * (b - a);
        let d = a + r * (b - a);
        if e(c) < e(d) {
            b = d;
        } else {
            a = c;
        }
    }
    -e(0.5 * (a + b))
}

struct Record {
    meter: Option<FrictionMeter>,
    end: usize,
    /// (load factor, reaction x, reaction y, dissipated) per accepted step.
    steps: Vec<(f64, f64, f64, f64)>,
    rejected: usize,
}

impl StaticObserver for Record {
    fn step(&mut self, s: LoadStep, _model: &Model, _u: &[f64], r: &[f64]) -> Control {
        self.rejected += s.rejected;
        let d = self.meter.as_ref().map_or(0.0, |m| m.read().dissipated);
        self.steps
            .push((s.load_factor, r[dof(self.end, 0)], r[dof(self.end, 1)], d));
        Control::Continue
    }
}

struct Peel {
    /// Dissipation per peeled length over the second half of the peel [N].
    dissipation_rate: f64,
    force: f64,
    angle: f64,
    steps: usize,
    rejected: usize,
    seconds: f64,
}

#[derive(Clone, Copy)]
struct Setup {
    theta: f64,
    h: f64,
    w: f64,
    length: f64,
    peel: f64,
    elements: usize,
    steps: usize,
    /// None: frictionless, far end's x fixed.
    friction: Option<(SlidingThreshold, f64)>,
}

fn peel(s: Setup) -> Peel {
    let Setup {
        theta,
        h,
        w,
        length: l,
        peel: p,
        elements,
        steps,
        friction: fr,
    } = s;
    let mesh = strip_mesh(l, elements, 2, LAW.zero_traction_gap() + 0.5 * h, w, h);
    let els = adhesive_elements(&mesh);
    let mut effects: Vec<Box<dyn Effect>> = vec![
        Box::new(mesh.elastic_rod()),
        Box::new(adhesion(els.clone(), MomentTreatment::Consistent)),
    ];
    let mut meter: Option<FrictionMeter> = None;
    if let Some((th, pen)) = fr {
        let f = friction(els, th, pen, 4);
        meter = Some(f.meter());
        effects.push(Box::new(f));
    }
    let e = MATERIAL.youngs_modulus;
    let dg = work_of_adhesion(h);
    // The sliding equation's force (fixed point), only to aim the pull direction (module docs);
    // the stuck strip's attached part does not stretch (eps_a = 0).
    let (c, sn) = (theta.cos(), theta.sin());
    let mut f = w * dg / (1.0 - c);
    for _ in 0..100 {
        f = w * dg / (1.0 - c + f * sn * sn / (2.0 * e * w * h));
    }
    let eps = f / (e * w * h);
    let eps_a = if fr.is_some() {
        0.0
    } else {
        f * c / (e * w * h)
    };
    let a = l - p;
    let d = Vector2::new(a * eps_a - p + p * (1.0 + eps) * c, p * (1.0 + eps) * sn);
    let end = mesh.node_near(Vector2::new(l, 0.0));
    let mut cons = vec![
        Constraint {
            dof: dof(end, 0),
            motion: Motion::Value { value: d.x },
        },
        Constraint {
            dof: dof(end, 1),
            motion: Motion::Value { value: d.y },
        },
    ];
    if fr.is_none() {
        let start = mesh.node_near(Vector2::new(0.0, 0.0));
        cons.push(Constraint {
            dof: dof(start, 0),
            motion: Motion::Fixed,
        });
    }
    let mut model = Model::new(mesh.nodes.clone(), effects, cons).unwrap();
    let mut settings = StaticSettings {
        steps,
        ..StaticSettings::default()
    };
    // Newton may need many iterations when the front jumps an element; its steps are capped at
    // 0.05 nm (an eighth of r0) so that it does not overshoot into the repulsion.
    settings.newton.max_iterations = 100;
    settings.newton.max_increment = Some(0.05 * NM);
    settings.min_increment = 1e-9;
    let t0 = std::time::Instant::now();
    let mut rec = Record {
        meter,
        end,
        steps: Vec::new(),
        rejected: 0,
    };
    load_steps(&mut model, None, &settings, &mut rec).unwrap();
    let last = *rec.steps.last().unwrap();
    let mid = *rec.steps.iter().find(|s| s.0 >= 0.5).unwrap();
    let (rx, ry) = (last.1, last.2);
    Peel {
        dissipation_rate: (last.3 - mid.3) / ((last.0 - mid.0) * p),
        force: rx.hypot(ry),
        angle: ry.atan2(rx),
        steps: rec.steps.len(),
        rejected: rec.rejected,
        seconds: t0.elapsed().as_secs_f64(),
    }
}

/// Δγ at h = 0.5 nm [J/m^2] (`work_of_adhesion_of_the_thin_strip`).
const DG05: f64 = 2.601978e-2;
/// Sliding residual tolerance (measured: see the module docs).
const TOL_SLIDING: f64 = 1e-4;
/// Energy balance with the dissipation rate (measured: see the module docs).
const TOL_BALANCE: f64 = 2e-2;
/// Face-slip excess of the held strip over the sliding equation at h = 0.5 nm.
const TOL_FACE_SLIP: f64 = 6e-2;

/// Strip length, width, peeled length, default thickness (module docs).
const L: f64 = 60.0 * NM;
const W: f64 = 50.0 * NM;
const P: f64 = 30.0 * NM;
const H: f64 = 0.5 * NM;
/// Load steps over the peel (0.25 nm of peel per step; more are cut back when Newton fails).
const STEPS: usize = 120;

/// The held-by-friction law of the module docs: shifted Amontons, mu = 0.3, 1e18 Pa/m.
fn held() -> Option<(SlidingThreshold, f64)> {
    Some((
        SlidingThreshold::ShiftedAmontons {
            friction_coefficient: 0.3,
        },
        1e18,
    ))
}

/// Residuals at the measured force and angle, relative to w Δγ: (Kendall stuck, sliding,
/// Kendall stuck with the friction's dissipation rate D', D' / (F cos phi)^2/(2 E w h)).
fn residuals(r: &Peel, h: f64) -> (f64, f64, f64, f64) {
    let (e, wdg) = (MATERIAL.youngs_modulus, W * work_of_adhesion(h));
    let (f, c) = (r.force, r.angle.cos());
    let stretch = f * f / (2.0 * e * W * h);
    let stuck = (f * (1.0 - c) + stretch) / wdg - 1.0;
    let sliding = (f * (1.0 - c) + stretch * (1.0 - c * c)) / wdg - 1.0;
    let with_d = (f * (1.0 - c) + stretch - r.dissipation_rate) / wdg - 1.0;
    (
        stuck,
        sliding,
        with_d,
        r.dissipation_rate / (stretch * c * c),
    )
}

fn run(theta_deg: f64, h: f64, elements: usize, friction: Option<(SlidingThreshold, f64)>) -> Peel {
    let r = peel(Setup {
        theta: theta_deg.to_radians(),
        h,
        w: W,
        length: L,
        peel: P,
        elements,
        steps: STEPS,
        friction,
    });
    let (stuck, sliding, with_d, lag) = residuals(&r, h);
    println!(
        "theta {theta_deg} h {:.2} nm, {elements} el., {}: phi {:.3} deg, F/w {:.5} N/m, strain \
         {:.4}; Kendall stuck {stuck:+.3e}, sliding {sliding:+.3e}, stuck + D' {with_d:+.3e}, \
         D'/(w dg) {:.4e}, D'/shear-lag {lag:.4}  [{} steps, {} cut back, {:.1} s]",
        h / NM,
        if friction.is_some() {
            "friction"
        } else {
            "frictionless"
        },
        r.angle.to_degrees(),
        r.force / W,
        r.force / (MATERIAL.youngs_modulus * W * h),
        r.dissipation_rate / (W * work_of_adhesion(h)),
        r.steps,
        r.rejected,
        r.seconds
    );
    r
}

/// Δγ: at h -> infinity the half-space value `A_H/(16 pi g0^2)` = 30.6648 mJ/m^2 (docs/physics.md
/// Sec. 2); at h = 0.5 nm `DG05`, checked independently: the rest gap of the section solves
/// `T(g) = T(g + h)` (bisection on `common::traction_eq12`), where `-[W(g) - W(g + h)]` is taken
/// with `W(r) = A_H/(2 pi r0^2) [(r0/r)^8/360 - (r0/r)^2/6]` written out here (docs/physics.md
/// Sec. 2). The far face's share is repulsive (material beyond h is missing), so the rest gap is
/// above g0, and Δγ above the value at g0.
#[test]
fn work_of_adhesion_of_the_thin_strip() {
    let inf = work_of_adhesion(1e-3);
    assert!((inf - 30.6648e-3).abs() < 1e-5 * 30.6648e-3, "{inf}");
    let thin = work_of_adhesion(H);
    let w = |r: f64| {
        let x2 = (0.4e-9 / r).powi(2);
        1e-19 / (2.0 * std::f64::consts::PI * 0.4e-9f64.powi(2)) * (x2.powi(4) / 360.0 - x2 / 6.0)
    };
    let g0 = 0.4e-9 * 15f64.powf(-1.0 / 6.0);
    let (mut a, mut b) = (g0, 1.2 * g0);
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        if traction_eq12(m) - traction_eq12(m + H) > 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    let rest = 0.5 * (a + b);
    let reference = -(w(rest) - w(rest + H));
    println!(
        "dg(0.5 nm) = {thin:.9e}, reference {reference:.9e} at gap {:.6} nm, at g0 {:.9e}",
        rest / NM,
        -(w(g0) - w(g0 + H))
    );
    assert!((thin - reference).abs() < 1e-9 * thin, "{thin} {reference}");
    assert!((thin - DG05).abs() < 1e-6 * DG05, "{thin}");
}

/// The frictionless strip, h = 0.5 nm, 240 elements (0.25 nm): the sliding equation at 30°, 45°
/// and 90° to `TOL_SLIDING`, and Kendall's stuck equation missed at 30° and 45° by more than
/// the elastic terms' difference predicts less a margin (so the test tells the two apart).
#[test]
fn frictionless_strip_peels_at_the_sliding_force() {
    for (theta, stuck_min) in [(30.0, 0.3), (45.0, 0.05), (90.0, -1.0)] {
        let r = run(theta, H, 240, None);
        let (stuck, sliding, _, _) = residuals(&r, H);
        assert!(sliding.abs() <= TOL_SLIDING, "theta {theta}: {sliding:e}");
        assert!(stuck > stuck_min, "theta {theta}: {stuck:e}");
        assert!(
            (r.angle.to_degrees() - theta).abs() < 2.0,
            "{}",
            r.angle.to_degrees()
        );
    }
}

/// The strip held by friction, h = 0.5 nm, 240 elements: the energy balance with the measured
/// dissipation rate to `TOL_BALANCE`; the dissipation at least the shear-lag energy
/// (F cos phi)^2/(2 E w h) at 30° and 45°; the force therefore above the sliding equation's, by
/// the face-slip share, which is below `TOL_FACE_SLIP` at this thickness (and shrinks with h:
/// `friction_excess_shrinks_with_the_thickness`); Kendall's stuck equation (D' = 0) missed at
/// 30° by more than 25 %.
#[test]
fn strip_held_by_friction_dissipates_the_shear_lag_energy() {
    for theta in [30.0, 45.0, 90.0] {
        let r = run(theta, H, 240, held());
        let (stuck, sliding, with_d, lag) = residuals(&r, H);
        assert!(with_d.abs() <= TOL_BALANCE, "theta {theta}: {with_d:e}");
        assert!(
            sliding > 0.0 && sliding <= TOL_FACE_SLIP,
            "theta {theta}: {sliding:e}"
        );
        if theta < 60.0 {
            assert!(lag >= 0.95, "theta {theta}: {lag}");
        }
        if theta == 30.0 {
            assert!(stuck > 0.25, "{stuck:e}");
        }
    }
}

/// Mesh refinement of the frictionless strip (120, 240, 480 elements): the sliding residual
/// falls to a floor common to the three angles (module docs).
#[test]
#[ignore = "about 70 s (measured 67 s): nine peels, the 480-element ones up to 27 s"]
fn sliding_force_converges_under_refinement() {
    for theta in [30.0, 45.0, 90.0] {
        let e: Vec<f64> = [120, 240, 480]
            .iter()
            .map(|&n| residuals(&run(theta, H, n, None), H).1)
            .collect();
        println!("theta {theta}: {e:?}");
        assert!(e[2].abs() <= e[0].abs(), "{e:?}");
        assert!(e[2].abs() <= TOL_SLIDING, "{e:?}");
    }
}

/// The strip held by friction at h = 1, 0.5, 0.25 nm (240 elements): the force's excess over the
/// sliding equation (the face-slip dissipation) shrinks with the thickness.
#[test]
#[ignore = "about 70 s (measured 70 s): six peels, h = 1 nm at 90 degrees 45 s"]
fn friction_excess_shrinks_with_the_thickness() {
    for theta in [30.0, 90.0] {
        let e: Vec<f64> = [1.0, 0.5, 0.25]
            .iter()
            .map(|&h| residuals(&run(theta, h * NM, 240, held()), h * NM).1)
            .collect();
        println!(
            "theta {theta}: {e:?}, rates {:?}",
            [(e[0] / e[1]).log2(), (e[1] / e[2]).log2()]
        );
        assert!(e[0] > e[1] && e[1] > e[2] && e[2] > 0.0, "{e:?}");
    }
}
