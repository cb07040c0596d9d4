//! One depth frame of a scene: prepass, linearisation and readback, with a barrier between
//! every pass and a timestamp scope around each.
//!
//! This is the host side the CLI and the tests use: it owns the queue submission and reads
//! the results back. The passes it records are the same ones an engine would record into its
//! own command buffer.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::error::{Error, Result};
use crate::passes::linear_depth::{LinearDepthPass, LINEAR_DEPTH_FORMAT};
use crate::passes::prepass::{view_projection, DepthPrepass, DEPTH_FORMAT};
use crate::scene::{Camera, Mesh, Projection};
use crate::vk::{
    Access, BarrierTracker, Buffer, Context, Image, ImageDesc, PassTime, Submitter, Timer,
};

/// Image size, camera and projection of a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameSettings {
    pub width: u32,
    pub height: u32,
    pub camera: Camera,
    pub projection: Projection,
}

impl FrameSettings {
    /// Checks the camera, the projection and that the size fits the device.
    pub fn validate(&self, ctx: &Context) -> Result<()> {
        self.camera.validate()?;
        self.projection.validate()?;
        let max = ctx.info().max_image_dimension_2d;
        for (name, value) in [("--width", self.width), ("--height", self.height)] {
            if value == 0 || value > max {
                return Err(Error::invalid(
                    "image size",
                    format!(
                        "{name} must be between 1 and {max} (this device's limit), got {value}"
                    ),
                ));
            }
        }
        Ok(())
    }

    pub fn extent(&self) -> vk::Extent2D {
        vk::Extent2D {
            width: self.width,
            height: self.height,
        }
    }

    pub fn aspect(&self) -> f64 {
        f64::from(self.width) / f64::from(self.height)
    }
}

/// What a rendered depth frame gives back.
#[derive(Debug, Clone)]
pub struct DepthResult {
    /// Linear view depth per pixel, row 0 at the top; 0 where no geometry is seen.
    pub linear_depth: Vec<f32>,
    /// GPU time of each pass.
    pub pass_times: Vec<PassTime>,
}

/// GPU resources for rendering depth frames of one scene at one size and convention.
pub struct DepthFrame {
    ctx: Arc<Context>,
    settings: FrameSettings,
    // Passes hold descriptors pointing at the images: declared first, dropped first.
    linearize: LinearDepthPass,
    prepass: DepthPrepass,
    depth: Image,
    linear: Image,
    readback: Buffer,
    timer: Timer,
    submitter: Submitter,
}

impl DepthFrame {
    pub fn new(ctx: &Arc<Context>, mesh: &Mesh, settings: FrameSettings) -> Result<DepthFrame> {
        settings.validate(ctx)?;
        let extent = settings.extent();
        let depth = Image::new(
            ctx,
            "depth",
            ImageDesc {
                extent,
                format: DEPTH_FORMAT,
                usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | vk::ImageUsageFlags::SAMPLED,
                aspect: vk::ImageAspectFlags::DEPTH,
            },
        )?;
        let linear = Image::new(
            ctx,
            "linear depth",
            ImageDesc {
                extent,
                format: LINEAR_DEPTH_FORMAT,
                usage: vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC,
                aspect: vk::ImageAspectFlags::COLOR,
            },
        )?;
        let pixels = u64::from(settings.width) * u64::from(settings.height);
        let readback = Buffer::new(
            ctx,
            "linear depth readback",
            pixels * 4,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        let prepass = DepthPrepass::new(ctx, mesh, settings.camera.eye, &settings.projection)?;
        let linearize = LinearDepthPass::new(ctx, &depth, &linear)?;
        Ok(DepthFrame {
            ctx: ctx.clone(),
            settings,
            linearize,
            prepass,
            depth,
            linear,
            readback,
            timer: Timer::new(ctx, 4)?,
            submitter: Submitter::new(ctx)?,
        })
    }

    /// Renders one frame and reads the linear depth back.
    pub fn render(&mut self) -> Result<DepthResult> {
        let extent = self.settings.extent();
        let mapping = self.settings.projection.depth_mapping();
        let view_proj = view_projection(
            &self.settings.camera,
            &self.settings.projection,
            self.settings.aspect(),
        );
        let mut tracker = BarrierTracker::new();
        let depth = tracker.track_image(
            "depth",
            self.depth.raw,
            vk::ImageAspectFlags::DEPTH,
            Access::Nothing,
        );
        let linear = tracker.track_image(
            "linear depth",
            self.linear.raw,
            vk::ImageAspectFlags::COLOR,
            Access::Nothing,
        );
        let readback = tracker.track_buffer("readback", self.readback.raw, Access::Nothing);
        let device = self.ctx.device().clone();
        let (prepass, linearize, timer) = (&self.prepass, &self.linearize, &mut self.timer);
        let (depth_image, linear_image, readback_buffer) =
            (&self.depth, &self.linear, &self.readback);
        self.submitter.run(|cmd| {
            // SAFETY: `cmd` is recording on this device; every image and buffer recorded
            // here belongs to this frame and outlives the submission, which run() waits on.
            unsafe {
                timer.reset(cmd);
                tracker.discard(depth, Access::DepthAttachmentWrite);
                tracker.record(&device, cmd);
                let scope = timer.begin(cmd, "prepass")?;
                prepass.record(cmd, &mut tracker, depth, depth_image, view_proj)?;
                timer.end(cmd, scope);

                tracker.transition(depth, Access::ComputeSampledRead);
                tracker.discard(linear, Access::ComputeStorageWrite);
                tracker.record(&device, cmd);
                let scope = timer.begin(cmd, "linear_depth")?;
                linearize.record(cmd, &mut tracker, (depth, linear), extent, mapping)?;
                timer.end(cmd, scope);

                tracker.transition(linear, Access::TransferRead);
                tracker.discard(readback, Access::TransferWrite);
                tracker.record(&device, cmd);
                tracker.use_as(linear, Access::TransferRead)?;
                tracker.use_as(readback, Access::TransferWrite)?;
                let region = vk::BufferImageCopy::default()
                    .image_subresource(vk::ImageSubresourceLayers {
                        aspect_mask: vk::ImageAspectFlags::COLOR,
                        mip_level: 0,
                        base_array_layer: 0,
                        layer_count: 1,
                    })
                    .image_extent(vk::Extent3D {
                        width: extent.width,
                        height: extent.height,
                        depth: 1,
                    });
                device.cmd_copy_image_to_buffer(
                    cmd,
                    linear_image.raw,
                    Access::TransferRead.info().layout,
                    readback_buffer.raw,
                    &[region],
                );
                tracker.transition(readback, Access::HostRead);
                tracker.record(&device, cmd);
            }
            Ok(())
        })?;
        let bytes = self.readback.mapped()?;
        let linear_depth = bytes
            .chunks_exact(4)
            .map(|b| f32::from_ne_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        Ok(DepthResult {
            linear_depth,
            pass_times: self.timer.read()?,
        })
    }
}
