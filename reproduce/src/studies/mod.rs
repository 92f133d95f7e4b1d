//! Studies beyond the paper's figures: what accuracy costs (`accuracy`).

pub mod accuracy;
