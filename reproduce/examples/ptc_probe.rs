//! Diagnosis: the pull-off's initial equilibrium (`cgcm::pulloff::adhered_equilibrium`) of the
//! thick-neck spatula with a pad of the given thickness [nm] (`ptc_probe H tape`: the tape-neck one
//! with neck and pad heel H nm thick) at trust regions 0.1 and 1 nm: which
//! solver reached it, in how many iterations, and how far apart the two equilibria are.
use cgcm::geometry::spatula::SpatulaGeometry;
use cgcm::pulloff::{adhered_equilibrium, PullOffSettings};

fn main() -> anyhow::Result<()> {
    let h: f64 = std::env::args().nth(1).unwrap_or("2".into()).parse()?;
    let mut g = if std::env::args().nth(2).as_deref() == Some("tape") {
        SpatulaGeometry::tape_neck().with_tape(cgcm::geometry::spatula::IdentifiedSpatula {
            thickness: h * 1e-9,
            ..cgcm::geometry::spatula::TAPE_NECK
        })
    } else {
        SpatulaGeometry::thick_neck()
    };
    if std::env::args().nth(2).as_deref() != Some("tape") {
        g.pad_thickness_heel = h * 1e-9;
        g.pad_thickness_tip = h * 1e-9;
    }
    let mesh = g.build()?;
    let mut out = Vec::new();
    for trust in [0.1e-9, 1e-9] {
        let s = PullOffSettings {
            max_newton_increment: trust,
            ..PullOffSettings::default()
        };
        let t = std::time::Instant::now();
        let a = adhered_equilibrium(&mesh, &s)?;
        println!(
            "trust {:.1} nm: pseudo-transient {}, {} iterations, {:.3} s, max |u| {:.4e} m",
            trust * 1e9,
            a.pseudo_transient,
            a.initial_iterations,
            t.elapsed().as_secs_f64(),
            a.u0.iter()
                .enumerate()
                .filter(|(i, _)| i % 3 != 2)
                .fold(0.0f64, |m, (_, x)| m.max(x.abs()))
        );
        out.push(a.u0);
    }
    let d = out[0]
        .iter()
        .zip(&out[1])
        .enumerate()
        .filter(|(i, _)| i % 3 != 2)
        .fold(0.0f64, |m, (_, (a, b))| m.max((a - b).abs()));
    println!("largest translation difference between the two equilibria: {d:.3e} m");
    Ok(())
}
