//! Solver benchmarks: from the element kernels to a full spatula pull-off.
//!
//! `cargo bench --bench solver` runs, with criterion:
//!
//! - `rod_element/order{1,2,3}`: one geometrically exact rod element, internal force and tangent;
//! - `adhesion_element`: the line load of one pad element at the equilibrium gap (force, tangent,
//!   scatter into the pattern);
//! - `assemble_spatula`: residual and tangent of the whole spatula model (rod, adhesion, inertia,
//!   damping) at the adhering equilibrium;
//! - `newton_iteration/{sparse,banded}`: one Newton iteration (assemble, factorise, solve) of the
//!   spatula with each linear backend;
//! - `newton_iteration_pad/{sparse,banded}/N`: the same with N pad elements (cost growth);
//! - `pulloff_spatula_v0.1`: one full spatula pull-off at the figures' fidelity, v = 0.1 m/s;
//! - `sweep/{serial,parallel}/n`: n coarse pull-offs at different velocities, one after the other
//!   or in parallel with rayon (as fig3 does).
//!
//! After criterion, a plain timing loop (thread CPU time, median of 7) measures the cost of one
//! Newton iteration for 20-640 pad elements beside its assembly and the bare banded factorisation
//! and solve of the same matrix (cgcm's kernels, and LAPACK's `dgbtrf` + `dgbtrs` with
//! `--features lapack`), and prints the fitted exponents of cost ~ elements^p;
//! `cargo bench --bench solver [--features lapack] -- factorisation` prints that table alone.
//! Heavy benchmarks use criterion's smallest sample size so that the whole run stays within a
//! few minutes.

use cgcm::geometry::spatula::{SpatulaGeometry, SpatulaMesh};
use cgcm::model::{Effect, MatrixSink, Model, Motion, Pattern, State};
use cgcm::pulloff::{
    held_equilibrium, line_load_for, run_pulloff, AdheredSpatula, PullOffSettings,
};
use cgcm::solve::{LinearBackend, LinearSolver};
use criterion::{criterion_group, BenchmarkId, Criterion};
use rayon::prelude::*;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// The pull-off model of `geometry` (rod, adhesion, shaft end constrained), its static adhering
/// equilibrium, then inertia and damping added, as in `run_pulloff`.
fn spatula_model(geometry: &SpatulaGeometry) -> (SpatulaMesh, Model, Vec<f64>) {
    let settings = PullOffSettings::default();
    let mesh = geometry.build().unwrap();
    let AdheredSpatula { mut model, u0, .. } =
        held_equilibrium(&mesh, &settings, [Motion::Fixed; 2], false).unwrap();
    model.add_inertia();
    model.add_rayleigh_damping(0.0, 6.2e-10).unwrap();
    (mesh, model, u0)
}

/// Newmark coefficients of a 5 ns step (the pull-off's largest at 0.1 m/s).
const DT: f64 = 5e-9;

fn state<'a>(u: &'a [f64], z: &'a [f64]) -> State<'a> {
    State {
        u,
        v: z,
        a: z,
        time: 0.0,
        load_factor: 1.0,
        c_v: 0.5 / (0.25 * DT),
        c_a: 1.0 / (0.25 * DT * DT),
    }
}

/// Buffers of one Newton iteration on `model`.
struct Iteration {
    model: Model,
    u: Vec<f64>,
    z: Vec<f64>,
    r: Vec<f64>,
    k: Vec<f64>,
    linear: LinearSolver,
}

impl Iteration {
    fn new(geometry: &SpatulaGeometry, backend: LinearBackend) -> Self {
        let (_, model, u) = spatula_model(geometry);
        let n = model.n_dofs();
        let linear =
            LinearSolver::with_backend(model.pattern(), model.constrained_mask(), backend).unwrap();
        Iteration {
            z: vec![0.0; n],
            r: vec![0.0; n],
            k: vec![0.0; model.pattern().nnz()],
            model,
            u,
            linear,
        }
    }

