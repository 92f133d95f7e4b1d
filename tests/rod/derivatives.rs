//! Finite-difference checks of the rod element's derivative chain `Pi -> f_e -> k_e`.
//!
//! Goal: the internal force is the gradient of the strain energy and the tangent the Jacobian of
//! the force, exactly (up to FD error), at large deformations, for every element order and for
//! inclined, initially curved, irregular and tapered elements; and the same for the assembled
//! model through `Model::assemble`.
//! Setup: single elements of orders 1-3 (E = 2 GPa, nu = 0.2, length ~0.3 m, sections ~1e-2 m)
//! and a kinked two-segment model with a dead load; random states with displacements up to 0.2 of
//! the element length and rotation increments up to 1.5 rad (xorshift, fixed seeds).
//! Reference: central differences, step 1e-6 of the length scale (1e-6 rad for rotations).
//! Tolerance: 1e-6 relative to the largest entry. Central differences are O(h^2) ~ 1e-12, and
//! round-off is ~1e-16 * Pi / h ~ 1e-10 relative; measured errors are ~1e-9. (Checked to fail:
//! scaling the shear part of the geometric stiffness by 0.9 gives 6.5e-4.)

use crate::common::{max_abs, rectangle, Rng};
use cgcm::geometry::{mesh_segments, Segment};
use cgcm::model::{dof, Constraint, DeadLoad, Effect, Model, Motion, State};
use cgcm::rod::shape::node_coordinates;
use cgcm::rod::{Material, RodElement, SectionProfile, SectionShape};
use nalgebra::Vector2;

const REL_TOL: f64 = 1e-6;

/// An element of `order` along a reference curve `curve(xi) -> (X, theta0)`.
fn element_on(
    order: usize,
    curve: impl Fn(f64) -> (Vector2<f64>, f64),
    profile: SectionProfile,
    t_range: [f64; 2],
) -> RodElement {
    let xs = node_coordinates(order);
    let (x, th): (Vec<_>, Vec<_>) = xs.iter().map(|&xi| curve(xi)).unzip();
    RodElement::new(
        (0..=order).collect(),
        x,
        th,
        profile,
        t_range,
        Material::PAPER,
    )
    .expect("valid element")
}

/// The test elements of one order: (name, element).
fn test_elements(order: usize) -> Vec<(&'static str, RodElement)> {
    let uniform = SectionProfile::uniform(rectangle(0.05, 0.02));
    let taper_rect = SectionProfile {
        start: rectangle(0.05, 0.03),
        end: rectangle(0.02, 0.01),
    };
    let taper_circ = SectionProfile {
        start: SectionShape::Circle { diameter: 0.03 },
        end: SectionShape::Circle { diameter: 0.012 },
    };
    let ang = 0.7_f64;
    let dir = Vector2::new(ang.cos(), ang.sin());
    let (r, a0, span) = (0.4, -0.3, 0.8);
    vec![
        (
            "inclined",
            element_on(
                order,
                |xi| (Vector2::new(0.1, -0.2) + 0.15 * (1.0 + xi) * dir, ang),
                uniform,
                [0.0, 1.0],
            ),
        ),
        (
            "curved arc",
            element_on(
                order,
                |xi| {
                    let a = a0 + span * 0.5 * (1.0 + xi);
                    (
                        r * Vector2::new(a.cos(), a.sin()),
                        a + std::f64::consts::FRAC_PI_2,
                    )
                },
                uniform,
                [0.0, 1.0],
            ),
        ),
        (
            "irregular, director off the tangent",
            element_on(
                order,
                |xi| {
                    let s = 0.15 * (1.0 + xi) + 0.02 * xi * xi;
                    (Vector2::new(s, 0.05 * s * s), 0.3 * xi + 0.1)
                },
                uniform,
                [0.0, 1.0],
            ),
        ),
        (
            "tapered rectangle",
            element_on(
                order,
                |xi| (0.15 * (1.0 + xi) * dir, ang),
                taper_rect,
                [0.2, 0.7],
            ),
        ),
        (
            "tapered circle, curved",
            element_on(
                order,
                |xi| {
                    let a = a0 + span * 0.5 * (1.0 + xi);
                    (
                        r * Vector2::new(a.cos(), a.sin()),
                        a + std::f64::consts::FRAC_PI_2,
                    )
                },
                taper_circ,
                [0.0, 1.0],
            ),
        ),
    ]
}

