//! Finite rotations: the exponential and logarithmic maps and the tangent operator.
//!
//! A rotation `Lambda in SO(3)` is stored as a unit quaternion `q = (w, v)`; the rotation vector
//! `psi = theta e` (angle `theta = |psi|`, axis `e`) is its logarithm, `q = exp(psi) =
//! (cos(theta/2), sin(theta/2) e)`, `Lambda = exp(hat(psi))` (Rodrigues), `hat(a) b = a x b`.
//!
//! The tangent operator `T(psi)` relates the variation of the rotation vector to the *material*
//! (right) spin: `Lambda^T dLambda = hat(T(psi) dpsi)`, with (e.g. Ibrahimbegovic, Frey and Kozar
//! 1995; Crisfield and Jelenic 1999; up to their left/right conventions)
//!
//! ```text
//! T(psi)    = I - (1 - cos theta)/theta^2 hat(psi) + (theta - sin theta)/theta^3 hat(psi)^2
//! T(psi)^-1 = I + 1/2 hat(psi) + (1 - (theta/2) cot(theta/2))/theta^2 hat(psi)^2
//! ```
//!
//! and `dLambda Lambda^T = hat(T(psi)^T dpsi)` for the spatial spin. For `theta -> 0` the
//! coefficients are evaluated by their Taylor series (below `theta^2 = 1e-3`, truncation
//! error < 1e-20), so the maps are smooth through the identity, which the second-order
//! differentiation of the rod energy needs (the increments are evaluated at exactly zero).
//!
//! The functions come in two forms: generic over [`Scalar`] on `[S; 3]` arrays and [`Quat`] (used
//! inside the element, differentiated by [`super::jet`]), and plain `f64` ones on nalgebra types.
//! Checked in the unit tests below: exp / log round trips (including angles near 0 and pi), agreement
//! with nalgebra's `UnitQuaternion`, and `T`, `T^-1` against central differences of `exp`.

use super::jet::Scalar;
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// Below this `theta^2` the trigonometric coefficients are taken from their Taylor series.
const SERIES: f64 = 1e-3;

/// A quaternion `w + v` over a generic scalar (unit length where it represents a rotation).
#[derive(Debug, Clone, Copy)]
pub struct Quat<S> {
    /// Scalar part.
    pub w: S,
    /// Vector part.
    pub v: [S; 3],
}

