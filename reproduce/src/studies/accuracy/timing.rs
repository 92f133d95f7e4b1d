//! The study's cost measure: the CPU time of the thread that ran a case, the median of several
//! repetitions of a cheap run (see the study's module docs).

use super::{MAX_REPEATS, REPEAT_BELOW_S};
use std::time::Instant;

/// CPU time of the calling thread \[s\], if the platform tells it.
pub fn thread_cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

pub(crate) fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    let n = x.len();
    if n % 2 == 1 {
        x[n / 2]
    } else {
        0.5 * (x[n / 2 - 1] + x[n / 2])
    }
}

/// A run's result with its cost.
#[derive(Debug, Clone)]
pub struct Timed<R> {
    /// The result of the first repetition (every repetition's must be the same).
    pub result: R,
    /// Median CPU time of the running thread \[s\].
    pub cpu_s: f64,
    /// Median wall time \[s\].
    pub wall_s: f64,
    /// Repetitions timed.
    pub repeats: usize,
}

/// Run `run` and time it, repeated while cheap (until the repetitions' CPU time reaches
/// [`REPEAT_BELOW_S`], at most [`MAX_REPEATS`] times). `fingerprint` of every repetition must equal
/// the first's (the runs must be deterministic); `what` names the run in the error.
pub fn timed<R>(
    what: &str,
    mut run: impl FnMut() -> anyhow::Result<R>,
    fingerprint: impl Fn(&R) -> String,
) -> anyhow::Result<Timed<R>> {
    let (mut cpu, mut wall) = (Vec::new(), Vec::new());
    let mut first: Option<(R, String)> = None;
    loop {
        let c0 = thread_cpu_seconds();
        let t0 = Instant::now();
        let r = run()?;
        let w = t0.elapsed().as_secs_f64();
        wall.push(w);
        cpu.push(match (c0, thread_cpu_seconds()) {
            (Some(a), Some(b)) => b - a,
            _ => w,
        });
        let f = fingerprint(&r);
        match &first {
            None => first = Some((r, f)),
            Some((_, f0)) => anyhow::ensure!(
                *f0 == f,
                "{what}: a repetition differs (non-deterministic run)"
            ),
        }
        if cpu.len() >= MAX_REPEATS || cpu.iter().sum::<f64>() >= REPEAT_BELOW_S {
            break;
        }
    }
    Ok(Timed {
        result: first.expect("at least one run").0,
        repeats: cpu.len(),
        cpu_s: median(cpu),
        wall_s: median(wall),
    })
}
