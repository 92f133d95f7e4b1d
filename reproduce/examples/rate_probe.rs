//! Diagnosis: which chosen knob of the tape-neck spatula moves the rate ratio
//! P_max(1 m/s) / P_max(0.01 m/s), with omega_1 held at its target by the tape thickness.
//!
//! `cargo run --release -p reproduce --example rate_probe -- KNOB VALUE [KNOB VALUE ...]`
//! where KNOB is one of taper (pad tip / heel thickness, default 1: a uniform pad), angle [deg],
//! neck [nm], L [nm], s, shaft_t [nm], shaft_l [nm]; prints h, omega_1, u_jump, P_max at 0.01, 0.1, 1 m/s and the ratio.
use cgcm::geometry::spatula::{SpatulaGeometry, TAPE_NECK};
use reproduce::identify::{evaluate, thickness_for};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut p = TAPE_NECK;
    let mut taper = 1.0;
    let mut g0 = SpatulaGeometry::tape_neck();
    for kv in args.chunks(2) {
        let v: f64 = kv[1].parse()?;
        match kv[0].as_str() {
            "taper" => taper = v,
            "angle" => g0.shaft_angle = v.to_radians(),
            "neck" => g0.neck_length = v * 1e-9,
            "L" => p.pad_length = v * 1e-9,
            "s" => p.width_scale = v,
            "shaft_t" => g0.shaft_thickness = v * 1e-9,
            "shaft_l" => g0.shaft_length = v * 1e-9,
            k => anyhow::bail!("unknown knob {k}"),
        }
    }
    p.pad_taper = taper;
    // omega_1 held at its target by the tape thickness, as the identification does.
    p.thickness = thickness_for(&g0, p)?;
    let h1 = p.thickness;
    let feat = evaluate(&g0.with_tape(p))?;
    println!(
        "{:?} h {:.3} nm omega1 {:.4e} u_jump {:.1}/{:.1}/{:.1} nm P_max {:.3}/{:.3}/{:.3} nN ratio {:.3} shape {:.3}",
        args,
        h1 * 1e9,
        feat.omega1,
        feat.u_jump[0] * 1e9,
        feat.u_jump[1] * 1e9,
        feat.u_jump[2] * 1e9,
        feat.p_max[0] * 1e9,
        feat.p_max[1] * 1e9,
        feat.p_max[2] * 1e9,
        feat.rate_ratio(),
        (0..3)
            .map(|i| feat.u_at_p_max[i] / feat.u_jump[i])
            .fold(f64::INFINITY, f64::min)
    );
    Ok(())
}
