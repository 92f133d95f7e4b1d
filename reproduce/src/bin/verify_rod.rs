//! Verification panel of the geometrically exact rod: writes `figures/verification/rod/`
//! (CSV data, `rod.svg`, `README.md`).
//!
//! (i) tip-deflection error of the tapered, tip-loaded cantilever against mesh size, orders 1-3,
//!     against the converged reference of the scikit-fem generator (`verification/data/skfem/`);
//! (ii) the tip-loaded elastica for k = P L^2/EI = 1, 2, 5, 10 against the tip values of
//!      docs/physics.md Sec. 4;
//! (iii) the first five bending frequencies of the uniform and tapered cantilevers against
//!      scikit-fem (consistent mass), on the thinned similar rod of `verification/tests/rod_vs_skfem.rs`.
//!
//! The headline numbers are asserted in `tests/rod/` and `verification/tests/rod_vs_skfem.rs`.
//! Run: `cargo run --release -p reproduce --bin verify_rod`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use cgcm::geometry::{Cantilever, RodMesh};
use cgcm::model::{dof, Model};
use cgcm::rod::{Material, SectionProfile, SectionShape};
use cgcm::solve::{modal_analysis, solve_static, StaticSettings};
use reproduce::plot::{panels, write_csv, Chart, Series, Style};

const MAT: Material = Material::PAPER;
// the scikit-fem beams (verification/python/skfem_beams.py)
const L: f64 = 1e-6;
const B: f64 = 100e-9;
const H_UNIFORM: f64 = 10e-9;
const H0: f64 = 20e-9;
const H1: f64 = 10e-9;
const P: f64 = 1e-12;
const LOAD_SCALE: f64 = 1e-4;
const THIN: f64 = 0.05;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Column `name` of a `#`-commented CSV table.
fn column(path: &Path, name: &str) -> Result<Vec<f64>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("{}", path.display()))?;
    let mut lines = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    let header: Vec<&str> = lines.next().context("no header")?.split(',').collect();
    let i = header
        .iter()
        .position(|h| h.trim() == name)
        .with_context(|| format!("column {name} in {}", path.display()))?;
    lines
        .map(|l| Ok(l.split(',').nth(i).context("short row")?.trim().parse()?))
        .collect()
}

fn rect(w: f64, h: f64) -> SectionShape {
    SectionShape::Rectangle {
        width: w,
        thickness: h,
    }
}

/// A clamped cantilever along +x of length `l` with dead tip loads `(f_x, f_y, m)`.
fn cantilever(
    l: f64,
    elements: usize,
    order: usize,
    profile: SectionProfile,
    tip_load: [f64; 3],
) -> Result<(Model, RodMesh, usize)> {
    let c = Cantilever::new(l, elements, order, profile, MAT, tip_load)?;
    Ok((c.model, c.mesh, c.tip))
}

fn tapered(scale: f64) -> SectionProfile {
    SectionProfile {
        start: rect(B, scale * H0),
        end: rect(B, scale * H1),
    }
}

