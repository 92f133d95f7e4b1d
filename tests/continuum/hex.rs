//! 3-D hexahedra (`cgcm::continuum::hex`) and the 3-D body-force CGCM
//! (`cgcm::continuum::hex_adhesion`): finite-difference checks, the homogeneous patch test, the
//! uniaxial neo-Hookean stretch in closed form, and the small-strain limit (E, nu).

use crate::common::{one_body_model, Rng};
use cgcm::continuum::hex::HexBody;
use cgcm::continuum::hex_adhesion::{
    HexAdhesionSettings, HexBodyForce, HexSurfaceAdhesion, RigidNeighbour3,
};
use cgcm::continuum::NeoHookean;
use cgcm::continuum::SurfaceDensity;
use cgcm::model::{
    check_effect_derivatives, dof, Constraint, DofLayout, Effect, FdOptions, Model, Motion,
};
use cgcm::potential::HamakerLaw;
use cgcm::solve::{newton, NewtonSettings, StepInfo, Workspace};
use nalgebra::{Matrix3, Vector3};

/// Tangent against central differences of the residual over every dof (dof 2 is `u_z` here),
/// relative to the largest tangent entry.
fn tangent_fd_error_3d(effect: &dyn Effect, n: usize, u: &[f64], h: f64) -> f64 {
    let o = FdOptions {
        step: &|_| h,
        gradient: false,
        ..Default::default()
    };
    check_effect_derivatives(effect, n, u, &o)
        .unwrap()
        .tangent_error
}

/// Residual against central differences of the energy over every dof, relative to the largest
/// residual entry.
fn residual_fd_error_3d(effect: &dyn Effect, n: usize, u: &[f64], h: f64) -> f64 {
    let o = FdOptions {
        step: &|_| h,
        tangent: false,
        ..Default::default()
    };
    check_effect_derivatives(effect, n, u, &o)
        .unwrap()
        .residual_error
}

/// One distorted hexahedron of `order` with edge ~`size`, lowest corner at height `y0`.
fn distorted_hex(order: usize, size: f64, y0: f64, rng: &mut Rng) -> Vec<Vector3<f64>> {
    let m = order + 1;
    let mut nodes = Vec::new();
    for k in 0..m {
        for j in 0..m {
            for i in 0..m {
                let s = |c: usize| size * c as f64 / order as f64;
                nodes.push(Vector3::new(
                    s(i) + 0.08 * size * rng.sym(),
                    y0 + s(j) + 0.08 * size * rng.sym(),
                    s(k) + 0.08 * size * rng.sym(),
                ));
            }
        }
    }
    nodes
}

fn random_u(n_nodes: usize, amplitude: f64, rng: &mut Rng) -> Vec<f64> {
    (0..3 * n_nodes).map(|_| amplitude * rng.sym()).collect()
}

fn material() -> NeoHookean {
    NeoHookean::from_young_poisson(2e9, 0.3)
}

/// Goal: the H8 and H27 internal force is the energy gradient and the tangent its Jacobian, at
/// finite strain. Setup: one distorted element (nodes perturbed by 8 % of the 1 nm size), random
/// displacements of 10 % of the size (strains ~0.2), three random states each. Reference: central
/// differences, step 1e-6 of the size. Tolerance 1e-6 relative: the truncation error of the
/// central difference is ~(1e-6)^2 and round-off ~1e-16 / 1e-6 = 1e-10; a wrong term is O(1).
#[test]
fn hexahedra_force_and_tangent_match_finite_differences() {
    let mut rng = Rng(0x5EED_3D01);
    for order in [1, 2] {
        for _ in 0..3 {
            let nodes = distorted_hex(order, 1e-9, 0.0, &mut rng);
            let conn: Vec<usize> = (0..nodes.len()).collect();
            let body = HexBody::new("h", material(), order, &nodes, vec![conn]).unwrap();
            let n = 3 * nodes.len();
            let u = random_u(nodes.len(), 0.1e-9, &mut rng);
            let er = residual_fd_error_3d(&body, n, &u, 1e-15);
            let ek = tangent_fd_error_3d(&body, n, &u, 1e-15);
            eprintln!(
                "H{}: residual FD {er:.1e}, tangent FD {ek:.1e}",
                (order + 1).pow(3)
            );
            assert!(er < 1e-6, "order {order}: residual vs energy {er:.2e}");
            assert!(ek < 1e-6, "order {order}: tangent vs residual {ek:.2e}");
        }
    }
}

