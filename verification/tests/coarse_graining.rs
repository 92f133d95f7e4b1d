//! Coarse graining of the Lennard-Jones interaction: the continuum laws of `cgcm::potential` against
//! direct quadrature (closed forms, curvature factors, the surface formulation with `theta_k`) and
//! against explicit pair sums over ase crystal slabs (`verification/data/ase/`).
//!
//! One test binary; the cases live in `coarse_graining/*.rs`, each test with its own header.

mod coarse_graining {
    pub mod ase_slabs;
    pub mod curvature;
    pub mod integrals;
    pub mod quad;
}
