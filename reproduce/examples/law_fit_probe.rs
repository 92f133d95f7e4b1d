//! Diagnosis: the piecewise spatula-law fit to figures/fig3 for given knot counts:
//! `law_fit_probe RISE DECAY GRADING` prints the RMS/P_max per data velocity.
use cgcm::adhesion::tip_law::{PiecewiseSettings, SpatulaLaw};
use reproduce::output::figures_dir;

fn main() -> anyhow::Result<()> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let s = PiecewiseSettings {
        rise_intervals: a[0].parse()?,
        decay_intervals: a[1].parse()?,
        decay_grading: a[2].parse()?,
        ..reproduce::seta::law_settings()
    };
    let curves = reproduce::seta::read_spatula_curves(&figures_dir().join("fig3"))?;
    match SpatulaLaw::fit_piecewise(&curves, &s) {
        Ok((law, r)) => {
            for c in &curves {
                let (mut all, mut late, mut n) = (0.0, 0.0, 0usize);
                for &(u, p) in &c.points {
                    let e = (law.eval(u, c.velocity).p - p).powi(2);
                    all += e;
                    n += 1;
                    if u > c.u_jump - 1e-9 {
                        late += e;
                    }
                }
                println!(
                    "  v = {}: RMS {:.2} % of P_max, {:.0} % of the squared residual within 1 nm of u_jump; without it {:.2} %",
                    c.velocity,
                    100.0 * (all / n as f64).sqrt() / c.p_max,
                    100.0 * late / all,
                    100.0 * ((all - late) / n as f64).sqrt() / c.p_max
                );
            }
            let per: Vec<String> = r
                .curves
                .iter()
                .map(|c| format!("{:.2}%", 100.0 * c.rms_rel))
                .collect();
            println!(
                "{s:?}: overall {:.2} %, per v {}",
                100.0 * r.rms_rel,
                per.join(" ")
            );
        }
        Err(e) => println!("{s:?}: {e}"),
    }
    Ok(())
}
