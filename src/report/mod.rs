//! Reports: error metrics against the reference, what a frame left out, the bench's tables
//! and plots.

pub mod coverage;
pub mod font;
pub mod metrics;
pub mod plot;
pub mod tables;
