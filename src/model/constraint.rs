//! Prescribed dofs: supports and imposed motions.
//!
//! A constrained dof follows `u(t)` (dynamics) or `lambda * value` (statics, with the load factor
//! `lambda`). The paper's pull-off protocol (Sec. 5) is [`Motion::VelocityRamp`]: the velocity grows
//! linearly from 0 to `v` during `T_ramp` and stays `v` after, so
//! `u(t) = v t^2 / (2 T_ramp)` for `t < T_ramp` and `u(t) = v (t - T_ramp / 2)` after. The paper says
//! only that the velocity is "gradually increased from 0 to v"; the linear ramp is our choice
//! (continuous velocity, piecewise-constant acceleration).

use crate::{Error, Result};

/// How a constrained dof moves.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Motion {
    /// Held at zero.
    Fixed,
    /// Statics: `u = lambda * value`; dynamics: `u = value` (applied at once).
    Value {
        /// The prescribed value [m or rad].
        value: f64,
    },
    /// The paper's pull-off protocol: velocity ramped linearly from 0 to `velocity` over `ramp_time`.
    VelocityRamp {
        /// Final velocity v [m/s] (paper Sec. 5: 0.01 ... 1 m/s).
        velocity: f64,
        /// Ramp duration T_ramp [s] (paper Sec. 5: 10 nm / v for the spatula, 10 um / v for the seta).
        ramp_time: f64,
    },
}

impl Motion {
    /// The paper's pull-off protocol (Sec. 5): velocity `v` reached after the ramp distance
    /// `ramp_distance`, i.e. `T_ramp = ramp_distance / v`.
    pub fn pull_off_ramp(velocity: f64, ramp_distance: f64) -> Motion {
        Motion::VelocityRamp {
            velocity,
            ramp_time: ramp_distance / velocity,
        }
    }

    /// Prescribed value, velocity and acceleration at time `t` (dynamics).
    pub fn at_time(&self, t: f64) -> (f64, f64, f64) {
        match *self {
            Motion::Fixed => (0.0, 0.0, 0.0),
            Motion::Value { value } => (value, 0.0, 0.0),
            Motion::VelocityRamp {
                velocity: v,
                ramp_time: tr,
            } => {
                if t <= 0.0 {
                    (0.0, 0.0, 0.0)
                } else if t < tr {
                    (v * t * t / (2.0 * tr), v * t / tr, v / tr)
                } else {
                    (v * (t - 0.5 * tr), v, 0.0)
                }
            }
        }
    }

    /// Prescribed value at load factor `lambda` (statics).
    pub fn at_load_factor(&self, lambda: f64) -> f64 {
        match *self {
            Motion::Fixed => 0.0,
            Motion::Value { value } => lambda * value,
            Motion::VelocityRamp { .. } => 0.0,
        }
    }

    /// The time at which the prescribed displacement reaches `u` (for `VelocityRamp`), if it does.
    pub fn time_of_displacement(&self, u: f64) -> Option<f64> {
        match *self {
            Motion::VelocityRamp {
                velocity: v,
                ramp_time: tr,
            } if v != 0.0 && u / v >= 0.0 => {
                let u_ramp = 0.5 * v * tr;
                if u.abs() <= u_ramp.abs() {
                    Some((2.0 * tr * u / v).sqrt())
                } else {
                    Some(u / v + 0.5 * tr)
                }
            }
            _ => None,
        }
    }

    /// Check the motion's parameters.
    pub fn validate(&self, field: &str) -> Result<()> {
        match *self {
            Motion::Fixed => Ok(()),
            Motion::Value { value } => {
                if value.is_finite() {
                    Ok(())
                } else {
                    Err(Error::invalid(
                        format!("{field}.value"),
                        value,
                        "must be finite",
                    ))
                }
            }
            Motion::VelocityRamp {
                velocity,
                ramp_time,
            } => {
                if !velocity.is_finite() {
                    return Err(Error::invalid(
                        format!("{field}.velocity"),
                        velocity,
                        "must be finite [m/s]",
                    ));
                }
                crate::error::require_non_negative(&format!("{field}.ramp_time"), ramp_time, "s")
            }
        }
    }
}

/// A constrained global dof and its motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constraint {
    /// Global dof index (`3 * node + component`, component 0 = x, 1 = y, 2 = rotation).
    pub dof: usize,
    /// How it moves.
    pub motion: Motion,
}
