//! Half-space laws of the coarse-grained Lennard-Jones interaction (paper eq. 3, 4, 12).
//!
//! With `c = A_H / (2 pi r0^3)` and `x = r0 / r`:
//!
//! - surface traction (paper eq. 12, f1 = f2 = 1): `T(r) = c [x^9/45 - x^3/3]`,
//! - body force per volume (paper eq. 3, J = 1):   `B(r) = (c/r0) [x^10/5 - x^4] = -dT/dr`,
//! - energy per area between half-spaces:          `W(r) = c r0 [x^8/360 - x^2/6]`, `T = -dW/dr`.

/// The coarse-grained Lennard-Jones law between two half-spaces, parameterised by Hamaker's constant
/// `A_H` [J] and the LJ equilibrium distance `r0` [m].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HamakerLaw {
    /// Hamaker's constant A_H [J].
    pub hamaker: f64,
    /// LJ equilibrium distance r0 [m].
    pub r0: f64,
}

impl HamakerLaw {
    /// The paper's parameters: A_H = 1e-19 J, r0 = 0.4 nm (paper Sec. 4).
    pub const PAPER: HamakerLaw = HamakerLaw {
        hamaker: 1e-19,
        r0: 0.4e-9,
    };

    /// Traction scale `A_H / (2 pi r0^3)` [Pa].
    pub fn traction_scale(&self) -> f64 {
        self.hamaker / (2.0 * std::f64::consts::PI * self.r0.powi(3))
    }

    /// Energy per area `W(r)` [J/m^2] between two half-spaces at gap `r`.
    pub fn energy_per_area(&self, r: f64) -> f64 {
        let x = self.r0 / r;
        let x2 = x * x;
        self.traction_scale() * self.r0 * (x2.powi(4) / 360.0 - x2 / 6.0)
    }

    /// Surface traction `T(r)` [Pa] (paper eq. 12), `T = -dW/dr`.
    pub fn traction(&self, r: f64) -> f64 {
        let x = self.r0 / r;
        let x3 = x * x * x;
        self.traction_scale() * (x3 * x3 * x3 / 45.0 - x3 / 3.0)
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
}