/// Goal: the 3-D body force (paper eq. 5) is the gradient of `int T dV` and its tangent the
/// Jacobian, against a flat and a sphere (where `grad grad r` is not zero), H8 and H27, with
/// the curvature factors for the sphere. Setup: one distorted 1 nm element 0.3..0.5 nm above the
/// neighbour (the steep part of the law, both repulsive and attractive points), random
/// displacements of 0.02 nm, cutoff 5 nm, 4 x 4 x 6 Gauss points. Reference: central
/// differences with a step of 1e-5 nm. Tolerance 1e-5 relative: the law varies on r0 = 0.4 nm, so
/// the truncation error is ~(1e-5 / 0.4)^2 times the higher derivatives' size (~1e-8);
/// round-off ~1e-16 / 1e-14 h-relative. A missing Hessian term is O(0.1) for the sphere.
#[test]
fn body_force_3d_matches_finite_differences() {
    let mut rng = Rng(0x5EED_3D02);
    let law = HamakerLaw::PAPER;
    for order in [1, 2] {
        for (neighbour, curvature_factors) in [
            (RigidNeighbour3::Flat { height: 0.0 }, false),
            (
                RigidNeighbour3::Sphere {
                    centre: [0.5e-9, -5e-9, 0.3e-9],
                    radius: 5e-9,
                },
                true,
            ),
        ] {
            let y0 = 0.3e-9 + 0.2e-9 * (0.5 + 0.5 * rng.sym());
            let nodes = distorted_hex(order, 1e-9, y0, &mut rng);
            let conn: Vec<usize> = (0..nodes.len()).collect();
            let settings = HexAdhesionSettings {
                law,
                neighbour,
                gauss_plane: 4,
                gauss_depth: 6,
                cutoff: 5e-9,
                curvature_factors,
            };
            let eff = HexBodyForce::new(settings, order, &nodes, vec![conn]).unwrap();
            let n = 3 * nodes.len();
            let u = random_u(nodes.len(), 0.02e-9, &mut rng);
            let er = residual_fd_error_3d(&eff, n, &u, 1e-14);
            let ek = tangent_fd_error_3d(&eff, n, &u, 1e-14);
            eprintln!(
                "body force H{} {neighbour:?}: residual FD {er:.1e}, tangent FD {ek:.1e}",
                (order + 1).pow(3)
            );
            assert!(er < 1e-5, "order {order} {neighbour:?}: residual {er:.2e}");
            assert!(ek < 1e-5, "order {order} {neighbour:?}: tangent {ek:.2e}");
            assert_eq!(eff.active_count(), Some(1));
        }
    }
}

/// Goal: the tangent of the 3-D surface formulation (paper eq. 7, and the full density) is the
/// Jacobian of its residual, against a flat and a sphere (curvature factors on), Q4 and Q9 faces.
/// Setup: the bottom face of one distorted 1 nm element 0.3..0.5 nm above the neighbour, random
/// displacements of 0.02 nm, 4 x 4 Gauss points. Reference: central differences with a step of
/// 1e-5 nm. Tolerance 1e-5 relative, as for the body force (the same law and step). The surface
/// residuals are not energy gradients (the projected one is not conservative), so only the
/// tangent is checked.
#[test]
fn surface_traction_3d_tangent_matches_finite_differences() {
    let mut rng = Rng(0x5EED_3D05);
    let law = HamakerLaw::PAPER;
    for order in [1, 2] {
        for density in [SurfaceDensity::Projected, SurfaceDensity::Full] {
            for (neighbour, curvature_factors) in [
                (RigidNeighbour3::Flat { height: 0.0 }, false),
                (
                    RigidNeighbour3::Sphere {
                        centre: [0.5e-9, -5e-9, 0.3e-9],
                        radius: 5e-9,
                    },
                    true,
                ),
            ] {
                let y0 = 0.3e-9 + 0.2e-9 * (0.5 + 0.5 * rng.sym());
                let nodes = distorted_hex(order, 1e-9, y0, &mut rng);
                let m = order + 1;
                let face: Vec<usize> = (0..m * m).collect();
                let settings = HexAdhesionSettings {
                    law,
                    neighbour,
                    gauss_plane: 4,
                    gauss_depth: 1,
                    cutoff: 5e-9,
                    curvature_factors,
                };
                let eff =
                    HexSurfaceAdhesion::new(settings, density, order, &nodes, vec![face]).unwrap();
                let n = 3 * nodes.len();
                let u = random_u(nodes.len(), 0.02e-9, &mut rng);
                let ek = tangent_fd_error_3d(&eff, n, &u, 1e-14);
                eprintln!(
                    "surface {density:?} Q{} {neighbour:?}: tangent FD {ek:.1e}",
                    m * m
                );
                assert!(
                    ek < 1e-5,
                    "order {order} {density:?} {neighbour:?}: {ek:.2e}"
                );
            }
        }
    }
}

