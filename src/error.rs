//! The one error type of the library. Every variant carries the numbers needed to understand it.
//!
//! Stopping conditions (jump-off detected, end of the protocol, a limit point) are *data* in the
//! solvers' histories, not errors. Only genuine numerical failure or invalid input is an `Err`.

/// Errors of the cgcm library.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A scene or builder input broke a rule: names the field, its value and the rule.
    #[error("invalid input: `{field}` = {value}: {rule}")]
    InvalidInput {
        /// Dotted path of the field, e.g. `segments[0].thickness_start`.
        field: String,
        /// The offending value, as written.
        value: String,
        /// The rule it broke, e.g. "must be positive \[m\]".
        rule: String,
    },
    /// Newton's method did not reach the tolerance.
    #[error(
        "Newton did not converge at step {step} ({}): residual {residual:.3e} (tolerance \
         {tolerance:.3e}) after {iterations} iterations",
        step_place(*time, *load_factor)
    )]
    NewtonDiverged {
        /// Step number (1-based) of the failing step.
        step: usize,
        /// Time at the end of the attempted step \[s\] (0 in statics).
        time: f64,
        /// Load factor of the attempted step (1 in dynamics).
        load_factor: f64,
        /// Last residual norm \[N\].
        residual: f64,
        /// The tolerance it had to reach \[N\].
        tolerance: f64,
        /// Iterations done.
        iterations: usize,
    },
    /// The step size fell below its minimum after repeated cut-backs.
    #[error(
        "step size {dt:.3e} fell below the minimum {dt_min:.3e} at step {step} ({}); last \
         residual {residual:.3e}; the last attempt: {reason}",
        step_place(*time, *load_factor)
    )]
    StepTooSmall {
        /// Step number (1-based) of the failing step.
        step: usize,
        /// Time at the start of the failing step \[s\].
        time: f64,
        /// Load factor at the start of the failing step.
        load_factor: f64,
        /// The step size that was refused.
        dt: f64,
        /// The minimum step size allowed.
        dt_min: f64,
        /// Last residual norm \[N\].
        residual: f64,
        /// Why the last attempt failed (the Newton error, or the rule that refused its state).
        reason: String,
    },
    /// The linear solve failed (singular or structurally singular tangent).
    #[error("singular tangent at step {step} (t = {time:.6e}), iteration {iteration}: {detail}")]
    SingularTangent {
        /// Step number.
        step: usize,
        /// Time \[s\].
        time: f64,
        /// Newton iteration.
        iteration: usize,
        /// Solver message.
        detail: String,
    },
    /// A residual, tangent or state became NaN or infinite.
    #[error("non-finite {what} at step {step} (t = {time:.6e}), iteration {iteration}")]
    NonFinite {
        /// What became non-finite.
        what: String,
        /// Step number.
        step: usize,
        /// Time \[s\].
        time: f64,
        /// Newton iteration.
        iteration: usize,
    },
    /// Modal analysis failed.
    #[error("modal analysis failed: {0}")]
    Modal(String),
}

/// Result with the library's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// Shorthand for [`Error::InvalidInput`].
    pub fn invalid(
        field: impl Into<String>,
        value: impl std::fmt::Display,
        rule: impl Into<String>,
    ) -> Self {
        Error::InvalidInput {
            field: field.into(),
            value: readable(value.to_string()),
            rule: rule.into(),
        }
    }
}

/// A small decimal as written by `f64`'s `Display` (`0.0000000000000000001`) in scientific
/// notation (`1e-19`, Rust's shortest round-trip form); any other text as it is.
fn readable(value: String) -> String {
    match value.parse::<f64>() {
        Ok(x) if value.contains('.') && x != 0.0 && x.is_finite() && x.abs() < 1e-3 => {
            format!("{x:e}")
        }
        _ => value,
    }
}

/// Check `value > 0` and finite, else an [`Error::InvalidInput`] naming `field`.
pub fn require_positive(field: &str, value: f64, unit: &str) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            value,
            format!("must be a finite positive number [{unit}]"),
        ))
    }
}

/// Check `value >= 0` and finite, else an [`Error::InvalidInput`] naming `field`.
pub fn require_non_negative(field: &str, value: f64, unit: &str) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            value,
            format!("must be finite and >= 0 [{unit}]"),
        ))
    }
}

/// Check `0 <= value < 1` (a damping ratio), else an [`Error::InvalidInput`] naming `field`.
pub fn require_ratio_below_one(field: &str, value: f64) -> Result<()> {
    require_non_negative(field, value, "1")?;
    if value >= 1.0 {
        return Err(Error::invalid(field, value, "must be below 1"));
    }
    Ok(())
}

/// Where a step is, for messages: the load factor in statics (whose time is always 0), the time
/// (and the load factor, 1 in dynamics) otherwise.
fn step_place(time: f64, load_factor: f64) -> String {
    if time == 0.0 {
        format!("load factor {load_factor:.6}")
    } else {
        format!("t = {time:.6e} s, load factor {load_factor:.6}")
    }
}
