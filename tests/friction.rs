//! Tests of the adhesive friction line load (`cgcm::adhesion::friction`).
//!
//! One binary; the modules below hold one topic each. References are closed forms (Amontons'
//! law with the adhesive shift, the penalty spring), the half-space law of paper eq. (12) written
//! out independently in `common`, adaptive numerical integration (the `quadrature` crate) and
//! finite differences (`cgcm::model::check_effect_derivatives`), and Kendall's peel equations
//! (derived in `kendall`).

#[path = "friction/angle.rs"]
mod angle;
#[path = "friction/assembly.rs"]
mod assembly;
#[path = "friction/block.rs"]
mod block;
#[path = "friction/common.rs"]
mod common;
#[path = "friction/derivatives.rs"]
mod derivatives;
#[path = "friction/energy.rs"]
mod energy;
#[path = "friction/history.rs"]
mod history;
#[path = "friction/kendall.rs"]
mod kendall;
