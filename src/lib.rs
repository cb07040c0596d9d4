//! vkao: screen-space ambient occlusion on raw Vulkan, measured against a ray-traced
//! ground truth.
//!
//! The flow of a frame: a depth prepass (graphics pipeline, dynamic rendering, D32), a barrier
//! handing the depth to compute, then compute passes, each declaring what it reads and writes
//! to a [`vk::BarrierTracker`] and timed by a [`vk::Timer`] scope. Conventions (camera, depth,
//! files, errors) follow `shared/design/conventions.md`, summarised in the README.
//!
//! Lifetime contract: every GPU object holds an `Arc` of the [`vk::Context`] it came from, so
//! the device outlives all of them; whoever submits work waits for it before dropping the
//! objects it uses (the [`frame::DepthFrame`] does so for its own submissions).

#![warn(unsafe_op_in_unsafe_fn)]
#![deny(clippy::unwrap_used)]
#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod bench;
pub mod engine;
pub mod error;
pub mod frame;
pub mod method;
pub mod output;
pub mod passes;
pub mod preset;
pub mod reference;
pub mod report;
pub mod scene;
pub mod settings;
pub mod stress;
pub mod vk;

pub use error::{Error, Result};
pub use method::Method;
