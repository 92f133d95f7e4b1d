//! The 3-D geometrically exact rod (`cgcm::rod3d`): derivative checks, objectivity and path
//! independence, equality with the planar rod, and static reference cases.

mod rod3d_common;
use cgcm::geometry::{mesh_segments, Segment};
use cgcm::model::{dof, DeadLoad, Effect};
use cgcm::rod::shape::node_coordinates;
use cgcm::rod::{Material, SectionProfile, SectionShape};
use cgcm::rod3d::rotation::exp_map;
use cgcm::rod3d::{
    Load3, Rod3Element, Rod3Model, Rod3State, Section3, SectionSource, Static3Settings,
};
use nalgebra::{Matrix3, UnitQuaternion, Vector2, Vector3};
use rod3d_common::{frame, max_abs, planar_clamped_solve, rod_along, ProfileSpan, Rng};
use std::f64::consts::PI;

/// A curved, twisted single element of `order`: nodes on a helix, directors twisted about the
/// tangent, circular or rectangular tapered section.
fn twisted_element(order: usize) -> (Rod3Element, Rod3State) {
    let xi = node_coordinates(order);
    let helix = |s: f64| Vector3::new(0.3 * s.cos(), 0.3 * s.sin(), 0.2 * s);
    let dhelix = |s: f64| Vector3::new(-0.3 * s.sin(), 0.3 * s.cos(), 0.2);
    let (mut x, mut q) = (Vec::new(), Vec::new());
    for &p in xi {
        let s = 0.6 * (1.0 + p);
        x.push(helix(s));
        let t = dhelix(s);
        let f = frame(t, Vector3::z());
        q.push(UnitQuaternion::from_scaled_axis(t.normalize() * (0.5 * s)) * f);
    }
    let profile = SectionProfile {
        start: SectionShape::Rectangle {
            width: 0.04,
            thickness: 0.02,
        },
        end: SectionShape::Rectangle {
            width: 0.03,
            thickness: 0.025,
        },
    };
    let e = Rod3Element::new(
        (0..=order).collect(),
        x.clone(),
        q.clone(),
        SectionSource::Profile {
            profile,
            material: Material::PAPER,
            t_range: [0.2, 0.7],
        },
    )
    .unwrap();
    (e, Rod3State { x, q })
}

/// A deformed state: positions moved by up to 0.1 (about 10 % of the element length) and
/// nodal rotations turned by up to 0.5 rad about random axes.
fn deform(s: &Rod3State, seed: u64) -> Rod3State {
    let mut r = Rng::new(seed);
    Rod3State {
        x: s.x.iter().map(|x| x + r.vec(0.1)).collect(),
        q: s.q.iter().map(|q| exp_map(&r.vec(0.3)) * q).collect(),
    }
}

fn perturbed(s: &Rod3State, a: usize, h: f64) -> Rod3State {
    let mut d = vec![0.0; 6 * s.x.len()];
    d[a] = h;
    let mut p = s.clone();
    p.update(&d);
    p
}

/// Goal: the internal force is the gradient of the element energy and the tangent is the
/// derivative of the internal force, both under the multiplicative rotation update.
/// Setup: one element of order 1, 2, 3 on a helix (radius 0.3, pitch 0.2 per rad), directors
/// twisted by 0.5 rad per unit of the helix parameter, tapered rectangular section, paper
/// material; a deformed state with nodal displacements up to 0.1 and rotations up to 0.5 rad.
/// Reference: central differences, every dof perturbed by `+-h` through `x += h e`, `Lambda <-
/// exp(h e) Lambda` (h = 1e-6 for translations and rotations).
/// Tolerance: 1e-6 of the largest entry (the difference error is ~h^2 ~ 1e-12 relative, the
/// round-off ~eps/h ~ 1e-10). The tangent is unsymmetric here (not at equilibrium): its skew part
/// must be visible (> 1e-6 of the largest entry), and equal `-1/2 hat(f_psi)` on each node's
/// rotation block (1e-9 relative, round-off of the Hessian's symmetry).
#[test]
fn internal_force_and_tangent_match_finite_differences() {
    for order in 1..=3 {
        let (e, s0) = twisted_element(order);
        let s = deform(&s0, 7 + order as u64);
        let n = e.n_dofs();
        let mut f = vec![0.0; n];
        let mut k = vec![0.0; n * n];
        e.internal_force(&s.x, &s.q, &mut f, Some(&mut k));
        let (fmax, kmax) = (max_abs(&f), max_abs(&k));
        let h = 1e-6;
        let (mut ef, mut ek) = (0.0f64, 0.0f64);
        let mut fp = vec![0.0; n];
        let mut fm = vec![0.0; n];
        for b in 0..n {
            let sp = perturbed(&s, b, h);
            let sm = perturbed(&s, b, -h);
            let fd = (e.energy(&sp.x, &sp.q) - e.energy(&sm.x, &sm.q)) / (2.0 * h);
            ef = ef.max((fd - f[b]).abs() / fmax);
            e.internal_force(&sp.x, &sp.q, &mut fp, None);
            e.internal_force(&sm.x, &sm.q, &mut fm, None);
            for a in 0..n {
                let fd = (fp[a] - fm[a]) / (2.0 * h);
                ek = ek.max((fd - k[a * n + b]).abs() / kmax);
            }
        }
        let mut skew = 0.0f64;
        for a in 0..n {
            for b in 0..n {
                skew = skew.max((k[a * n + b] - k[b * n + a]).abs() / kmax);
            }
        }
        let mut skew_law = 0.0f64;
        for i in 0..=order {
            let r = 6 * i + 3;
            let m = Vector3::new(f[r], f[r + 1], f[r + 2]);
            let want = cgcm::rod3d::rotation::skew(&m) * -1.0;
            for a in 0..3 {
                for b in 0..3 {
                    let got = k[(r + a) * n + r + b] - k[(r + b) * n + r + a];
                    skew_law = skew_law.max((got - want[(a, b)]).abs() / kmax);
                }
            }
        }
        eprintln!(
            "order {order}: |f - FD(E)| {ef:.2e}, |K - FD(f)| {ek:.2e} (relative to max), \
             skew part {skew:.2e}, skew part - (-hat f) {skew_law:.2e}"
        );
        assert!(ef < 1e-6, "order {order}: internal force error {ef:e}");
        assert!(ek < 1e-6, "order {order}: tangent error {ek:e}");
        assert!(
            skew > 1e-6,
            "order {order}: the tangent should be unsymmetric here"
        );
        assert!(skew_law < 1e-9, "order {order}: skew part {skew_law:e}");
    }
}

