//! Second-order forward-mode differentiation: a number that carries its value, gradient and
//! Hessian with respect to `N` independent variables.
//!
//! The 3-D rod element evaluates its discrete strain energy once with these numbers, the
//! element dofs seeded as the variables, and reads the internal force (gradient) and the second
//! derivatives (Hessian) from the result. Every operation applies the exact first- and
//! second-order chain rule, so the derivatives are those of the evaluated formula up to
//! round-off (no truncation error, unlike finite differences):
//!
//! ```text
//! (a b)'  = a' b + a b'            (a b)''  = a'' b + a' b'^T + b' a'^T + a b''
//! f(a)'   = f1 a'                  f(a)''   = f1 a'' + f2 a' a'^T      (f1 = f'(a), f2 = f''(a))
//! ```
//!
//! [`Scalar`] is the small interface the energy is written against; it is implemented for `f64`
//! (plain evaluation), for [`Jet`], and for [`Dual`], the same numbers without the Hessian, for
//! the evaluations that need the internal force only. A `Dual`'s gradient is computed by the
//! very operations of a `Jet`'s, in the same order, so the two gradients agree bit for bit
//! (tested); a residual-only evaluation is therefore the same residual, for ~N/2 less work.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// The arithmetic the generic rod kinematics needs.
pub trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// A constant.
    fn cst(c: f64) -> Self;
    /// The value (derivatives dropped).
    fn val(&self) -> f64;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// Arc tangent.
    fn atan(self) -> Self;
    /// `self * c` for a constant `c`.
    fn scale(self, c: f64) -> Self;
    /// `f(a, b)` from the value `f0`, gradient `d1 = (fa, fb)` and Hessian
    /// `d2 = (faa, fab, fbb)` of `f` at `(a, b)` ([`Jet::chain2`]).
    fn chain2(a: &Self, b: &Self, f0: f64, d1: [f64; 2], d2: [f64; 3]) -> Self;
}

impl Scalar for f64 {
    #[inline]
    fn cst(c: f64) -> Self {
        c
    }
    #[inline]
    fn val(&self) -> f64 {
        *self
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline]
    fn sin(self) -> Self {
        f64::sin(self)
    }
    #[inline]
    fn cos(self) -> Self {
        f64::cos(self)
    }
    #[inline]
    fn atan(self) -> Self {
        f64::atan(self)
    }
    #[inline]
    fn scale(self, c: f64) -> Self {
        self * c
    }
    #[inline]
    fn chain2(_: &Self, _: &Self, f0: f64, _: [f64; 2], _: [f64; 3]) -> Self {
        f0
    }
}

/// Value, gradient and Hessian with respect to `N` variables.
///
/// Only the upper triangle `h[i][k]`, `k >= i`, of the symmetric Hessian is computed and stored
/// (half the work); read it with [`Jet::hessian`].
#[derive(Debug, Clone, Copy)]
pub struct Jet<const N: usize> {
    /// Value.
    pub v: f64,
    /// Gradient.
    pub g: [f64; N],
    /// Hessian, upper triangle (`h[i][k]` for `k >= i`; the rest is not maintained).
    h: [[f64; N]; N],
}

impl<const N: usize> Jet<N> {
    /// The independent variable `i` with value `v`.
    pub fn var(v: f64, i: usize) -> Self {
        let mut j = Self::cst(v);
        j.g[i] = 1.0;
        j
    }

    /// Hessian entry `(i, k)` (either order).
    #[inline]
    pub fn hessian(&self, i: usize, k: usize) -> f64 {
        if k >= i {
            self.h[i][k]
        } else {
            self.h[k][i]
        }
    }

    /// `f(a, b)` of two jets from the value `f0`, the gradient `(fa, fb)` and the Hessian
    /// `(faa, fab, fbb)` of `f` at `(a.v, b.v)`: the chain rule
    /// `f'' = fa a'' + fb b'' + faa a' a'^T + fab (a' b'^T + b' a'^T) + fbb b' b'^T`.
    pub fn chain2(
        a: &Self,
        b: &Self,
        f0: f64,
        [fa, fb]: [f64; 2],
        [faa, fab, fbb]: [f64; 3],
    ) -> Self {
        Jet {
            v: f0,
            g: std::array::from_fn(|i| fa * a.g[i] + fb * b.g[i]),
            h: std::array::from_fn(|i| {
                let (ai, bi) = (a.g[i], b.g[i]);
                std::array::from_fn(|k| {
                    if k >= i {
                        fa * a.h[i][k]
                            + fb * b.h[i][k]
                            + faa * ai * a.g[k]
                            + fab * (ai * b.g[k] + bi * a.g[k])
                            + fbb * bi * b.g[k]
                    } else {
                        0.0
                    }
                })
            }),
        }
    }

