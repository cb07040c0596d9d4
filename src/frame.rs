//! One frame of a scene: depth prepass, linear depth, the AO kernels asked for with their
//! blur, and readback; a batched barrier at every pass boundary and a timestamp scope
//! around every pass.
//!
//! This is the host side the CLI and the tests use: it owns the queue submission and reads
//! the results back. The passes it records are the same ones an engine records into its own
//! command buffer. Only what the configuration uses is created: no AO images or pipelines
//! without a method, no blur images or pipelines with a blur radius of 0.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::error::{Error, Result};
use crate::method::Method;
use crate::passes::blur::{validate_blur_radius, BilateralBlur, BlurAxis, BlurResources};
use crate::passes::linear_depth::{LinearDepthPass, LINEAR_DEPTH_FORMAT};
use crate::passes::prepass::{create_depth_image, view_projection, DepthPrepass};
use crate::passes::ssao::{validate_samples, AoConstants, SsaoPass};
use crate::passes::tile::DepthTile;
use crate::scene::{Camera, Mesh, Projection};
use crate::vk::{
    Access, BarrierTracker, Buffer, Context, Image, ImageDesc, PassTime, ResourceId, Submitter,
    Timer,
};

/// The format of every AO image.
pub const AO_FORMAT: vk::Format = vk::Format::R32_SFLOAT;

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

    /// `(focal / aspect, focal)`: the projection's x and y scale, as the kernels use them.
    pub fn proj_scale(&self) -> [f32; 2] {
        let m = self.projection.matrix(self.aspect());
        [m.x_axis.x as f32, -m.y_axis.y as f32]
    }
}

/// Which AO methods to compute and how.
#[derive(Debug, Clone, PartialEq)]
pub struct AoSettings {
    pub methods: Vec<Method>,
    /// Occlusion radius in world units.
    pub radius: f64,
    /// Samples per pixel of `ssao` and `hemi`.
    pub samples: u32,
    /// Bilateral blur radius in pixels; 0 means no blur passes at all.
    pub blur_radius: u32,
    pub tile: DepthTile,
}

impl Default for AoSettings {
    fn default() -> Self {
        AoSettings {
            methods: Vec::new(),
            radius: 1.0,
            samples: 16,
            blur_radius: 4,
            tile: DepthTile::default(),
        }
    }
}

impl AoSettings {
    pub fn validate(&self) -> Result<()> {
        if !(self.radius.is_finite() && self.radius > 0.0) {
            return Err(Error::invalid(
                "radius",
                format!("--radius must be positive and finite, got {}", self.radius),
            ));
        }
        validate_samples(self.samples)?;
        validate_blur_radius(self.blur_radius)
    }
}

/// What a rendered frame gives back.
#[derive(Debug, Clone)]
pub struct FrameResult {
    /// Linear view depth per pixel, row 0 at the top; 0 where no geometry is seen.
    pub linear_depth: Vec<f32>,
    /// k_A per pixel for each method asked for, in order.
    pub ao: Vec<(Method, Vec<f32>)>,
    /// GPU time of each pass.
    pub pass_times: Vec<PassTime>,
}

/// The blur's passes and the two images it writes.
struct BlurStage {
    blur: BilateralBlur,
    temporary: Image,
    output: Image,
}

/// Everything the AO methods need; absent when no method is asked for.
struct AoStage {
    // Passes hold descriptors pointing at the images: declared first, dropped first.
    kernels: Vec<SsaoPass>,
    blur: Option<BlurStage>,
    raw: Image,
    readbacks: Vec<Buffer>,
}

/// GPU resources for rendering frames of one scene at one size, convention and AO setting.
pub struct Frame {
    ctx: Arc<Context>,
    settings: FrameSettings,
    ao_settings: AoSettings,
    ao: Option<AoStage>,
    linearize: LinearDepthPass,
    prepass: DepthPrepass,
    depth: Image,
    linear: Image,
    depth_readback: Buffer,
    timer: Timer,
    submitter: Submitter,
}

fn storage_image(
    ctx: &Arc<Context>,
    name: &str,
    extent: vk::Extent2D,
    usage: vk::ImageUsageFlags,
) -> Result<Image> {
    Image::new(
        ctx,
        name,
        ImageDesc {
            extent,
            format: AO_FORMAT,
            usage: vk::ImageUsageFlags::STORAGE | usage,
            aspect: vk::ImageAspectFlags::COLOR,
        },
    )
}

fn readback_buffer(ctx: &Arc<Context>, name: &str, extent: vk::Extent2D) -> Result<Buffer> {
    let pixels = u64::from(extent.width) * u64::from(extent.height);
    Buffer::new(
        ctx,
        name,
        pixels * 4,
        vk::BufferUsageFlags::TRANSFER_DST,
        MemoryLocation::GpuToCpu,
    )
}