/// Goal: the internal force in closed form and its tangent from first-order duals (the
/// element's evaluation, `cgcm::rod3d::element` module docs) are the derivatives of the
/// element's discrete energy that second-order forward differentiation gives.
/// Setup: the deformed helical elements of the derivative test, orders 1-3, three states each.
/// Reference: `Rod3Element::internal_force_all_dofs` (the energy over jets with every dof
/// seeded: gradient and Hessian, with the multiplicative correction).
/// Tolerance: 1e-12 of the largest entry for the force and the tangent, 1e-13 relative for the
/// energy (two evaluations of the same derivatives in different orders of operations:
/// round-off, observed ~1e-15). The force of the force-only evaluation (over `f64`) and of the
/// tangent evaluation (over duals, whose quotient is a product with the reciprocal) agree to
/// 1e-14 of the largest entry (observed ~1e-16).
#[test]
fn closed_form_force_and_tangent_equal_the_jets() {
    for order in 1..=3 {
        let (e, s0) = twisted_element(order);
        for seed in [3u64, 11, 29] {
            let s = deform(&s0, seed + order as u64);
            let n = e.n_dofs();
            let (mut f, mut k) = (vec![0.0; n], vec![0.0; n * n]);
            let (mut fr, mut kr) = (vec![0.0; n], vec![0.0; n * n]);
            let mut f_only = vec![0.0; n];
            let en = e.internal_force(&s.x, &s.q, &mut f, Some(&mut k));
            let er = e.internal_force_all_dofs(&s.x, &s.q, &mut fr, Some(&mut kr));
            e.internal_force(&s.x, &s.q, &mut f_only, None);
            let de = (en - er).abs() / er.abs();
            let (fmax, kmax) = (max_abs(&fr), max_abs(&kr));
            let (mut ef, mut ek, mut eo) = (0.0f64, 0.0f64, 0.0f64);
            for a in 0..n {
                eo = eo.max((f_only[a] - f[a]).abs() / fmax);
                ef = ef.max((f[a] - fr[a]).abs() / fmax);
                for b in 0..n {
                    ek = ek.max((k[a * n + b] - kr[a * n + b]).abs() / kmax);
                }
            }
            eprintln!(
                "order {order}, seed {seed}: energy {de:.1e}, force {ef:.1e}, tangent {ek:.1e}, \
                 force-only {eo:.1e}"
            );
            assert!(de < 1e-13, "order {order}: energy {de:e}");
            assert!(ef < 1e-12, "order {order}: force {ef:e}");
            assert!(ek < 1e-12, "order {order}: tangent {ek:e}");
            assert!(eo < 1e-14, "order {order}: force-only force {eo:e}");
        }
    }
}

/// Goal: an initially curved and twisted element is stress free in its reference state and in
/// any rigid motion of it.
/// Setup: the helical, twisted elements of the derivative test (orders 1-3), at the reference
/// and after a rigid rotation by 2.1 rad about a skew axis plus a translation (1, -2, 0.5).
/// Reference: zero strain, energy and internal force (the reference strains are subtracted).
/// Tolerance: strains 1e-13 (absolute, they are O(1) quantities times round-off); internal force
/// 1e-8 of EA (round-off of strains ~1e-15 times stiffnesses ~EA).
#[test]
fn the_reference_state_is_stress_free() {
    let rot = UnitQuaternion::from_scaled_axis(Vector3::new(0.8, -1.3, 1.4).normalize() * 2.1);
    for order in 1..=3 {
        let (e, s0) = twisted_element(order);
        let mut moved = s0.rotated(&rot);
        for x in &mut moved.x {
            *x += Vector3::new(1.0, -2.0, 0.5);
        }
        let ea = e.section_at(0.0).ea;
        for s in [&s0, &moved] {
            let g = e
                .strains(&s.x, &s.q)
                .iter()
                .fold(0.0f64, |m, (a, b)| m.max(a.amax()).max(b.amax()));
            let mut f = vec![0.0; e.n_dofs()];
            let w = e.internal_force(&s.x, &s.q, &mut f, None);
            eprintln!(
                "reference order {order}: strains {g:.1e}, energy {w:.1e} J, force {:.1e} EA",
                max_abs(&f) / ea
            );
            assert!(g < 1e-13, "order {order}: strain {g:e}");
            assert!(max_abs(&f) < 1e-8 * ea, "order {order}: force {f:?}");
        }
    }
}