    /// `f(self)` from `f0 = f(a)`, `f1 = f'(a)`, `f2 = f''(a)`.
    #[inline]
    fn chain(&self, f0: f64, f1: f64, f2: f64) -> Self {
        Jet {
            v: f0,
            g: std::array::from_fn(|i| f1 * self.g[i]),
            h: std::array::from_fn(|i| {
                let gi = f2 * self.g[i];
                std::array::from_fn(|k| {
                    if k >= i {
                        f1 * self.h[i][k] + gi * self.g[k]
                    } else {
                        0.0
                    }
                })
            }),
        }
    }
}

impl<const N: usize> Add for Jet<N> {
    type Output = Self;
    #[inline]
    fn add(mut self, o: Self) -> Self {
        self.v += o.v;
        for i in 0..N {
            self.g[i] += o.g[i];
            for k in i..N {
                self.h[i][k] += o.h[i][k];
            }
        }
        self
    }
}

impl<const N: usize> Sub for Jet<N> {
    type Output = Self;
    #[inline]
    fn sub(mut self, o: Self) -> Self {
        self.v -= o.v;
        for i in 0..N {
            self.g[i] -= o.g[i];
            for k in i..N {
                self.h[i][k] -= o.h[i][k];
            }
        }
        self
    }
}

impl<const N: usize> Neg for Jet<N> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        self.scale(-1.0)
    }
}

impl<const N: usize> Mul for Jet<N> {
    type Output = Self;
    // the product rule has sums in it
    #[allow(clippy::suspicious_arithmetic_impl)]
    #[inline]
    fn mul(self, o: Self) -> Self {
        // the upper triangle only (the rest is not maintained, type docs), each entry written
        // once, without zeroing the whole Hessian first
        let (u, w) = (self.v, o.v);
        Jet {
            v: u * w,
            g: std::array::from_fn(|i| u * o.g[i] + w * self.g[i]),
            h: std::array::from_fn(|i| {
                let (a, b) = (self.g[i], o.g[i]);
                std::array::from_fn(|k| {
                    if k >= i {
                        u * o.h[i][k] + w * self.h[i][k] + a * o.g[k] + b * self.g[k]
                    } else {
                        0.0
                    }
                })
            }),
        }
    }
}

impl<const N: usize> Div for Jet<N> {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        let inv = 1.0 / o.v;
        self * o.chain(inv, -inv * inv, 2.0 * inv * inv * inv)
    }
}

impl<const N: usize> Scalar for Jet<N> {
    #[inline]
    fn cst(c: f64) -> Self {
        Jet {
            v: c,
            g: [0.0; N],
            h: [[0.0; N]; N],
        }
    }
    #[inline]
    fn val(&self) -> f64 {
        self.v
    }
    #[inline]
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        self.chain(s, 0.5 / s, -0.25 / (s * self.v))
    }
    #[inline]
    fn sin(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(s, c, -s)
    }
    #[inline]
    fn cos(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(c, -s, -c)
    }
    #[inline]
    fn atan(self) -> Self {
        let d = 1.0 / (1.0 + self.v * self.v);
        self.chain(self.v.atan(), d, -2.0 * self.v * d * d)
    }
    #[inline]
    fn scale(mut self, c: f64) -> Self {
        self.v *= c;
        for i in 0..N {
            self.g[i] *= c;
            for k in i..N {
                self.h[i][k] *= c;
            }
        }
        self
    }
    #[inline]
    fn chain2(a: &Self, b: &Self, f0: f64, d1: [f64; 2], d2: [f64; 3]) -> Self {
        Jet::chain2(a, b, f0, d1, d2)
    }
}

/// A number seeded with `N` independent variables (module docs): [`Jet`] or [`Dual`].
pub trait Seeded<const N: usize>: Scalar {
    /// The independent variable `i` with value `v`.
    fn var(v: f64, i: usize) -> Self;
    /// The gradient.
    fn grad(&self) -> &[f64; N];
    /// The value and gradient as a [`Dual`] (the same numbers to the bit).
    fn to_dual(&self) -> Dual<N>;
}

impl<const N: usize> Seeded<N> for Jet<N> {
    #[inline]
    fn var(v: f64, i: usize) -> Self {
        Jet::var(v, i)
    }
    #[inline]
    fn grad(&self) -> &[f64; N] {
        &self.g
    }
    #[inline]
    fn to_dual(&self) -> Dual<N> {
        Dual {
            v: self.v,
            g: self.g,
        }
    }
}

