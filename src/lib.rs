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
//! With its default features the crate is the library an engine links: ash, gpu-allocator,
//! glam, bytemuck, half, serde and thiserror, with shaderc at build time. Optional parts:
//!
//! - `headless`: the module `headless`, vkao's own depth prepass over a mesh, the built-in scenes and
//!   a frame that submits and reads back on vkao's own queue. The lab's command line runs on
//!   it and the product's tests use it as their oracle; an engine does not need it.
//! - `wgpu`: `wgpu_interop`, vkao inside a wgpu 30 application (its Vulkan backend).
//!
//! The lab that measures the library (the `vkao` command line, OBJ and glTF scenes, the
//! ray-traced reference, error metrics, the bench, plots, image output, `vkao timing`) is the
//! workspace's `vkao-lab` crate, which depends on this one.
//!
//! Lifetime contract: every GPU object holds an `Arc` of the [`vk::Context`] it came from, so
//! the device outlives all of them; whoever submits work waits for it before dropping the
//! objects it uses (the headless renderer's `Frame` does so for its own submissions).
//!
//! # In an engine
//!
//! An engine hands vkao its device, its depth image and its command buffer; vkao records
//! into it and never submits (see [`engine`] for the states of every image on entry and
//! exit):
//!
//! ```no_run
//! use ash::vk;
//! use vkao::engine::{EngineAo, EngineConfig, FrameInput, HostImage, HostState, OutputWrite};
//! use vkao::AoSettings;
//! use vkao::vk::{Context, HostOptions};
//! use vkao::view::ClipDepth;
//! use vkao::Method;
//!
//! # struct Host { instance: ash::Instance, device: ash::Device, physical: vk::PhysicalDevice,
//! #     family: u32, depth: HostImage, ao_image: HostImage, cmd: vk::CommandBuffer,
//! #     projection: glam::Mat4, jitter: [f32; 2], frame: u32 }
//! # fn host() -> Host { unimplemented!() }
//! # fn main() -> vkao::Result<()> {
//! let host = host(); // the engine's own instance, device, images and command buffer
//! // SAFETY: the engine's handles are alive, its device is Vulkan 1.3 (no extra feature:
//! // the default options record Vulkan 1.0 barriers), and it outlives the context.
//! let ctx = unsafe {
//!     Context::from_host(&host.instance, &host.device, host.physical, host.family,
//!         &HostOptions::default())?
//! };
//! let settings = AoSettings { methods: vec![Method::Gtao], radius: 0.5, ..AoSettings::default() };
//! let config = EngineConfig {
//!     view: None, settings, output: OutputWrite::Store,
//!     normals: None, motion_vectors: None, bent_normals: None, frames_in_flight: 1, views: 1,
//! };
//! // SAFETY: `depth` (SAMPLED usage) and `ao_image` (STORAGE usage) are the host's live
//! // images, described as created, and outlive `ao`.
//! let mut ao = unsafe { EngineAo::new(&ctx, config, host.depth, &[host.ao_image])? };
//!
//! // Every frame, between the depth pass and the lighting pass:
//! let sampled_by_lighting = HostState {
//!     layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
//!     stage: vk::PipelineStageFlags2::FRAGMENT_SHADER,
//!     access: vk::AccessFlags2::SHADER_SAMPLED_READ,
//! };
//! let input = FrameInput {
//!     projection: host.projection, // as the depth was rendered: with the TAA's jitter
//!     clip_depth: ClipDepth::ZeroToOne, // MinusOneToOne under VK_EXT_depth_clip_control
//!     jitter: host.jitter, // in pixels; [0.0; 2] without a TAA
//!     extent: None, // or the frame's part of the images, for dynamic resolution
//!     frame_index: host.frame, // a new sample pattern every frame, for the host's TAA
//!     depth_state: HostState {
//!         layout: vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
//!         stage: vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS,
//!         access: vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE,
//!     },
//!     output_state: sampled_by_lighting, // last frame's lighting read it
//!     output_final: sampled_by_lighting,
//!     previous_from_current: glam::Mat4::IDENTITY,
//!     motion_vectors: None,
//!     normals: None,
//! };
//! // SAFETY: `cmd` is recording outside a render pass and the last frame has finished.
//! unsafe { ao.record(host.cmd, &input)? };
//! // Times of the latest frame known to have finished (here, the one before this).
//! if let Some(times) = ao.last_timings() {
//!     for pass in &times.passes {
//!         println!("frame {}: {}: {:.3} ms", times.frame, pass.pass, pass.ms);
//!     }
//! }
//! // Settings change between frames without recreating anything for the size.
//! ao.set_settings(AoSettings { radius: 1.0, ..ao.settings().clone() })?;
//! # Ok(())
//! # }
//! ```

#![warn(unsafe_op_in_unsafe_fn)]
#![warn(clippy::undocumented_unsafe_blocks)]
#![warn(clippy::missing_safety_doc)]
#![warn(missing_docs)]
#![deny(clippy::unwrap_used)]
#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod chain;
pub mod engine;
pub mod error;
pub mod figures;
#[cfg(feature = "headless")]
pub mod headless;
#[doc(hidden)]
pub mod instrument;
pub mod pass_id;
pub mod passes;
pub mod settings;
pub mod shader_constants;
pub mod shaders;
pub mod view;
pub mod vk;
#[cfg(feature = "wgpu")]
pub mod wgpu_interop;

// The README's Rust example, compiled as a doctest so that it cannot drift from the API.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeExample;

pub use error::{Error, Result};
pub use pass_id::PassId;
pub use settings::method::Method;
pub use settings::{AoSettings, FrameSettings};
