//! `cgcm run` and `cgcm validate` of a 3-D rod scene ([`cgcm::scene::rod3d`]).
//!
//! A run writes, through the same staging directory as a planar run ([`Staging`]):
//! - `scene.resolved.toml`: the scene with every default filled in;
//! - `probes.csv`: one row per recorded step (step 0 is the reference state): `step`,
//!   `load_factor`, `iterations`, `residual`, per probe `<name>.u_x, u_y, u_z` [m] and
//!   `<name>.r_x, r_y, r_z` (the spatial rotation vector `log(Lambda Lambda_0^T)` [rad]), the
//!   reactions `<support>.<dof>` [N or N m] and `strain` [J];
//! - `nodes.csv`: per node the reference position, the displacement and the rotation vector at
//!   the last recorded step;
//! - `modes.csv` (modal): the angular frequencies;
//! - `frames/frame_#####.vtk` and the ParaView series `frames.pvd`: legacy VTK polydata of the
//!   rod drawn by its cross-sections ([`cgcm::scene::rod3d::section_surface`]: a tube or box per
//!   element, polygons) plus the centreline of each element (lines), with the point data
//!   `displacement` and `rotation` (vectors). Static: one frame per recorded step, the series'
//!   `timestep` is the load factor. Modal: one frame of the reference state with each mode's
//!   translational shape as the point vector `mode_<k>` (ParaView: Warp By Vector);
//! - `summary.json` last (its presence says every other file is in place).
//!
//! A failed solve (the library returns no partial path) writes `scene.resolved.toml` and
//! `summary.partial.json` with `"status": "failed"` and the error. A 3-D run has no stop hook:
//! SIGINT and SIGTERM end it at once, leaving the earlier outputs whole.

use super::output::{modes_csv, num, remove_stray, write_atomic, Staging};
use anyhow::{Context, Result};
use cgcm::scene::rod3d::{section_surface, Analysis3Kind, BuiltRod3, Rod3History, Rod3Scene};
use nalgebra::Vector3;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

const PROBE_COLUMNS: [&str; 6] = ["u_x", "u_y", "u_z", "r_x", "r_y", "r_z"];

/// `probes.csv` of a 3-D run.
pub fn probes_csv(h: &Rod3History) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut head: Vec<String> = ["step", "load_factor", "iterations", "residual"]
        .map(String::from)
        .to_vec();
    for p in &h.probe_names {
        head.extend(PROBE_COLUMNS.iter().map(|c| format!("{p}.{c}")));
    }
    head.extend(h.reaction_columns.iter().cloned());
    head.push("strain".into());
    w.write_record(&head)?;
    for s in &h.steps {
        let mut row = vec![
            s.step.to_string(),
            num(s.load_factor),
            s.iterations.to_string(),
            num(s.residual),
        ];
        for p in &s.probes {
            row.extend(p.iter().map(|&x| num(x)));
        }
        row.extend(s.reactions.iter().map(|&x| num(x)));
        row.push(num(s.strain_energy));
        w.write_record(&row)?;
    }
    Ok(w.into_inner()?)
}

fn rotation_vectors(built: &BuiltRod3, s: &cgcm::rod3d::Rod3State) -> Vec<Vector3<f64>> {
    let r0 = &built.model.reference;
    s.q.iter()
        .zip(&r0.q)
        .map(|(q, q0)| (q * q0.inverse()).scaled_axis())
        .collect()
}

/// `nodes.csv` at the last recorded step.
pub fn nodes_csv(built: &BuiltRod3, h: &Rod3History) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "node", "x_ref", "y_ref", "z_ref", "u_x", "u_y", "u_z", "r_x", "r_y", "r_z",
    ])?;
    let s = &h.steps.last().expect("the reference step").state;
    let r0 = &built.model.reference;
    let rot = rotation_vectors(built, s);
    for i in 0..s.x.len() {
        let u = s.x[i] - r0.x[i];
        let mut row = vec![i.to_string()];
        row.extend([r0.x[i].x, r0.x[i].y, r0.x[i].z, u.x, u.y, u.z].map(num));
        row.extend([rot[i].x, rot[i].y, rot[i].z].map(num));
        w.write_record(&row)?;
    }
    Ok(w.into_inner()?)
}