    fn run(&mut self) -> f64 {
        let s = state(&self.u, &self.z);
        self.model
            .assemble(&s, &mut self.r, Some(&mut self.k))
            .unwrap();
        self.linear.solve(&self.k, &mut self.r).unwrap();
        self.r[0]
    }
}

fn pad_geometry(pad: usize) -> SpatulaGeometry {
    SpatulaGeometry {
        pad_elements: pad,
        ..SpatulaGeometry::default()
    }
}

fn kernels(c: &mut Criterion) {
    // Rod element: a pad element of each order, at a small deformation.
    let mut g = c.benchmark_group("rod_element");
    for order in 1..=3 {
        let mesh = SpatulaGeometry {
            order,
            ..SpatulaGeometry::default()
        }
        .build()
        .unwrap();
        let e = &mesh.mesh.elements[mesh.pad_elements.start + 3];
        let nd = e.n_dofs();
        let ue: Vec<f64> = (0..nd)
            .map(|i| 1e-10 * ((i * 7 % 5) as f64 - 2.0))
            .collect();
        let (mut fe, mut ke) = (vec![0.0; nd], vec![0.0; nd * nd]);
        g.bench_function(format!("order{order}"), |b| {
            b.iter(|| e.internal_force(black_box(&ue), &mut fe, Some(&mut ke)))
        });
    }
    g.finish();

    // Adhesion: one pad element of the default mesh at the adhering equilibrium.
    let (mesh, _, u0) = spatula_model(&SpatulaGeometry::default());
    let full = line_load_for(&mesh, &PullOffSettings::default()).unwrap();
    let one = cgcm::adhesion::AdhesionLineLoad::new(
        vec![full.elements[mesh.pad_elements.start + 10].clone()],
        full.law,
        full.substrate,
        full.moment,
    )
    .unwrap()
    .with_quadrature(full.quadrature)
    .unwrap();
    let mut groups = Vec::new();
    one.connectivity(&mut groups);
    let n = u0.len();
    let pattern = Pattern::from_groups(n, groups.iter().map(Vec::as_slice));
    let z = vec![0.0; n];
    let (mut r, mut k) = (vec![0.0; n], vec![0.0; pattern.nnz()]);
    c.bench_function("adhesion_element", |b| {
        b.iter(|| {
            let mut sink = MatrixSink::new(&pattern, &mut k, 1.0);
            one.assemble(&state(&u0, &z), &mut r, Some(&mut sink))
                .unwrap();
        })
    });

    // Assembly of the whole spatula model.
    let mut it = Iteration::new(&SpatulaGeometry::default(), LinearBackend::Sparse);
    c.bench_function("assemble_spatula", |b| {
        b.iter(|| {
            let s = state(&it.u, &it.z);
            it.model.assemble(&s, &mut it.r, Some(&mut it.k)).unwrap();
        })
    });

    // One Newton iteration, per backend, and its growth with the pad mesh.
    let mut g = c.benchmark_group("newton_iteration");
    for (name, backend) in [
        ("sparse", LinearBackend::Sparse),
        ("banded", LinearBackend::Banded),
    ] {
        let mut it = Iteration::new(&SpatulaGeometry::default(), backend);
        g.bench_function(name, |b| b.iter(|| it.run()));
    }
    g.finish();
    let mut g = c.benchmark_group("newton_iteration_pad");
    g.sample_size(20).measurement_time(Duration::from_secs(2));
    for pad in [20, 80, 320] {
        for (name, backend) in [
            ("sparse", LinearBackend::Sparse),
            ("banded", LinearBackend::Banded),
        ] {
            let mut it = Iteration::new(&pad_geometry(pad), backend);
            g.bench_with_input(BenchmarkId::new(name, pad), &pad, |b, _| {
                b.iter(|| it.run())
            });
        }
    }
    g.finish();
}

