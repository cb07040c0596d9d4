//! vkao: screen-space ambient occlusion on raw Vulkan, measured against a ray-traced
//! ground truth.
//!
//! The flow of a frame: depth (vkao's own prepass, or the engine's depth image), then the
//! [`chain::AoChain`]: linearisation, one kernel per method, the bilateral blur. Every pass
//! declares once how it uses each resource ([`vk::Use`]); the [`vk::Recorder`] turns that
//! into the barriers before it and opens a [`vk::Timer`] scope around it. The conventions
//! (camera, depth, AO definition, files, errors) are in the repository's
//! `docs/conventions.md`.
//!
//! # Features
//!
//! Without default features the crate is the library an engine links: ash, gpu-allocator,
//! glam, serde and thiserror (shaderc at build time). The default feature `lab` adds what
//! measures it: the CLI, OBJ scenes, the ray-traced reference, error metrics, the bench,
//! plots, PNG/EXR output and `vkao timing`.
//!
//! Lifetime contract: every GPU object holds an `Arc` of the [`vk::Context`] it came from, so
//! the device outlives all of them; whoever submits work waits for it before dropping the
//! objects it uses (the [`frame::Frame`] does so for its own submissions).
//!
//! # In an engine
//!
//! An engine hands vkao its device, its depth image and its command buffer; vkao records
//! into it and never submits (see [`engine`] for the states of every image on entry and
//! exit):
//!
//! ```no_run
//! use ash::vk;
//! use vkao::engine::{EngineAo, EngineConfig, FrameInput, HostImage, HostState};
//! use vkao::frame::AoSettings;
//! use vkao::vk::Context;
//! use vkao::Method;
//!
//! # struct Host { instance: ash::Instance, device: ash::Device, physical: vk::PhysicalDevice,
//! #     family: u32, depth: HostImage, output: HostImage, cmd: vk::CommandBuffer,
//! #     projection: glam::Mat4 }
//! # fn host() -> Host { unimplemented!() }
//! # fn main() -> vkao::Result<()> {
//! let host = host(); // the engine's own instance, device, images and command buffer
//! // SAFETY: the engine's handles are alive, its device has synchronization2 and
//! // maintenance4 enabled, and it outlives the context.
//! let ctx = unsafe { Context::from_host(&host.instance, &host.device, host.physical, host.family)? };
//! let settings = AoSettings { radius: 0.5, ..AoSettings::default() };
//! let mut ao = EngineAo::new(&ctx, EngineConfig { method: Method::Gtao, view: None, settings }, host.depth, host.output)?;
//!
//! // Every frame, between the depth pass and the lighting pass:
//! let input = FrameInput {
//!     projection: host.projection,
//!     depth_state: HostState {
//!         layout: vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
//!         stage: vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS,
//!         access: vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE,
//!     },
//!     output_final: HostState {
//!         layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
//!         stage: vk::PipelineStageFlags2::FRAGMENT_SHADER,
//!         access: vk::AccessFlags2::SHADER_SAMPLED_READ,
//!     },
//! };
//! // SAFETY: `cmd` is recording outside a render pass and the last frame has finished.
//! unsafe { ao.record(host.cmd, &input)? };
//! // Times of the latest frame known to have finished (here, the one before this).
//! if let Some(times) = ao.last_timings() {
//!     for pass in &times.passes {
//!         println!("frame {}: {}: {:.3} ms", times.frame, pass.pass, pass.ms);
//!     }
//! }
//! # Ok(())
//! # }
//! ```

#![warn(unsafe_op_in_unsafe_fn)]
#![warn(clippy::undocumented_unsafe_blocks)]
#![warn(clippy::missing_safety_doc)]
#![warn(missing_docs)]
#![deny(clippy::unwrap_used)]
#![cfg_attr(test, allow(clippy::unwrap_used))]

#[cfg(feature = "lab")]
pub mod bench;
pub mod chain;
#[cfg(feature = "lab")]
pub mod checksum;
pub mod engine;
pub mod error;
pub mod footprint;
pub mod frame;
#[cfg(feature = "lab")]
pub mod input;
pub mod method;
#[cfg(feature = "lab")]
pub mod output;
pub mod pass_id;
pub mod passes;
pub mod precision;
pub mod preset;
#[cfg(feature = "lab")]
pub mod reference;
#[cfg(feature = "lab")]
pub mod report;
pub mod scene;
pub mod settings;
pub mod shader_constants;
#[cfg(feature = "lab")]
pub mod stress;
#[cfg(feature = "lab")]
pub mod timing;
pub mod vk;

pub use error::{Error, Result};
pub use method::Method;
pub use pass_id::PassId;