/// One frame as legacy VTK polydata: points are the nodes (the centrelines' vertices) followed by
/// the section surface's vertices; `LINES` the element centrelines, `POLYGONS` the surface.
/// `modes`: translational mode shapes (6 per node) written as point vectors `mode_<k>`.
pub fn vtk_frame(
    built: &BuiltRod3,
    state: &cgcm::rod3d::Rod3State,
    label: &str,
    modes: &[Vec<f64>],
) -> String {
    let surf = section_surface(built, state);
    let n = state.x.len();
    let np = n + surf.points.len();
    let node_of = |k: usize| if k < n { k } else { surf.node[k - n] };
    let r0 = &built.model.reference;
    let rot = rotation_vectors(built, state);
    let title: String = built
        .scene
        .title
        .chars()
        .filter(|c| !c.is_control())
        .take(160)
        .collect();
    let mut s = String::new();
    let _ = writeln!(s, "# vtk DataFile Version 3.0");
    let _ = writeln!(s, "cgcm 3-D rod: {title}; {label}");
    let _ = writeln!(s, "ASCII\nDATASET POLYDATA");
    let _ = writeln!(s, "POINTS {np} double");
    for p in state.x.iter().chain(&surf.points) {
        let _ = writeln!(s, "{:?} {:?} {:?}", p.x, p.y, p.z);
    }
    let size: usize = surf.centrelines.iter().map(|l| l.len() + 1).sum();
    let _ = writeln!(s, "LINES {} {size}", surf.centrelines.len());
    for l in &surf.centrelines {
        let ids: Vec<String> = l.iter().map(usize::to_string).collect();
        let _ = writeln!(s, "{} {}", l.len(), ids.join(" "));
    }
    let size: usize = surf.polygons.iter().map(|p| p.len() + 1).sum();
    let _ = writeln!(s, "POLYGONS {} {size}", surf.polygons.len());
    for p in &surf.polygons {
        let ids: Vec<String> = p.iter().map(|&k| (k + n).to_string()).collect();
        let _ = writeln!(s, "{} {}", p.len(), ids.join(" "));
    }
    let _ = writeln!(s, "POINT_DATA {np}");
    let _ = writeln!(s, "VECTORS displacement double");
    for k in 0..np {
        let i = node_of(k);
        let u = state.x[i] - r0.x[i];
        let _ = writeln!(s, "{:?} {:?} {:?}", u.x, u.y, u.z);
    }
    let _ = writeln!(s, "VECTORS rotation double");
    for k in 0..np {
        let r = rot[node_of(k)];
        let _ = writeln!(s, "{:?} {:?} {:?}", r.x, r.y, r.z);
    }
    for (m, shape) in modes.iter().enumerate() {
        let _ = writeln!(s, "VECTORS mode_{} double", m + 1);
        for k in 0..np {
            let b = 6 * node_of(k);
            let _ = writeln!(s, "{:?} {:?} {:?}", shape[b], shape[b + 1], shape[b + 2]);
        }
    }
    s
}

/// Write the frames and `frames.pvd` into `dir`.
fn write_frames(dir: &Path, built: &BuiltRod3, h: &Rod3History) -> Result<()> {
    let fdir = dir.join("frames");
    std::fs::create_dir_all(&fdir).with_context(|| format!("creating {}", fdir.display()))?;
    let mut pvd = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n",
    );
    let modal = h.kind == Analysis3Kind::Modal;
    for (k, st) in h.steps.iter().enumerate() {
        let name = format!("frame_{k:05}.vtk");
        let label = format!("step {}, load factor {:?}", st.step, st.load_factor);
        let modes: &[Vec<f64>] = if modal { &h.shapes } else { &[] };
        write_atomic(
            &fdir.join(&name),
            vtk_frame(built, &st.state, &label, modes).as_bytes(),
        )?;
        let _ = writeln!(
            pvd,
            "    <DataSet timestep=\"{:?}\" part=\"0\" file=\"frames/{name}\"/>",
            st.load_factor
        );
    }
    pvd.push_str("  </Collection>\n</VTKFile>\n");
    write_atomic(&dir.join("frames.pvd"), pvd.as_bytes())
}

/// A probe's last values in the summary.
#[derive(Serialize)]
struct ProbeSummary {
    node: usize,
    u_x: f64,
    u_y: f64,
    u_z: f64,
    r_x: f64,
    r_y: f64,
    r_z: f64,
}

