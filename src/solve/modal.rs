//! Linear modal analysis `K phi = omega^2 M phi` about an equilibrium state.
//!
//! `K` is the total static tangent at the given state (so modes about a deformed, adhering state
//! include the adhesion stiffness), `M` the consistent mass; constrained dofs are removed. If `K`
//! is positive definite the problem is reduced with its Cholesky factor `K = L L^T` to
//! `L^-1 M L^-T z = (1/omega^2) z`, so the lowest modes are the largest, accurately computed
//! eigenvalues; otherwise with `M = L L^T` to `L^-1 K L^-T y = omega^2 y`. Both are solved densely
//! with faer's self-adjoint eigensolver. This
//! is O(n^3) and meant for the few hundred to few thousand free dofs of a spatula or seta model; a
//! larger model would call for a shift-invert Lanczos iteration on the sparse factorisation.
//! A non-symmetric tangent (the paper's moment-free adhesion load) is symmetrised as (K + K^T)/2.

use crate::model::{Model, State};
use crate::{Error, Result};
use faer::{Mat, Side};

/// The lowest modes of a model.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Modes {
    /// Angular frequencies omega_n [rad/s], ascending.
    pub omega: Vec<f64>,
    /// Mass-normalised mode shapes, global dof vectors (zero on constrained dofs).
    pub shapes: Vec<Vec<f64>>,
}

/// The lowest `count` modes about the state `u` (static tangent there).
pub fn modal_analysis(model: &Model, u: &[f64], count: usize) -> Result<Modes> {
    let n = model.n_dofs();
    let m_vals = model.mass_values().ok_or_else(|| {
        Error::Modal("no effect carries mass: a modal analysis needs inertia".into())
    })?;
    let z = vec![0.0; n];
    let s = State {
        u,
        v: &z,
        a: &z,
        time: 0.0,
        load_factor: 1.0,
        c_v: 0.0,
        c_a: 0.0,
    };
    let mut r = vec![0.0; n];
    let mut k_vals = vec![0.0; model.pattern().nnz()];
    model.assemble(&s, &mut r, Some(&mut k_vals))?;
    let free: Vec<usize> = (0..n).filter(|&i| !model.constrained_mask()[i]).collect();
    let nf = free.len();
    let mut index = vec![usize::MAX; n];
    for (a, &i) in free.iter().enumerate() {
        index[i] = a;
    }
    let mut kd = Mat::<f64>::zeros(nf, nf);
    let mut md = Mat::<f64>::zeros(nf, nf);
    let p = model.pattern();
    let (cp, ri) = (p.col_ptr(), p.row_idx());
    for j in 0..n {
        let b = index[j];
        if b == usize::MAX {
            continue;
        }
        for kk in cp[j]..cp[j + 1] {
            let a = index[ri[kk]];
            if a == usize::MAX {
                continue;
            }
            kd[(a, b)] += 0.5 * k_vals[kk];
            kd[(b, a)] += 0.5 * k_vals[kk];
            md[(a, b)] += m_vals[kk];
        }
    }
    // Preferred route when the tangent is positive definite (a stable equilibrium, supports
    // applied): reduce with K = L_K L_K^T and solve L_K^-1 M L_K^-T z = mu z, mu = 1/omega^2. The
    // wanted lowest modes are then the *largest* mu, which a dense symmetric eigensolver gets to
    // relative accuracy ~eps. Reducing with M instead (below) makes them the smallest eigenvalues of
    // a matrix whose largest one is the stiffest (shear / rotary-inertia) mode, so their relative
    // error is ~eps (omega_max/omega_1)^2, 1e-4 and worse for a slender rod (L/h = 1000).
    if let Ok(k_llt) = kd.llt(Side::Lower) {
        let lk = k_llt.L().to_owned();
        let b = reduce(&lk, &md);
        let eig = b
            .self_adjoint_eigen(Side::Lower)
            .map_err(|e| Error::Modal(format!("eigensolver failed: {e:?}")))?;
        let (s_vals, uvec) = (eig.S(), eig.U());
        let count = count.min(nf);
        let mut modes = Modes {
            omega: Vec::with_capacity(count),
            shapes: Vec::with_capacity(count),
        };
        for m in 0..count {
            let j = nf - 1 - m;
            let mu = s_vals[j];
            if mu.is_nan() || mu <= 0.0 {
                return Err(Error::Modal(format!(
                    "non-positive eigenvalue {mu:.3e} of K^-1 M in mode {m}: the mass matrix is not \
                     positive definite"
                )));
            }
            modes.omega.push(1.0 / mu.sqrt());
            // phi = L_K^-T z / sqrt(mu) has phi^T M phi = 1
            let mut col = Mat::<f64>::zeros(nf, 1);
            for a in 0..nf {
                col[(a, 0)] = uvec[(a, j)];
            }
            faer::linalg::triangular_solve::solve_upper_triangular_in_place(
                lk.transpose(),
                col.as_mut(),
                faer::Par::Seq,
            );
            let mut shape = vec![0.0; n];
            for (a, &i) in free.iter().enumerate() {
                shape[i] = col[(a, 0)] / mu.sqrt();
            }
            modes.shapes.push(shape);
        }
        return Ok(modes);
    }
    // Fallback (indefinite or singular tangent): reduce with the mass.
    let llt = md
        .llt(Side::Lower)
        .map_err(|e| Error::Modal(format!("mass matrix is not positive definite: {e:?}")))?;
    let l = llt.L().to_owned();
    // A = L^-1 K L^-T
    let mut x = kd.clone();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(
        l.as_ref(),
        x.as_mut(),
        faer::Par::Seq,
    );
    let mut y = x.transpose().to_owned();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(
        l.as_ref(),
        y.as_mut(),
        faer::Par::Seq,
    );
    let a = (&y + y.transpose()) * 0.5;
    let eig = a
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| Error::Modal(format!("eigensolver failed: {e:?}")))?;
    let s_vals = eig.S();
    let uvec = eig.U();
    let count = count.min(nf);
    let mut modes = Modes {
        omega: Vec::with_capacity(count),
        shapes: Vec::with_capacity(count),
    };
    for m in 0..count {
        let lam = s_vals[m];
        if lam < -1e-8 * s_vals[nf - 1].abs() {
            return Err(Error::Modal(format!(
                "negative eigenvalue {lam:.3e} in mode {m}: the state is not a stable equilibrium"
            )));
        }
        modes.omega.push(lam.max(0.0).sqrt());
        // phi = L^-T y
        let mut col = Mat::<f64>::zeros(nf, 1);
        for a in 0..nf {
            col[(a, 0)] = uvec[(a, m)];
        }
        faer::linalg::triangular_solve::solve_upper_triangular_in_place(
            l.transpose(),
            col.as_mut(),
            faer::Par::Seq,
        );
        let mut shape = vec![0.0; n];
        for (a, &i) in free.iter().enumerate() {
            shape[i] = col[(a, 0)];
        }
        modes.shapes.push(shape);
    }
    Ok(modes)
}

/// `L^-1 A L^-T` for a lower-triangular `L` and symmetric `A`, symmetrised.
fn reduce(l: &Mat<f64>, a: &Mat<f64>) -> Mat<f64> {
    let mut x = a.clone();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(
        l.as_ref(),
        x.as_mut(),
        faer::Par::Seq,
    );
    let mut y = x.transpose().to_owned();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(
        l.as_ref(),
        y.as_mut(),
        faer::Par::Seq,
    );
    (&y + y.transpose()) * 0.5
}
