//! Half-space laws of the coarse-grained Lennard-Jones interaction (paper eq. 1-4, 12).
//!
//! Two bodies interact through `Pi_c = int_B1 int_B2 beta1 beta2 phi(r) dv2 dv1` (paper eq. 1) with the LJ
//! potential `phi` of [`super::lj`]. Integrating over a flat half-space (density `beta_l`) gives, with
//! `c = A_H / (2 pi r0^3)` \[Pa\], `x = r0 / r` and `A_H = 2 pi^2 eps beta_k beta_l r0^6`:
//!
//! | quantity | formula | unit | paper |
//! |---|---|---|---|
//! | point energy of one molecule of body k | `Phi(r) = T(r) / beta_k` | J | - |
//! | surface traction (`f1 = f2 = 1`, `J = 1`) | `T(r) = c [x^9/45 - x^3/3]` | Pa | eq. (12) |
//! | traction with curvature factors | `T(r) = c / J_l [f1 x^9/45 - f2 x^3/3]` | Pa | eq. (4) |
//! | body force per volume | `B(r) = (c / (r0 J_l)) [x^10/5 - x^4] = -dT/dr` | N/m^3 | eq. (3) |
//! | energy per area between half-spaces | `W(r) = c r0 [x^8/360 - x^2/6]`, `T = -dW/dr` | J/m^2 | - |
//!
//! **Sign convention**: positive `T`, `B` are repulsive; they act on body k along the neighbour's outward
//! normal `n_p` (paper eq. 3, 4). `r` is the distance of the point of body k from the closest point
//! `x_p` on the neighbour's surface. `J_l` is the determinant of the neighbour's deformation gradient at
//! `x_p` (its current density is `beta_l / J_l`); `J_l = 1` for a rigid or undeformed neighbour.
//!
//! **Identities**: `T(r) = beta_k Phi_l(r)`: the traction is the interaction energy per volume of body k
//! at distance `r`; integrating `B` through a semi-infinite column gives `int_r^inf B = T(r)`; and
//! integrating `T` from the gap to infinity gives `W`.
//!
//! **Derived constants** (no literals: functions of `A_H` and `r0`):
//! zero-traction gap `g0 = 15^(-1/6) r0` (`T(g0) = 0`); gap of the maximum adhesive traction
//! `5^(-1/6) r0` (`B = 0` there) with value `T_min = -(2 sqrt 5 / 9) c`; work of adhesion
//! `Delta gamma = -W(g0) = A_H / (16 pi g0^2)`.

/// The coarse-grained Lennard-Jones law between two half-spaces, parameterised by Hamaker's constant
/// `A_H` \[J\] and the LJ equilibrium distance `r0` \[m\].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HamakerLaw {
    /// Hamaker's constant A_H \[J\].
    pub hamaker: f64,
    /// LJ equilibrium distance r0 \[m\].
    pub r0: f64,
}

impl HamakerLaw {
    /// The paper's parameters: A_H = 1e-19 J, r0 = 0.4 nm (paper Sec. 4).
    pub const PAPER: HamakerLaw = HamakerLaw {
        hamaker: 1e-19,
        r0: 0.4e-9,
    };

    /// Traction scale `A_H / (2 pi r0^3)` \[Pa\].
    pub fn traction_scale(&self) -> f64 {
        self.hamaker / (2.0 * std::f64::consts::PI * self.r0.powi(3))
    }

    /// Energy per area `W(r)` [J/m^2] between two half-spaces at gap `r`.
    pub fn energy_per_area(&self, r: f64) -> f64 {
        let x = self.r0 / r;
        let x2 = x * x;
        self.traction_scale() * self.r0 * (x2.powi(4) / 360.0 - x2 / 6.0)
    }

    /// Surface traction `T(r)` \[Pa\] (paper eq. 12), `T = -dW/dr`.
    pub fn traction(&self, r: f64) -> f64 {
        let x = self.r0 / r;
        let x3 = x * x * x;
        self.traction_scale() * (x3 * x3 * x3 / 45.0 - x3 / 3.0)
    }

    /// `(W(r), T(r), B(r))` together, the same values as [`Self::energy_per_area`],
    /// [`Self::traction`] and [`Self::body_force`] (same expressions, `r0 / r` and the scale
    /// computed once).
    #[inline]
    pub fn energy_traction_body_force(&self, r: f64) -> (f64, f64, f64) {
        let c = self.traction_scale();
        let x = self.r0 / r;
        let x2 = x * x;
        let x3 = x * x * x;
        let x4 = x2 * x2;
        (
            c * self.r0 * (x2.powi(4) / 360.0 - x2 / 6.0),
            c * (x3 * x3 * x3 / 45.0 - x3 / 3.0),
            c / self.r0 * (x4 * x4 * x2 / 5.0 - x4),
        )
    }

