//! Diagnosis: one spatula geometry (the tape-neck default with `key=value` overrides, lengths in
//! nm, angle in deg; `thick=1` starts from the thick-neck variant instead) pulled off at the given velocities; prints omega_1 under both modal supports,
//! P_max, where it is, and u_jump. `cargo run --release -p reproduce --example spatula_probe --
//! pad_length=130 v=0.01,0.1,1`.
use cgcm::geometry::spatula::SpatulaGeometry;
use cgcm::pulloff::{first_frequency_with, run_pulloff, ModalSupport, PullOffSettings};
use rayon::prelude::*;

fn main() -> anyhow::Result<()> {
    let mut g = SpatulaGeometry::default();
    let mut vs = vec![0.01, 0.1, 1.0];
    let mut support = ModalSupport::PadFree;
    let mut moment = cgcm::adhesion::MomentTreatment::Neglected;
    for arg in std::env::args().skip(1) {
        let (k, val) = arg.split_once('=').expect("key=value");
        let nm = || val.parse::<f64>().unwrap() * 1e-9;
        match k {
            "thick" => g = SpatulaGeometry::thick_neck(),
            "v" => {
                vs = val
                    .split(",")
                    .filter(|x| !x.is_empty())
                    .map(|x| x.parse().unwrap())
                    .collect()
            }
            "support" => {
                support = if val == "free" {
                    ModalSupport::PadFree
                } else {
                    ModalSupport::Adhered
                }
            }
            "moment" => {
                if val == "consistent" {
                    moment = cgcm::adhesion::MomentTreatment::Consistent
                }
            }
            "pad_length" => g.pad_length = nm(),
            "pad_width_heel" => g.pad_width_heel = nm(),
            "pad_width_tip" => g.pad_width_tip = nm(),
            "pad_thickness" => {
                g.pad_thickness_heel = nm();
                g.pad_thickness_tip = nm()
            }
            "pad_thickness_tip" => g.pad_thickness_tip = nm(),
            "neck_thickness" => g.neck_thickness_top = nm(),
            "tape" => {
                let t: Vec<f64> = val.split(',').map(|x| x.parse().unwrap()).collect();
                g = g.with_tape(cgcm::geometry::spatula::IdentifiedSpatula {
                    thickness: t[0] * 1e-9,
                    pad_length: t[1] * 1e-9,
                    width_scale: t[2],
                    pad_taper: t.get(3).copied().unwrap_or(1.0),
                })
            }
            "neck_length" => g.neck_length = nm(),
            "shaft_thickness" => g.shaft_thickness = nm(),
            "shaft_length" => g.shaft_length = nm(),
            "shaft_width" => g.shaft_width = nm(),
            "angle" => g.shaft_angle = val.parse::<f64>().unwrap().to_radians(),
            "pad_elements" => g.pad_elements = val.parse().unwrap(),
            _ => anyhow::bail!("unknown key {k}"),
        }
    }
    let base = PullOffSettings {
        modal_support: support,
        moment,
        stop_at_jump_off: true,
        ..PullOffSettings::default()
    };
    for s in [ModalSupport::PadFree, ModalSupport::Adhered] {
        let w = first_frequency_with(
            &g,
            &PullOffSettings {
                modal_support: s,
                ..base.clone()
            },
        )?;
        println!(
            "omega1 {s:?} = {w:.4e} rad/s (c_s = {:.4} ns)",
            0.1 / w * 1e9
        );
    }
    let t0 = std::time::Instant::now();
    let rs: Vec<_> = vs
        .par_iter()
        .map(|&v| {
            run_pulloff(
                &g,
                &PullOffSettings {
                    velocity: v,
                    ..base.clone()
                },
                &mut |_| {},
            )
            .map(|r| (v, r))
        })
        .collect::<Result<_, _>>()?;
    for (v, r) in rs {
        let a = r.analysis;
        println!(
            "v = {v:5} : P_max = {:7.3} nN at u = {:6.1} nm, u_jump = {:6.1} nm, ratio {:.3}, steps {}",
            a.p_max * 1e9, a.u_at_p_max * 1e9, a.u_jump * 1e9, a.u_at_p_max / a.u_jump, r.stats.steps
        );
    }
    println!("wall {:.1} s", t0.elapsed().as_secs_f64());
    Ok(())
}