/// `a . b`.
#[inline]
pub fn dot<S: Scalar>(a: &[S; 3], b: &[S; 3]) -> S {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a x b`.
#[inline]
pub fn cross<S: Scalar>(a: &[S; 3], b: &[S; 3]) -> [S; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `a + c b`.
#[inline]
pub fn axpy<S: Scalar>(a: &[S; 3], c: S, b: &[S; 3]) -> [S; 3] {
    [a[0] + c * b[0], a[1] + c * b[1], a[2] + c * b[2]]
}

/// `a + c b` for a constant `c`: [`axpy`] with `S::cst(c)` to the bit (a product with a
/// constant adds only exact zeros to `c b`'s derivatives), for a fraction of a jet product.
#[inline]
pub fn axpy_c<S: Scalar>(a: &[S; 3], c: f64, b: &[S; 3]) -> [S; 3] {
    [
        a[0] + b[0].scale(c),
        a[1] + b[1].scale(c),
        a[2] + b[2].scale(c),
    ]
}

/// `a x b` for a constant `b`: [`cross`] with `b` as constants, to the bit (as [`axpy_c`]).
#[inline]
pub fn cross_c<S: Scalar>(a: &[S; 3], b: &[f64; 3]) -> [S; 3] {
    [
        a[1].scale(b[2]) - a[2].scale(b[1]),
        a[2].scale(b[0]) - a[0].scale(b[2]),
        a[0].scale(b[1]) - a[1].scale(b[0]),
    ]
}

impl<S: Scalar> Quat<S> {
    /// The quaternion of an `f64` unit quaternion.
    pub fn from_unit(q: &UnitQuaternion<f64>) -> Self {
        Quat {
            w: S::cst(q.w),
            v: [S::cst(q.i), S::cst(q.j), S::cst(q.k)],
        }
    }

    /// Hamilton product `self * o` (the rotation `o` followed by `self`).
    #[inline]
    pub fn mul(&self, o: &Quat<S>) -> Quat<S> {
        let c = cross(&self.v, &o.v);
        Quat {
            w: self.w * o.w - dot(&self.v, &o.v),
            v: [
                self.w * o.v[0] + o.w * self.v[0] + c[0],
                self.w * o.v[1] + o.w * self.v[1] + c[1],
                self.w * o.v[2] + o.w * self.v[2] + c[2],
            ],
        }
    }

    /// Conjugate (the inverse rotation).
    #[inline]
    pub fn conj(&self) -> Quat<S> {
        Quat {
            w: self.w,
            v: [-self.v[0], -self.v[1], -self.v[2]],
        }
    }

    /// `Lambda a`: `a + 2 w (v x a) + 2 v x (v x a)`.
    #[inline]
    pub fn rotate(&self, a: &[S; 3]) -> [S; 3] {
        let t = cross(&self.v, a);
        let t2 = [t[0].scale(2.0), t[1].scale(2.0), t[2].scale(2.0)];
        let u = cross(&self.v, &t2);
        [
            a[0] + self.w * t2[0] + u[0],
            a[1] + self.w * t2[1] + u[1],
            a[2] + self.w * t2[2] + u[2],
        ]
    }

    /// `Lambda^T a`.
    #[inline]
    pub fn rotate_inv(&self, a: &[S; 3]) -> [S; 3] {
        self.conj().rotate(a)
    }

    /// `Lambda^T a` of a constant `a`: [`Self::rotate_inv`] of `a` as constants, to the bit
    /// (as [`axpy_c`]).
    #[inline]
    pub fn rotate_inv_c(&self, a: &[f64; 3]) -> [S; 3] {
        let q = self.conj();
        let t = cross_c(&q.v, a);
        let t2 = [t[0].scale(2.0), t[1].scale(2.0), t[2].scale(2.0)];
        let u = cross(&q.v, &t2);
        [
            S::cst(a[0]) + q.w * t2[0] + u[0],
            S::cst(a[1]) + q.w * t2[1] + u[1],
            S::cst(a[2]) + q.w * t2[2] + u[2],
        ]
    }
}

/// `exp(psi)` as a unit quaternion `(cos(theta/2), sin(theta/2)/theta psi)`.
pub fn exp_quat<S: Scalar>(psi: &[S; 3]) -> Quat<S> {
    let t2 = dot(psi, psi);
    let (c, s) = if t2.val() < SERIES {
        // cos(t/2) and sin(t/2)/t as series in t^2
        let c = S::cst(1.0)
            + t2 * (S::cst(-1.0 / 8.0) + t2 * (S::cst(1.0 / 384.0) + t2.scale(-1.0 / 46080.0)));
        let s = S::cst(0.5)
            + t2 * (S::cst(-1.0 / 48.0) + t2 * (S::cst(1.0 / 3840.0) + t2.scale(-1.0 / 645120.0)));
        (c, s)
    } else {
        let t = t2.sqrt();
        let h = t.scale(0.5);
        (h.cos(), h.sin() / t)
    };
    Quat {
        w: c,
        v: [s * psi[0], s * psi[1], s * psi[2]],
    }
}

/// `log(q)`: the rotation vector of angle in `[0, pi]` (the sign of `q` is chosen with `w >= 0`).
pub fn log_quat<S: Scalar>(q: &Quat<S>) -> [S; 3] {
    let q = if q.w.val() < 0.0 {
        Quat {
            w: -q.w,
            v: [-q.v[0], -q.v[1], -q.v[2]],
        }
    } else {
        *q
    };
    let s2 = dot(&q.v, &q.v);
    let w = q.w;
    // psi = f v with f = 2 atan2(|v|, w) / |v|
    let f = if w.val() > 0.0 && s2.val() < SERIES * w.val() * w.val() {
        // atan(x)/x = 1 - x^2/3 + x^4/5 - ... with x^2 = s2/w^2
        let x2 = s2 / (w * w);
        let series = S::cst(1.0)
            + x2 * (S::cst(-1.0 / 3.0)
                + x2 * (S::cst(1.0 / 5.0) + x2 * (S::cst(-1.0 / 7.0) + x2.scale(1.0 / 9.0))));
        series.scale(2.0) / w
    } else {
        let s = s2.sqrt();
        let angle = if w.val() >= s.val() {
            (s / w).atan()
        } else {
            S::cst(std::f64::consts::FRAC_PI_2) - (w / s).atan()
        };
        angle.scale(2.0) / s
    };
    [f * q.v[0], f * q.v[1], f * q.v[2]]
}

/// The coefficients `((1 - cos theta)/theta^2, (theta - sin theta)/theta^3)` of the tangent
/// operator at `theta^2 = t2` (module docs).
fn tangent_coefficients<S: Scalar>(t2: S) -> (S, S) {
    if t2.val() < SERIES {
        let ca = S::cst(0.5)
            + t2 * (S::cst(-1.0 / 24.0) + t2 * (S::cst(1.0 / 720.0) + t2.scale(-1.0 / 40320.0)));
        let cb = S::cst(1.0 / 6.0)
            + t2 * (S::cst(-1.0 / 120.0) + t2 * (S::cst(1.0 / 5040.0) + t2.scale(-1.0 / 362880.0)));
        (ca, cb)
    } else {
        let t = t2.sqrt();
        ((S::cst(1.0) - t.cos()) / t2, (t - t.sin()) / (t2 * t))
    }
}

/// `T(psi) a` (see the module docs).
pub fn tangent_apply<S: Scalar>(psi: &[S; 3], a: &[S; 3]) -> [S; 3] {
    let t2 = dot(psi, psi);
    let (ca, cb) = tangent_coefficients(t2);
    let pa = cross(psi, a);
    let ppa = cross(psi, &pa);
    [
        a[0] - ca * pa[0] + cb * ppa[0],
        a[1] - ca * pa[1] + cb * ppa[1],
        a[2] - ca * pa[2] + cb * ppa[2],
    ]
}

/// `T(psi)^T a` (the spatial spin's operator, module docs).
pub fn tangent_t_apply<S: Scalar>(psi: &[S; 3], a: &[S; 3]) -> [S; 3] {
    tangent_apply(&[-psi[0], -psi[1], -psi[2]], a)
}

/// `T(psi)^-1 a` (module docs).
pub fn tangent_inv_apply<S: Scalar>(psi: &[S; 3], a: &[S; 3]) -> [S; 3] {
    let t2 = dot(psi, psi);
    let c = if t2.val() < SERIES {
        S::cst(1.0 / 12.0)
            + t2 * (S::cst(1.0 / 720.0) + t2 * (S::cst(1.0 / 30240.0) + t2.scale(1.0 / 1209600.0)))
    } else {
        let h = t2.sqrt().scale(0.5);
        (S::cst(1.0) - h * h.cos() / h.sin()) / t2
    };
    let pa = cross(psi, a);
    let ppa = cross(psi, &pa);
    [
        a[0] + pa[0].scale(0.5) + c * ppa[0],
        a[1] + pa[1].scale(0.5) + c * ppa[1],
        a[2] + pa[2].scale(0.5) + c * ppa[2],
    ]
}

/// Below this `theta^2` the derivatives of the tangent operator's coefficients are taken from
/// their Taylor series (truncation < 1e-19 relative; above it the closed forms lose at most
/// ~1e-13 to cancellation).
const SERIES_D: f64 = 1e-2;

/// `(D T(psi)[d])^T m`: the transpose of the derivative of the tangent operator in the direction
/// `d`, applied to `m`, that the variation of the curvature `T(psi) psi'` needs
/// ([`super::element`] module docs: `m . D T(psi)[psi'] dpsi` is linear in `dpsi`, and this is
/// its gradient). With `T v = v - a psi x v + b psi x (psi x v)`, `a = (1 - cos theta)/theta^2`,
/// `b = (theta - sin theta)/theta^3`, `a1 = a'(theta)/theta`, `b1 = b'(theta)/theta` and
/// `D T[d] v = -a1 (psi.d) psi x v - a d x v + b1 (psi.d) psi x (psi x v) + b (d x (psi x v) +
/// psi x (d x v))`:
///
/// ```text
/// result = -a1 (psi.d) (m x psi) - a (m x d) + b1 (psi.d) ((m.psi) psi - theta^2 m)
///          + b ((m.psi) d + (m.d) psi - 2 (psi.d) m)
/// ```
pub fn tangent_derivative_apply<S: Scalar>(psi: &[S; 3], d: &[S; 3], m: &[S; 3]) -> [S; 3] {
    let t2 = dot(psi, psi);
    let (ca, cb) = tangent_coefficients(t2);
    let (a1, b1) = if t2.val() < SERIES_D {
        let a1 = S::cst(-1.0 / 12.0)
            + t2 * (S::cst(1.0 / 180.0)
                + t2 * (S::cst(-1.0 / 6720.0)
                    + t2 * (S::cst(1.0 / 453600.0) + t2.scale(-1.0 / 47900160.0))));
        let b1 = S::cst(-1.0 / 60.0)
            + t2 * (S::cst(1.0 / 1260.0)
                + t2 * (S::cst(-1.0 / 60480.0)
                    + t2 * (S::cst(1.0 / 4989600.0) + t2.scale(-1.0 / 622702080.0))));
        (a1, b1)
    } else {
        let t = t2.sqrt();
        let (s, c) = (t.sin(), t.cos());
        let one_c = S::cst(1.0) - c;
        let q = t2 * t2;
        (
            (t * s - one_c.scale(2.0)) / q,
            (one_c - (t - s).scale(3.0) / t) / q,
        )
    };
    let mp = cross(m, psi);
    let md = cross(m, d);
    let pd = dot(psi, d);
    let pm = dot(psi, m);
    let dm = dot(d, m);
    let ka = a1 * pd;
    let kb = b1 * pd;
    std::array::from_fn(|c| {
        cb * (d[c] * pm + psi[c] * dm - (pd * m[c]).scale(2.0)) - ka * mp[c] - ca * md[c]
            + kb * (pm * psi[c] - t2 * m[c])
    })
}

/// `hat(a)`: the skew matrix with `hat(a) b = a x b`.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// `exp(psi)` as a unit quaternion.
pub fn exp_map(psi: &Vector3<f64>) -> UnitQuaternion<f64> {
    let q = exp_quat(&[psi.x, psi.y, psi.z]);
    UnitQuaternion::new_normalize(Quaternion::new(q.w, q.v[0], q.v[1], q.v[2]))
}

/// `log(q)`: the rotation vector with angle in `[0, pi]`.
pub fn log_map(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let p = log_quat(&Quat::<f64>::from_unit(q));
    Vector3::new(p[0], p[1], p[2])
}

/// The tangent operator `T(psi)`: `Lambda^T dLambda = hat(T(psi) dpsi)`.
pub fn tangent(psi: &Vector3<f64>) -> Matrix3<f64> {
    let p = [psi.x, psi.y, psi.z];
    let mut t = Matrix3::zeros();
    for c in 0..3 {
        let mut e = [0.0; 3];
        e[c] = 1.0;
        let col = tangent_apply(&p, &e);
        t[(0, c)] = col[0];
        t[(1, c)] = col[1];
        t[(2, c)] = col[2];
    }
    t
}

/// The inverse tangent operator `T(psi)^-1` (closed form, module docs).
pub fn tangent_inv(psi: &Vector3<f64>) -> Matrix3<f64> {
    let t2 = psi.norm_squared();
    let c = if t2 < SERIES {
        1.0 / 12.0 + t2 * (1.0 / 720.0 + t2 * (1.0 / 30240.0 + t2 / 1209600.0))
    } else {
        let t = t2.sqrt();
        (1.0 - 0.5 * t / (0.5 * t).tan()) / t2
    };
    let h = skew(psi);
    Matrix3::identity() + 0.5 * h + c * h * h
}

#[cfg(test)]
mod tests {
    use super::*;

    fn samples() -> Vec<Vector3<f64>> {
        vec![
            Vector3::zeros(),
            Vector3::new(1e-9, -2e-9, 3e-10),
            Vector3::new(0.01, -0.015, 0.02),
            Vector3::new(0.3, -0.5, 0.8),
            Vector3::new(-1.2, 0.4, 2.0),
            Vector3::new(0.0, 0.0, std::f64::consts::PI - 1e-6),
            Vector3::new(1.7, -1.9, 0.6),
        ]
    }

    /// exp agrees with nalgebra's `from_scaled_axis` to 1e-15 and log inverts it to 1e-12
    /// (angles below pi, where the logarithm is unique).
    #[test]
    fn exp_and_log_are_inverse_and_match_nalgebra() {
        for psi in samples() {
            let q = exp_map(&psi);
            let r = UnitQuaternion::from_scaled_axis(psi);
            assert!(q.angle_to(&r) < 1e-15 * (1.0 + psi.norm()), "{psi:?}");
            let back = log_map(&q);
            assert!((back - psi).norm() < 1e-12, "{psi:?} -> {back:?}");
            let a = Vector3::new(0.3, -1.1, 0.7);
            let g = Quat::<f64>::from_unit(&q).rotate(&[a.x, a.y, a.z]);
            let e = r * a;
            assert!((Vector3::new(g[0], g[1], g[2]) - e).norm() < 1e-14);
            let gi = Quat::<f64>::from_unit(&q).rotate_inv(&[a.x, a.y, a.z]);
            let ei = r.inverse() * a;
            assert!((Vector3::new(gi[0], gi[1], gi[2]) - ei).norm() < 1e-14);
        }
    }

    /// `Lambda(psi)^T dLambda/dpsi_c = hat(T(psi) e_c)` against central differences of exp
    /// (step 1e-6, error ~1e-11), tolerance 1e-8; `T T^-1 = I` to 1e-13.
    #[test]
    fn tangent_matches_finite_differences_and_inverse() {
        let h = 1e-6;
        for psi in samples() {
            let t = tangent(&psi);
            let lam = exp_map(&psi).to_rotation_matrix().into_inner();
            for c in 0..3 {
                let mut e = Vector3::zeros();
                e[c] = h;
                let lp = exp_map(&(psi + e)).to_rotation_matrix().into_inner();
                let lm = exp_map(&(psi - e)).to_rotation_matrix().into_inner();
                let w = lam.transpose() * (lp - lm) / (2.0 * h);
                let axial = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
                let err = (axial - t.column(c)).norm();
                assert!(err < 1e-8, "psi {psi:?} column {c}: error {err:e}");
                assert!((w + w.transpose()).norm() < 1e-8, "not skew");
            }
            let id = t * tangent_inv(&psi);
            assert!(
                (id - Matrix3::identity()).norm() < 1e-13 * (1.0 + psi.norm_squared()),
                "psi {psi:?}: T T^-1 - I = {:e}",
                (id - Matrix3::identity()).norm()
            );
        }
    }

    /// The generic operators of the element's closed-form force: `T^T a`, `T^-1 a` against the
    /// matrices of [`tangent`] and [`tangent_inv`] (1e-14 relative), and `(D T(psi)[d])^T m`
    /// against central differences `m . (T(psi + h d) - T(psi - h d)) v / (2 h)` for three
    /// directions `v` (step 1e-6, error ~1e-11; tolerance 1e-8 of `|m| |d| |v|`), at every sample,
    /// through the series branches near zero and the closed forms above them.
    #[test]
    fn generic_operators_match_the_matrices_and_differences() {
        let a = [0.3, -1.1, 0.7];
        let (d, m) = (Vector3::new(-0.4, 0.9, 0.25), Vector3::new(1.3, 0.2, -0.8));
        let arr = |v: &Vector3<f64>| [v.x, v.y, v.z];
        let h = 1e-6;
        for psi in samples() {
            let p = arr(&psi);
            let av = Vector3::from(a);
            let tt = Vector3::from(tangent_t_apply(&p, &a));
            let ti = Vector3::from(tangent_inv_apply(&p, &a));
            assert!(
                (tt - tangent(&psi).transpose() * av).norm() < 1e-14 * av.norm(),
                "{psi:?}"
            );
            assert!(
                (ti - tangent_inv(&psi) * av).norm()
                    < 1e-14 * av.norm() * (1.0 + psi.norm_squared()),
                "{psi:?}"
            );
            let z = Vector3::from(tangent_derivative_apply(&p, &arr(&d), &arr(&m)));
            for v in [
                Vector3::x(),
                Vector3::new(0.2, -0.6, 0.5),
                Vector3::new(-1.0, 0.3, 0.9),
            ] {
                let dt = (tangent(&(psi + h * d)) - tangent(&(psi - h * d))) / (2.0 * h);
                let fd = m.dot(&(dt * v));
                let err = (z.dot(&v) - fd).abs();
                assert!(
                    err < 1e-8 * m.norm() * d.norm() * v.norm(),
                    "psi {psi:?}: {err:e}"
                );
            }
        }
    }
}