/// Goal: objectivity. A rigid rotation of a deformed state changes neither the strain energy
/// nor the strains, and the internal force rotates with it.
/// Setup: the deformed twisted elements of the derivative test (orders 1-3), rotated rigidly by
/// 2.1 rad about a skew axis (positions and nodal rotations multiplied from the left).
/// Reference: invariance (Crisfield and Jelenic 1999: the interpolation of relative
/// rotations is objective).
/// Tolerance: energy 1e-12 relative; strains 1e-12 of the largest strain; internal force
/// (translational and rotational parts rotated back) 1e-11 of its largest entry.
#[test]
fn strains_and_energy_are_objective() {
    let rot = UnitQuaternion::from_scaled_axis(Vector3::new(0.8, -1.3, 1.4).normalize() * 2.1);
    for order in 1..=3 {
        let (e, s0) = twisted_element(order);
        let s = deform(&s0, 3 + order as u64);
        let r = s.rotated(&rot);
        let (w, wr) = (e.energy(&s.x, &s.q), e.energy(&r.x, &r.q));
        let de = (w - wr).abs() / w;
        let (g, gr) = (e.strains(&s.x, &s.q), e.strains(&r.x, &r.q));
        let scale = g
            .iter()
            .fold(0.0f64, |m, (a, b)| m.max(a.amax()).max(b.amax()));
        let ds = g.iter().zip(&gr).fold(0.0f64, |m, ((a, b), (c, d))| {
            m.max((a - c).amax()).max((b - d).amax())
        }) / scale;
        let n = e.n_dofs();
        let (mut f, mut fr) = (vec![0.0; n], vec![0.0; n]);
        e.internal_force(&s.x, &s.q, &mut f, None);
        e.internal_force(&r.x, &r.q, &mut fr, None);
        let mut df = 0.0f64;
        for i in 0..2 * (order + 1) {
            let v = Vector3::new(f[3 * i], f[3 * i + 1], f[3 * i + 2]);
            let vr = rot.inverse() * Vector3::new(fr[3 * i], fr[3 * i + 1], fr[3 * i + 2]);
            df = df.max((v - vr).amax());
        }
        df /= max_abs(&f);
        eprintln!("order {order}: energy {de:.1e}, strains {ds:.1e}, force {df:.1e}");
        assert!(de < 1e-12, "order {order}: energy changes by {de:e}");
        assert!(ds < 1e-12, "order {order}: strains change by {ds:e}");
        assert!(df < 1e-11, "order {order}: force does not rotate: {df:e}");
    }
}

/// A cantilever of `elements` elements of `order` along the reference curve `curve(s)`
/// (s in [0, 1], with derivative `dcurve`), section frames from `frame(tangent, a3_hint)`,
/// clamped at s = 0; returns the model and the tip node.
fn cantilever(
    elements: usize,
    order: usize,
    curve: &dyn Fn(f64) -> Vector3<f64>,
    dcurve: &dyn Fn(f64) -> Vector3<f64>,
    a3_hint: Vector3<f64>,
    sections: SectionSource,
) -> (Rod3Model, usize) {
    let mut m = rod_along(
        elements,
        order,
        curve,
        dcurve,
        a3_hint,
        sections,
        ProfileSpan::WholeRod,
    );
    m.clamp(0);
    (m, elements)
}