fn random_state(rng: &mut Rng, nd: usize, length: f64) -> Vec<f64> {
    (0..nd)
        .map(|a| {
            if a % 3 == 2 {
                1.5 * rng.sym()
            } else {
                0.2 * length * rng.sym()
            }
        })
        .collect()
}

fn steps(nd: usize, length: f64) -> Vec<f64> {
    (0..nd)
        .map(|a| if a % 3 == 2 { 1e-6 } else { 1e-6 * length })
        .collect()
}

#[test]
fn element_force_is_energy_gradient_and_tangent_is_force_jacobian() {
    let mut rng = Rng::new(7);
    for order in 1..=3 {
        for (name, e) in test_elements(order) {
            let nd = e.n_dofs();
            let length = e.reference_length();
            let h = steps(nd, length);
            for trial in 0..4 {
                let ue = random_state(&mut rng, nd, length);
                let mut fe = vec![0.0; nd];
                let mut ke = vec![0.0; nd * nd];
                e.internal_force(&ue, &mut fe, Some(&mut ke));
                let mut fd_f = vec![0.0; nd];
                let mut fd_k = vec![0.0; nd * nd];
                let (mut fp, mut fm) = (vec![0.0; nd], vec![0.0; nd]);
                for b in 0..nd {
                    let mut up = ue.clone();
                    let mut um = ue.clone();
                    up[b] += h[b];
                    um[b] -= h[b];
                    let ep = e.internal_force(&up, &mut fp, None);
                    let em = e.internal_force(&um, &mut fm, None);
                    fd_f[b] = (ep - em) / (2.0 * h[b]);
                    for a in 0..nd {
                        fd_k[a * nd + b] = (fp[a] - fm[a]) / (2.0 * h[b]);
                    }
                }
                // scale each dof type consistently: compare entries scaled by the step so that
                // forces [N] and moments [N m] are compared in energy units
                let fs: Vec<f64> = (0..nd).map(|a| fe[a] * h[a]).collect();
                let fds: Vec<f64> = (0..nd).map(|a| fd_f[a] * h[a]).collect();
                let err_f = max_abs(&fs.iter().zip(&fds).map(|(a, b)| a - b).collect::<Vec<_>>());
                assert!(
                    err_f <= REL_TOL * max_abs(&fs),
                    "order {order} {name} trial {trial}: force error {err_f:e} vs {:e}\nfe {fe:?}\nfd {fd_f:?}",
                    max_abs(&fs)
                );
                let ks: Vec<f64> = (0..nd * nd)
                    .map(|i| ke[i] * h[i / nd] * h[i % nd])
                    .collect();
                let kds: Vec<f64> = (0..nd * nd)
                    .map(|i| fd_k[i] * h[i / nd] * h[i % nd])
                    .collect();
                let err_k = max_abs(&ks.iter().zip(&kds).map(|(a, b)| a - b).collect::<Vec<_>>());
                assert!(
                    err_k <= REL_TOL * max_abs(&ks),
                    "order {order} {name} trial {trial}: tangent error {err_k:e} vs {:e}",
                    max_abs(&ks)
                );
                let asym = (0..nd)
                    .flat_map(|a| (0..nd).map(move |b| (a, b)))
                    .map(|(a, b)| (ks[a * nd + b] - ks[b * nd + a]).abs())
                    .fold(0.0f64, f64::max);
                assert!(
                    asym <= 1e-12 * max_abs(&ks),
                    "order {order} {name}: tangent not symmetric ({asym:e})"
                );
            }
        }
    }
}

