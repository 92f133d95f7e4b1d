//! Solid elements: material derivatives, element FD checks, patch tests, small-strain limit.

use super::common::{one_body_model, residual_fd_error, tangent_fd_error, Rng};
use cgcm::continuum::mesh::{graded, QuadMesh};
use cgcm::continuum::solid::{Analysis, SolidBody};
use cgcm::continuum::NeoHookean;
use cgcm::model::{dof, Constraint, DofLayout, Model, Motion};
use cgcm::solve::{newton, NewtonSettings, StepInfo, Workspace};
use nalgebra::{Matrix3, Vector2};

/// Newton's method from `u` (updated in place) at load factor 1 with the default settings; the
/// workspace holds the converged residual.
fn solve_at_full_load(model: &Model, u: &mut [f64]) -> Workspace {
    let mut ws = Workspace::new(model).unwrap();
    let at = StepInfo {
        step: 1,
        time: 0.0,
        load_factor: 1.0,
    };
    newton(model, &mut ws, u, None, &NewtonSettings::default(), at).unwrap();
    ws
}

/// Paper Sec. 4 material: E = 2 GPa, nu = 0.2.
fn paper_material() -> NeoHookean {
    NeoHookean::from_young_poisson(2e9, 0.2)
}

/// Goal: P = dW/dF and A = dP/dF. Setup: three random F near I (|F - I| <= 0.3).
/// Reference: central differences, h = 1e-6. Tolerance 1e-7 relative: FD truncation ~h^2 plus
/// round-off ~1e-16 / h.
#[test]
fn material_stress_and_tangent_match_finite_differences() {
    let mat = paper_material();
    let mut rng = Rng(7);
    for _ in 0..3 {
        let f = Matrix3::from_fn(|_, _| 0.3 * rng.sym()) + Matrix3::identity();
        let st = mat.evaluate(&f).unwrap();
        let h = 1e-6;
        let (mut ep, mut et) = (0.0f64, 0.0f64);
        let scale_p = st.stress.abs().max();
        let scale_a = st
            .tangent
            .iter()
            .flatten()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        for kl in 0..9 {
            let (k, l) = (kl / 3, kl % 3);
            let mut fp = f;
            let mut fm = f;
            fp[(k, l)] += h;
            fm[(k, l)] -= h;
            let (sp, sm) = (mat.evaluate(&fp).unwrap(), mat.evaluate(&fm).unwrap());
            ep = ep.max(((sp.energy - sm.energy) / (2.0 * h) - st.stress[(k, l)]).abs());
            for ij in 0..9 {
                let fd = (sp.stress[(ij / 3, ij % 3)] - sm.stress[(ij / 3, ij % 3)]) / (2.0 * h);
                et = et.max((fd - st.tangent[ij][kl]).abs());
            }
        }
        assert!(ep / scale_p < 1e-7, "stress FD error {}", ep / scale_p);
        assert!(et / scale_a < 1e-7, "tangent FD error {}", et / scale_a);
    }
}

/// Goal: small-strain limit is linear isotropic elasticity with E, nu (paper Sec. 4).
/// Setup: F = I + eps H, eps = 1e-7, random H. Reference: sigma = lambda tr(e) I + 2 mu e,
/// mu = E / 2(1+nu), lambda = E nu / ((1+nu)(1-2nu)). Tolerance 1e-5 relative: the nonlinear
/// terms are O(eps) relative = 1e-7, plus FD-free round-off.
#[test]
fn small_strain_limit_is_linear_elasticity() {
    let (e, nu) = (2e9, 0.2);
    let mat = NeoHookean::from_young_poisson(e, nu);
    assert!((mat.young() - e).abs() < 1e-6 * e && (mat.poisson() - nu).abs() < 1e-12);
    let mut rng = Rng(11);
    let hmat = Matrix3::from_fn(|_, _| rng.sym());
    let eps = 1e-7;
    let f = Matrix3::identity() + eps * hmat;
    let p = mat.evaluate(&f).unwrap().stress;
    let strain = 0.5 * eps * (hmat + hmat.transpose());
    let mu = e / (2.0 * (1.0 + nu));
    let la = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let sigma = la * strain.trace() * Matrix3::identity() + 2.0 * mu * strain;
    let err = (p - sigma).abs().max() / sigma.abs().max();
    assert!(err < 1e-5, "small-strain error {err}");
}

fn distorted_block(order: usize, analysis: Analysis) -> (QuadMesh, SolidBody) {
    let xs = graded(1e-8, 3, 1.3);
    let ys = graded(8e-9, 3, 0.8);
    let mut mesh = QuadMesh::rectangle(
        if matches!(analysis, Analysis::Axisymmetric) {
            2e-9
        } else {
            0.0
        },
        0.0,
        &xs,
        &ys,
        order,
    );
    // perturb interior nodes (keeping quadratic edges straight is not needed for the FD check)
    let mut rng = Rng(3);
    for j in 1..mesh.nj - 1 {
        for i in 1..mesh.ni - 1 {
            let a = mesh.node(i, j);
            mesh.nodes[a] += Vector2::new(rng.sym(), rng.sym()) * 2e-10;
        }
    }
    let body = SolidBody::new(
        "solid",
        paper_material(),
        analysis,
        order,
        &mesh.nodes,
        mesh.elements.clone(),
    )
    .unwrap();
    (mesh, body)
}