/// A cube `[0, l]^3` of `ne^3` hexahedra of `order` with the interior nodes perturbed by `jitter`
/// of the node spacing (boundary nodes stay regular, so opposite faces have the same mesh).
fn block(
    order: usize,
    ne: usize,
    l: f64,
    jitter: f64,
    rng: &mut Rng,
) -> (Vec<Vector3<f64>>, Vec<Vec<usize>>) {
    let nn = order * ne + 1;
    let h = l / (order * ne) as f64;
    let idx = |i: usize, j: usize, k: usize| i + nn * (j + nn * k);
    let mut nodes = Vec::with_capacity(nn * nn * nn);
    for k in 0..nn {
        for j in 0..nn {
            for i in 0..nn {
                let mut x = Vector3::new(i as f64, j as f64, k as f64) * h;
                if [i, j, k].iter().all(|&ic| ic != 0 && ic != nn - 1) {
                    for c in 0..3 {
                        x[c] += jitter * h * rng.sym();
                    }
                }
                nodes.push(x);
            }
        }
    }
    let m = order + 1;
    let mut elements = Vec::new();
    for c in 0..ne {
        for b in 0..ne {
            for a in 0..ne {
                let mut conn = Vec::new();
                for kk in 0..m {
                    for jj in 0..m {
                        for ii in 0..m {
                            conn.push(idx(order * a + ii, order * b + jj, order * c + kk));
                        }
                    }
                }
                elements.push(conn);
            }
        }
    }
    (nodes, elements)
}

fn solve(model: &Model, u: &mut [f64]) -> Vec<f64> {
    let mut ws = Workspace::new(model).unwrap();
    let settings = NewtonSettings {
        rel_tol: 1e-12,
        ..NewtonSettings::default()
    };
    let at = StepInfo {
        step: 1,
        time: 0.0,
        load_factor: 1.0,
    };
    newton(model, &mut ws, u, None, &settings, at).unwrap();
    ws.r.clone()
}

