//! Probe: how the 3-D seta's pull-off at 0.1 m/s moves with the chosen geometry inputs, each
//! variant recalibrated to the paper's omega_1 (stalk diameter) before its pull.
//!
//! `cargo run --release -p reproduce --example seta3d_scan -- inclination_deg=60,45,30
//! group_size=32 length_ratio=0.4 v=0.1 end_um=32` runs every combination of the listed values (two at a
//! time) and prints, per variant, the calibrated stalk diameter, P_max, u at the first and the
//! last tip release (u_jump) and the secant compliance u / P at P_max.

use cgcm::seta::geometry::{TipSupport, OMEGA1_PAPER};
use cgcm::seta::geometry3d::{calibrate_stalk_diameter3, Seta3Geometry};
use cgcm::seta::pulloff3d::run_seta3_pulloff;
use rayon::prelude::*;
use reproduce::seta::CALIBRATION_TOL;
use reproduce::seta3d::{figure_law, settings3};

fn list(args: &[String], key: &str, default: &[f64]) -> anyhow::Result<Vec<f64>> {
    match args.iter().find_map(|a| a.strip_prefix(&format!("{key}="))) {
        None => Ok(default.to_vec()),
        Some(v) => v
            .split(',')
            .map(|x| {
                x.parse()
                    .map_err(|e| anyhow::anyhow!("`{key}` value `{x}`: {e}"))
            })
            .collect(),
    }
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let phis = list(&args, "inclination_deg", &[60.0])?;
    let groups = list(&args, "group_size", &[32.0])?;
    let ratios = list(&args, "length_ratio", &[0.4])?;
    let v = list(&args, "v", &[0.1])?[0];
    let end = list(&args, "end_um", &[32.0])?[0] * 1e-6;
    let law = figure_law()?;
    let mut cases = Vec::new();
    for &p in &phis {
        for &g in &groups {
            for &l in &ratios {
                cases.push((p, g, l));
            }
        }
    }
    let rows: Vec<anyhow::Result<String>> = cases
        .par_iter()
        .map(|&(phi, group, ratio)| {
            let t = std::time::Instant::now();
            let mut g = Seta3Geometry::reference();
            g.tree.inclination = phi.to_radians();
            g.tree.group_size = group;
            g.tree.length_ratio = ratio;
            let cal = calibrate_stalk_diameter3(&g, OMEGA1_PAPER, TipSupport::Free, CALIBRATION_TOL)?;
            let mut settings = settings3(v);
            settings.end_displacement = end;
            let r = run_seta3_pulloff(&cal.geometry, &law, &settings, &mut |_| {})?;
            let a = &r.analysis;
            Ok(format!(
                "| {phi} | {group} | {ratio} | {:.4} | {:.4} | {:.3} | {:.2} | {:.2} | {:.2} | {} | {:.0} |",
                cal.geometry.tree.stalk_diameter * 1e6,
                r.omega1 / 1e5,
                a.p_max * 1e6,
                a.u_first_detach * 1e6,
                a.u_jump * 1e6,
                a.u_at_p_max / a.p_max, // m/N is um/uN
                a.detached,
                t.elapsed().as_secs_f64()
            ))
        })
        .collect();
    println!(
        "| inclination [deg] | group size | length ratio | d_0 [um] | omega_1 [1e5 rad/s] | P_max [uN] | first tip off [um] | u_jump [um] | u / P at P_max [um/uN] | tips off | wall [s] |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        println!("{}", r?);
    }
    Ok(())
}
