//! Reports: error metrics against the reference and maps of where the error lies, what a
//! frame left out, the plots, the HTML page of a run, and the
//! typed `report.json` / `bench.json` / `timing.json` / `stress.json` documents with their
//! shared run header. Nothing here runs a measurement; the measuring modules hand their
//! results in.

pub mod coverage;
pub mod disocclusion;
pub mod error_map;
pub mod font;
pub mod html;
pub mod metrics;
pub mod pages;
pub mod plot;
pub mod power_fit;
pub mod run;
