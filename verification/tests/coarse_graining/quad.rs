//! Quadrature helpers on `quadrature::double_exponential` that keep the reported error estimates, and
//! a log-log rate fit.

use std::cell::Cell;

/// An integral with the summed error estimate reported by the double-exponential rule.
#[derive(Debug, Clone, Copy)]
pub struct Integral {
    pub value: f64,
    pub error: f64,
    pub evaluations: usize,
}

/// `int_a^b f` by the double-exponential rule with absolute target `tol`.
pub fn finite(f: impl Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> Integral {
    let o = quadrature::double_exponential::integrate(f, a, b, tol);
    Integral {
        value: o.integral,
        error: o.error_estimate,
        evaluations: o.num_function_evaluations as usize,
    }
}

/// `int f` over consecutive pieces `[p0, p1], [p1, p2], ...` (split where the integrand has structure);
/// each piece gets the target `tol / pieces`.
pub fn pieces(f: impl Fn(f64) -> f64, points: &[f64], tol: f64) -> Integral {
    let n = (points.len() - 1) as f64;
    let mut sum = Integral {
        value: 0.0,
        error: 0.0,
        evaluations: 0,
    };
    for w in points.windows(2) {
        let o = finite(&f, w[0], w[1], tol / n);
        sum.value += o.value;
        sum.error += o.error;
        sum.evaluations += o.evaluations;
    }
    sum
}

/// `int_a^inf f` through `x = a + scale t / (1 - t)`, `t in [0, 1)` (algebraic decay becomes smooth).
pub fn to_infinity(f: impl Fn(f64) -> f64, a: f64, scale: f64, tol: f64) -> Integral {
    finite(
        |t: f64| {
            let u = 1.0 - t;
            f(a + scale * t / u) * scale / (u * u)
        },
        0.0,
        1.0,
        tol,
    )
}

/// Geometric breakpoints `a, a + h, a + 2h, a + 4h, ...` up to `b` (for integrands peaked at `a`).
pub fn graded(a: f64, b: f64, h: f64) -> Vec<f64> {
    let mut p = vec![a];
    let mut step = h;
    while a + step < b {
        p.push(a + step);
        step *= 2.0;
    }
    p.push(b);
    p
}

/// Tracks the largest error estimate of inner integrals in a nested integration.
#[derive(Default)]
pub struct InnerErrors {
    worst_relative: Cell<f64>,
}

impl InnerErrors {
    /// Record an inner integral's error estimate relative to `scale` (the magnitude its target was set
    /// from: an upper bound of the inner integral over the whole range) and return its value.
    pub fn record(&self, o: Integral, scale: f64) -> f64 {
        let rel = o.error / scale;
        if rel > self.worst_relative.get() {
            self.worst_relative.set(rel);
        }
        o.value
    }

    /// The largest error estimate recorded, relative to its scale.
    pub fn worst_relative(&self) -> f64 {
        self.worst_relative.get()
    }
}

/// Least-squares slope of `ln y` against `ln x`.
pub fn log_log_slope(x: &[f64], y: &[f64]) -> f64 {
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let n = lx.len() as f64;
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}