/// Goal: path independence. Loading a curved cantilever into a large 3-D deformation and
/// unloading it along the same load path returns it exactly to its stress-free start.
/// Setup: a quarter-circle cantilever (radius 1 m, circle d = 0.05 m, paper material), 6 elements
/// of order 1, 2, 3; clamped at s = 0.
/// Loads and BCs: dead tip force out of the plane with P R^2 / EI = 6 plus an in-plane component
/// of half that, 8 steps up to lambda = 1 (tip rotations ~1.5 rad) then 8 steps back to 0.
/// Reference: a hyperelastic rod under dead forces returns to its reference state; an
/// interpolation of incremental or total rotation vectors leaves a residual strain
/// (Crisfield and Jelenic 1999).
/// Tolerance: positions 1e-10 R, nodal rotations 1e-10 rad, energy below 1e-18 of the loaded
/// energy (Newton's tolerance and round-off).
#[test]
fn a_load_cycle_returns_to_the_start() {
    let (r0, d): (f64, f64) = (1.0, 0.05);
    let mat = Material::PAPER;
    let ei = mat.youngs_modulus * PI * d.powi(4) / 64.0;
    let p = 6.0 * ei / (r0 * r0);
    let curve = |s: f64| {
        let a = 0.5 * PI * s;
        Vector3::new(r0 * a.sin(), r0 * (1.0 - a.cos()), 0.0)
    };
    let dcurve = |s: f64| {
        let a = 0.5 * PI * s;
        Vector3::new(a.cos(), a.sin(), 0.0)
    };
    for order in 1..=3 {
        let (mut m, tip) = cantilever(
            6,
            order,
            &curve,
            &dcurve,
            Vector3::z(),
            SectionSource::Profile {
                profile: SectionProfile::uniform(SectionShape::Circle { diameter: d }),
                material: mat,
                t_range: [0.0, 1.0],
            },
        );
        m.loads.push(Load3::Force {
            node: tip,
            force: Vector3::new(0.5 * p, 0.0, p),
        });
        let settings = Static3Settings {
            steps: 8,
            ..Default::default()
        };
        let up = m.solve(&settings).expect("loading converges");
        let loaded = up.last().unwrap().state.clone();
        let w1 = m.strain_energy(&loaded);
        let rot = loaded.q[tip].angle_to(&m.reference.q[tip]);
        let down = m
            .solve_from(loaded, 1.0, 0.0, &settings)
            .expect("unloading converges");
        let end = &down.last().unwrap().state;
        let dx = end
            .x
            .iter()
            .zip(&m.reference.x)
            .fold(0.0f64, |a, (x, y)| a.max((x - y).norm()));
        let dq = end
            .q
            .iter()
            .zip(&m.reference.q)
            .fold(0.0f64, |a, (x, y)| a.max(x.angle_to(y)));
        let w0 = m.strain_energy(end);
        eprintln!(
            "cycle order {order}: tip rotation {rot:.3} rad, back: |dx| {dx:.1e} R, |dq| {dq:.1e} \
             rad, energy {:.1e} of loaded",
            w0 / w1
        );
        assert!(rot > 1.0, "the cycle should reach large rotations: {rot}");
        assert!(
            dx < 1e-10 * r0 && dq < 1e-10,
            "order {order}: {dx:e}, {dq:e}"
        );
        assert!(
            w0 < 1e-18 * w1,
            "order {order}: residual energy {w0:e} of {w1:e}"
        );
    }
}

/// Goal: in the plane the 3-D element is the planar element of `cgcm::rod`.
/// Setup: cantilever L = 1 m along x, rectangle w = 0.01 x h = 1e-3 m tapering to 0.008 x 8e-4
/// (thickness in the plane, width out of it), paper material; 8 elements of order 1, 2, 3 from
/// the planar mesher, the 3-D elements built on the same nodes (frames rotated about z by the
/// planar director angle).
/// Loads and BCs: clamped at x = 0; dead tip force (0.3 P, -P) with P L^2 / EI_root = 4 and a
/// tip moment 0.5 EI_root / L, 10 load steps; both solved to a residual 1e-12 relative.
/// Reference: the planar rod (`cgcm::solve::solve_static` on the planar model).
/// Tolerance: tip displacement and rotation within 1e-9 relative (of the tip displacement
/// magnitude, resp. of the rotation): both discretise the same functional with the same
/// interpolation and quadrature, so only the solvers' tolerances and round-off remain.
#[test]
fn planar_cantilever_equals_the_planar_rod() {
    let (l, w, h): (f64, f64, f64) = (1.0, 0.01, 1e-3);
    let mat = Material::PAPER;
    let ei = mat.youngs_modulus * w * h.powi(3) / 12.0;
    let p = 4.0 * ei / (l * l);
    let load = [0.3 * p, -p, 0.5 * ei / l];
    let profile = SectionProfile {
        start: SectionShape::Rectangle {
            width: w,
            thickness: h,
        },
        end: SectionShape::Rectangle {
            width: 0.8 * w,
            thickness: 0.8 * h,
        },
    };
    for order in 1..=3 {
        let seg = Segment::polyline(
            vec![Vector2::zeros(), Vector2::new(l, 0.0)],
            8,
            order,
            profile,
            mat,
        );
        let mesh = mesh_segments(&[seg]).unwrap();
        let tip = mesh.node_near(Vector2::new(l, 0.0));
        let root = mesh.node_near(Vector2::zeros());
        let effects: Vec<Box<dyn Effect>> = vec![
            Box::new(mesh.elastic_rod()),
            Box::new(DeadLoad {
                loads: (0..3).map(|c| (dof(tip, c), load[c])).collect(),
            }),
        ];
        let planar = planar_clamped_solve(&mesh, effects, root, tip);

        // the same mesh in 3-D
        let mut m3 = Rod3Model::from_planar_mesh(&mesh).unwrap();
        m3.clamp(root);
        m3.loads.push(Load3::Force {
            node: tip,
            force: Vector3::new(load[0], load[1], 0.0),
        });
        m3.loads.push(Load3::Moment {
            node: tip,
            moment: Vector3::new(0.0, 0.0, load[2]),
        });
        let steps = m3
            .solve(&Static3Settings {
                steps: 10,
                rel_tol: 1e-12,
                ..Default::default()
            })
            .expect("3-D solve");
        let s = &steps.last().unwrap().state;
        let du = s.x[tip] - m3.reference.x[tip];
        let rot = (s.q[tip] * m3.reference.q[tip].inverse()).scaled_axis();
        let umag = planar[0].hypot(planar[1]);
        let eu =
            ((du.x - planar[0]).powi(2) + (du.y - planar[1]).powi(2) + du.z.powi(2)).sqrt() / umag;
        let er = ((rot.z - planar[2]).abs() + rot.x.abs() + rot.y.abs()) / planar[2].abs();
        eprintln!(
            "planar order {order}: tip ({:.6}, {:.6}) rot {:.6}; 3-D vs planar: displacement \
             {eu:.1e}, rotation {er:.1e}",
            planar[0], planar[1], planar[2]
        );
        assert!(
            planar[2].abs() > 0.5,
            "large rotation expected: {}",
            planar[2]
        );
        assert!(
            eu < 1e-9,
            "order {order}: tip displacement differs by {eu:e}"
        );
        assert!(er < 1e-9, "order {order}: tip rotation differs by {er:e}");
    }
}