/// Goal: objectivity. A rigid motion (translation + finite rotation of 2 rad, nodal rotations
/// increased by the same angle) of any reference element gives zero strain energy and zero force.
/// Tolerance: 1e-12 relative to the force at a unit-order state (round-off).
#[test]
fn rigid_motions_are_strain_free() {
    for order in 1..=3 {
        for (name, e) in test_elements(order) {
            let nd = e.n_dofs();
            let (c, s) = (2.0_f64.cos(), 2.0_f64.sin());
            let t = Vector2::new(0.3, -1.2);
            let mut ue = vec![0.0; nd];
            for (i, x) in e.reference_positions().iter().enumerate() {
                let y = Vector2::new(c * x.x - s * x.y, s * x.x + c * x.y) + t;
                ue[3 * i] = y.x - x.x;
                ue[3 * i + 1] = y.y - x.y;
                ue[3 * i + 2] = 2.0;
            }
            let mut fe = vec![0.0; nd];
            let w = e.internal_force(&ue, &mut fe, None);
            let mut f_ref = vec![0.0; nd];
            let mut rng = Rng::new(3);
            let ur = random_state(&mut rng, nd, e.reference_length());
            e.internal_force(&ur, &mut f_ref, None);
            assert!(
                max_abs(&fe) <= 1e-12 * max_abs(&f_ref) && w.abs() <= 1e-12,
                "order {order} {name}: rigid motion gives force {:e}, energy {w:e}",
                max_abs(&fe)
            );
        }
    }
}

/// Goal: the consistent mass integrates rho A and rho I exactly.
/// Setup: a straight tapered rectangle element (width 0.05 -> 0.02, thickness 0.03 -> 0.01 m over
/// the fractions [0.2, 0.7]), orders 1-3.
/// Reference: 1^T M_xx 1 = int rho A dS and 1^T M_thth 1 = int rho I dS, evaluated with a 20-point
/// Gauss rule of the same polynomial profile.
/// Tolerance: 1e-12 relative (the p + 3 point rule is exact for these polynomials).
#[test]
fn consistent_mass_integrates_the_tapered_section() {
    for order in 1..=3 {
        let (_, e) = test_elements(order).swap_remove(3);
        let nd = e.n_dofs();
        let mut me = vec![0.0; nd * nd];
        e.mass(&mut me);
        let sum = |c: usize| -> f64 {
            (0..nd)
                .filter(|a| a % 3 == c)
                .flat_map(|a| (0..nd).filter(|b| b % 3 == c).map(move |b| (a, b)))
                .map(|(a, b)| me[a * nd + b])
                .sum()
        };
        let (x, w) = cgcm::rod::shape::gauss_legendre(20);
        let len = e.reference_length();
        let (ra, ri): (f64, f64) = x.iter().zip(&w).fold((0.0, 0.0), |acc, (&x, &w)| {
            let p = e.props_at(x);
            (
                acc.0 + w * 0.5 * len * p.rho_a,
                acc.1 + w * 0.5 * len * p.rho_i,
            )
        });
        for (got, want, what) in [
            (sum(0), ra, "rho A"),
            (sum(1), ra, "rho A"),
            (sum(2), ri, "rho I"),
        ] {
            assert!(
                (got - want).abs() <= 1e-12 * want,
                "order {order}: {what}: {got:e} vs {want:e}"
            );
        }
        // symmetric
        for a in 0..nd {
            for b in 0..nd {
                assert_eq!(me[a * nd + b], me[b * nd + a]);
            }
        }
    }
}

