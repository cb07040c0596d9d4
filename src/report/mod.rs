//! Reports: error metrics against the reference, the bench's tables and plots.

pub mod font;
pub mod metrics;
pub mod plot;
pub mod tables;
