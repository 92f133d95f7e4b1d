//! The molecular level: the Lennard-Jones pair potential (paper eq. 2) and Hamaker's constant.
//!
//! ```text
//! phi(r)   = eps [ (r0/r)^12 - 2 (r0/r)^6 ]                      [J]      paper eq. (2)
//! phi'(r)  = (12 eps / r) [ (r0/r)^6 - (r0/r)^12 ]               [J/m]
//! phi''(r) = (12 eps / r^2) [ 13 (r0/r)^12 - 7 (r0/r)^6 ]         [J/m^2]
//! ```
//!
//! `phi` has its minimum `-eps` at `r = r0`; `phi' > 0` means attraction (the energy grows with `r`).
//!
//! **sigma form** (ase, LAMMPS): `phi = 4 eps [ (sigma/r)^12 - (sigma/r)^6 ]` with the same `eps` and
//! `sigma = 2^(-1/6) r0` (so `4 sigma^6 = 2 r0^6` and `4 sigma^12 = r0^12`).
//!
//! **Hamaker's constant** of two bodies of molecular densities `beta1`, `beta2` [1/m^3]: the attractive
//! part `-C6/r^6` with `C6 = 2 eps r0^6` gives `A_H = pi^2 C6 beta1 beta2 = 2 pi^2 eps beta1 beta2 r0^6`
//! (Hamaker 1937). Inverse: `eps = A_H / (2 pi^2 beta1 beta2 r0^6)`.
//!
//! **Point above a half-space.** Integrating `C r^-n` over a half-space of density `beta` for a point at
//! distance `z` gives `2 pi beta C / ((n-2)(n-3) z^(n-3))`, hence the energy of one molecule at distance
//! `z` from a flat half-space of density `beta`:
//!
//! ```text
//! Phi(z) = pi beta eps r0^3 [ (1/45)(r0/z)^9 - (1/3)(r0/z)^3 ]   [J]
//! ```

use std::f64::consts::PI;

use super::HamakerLaw;

/// `sigma = 2^(-1/6) r0` \[m\]: the zero crossing of the LJ potential, the length in the 4 eps form.
pub fn sigma_from_r0(r0: f64) -> f64 {
    r0 * 2f64.powf(-1.0 / 6.0)
}

/// `r0 = 2^(1/6) sigma` \[m\]: the equilibrium distance from the 4 eps form's `sigma`.
pub fn r0_from_sigma(sigma: f64) -> f64 {
    sigma * 2f64.powf(1.0 / 6.0)
}

/// Hamaker's constant `A_H = 2 pi^2 eps beta1 beta2 r0^6` \[J\] from the LJ well depth `eps` \[J\], the
/// equilibrium distance `r0` \[m\] and the molecular densities `beta1`, `beta2` [1/m^3].
pub fn hamaker_constant(epsilon: f64, r0: f64, density1: f64, density2: f64) -> f64 {
    2.0 * PI * PI * epsilon * density1 * density2 * r0.powi(6)
}

/// LJ well depth `eps = A_H / (2 pi^2 beta1 beta2 r0^6)` \[J\] that gives Hamaker's constant `A_H` \[J\].
pub fn epsilon_from_hamaker(hamaker: f64, r0: f64, density1: f64, density2: f64) -> f64 {
    hamaker / (2.0 * PI * PI * density1 * density2 * r0.powi(6))
}

/// The Lennard-Jones pair potential `phi(r) = eps [(r0/r)^12 - 2 (r0/r)^6]` (paper eq. 2).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LennardJones {
    /// Well depth `eps` \[J\] (`phi(r0) = -eps`).
    pub epsilon: f64,
    /// Equilibrium distance `r0` \[m\].
    pub r0: f64,
}

impl LennardJones {
    /// From the 4 eps form `4 eps [(sigma/r)^12 - (sigma/r)^6]`: same `eps`, `r0 = 2^(1/6) sigma`.
    pub fn from_sigma(epsilon: f64, sigma: f64) -> Self {
        Self {
            epsilon,
            r0: r0_from_sigma(sigma),
        }
    }

    /// The pair potential whose continuum limit between densities `beta1`, `beta2` [1/m^3] has
    /// Hamaker's constant `A_H = law.hamaker` and the same `r0`.
    pub fn from_hamaker(law: &HamakerLaw, density1: f64, density2: f64) -> Self {
        Self {
            epsilon: epsilon_from_hamaker(law.hamaker, law.r0, density1, density2),
            r0: law.r0,
        }
    }

    /// `sigma = 2^(-1/6) r0` \[m\] of the 4 eps form.
    pub fn sigma(&self) -> f64 {
        sigma_from_r0(self.r0)
    }

    /// Hamaker's constant `A_H = 2 pi^2 eps beta1 beta2 r0^6` \[J\] for densities `beta1`, `beta2` [1/m^3].
    pub fn hamaker_constant(&self, density1: f64, density2: f64) -> f64 {
        hamaker_constant(self.epsilon, self.r0, density1, density2)
    }

    /// The coarse-grained half-space law `(A_H, r0)` of this pair potential for densities `beta1`, `beta2`.
    pub fn hamaker_law(&self, density1: f64, density2: f64) -> HamakerLaw {
        HamakerLaw {
            hamaker: self.hamaker_constant(density1, density2),
            r0: self.r0,
        }
    }

    /// Pair energy `phi(r)` \[J\] (paper eq. 2).
    pub fn energy(&self, r: f64) -> f64 {
        let x6 = (self.r0 / r).powi(6);
        self.epsilon * (x6 * x6 - 2.0 * x6)
    }

    /// `phi'(r)` [J/m]; the force on the second molecule along the separation vector is `-phi'`.
    pub fn energy_derivative(&self, r: f64) -> f64 {
        let x6 = (self.r0 / r).powi(6);
        12.0 * self.epsilon / r * (x6 - x6 * x6)
    }

    /// `phi''(r)` [J/m^2].
    pub fn energy_second_derivative(&self, r: f64) -> f64 {
        let x6 = (self.r0 / r).powi(6);
        12.0 * self.epsilon / (r * r) * (13.0 * x6 * x6 - 7.0 * x6)
    }

    /// Energy `Phi(z)` \[J\] of one molecule at distance `z` \[m\] from a flat half-space of molecular
    /// density `beta` [1/m^3]: `pi beta eps r0^3 [(1/45)(r0/z)^9 - (1/3)(r0/z)^3]`.
    pub fn halfspace_point_energy(&self, z: f64, density: f64) -> f64 {
        let x3 = (self.r0 / z).powi(3);
        PI * density * self.epsilon * self.r0.powi(3) * (x3 * x3 * x3 / 45.0 - x3 / 3.0)
    }

    /// `dPhi/dz` [J/m] of [`Self::halfspace_point_energy`]; the normal force on the molecule
    /// (positive = repulsive) is `-dPhi/dz`.
    pub fn halfspace_point_energy_derivative(&self, z: f64, density: f64) -> f64 {
        let x = self.r0 / z;
        let x3 = x * x * x;
        let x4 = x3 * x;
        PI * density * self.epsilon * self.r0.powi(2) * (-x3 * x3 * x4 / 5.0 + x4)
    }
}
