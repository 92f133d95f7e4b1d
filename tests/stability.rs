//! Stability suite: hard cases of the spatula model (issue 7). One module per case family; each
//! test has a header (goal, setup, parameters, what is asserted, tolerance and why).
mod stability {
    pub mod adhesion_strength;
    pub mod common;
    pub mod large_steps;
    pub mod near_contact;
    pub mod quasistatic_cases;
    pub mod ringing;
    pub mod thin_pad;
    pub mod velocities;
}