fn runs(c: &mut Criterion) {
    let mut g = c.benchmark_group("pulloff");
    g.sample_size(10).measurement_time(Duration::from_secs(30));
    let geometry = SpatulaGeometry::default();
    let settings = PullOffSettings {
        velocity: 0.1,
        ..PullOffSettings::default()
    };
    g.bench_function("spatula_v0.1", |b| {
        b.iter(|| run_pulloff(&geometry, &settings, &mut |_| {}).unwrap())
    });
    g.finish();

    // Sweeps over velocities, coarse mesh: serial vs rayon-parallel.
    let coarse = SpatulaGeometry {
        pad_elements: 10,
        neck_elements: 3,
        shaft_elements: 4,
        ..SpatulaGeometry::default()
    };
    let velocities = [1.0, 0.8];
    let run = |v: f64| {
        let s = PullOffSettings {
            velocity: v,
            ..PullOffSettings::default()
        };
        run_pulloff(&coarse, &s, &mut |_| {}).unwrap().analysis
    };
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    // Two velocities: on the two cores of the development machine parallel can at most halve it.
    for n in [1, 2] {
        let vs = &velocities[..n];
        g.bench_with_input(BenchmarkId::new("serial", n), &n, |b, _| {
            b.iter(|| vs.iter().map(|&v| run(v)).collect::<Vec<_>>())
        });
        g.bench_with_input(BenchmarkId::new("parallel", n), &n, |b, _| {
            b.iter(|| vs.par_iter().map(|&v| run(v)).collect::<Vec<_>>())
        });
    }
    g.finish();
}

/// CPU time of the calling thread [s] (Linux `schedstat`), or wall time where the platform does
/// not tell it: the development machine is shared, and CPU time is what the load inflates least.
fn thread_seconds(wall: Instant) -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|t| t.split_whitespace().next()?.parse::<f64>().ok())
        .map_or_else(|| wall.elapsed().as_secs_f64(), |ns| ns * 1e-9)
}

