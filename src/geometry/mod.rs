//! Geometry of rod structures: segments (polylines, arcs) with section profiles, meshed into nodes
//! and elements ([`rod_mesh`]). The spatula and seta builders use these.

pub mod rod_mesh;

pub use rod_mesh::{mesh_segments, CircularArc, RodMesh, Segment};
