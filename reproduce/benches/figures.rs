//! Figure benchmarks: the computations of `fig3` and of the planar variant of `fig5` at paper
//! fidelity (the 3-D `fig5`, about 1.5 min on 2 cores, is timed by the command itself).
//!
//! `cargo bench -p reproduce --bench figures` runs, with criterion (10 samples, its minimum):
//!
//! - `figures/fig3`: the spatula pull-off at the paper's seven velocities in parallel
//!   ([`spatula::run_all`] with `SpatulaGeometry::default()`, what `fig3` computes before it writes);
//! - `figures/fig5_planar`: the planar seta pull-off at the seven velocities in parallel
//!   ([`seta::run_all`] on the calibrated planar seta, `fig5 -- --planar` with the spatula law fitted to the committed `figures/fig3` data; the fit and
//!   the calibration are done once outside the timing).
//!
//! Writing the CSV and SVG files is not timed. The wall time depends on the cores free: the runs of
//! a figure are independent, so on 2 cores the slowest velocity (0.01 m/s) bounds it from below.
//!
//! `cargo bench -p reproduce --bench figures -- goal` prints, instead, the Fig. 3 goal table: the
//! wall and CPU time of fig3's seven pull-offs (median of 3 plain runs, the process' CPU time from
//! `/proc/self/stat`), their Newton iterations and the CPU time per iteration with every overhead
//! of the step included, and the P_max error at the velocities of the work-precision study
//! against its references (`figures/accuracy/references.json`); then, side by side, the cost of
//! one Newton iteration of the same spatula, its assembly, and the bare banded factorisation and
//! solve of the matrix it factors (thread CPU time). LAPACK's `dgbtrf` on that matrix is in
//! `cargo bench --bench solver --features lapack -- factorisation`.

use criterion::{criterion_group, Criterion};
use reproduce::output::figures_dir;
use reproduce::studies::accuracy;
use reproduce::{seta, spatula};
use std::time::{Duration, Instant};

/// CPU time of the whole process (all threads, user + system) [s], from `/proc/self/stat` (clock
/// ticks of 10 ms); `None` where the platform does not have it.
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name (which is in parentheses and may hold spaces): utime and
    // stime are fields 14 and 15 of the line, 12 and 13 after the name.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// The Fig. 3 goal table (module docs).
fn goal_report() -> anyhow::Result<()> {
    let geometry = cgcm::geometry::spatula::SpatulaGeometry::default();
    let (mut wall, mut cpu) = (Vec::new(), Vec::new());
    let mut results = Vec::new();
    for _ in 0..3 {
        let (t0, c0) = (Instant::now(), process_cpu_seconds());
        results = spatula::run_all(&geometry, &spatula::VELOCITIES)?;
        wall.push(t0.elapsed().as_secs_f64());
        if let (Some(a), Some(b)) = (c0, process_cpu_seconds()) {
            cpu.push(b - a);
        }
    }
    let median = |x: &mut Vec<f64>| {
        x.sort_by(f64::total_cmp);
        x.get(x.len() / 2).copied().unwrap_or(f64::NAN)
    };
    let (wall, cpu) = (median(&mut wall), median(&mut cpu));
    let iterations: usize = results.iter().map(|r| r.stats.newton_iterations).sum();
    let wasted: usize = results.iter().map(|r| r.stats.wasted_iterations).sum();
    let steps: usize = results.iter().map(|r| r.stats.steps).sum();
    println!(
        "\nfig3 goal table ({} threads; median of 3 runs of the seven pull-offs):",
        rayon::current_num_threads()
    );
    println!(
        "  wall {wall:.2} s, CPU {cpu:.2} s; {steps} steps, {iterations} Newton iterations \
         (+{wasted} in rejected attempts): {:.0} us of CPU per iteration, overheads included",
        1e6 * cpu / (iterations + wasted) as f64
    );
    let study = accuracy::read_data(&figures_dir().join("accuracy"))?;
    let mut worst: f64 = 0.0;
    for reference in &study.references {
        let Some((v, r)) = spatula::VELOCITIES
            .iter()
            .zip(&results)
            .find(|(v, _)| (**v - reference.velocity).abs() < 1e-12)
        else {
            continue;
        };
        let e = (r.analysis.p_max - reference.p_max.value).abs() / reference.p_max.value;
        worst = worst.max(e + reference.p_max.error / reference.p_max.value);
        println!(
            "  v = {v} m/s: P_max {:.5} nN against the reference {:.5} nN: error {:.3} % \
             (the reference's own estimated error {:.1e} %)",
            r.analysis.p_max * 1e9,
            reference.p_max.value * 1e9,
            100.0 * e,
            100.0 * reference.p_max.error / reference.p_max.value
        );
    }
    println!(
        "  worst P_max error with the reference's: {:.3} % (goal: 0.1 % in 2 s wall on 2 cores)",
        100.0 * worst
    );
    iteration_costs(&geometry)?;
    Ok(())
}