/// Median cost of one call of `f` [s]: 7 samples of as many calls as fill 20 ms.
fn median_time(mut f: impl FnMut() -> f64) -> f64 {
    let t = Instant::now();
    let mut reps = 0;
    while t.elapsed() < Duration::from_millis(20) {
        black_box(f());
        reps += 1;
    }
    let origin = Instant::now();
    let mut samples: Vec<f64> = (0..7)
        .map(|_| {
            let t0 = thread_seconds(origin);
            for _ in 0..reps {
                black_box(f());
            }
            (thread_seconds(origin) - t0) / reps as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[3]
}

/// [`median_time`] of two functions measured in turn (a, b, a, b, ...), so that a change of the
/// machine's speed during the measurement moves both alike: the medians of each and the median of
/// the seven paired ratios a / b.
#[cfg(feature = "lapack")]
fn paired_median_time(mut a: impl FnMut() -> f64, mut b: impl FnMut() -> f64) -> (f64, f64, f64) {
    let calibrate = |f: &mut dyn FnMut() -> f64| {
        let t = Instant::now();
        let mut reps = 0;
        while t.elapsed() < Duration::from_millis(20) {
            black_box(f());
            reps += 1;
        }
        reps
    };
    let (ra, rb) = (calibrate(&mut a), calibrate(&mut b));
    let origin = Instant::now();
    let sample = |f: &mut dyn FnMut() -> f64, reps: usize| {
        let t0 = thread_seconds(origin);
        for _ in 0..reps {
            black_box(f());
        }
        (thread_seconds(origin) - t0) / reps as f64
    };
    let (mut ta, mut tb, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..7 {
        let x = sample(&mut a, ra);
        let y = sample(&mut b, rb);
        ta.push(x);
        tb.push(y);
        ratio.push(x / y);
    }
    for v in [&mut ta, &mut tb, &mut ratio] {
        v.sort_by(f64::total_cmp);
    }
    (ta[3], tb[3], ratio[3])
}

/// Least-squares slope of log(y) over log(x).
fn loglog_slope(x: &[f64], y: &[f64]) -> f64 {
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}

/// LAPACK's banded LU on the same matrix, when built with `--features lapack` (links the system
/// `liblapack`, e.g. Debian's `liblapack-dev`; OpenBLAS's `liblapack.so.3` if it is the selected
/// alternative).
#[cfg(feature = "lapack")]
mod lapack {
    use cgcm::solve::BandMatrix;
    use std::os::raw::{c_char, c_int};

    #[link(name = "lapack")]
    extern "C" {
        fn dgbtrf_(
            m: *const c_int,
            n: *const c_int,
            kl: *const c_int,
            ku: *const c_int,
            ab: *mut f64,
            ldab: *const c_int,
            ipiv: *mut c_int,
            info: *mut c_int,
        );
        fn dgbtrs_(
            trans: *const c_char,
            n: *const c_int,
            kl: *const c_int,
            ku: *const c_int,
            nrhs: *const c_int,
            ab: *const f64,
            ldab: *const c_int,
            ipiv: *const c_int,
            b: *mut f64,
            ldb: *const c_int,
            info: *mut c_int,
            trans_len: usize,
        );
    }

    /// `dgbtrf` then `dgbtrs` on `m` (its `ab` overwritten with the factors), `b` overwritten
    /// with the solution.
    pub fn factor_solve(
        m: &mut BandMatrix,
        ipiv: &mut [c_int],
        b: &mut [f64],
    ) -> Result<(), String> {
        let (n, kl, ku, ld) = (m.n as c_int, m.kl as c_int, m.ku as c_int, m.ld() as c_int);
        let (one, mut info) = (1 as c_int, 0 as c_int);
        // SAFETY: `ab` holds `ld n` entries in LAPACK's band layout with fill room
        // (LDAB = 2 KL + KU + 1), `ipiv` and `b` hold `n`; LAPACK reads and writes only those.
        unsafe {
            dgbtrf_(
                &n,
                &n,
                &kl,
                &ku,
                m.ab.as_mut_ptr(),
                &ld,
                ipiv.as_mut_ptr(),
                &mut info,
            );
            if info != 0 {
                return Err(format!("dgbtrf: info = {info}"));
            }
            let trans = b'N' as c_char;
            dgbtrs_(
                &trans,
                &n,
                &kl,
                &ku,
                &one,
                m.ab.as_ptr(),
                &ld,
                ipiv.as_ptr(),
                b.as_mut_ptr(),
                &n,
                &mut info,
                1,
            );
        }
        if info != 0 {
            return Err(format!("dgbtrs: info = {info}"));
        }
        Ok(())
    }
}

/// Cost of one Newton iteration against the pad element count, beside its parts (assembly) and
/// the bare banded factorisation and solve of the same matrix: cgcm's own kernels and, with
/// `--features lapack`, LAPACK's `dgbtrf` + `dgbtrs`. Each bare timing includes copying the
/// assembled band into the factor's storage (a Newton iteration has to fill it too). Prints the
/// fitted exponents of cost ~ elements^p.
fn scaling_report() {
    let pads = [20usize, 40, 80, 160, 320, 640];
    println!(
        "\nnewton iteration vs pad elements (thread CPU time, median of 7; neck {} and shaft {} \
         elements; kl = ku = half-bandwidth):",
        SpatulaGeometry::default().neck_elements,
        SpatulaGeometry::default().shaft_elements
    );
    println!(
        "  pad  dofs  kl  newton sparse  newton banded  assembly  cgcm gbtf2+gbtrs  \
         LAPACK dgbtrf+dgbtrs  newton/LAPACK (paired)  [us]"
    );
    let mut cols: [Vec<f64>; 5] = Default::default();
    let mut xs = Vec::new();
    for &pad in &pads {
        let geometry = pad_geometry(pad);
        let mut s = Iteration::new(&geometry, LinearBackend::Sparse);
        let mut b = Iteration::new(&geometry, LinearBackend::Banded);
        let t_sparse = median_time(|| s.run());
        let t_assembly = median_time(|| {
            let st = state(&b.u, &b.z);
            b.model.assemble(&st, &mut b.r, Some(&mut b.k)).unwrap();
            b.r[0]
        });
        let band = b.linear.band_matrix(&b.k).expect("the banded backend");
        let rhs: Vec<f64> = (0..band.n)
            .map(|i| ((i * 7919) % 13) as f64 - 6.0)
            .collect();
        let (mut work, mut x, mut ipiv) = (band.clone(), rhs.clone(), vec![0usize; band.n]);
        let t_cgcm = median_time(|| {
            work.ab.copy_from_slice(&band.ab);
            x.copy_from_slice(&rhs);
            work.factor_solve(&mut ipiv, &mut x).unwrap();
            x[0]
        });
        // The Newton iteration and LAPACK's factorisation timed in turn, their ratio paired.
        #[cfg(feature = "lapack")]
        let (t_banded, t_lapack, ratio, diff) = {
            let x_cgcm = x.clone();
            let mut ip = vec![0; band.n];
            let (t_banded, t, ratio) = paired_median_time(
                || b.run(),
                || {
                    work.ab.copy_from_slice(&band.ab);
                    x.copy_from_slice(&rhs);
                    lapack::factor_solve(&mut work, &mut ip, &mut x).unwrap();
                    x[0]
                },
            );
            let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let d = x
                .iter()
                .zip(&x_cgcm)
                .fold(0.0f64, |m, (a, c)| m.max((a - c).abs()));
            (t_banded, t, ratio, d / scale)
        };
        #[cfg(not(feature = "lapack"))]
        let (t_banded, t_lapack, ratio, diff) =
            (median_time(|| b.run()), f64::NAN, f64::NAN, f64::NAN);
        println!(
            "  {pad:>4} {:>5} {:>3} {:>14.1} {:>14.1} {:>9.1} {:>17.1} {:>21.1} {:>14.2}{}",
            b.model.n_dofs(),
            band.kl,
            t_sparse * 1e6,
            t_banded * 1e6,
            t_assembly * 1e6,
            t_cgcm * 1e6,
            t_lapack * 1e6,
            ratio,
            if diff.is_nan() {
                String::new()
            } else {
                format!("  (solutions agree to {diff:.1e})")
            }
        );
        xs.push((pad + geometry.neck_elements + geometry.shaft_elements) as f64);
        for (c, t) in cols
            .iter_mut()
            .zip([t_sparse, t_banded, t_assembly, t_cgcm, t_lapack])
        {
            c.push(t);
        }
    }
    let names = [
        "newton sparse",
        "newton banded",
        "assembly",
        "cgcm gbtf2+gbtrs",
        "LAPACK",
    ];
    let fits: Vec<String> = names
        .iter()
        .zip(&cols)
        .filter(|(_, c)| c.iter().all(|t| t.is_finite()))
        .map(|(n, c)| format!("{n} {:.3}", loglog_slope(&xs, c)))
        .collect();
    println!(
        "  cost ~ elements^p over {}-{} elements: p = {}",
        xs[0],
        xs[xs.len() - 1],
        fits.join(", ")
    );
    if cfg!(not(feature = "lapack")) {
        println!("  (LAPACK column: run `cargo bench --bench solver --features lapack`)");
    }
}

criterion_group!(benches, kernels, runs);

fn main() {
    let filters: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-') && a != "solver")
        .collect();
    // `cargo bench --bench solver -- factorisation`: the factorisation table alone.
    if filters.iter().any(|f| f == "factorisation") {
        scaling_report();
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
    // `cargo bench -- <filter>` runs a subset; the factorisation table only when unfiltered.
    if filters.is_empty() {
        scaling_report();
    }
}
