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
        /// Ramp duration T_ramp \[s\] (paper Sec. 5: 10 nm / v for the spatula, 10 um / v for the seta).
        ramp_time: f64,
    },
    /// A piecewise-linear velocity through the knots `(t_k, v_k)`, `k < len`, from `u(0) = 0`:
    /// the velocity is `v_0` before the first knot (which is at `t_0 = 0`, [`Motion::velocity_path`]),
    /// linear between knots and `v_{len-1}` after the last. Protocols of several legs (a preload,
    /// a drag along the substrate, a pull away) with a continuous velocity are built from it.
    VelocityPath {
        /// The knots `[t_k, v_k]` [s, m/s]; only the first `len` count (the rest are zero).
        knots: [[f64; 2]; MAX_PATH_KNOTS],
        /// Number of knots in use.
        len: usize,
    },
}

/// Largest number of knots of a [`Motion::VelocityPath`].
pub const MAX_PATH_KNOTS: usize = 12;

impl Motion {
    /// The paper's pull-off protocol (Sec. 5): velocity `v` reached after the ramp distance
    /// `ramp_distance`, i.e. `T_ramp = ramp_distance / v`.
    pub fn pull_off_ramp(velocity: f64, ramp_distance: f64) -> Motion {
        Motion::VelocityRamp {
            velocity,
            ramp_time: ramp_distance / velocity,
        }
    }

    /// A [`Motion::VelocityPath`] through `knots` `(t_k, v_k)` (see there); checked as
    /// [`Motion::validate`] does, so errors name `velocity_path.knots[k]`.
    pub fn velocity_path(knots: &[(f64, f64)]) -> Result<Motion> {
        if knots.is_empty() || knots.len() > MAX_PATH_KNOTS {
            return Err(Error::invalid(
                "velocity_path.knots",
                knots.len(),
                format!("needs 1 to {MAX_PATH_KNOTS} knots"),
            ));
        }
        let mut k = [[0.0; 2]; MAX_PATH_KNOTS];
        for (i, &(t, v)) in knots.iter().enumerate() {
            k[i] = [t, v];
        }
        let m = Motion::VelocityPath {
            knots: k,
            len: knots.len(),
        };
        m.validate("velocity_path")?;
        Ok(m)
    }

    /// The times after 0 at which the prescribed acceleration jumps (a velocity ramp's end, a
    /// velocity path's knots), where a time step should end.
    pub fn kinks(&self) -> Vec<f64> {
        match *self {
            Motion::VelocityRamp { ramp_time, .. } if ramp_time > 0.0 => vec![ramp_time],
            Motion::VelocityPath { ref knots, len } => knots[..len]
                .iter()
                .map(|k| k[0])
                .filter(|&t| t > 0.0)
                .collect(),
            _ => vec![],
        }
    }

    /// Prescribed value, velocity and acceleration at time `t` (dynamics).
    pub fn at_time(&self, t: f64) -> (f64, f64, f64) {
        match *self {
            Motion::VelocityPath { ref knots, len } => {
                // at and before t = 0 the left limit (at rest in the acceleration, as the ramp)
                if t <= 0.0 {
                    return (0.0, knots[0][1], 0.0);
                }
                // integrate the piecewise-linear velocity exactly (trapezoids of whole legs)
                let mut u = 0.0;
                for k in 0..len {
                    let [t0, v0] = knots[k];
                    if k + 1 == len || t <= knots[k + 1][0] {
                        if k + 1 == len {
                            return (u + v0 * (t - t0), v0, 0.0);
                        }
                        let [t1, v1] = knots[k + 1];
                        let a = (v1 - v0) / (t1 - t0);
                        let s = t - t0;
                        return (u + v0 * s + 0.5 * a * s * s, v0 + a * s, a);
                    }
                    let [t1, v1] = knots[k + 1];
                    u += 0.5 * (v0 + v1) * (t1 - t0);
                }
                unreachable!("a velocity path has at least one knot")
            }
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
            Motion::VelocityRamp { .. } | Motion::VelocityPath { .. } => 0.0,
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
            Motion::VelocityPath { ref knots, len } => {
                if len == 0 || len > MAX_PATH_KNOTS {
                    return Err(Error::invalid(
                        format!("{field}.len"),
                        len,
                        format!("needs 1 to {MAX_PATH_KNOTS} knots"),
                    ));
                }
                for (k, &[t, v]) in knots[..len].iter().enumerate() {
                    if !(t.is_finite() && v.is_finite()) {
                        return Err(Error::invalid(
                            format!("{field}.knots[{k}]"),
                            format!("[{t}, {v}]"),
                            "time and velocity must be finite [s, m/s]",
                        ));
                    }
                    let ok = if k == 0 {
                        t == 0.0
                    } else {
                        t > knots[k - 1][0]
                    };
                    if !ok {
                        return Err(Error::invalid(
                            format!("{field}.knots[{k}]"),
                            format!("[{t}, {v}]"),
                            "the first knot is at t = 0 and the times increase strictly [s]",
                        ));
                    }
                }
                Ok(())
            }
        }
    }
}

/// A constrained global dof and its motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constraint {
    /// Global dof index (`dofs_per_node * node + component`; for planar rods `3 * node +
    /// component`, component 0 = x, 1 = y, 2 = rotation).
    pub dof: usize,
    /// How it moves.
    pub motion: Motion,
}
