//! Reports: error metrics against the reference, what a frame left out, the plots, and the
//! typed `report.json` / `bench.json` / `timing.json` / `stress.json` documents with their
//! shared run header. Nothing here runs a measurement; the measuring modules hand their
//! results in.

pub mod coverage;
pub mod disocclusion;
pub mod font;
pub mod metrics;
pub mod plot;
pub mod power_fit;
pub mod run;