/// Roll-up of a straight cantilever by an end moment about `n`, returning the tip error after
/// the full circle and the worst error along the path (relative to L), and the rotation error.
fn roll_up(order: usize, elements: usize, steps: usize, follower: bool) -> (f64, f64, f64) {
    let l = 1.0;
    let d = 0.01;
    let mat = Material::PAPER;
    // rod axis t and bending axis n, both skew to the global axes, n orthogonal to t
    let t = Vector3::<f64>::new(1.0, 2.0, 2.0).normalize();
    let n = Vector3::<f64>::new(2.0, 1.0, -2.0).normalize();
    assert!(t.dot(&n).abs() < 1e-15);
    let b = n.cross(&t);
    let sec = Section3::from_shape(&SectionShape::Circle { diameter: d }, &mat);
    let (mut m, tip) = cantilever(
        elements,
        order,
        &|s| s * l * t,
        &|_| t,
        n,
        SectionSource::Uniform(sec),
    );
    let m_end = 2.0 * PI * sec.ei3 / l;
    m.loads.push(if follower {
        Load3::FollowerMoment {
            node: tip,
            moment: m.reference.q[tip].inverse() * (m_end * n),
        }
    } else {
        Load3::Moment {
            node: tip,
            moment: m_end * n,
        }
    });
    let path = m
        .solve(&Static3Settings {
            steps,
            ..Default::default()
        })
        .expect("roll-up converges");
    let (mut worst, mut rot_err) = (0.0f64, 0.0f64);
    for st in &path {
        let mm = st.load_factor * m_end;
        let phi = mm * l / sec.ei3;
        let r = sec.ei3 / mm;
        let want = r * phi.sin() * t + r * (1.0 - phi.cos()) * b;
        worst = worst.max((st.state.x[tip] - want).norm() / l);
        let q_want = UnitQuaternion::from_scaled_axis(phi * n) * m.reference.q[tip];
        rot_err = rot_err.max(st.state.q[tip].angle_to(&q_want));
    }
    let last = &path.last().unwrap().state;
    (last.x[tip].norm() / l, worst, rot_err)
}

/// Goal: large-rotation pure bending out of every coordinate plane: the end moment M = 2 pi EI/L
/// rolls a straight cantilever into a full circle.
/// Setup: L = 1 m along t = (1, 2, 2)/3, circle d = 0.01 m (L/d = 100), paper material; directors
/// a1 = t, a3 = n = (2, 1, -2)/3 (the bending axis, skew to all global axes); order 1 with 8, 16,
/// 32 elements, orders 2 and 3 with 4, 8, 16; clamped at the origin.
/// Loads and BCs: dead end moment M n with M = 2 pi EI / L, 16 load steps.
/// Reference: closed form (Simo and Vu-Quoc 1986; docs/physics.md Sec. 4 in 2-D): an arc
/// of curvature M / EI in the plane (t, n x t); tip at (EI/M) [sin(ML/EI) t + (1 - cos(ML/EI))
/// (n x t)], rotated by ML/EI about n; at the full load the tip is back at the clamp.
/// Tolerance: the tip rotation is exact (constant curvature lies in the CJ interpolation space):
/// 1e-9 rad (measured < 2e-14). At the full circle the tip closes on the clamp to round-off
/// (every element turns by the same angle, so the chords sum to zero): 1e-12 L (measured 7e-15).
/// Along the path the tip position error is the interpolation of the arc by polynomials and
/// falls at the rate 2p, p the order: measured worst errors 4.8e-3, 1.2e-3, 3.0e-4 L (order 1;
/// 8, 16, 32 elements), 1.4e-4, 8.5e-6, 5.2e-7 L (order 2; 4, 8, 16), 5.0e-7, 7.4e-9, 1.1e-10 L
/// (order 3; 4, 8, 16), rates 2.00, 4.01, 6.02. Asserted: the observed rate between the two
/// finest meshes above 2p - 0.3, and the finest error below 1e-3, 1e-6, 1e-8 L.
#[test]
fn end_moment_about_a_skew_axis_rolls_a_full_circle() {
    for (order, meshes, bound) in [
        (1, [8, 16, 32], 1e-3),
        (2, [4, 8, 16], 1e-6),
        (3, [4, 8, 16], 1e-8),
    ] {
        let mut errs = Vec::new();
        for &ne in &meshes {
            let (closure, worst, rot) = roll_up(order, ne, 16, false);
            eprintln!(
                "roll-up order {order}, {ne} elements: tip to clamp {closure:.3e} L, worst \
                 along the path {worst:.3e} L, rotation error {rot:.1e} rad"
            );
            assert!(rot < 1e-9, "order {order}, {ne}: rotation error {rot:e}");
            assert!(
                closure < 1e-12,
                "order {order}, {ne}: tip misses the clamp by {closure:e}"
            );
            errs.push(closure.max(worst));
        }
        let rate = (errs[1] / errs[2]).log2();
        eprintln!(
            "roll-up order {order}: observed rate {rate:.2} (expected {})",
            2 * order
        );
        assert!(
            rate > 2.0 * order as f64 - 0.3,
            "order {order}: rate {rate}"
        );
        assert!(errs[2] < bound, "order {order}: error {:e}", errs[2]);
    }
}