/// `summary.json` of a 3-D run.
#[derive(Serialize)]
struct Rod3Summary<'a> {
    title: &'a str,
    dimension: u8,
    analysis: &'static str,
    status: &'static str,
    nodes: usize,
    elements: usize,
    dofs: usize,
    free_dofs: usize,
    steps: usize,
    newton_iterations: usize,
    load_factor: f64,
    strain_energy: f64,
    probes: BTreeMap<&'a str, ProbeSummary>,
    reactions: BTreeMap<&'a str, f64>,
    omega: &'a [f64],
}

#[derive(Serialize)]
struct FailedSummary<'a> {
    title: &'a str,
    dimension: u8,
    analysis: &'static str,
    status: &'static str,
    error: String,
}

/// Validate a 3-D scene and build its model.
pub fn validate(scene: &Rod3Scene) -> Result<()> {
    let b = scene.build()?;
    out!(
        "ok: {} (3-D rod, {} analysis, {} segment(s), {} element(s), {} node(s), {} probe(s))",
        scene.title,
        scene.analysis.kind.name(),
        scene.segments.len(),
        b.model.elements.len(),
        b.model.n_nodes(),
        scene.probes.len()
    );
    Ok(())
}

/// Run a 3-D scene into `out`.
pub fn run(path: &Path, scene: &Rod3Scene, out: &Path) -> Result<()> {
    let start = std::time::Instant::now();
    let built = scene
        .build()
        .with_context(|| format!("scene {}", path.display()))?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    remove_stray(out)?;
    let staging = Staging::new(out)?;
    let stage = staging.dir.clone();
    write_atomic(
        &stage.join("scene.resolved.toml"),
        built.scene.resolved_toml()?.as_bytes(),
    )?;
    let kind = built.scene.analysis.kind;
    let h = match built.run() {
        Ok(h) => h,
        Err(e) => {
            let failure = FailedSummary {
                title: &scene.title,
                dimension: 3,
                analysis: kind.name(),
                status: "failed",
                error: e.to_string(),
            };
            return Err(staging.fail(out, &failure, e, path, "no partial path"));
        }
    };
    write_atomic(&stage.join("probes.csv"), &probes_csv(&h)?)?;
    write_atomic(&stage.join("nodes.csv"), &nodes_csv(&built, &h)?)?;
    if !h.omega.is_empty() {
        write_atomic(&stage.join("modes.csv"), &modes_csv(&h.omega)?)?;
    }
    write_frames(&stage, &built, &h)?;
    let last = h.steps.last().expect("the reference step");
    let free = built.model.fixed.iter().filter(|&&f| !f).count();
    let summary = Rod3Summary {
        title: &scene.title,
        dimension: 3,
        analysis: kind.name(),
        status: "complete",
        nodes: built.model.n_nodes(),
        elements: built.model.elements.len(),
        dofs: built.model.fixed.len(),
        free_dofs: free,
        steps: h.steps.len() - 1,
        newton_iterations: h.steps.iter().map(|s| s.iterations).sum(),
        load_factor: last.load_factor,
        strain_energy: last.strain_energy,
        probes: h
            .probe_names
            .iter()
            .zip(&last.probes)
            .zip(&built.probe_nodes)
            .map(|((n, p), &node)| {
                (
                    n.as_str(),
                    ProbeSummary {
                        node,
                        u_x: p[0],
                        u_y: p[1],
                        u_z: p[2],
                        r_x: p[3],
                        r_y: p[4],
                        r_z: p[5],
                    },
                )
            })
            .collect(),
        reactions: h
            .reaction_columns
            .iter()
            .map(String::as_str)
            .zip(last.reactions.iter().copied())
            .collect(),
        omega: &h.omega,
    };
    let mut json = serde_json::to_string_pretty(&summary)?;
    json.push('\n');
    write_atomic(&stage.join("summary.json"), json.as_bytes())?;
    staging.commit(out)?;
    out!(
        "{}: 3-D rod, {} analysis, {} step(s), {} Newton iteration(s)",
        scene.title,
        kind.name(),
        summary.steps,
        summary.newton_iterations
    );
    for (name, p) in h.probe_names.iter().zip(&last.probes) {
        out!(
            "  {name}: u = ({:.6e}, {:.6e}, {:.6e}) m, rotation vector = ({:.6e}, {:.6e}, \
             {:.6e}) rad",
            p[0],
            p[1],
            p[2],
            p[3],
            p[4],
            p[5]
        );
    }
    for (i, w) in h.omega.iter().enumerate() {
        out!("  mode {}: omega = {w:.9e} rad/s", i + 1);
    }
    eprintln!(
        "wrote {} in {:.2} s",
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
