//! Figure commands of the cgcm reproduction: compute with the library, then write the figure
//! folders (data, plots, resolved settings, captions). This crate is the only code that writes figures.

pub mod cli;
pub mod continuum;
pub mod friction;
pub mod identify;
pub mod output;
pub mod plot;
pub mod quasistatic;
pub mod rod_drawing;
pub mod seta;
pub mod seta3d;
pub mod seta_friction;
pub mod spatula;
pub mod studies;
pub mod svg;