    /// `dT/dr` [Pa/m] `= -B(r)`.
    pub fn traction_derivative(&self, r: f64) -> f64 {
        -self.body_force(r)
    }

    /// Body force per volume `B(r)` [N/m^3] (paper eq. 3 with J = 1), positive = repulsive.
    pub fn body_force(&self, r: f64) -> f64 {
        let x = self.r0 / r;
        let x2 = x * x;
        let x4 = x2 * x2;
        self.traction_scale() / self.r0 * (x4 * x4 * x2 / 5.0 - x4)
    }

    /// `dB/dr` [N/m^4].
    pub fn body_force_derivative(&self, r: f64) -> f64 {
        let x = self.r0 / r;
        let x2 = x * x;
        let x5 = x2 * x2 * x;
        self.traction_scale() / (self.r0 * self.r0) * (-2.0 * x5 * x5 * x + 4.0 * x5)
    }

    /// Body-force scale `A_H / (2 pi r0^4)` [N/m^3].
    pub fn body_force_scale(&self) -> f64 {
        self.traction_scale() / self.r0
    }

    /// `dW/dr` \[Pa\] `= -T(r)`.
    pub fn energy_per_area_derivative(&self, r: f64) -> f64 {
        -self.traction(r)
    }

    /// `d^2T/dr^2` [Pa/m^2] `= -dB/dr`.
    pub fn traction_second_derivative(&self, r: f64) -> f64 {
        -self.body_force_derivative(r)
    }

    /// Body force per volume `B(r) / J_l` [N/m^3] (paper eq. 3) with the neighbour's area-volume change
    /// `J_l` [-] at the closest point.
    pub fn body_force_with_jacobian(&self, r: f64, jacobian: f64) -> f64 {
        self.body_force(r) / jacobian
    }

    /// Surface traction of paper eq. (4), `T = c / J_l [f1 (r0/r)^9/45 - f2 (r0/r)^3/3]` \[Pa\], with the
    /// curvature factors `f1` (repulsive term), `f2` (attractive term) and the Jacobian `J_l`.
    pub fn traction_with_factors(&self, r: f64, f1: f64, f2: f64, jacobian: f64) -> f64 {
        let x3 = (self.r0 / r).powi(3);
        self.traction_scale() / jacobian * (f1 * x3 * x3 * x3 / 45.0 - f2 * x3 / 3.0)
    }

    /// Energy `Phi(r) = T(r) / beta_k` \[J\] of one molecule of a body of density `beta_k` [1/m^3] (the
    /// `probe_density` that entered `A_H`) at distance `r` \[m\] from the flat neighbour.
    pub fn point_energy(&self, r: f64, probe_density: f64) -> f64 {
        self.traction(r) / probe_density
    }

    /// `dPhi/dr = -B(r) / beta_k` [J/m]; the normal force on the molecule is `B(r) / beta_k` \[N\].
    pub fn point_energy_derivative(&self, r: f64, probe_density: f64) -> f64 {
        -self.body_force(r) / probe_density
    }

    /// Zero-traction gap `g0 = 15^(-1/6) r0` \[m\]: `T(g0) = 0`, the equilibrium of two flat half-spaces.
    pub fn zero_traction_gap(&self) -> f64 {
        self.r0 * 15f64.powf(-1.0 / 6.0)
    }

    /// Gap `5^(-1/6) r0` \[m\] of the maximum adhesive traction (where `B = -dT/dr = 0`).
    pub fn max_adhesive_traction_gap(&self) -> f64 {
        self.r0 * 5f64.powf(-1.0 / 6.0)
    }

    /// The maximum adhesive traction `T(5^(-1/6) r0) = -(2 sqrt 5 / 9) A_H / (2 pi r0^3)` \[Pa\] (negative:
    /// adhesive).
    pub fn max_adhesive_traction(&self) -> f64 {
        -2.0 * 5f64.sqrt() / 9.0 * self.traction_scale()
    }

    /// Work of adhesion `Delta gamma = -W(g0) = A_H / (16 pi g0^2)` [J/m^2].
    pub fn work_of_adhesion(&self) -> f64 {
        let g0 = self.zero_traction_gap();
        self.hamaker / (16.0 * std::f64::consts::PI * g0 * g0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fused_evaluation_is_the_three_laws_to_the_bit() {
        let law = HamakerLaw::PAPER;
        for k in 0..200 {
            let r = law.r0 * (0.5 + 0.1 * k as f64);
            let (w, t, b) = law.energy_traction_body_force(r);
            assert_eq!(
                w.to_bits(),
                law.energy_per_area(r).to_bits(),
                "W at r = {r:e}"
            );
            assert_eq!(t.to_bits(), law.traction(r).to_bits(), "T at r = {r:e}");
            assert_eq!(b.to_bits(), law.body_force(r).to_bits(), "B at r = {r:e}");
        }
    }
}
