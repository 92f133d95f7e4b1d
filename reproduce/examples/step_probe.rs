//! Work per pull-off under the error control with a larger step cap: `step_probe V CAP_NM DT_MAX_NS
//! TOL`, printing P_max, u at P_max, u_jump, steps, rejected attempts, Newton iterations and the
//! wall time (one thread). CAP_NM: the largest pull displacement per step; DT_MAX_NS: the largest
//! time step; TOL: the Zienkiewicz-Xie tolerance [m] (0: fixed steps); SQUARE 1: the pad without
//! its rounded end. `STEP_PROBE_PAD=N`: N pad elements. `STEP_PROBE_BINS=1` adds steps and Newton iterations per 10 nm of pull.
use cgcm::geometry::spatula::SpatulaGeometry;
use cgcm::pulloff::{run_pulloff, PullOffSettings};

fn main() -> anyhow::Result<()> {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|x| x.parse().expect("a number"))
        .collect();
    anyhow::ensure!(
        a.len() == 4 || a.len() == 5,
        "usage: step_probe V CAP_NM DT_MAX_NS TOL [SQUARE]"
    );
    let mut s = PullOffSettings {
        velocity: a[0],
        max_displacement_step: a[1] * 1e-9,
        ..PullOffSettings::default()
    };
    s.dynamics.dt_max = a[2] * 1e-9;
    s.dynamics.displacement_tol = (a[3] > 0.0).then_some(a[3]);
    let t = std::time::Instant::now();
    let mut g = SpatulaGeometry::default();
    if let Some(p) = std::env::var("STEP_PROBE_PAD")
        .ok()
        .and_then(|p| p.parse().ok())
    {
        // A finer or coarser pad mesh (`STEP_PROBE_PAD=80`).
        g.pad_elements = p;
    }
    if a.get(4) == Some(&1.0) {
        // The square pad end (no rounded end).
        g.pad_end_length = 0.0;
        g.pad_end_width = 0.0;
        g.pad_end_elements = 0;
    }
    let r = run_pulloff(&g, &s, &mut |_| {})?;
    println!(
        "v {} cap {} nm dt_max {} ns tol {:e}: P_max {:.5} nN at {:.2} nm, u_jump {:.3} nm, \
         {} steps, {} rejected, {} Newton, {} tangents skipped, {} missed, {:.2} s",
        a[0],
        a[1],
        a[2],
        a[3],
        r.analysis.p_max * 1e9,
        r.analysis.u_at_p_max * 1e9,
        r.analysis.u_jump * 1e9,
        r.stats.steps,
        r.stats.rejected,
        r.stats.newton_iterations,
        r.stats.tangents_skipped,
        r.stats.tangent_misses,
        t.elapsed().as_secs_f64()
    );
    if std::env::var_os("STEP_PROBE_BINS").is_some() {
        // Steps and Newton iterations per 10 nm of pull.
        let mut bins = [(0usize, 0usize, f64::INFINITY); 26];
        for x in &r.curve.samples {
            let b = &mut bins[((x.u * 1e8) as usize).min(25)];
            b.0 += 1;
            b.1 += x.iterations;
            b.2 = b.2.min(x.dt);
        }
        for (i, b) in bins.iter().enumerate() {
            println!(
                "  u {:3}-{:3} nm: {:5} steps, {:6} Newton, dt_min {:.3e} s",
                i * 10,
                i * 10 + 10,
                b.0,
                b.1,
                b.2
            );
        }
    }
    Ok(())
}