/// A number over `N` variables built from one over `M <= N` of them: `embed(s, map)` is `s` with
/// its variable `a` as variable `map[a]` (distinct entries), all other derivatives zero. A
/// function that depends on a few of the variables is evaluated over those alone and embedded:
/// the same numbers to the bit as its evaluation over all `N` (every derivative is the same
/// sum of the same products; the others are sums of exact zeros), for `(M/N)^2` of a [`Jet`]'s
/// work.
pub trait Embed<const M: usize, const N: usize>: Seeded<N> {
    /// The number over the `M` variables.
    type Small: Seeded<M>;
    /// `s` over the `N` variables (type docs).
    fn embed(s: &Self::Small, map: &[usize; M]) -> Self;
}

impl<const M: usize, const N: usize> Embed<M, N> for Jet<N> {
    type Small = Jet<M>;
    #[inline]
    fn embed(s: &Jet<M>, map: &[usize; M]) -> Self {
        let mut r = Self::cst(s.v);
        for a in 0..M {
            r.g[map[a]] = s.g[a];
            for b in a..M {
                let (i, k) = (map[a].min(map[b]), map[a].max(map[b]));
                r.h[i][k] = s.h[a][b];
            }
        }
        r
    }
}

impl<const M: usize, const N: usize> Embed<M, N> for Dual<N> {
    type Small = Dual<M>;
    #[inline]
    fn embed(s: &Dual<M>, map: &[usize; M]) -> Self {
        let mut r = Self::cst(s.v);
        for a in 0..M {
            r.g[map[a]] = s.g[a];
        }
        r
    }
}

/// Value and gradient with respect to `N` variables: a [`Jet`] without its Hessian, the same
/// gradient to the bit (module docs).
#[derive(Debug, Clone, Copy)]
pub struct Dual<const N: usize> {
    /// Value.
    pub v: f64,
    /// Gradient.
    pub g: [f64; N],
}

impl<const N: usize> Dual<N> {
    /// `f(self)` from `f0 = f(a)`, `f1 = f'(a)` (as [`Jet`]'s chain rule, first order).
    #[inline]
    fn chain(&self, f0: f64, f1: f64) -> Self {
        let mut r = Self::cst(f0);
        for i in 0..N {
            r.g[i] = f1 * self.g[i];
        }
        r
    }
}

impl<const N: usize> Seeded<N> for Dual<N> {
    #[inline]
    fn var(v: f64, i: usize) -> Self {
        let mut d = Self::cst(v);
        d.g[i] = 1.0;
        d
    }
    #[inline]
    fn grad(&self) -> &[f64; N] {
        &self.g
    }
    #[inline]
    fn to_dual(&self) -> Dual<N> {
        *self
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    #[inline]
    fn add(mut self, o: Self) -> Self {
        self.v += o.v;
        for i in 0..N {
            self.g[i] += o.g[i];
        }
        self
    }
}

impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    #[inline]
    fn sub(mut self, o: Self) -> Self {
        self.v -= o.v;
        for i in 0..N {
            self.g[i] -= o.g[i];
        }
        self
    }
}

impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        self.scale(-1.0)
    }
}

impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        let mut r = Self::cst(self.v * o.v);
        for i in 0..N {
            r.g[i] = self.v * o.g[i] + o.v * self.g[i];
        }
        r
    }
}

impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        // as Jet: a product with the reciprocal, so the gradient is the same to the bit
        let inv = 1.0 / o.v;
        self * o.chain(inv, -inv * inv)
    }
}