/// Goal: the patch test at finite strain: a homogeneous deformation `x = F X` imposed on the
/// boundary of a block of distorted elements is reproduced exactly inside, and the boundary
/// reactions are the tractions `P N` of the closed-form neo-Hookean stress. Setup: 3^3 H8 and
/// 2^3 H27 in a 1 nm cube, interior nodes perturbed by 20 % of the node spacing, a general
/// `F` (stretch 1.2, shears ~0.1, det F = 1.23). Reference: `x = F X` at every interior node; the
/// total reaction on the face X = L equals `P e_x L^2` with `P = mu (F - F^-T) + lambda ln J F^-T`.
/// Tolerance 1e-9 relative: exact up to Newton's 1e-12 tolerance and round-off.
#[test]
fn patch_test_reproduces_homogeneous_finite_deformation() {
    let mut rng = Rng(0x5EED_3D03);
    let f = Matrix3::new(1.2, 0.1, -0.05, 0.08, 0.95, 0.1, -0.06, 0.04, 1.05);
    let mat = material();
    let l = 1e-9;
    for (order, ne) in [(1, 3), (2, 2)] {
        let (nodes, elements) = block(order, ne, l, 0.2, &mut rng);
        let body = HexBody::new("h", mat, order, &nodes, elements).unwrap();
        let on_boundary = |x: &Vector3<f64>| {
            x.iter()
                .any(|c| c.abs() < 1e-6 * l || (c - l).abs() < 1e-6 * l)
        };
        let mut cons = Vec::new();
        let mut u = vec![0.0; 3 * nodes.len()];
        for (a, x) in nodes.iter().enumerate() {
            let ua = f * x - x;
            if on_boundary(x) {
                for c in 0..3 {
                    cons.push(Constraint {
                        dof: dof(a, c),
                        motion: Motion::Fixed,
                    });
                    u[dof(a, c)] = ua[c];
                }
            }
        }
        let model = one_body_model(DofLayout::solid(), nodes.clone(), body, cons);
        let r = solve(&model, &mut u);
        let mut err = 0.0f64;
        for (a, x) in nodes.iter().enumerate() {
            let ua = f * x - x;
            for c in 0..3 {
                err = err.max((u[dof(a, c)] - ua[c]).abs());
            }
        }
        eprintln!(
            "patch H{}: interior error {:.1e} L",
            (order + 1).pow(3),
            err / l
        );
        assert!(
            err < 1e-9 * l,
            "order {order}: interior error {:.2e} of L",
            err / l
        );
        // reaction on the face X = L (nodes there, excluding none: edges carry their share)
        let j = f.determinant();
        let fit = f.try_inverse().unwrap().transpose();
        let p = mat.mu * (f - fit) + mat.lambda * j.ln() * fit;
        let want = p.column(0) * l * l;
        // f_a = int P grad N_a dV = int_dOmega P N N_a dA for a homogeneous P: summed over the
        // nodes of X = L it is P e_x L^2 plus the strips of the faces Y, Z = 0, L next to the
        // edge, which cancel pairwise (opposite normals, the same regular face meshes)
        let mut got = Vector3::zeros();
        for (a, x) in nodes.iter().enumerate() {
            if (x.x - l).abs() < 1e-6 * l {
                for c in 0..3 {
                    got[c] += r[dof(a, c)];
                }
            }
        }
        let rel = (got - want).norm() / want.norm();
        eprintln!(
            "patch H{}: face reaction error {rel:.1e}",
            (order + 1).pow(3)
        );
        assert!(
            rel < 1e-9,
            "order {order}: face reaction {got:?} vs {want:?} ({rel:.1e})"
        );
    }
}

/// Lateral stretch of the uniaxial neo-Hookean response at axial stretch `lam`: the root of
/// `mu (s - 1/s) + lambda ln(lam s^2) / s = 0` (lateral stress free), by Newton from 1.
fn uniaxial_lateral_stretch(mat: &NeoHookean, lam: f64) -> f64 {
    let (mu, la) = (mat.mu, mat.lambda);
    let mut s: f64 = 1.0;
    for _ in 0..50 {
        let g = mu * (s * s - 1.0) + la * (lam * s * s).ln();
        let dg = 2.0 * mu * s + 2.0 * la / s;
        s -= g / dg;
    }
    s
}

/// Uniaxial stretch of a block with symmetry supports and a pulled face; returns (lateral
/// stretch, axial force / reference area).
fn uniaxial(order: usize, ne: usize, lam: f64, mat: NeoHookean) -> (f64, f64) {
    let mut rng = Rng(0x5EED_3D04);
    let l = 1e-9;
    let (nodes, elements) = block(order, ne, l, 0.15, &mut rng);
    let body = HexBody::new("h", mat, order, &nodes, elements).unwrap();
    let mut cons = Vec::new();
    let mut u = vec![0.0; 3 * nodes.len()];
    let mut pulled = Vec::new();
    for (a, x) in nodes.iter().enumerate() {
        for c in 0..3 {
            if x[c].abs() < 1e-6 * l {
                cons.push(Constraint {
                    dof: dof(a, c),
                    motion: Motion::Fixed,
                });
            }
        }
        if (x.x - l).abs() < 1e-6 * l {
            cons.push(Constraint {
                dof: dof(a, 0),
                motion: Motion::Fixed,
            });
            u[dof(a, 0)] = (lam - 1.0) * l;
            pulled.push(dof(a, 0));
        }
    }
    let model = one_body_model(DofLayout::solid(), nodes.clone(), body, cons);
    let r = solve(&model, &mut u);
    let force: f64 = pulled.iter().map(|&d| r[d]).sum();
    // the corner X = (L, L, L) moved laterally to s L
    let corner = nodes
        .iter()
        .position(|x| (x - Vector3::repeat(l)).norm() < 1e-6 * l)
        .unwrap();
    let s = 1.0 + u[dof(corner, 1)] / l;
    let s_z = 1.0 + u[dof(corner, 2)] / l;
    assert!((s - s_z).abs() < 1e-9, "isotropy: {s} vs {s_z}");
    (s, force / (l * l))
}