/// Goal: residual = dPi/du and tangent = dR/du for Q4 and Q9, plane strain and axisymmetric.
/// Setup: distorted 3x3-element block, random displacement of 2 % of its size.
/// Reference: central differences (h = 1e-14 m = 1e-6 of the size). Tolerance 1e-6: FD truncation.
#[test]
fn solid_residual_and_tangent_match_finite_differences() {
    for order in [1, 2] {
        for analysis in [
            Analysis::PlaneStrain { thickness: 1e-8 },
            Analysis::Axisymmetric,
        ] {
            let (mesh, body) = distorted_block(order, analysis);
            let n = 3 * mesh.nodes.len();
            let mut rng = Rng(5 + order as u64);
            let u: Vec<f64> = (0..n)
                .map(|i| if i % 3 == 2 { 0.0 } else { 2e-10 * rng.sym() })
                .collect();
            let er = residual_fd_error(&body, n, &u, 1e-14);
            let ek = tangent_fd_error(&body, n, &u, 1e-14);
            assert!(
                er < 1e-6,
                "order {order} {analysis:?}: residual FD error {er}"
            );
            assert!(
                ek < 1e-6,
                "order {order} {analysis:?}: tangent FD error {ek}"
            );
        }
    }
}

/// Goal: patch test. A homogeneous deformation x = F X (+ hoop stretch for axisymmetry) is an exact
/// solution of the nonlinear equations on a distorted mesh. Setup: boundary nodes prescribed by
/// the homogeneous field, interior nodes free, started 0.1 nm off the solution; finite strain (10 %).
/// Reference: the homogeneous field. Tolerance 1e-9 of the displacement: Newton's tolerance.
#[test]
fn patch_test_homogeneous_deformation_is_exact() {
    for order in [1, 2] {
        for analysis in [
            Analysis::PlaneStrain { thickness: 1e-8 },
            Analysis::Axisymmetric,
        ] {
            let (mesh, body) = distorted_block(order, analysis);
            // axisymmetry admits u_r = a r, u_z = b z only (no shear); plane strain any F.
            let g = match analysis {
                Analysis::Axisymmetric => [[0.08, 0.0], [0.0, -0.1]],
                _ => [[0.08, 0.05], [-0.03, -0.1]],
            };
            let field = |x: &Vector2<f64>| {
                Vector2::new(g[0][0] * x.x + g[0][1] * x.y, g[1][0] * x.x + g[1][1] * x.y)
            };
            let mut cons = mesh.fix_rotations();
            let n = 3 * mesh.nodes.len();
            // start: the homogeneous field plus noise of 0.1 nm on the free nodes
            let mut rng = Rng(17);
            let mut u = vec![0.0; n];
            for (a, x) in mesh.nodes.iter().enumerate() {
                let v = field(x);
                u[dof(a, 0)] = v.x + 1e-10 * rng.sym();
                u[dof(a, 1)] = v.y + 1e-10 * rng.sym();
            }
            for j in 0..mesh.nj {
                for i in 0..mesh.ni {
                    if i == 0 || j == 0 || i == mesh.ni - 1 || j == mesh.nj - 1 {
                        let a = mesh.node(i, j);
                        let v = field(&mesh.nodes[a]);
                        for c in 0..2 {
                            cons.push(Constraint {
                                dof: dof(a, c),
                                motion: Motion::Value { value: v[c] },
                            });
                            u[dof(a, c)] = v[c];
                        }
                    }
                }
            }
            let model = one_body_model(DofLayout::planar_solid(), mesh.nodes.clone(), body, cons);
            solve_at_full_load(&model, &mut u);
            let mut err = 0.0f64;
            for (a, x) in mesh.nodes.iter().enumerate() {
                let v = field(x);
                err = err
                    .max((u[dof(a, 0)] - v.x).abs())
                    .max((u[dof(a, 1)] - v.y).abs());
            }
            assert!(
                err < 1e-9 * 1e-9,
                "order {order} {analysis:?}: patch error {err:e} m"
            );
        }
    }
}

/// Goal: small-strain limit at the structural level. Setup: plane-strain block 10 x 10 nm, Q9,
/// bottom on rollers (u_y = 0), x = 0 on rollers, top face pressed by u_y = -1e-15 m (strain
/// 1e-7), sides free. Reference: uniaxial plane-strain stress, sigma = E / (1 - nu^2) eps, force =
/// sigma * width * thickness. Tolerance 1e-6: nonlinear terms O(eps) and Newton's tolerance.
#[test]
fn plane_strain_compression_matches_linear_elasticity() {
    let (e, nu) = (2e9, 0.2);
    let mesh = QuadMesh::rectangle(0.0, 0.0, &graded(1e-8, 2, 1.0), &graded(1e-8, 3, 1.0), 2);
    let body = SolidBody::new(
        "solid",
        NeoHookean::from_young_poisson(e, nu),
        Analysis::PlaneStrain { thickness: 1.0 },
        2,
        &mesh.nodes,
        mesh.elements.clone(),
    )
    .unwrap();
    let mut cons = mesh.fix_rotations();
    let n = 3 * mesh.nodes.len();
    let mut u = vec![0.0; n];
    let d = -1e-15;
    for a in mesh.row(0) {
        cons.push(Constraint {
            dof: dof(a, 1),
            motion: Motion::Fixed,
        });
    }
    for a in mesh.column(0) {
        cons.push(Constraint {
            dof: dof(a, 0),
            motion: Motion::Fixed,
        });
    }
    let top = mesh.row(mesh.nj - 1);
    for &a in &top {
        cons.push(Constraint {
            dof: dof(a, 1),
            motion: Motion::Value { value: d },
        });
        u[dof(a, 1)] = d;
    }
    let model = one_body_model(DofLayout::planar_solid(), mesh.nodes.clone(), body, cons);
    let ws = solve_at_full_load(&model, &mut u);
    let force: f64 = top.iter().map(|&a| ws.r[dof(a, 1)]).sum();
    let expect = e / (1.0 - nu * nu) * (d / 1e-8) * 1e-8;
    assert!(
        ((force - expect) / expect).abs() < 1e-6,
        "force {force:e} vs {expect:e}"
    );
}