/// The Bathe-Bolourchi bend: tip position at each load factor of `loads`.
fn bend(order: usize, elements: usize, sec: Section3, steps: usize) -> Vec<(f64, Vector3<f64>)> {
    let r = 100.0;
    let arc = PI / 4.0;
    let (mut m, tip) = cantilever(
        elements,
        order,
        &|s| Vector3::new(r * (1.0 - (arc * s).cos()), r * (arc * s).sin(), 0.0),
        &|s| Vector3::new((arc * s).sin(), (arc * s).cos(), 0.0),
        Vector3::z(),
        SectionSource::Uniform(sec),
    );
    m.loads.push(Load3::Force {
        node: tip,
        force: Vector3::new(0.0, 0.0, 600.0),
    });
    let path = m
        .solve(&Static3Settings {
            steps,
            ..Default::default()
        })
        .expect("bend converges");
    path.iter()
        .map(|st| (600.0 * st.load_factor, st.state.x[tip]))
        .collect()
}

/// Goal: a large 3-D deformation of an initially curved rod (bending, torsion, coupling): the
/// classical 45-degree bend.
/// Setup: a 45-degree arc of radius 100 in the x-y plane, `x = 100 (1 - cos s)`, `y = 100 sin s`
/// (the coordinates of Simo and Vu-Quoc 1986, tip at (29.29, 70.71, 0)), unit square section,
/// E = 1e7, G = E/2: EA = 1e7, GA2 = GA3 = 5e6, EI2 = EI3 = 1e7/12, GJ = 5e6/6 = 833333 (the
/// stiffnesses of Simo and Vu-Quoc 1986 and Crisfield 1990, who take J = I2 + I3 and no shear
/// coefficient); clamped at s = 0; 8 linear or 4 quadratic elements.
/// Loads and BCs: dead tip force in +z, 600 in 6 steps (300 at step 3).
/// Reference: tip positions (x, y, z) with 8 linear elements of Simo and Vu-Quoc 1986 (Part II,
/// the 45-degree bend table): (15.79, 47.23, 53.37) at 600 (as commonly cited from that table;
/// it agrees with Bathe and Bolourchi 1979's (15.9, 47.2, 53.4), their tip displacement
/// (-13.4, -23.5, 53.4) as listed in the OpenFAST r-test `bd_curved_beam` README, added to the
/// undeformed tip) and (22.33, 58.84, 40.08) at 300 (recalled from the same table; not re-read
/// from the paper in this work, no copy was at hand).
/// Tolerance: each coordinate within 1 % of the published tip position's magnitude
/// (|x_tip| ~ 74), which covers the scatter between the published solutions (~0.3).
#[test]
fn bathe_bolourchi_bend() {
    let sec = Section3 {
        ea: 1e7,
        ga2: 5e6,
        ga3: 5e6,
        gj: 5e6 / 6.0,
        ei2: 1e7 / 12.0,
        ei3: 1e7 / 12.0,
        rho_a: 1.0,
        rho_i2: 1.0 / 12.0,
        rho_i3: 1.0 / 12.0,
    };
    let refs = [
        (300.0, Vector3::new(22.33, 58.84, 40.08)),
        (600.0, Vector3::new(15.79, 47.23, 53.37)),
    ];
    for (order, ne) in [(1, 8), (2, 4)] {
        let path = bend(order, ne, sec, 6);
        for (p, want) in refs {
            let got = path
                .iter()
                .find(|(l, _)| (l - p).abs() < 1e-9)
                .map(|(_, x)| *x)
                .unwrap();
            let err = (got - want).amax() / want.norm();
            eprintln!(
                "bend order {order} x {ne}, P = {p}: tip ({:.3}, {:.3}, {:.3}) vs ({}, {}, {}): \
                 {err:.2e} of |x|",
                got.x, got.y, got.z, want.x, want.y, want.z
            );
            assert!(err < 1e-2, "order {order}, P = {p}: {got:?} vs {want:?}");
        }
    }
    // the same stiffnesses on a fine mesh: the published 8-element values are within 1 % of
    // the converged solution (printed: the discretisation error of the coarse meshes)
    let fine = bend(2, 32, sec, 6);
    let conv = fine.last().unwrap().1;
    let err = (conv - refs[1].1).amax() / refs[1].1.norm();
    eprintln!(
        "bend 32 quadratic, P = 600: tip ({:.3}, {:.3}, {:.3}): {err:.2e} of |x| from the \
         published 8-element value",
        conv.x, conv.y, conv.z
    );
    assert!(err < 1e-2, "converged tip {conv:?}");
    // with the St-Venant torsion constant of the square (J = 0.1406, not 1/6) and kGA = 5/6 G A
    let stv = Section3 {
        ga2: 5.0 / 6.0 * 5e6,
        ga3: 5.0 / 6.0 * 5e6,
        gj: 5e6
            * cgcm::rod3d::section::torsion_constant(&SectionShape::Rectangle {
                width: 1.0,
                thickness: 1.0,
            }),
        ..sec
    };
    let x = bend(2, 32, stv, 6).last().unwrap().1;
    eprintln!(
        "bend 32 quadratic, St-Venant J and kGA = 5/6 GA, P = 600: tip ({:.3}, {:.3}, {:.3})",
        x.x, x.y, x.z
    );
    assert!(
        (x - conv).norm() > 0.1,
        "the torsion constant should matter: {x:?} vs {conv:?}"
    );
}