/// Goal: uniaxial tension at finite strain (stretch 1.5) against the closed-form neo-Hookean
/// response. Setup: 1 nm cube, 2^3 H8 and H27, perturbed interior nodes, symmetry supports on
/// X, Y, Z = 0, the face X = L moved to 1.5 L, lateral faces free. Reference: lateral stretch
/// `s` from `mu (s^2 - 1) + lambda ln(lam s^2) = 0` and the nominal stress
/// `P_11 = mu (lam - 1/lam) + lambda ln(lam s^2) / lam`. Tolerance 1e-9 relative: the response is
/// homogeneous, so the discrete solution is exact (patch test) up to Newton's tolerance.
#[test]
fn uniaxial_stretch_matches_closed_form_neo_hookean() {
    let mat = material();
    let lam = 1.5;
    let s_ref = uniaxial_lateral_stretch(&mat, lam);
    let p_ref = mat.mu * (lam - 1.0 / lam) + mat.lambda * (lam * s_ref * s_ref).ln() / lam;
    for order in [1, 2] {
        let (s, p) = uniaxial(order, 2, lam, mat);
        eprintln!(
            "uniaxial H{}: lateral {:.1e}, P11 {:.1e}",
            (order + 1).pow(3),
            s - s_ref,
            (p - p_ref) / p_ref
        );
        assert!(
            (s - s_ref).abs() < 1e-9,
            "order {order}: lateral {s} vs {s_ref}"
        );
        assert!(
            ((p - p_ref) / p_ref).abs() < 1e-9,
            "order {order}: P11 {p} vs {p_ref}"
        );
    }
}

/// Goal: the small-strain limit is linear isotropic elasticity with the given E and nu. Setup: the
/// uniaxial block of the previous test at strain 1e-6 (tension), H8. Reference: linear elasticity,
/// stress `E eps` and lateral strain `-nu eps`. Tolerance 1e-5 relative: the neo-Hookean response
/// differs from the linear one at O(eps) relative, 1e-6 here, plus Newton's tolerance.
#[test]
fn small_strain_limit_is_linear_elasticity() {
    let (young, poisson) = (2e9, 0.3);
    let mat = NeoHookean::from_young_poisson(young, poisson);
    let eps = 1e-6;
    let (s, p) = uniaxial(1, 2, 1.0 + eps, mat);
    let nu = -(s - 1.0) / eps;
    let e = p / eps;
    eprintln!(
        "small strain: E rel {:.1e}, nu rel {:.1e}",
        (e - young) / young,
        (nu - poisson) / poisson
    );
    assert!(((e - young) / young).abs() < 1e-5, "E {e}");
    assert!(((nu - poisson) / poisson).abs() < 1e-5, "nu {nu}");
}

/// Goal: bad input names the field, the value and the rule. Setup: a hexahedron with 7 nodes, an
/// order 3, a zero Gauss count, and a degenerate (flat) element.
#[test]
fn bad_hexahedra_are_rejected_with_the_field_named() {
    let mut rng = Rng(7);
    let nodes = distorted_hex(1, 1e-9, 0.0, &mut rng);
    let e = HexBody::new("h", material(), 1, &nodes, vec![(0..7).collect()]).unwrap_err();
    assert!(e.to_string().contains("hex.elements[0]"), "{e}");
    let e = HexBody::new("h", material(), 3, &nodes, vec![(0..8).collect()]).unwrap_err();
    assert!(e.to_string().contains("hex.order"), "{e}");
    let flat: Vec<Vector3<f64>> = nodes.iter().map(|x| Vector3::new(x.x, x.y, 0.0)).collect();
    let e = HexBody::new("h", material(), 1, &flat, vec![(0..8).collect()]).unwrap_err();
    assert!(e.to_string().contains("degenerate"), "{e}");
    let settings = HexAdhesionSettings {
        law: HamakerLaw::PAPER,
        neighbour: RigidNeighbour3::Flat { height: 0.0 },
        gauss_plane: 0,
        gauss_depth: 4,
        cutoff: 5e-9,
        curvature_factors: false,
    };
    let e = HexBodyForce::new(settings, 1, &nodes, vec![(0..8).collect()]).unwrap_err();
    assert!(e.to_string().contains("adhesion.gauss_plane"), "{e}");
}