impl Frame {
    pub fn new(
        ctx: &Arc<Context>,
        mesh: &Mesh,
        settings: FrameSettings,
        ao_settings: AoSettings,
    ) -> Result<Frame> {
        settings.validate(ctx)?;
        ao_settings.validate()?;
        if !ao_settings.methods.is_empty() {
            ao_settings.tile.validate(ctx.info())?;
        }
        let extent = settings.extent();
        let depth = create_depth_image(ctx, extent, vk::ImageUsageFlags::empty())?;
        let mut linear_usage = vk::ImageUsageFlags::TRANSFER_SRC;
        if !ao_settings.methods.is_empty() {
            linear_usage |= vk::ImageUsageFlags::SAMPLED;
        }
        let linear = Image::new(
            ctx,
            "linear depth",
            ImageDesc {
                extent,
                format: LINEAR_DEPTH_FORMAT,
                usage: vk::ImageUsageFlags::STORAGE | linear_usage,
                aspect: vk::ImageAspectFlags::COLOR,
            },
        )?;
        let ao = Self::create_ao_stage(ctx, &ao_settings, extent, &linear)?;
        Ok(Frame {
            ctx: ctx.clone(),
            settings,
            ao,
            linearize: LinearDepthPass::new(ctx, &depth, &linear)?,
            prepass: DepthPrepass::new(ctx, mesh, settings.camera.eye, &settings.projection)?,
            depth,
            linear,
            depth_readback: readback_buffer(ctx, "linear depth readback", extent)?,
            timer: Timer::new(ctx, 2 + 3 * ao_settings.methods.len() as u32)?,
            submitter: Submitter::new(ctx)?,
            ao_settings,
        })
    }

    fn create_ao_stage(
        ctx: &Arc<Context>,
        ao: &AoSettings,
        extent: vk::Extent2D,
        linear: &Image,
    ) -> Result<Option<AoStage>> {
        if ao.methods.is_empty() {
            return Ok(None);
        }
        let blurred = ao.blur_radius > 0;
        let raw_usage = if blurred {
            vk::ImageUsageFlags::SAMPLED
        } else {
            vk::ImageUsageFlags::TRANSFER_SRC
        };
        let raw = storage_image(ctx, "ao", extent, raw_usage)?;
        let blur = if blurred {
            let temporary = storage_image(
                ctx,
                "ao blur temporary",
                extent,
                vk::ImageUsageFlags::SAMPLED,
            )?;
            let output =
                storage_image(ctx, "ao blurred", extent, vk::ImageUsageFlags::TRANSFER_SRC)?;
            let blur = BilateralBlur::new(ctx, ao.blur_radius, linear, &raw, &temporary, &output)?;
            Some(BlurStage {
                blur,
                temporary,
                output,
            })
        } else {
            None
        };
        let kernels = ao
            .methods
            .iter()
            .map(|&method| SsaoPass::new(ctx, method, ao.tile, linear, &raw))
            .collect::<Result<Vec<_>>>()?;
        let readbacks = ao
            .methods
            .iter()
            .map(|m| readback_buffer(ctx, &format!("{} readback", m.name()), extent))
            .collect::<Result<Vec<_>>>()?;
        Ok(Some(AoStage {
            kernels,
            blur,
            raw,
            readbacks,
        }))
    }

    /// Renders one frame and reads depth and AO back.
    pub fn render(&mut self) -> Result<FrameResult> {
        let device = self.ctx.device().clone();
        let extent = self.settings.extent();
        let mapping = self.settings.projection.depth_mapping();
        let view_proj = view_projection(
            &self.settings.camera,
            &self.settings.projection,
            self.settings.aspect(),
        );
        let constants = AoConstants {
            extent: [extent.width, extent.height],
            proj_scale: self.settings.proj_scale(),
            radius: self.ao_settings.radius as f32,
            samples: self.ao_settings.samples,
        };
        let mut tracker = BarrierTracker::new();
        let depth = self.depth.track(&mut tracker, "depth", Access::Nothing);
        let linear = self
            .linear
            .track(&mut tracker, "linear depth", Access::Nothing);
        let depth_readback =
            tracker.track_buffer("depth readback", self.depth_readback.raw, Access::Nothing);
        let Frame {
            prepass,
            linearize,
            timer,
            ao,
            linear: linear_image,
            depth: depth_image,
            depth_readback: depth_readback_buffer,
            submitter,
            ..
        } = self;
        submitter.run(|cmd| {
            // SAFETY: `cmd` is recording on this device; every image and buffer recorded
            // here belongs to this frame and outlives the submission, which run() waits on.
            unsafe {
                timer.reset(cmd);
                tracker.discard(depth, Access::DepthAttachmentWrite);
                let scope = timer.begin(cmd, "prepass")?;
                tracker.record(&device, cmd);
                prepass.record(cmd, &mut tracker, depth, depth_image, view_proj)?;
                timer.end(cmd, scope);

                tracker.transition(depth, Access::ComputeSampledRead);
                tracker.discard(linear, Access::ComputeStorageWrite);
                let scope = timer.begin(cmd, "linear_depth")?;
                tracker.record(&device, cmd);
                linearize.record(cmd, &mut tracker, (depth, linear), extent, mapping)?;
                timer.end(cmd, scope);

                record_readback(
                    &device,
                    cmd,
                    &mut tracker,
                    (linear, linear_image),
                    (depth_readback, depth_readback_buffer),
                )?;
                if let Some(ao) = ao.as_ref() {
                    record_ao(
                        &device,
                        cmd,
                        &mut tracker,
                        timer,
                        ao,
                        linear,
                        &constants,
                        extent,
                    )?;
                }
            }
            Ok(())
        })?;
        let ao = match self.ao.as_ref() {
            Some(stage) => stage
                .kernels
                .iter()
                .zip(&stage.readbacks)
                .map(|(kernel, buffer)| Ok((kernel.method(), read_floats(buffer)?)))
                .collect::<Result<Vec<_>>>()?,
            None => Vec::new(),
        };
        Ok(FrameResult {
            linear_depth: read_floats(&self.depth_readback)?,
            ao,
            pass_times: self.timer.read()?,
        })
    }
}

