//! Diagnosis of the jump-off at 0.1 m/s: the pad's lower-surface gap along the pad at a few pull
//! displacements around the snap, and P and the lowest gap at every step in between.
//! `snap_probe V STEP_NM [PAD]`.
use cgcm::geometry::spatula::SpatulaGeometry;
use cgcm::pulloff::{run_pulloff, PullOffSettings};

fn main() -> anyhow::Result<()> {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|x| x.parse().unwrap())
        .collect();
    let at = [190e-9, 193e-9, 193.5e-9, 195e-9, 200e-9, 250e-9];
    let s = PullOffSettings {
        velocity: a[0],
        max_displacement_step: a[1] * 1e-9,
        snapshots: at.to_vec(),
        ..PullOffSettings::default()
    };
    let mut g = SpatulaGeometry::default();
    if let Some(&pad) = a.get(2) {
        g.pad_elements = pad as usize;
    }
    let r = run_pulloff(&g, &s, &mut |_| {})?;
    for x in r
        .curve
        .samples
        .iter()
        .filter(|x| (191.5e-9..194e-9).contains(&x.u))
    {
        println!(
            "u {:8.4} nm  t {:.4e}  P {:7.3} nN  min gap {:.4} nm",
            x.u * 1e9,
            x.time,
            x.p * 1e9,
            x.min_gap * 1e9
        );
    }
    for sn in &r.snapshots[1..] {
        let pad = sn.segments.len() - 1;
        let line: Vec<String> = sn.segments[pad]
            .iter()
            .zip(&sn.rotations[pad])
            .zip(&sn.thicknesses[pad])
            .step_by(4)
            .map(|((x, th), h)| {
                // lowest point of the section: y - h/2 |cos theta|
                format!(
                    "{:.0}:{:.3}",
                    x[0] * 1e9,
                    (x[1] - 0.5 * h * th.cos().abs()) * 1e9
                )
            })
            .collect();
        println!("u {:.1} nm  pad x:gap [nm] {}", sn.u * 1e9, line.join(" "));
        for (k, seg) in sn.segments.iter().enumerate() {
            let (i, low) = seg
                .iter()
                .zip(&sn.rotations[k])
                .zip(&sn.thicknesses[k])
                .map(|((x, th), h)| x[1] - 0.5 * h * th.cos().abs())
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |m, (i, y)| if y < m.1 { (i, y) } else { m },
                );
            println!(
                "    segment {k}: lowest node {i} of {} at x {:.1} nm, gap {:.3} nm",
                seg.len(),
                seg[i][0] * 1e9,
                low * 1e9
            );
        }
    }
    println!(
        "P_max {:.4} nN at {:.2} nm, u_jump {:.2} nm, steps {}",
        r.analysis.p_max * 1e9,
        r.analysis.u_at_p_max * 1e9,
        r.analysis.u_jump * 1e9,
        r.stats.steps
    );
    Ok(())
}