fn main() -> Result<()> {
    reproduce::cli::no_options(
        "verify_rod",
        "Verification panel of the geometrically exact rod (writes figures/verification/rod)",
    );
    let out = workspace().join("figures/verification/rod");
    std::fs::create_dir_all(&out)?;
    let skfem = workspace().join("verification/data/skfem");

    // (i) convergence of the tapered tip deflection
    let w_eb = *column(&skfem.join("static_tapered_tip.csv"), "w_ref_m")?
        .last()
        .context("empty table")?;
    let (xg, wg) = cgcm::rod::shape::gauss_legendre(40);
    let kga = |x: f64| 5.0 / 6.0 * MAT.shear_modulus() * B * (H0 + (H1 - H0) * x / L);
    let w_shear: f64 = xg
        .iter()
        .zip(&wg)
        .map(|(&t, &w)| 0.5 * L * w * P / kga(0.5 * L * (1.0 + t)))
        .sum();
    let w_ref = w_eb + w_shear;
    let mut conv_rows = Vec::new();
    let mut conv_series = Vec::new();
    for order in 1..=3usize {
        let meshes: &[usize] = match order {
            1 => &[1, 2, 4, 8, 16, 32, 64],
            2 => &[1, 2, 4, 8, 16, 32],
            _ => &[1, 2, 4, 6, 8, 12],
        };
        let mut pts = Vec::new();
        for &n in meshes {
            let (mut model, _, tip) =
                cantilever(L, n, order, tapered(1.0), [0.0, -LOAD_SCALE * P, 0.0])?;
            let path = solve_static(
                &mut model,
                None,
                &StaticSettings {
                    steps: 1,
                    ..Default::default()
                },
            )?;
            let w = -path.last().u[dof(tip, 1)] / LOAD_SCALE;
            let e = ((w - w_ref) / w_ref).abs();
            conv_rows.push(vec![order as f64, n as f64, 1.0 / n as f64, w, e]);
            pts.push((1.0 / n as f64, e));
        }
        conv_series.push(Series::new(
            format!("order {order}"),
            pts,
            Style::line_markers(order - 1),
        ));
    }
    for (p, c) in [(2.0, 1e-2), (4.0, 2e-2), (6.0, 3e-3)] {
        let pts = vec![(0.05, c * 0.05f64.powf(p)), (0.5, c * 0.5f64.powf(p))];
        conv_series.push(Series::new(format!("h^{p}"), pts, Style::line(6)));
    }
    write_csv(
        &out.join("convergence.csv"),
        &[
            "generator: reproduce/src/bin/verify_rod.rs",
            "tapered cantilever (h 20 -> 10 nm, b = 100 nm, L = 1 um, E = 2 GPa, nu = 0.2), tip load; rod at 1e-4 of P = 1e-12 N, scaled back",
            "reference: w_ref_m of verification/data/skfem/static_tapered_tip.csv (Euler-Bernoulli quadrature) + Timoshenko shear deflection int P/(kappa G A) dx",
            "rel_error = |w_tip/w_ref - 1|; asserted rates in verification/tests/rod_vs_skfem.rs",
        ],
        &["order", "elements", "h_over_l", "w_tip_m", "rel_error"],
        &conv_rows,
    )?;

    // (ii) elastica
    let (le, we, he): (f64, f64, f64) = (1.0, 0.01, 1e-3);
    let ei = MAT.youngs_modulus * we * he.powi(3) / 12.0;
    let k_max = 10.0;
    let (mut model, mesh, tip) = cantilever(
        le,
        20,
        2,
        SectionProfile::uniform(rect(we, he)),
        [0.0, -k_max * ei / (le * le), 0.0],
    )?;
    let path = solve_static(
        &mut model,
        None,
        &StaticSettings {
            steps: 10,
            ..Default::default()
        },
    )?;
    let table = [
        (1.0, 0.05643, 0.30172, 0.46135),
        (2.0, 0.16064, 0.49346, 0.78175),
        (5.0, 0.38763, 0.71379, 1.21537),
        (10.0, 0.55500, 0.81061, 1.43029),
    ];
    let mut ela_rows = Vec::new();
    let mut tip_rows = Vec::new();
    let mut ela_series = Vec::new();
    for (i, &(k, u_ref, w_ref, rot_ref)) in table.iter().enumerate() {
        let st = path
            .steps
            .iter()
            .find(|s| (s.load_factor * k_max - k).abs() < 1e-9)
            .context("load step")?;
        let mut pts = Vec::new();
        for &nid in &mesh.segment_nodes[0] {
            let x = mesh.nodes[nid].x + st.u[dof(nid, 0)];
            let y = mesh.nodes[nid].y + st.u[dof(nid, 1)];
            ela_rows.push(vec![k, mesh.nodes[nid].x / le, x / le, y / le]);
            pts.push((x / le, y / le));
        }
        ela_series.push(Series::new(format!("k = {k}"), pts, Style::line(i)));
        let (ux, uy, th) = (st.u[dof(tip, 0)], st.u[dof(tip, 1)], st.u[dof(tip, 2)]);
        tip_rows.push(vec![k, -ux / le, u_ref, -uy / le, w_ref, -th, rot_ref]);
    }
    ela_series.push(Series::new(
        "tip, docs/physics.md table",
        table.iter().map(|t| (1.0 - t.1, -t.2)).collect(),
        Style::markers(6),
    ));
    write_csv(
        &out.join("elastica.csv"),
        &[
            "generator: reproduce/src/bin/verify_rod.rs",
            "tip-loaded cantilever elastica, L = 1 m, rectangle 0.01 x 1e-3 m (L/h = 1000), 20 quadratic elements, dead load -P in y, k = P L^2/EI",
            "deformed centreline at the nodes: s_over_l = reference arc length, (x, y)/L current position",
        ],
        &["k", "s_over_l", "x_over_l", "y_over_l"],
        &ela_rows,
    )?;
    write_csv(
        &out.join("elastica_tip.csv"),
        &[
            "generator: reproduce/src/bin/verify_rod.rs",
            "rod tip shortening u/L, deflection w/L, rotation [rad] against the docs/physics.md Sec. 4 table (Mattiasson 1981)",
        ],
        &["k", "u_over_l", "u_over_l_ref", "w_over_l", "w_over_l_ref", "rotation_rad", "rotation_ref_rad"],
        &tip_rows,
    )?;

    // (iii) frequencies
    let fpath = skfem.join("frequencies.csv");
    let mut freq_rows = Vec::new();
    let mut freq_series = Vec::new();
    for (si, (name, h0, h1)) in [("uniform", H_UNIFORM, H_UNIFORM), ("tapered", H0, H1)]
        .into_iter()
        .enumerate()
    {
        let profile = SectionProfile {
            start: rect(B, THIN * h0),
            end: rect(B, THIN * h1),
        };
        let (model, _, _) = cantilever(L, 20, 3, profile, [0.0; 3])?;
        let modes = modal_analysis(&model, &vec![0.0; model.n_dofs()], 5)?;
        let reference = column(&fpath, &format!("omega_{name}_extrap_rad_s"))?;
        let skfem40 = column(&fpath, &format!("omega_{name}_rad_s"))?;
        let mut rod_pts = Vec::new();
        let mut sk_pts = Vec::new();
        for k in 0..5 {
            let w = modes.omega[k] / THIN;
            let d_rod = w / reference[k] - 1.0;
            let d_sk = skfem40[k] / reference[k] - 1.0;
            freq_rows.push(vec![
                si as f64,
                (k + 1) as f64,
                reference[k],
                w,
                d_rod,
                skfem40[k],
                d_sk,
            ]);
            rod_pts.push(((k + 1) as f64, 1e6 * d_rod));
            sk_pts.push(((k + 1) as f64, 1e6 * d_sk));
        }
        freq_series.push(Series::new(
            format!("rod, {name}"),
            rod_pts,
            Style::line_markers(2 * si),
        ));
        freq_series.push(Series::new(
            format!("scikit-fem 40 el., {name}"),
            sk_pts,
            Style::markers(2 * si + 1),
        ));
    }
    write_csv(
        &out.join("frequencies.csv"),
        &[
            "generator: reproduce/src/bin/verify_rod.rs",
            "section 0 = uniform (h = 10 nm), 1 = tapered (20 -> 10 nm); b = 100 nm, L = 1 um",
            "reference: omega_*_extrap_rad_s of verification/data/skfem/frequencies.csv (Richardson-extrapolated scikit-fem Euler-Bernoulli, consistent mass)",
            "rod: 20 cubic elements on the similar rod with thicknesses x 0.05, omega / 0.05 (Euler-Bernoulli scaling; Timoshenko terms x 0.0025)",
        ],
        &["section", "mode", "omega_ref_rad_s", "omega_rod_rad_s", "rod_rel_dev", "omega_skfem40_rad_s", "skfem40_rel_dev"],
        &freq_rows,
    )?;

    let charts = [
        Chart {
            title: "tip deflection error, tapered cantilever".into(),
            x_label: "h / L".into(),
            y_label: "|w / w_ref - 1|".into(),
            log_x: true,
            log_y: true,
            series: conv_series,
            ..Default::default()
        },
        Chart {
            title: "elastica, k = PL^2/EI".into(),
            x_label: "x / L".into(),
            y_label: "y / L".into(),
            x_range: Some((0.0, 1.05)),
            y_range: Some((-0.9, 0.05)),
            series: ela_series,
            ..Default::default()
        },
        Chart {
            title: "frequencies vs scikit-fem".into(),
            x_label: "mode".into(),
            y_label: "omega / omega_ref - 1  [1e-6]".into(),
            x_range: Some((0.5, 5.5)),
            series: freq_series,
            ..Default::default()
        },
    ];
    panels(&out.join("rod.svg"), &charts, 3, (520, 420))?;

    let fmt_tips: String = tip_rows
        .iter()
        .map(|r| {
            format!(
                "| {} | {:.5} ({:.5}) | {:.5} ({:.5}) | {:.5} ({:.5}) |\n",
                r[0], r[1], r[2], r[3], r[4], r[5], r[6]
            )
        })
        .collect();
    let finest = |order: f64| {
        conv_rows
            .iter()
            .rfind(|r| r[0] == order)
            .map(|r| r[4])
            .unwrap_or(f64::NAN)
    };
    let slope = |order: f64| {
        let pts: Vec<(f64, f64)> = conv_rows
            .iter()
            .filter(|r| r[0] == order)
            .map(|r| (r[2].ln(), r[4].ln()))
            .collect();
        let p = &pts[pts.len() - 3..];
        let (mx, my) = (
            p.iter().map(|q| q.0).sum::<f64>() / 3.0,
            p.iter().map(|q| q.1).sum::<f64>() / 3.0,
        );
        p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum::<f64>()
            / p.iter().map(|q| (q.0 - mx).powi(2)).sum::<f64>()
    };
    let worst_freq = freq_rows.iter().fold(0.0f64, |m, r| m.max(r[4].abs()));
    let readme = format!(
        "# Verification: the geometrically exact rod\n\n\
Regenerate: `cargo run --release -p reproduce --bin verify_rod` (reads `verification/data/skfem/`).\n\n\
`rod.svg`, left: relative tip-deflection error of the tapered cantilever (thickness 20 -> 10 nm, width\n\
100 nm, L = 1 um, E = 2 GPa, nu = 0.2, tip load in the linear limit) against the element size for\n\
element orders 1, 2, 3 with reduced integration. The reference is the scikit-fem generator's\n\
Euler-Bernoulli quadrature value plus the closed-form Timoshenko shear deflection (2.4e-4 of the\n\
total at L/h = 50-100). The errors fall as h^2, h^4, h^6 (fitted slopes {:.2}, {:.2}, {:.2} over the\n\
three finest meshes, asserted >= 2p - 0.3 in `verification/tests/rod_vs_skfem.rs`); finest errors\n\
{:.1e} (64 linear), {:.1e} (32 quadratic), {:.1e} (12 cubic elements). Data: `convergence.csv`.\n\n\
Middle: the tip-loaded elastica (L/h = 1000, 20 quadratic elements, dead load) for k = PL^2/EI = 1,\n\
2, 5, 10, with the tip positions of the classical table (docs/physics.md Sec. 4; Mattiasson 1981) as\n\
markers. Rod (table) values, asserted to 1e-3 in `tests/rod/statics.rs`:\n\n\
| k | u/L | w/L | tip rotation [rad] |\n|---|---|---|---|\n{}\n\
Data: `elastica.csv`, `elastica_tip.csv`.\n\n\
Right: deviation of the first five bending frequencies of the uniform and the tapered cantilever from\n\
the Richardson-extrapolated scikit-fem values (ElementLineHermite, consistent mass, no rotary\n\
inertia), for the rod (20 cubic elements) and for scikit-fem's own 40-element result. The rod is\n\
evaluated on the geometrically similar beam with all thicknesses x 0.05, whose Euler-Bernoulli\n\
frequencies are exactly 0.05 times the originals; what remains (largest |deviation| {:.1e}) is the\n\
rod's rotary inertia and shear, which lower the frequencies by about (1/2)(beta r)^2 (1 + E/kappa G)\n\
(the bound asserted in the test). Data: `frequencies.csv`.\n\n\
The paper shows no such figure: these panels verify the rod element that the spatula and seta\n\
models (paper Sec. 4-5) are built from.\n",
        slope(1.0),
        slope(2.0),
        slope(3.0),
        finest(1.0),
        finest(2.0),
        finest(3.0),
        fmt_tips,
        worst_freq
    );
    std::fs::write(out.join("README.md"), readme)?;
    println!("wrote {}", out.display());
    Ok(())
}