/// Goal: the assembled model's residual is the gradient of its total potential (strain + dead
/// load) and its tangent on the sparsity pattern is the residual's Jacobian.
/// Setup: a two-segment structure meshed by `mesh_segments`: a kinked polyline (order 2, tapered)
/// joined rigidly to an arc (order 3), plus an order-1 branch from the joint; a dead force and
/// moment at the free ends; clamp at the origin. Random large-deformation state.
/// Tolerance: 1e-6 relative, as for the element checks.
#[test]
fn assembled_model_residual_and_tangent_match_finite_differences() {
    let m = Material::PAPER;
    let a = Segment::polyline(
        vec![
            Vector2::zeros(),
            Vector2::new(0.3, 0.0),
            Vector2::new(0.5, 0.2),
        ],
        5,
        2,
        SectionProfile {
            start: rectangle(0.05, 0.03),
            end: rectangle(0.05, 0.015),
        },
        m,
    );
    let b = Segment::arc(
        cgcm::geometry::CircularArc {
            center: Vector2::new(0.5, 0.5),
            radius: 0.3,
            start_angle: -std::f64::consts::FRAC_PI_2,
            end_angle: 0.0,
        },
        3,
        3,
        SectionProfile::uniform(SectionShape::Circle { diameter: 0.02 }),
        m,
    );
    let c = Segment::polyline(
        vec![Vector2::new(0.5, 0.2), Vector2::new(0.3, 0.5)],
        3,
        1,
        SectionProfile::uniform(rectangle(0.02, 0.02)),
        m,
    );
    let mesh = mesh_segments(&[a, b, c]).expect("valid mesh");
    let joint = mesh.node_near(Vector2::new(0.5, 0.2));
    assert_eq!(mesh.segment_nodes[1][0], joint);
    assert_eq!(mesh.segment_nodes[2][0], joint);
    let tip_b = *mesh.segment_nodes[1].last().unwrap();
    let tip_c = *mesh.segment_nodes[2].last().unwrap();
    let effects: Vec<Box<dyn Effect>> = vec![
        Box::new(mesh.elastic_rod()),
        Box::new(DeadLoad {
            loads: vec![
                (dof(tip_b, 1), -3e4),
                (dof(tip_c, 2), 50.0),
                (dof(tip_c, 0), 1e4),
            ],
        }),
    ];
    let constraints = (0..3)
        .map(|c| Constraint {
            dof: dof(0, c),
            motion: Motion::Fixed,
        })
        .collect();
    let model = Model::new(mesh.nodes.clone(), effects, constraints).unwrap();
    let n = model.n_dofs();
    let mut rng = Rng::new(11);
    let mut u = random_state(&mut rng, n, 0.1);
    u[..3].iter_mut().for_each(|x| *x = 0.0);
    let z = vec![0.0; n];
    let state = |u: &[f64]| -> f64 {
        let s = State {
            u,
            v: &z,
            a: &z,
            time: 0.0,
            load_factor: 1.0,
            c_v: 0.0,
            c_a: 0.0,
        };
        model.energies(&s).values().sum()
    };
    let assemble = |u: &[f64], r: &mut [f64], k: Option<&mut [f64]>| {
        let s = State {
            u,
            v: &z,
            a: &z,
            time: 0.0,
            load_factor: 1.0,
            c_v: 0.0,
            c_a: 0.0,
        };
        model.assemble(&s, r, k).unwrap();
    };
    let mut r = vec![0.0; n];
    let mut kv = vec![0.0; model.pattern().nnz()];
    assemble(&u, &mut r, Some(&mut kv));
    let kd = model.pattern().to_dense(&kv);
    let h = steps(n, 0.5);
    let (mut rp, mut rm) = (vec![0.0; n], vec![0.0; n]);
    let mut err_r = 0.0f64;
    let mut err_k = 0.0f64;
    let mut scale_r = 0.0f64;
    let mut scale_k = 0.0f64;
    for b in 0..n {
        let mut up = u.clone();
        let mut um = u.clone();
        up[b] += h[b];
        um[b] -= h[b];
        let fd = (state(&up) - state(&um)) / (2.0 * h[b]);
        err_r = err_r.max(((fd - r[b]) * h[b]).abs());
        scale_r = scale_r.max((r[b] * h[b]).abs());
        assemble(&up, &mut rp, None);
        assemble(&um, &mut rm, None);
        for a in 0..n {
            let fd = (rp[a] - rm[a]) / (2.0 * h[b]);
            err_k = err_k.max(((fd - kd[a * n + b]) * h[a] * h[b]).abs());
            scale_k = scale_k.max((kd[a * n + b] * h[a] * h[b]).abs());
        }
    }
    assert!(
        err_r <= REL_TOL * scale_r,
        "residual: {err_r:e} vs {scale_r:e}"
    );
    assert!(
        err_k <= REL_TOL * scale_k,
        "tangent: {err_k:e} vs {scale_k:e}"
    );
}