/// Records every AO method in turn: kernel, blur (if any), readback. The AO images are
/// reused from one method to the next, with the barriers that reuse needs.
///
/// # Safety
/// As for the recording in [`Frame::render`].
#[allow(clippy::too_many_arguments)]
unsafe fn record_ao(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    tracker: &mut BarrierTracker,
    timer: &mut Timer,
    ao: &AoStage,
    linear: ResourceId,
    constants: &AoConstants,
    extent: vk::Extent2D,
) -> Result<()> {
    let raw = ao.raw.track(tracker, "ao", Access::Nothing);
    let blur_ids = ao.blur.as_ref().map(|stage| {
        let temporary = stage
            .temporary
            .track(tracker, "ao blur temporary", Access::Nothing);
        let output = stage.output.track(tracker, "ao blurred", Access::Nothing);
        BlurResources {
            linear_depth: linear,
            input: raw,
            temporary,
            output,
        }
    });
    for (kernel, buffer) in ao.kernels.iter().zip(&ao.readbacks) {
        let name = kernel.method().name();
        tracker.transition(linear, Access::ComputeSampledRead);
        tracker.discard(raw, Access::ComputeStorageWrite);
        // SAFETY: per the function's contract.
        unsafe {
            let scope = timer.begin(cmd, name)?;
            tracker.record(device, cmd);
            kernel.record(cmd, tracker, (linear, raw), constants)?;
            timer.end(cmd, scope);
        }
        let mut result = (raw, &ao.raw);
        if let (Some(stage), Some(ids)) = (ao.blur.as_ref(), blur_ids.as_ref()) {
            for (axis, suffix) in [
                (BlurAxis::Horizontal, "blur_h"),
                (BlurAxis::Vertical, "blur_v"),
            ] {
                let (reads, write) = BilateralBlur::accesses(axis, ids);
                for read in reads {
                    tracker.transition(read, Access::ComputeSampledRead);
                }
                tracker.discard(write, Access::ComputeStorageWrite);
                // SAFETY: per the function's contract.
                unsafe {
                    let scope = timer.begin(cmd, &format!("{name}.{suffix}"))?;
                    tracker.record(device, cmd);
                    stage.blur.record(cmd, tracker, axis, ids, extent)?;
                    timer.end(cmd, scope);
                }
            }
            result = (ids.output, &stage.output);
        }
        let readback =
            tracker.track_buffer(&format!("{name} readback"), buffer.raw, Access::Nothing);
        // SAFETY: per the function's contract.
        unsafe { record_readback(device, cmd, tracker, result, (readback, buffer))? };
    }
    Ok(())
}

/// Copies an R32F image into a host-visible buffer and makes it visible to the host, with
/// the barriers before and after.
///
/// # Safety
/// `cmd` is recording on `device`; the ids track the given live image and buffer.
pub unsafe fn record_readback(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    tracker: &mut BarrierTracker,
    (image_id, image): (ResourceId, &Image),
    (buffer_id, buffer): (ResourceId, &Buffer),
) -> Result<()> {
    tracker.transition(image_id, Access::TransferRead);
    tracker.discard(buffer_id, Access::TransferWrite);
    // SAFETY: per the function's contract.
    unsafe { tracker.record(device, cmd) };
    tracker.use_as(image_id, Access::TransferRead)?;
    tracker.use_as(buffer_id, Access::TransferWrite)?;
    // SAFETY: per the function's contract; the barriers were checked above.
    unsafe {
        device.cmd_copy_image_to_buffer(
            cmd,
            image.raw,
            Access::TransferRead.info().layout,
            buffer.raw,
            &[image.copy_region()],
        );
        tracker.transition(buffer_id, Access::HostRead);
        tracker.record(device, cmd);
    }
    Ok(())
}

/// The f32 values of a host-visible buffer whose GPU writes have completed.
pub fn read_floats(buffer: &Buffer) -> Result<Vec<f32>> {
    Ok(buffer
        .mapped()?
        .chunks_exact(4)
        .map(|b| f32::from_ne_bytes([b[0], b[1], b[2], b[3]]))
        .collect())
}
