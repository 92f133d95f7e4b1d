//! Lagrange shape functions on the parent interval `xi in [-1, 1]` and Gauss-Legendre rules.
//!
//! Element orders 1 to 3 with equally spaced nodes, ordered end, end, interior nodes left to right:
//! order 1: `xi = -1, 1`; order 2: `-1, 1, 0`; order 3: `-1, 1, -1/3, 1/3`.

/// Largest supported element order.
pub const MAX_ORDER: usize = 3;

/// Parent coordinates of the nodes of an element of `order` (end, end, interior left to right).
pub fn node_coordinates(order: usize) -> &'static [f64] {
    match order {
        1 => &[-1.0, 1.0],
        2 => &[-1.0, 1.0, 0.0],
        3 => &[-1.0, 1.0, -1.0 / 3.0, 1.0 / 3.0],
        _ => panic!("element order {order} not supported (1..={MAX_ORDER})"),
    }
}

/// Values `n[i]` and parent derivatives `dn[i]` of the `order + 1` Lagrange functions at `xi`,
/// in closed form (the products of [`node_coordinates`]'s factors, expanded; the unit test
/// `closed_forms_are_the_lagrange_products` checks them against the product formula).
#[inline]
pub fn lagrange(order: usize, xi: f64, n: &mut [f64], dn: &mut [f64]) {
    match order {
        1 => {
            n[0] = 0.5 * (1.0 - xi);
            n[1] = 0.5 * (1.0 + xi);
            dn[0] = -0.5;
            dn[1] = 0.5;
        }
        2 => {
            n[0] = 0.5 * xi * (xi - 1.0);
            n[1] = 0.5 * xi * (xi + 1.0);
            n[2] = 1.0 - xi * xi;
            dn[0] = xi - 0.5;
            dn[1] = xi + 0.5;
            dn[2] = -2.0 * xi;
        }
        3 => {
            let (a, b) = (9.0 / 16.0, 27.0 / 16.0);
            let x2 = xi * xi;
            let (p, q) = (x2 - 1.0 / 9.0, x2 - 1.0);
            n[0] = -a * p * (xi - 1.0);
            n[1] = a * p * (xi + 1.0);
            n[2] = b * q * (xi - 1.0 / 3.0);
            n[3] = -b * q * (xi + 1.0 / 3.0);
            dn[0] = -a * (3.0 * x2 - 2.0 * xi - 1.0 / 9.0);
            dn[1] = a * (3.0 * x2 + 2.0 * xi - 1.0 / 9.0);
            dn[2] = b * (3.0 * x2 - 2.0 / 3.0 * xi - 1.0);
            dn[3] = -b * (3.0 * x2 + 2.0 / 3.0 * xi - 1.0);
        }
        _ => panic!("element order {order} not supported (1..={MAX_ORDER})"),
    }
}

/// Shape values, parent derivatives `dN/dxi`, reference tangent `dX/dxi` and its length `j` of
/// a rod element at `xi`.
pub struct ReferenceShape<const D: usize> {
    /// `N_a(xi)` (the first `order + 1` entries).
    pub n: [f64; MAX_ORDER + 1],
    /// `dN_a/dxi` (the first `order + 1` entries).
    pub dn: [f64; MAX_ORDER + 1],
    /// `dN_a/dS = (dN_a/dxi) / j` (the first `order + 1` entries).
    pub dn_ds: [f64; MAX_ORDER + 1],
    /// `dX/dxi = sum_a dN_a/dxi X_a`.
    pub dx: nalgebra::SVector<f64, D>,
    /// `j = |dX/dxi|`, positive and finite.
    pub j: f64,
}

/// The [`ReferenceShape`] at `xi` of the element of `order` with reference nodes `x_ref`; an
/// error naming `field` if the reference curve is degenerate there (`j` zero or not finite).
pub fn reference_shape<const D: usize>(
    order: usize,
    xi: f64,
    x_ref: &[nalgebra::SVector<f64, D>],
    field: &str,
) -> crate::Result<ReferenceShape<D>> {
    let mut n = [0.0; MAX_ORDER + 1];
    let mut dn = [0.0; MAX_ORDER + 1];
    lagrange(order, xi, &mut n, &mut dn);
    let mut dx = nalgebra::SVector::<f64, D>::zeros();
    for (d, x) in dn.iter().zip(x_ref) {
        dx += *d * x;
    }
    let j = dx.norm();
    if !(j > 0.0 && j.is_finite()) {
        return Err(crate::Error::invalid(
            field,
            format!("{x_ref:?}"),
            format!("reference curve is degenerate (dS/dxi = {j:e}) at xi = {xi}"),
        ));
    }
    let mut dn_ds = dn;
    for d in dn_ds.iter_mut().take(order + 1) {
        *d /= j;
    }
    Ok(ReferenceShape {
        n,
        dn,
        dn_ds,
        dx,
        j,
    })
}

