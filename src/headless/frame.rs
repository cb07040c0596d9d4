//! One frame of a scene: depth prepass (which writes linear depth too: the chain gets it as
//! its input and records no linearisation), the AO chain (the AO kernels asked for with
//! their denoise), and readback; a batched barrier at every pass boundary and a timestamp
//! scope around every pass. Depth handed in as stored values ([`Frame::render_from_depth`])
//! is linearised by the linearisation pass into the same image.
//!
//! This is the host side the CLI and the tests use: it owns the queue submission and reads
//! the results back. The chain it records is the one an engine records into its own command
//! buffer ([`crate::engine`]). Only what the configuration uses is created: no AO images or
//! pipelines without a method, no blur images or pipelines with a blur radius of 0.

use std::sync::Arc;

use ash::vk;
use glam::{DMat4, DVec3, Mat3, Mat4};
use gpu_allocator::MemoryLocation;

use crate::chain::{
    AoChain, ChainDesc, ChainFrame, ChainInputs, ChainResult, DepthSource, NormalImage,
};
use crate::error::{Error, Result};
use crate::headless::prepass::{
    create_depth_image, create_linear_depth_image, create_normal_image, DepthPrepass,
    PrepassTargets,
};
use crate::headless::Mesh;
use crate::pass_id::PassId;
use crate::pass_id::{PassRecorder, PassTime, PassTimer};
use crate::passes::ao_kernel::KernelCode;
use crate::passes::linear_depth::{
    LinearDepthImages, LinearDepthParams, LinearDepthPass, LINEAR_DEPTH_FORMAT,
};
use crate::passes::Pass;
use crate::settings::method::Method;
use crate::settings::noise::FrameNoise;
use crate::settings::normals::{NormalEncoding, NormalSource};
use crate::settings::{AoSettings, FrameSettings};
use crate::view::depth_error::DepthError;
use crate::view::{check_jitter, Camera, CameraMotion, DepthMapping, Frustum};
use crate::vk::recorder::{check, declare, Use};
use crate::vk::{Access, BarrierTracker, Buffer, Context, Image, ImageDesc, ResourceId, Submitter};

/// What a rendered frame gives back.
#[derive(Debug, Clone)]
pub struct FrameResult {
    /// Linear view depth per pixel, row 0 at the top; 0 where no geometry is seen.
    pub linear_depth: Vec<f32>,
    /// The same over the whole rendered image, guard band included
    /// ([`FrameSettings::render_extent`]): the depth buffer every kernel reads.
    pub rendered_depth: Vec<f32>,
    /// k_A per pixel for each method asked for, in order.
    pub ao: Vec<(Method, Vec<f32>)>,
    /// GPU time of each pass.
    pub pass_times: Vec<PassTime>,
    /// The prepass's geometric normals (view space, unit length; zero where no geometry is
    /// seen) when the settings ask for given normals.
    pub normals: Option<Vec<[f32; 3]>>,
    /// The bent normals (view space, unit length; zero where no geometry is seen) of each
    /// method that has them, in order, when the settings ask for them.
    pub bent_normals: Vec<(Method, Vec<[f32; 3]>)>,
}

/// What [`Frame::render_from_depth`] adds: the R32F image stored values are uploaded into
/// and the linearisation from it into the frame's linear depth.
struct DepthUpload {
    // The pass holds a descriptor pointing at the image: declared first, dropped first.
    linearization: LinearDepthPass,
    image: Image,
}

/// GPU resources for rendering frames of one scene at one size, convention and AO setting.
pub struct Frame {
    ctx: Arc<Context>,
    settings: FrameSettings,
    // The chain and the upload hold descriptors pointing at the images: declared first,
    // dropped first.
    chain: AoChain,
    /// Stored depth values handed in, created on the first [`Frame::render_from_depth`].
    upload: Option<DepthUpload>,
    prepass: DepthPrepass,
    depth: Image,
    /// The linear depth the prepass (or the upload's linearisation) writes, the chain's
    /// input.
    linear: Image,
    /// The prepass's normals, with their readback, for [`NormalSource::Given`].
    normals: Option<(Image, Buffer)>,
    /// The per-frame noise's index ([`FrameNoise::of_frame`]).
    frame_index: u32,
    /// The TAA jitter of the frames rendered from now on, in pixels ([`Frame::set_jitter`]).
    jitter: [f64; 2],
    /// The eye the prepass's vertices are relative to (the first camera's).
    upload_eye: DVec3,
    /// The camera and unjittered frustum of the last frame rendered, for accumulation.
    previous: Option<(Camera, Frustum)>,
    depth_readback: Buffer,
    ao_readbacks: Vec<Buffer>,
    /// For each method, its bent normals' readback when it writes them.
    bent_readbacks: Vec<Option<Buffer>>,
    timer: PassTimer,
    submitter: Submitter,
}

