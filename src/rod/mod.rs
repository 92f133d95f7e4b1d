//! Planar geometrically exact rods (Reissner; Simo and Vu-Quoc): sections, elements, mass.

pub mod shape;
