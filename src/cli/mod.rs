//! The `vkao` command line (binary only; the library never sees this module).

pub mod args;
pub mod bench;
pub mod flags;
pub mod render;
pub mod stress;
pub mod timing;
pub mod view;