fn readback_buffer(
    ctx: &Arc<Context>,
    name: &str,
    extent: vk::Extent2D,
    texel_bytes: u64,
) -> Result<Buffer> {
    let pixels = u64::from(extent.width) * u64::from(extent.height);
    Buffer::new(
        ctx,
        name,
        pixels * texel_bytes,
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
        Self::with_code(ctx, mesh, settings, ao_settings, KernelCode::for_method)
    }

    /// As [`Self::new`], with `code` choosing what runs in each method's kernel slot (the
    /// measurement kernels of `vkao timing`).
    pub(crate) fn with_code(
        ctx: &Arc<Context>,
        mesh: &Mesh,
        settings: FrameSettings,
        ao_settings: AoSettings,
        code: impl Fn(Method, Option<NormalEncoding>, bool) -> Result<KernelCode>,
    ) -> Result<Frame> {
        settings.validate(ctx)?;
        let extent = settings.render_extent();
        let depth = create_depth_image(ctx, extent, vk::ImageUsageFlags::empty())?;
        // Read back for depth.exr.
        let linear = create_linear_depth_image(ctx, extent, vk::ImageUsageFlags::TRANSFER_SRC)?;
        let normals = if ao_settings.normals == NormalSource::Given {
            let image = create_normal_image(ctx, extent, vk::ImageUsageFlags::TRANSFER_SRC)?;
            // RGBA16F: 8 bytes a texel.
            let readback = readback_buffer(ctx, "normal readback", settings.extent(), 8)?;
            Some((image, readback))
        } else {
            None
        };
        let chain = AoChain::with_code(
            ctx,
            ChainDesc {
                settings: &ao_settings,
                extent,
                // Linear already: the prepass wrote it.
                depth: DepthSource::Linear(linear.view),
                normals: normals.as_ref().map(|(image, _)| NormalImage {
                    view: image.view,
                    encoding: NormalEncoding::Xyz,
                }),
                // The frame reprojects through its own camera's motion.
                motion_vectors: None,
                // What it reads back.
                view: settings.view_rect(),
            },
            code,
        )?;
        let ao_readbacks = ao_settings
            .methods
            .iter()
            .map(|m| {
                let name = format!("{} readback", m.name());
                readback_buffer(ctx, &name, settings.extent(), 2)
            })
            .collect::<Result<Vec<_>>>()?;
        let bent_readbacks = ao_settings
            .methods
            .iter()
            .map(|m| match ao_settings.bent_normals && m.has_bent_normals() {
                // RGBA16F: 8 bytes a texel.
                true => {
                    readback_buffer(ctx, "bent normal readback", settings.extent(), 8).map(Some)
                }
                false => Ok(None),
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Frame {
            ctx: ctx.clone(),
            settings,
            // The prepass (or the depth upload and its linearisation), then the chain's
            // passes.
            timer: PassTimer::new(ctx, 2 + chain.passes().len() as u32)?,
            chain,
            prepass: DepthPrepass::new(
                ctx,
                mesh,
                settings.camera.eye,
                &settings.projection,
                normals.is_some(),
            )?,
            depth,
            linear,
            normals,
            upload: None,
            frame_index: 0,
            jitter: [0.0; 2],
            upload_eye: settings.camera.eye,
            previous: None,
            depth_readback: readback_buffer(
                ctx,
                "linear depth readback",
                settings.render_extent(),
                4,
            )?,
            ao_readbacks,
            bent_readbacks,
            submitter: Submitter::new(ctx)?,
        })
    }

    /// Sets the index that chooses the kernels' sample pattern ([`FrameNoise::of_frame`])
    /// for the frames rendered from now on; 0, the default, is the fixed pattern.
    pub fn set_frame_index(&mut self, index: u32) {
        self.frame_index = index;
    }

    /// Moves the camera for the frames rendered from now on (a camera path); temporal
    /// accumulation reprojects its history through the motion.
    pub fn set_camera(&mut self, camera: Camera) -> Result<()> {
        camera.validate()?;
        self.settings.camera = camera;
        Ok(())
    }

    /// Jitters the view by `pixels` (x right, y down) for the frames rendered from now on,
    /// as a TAA does ([`FrameSettings::jittered`]): the kernels see the jittered depth,
    /// temporal accumulation keeps its history on the unjittered grid
    /// ([`CameraMotion::frustum`]).
    pub fn set_jitter(&mut self, pixels: [f64; 2]) -> Result<()> {
        check_jitter("jitter", pixels.map(|p| p as f32))?;
        self.jitter = pixels;
        Ok(())
    }

    /// Forgets the temporal history (a camera cut): the next frame accumulates from itself.
    pub fn reset_history(&mut self) {
        self.chain.reset_history();
    }

    /// Renders one frame and reads depth and AO back.
    pub fn render(&mut self) -> Result<FrameResult> {
        self.record_and_run(None)
    }

    /// Runs everything after the prepass on a depth buffer given as stored values (one f32
    /// per rendered pixel, guard band included, row 0 at the top), as an engine hands its
    /// own depth in. The values go into an R32F image, where every float is defined (a D32
    /// depth image leaves NaN, infinities and values outside [0, 1] undefined): such values
    /// are background.
    pub fn render_from_depth(&mut self, depth: &[f32]) -> Result<FrameResult> {
        if self.normals.is_some() {
            return Err(Error::invalid(
                "depth buffer",
                "a depth buffer handed in comes without normals: render it with normals from depth",
            ));
        }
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
        if self.upload.is_none() {
            let image = Image::new(
                &self.ctx,
                "stored depth upload",
                ImageDesc {
                    extent,
                    format: LINEAR_DEPTH_FORMAT,
                    usage: vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST,
                    aspect: vk::ImageAspectFlags::COLOR,
                },
            )?;
            let linearization = LinearDepthPass::new(&self.ctx, image.view, self.linear.view)?;
            self.upload = Some(DepthUpload {
                linearization,
                image,
            });
        }
        let upload = Buffer::with_data(
            &self.ctx,
            "depth upload",
            depth,
            vk::BufferUsageFlags::TRANSFER_SRC,
        )?;
        self.record_and_run(Some(&upload))
    }

    /// What this frame's camera gives the prepass and the chain: the view-projection and
    /// view rotation of the prepass, and the chain's per-frame constants (the motion since
    /// the last frame rendered, which this call makes the last).
    fn frame_view(&mut self) -> FrameView {
        let settings = self.settings.jittered(self.jitter);
        let view_rotation = settings.camera.view_rotation();
        // The vertices are relative to the first camera's eye: a camera that moved since
        // sees them shifted by the difference.
        let shift = self.upload_eye - settings.camera.eye;
        let view = if shift == DVec3::ZERO {
            view_rotation
        } else {
            view_rotation * DMat4::from_translation(shift)
        };
        let unjittered = self.settings.frustum();
        let previous_frustum = self.previous.map_or(unjittered, |(_, f)| f);
        let previous_from_current = match self.previous {
            Some((camera, _)) if camera != settings.camera => {
                (camera.view() * settings.camera.view().inverse()).as_mat4()
            }
            _ => Mat4::IDENTITY,
        };
        let motion = CameraMotion {
            previous_from_current,
            frustum: unjittered,
            previous_frustum,
            motion_scale: [0.0; 2],
        };
        self.previous = Some((settings.camera, unjittered));
        let mapping = settings.projection.depth_mapping();
        FrameView {
            view_proj: (settings.render_matrix() * view).as_mat4(),
            rotation: view_rotation.as_mat4(),
            chain: ChainFrame {
                motion,
                mapping,
                frustum: settings.frustum(),
                noise: FrameNoise::of_frame(self.frame_index),
                // The prepass's D32, or stored values handed in as f32: float rounding alone.
                depth_error: DepthError::stored(vk::Format::D32_SFLOAT, &mapping),
                // The prepass writes normals in view space.
                normal_to_view: Mat3::IDENTITY,
                extent: settings.render_extent(),
                // Every frame waits for the last one (Submitter::run).
                earlier_frames_running: false,
            },
            // The view inside the guard band: what every output holds.
            crop: settings.view_rect(),
        }
    }

    fn record_and_run(&mut self, upload: Option<&Buffer>) -> Result<FrameResult> {
        let device = self.ctx.device().clone();
        let view = self.frame_view();
        let mut tracker = BarrierTracker::new();
        let Frame {
            prepass,
            chain,
            timer,
            depth: depth_image,
            linear: linear_image,
            normals: normal_image,
            upload: upload_stage,
            depth_readback,
            ao_readbacks,
            bent_readbacks,
            submitter,
            ..
        } = self;
        submitter.run(|cmd| {
            let mut rec = PassRecorder {
                device: &device,
                cmd,
                tracker: &mut tracker,
                timer,
            };
            // Every block below: `cmd` is recording on this device, outside a render pass;
            // every image and buffer recorded belongs to this frame and outlives the
            // submission, which run() waits on.
            // SAFETY: as just said.
            unsafe { rec.timer.reset(cmd) };
            let normals = normal_image
                .as_ref()
                .map(|(image, _)| (image.track(rec.tracker, "normals", Access::Nothing), image));
            let linear = linear_image.track(rec.tracker, "linear depth", Access::Nothing);
            match (upload, upload_stage.as_ref()) {
                // SAFETY: as above.
                (Some(buffer), Some(stage)) => unsafe {
                    stage.record(&mut rec, buffer, linear, view.chain.mapping)?
                },
                _ => {
                    let id = depth_image.track(rec.tracker, "depth", Access::Nothing);
                    let targets = PrepassTargets {
                        depth: (id, depth_image),
                        linear: (linear, linear_image),
                        normals,
                    };
                    let draw = |cmd, tracker: &mut BarrierTracker| {
                        let (view_proj, rotation) = (view.view_proj, view.rotation);
                        // SAFETY: as above; the targets' ids track their images.
                        unsafe { prepass.record(cmd, tracker, &targets, view_proj, rotation) }
                    };
                    let uses = DepthPrepass::uses(&targets);
                    // SAFETY: as above.
                    unsafe { rec.pass(PassId::Prepass, &uses, draw)? };
                }
            }
            let crop = view.crop;
            let mut readbacks = ao_readbacks.iter().zip(bent_readbacks.iter());
            let read_back = |rec: &mut PassRecorder, result: ChainResult| {
                let (buffer, bent_buffer) = readbacks.next().ok_or_else(|| {
                    Error::Invariant("more AO results than readback buffers".into())
                })?;
                let (device, cmd) = (rec.device, rec.cmd);
                // SAFETY: as above; the result's images are the chain's.
                unsafe {
                    record_readback(
                        device,
                        cmd,
                        rec.tracker,
                        result.id,
                        result.image,
                        buffer,
                        crop,
                    )?;
                    if let (Some((id, image)), Some(buffer)) = (result.bent_normals, bent_buffer) {
                        record_readback(device, cmd, rec.tracker, id, image, buffer, crop)?;
                    }
                }
                Ok(())
            };
            let inputs = ChainInputs {
                view: 0,
                depth: linear,
                normals: normals.map(|(id, _)| id),
                motion_vectors: None,
            };
            // SAFETY: as above; the inputs track the images the chain is bound to.
            unsafe { chain.record(&mut rec, inputs, &view.chain, read_back)? };
            let (device, tracker) = (rec.device, &mut *rec.tracker);
            if let (Some((id, image)), Some((_, buffer))) = (normals, normal_image.as_ref()) {
                // SAFETY: as above.
                unsafe { record_readback(device, cmd, tracker, id, image, buffer, crop)? };
            }
            // The whole depth buffer, guard band included: the view is cropped from it.
            // SAFETY: as above.
            unsafe {
                record_readback(
                    device,
                    cmd,
                    tracker,
                    linear,
                    linear_image,
                    depth_readback,
                    linear_image.rect(),
                )
            }
        })?;
        self.read_results()
    }

    /// The results of the frame just run, from the readback buffers and the timer.
    fn read_results(&self) -> Result<FrameResult> {
        let ao = self
            .chain
            .methods()
            .zip(self.ao_readbacks.iter())
            .map(|(method, buffer)| Ok((method, read_halves(buffer)?)))
            .collect::<Result<Vec<_>>>()?;
        let normals = match &self.normals {
            Some((_, buffer)) => Some(read_half_normals(buffer)?),
            None => None,
        };
        let bent_normals = self
            .chain
            .methods()
            .zip(self.bent_readbacks.iter())
            .filter_map(|(method, buffer)| buffer.as_ref().map(|b| (method, b)))
            .map(|(method, buffer)| Ok((method, read_half_normals(buffer)?)))
            .collect::<Result<Vec<_>>>()?;
        let rendered_depth = read_floats(&self.depth_readback)?;
        let linear_depth = self.settings.crop_to_view(&rendered_depth);
        Ok(FrameResult {
            linear_depth,
            rendered_depth,
            ao,
            pass_times: self.timer.read()?,
            normals,
            bent_normals,
        })
    }
}

/// What one frame's camera gives the prepass and the chain.
struct FrameView {
    /// The prepass's view-projection (of the rendered image, guard band included).
    view_proj: Mat4,
    /// The view's rotation, for the prepass's view-space normals.
    rotation: Mat4,
    /// The chain's per-frame constants.
    chain: ChainFrame,
    /// The view inside the guard band: what every output holds.
    crop: vk::Rect2D,
}

impl DepthUpload {
    /// Records the copy of `buffer` into the upload image and its linearisation into
    /// `linear` (the frame's linear depth).
    ///
    /// # Safety
    /// `rec` records outside a render pass; `buffer` holds the image's values and lives
    /// until the work has finished; `linear` tracks the image the pass was made for.
    unsafe fn record(
        &self,
        rec: &mut PassRecorder,
        buffer: &Buffer,
        linear: ResourceId,
        mapping: DepthMapping,
    ) -> Result<()> {
        let image = &self.image;
        let id = image.track(rec.tracker, "stored depth", Access::Nothing);
        let uses = [Use::overwrite(id, Access::TransferWrite)];
        let device = rec.device;
        let copy = |cmd, _: &mut BarrierTracker| {
            // SAFETY: per the function's contract; the upload's barrier is recorded by `pass`.
            unsafe {
                device.cmd_copy_buffer_to_image(
                    cmd,
                    buffer.raw,
                    image.raw,
                    Access::TransferWrite.info().layout,
                    &[image.copy_region(image.rect())],
                )
            };
            Ok(())
        };
        // SAFETY: per the function's contract.
        unsafe { rec.pass(PassId::DepthUpload, &uses, copy)? };
        let images = LinearDepthImages { depth: id, linear };
        let params = LinearDepthParams {
            extent: image.desc.extent,
            mapping,
        };
        // SAFETY: per the function's contract; the pass was made for these images.
        unsafe {
            self.linearization
                .run(rec, PassId::LinearDepth, &images, &params)
        }
    }
}

/// Copies the `crop` rectangle of an R32F image into a host-visible buffer and makes it
/// visible to the host, with the barriers before and after.
///
/// # Safety
/// `cmd` is recording on `device`; `image` tracks the given live image; the buffer is alive
/// until the work has finished and holds the rectangle.
pub unsafe fn record_readback(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    tracker: &mut BarrierTracker,
    image_id: ResourceId,
    image: &Image,
    buffer: &Buffer,
    crop: vk::Rect2D,
) -> Result<()> {
    let buffer_id = tracker.track_buffer("readback", buffer.raw, Access::Nothing);
    let uses = [
        Use::keep(image_id, Access::TransferRead),
        Use::overwrite(buffer_id, Access::TransferWrite),
    ];
    declare(tracker, &uses);
    // SAFETY: per the function's contract; the copy's accesses are checked first.
    unsafe {
        tracker.record(device, cmd);
        check(tracker, &uses)?;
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

/// The xyz of the RGBA16F texels of a host-visible buffer whose GPU writes have completed.
fn read_half_normals(buffer: &Buffer) -> Result<Vec<[f32; 3]>> {
    let half = |b: &[u8]| half::f16::from_bits(u16::from_ne_bytes([b[0], b[1]])).to_f32();
    Ok(buffer
        .mapped()?
        .chunks_exact(8)
        .map(|t| [half(&t[0..2]), half(&t[2..4]), half(&t[4..6])])
        .collect())
}

/// The f16 values of a host-visible buffer whose GPU writes have completed, as f32.
pub fn read_halves(buffer: &Buffer) -> Result<Vec<f32>> {
    Ok(buffer
        .mapped()?
        .chunks_exact(2)
        .map(|b| half::f16::from_bits(u16::from_ne_bytes([b[0], b[1]])).to_f32())
        .collect())
}

/// The f32 values of a host-visible buffer whose GPU writes have completed.
pub fn read_floats(buffer: &Buffer) -> Result<Vec<f32>> {
    Ok(buffer
        .mapped()?
        .chunks_exact(4)
        .map(|b| f32::from_ne_bytes([b[0], b[1], b[2], b[3]]))
        .collect())
}