/// Goal: the follower moment and its load stiffness. A moment with fixed material components
/// about the bending axis stays about the same spatial axis during the roll-up, so it gives the
/// same circle as the dead moment.
/// Setup: the skew roll-up of `end_moment_about_a_skew_axis_rolls_a_full_circle`, order 2 with
/// 8 elements, 16 load steps.
/// Loads and BCs: follower end moment with material components `Lambda_0^T M n`.
/// Reference: the dead-moment solution (itself checked against the closed form).
/// Tolerance: equal to 1e-12 L and 1e-12 rad (both Newton-converged to round-off).
#[test]
fn follower_moment_rolls_the_same_circle() {
    let dead = roll_up(2, 8, 16, false);
    let follower = roll_up(2, 8, 16, true);
    eprintln!("follower vs dead: {follower:?} vs {dead:?}");
    assert!((dead.0 - follower.0).abs() < 1e-12);
    assert!((dead.1 - follower.1).abs() < 1e-12);
    assert!(follower.2 < 1e-9);
}

/// Goal: combined bending and torsion: a dead end moment with components along and across the
/// rod rolls it into a helix.
/// Setup: straight cantilever L = 1 m along t = (1, 2, 2)/3, circle d = 0.01 m (EI2 = EI3),
/// paper material (GJ/EI = 1/(1 + nu)); orders 1, 2, 3 with 8/16/32, 4/8/16, 4/8/16 elements;
/// clamped at the origin.
/// Loads and BCs: dead end moment m = 1.2 pi EI/L n + 0.8 pi EI/L t (n = (2, 1, -2)/3), 12 steps.
/// Reference: closed form. Without an end force the internal force vanishes (Gamma = 0,
/// phi' = a1) and the spatial internal moment is m everywhere, so `a1' = (m x a1)/EI`: the
/// tangent precesses about m at the rate |m|/EI and the centreline is a helix of axis m,
/// `phi(L) = (a1.e) e L + sin(wL)/w a_perp + (1 - cos(wL))/w e x a_perp` (w = |m|/EI, e = m/|m|,
/// a_perp = t - (t.e) e). The section rotation is `Lambda(L) = exp(L m/EI) Lambda_0 exp(L tau
/// E1)` with the twist rate `tau = (m.t)(1/GJ - 1/EI)`.
/// Tolerance: the material curvature is not constant (it turns about a1 at the rate tau), so
/// the element does not reproduce it exactly; the tip position error must fall at a rate above
/// 2p - 0.5 between the two finest meshes and the finest below 1e-3 L, 1e-6 L, 1e-8 L (orders 1, 2,
/// 3), the tip rotation error below 10 times the position error (in rad, per L). Measured tip
/// errors 5.7e-3, 1.4e-3, 3.5e-4 L (order 1), 1.4e-4, 8.3e-6, 5.1e-7 L (order 2), 2.9e-7, 4.3e-9,
/// 6.7e-11 L (order 3): rates 2.00, 4.01, 6.01; rotation errors 0.2-0.4 of the position errors.
#[test]
fn end_moment_and_torque_roll_a_helix() {
    let l = 1.0;
    let mat = Material::PAPER;
    let sec = Section3::from_shape(&SectionShape::Circle { diameter: 0.01 }, &mat);
    let t = Vector3::<f64>::new(1.0, 2.0, 2.0).normalize();
    let n = Vector3::<f64>::new(2.0, 1.0, -2.0).normalize();
    let ei = sec.ei3;
    let m_vec = 1.2 * PI * ei / l * n + 0.8 * PI * ei / l * t;
    let w = m_vec.norm() / ei;
    let e = m_vec / m_vec.norm();
    let a_perp = t - t.dot(&e) * e;
    let x_want = t.dot(&e) * e * l
        + (w * l).sin() / w * a_perp
        + (1.0 - (w * l).cos()) / w * e.cross(&a_perp);
    let tau = m_vec.dot(&t) * (1.0 / sec.gj - 1.0 / ei);
    for (order, meshes, bound) in [
        (1, [8, 16, 32], 1e-3),
        (2, [4, 8, 16], 1e-6),
        (3, [4, 8, 16], 1e-8),
    ] {
        let mut errs = Vec::new();
        for &ne in &meshes {
            let (mut m, tip) = cantilever(
                ne,
                order,
                &|s| s * l * t,
                &|_| t,
                n,
                SectionSource::Uniform(sec),
            );
            m.loads.push(Load3::Moment {
                node: tip,
                moment: m_vec,
            });
            let path = m
                .solve(&Static3Settings {
                    steps: 12,
                    ..Default::default()
                })
                .expect("helix converges");
            let s = &path.last().unwrap().state;
            let q_want = UnitQuaternion::from_scaled_axis(l * m_vec / ei)
                * m.reference.q[tip]
                * UnitQuaternion::from_scaled_axis(Vector3::x() * (l * tau));
            let ex = (s.x[tip] - x_want).norm() / l;
            let eq = s.q[tip].angle_to(&q_want);
            eprintln!(
                "helix order {order}, {ne} elements: tip error {ex:.3e} L, rotation error {eq:.3e} rad"
            );
            assert!(
                eq < 10.0 * ex.max(1e-14),
                "order {order}, {ne}: rotation error {eq:e}"
            );
            errs.push(ex);
        }
        let rate = (errs[1] / errs[2]).log2();
        eprintln!("helix order {order}: observed rate {rate:.2}");
        assert!(
            rate > 2.0 * order as f64 - 0.5,
            "order {order}: rate {rate}"
        );
        assert!(errs[2] < bound, "order {order}: error {:e}", errs[2]);
    }
}

