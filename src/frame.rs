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
use crate::passes::ao_kernel::{AoConstants, AoKernel};
use crate::passes::blur::{BilateralBlur, BlurAxis, BlurResources};
use crate::passes::linear_depth::{LinearDepthPass, LINEAR_DEPTH_FORMAT};
use crate::passes::prepass::{create_depth_image, DepthPrepass};
use crate::scene::Mesh;
pub use crate::settings::{AoSettings, FrameSettings};
use crate::vk::{
    Access, BarrierTracker, Buffer, Context, Image, ImageDesc, PassTime, ResourceId, Submitter,
    Timer,
};

/// The format of every AO image.
pub const AO_FORMAT: vk::Format = vk::Format::R32_SFLOAT;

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
    kernels: Vec<AoKernel>,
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

/// An R32F image the compute passes write (plus `usage`).
pub(crate) fn storage_image(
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
    /// Creates everything the frame needs (and nothing more) for `mesh` seen as `settings`
    /// says, with the AO methods of `ao_settings`.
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
        let extent = settings.render_extent();
        // TRANSFER_DST: render_from_depth() uploads a depth buffer instead of rasterising.
        let depth = create_depth_image(ctx, extent, vk::ImageUsageFlags::TRANSFER_DST)?;
        // Written by the linearisation pass, read by the AO passes as a storage image too.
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
        let ao = Self::create_ao_stage(ctx, &ao_settings, &settings, &linear)?;
        Ok(Frame {
            ctx: ctx.clone(),
            settings,
            ao,
            linearize: LinearDepthPass::new(ctx, depth.view, linear.view)?,
            prepass: DepthPrepass::new(ctx, mesh, settings.camera.eye, &settings.projection)?,
            depth,
            linear,
            depth_readback: readback_buffer(ctx, "linear depth readback", settings.extent())?,
            timer: Timer::new(ctx, 2 + 3 * ao_settings.methods.len() as u32)?,
            submitter: Submitter::new(ctx)?,
            ao_settings,
        })
    }

    fn create_ao_stage(
        ctx: &Arc<Context>,
        ao: &AoSettings,
        settings: &FrameSettings,
        linear: &Image,
    ) -> Result<Option<AoStage>> {
        if ao.methods.is_empty() {
            return Ok(None);
        }
        let extent = settings.render_extent();
        let blurred = ao.blur_radius > 0;
        // Blurred, the raw AO is only read by the blur (as a storage image); otherwise it is
        // the result, copied out.
        let raw_usage = if blurred {
            vk::ImageUsageFlags::empty()
        } else {
            vk::ImageUsageFlags::TRANSFER_SRC
        };
        let raw = storage_image(ctx, "ao", extent, raw_usage)?;
        let blur = if blurred {
            let temporary = storage_image(
                ctx,
                "ao blur temporary",
                extent,
                vk::ImageUsageFlags::empty(),
            )?;
            let output =
                storage_image(ctx, "ao blurred", extent, vk::ImageUsageFlags::TRANSFER_SRC)?;
            let blur = BilateralBlur::new(
                ctx,
                ao.blur_radius,
                ao.tile.enabled,
                linear.view,
                raw.view,
                temporary.view,
                output.view,
            )?;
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
            .map(|&method| AoKernel::new(ctx, (method, ao.variant), ao.tile, linear.view, raw.view))
            .collect::<Result<Vec<_>>>()?;
        let readbacks = ao
            .methods
            .iter()
            .map(|m| readback_buffer(ctx, &format!("{} readback", m.name()), settings.extent()))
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
        self.record_and_run(None)
    }

    /// Runs everything after the prepass on a depth buffer given as stored values (one f32
    /// per rendered pixel, guard band included, row 0 at the top), as an engine hands its
    /// own depth in. Values that are not finite or lie outside [0, 1] are background.
    pub fn render_from_depth(&mut self, depth: &[f32]) -> Result<FrameResult> {
        let extent = self.settings.render_extent();
        let pixels = extent.width as usize * extent.height as usize;
        if depth.len() != pixels {
            return Err(Error::invalid(
                "depth buffer",
                format!(
                    "{} values for a {}x{} depth buffer",
                    depth.len(),
                    extent.width,
                    extent.height
                ),
            ));
        }
        let upload = Buffer::with_data(
            &self.ctx,
            "depth upload",
            depth,
            vk::BufferUsageFlags::TRANSFER_SRC,
        )?;
        self.record_and_run(Some(&upload))
    }

    fn record_and_run(&mut self, upload: Option<&Buffer>) -> Result<FrameResult> {
        let device = self.ctx.device().clone();
        let settings = self.settings;
        let extent = settings.render_extent();
        let mapping = settings.projection.depth_mapping();
        let view_proj = (settings.render_matrix() * settings.camera.view_rotation()).as_mat4();
        // The view inside the guard band: what every output holds.
        let crop = vk::Rect2D {
            offset: vk::Offset2D {
                x: settings.guard_band as i32,
                y: settings.guard_band as i32,
            },
            extent: settings.extent(),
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
            ao_settings,
            linear: linear_image,
            depth: depth_image,
            depth_readback: depth_readback_buffer,
            submitter,
            ..
        } = self;
        submitter.run(|cmd| {
            let mut rec = Recorder {
                device: &device,
                cmd,
                tracker: &mut tracker,
                timer,
            };
            // SAFETY: `cmd` is recording on this device; every image and buffer recorded
            // here belongs to this frame and outlives the submission, which run() waits on.
            unsafe {
                rec.timer.reset(cmd);
                match upload {
                    None => {
                        rec.tracker.discard(depth, Access::DepthAttachmentWrite);
                        rec.timed("prepass", |cmd, tracker| {
                            prepass.record(cmd, tracker, depth, depth_image, view_proj)
                        })?;
                    }
                    Some(buffer) => {
                        rec.tracker.discard(depth, Access::TransferWrite);
                        rec.timed("depth_upload", |cmd, tracker| {
                            tracker.use_as(depth, Access::TransferWrite)?;
                            device.cmd_copy_buffer_to_image(
                                cmd,
                                buffer.raw,
                                depth_image.raw,
                                Access::TransferWrite.info().layout,
                                &[depth_image.copy_region(depth_image.rect())],
                            );
                            Ok(())
                        })?;
                    }
                }
                rec.tracker.transition(depth, Access::ComputeSampledRead);
                rec.tracker.discard(linear, Access::ComputeStorageWrite);
                rec.timed("linear_depth", |cmd, tracker| {
                    linearize.record(cmd, tracker, (depth, linear), extent, mapping)
                })?;
                rec.readback(
                    (linear, linear_image),
                    (depth_readback, depth_readback_buffer),
                    crop,
                )?;
                if let Some(ao) = ao.as_ref() {
                    rec.ao_methods(ao, ao_settings, &settings, linear, crop)?;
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

/// What recording a frame needs at hand.
pub(crate) struct Recorder<'a> {
    pub(crate) device: &'a ash::Device,
    pub(crate) cmd: vk::CommandBuffer,
    pub(crate) tracker: &'a mut BarrierTracker,
    pub(crate) timer: &'a mut Timer,
}

impl Recorder<'_> {
    /// One timed pass: the barriers of the transitions declared so far, then `record`.
    ///
    /// # Safety
    /// As for the recording in [`Frame::render`].
    pub(crate) unsafe fn timed(
        &mut self,
        name: &str,
        record: impl FnOnce(vk::CommandBuffer, &mut BarrierTracker) -> Result<()>,
    ) -> Result<()> {
        // SAFETY: per the function's contract.
        unsafe {
            let scope = self.timer.begin(self.cmd, name)?;
            self.tracker.record(self.device, self.cmd);
            record(self.cmd, self.tracker)?;
            self.timer.end(self.cmd, scope);
        }
        Ok(())
    }

    /// One method's kernel into `raw`, then its blur if any, each timed under its own name
    /// (`METHOD`, `METHOD.blur_h`, `METHOD.blur_v`); returns the id of the image holding the
    /// result.
    ///
    /// # Safety
    /// As for the recording in [`Frame::render`]; the ids track the images the kernel and
    /// blur were created with, of `extent`.
    pub(crate) unsafe fn kernel_and_blur(
        &mut self,
        kernel: &AoKernel,
        (linear, raw): (ResourceId, ResourceId),
        blur: Option<(&BilateralBlur, &BlurResources)>,
        constants: &AoConstants,
        extent: vk::Extent2D,
    ) -> Result<ResourceId> {
        let name = kernel.method().name();
        self.tracker.transition(linear, Access::ComputeStorageRead);
        self.tracker.discard(raw, Access::ComputeStorageWrite);
        // SAFETY: per the function's contract (for this and the block below).
        unsafe {
            self.timed(name, |cmd, tracker| {
                kernel.record(cmd, tracker, (linear, raw), constants)
            })?;
        }
        let Some((passes, ids)) = blur else {
            return Ok(raw);
        };
        for (axis, suffix) in [
            (BlurAxis::Horizontal, "blur_h"),
            (BlurAxis::Vertical, "blur_v"),
        ] {
            let (reads, write) = BilateralBlur::accesses(axis, ids);
            for read in reads {
                self.tracker.transition(read, Access::ComputeStorageRead);
            }
            self.tracker.discard(write, Access::ComputeStorageWrite);
            unsafe {
                self.timed(&format!("{name}.{suffix}"), |cmd, tracker| {
                    passes.record(cmd, tracker, axis, ids, extent, constants.radius)
                })?;
            }
        }
        Ok(ids.output)
    }

    /// # Safety
    /// As for [`record_readback`].
    unsafe fn readback(
        &mut self,
        image: (ResourceId, &Image),
        buffer: (ResourceId, &Buffer),
        crop: vk::Rect2D,
    ) -> Result<()> {
        // SAFETY: per the function's contract.
        unsafe { record_readback(self.device, self.cmd, self.tracker, image, buffer, crop) }
    }

    /// Every AO method in turn: kernel, blur (if any), readback. The AO images are reused
    /// from one method to the next, with the barriers that reuse needs.
    ///
    /// # Safety
    /// As for the recording in [`Frame::render`].
    unsafe fn ao_methods(
        &mut self,
        ao: &AoStage,
        ao_settings: &AoSettings,
        settings: &FrameSettings,
        linear: ResourceId,
        crop: vk::Rect2D,
    ) -> Result<()> {
        let extent = settings.render_extent();
        let raw = ao.raw.track(self.tracker, "ao", Access::Nothing);
        let blur_ids = ao.blur.as_ref().map(|stage| BlurResources {
            linear_depth: linear,
            input: raw,
            temporary: stage
                .temporary
                .track(self.tracker, "ao blur temporary", Access::Nothing),
            output: stage
                .output
                .track(self.tracker, "ao blurred", Access::Nothing),
        });
        for (kernel, buffer) in ao.kernels.iter().zip(&ao.readbacks) {
            let method = kernel.method();
            let constants = ao_settings.constants(method, settings);
            let blur = ao.blur.as_ref().zip(blur_ids.as_ref());
            // SAFETY: per the function's contract (for this and the block below).
            let result_id = unsafe {
                self.kernel_and_blur(
                    kernel,
                    (linear, raw),
                    blur.map(|(stage, ids)| (&stage.blur, ids)),
                    &constants,
                    extent,
                )?
            };
            let result = match blur {
                Some((stage, _)) => (result_id, &stage.output),
                None => (result_id, &ao.raw),
            };
            let name = format!("{} readback", method.name());
            let readback = self
                .tracker
                .track_buffer(&name, buffer.raw, Access::Nothing);
            unsafe { self.readback(result, (readback, buffer), crop)? };
        }
        Ok(())
    }
}

/// Copies the `crop` rectangle of an R32F image into a host-visible buffer and makes it
/// visible to the host, with the barriers before and after.
///
/// # Safety
/// `cmd` is recording on `device`; the ids track the given live image and buffer; the
/// buffer holds the rectangle.
pub unsafe fn record_readback(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    tracker: &mut BarrierTracker,
    (image_id, image): (ResourceId, &Image),
    (buffer_id, buffer): (ResourceId, &Buffer),
    crop: vk::Rect2D,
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
            &[image.copy_region(crop)],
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