impl<const N: usize> Scalar for Dual<N> {
    #[inline]
    fn cst(c: f64) -> Self {
        Dual { v: c, g: [0.0; N] }
    }
    #[inline]
    fn val(&self) -> f64 {
        self.v
    }
    #[inline]
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        self.chain(s, 0.5 / s)
    }
    #[inline]
    fn sin(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(s, c)
    }
    #[inline]
    fn cos(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(c, -s)
    }
    #[inline]
    fn atan(self) -> Self {
        let d = 1.0 / (1.0 + self.v * self.v);
        self.chain(self.v.atan(), d)
    }
    #[inline]
    fn scale(mut self, c: f64) -> Self {
        self.v *= c;
        for i in 0..N {
            self.g[i] *= c;
        }
        self
    }
    #[inline]
    fn chain2(a: &Self, b: &Self, f0: f64, [fa, fb]: [f64; 2], _: [f64; 3]) -> Self {
        let mut r = Self::cst(f0);
        for i in 0..N {
            r.g[i] = fa * a.g[i] + fb * b.g[i];
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The jet's gradient and Hessian of a composite function against central differences
    /// (step 1e-4, error ~1e-8 relative); tolerance 1e-6.
    #[test]
    fn jet_derivatives_match_finite_differences() {
        fn f<S: Scalar>(x: [S; 3]) -> S {
            let r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + S::cst(0.3);
            (r2.sqrt() * x[0].sin() + x[1].cos() * x[2]) / (x[2] * x[2] + S::cst(1.0))
                + (x[0] - x[1]).atan()
        }
        let x0 = [0.4, -0.7, 1.1];
        let xj: [Jet<3>; 3] = std::array::from_fn(|i| Jet::var(x0[i], i));
        let j = f(xj);
        assert!((j.v - f(x0)).abs() < 1e-15);
        let h = 1e-4;
        for a in 0..3 {
            let mut xp = x0;
            let mut xm = x0;
            xp[a] += h;
            xm[a] -= h;
            let fd = (f(xp) - f(xm)) / (2.0 * h);
            assert!((fd - j.g[a]).abs() < 1e-6, "g[{a}]: {fd} vs {}", j.g[a]);
            let gp = f(std::array::from_fn(|i| Jet::<3>::var(xp[i], i))).g;
            let gm = f(std::array::from_fn(|i| Jet::<3>::var(xm[i], i))).g;
            for b in 0..3 {
                let fd = (gp[b] - gm[b]) / (2.0 * h);
                assert!(
                    (fd - j.hessian(a, b)).abs() < 1e-6,
                    "h[{a}][{b}]: {fd} vs {}",
                    j.hessian(a, b)
                );
            }
        }
    }

    /// [`Embed`]: a function of two of four variables evaluated over those two and embedded is
    /// its evaluation over all four, value, gradient and Hessian, to the bit, for jets and duals,
    /// with the map in and out of order. Tolerance: exact (the embedding docs).
    #[test]
    fn embedded_evaluation_is_the_full_one_to_the_bit() {
        fn f<S: Scalar>(x: [S; 2]) -> S {
            let r2 = x[0] * x[0] + x[1] * x[1] + S::cst(0.3);
            (r2.sqrt() * x[0].sin() - x[1].cos()) / (x[1] * x[1] + S::cst(1.0)) + x[0].atan()
        }
        let x0 = [0.4, -0.7];
        for map in [[1usize, 3], [3, 0]] {
            let small = f::<Jet<2>>([Jet::var(x0[0], 0), Jet::var(x0[1], 1)]);
            let e: Jet<4> = Embed::embed(&small, &map);
            let full = f::<Jet<4>>([Jet::var(x0[0], map[0]), Jet::var(x0[1], map[1])]);
            assert_eq!(e.v.to_bits(), full.v.to_bits());
            for i in 0..4 {
                assert_eq!(e.g[i].to_bits(), full.g[i].to_bits(), "g[{i}]");
                for k in 0..4 {
                    assert_eq!(e.hessian(i, k), full.hessian(i, k), "h[{i}][{k}]");
                }
            }
            let small = f::<Dual<2>>([Dual::var(x0[0], 0), Dual::var(x0[1], 1)]);
            let e: Dual<4> = Embed::embed(&small, &map);
            let full = f::<Dual<4>>([Dual::var(x0[0], map[0]), Dual::var(x0[1], map[1])]);
            assert_eq!(e.v.to_bits(), full.v.to_bits());
            for i in 0..4 {
                assert_eq!(e.g[i].to_bits(), full.g[i].to_bits(), "dual g[{i}]");
            }
        }
    }

    /// A [`Dual`]'s value and gradient are a [`Jet`]'s to the bit, on a function using every
    /// operation (the residual-only path relies on it). Tolerance: exact.
    #[test]
    fn dual_gradient_is_the_jets_bit_for_bit() {
        fn f<S: Scalar>(x: [S; 3]) -> S {
            let r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + S::cst(0.3);
            let two = S::chain2(&x[0], &x[1], 0.7, [1.3, -0.4], [0.2, 0.1, -0.3]);
            (r2.sqrt() * x[0].sin() - x[1].cos() * x[2]) / (x[2] * x[2] + S::cst(1.0))
                + (x[0] - x[1]).atan().scale(1.7)
                - two * (-x[2])
        }
        for x0 in [[0.4, -0.7, 1.1], [-2.3, 0.05, 0.6], [1e-3, 3.0, -1.9]] {
            let j = f::<Jet<3>>(std::array::from_fn(|i| Jet::var(x0[i], i)));
            let d = f::<Dual<3>>(std::array::from_fn(|i| Dual::var(x0[i], i)));
            assert_eq!(j.v.to_bits(), d.v.to_bits());
            for i in 0..3 {
                assert_eq!(j.g[i].to_bits(), d.g[i].to_bits(), "g[{i}] at {x0:?}");
            }
        }
    }
}