/// Goal: the mass matrix carries the rod's mass and rotary inertia.
/// Setup: a straight rod L = 2 m along t = (1, 2, 2)/3 from the origin, rectangle w = 0.05 x
/// h = 0.02 m, paper material, directors a1 = t, a3 = n = (2, 1, -2)/3; 3 elements of order 1, 2,
/// 3, assembled.
/// Reference: a rigid motion (translation velocity v, spin omega: nodal velocities
/// v + omega x x_I, nodal spins omega) has kinetic energy 1/2 (rho A L |v|^2 + 2 v . (omega x
/// c) rho A L + omega . I_O omega) with c the centre L/2 t and the inertia tensor about the origin
/// I_O = rho A L^3/3 (I - t t^T) + L Lambda_0 rho diag(I2 + I3, I2, I3) Lambda_0^T (a slender bar
/// plus the sections' own rotary inertia).
/// Tolerance: 1e-12 relative (the rigid modes are interpolated exactly and the rule is exact).
#[test]
fn mass_matrix_gives_total_mass_and_rotary_inertia() {
    let l = 2.0;
    let mat = Material::PAPER;
    let shape = SectionShape::Rectangle {
        width: 0.05,
        thickness: 0.02,
    };
    let sec = Section3::from_shape(&shape, &mat);
    let t = Vector3::<f64>::new(1.0, 2.0, 2.0).normalize();
    let n = Vector3::<f64>::new(2.0, 1.0, -2.0).normalize();
    let v = Vector3::new(0.3, -0.2, 0.5);
    let om = Vector3::new(-0.7, 0.4, 0.9);
    for order in 1..=3 {
        let (m, _) = cantilever(
            3,
            order,
            &|s| s * l * t,
            &|_| t,
            n,
            SectionSource::Profile {
                profile: SectionProfile::uniform(shape),
                material: mat,
                t_range: [0.0, 1.0],
            },
        );
        let nn = m.n_nodes();
        let mut rigid = vec![0.0; 6 * nn];
        for (i, x) in m.reference.x.iter().enumerate() {
            let vi = v + om.cross(x);
            for c in 0..3 {
                rigid[6 * i + c] = vi[c];
                rigid[6 * i + 3 + c] = om[c];
            }
        }
        let mut ke = 0.0;
        let mut me = vec![0.0; 24 * 24];
        for e in &m.elements {
            let nd = e.n_dofs();
            let (x, q) = cgcm::rod3d::statics::gather(e, &m.reference);
            e.mass(&x, &q, &mut me);
            let dofs: Vec<usize> = e
                .nodes()
                .iter()
                .flat_map(|&i| (0..6).map(move |c| 6 * i + c))
                .collect();
            for a in 0..nd {
                for b in 0..nd {
                    ke += 0.5 * rigid[dofs[a]] * me[a * nd + b] * rigid[dofs[b]];
                    assert_eq!(me[a * nd + b], me[b * nd + a]);
                }
            }
        }
        let mass = sec.rho_a * l;
        let lam0 = m.reference.q[0].to_rotation_matrix().into_inner();
        let j = Matrix3::from_diagonal(&Vector3::new(
            sec.rho_i2 + sec.rho_i3,
            sec.rho_i2,
            sec.rho_i3,
        ));
        let i_o = mass * l * l / 3.0 * (Matrix3::identity() - t * t.transpose())
            + l * lam0 * j * lam0.transpose();
        let want = 0.5
            * (mass * v.norm_squared()
                + 2.0 * v.dot(&om.cross(&(0.5 * l * t))) * mass
                + om.dot(&(i_o * om)));
        let err = (ke - want).abs() / want;
        eprintln!(
            "mass order {order}: rigid-motion kinetic energy {ke:.12e} vs {want:.12e} ({err:.1e})"
        );
        assert!(err < 1e-12, "order {order}: {ke} vs {want}");
    }
}
