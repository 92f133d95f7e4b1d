//! Compressible neo-Hookean material.
//!
//! Strain energy per reference volume (Ogden's compressible extension, e.g. Bonet and Wood,
//! *Nonlinear continuum mechanics for FE analysis*, 2nd ed., eq. 6.27):
//!
//! ```text
//! W(F) = mu/2 (I1 - 3 - 2 ln J) + lambda/2 (ln J)^2,     I1 = F : F,  J = det F
//! P    = dW/dF = mu (F - F^-T) + lambda ln J F^-T                         (first Piola-Kirchhoff)
//! A_iJkL = dP_iJ/dF_kL = mu d_ik d_JL + (mu - lambda ln J) Finv_Li Finv_Jk + lambda Finv_Ji Finv_Lk
//! ```
//!
//! Linearised at `F = I` this is isotropic linear elasticity with Lame constants `mu`, `lambda`, so
//! with `mu = E / (2 (1 + nu))`, `lambda = E nu / ((1 + nu)(1 - 2 nu))` it reduces to the paper's
//! linear elastic material (E, nu; paper Sec. 4) in the small-strain limit. Plane strain and
//! axisymmetry use the full 3x3 `F` with `F_33 = 1` or `F_33 = x / X` (hoop stretch).

use nalgebra::Matrix3;

/// Compressible neo-Hookean law with Lame constants `mu`, `lambda` \[Pa\].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NeoHookean {
    /// Shear modulus mu \[Pa\].
    pub mu: f64,
    /// First Lame constant lambda \[Pa\].
    pub lambda: f64,
}

/// Stress and tangent at one deformation gradient.
#[derive(Debug, Clone, Copy)]
pub struct StressState {
    /// Strain energy per reference volume W [J/m^3].
    pub energy: f64,
    /// First Piola-Kirchhoff stress P \[Pa\].
    pub stress: Matrix3<f64>,
    /// `A[3 i + J][3 k + L] = dP_iJ / dF_kL` \[Pa\].
    pub tangent: [[f64; 9]; 9],
}

impl NeoHookean {
    /// From Young's modulus `E` \[Pa\] and Poisson's ratio `nu` (small-strain equivalence).
    pub fn from_young_poisson(young: f64, poisson: f64) -> Self {
        NeoHookean {
            mu: young / (2.0 * (1.0 + poisson)),
            lambda: young * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson)),
        }
    }

    /// Young's modulus E \[Pa\] of the small-strain limit.
    pub fn young(&self) -> f64 {
        self.mu * (3.0 * self.lambda + 2.0 * self.mu) / (self.lambda + self.mu)
    }

    /// Poisson's ratio nu of the small-strain limit.
    pub fn poisson(&self) -> f64 {
        self.lambda / (2.0 * (self.lambda + self.mu))
    }

    /// Plane-strain (contact) modulus `E* = E / (1 - nu^2)` \[Pa\] of the small-strain limit.
    pub fn contact_modulus(&self) -> f64 {
        let nu = self.poisson();
        self.young() / (1.0 - nu * nu)
    }

    /// Energy, stress and tangent at `F`; `None` if `det F <= 0` (inverted material).
    pub fn evaluate(&self, f: &Matrix3<f64>) -> Option<StressState> {
        let j = f.determinant();
        if j.is_nan() || j <= 0.0 || j.is_infinite() {
            return None;
        }
        let finv = f.try_inverse()?;
        let lnj = j.ln();
        let (mu, la) = (self.mu, self.lambda);
        let i1 = f.norm_squared();
        let energy = 0.5 * mu * (i1 - 3.0 - 2.0 * lnj) + 0.5 * la * lnj * lnj;
        let fit = finv.transpose();
        let stress = mu * (f - fit) + la * lnj * fit;
        let mut tangent = [[0.0; 9]; 9];
        let c1 = mu - la * lnj;
        for i in 0..3 {
            for jj in 0..3 {
                for k in 0..3 {
                    for l in 0..3 {
                        let mut v =
                            c1 * finv[(l, i)] * finv[(jj, k)] + la * finv[(jj, i)] * finv[(l, k)];
                        if i == k && jj == l {
                            v += mu;
                        }
                        tangent[3 * i + jj][3 * k + l] = v;
                    }
                }
            }
        }
        Some(StressState {
            energy,
            stress,
            tangent,
        })
    }
}
