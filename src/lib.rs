//! cgcm: the coarse-grained contact model of Sauer (2010) for nanoscale adhesion.

pub mod potential;