/// The quadrature points of a rod element of `order` on its two Gauss-Legendre rules: `order`
/// points for the stiffness and `order + 3` for the mass, each made by `point(xi, weight)`.
pub fn stiffness_and_mass_points<P, E>(
    order: usize,
    mut point: impl FnMut(f64, f64) -> Result<P, E>,
) -> Result<(Vec<P>, Vec<P>), E> {
    let mut rule = |count: usize| {
        let (xs, ws) = gauss_legendre(count);
        xs.iter()
            .zip(&ws)
            .map(|(&x, &w)| point(x, w))
            .collect::<Result<Vec<P>, E>>()
    };
    let stiffness = rule(order)?;
    let mass = rule(order + 3)?;
    Ok((stiffness, mass))
}

/// Gauss-Legendre points and weights on `[-1, 1]` with `count` points (exact for degree
/// `2 count - 1`), computed by Newton iteration on the Legendre polynomial.
pub fn gauss_legendre(count: usize) -> (Vec<f64>, Vec<f64>) {
    assert!(count >= 1, "a Gauss rule needs at least one point");
    let mut x = vec![0.0; count];
    let mut w = vec![0.0; count];
    let nf = count as f64;
    for i in 0..count.div_ceil(2) {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=count {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * z * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            let p = if count == 1 { z } else { p1 };
            let pm1 = if count == 1 { 1.0 } else { p0 };
            dp = nf * (z * p - pm1) / (z * z - 1.0);
            let dz = p / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        if count == 1 {
            z = 0.0;
            dp = 1.0;
        }
        x[i] = -z;
        x[count - 1 - i] = z;
        let wi = 2.0 / ((1.0 - z * z) * dp * dp);
        w[i] = wi;
        w[count - 1 - i] = wi;
    }
    if count == 1 {
        w[0] = 2.0;
    }
    (x, w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_rules_integrate_polynomials_exactly() {
        for count in 1..=12 {
            let (x, w) = gauss_legendre(count);
            for deg in 0..(2 * count) {
                let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(deg as i32)).sum();
                let exact = if deg % 2 == 1 {
                    0.0
                } else {
                    2.0 / (deg as f64 + 1.0)
                };
                assert!(
                    (q - exact).abs() < 1e-13,
                    "n={count} deg={deg}: {q} vs {exact}"
                );
            }
        }
    }

    /// The Lagrange functions by their defining product over the other nodes, and the derivative by
    /// the product rule: the reference for the closed forms of [`lagrange`].
    fn lagrange_product(order: usize, xi: f64, n: &mut [f64], dn: &mut [f64]) {
        let nodes = node_coordinates(order);
        let m = nodes.len();
        debug_assert!(n.len() >= m && dn.len() >= m);
        for i in 0..m {
            let mut val = 1.0;
            let mut der = 0.0;
            for j in 0..m {
                if j == i {
                    continue;
                }
                let denom = nodes[i] - nodes[j];
                // derivative of the product by the product rule
                let mut term = 1.0 / denom;
                for k in 0..m {
                    if k != i && k != j {
                        term *= (xi - nodes[k]) / (nodes[i] - nodes[k]);
                    }
                }
                der += term;
                val *= (xi - nodes[j]) / denom;
            }
            n[i] = val;
            dn[i] = der;
        }
    }

    #[test]
    fn closed_forms_are_the_lagrange_products() {
        for order in 1..=MAX_ORDER {
            for k in 0..=40 {
                let xi = -1.2 + 2.4 * k as f64 / 40.0;
                let (mut n, mut dn, mut n0, mut dn0) = ([0.0; 4], [0.0; 4], [0.0; 4], [0.0; 4]);
                lagrange(order, xi, &mut n, &mut dn);
                lagrange_product(order, xi, &mut n0, &mut dn0);
                for j in 0..=order {
                    assert!((n[j] - n0[j]).abs() < 1e-14, "order {order} N{j}({xi})");
                    assert!((dn[j] - dn0[j]).abs() < 1e-13, "order {order} dN{j}({xi})");
                }
            }
        }
    }

    #[test]
    fn lagrange_partition_of_unity_and_derivatives() {
        for order in 1..=MAX_ORDER {
            let nodes = node_coordinates(order);
            let mut n = [0.0; 4];
            let mut dn = [0.0; 4];
            for (i, &xi) in nodes.iter().enumerate() {
                lagrange(order, xi, &mut n, &mut dn);
                for j in 0..=order {
                    assert!((n[j] - if i == j { 1.0 } else { 0.0 }).abs() < 1e-14);
                }
            }
            for &xi in &[-0.7, 0.1, 0.93] {
                lagrange(order, xi, &mut n, &mut dn);
                let s: f64 = n[..=order].iter().sum();
                let ds: f64 = dn[..=order].iter().sum();
                assert!((s - 1.0).abs() < 1e-14 && ds.abs() < 1e-13);
                let h = 1e-6;
                let (mut np, mut nm) = ([0.0; 4], [0.0; 4]);
                let mut tmp = [0.0; 4];
                lagrange(order, xi + h, &mut np, &mut tmp);
                lagrange(order, xi - h, &mut nm, &mut tmp);
                for j in 0..=order {
                    let fd = (np[j] - nm[j]) / (2.0 * h);
                    assert!(
                        (fd - dn[j]).abs() < 1e-8,
                        "order {order} j {j}: {fd} vs {}",
                        dn[j]
                    );
                }
            }
        }
    }
}
