//! The spatula law `P(u, u_dot)` of paper eq. (15), fitted to spatula pull-off curves and applied
//! to the tip nodes of the seta model.
//!
//! # The law
//! A seta tip carries a group of N spatulae. Each pulls the tip back toward the substrate with the
//! force `P(u, u_dot)` \[N\] that the spatula model needs to be pulled off at displacement `u` and
//! velocity `u_dot` (paper Sec. 4-5): `f_c = P(u, u_dot) n_s` (paper eq. 15) with `u` the tip's
//! displacement along the substrate normal `n_s` measured from the unloaded state, and `u_dot` its
//! rate. The N spatulae of a group act in parallel and share the tip's motion, so the tip force is
//! `N P` and its stiffness `N dP/du` (the group scaling; [`crate::seta::geometry`] explains how
//! many spatulae a planar model tip stands for).
//!
//! # The fit (paper Sec. 5: "approximated by a polynomial on a least squares basis")
//! Input: pull-off curves `(v, [(u, P)])` at several velocities, each up to its jump-off displacement
//! `u_jump(v)`, with `P_max(v)` and `u_jump(v)` ([`PullOffCurve`]). The form is one polynomial in
//! two variables,
//!
//! ```text
//! P(u, v) = P_ref sum_{i=1..m} sum_{j=0..n} c_ij xi^i eta^j,   xi = u / u_ref,
//! eta = (z(v) - z_c) / z_h,   z(v) = v (VelocityAxis::Linear) or log10 v (VelocityAxis::Log10),
//! u_jump(v) = u_ref sum_{j=0..n_J} d_j eta^j,
//! ```
//!
//! with `u_ref = max u_jump`, `P_ref = max P_max`, and `eta` mapping the data velocities onto
//! `[-1, 1]` (scales only for conditioning: the fitted function does not depend on them). Why this
//! form: (i) there is no `i = 0` term, so `P(0, v) = 0` for every rate and the undeformed adhering
//! state is an equilibrium; (ii) one polynomial in `(u, v)` is smooth in the rate, so its tangent
//! `dP/du_dot` is defined everywhere, which per-velocity fits interpolated in `v` would only give
//! piecewise; (iii) the paper notes that `P_max(v)` is "approximated very well by a quadratic
//! function" of v (Sec. 5), so `n = 2` on the linear axis (the default) represents it, and the
//! linear axis stays finite at `v = 0` (a log axis cannot reach the quasi-static limit). Degree in
//! `u`: 6 by default (the pull-off curve rises, bends and peaks before the jump). The least-squares
//! problem minimises `sum_curves (1/span) int (P_fit - P_data)^2 du`, discretised with trapezoid
//! weights along each curve, so each curve counts equally and the time steps at which the dynamic
//! spatula run happened to record points (dense near the jump-off) do not bias the fit. It is
//! solved by SVD (nalgebra; backward stable, no squared condition number as with the normal
//! equations), and a rank-deficient design (degrees too high for the data) is refused.
//! `u_jump(v)` is fitted by plain least squares over the curves (default `n_J = 2`). [`FitReport`]
//! gives the residuals per curve (RMS and max, absolute and relative to `P_max`), the fitted
//! `P_max` and `u_jump`, and the totals.
//!
//! **Piecewise form** ([`SpatulaLaw::fit_piecewise`], module [`piecewise`]): curves that peak
//! sharply and fall to a plateau (the spatula's heel peeling) are beyond a global polynomial; the
//! piecewise form fits one cubic spline per data velocity on a coordinate with the peak at a fixed
//! place and interpolates in `log10 v`. [`SpatulaLaw`] is an `enum` of the two forms; both share
//! [`FitReport`] and [`SpatulaTipLaw`].
//!
//! # Layout
//! [`fit`] holds the data ([`PullOffCurve`]), its checks and the least-squares solve;
//! [`polynomial`] and [`piecewise`] the two forms and their fits; [`law`] the [`SpatulaLaw`] over
//! them with its [`FitReport`]; [`effect`] the law on a model's tips ([`SpatulaTipLaw`]);
//! [`friction`] the tangential part. Each imports only from those before it.
//!
//! # Outside the data
//! - Rate: `u_dot` is clamped to `[v_lo, v_max]` before evaluation (so `dP/du_dot = 0` outside),
//!   with `v_max` the fastest data velocity and `v_lo = 0` on the linear axis (the polynomial is
//!   continued down to the quasi-static limit; a tip moving toward the substrate is treated as
//!   quasi-static) or the slowest data velocity on the log axis.
//! - Compression, `u <= 0`: `P = k0(v) u` with `k0 = dP/du(0+, v)`, the initial slope: a linear
//!   continuation, C1 at `u = 0`, that resists the tip being pushed into the substrate with the
//!   spatulae's initial stiffness instead of extrapolating the polynomial.
//! - Jump-off: `P = 0` for `u >= u_jump(u_dot)`.
//!
//! # Irreversibility and state
//! A tip that has jumped off stays detached: [`SpatulaTipLaw`] keeps a flag per tip, updated in
//! `commit` only (an accepted step with `u >= u_jump(u_dot)` detaches the tip), never in
//! `assemble`, so rejected Newton iterates and steps leave no trace.
//!
//! # Friction along the substrate (beyond the paper)
//! [`SpatulaTipLaw::with_friction`] adds a tangential stick/slip law per tip ([`friction`]): the
//! tips are otherwise free along the substrate, as in the paper. Only runs that ask for it build it.
//!
//! # Residual, tangent, energy
//! Sign convention of [`crate::model::Effect`] (internal minus external): the force on the structure
//! at the tip is `-N P n_s` (toward the substrate), so the effect adds `+N P` to the residual at the
//! tip's normal dof; the reaction at the pulled stalk top then balances `sum N P` in a static pull.
//! The total tangent is `N (dP/du + c_v dP/du_dot)` on that diagonal entry; the jump itself (a step
//! in `u`) has no tangent. The law is rate dependent and history dependent, hence not conservative:
//! it has **no stored energy** (`energy` is `None`). Its power `sum N P u_dot`, the rate at which
//! the structure does work on the spatulae (stored in them, dissipated, or lost at jump-off), is
//! reported as `dissipation_power` so the energy balance of the dynamics driver closes.

pub mod effect;
pub mod fit;
pub mod friction;
pub mod law;
pub mod piecewise;
pub mod polynomial;

pub use effect::{JumpOffRate, SpatulaTipLaw, TipNode};
pub use fit::PullOffCurve;
pub use friction::{TipFriction, TipFrictionLaw, TipFrictionMeter, TipFrictionRecord};
pub use law::{CurveResidual, FitReport, LawValue, SpatulaLaw};
pub use piecewise::{PiecewiseLaw, PiecewiseSettings};
pub use polynomial::{FitSettings, PolynomialLaw, VelocityAxis};
