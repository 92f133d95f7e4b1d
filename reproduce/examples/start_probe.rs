//! Diagnosis: the initial static equilibrium of a spatula (`spatula_probe`'s keys: thick=1,
//! pad_thickness=NM, angle=DEG, trust=NM for the Newton trust region, gauss=N or adapt_max=N for the
//! line-load quadrature); prints Newton's residual history, iteration by iteration, and the largest
//! residual components at the end with where they are.
use cgcm::geometry::spatula::SpatulaGeometry;
use cgcm::model::Model;
use cgcm::pulloff::{line_load_for, PullOffSettings};
use cgcm::solve::newton::{newton, NewtonSettings, StepInfo, Workspace};

fn main() -> anyhow::Result<()> {
    let mut g = SpatulaGeometry::default();
    let mut ns = NewtonSettings {
        max_iterations: 100,
        max_increment: Some(PullOffSettings::default().max_newton_increment),
        ..NewtonSettings::default()
    };
    let mut s = PullOffSettings::default();
    for arg in std::env::args().skip(1) {
        let (k, val) = arg.split_once('=').expect("key=value");
        let x: f64 = val.parse()?;
        match k {
            "thick" => g = SpatulaGeometry::thick_neck(),
            "pad_thickness" => {
                g.pad_thickness_heel = x * 1e-9;
                g.pad_thickness_tip = x * 1e-9
            }
            "angle" => g.shaft_angle = x.to_radians(),
            "trust" => ns.max_increment = Some(x * 1e-9),
            "gauss" => {
                s.quadrature = cgcm::adhesion::LineLoadQuadrature::Gauss { points: x as usize }
            }
            "adapt_max" => {
                s.quadrature = cgcm::adhesion::LineLoadQuadrature::Adaptive {
                    points: 8,
                    gap_ratio: 0.5,
                    max_subintervals: x as usize,
                }
            }
            _ => anyhow::bail!("unknown key {k}"),
        }
    }
    let mesh = g.build()?;
    let c = |d: usize, m| cgcm::model::Constraint {
        dof: mesh.top * 3 + d,
        motion: m,
    };
    let model = Model::new(
        mesh.mesh.nodes.clone(),
        vec![
            Box::new(mesh.mesh.elastic_rod()),
            Box::new(line_load_for(&mesh, &s)?),
        ],
        vec![
            c(0, cgcm::model::Motion::Fixed),
            c(1, cgcm::model::Motion::Fixed),
            c(2, cgcm::model::Motion::Fixed),
        ],
    )?;
    let mut ws = Workspace::new(&model)?;
    let mut u = vec![0.0; model.n_dofs()];
    let at = StepInfo {
        step: 1,
        time: 0.0,
        load_factor: 1.0,
    };
    let one = NewtonSettings {
        max_iterations: 1,
        ..ns
    };
    for k in 0..ns.max_iterations {
        let before = u.clone();
        match newton(&model, &mut ws, &mut u, None, &one, at) {
            Ok(rep) => {
                println!("converged at {k}: {:?}", rep.residuals);
                break;
            }
            Err(cgcm::Error::NewtonDiverged { residual, .. }) => {
                let du = u
                    .iter()
                    .zip(&before)
                    .enumerate()
                    .filter(|(i, _)| i % 3 != 2)
                    .map(|(_, (a, b))| (a - b).abs())
                    .fold(0.0, f64::max);
                let (imax, _) = u
                    .iter()
                    .zip(&before)
                    .enumerate()
                    .filter(|(i, _)| i % 3 != 2)
                    .fold((0, 0.0), |m, (i, (a, b))| {
                        if (a - b).abs() > m.1 {
                            (i, (a - b).abs())
                        } else {
                            m
                        }
                    });
                println!(
                    "iteration {k}: residual after {residual:.3e}, |du| {du:.3e} at node {}",
                    imax / 3
                );
            }
            Err(e) => {
                println!("{e}");
                break;
            }
        }
    }
    let z = vec![0.0; u.len()];
    let st = cgcm::model::State {
        u: &u,
        v: &z,
        a: &z,
        time: 0.0,
        load_factor: 1.0,
        c_v: 0.0,
        c_a: 0.0,
    };
    let mut r = vec![0.0; u.len()];
    model.assemble(&st, &mut r, None)?;
    let mut idx: Vec<usize> = (0..r.len())
        .filter(|i| !model.constrained_mask()[*i])
        .collect();
    idx.sort_by(|a, b| r[*b].abs().total_cmp(&r[*a].abs()));
    for &i in idx.iter().take(6) {
        let n = i / 3;
        let x = mesh.mesh.nodes[n];
        println!("dof {i} (node {n}, comp {}): R {:.3e}; X = ({:.2}, {:.2}) nm, u = ({:.3e}, {:.3e}, {:.3e})", i % 3, r[i], x.x * 1e9, x.y * 1e9, u[3*n], u[3*n+1], u[3*n+2]);
    }
    Ok(())
}
