//! The lab that measures vkao: scene files, the ray-traced ground truth, error metrics, the
//! bench, the stress matrix, `vkao timing` and the files a run writes. The `vkao` command
//! line (this crate's binary) is built on it. It depends on the library (`vkao`, with its
//! headless renderer) and never the other way round, so an engine that links vkao compiles
//! none of this.

#![warn(unsafe_op_in_unsafe_fn)]
#![warn(clippy::undocumented_unsafe_blocks)]
#![warn(clippy::missing_safety_doc)]
#![warn(missing_docs)]
#![deny(clippy::unwrap_used)]
#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod bench;
pub mod cpu;
pub mod image_cache;
pub mod input;
pub mod interrupt;
pub mod marched;
pub mod method;
pub mod output;
pub mod progress;
pub mod reference;
pub mod report;
pub mod scene;
pub mod stress;
pub mod timing;
