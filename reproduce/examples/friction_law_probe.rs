//! Probe: the piecewise fit of the seta's normal tip law with friction (`reproduce::seta_friction`)
//! at several knot settings: overall RMS / P_max, worst curve, P_max and u_jump errors.
use cgcm::adhesion::tip_law::PiecewiseSettings;
use reproduce::seta_friction::{fit_tip_laws, spatula_runs};

fn main() -> anyhow::Result<()> {
    let runs = spatula_runs()?;
    println!("tail work {:?}", runs.tail_work);
    for c in &runs.curves {
        let (ip, _) =
            c.points.iter().enumerate().fold(
                (0, f64::MIN),
                |a, (i, p)| if p.1 > a.1 { (i, p.1) } else { a },
            );
        println!(
            "v = {}: {} points, P_max {:.3} nN at {:.1} nm, u_jump {:.1} nm",
            c.velocity,
            c.points.len(),
            c.p_max * 1e9,
            c.points[ip].0 * 1e9,
            c.u_jump * 1e9
        );
    }
    let window = 0.0;
    for (rise, decay, grading) in [
        (8, 2, 1.0),
        (8, 3, 1.0),
        (6, 2, 1.0),
        (12, 2, 1.0),
        (12, 3, 1.0),
        (16, 2, 1.0),
        (16, 3, 1.0),
        (4, 8, 2.0),
    ] {
        let s = PiecewiseSettings {
            rise_intervals: rise,
            decay_intervals: decay,
            decay_grading: grading,
            release_window: window,
        };
        match fit_tip_laws(&runs, &s) {
            Ok(l) => {
                for c in &l.fit.curves {
                    println!(
                        "   v {}: P_max {:.3} vs fit {:.3} nN, rms {:.2} %, max {:.2} %",
                        c.velocity,
                        c.p_max_data * 1e9,
                        c.p_max_fit * 1e9,
                        c.rms_rel * 100.0,
                        c.max_rel * 100.0
                    );
                }
                println!(
                "rise {rise:2} decay {decay:2} grading {grading}: RMS {:.2} %, max {:.2} %, P_max {:.2} %, u_jump {:.2} %",
                l.fit.rms_rel * 100.0,
                l.fit.max_rel * 100.0,
                l.fit.p_max_rel * 100.0,
                l.fit.u_jump_rel * 100.0
            )
            }
            Err(e) => println!("rise {rise:2} decay {decay:2} grading {grading}: {e}"),
        }
    }
    Ok(())
}