/// Median CPU time of one call of `f` [s] (this thread's, from `/proc/thread-self/schedstat`,
/// wall time where that is missing): 7 samples of as many calls as fill 20 ms.
fn median_call_seconds(mut f: impl FnMut()) -> f64 {
    let thread_seconds = |origin: Instant| {
        std::fs::read_to_string("/proc/thread-self/schedstat")
            .ok()
            .and_then(|t| t.split_whitespace().next()?.parse::<f64>().ok())
            .map_or_else(|| origin.elapsed().as_secs_f64(), |ns| ns * 1e-9)
    };
    let t = Instant::now();
    let mut reps = 0;
    while t.elapsed() < Duration::from_millis(20) {
        f();
        reps += 1;
    }
    let origin = Instant::now();
    let mut samples: Vec<f64> = (0..7)
        .map(|_| {
            let t0 = thread_seconds(origin);
            for _ in 0..reps {
                f();
            }
            (thread_seconds(origin) - t0) / reps as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[3]
}

/// The goal table's second half, beside the whole runs: one Newton iteration of the figures'
/// spatula (its tangent and residual assembled, the banded LU factored and solved, at the adhered
/// start with the coefficients of a 2.5 ns step), its assembly alone, and the bare factorisation
/// and solve of the very matrix it factors by the backend's kernels (`LinearSolver::band_matrix`,
/// copied into fresh storage each time as the iteration does). LAPACK's `dgbtrf` on the same
/// matrix: `cargo bench --bench solver --features lapack -- factorisation`.
fn iteration_costs(geometry: &cgcm::geometry::spatula::SpatulaGeometry) -> anyhow::Result<()> {
    use cgcm::model::{Motion, State};
    use cgcm::pulloff::{held_equilibrium, PullOffSettings};
    use cgcm::solve::LinearSolver;
    let mesh = geometry.build()?;
    let settings = PullOffSettings::default();
    let mut start = held_equilibrium(&mesh, &settings, [Motion::Fixed; 2], false)?;
    start.model.add_inertia();
    start.model.add_rayleigh_damping(0.0, 6.2e-10)?;
    let (model, u) = (&start.model, &start.u0);
    let n = model.n_dofs();
    let z = vec![0.0; n];
    let dt = 2.5e-9;
    let s = State {
        u,
        v: &z,
        a: &z,
        time: 0.0,
        load_factor: 1.0,
        c_v: 0.5 / (0.25 * dt),
        c_a: 1.0 / (0.25 * dt * dt),
    };
    let (mut r, mut k) = (vec![0.0; n], vec![0.0; model.pattern().nnz()]);
    let mut linear =
        LinearSolver::new(model.pattern(), model.constrained_mask()).map_err(anyhow::Error::msg)?;
    let mut x = vec![0.0; n];
    let t_iteration = median_call_seconds(|| {
        model.assemble(&s, &mut r, Some(&mut k)).unwrap();
        x.copy_from_slice(&r);
        linear.solve(&k, &mut x).unwrap();
    });
    let t_assembly = median_call_seconds(|| model.assemble(&s, &mut r, Some(&mut k)).unwrap());
    let band = linear
        .band_matrix(&k)
        .ok_or_else(|| anyhow::anyhow!("the figures' spatula is not on the banded backend"))?;
    let (mut work, mut ipiv) = (band.clone(), vec![0usize; band.n]);
    let t_factor = median_call_seconds(|| {
        work.ab.copy_from_slice(&band.ab);
        x.copy_from_slice(&r);
        work.factor_solve(&mut ipiv, &mut x).unwrap();
    });
    println!(
        "  one Newton iteration ({n} dofs, kl = ku = {}): {:.1} us, of which assembly {:.1} us; \
         the bare factorisation and solve of its matrix {:.1} us (iteration / bare {:.2}; \
         thread CPU time, median of 7)",
        band.kl,
        1e6 * t_iteration,
        1e6 * t_assembly,
        1e6 * t_factor,
        t_iteration / t_factor
    );
    Ok(())
}

fn figures(c: &mut Criterion) {
    let mut g = c.benchmark_group("figures");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(30));
    let geometry = cgcm::geometry::spatula::SpatulaGeometry::default();
    g.bench_function("fig3", |b| {
        b.iter(|| spatula::run_all(&geometry, &spatula::VELOCITIES).unwrap())
    });
    let curves = seta::read_spatula_curves(&figures_dir().join("fig3")).unwrap();
    let (law, _) = seta::fit_law(&curves).unwrap();
    let calibration = seta::calibrated_geometry().unwrap();
    g.bench_function("fig5_planar", |b| {
        b.iter(|| {
            seta::run_all(&calibration.geometry, &law, &seta::VELOCITIES, &|_, _| {}).unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, figures);

fn main() {
    if std::env::args().skip(1).any(|a| a == "goal") {
        goal_report().expect("the fig3 goal table");
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
