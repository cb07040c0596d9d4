//! Reports: error metrics against the reference.

pub mod metrics;
