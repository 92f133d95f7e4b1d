//! Diagnostic for the seta part of the work-precision study: P_max, where it is, the
//! tips attached there and the first detachment, per largest pull step, at one velocity.
//! `cargo run --release -p reproduce --example seta_probe -- V STEP_NM...`
use cgcm::seta_pulloff::{run_seta_pulloff, SetaPullOffSettings};
use reproduce::output::figures_dir;
use reproduce::studies::accuracy::{seta_adhesive_peak, seta_law};

fn main() -> anyhow::Result<()> {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|x| x.parse())
        .collect::<Result<_, _>>()?;
    let law = seta_law(&figures_dir().join("fig3"))?;
    let g = reproduce::seta::calibrated_geometry()?.geometry;
    for &step in &a[1..] {
        let s = SetaPullOffSettings {
            velocity: a[0],
            max_displacement_step: step * 1e-9,
            ..SetaPullOffSettings::default()
        };
        let r = run_seta_pulloff(&g, &law, &s, &mut |_| {})?;
        let (p, u) = seta_adhesive_peak(&r);
        let k = r.curve.samples.iter().position(|x| x.u == u).unwrap_or(0);
        let at = &r.curve.samples[k];
        let before = &r.curve.samples[k.saturating_sub(1)];
        let after = &r.curve.samples[(k + 1).min(r.curve.samples.len() - 1)];
        let tip_max = r
            .curve
            .samples
            .iter()
            .filter(|x| !(r.analysis.u_jump.is_finite() && x.u >= r.analysis.u_jump))
            .map(|x| x.tip_force)
            .fold(f64::NEG_INFINITY, f64::max);
        println!(
            "step {step:5} nm: largest tip force sum {:.5} uN",
            tip_max * 1e6
        );
        println!(
            "step {step:5} nm: P_max {:.5} uN at u {:.4} um, attached {} (before {}, after {}), \
             P after {:.5} uN, first detach {:.4} um, tips {}",
            p * 1e6,
            u * 1e6,
            at.attached,
            before.attached,
            after.attached,
            after.p * 1e6,
            r.analysis.u_first_detach * 1e6,
            r.tips
        );
    }
    Ok(())
}
