//! The engine-facing API: AO recorded into a host renderer's own command buffer, from its
//! own depth image, into its own output images.
//!
//! ```text
//! Context::from_host(instance, device, physical_device, queue_family, options)   once
//! EngineAo::new(ctx, config, depth, outputs)   once per size (binds the host's views)
//! EngineAo::set_settings(settings)             whenever the settings change
//! EngineAo::record(cmd, &FrameInput)           every frame, between the host's passes
//! EngineAo::record_views(cmd, &[FrameInput])   the same for each eye of a multiview frame
//! EngineAo::last_timings()                     whenever; never waits, no Vulkan call
//! EngineAo::frame_finished()                   optional, once the host knows a frame ran
//! ```
//!
//! # States on entry and exit (in the manner of the HBAO+ and CACAO headers)
//!
//! - **Depth** (`FrameInput::depth_state`): on entry in the layout, after the stage and
//!   access the host states. vkao reads it in compute and on exit leaves it in the same
//!   layout, made available for the same stage and access. Formats: D16_UNORM,
//!   X8_D24_UNORM_PACK32, D24_UNORM_S8_UINT, D32_SFLOAT or D32_SFLOAT_S8_UINT (a view of the
//!   depth aspect only, sampled by the linearisation pass: SAMPLED usage), or R32_SFLOAT
//!   already holding linear view depth: finite values, 0 for background, positive elsewhere
//!   (a colour view; no linearisation pass is created and nothing cleans the values, and
//!   the image needs STORAGE usage: the AO and blur passes read it with `imageLoad`, in
//!   GENERAL layout).
//! - **Outputs**, one per method of `settings.methods`, each the size of the view (the
//!   whole depth image, or `EngineConfig::view` inside it when the host renders a guard
//!   band), holding k_A after the frame ([`OutputWrite`] says how it is written and what
//!   usage and formats that needs). On entry each is in `FrameInput::output_state` (vkao's
//!   write waits for that access); its contents are discarded unless vkao multiplies into
//!   them. On exit each is in `FrameInput::output_final` (layout, and made visible to that
//!   stage and access).
//! - Everything else vkao touches is its own. vkao records barriers for all of it, never
//!   submits, and never waits.
//!
//! # Frames in flight
//!
//! One `EngineAo` per camera (all the eyes of a multiview frame: [`EngineConfig::views`])
//! serves up to [`EngineConfig::frames_in_flight`] frames in flight, recorded in order and submitted in that order to the context's queue: the frame recorded
//! N frames before the one being recorded must have finished (the host waited for its
//! fence), the N - 1 since may still be running. vkao keeps a ring of N timestamp pools (the
//! only thing it reads back); its intermediates and temporal history are shared in order,
//! each frame's first use of an intermediate waiting for the earlier frames' (a barrier in
//! submission order), so accumulation sees every frame, each with the previous frame's
//! motion, exactly as with one frame in flight. The host's images bound at creation are
//! used by every frame (as a renderer's one depth buffer is): their per-frame states are
//! the host's to give. [`EngineAo::set_settings`] destroys nothing, so it may be called at
//! any time. Dropping an `EngineAo` or its [`Context`] is safe once the GPU has finished
//! every command buffer they were recorded into.
//!
//! # Device memory
//!
//! vkao's own images and buffers, image by image, are those of
//! [`crate::chain::plan::Plan::device_bytes`] for the settings: the methods share the
//! intermediates, so they take the same memory for one method or four, but for temporal
//! accumulation's history, two buffers a method.

use std::sync::Arc;

use ash::vk;
use glam::{Mat3, Mat4};

use crate::chain::plan::{ImageBytes, Plan, PlanInputs};
use crate::chain::{
    AoChain, ChainDesc, ChainFrame, ChainInputs, ChainResult, DepthSource, NormalImage,
};
use crate::error::{Error, Result};
use crate::pass_id::PassId;
use crate::pass_id::{PassRecorder, PassTime, PassTimer};
use crate::passes::linear_depth::LINEAR_DEPTH_FORMAT;
use crate::passes::output::{output_shader, Combine, OutputImages, OutputPass};
use crate::passes::temporal::HISTORY_TEXEL_BYTES;
use crate::passes::Pass;
use crate::settings::method::Method;
use crate::settings::noise::FrameNoise;
use crate::settings::normals::NormalEncoding;
use crate::settings::AoSettings;
use crate::view::depth_error::DepthError;
use crate::view::{check_jitter, CameraMotion, ClipDepth, DepthMapping, Frustum};
use crate::vk::recorder::{check, Use};
use crate::vk::{Access, BarrierTracker, Context, ResourceId};

/// A host's image: its handle, a view, and what it was created as.
#[derive(Debug, Clone, Copy)]
pub struct HostImage {
    /// The image (for barriers and copies).
    pub image: vk::Image,
    /// A 2D view of its one level and layer (the depth aspect alone of a depth image). With
    /// several views ([`EngineConfig::views`]) any live view of it: vkao makes each
    /// layer's view itself.
    pub view: vk::ImageView,
    /// Its format.
    pub format: vk::Format,
    /// Its size.
    pub extent: vk::Extent2D,
    /// The usage it was created with, checked against what vkao does with it.
    pub usage: vk::ImageUsageFlags,
}

/// What the host last did with an image (or will do next, for `output_final`).
#[derive(Debug, Clone, Copy)]
pub struct HostState {
    /// The image's layout.
    pub layout: vk::ImageLayout,
    /// The pipeline stages of the access.
    pub stage: vk::PipelineStageFlags2,
    /// The access flags of the access.
    pub access: vk::AccessFlags2,
}

impl HostState {
    fn access(self) -> Access {
        Access::external(self.stage, self.access, self.layout)
    }

    /// Refuses a state that is no state: a layout that no Vulkan version or extension can
    /// define ([`Self::check_layout`]), a stage or access mask with any of its top [`UNDEFINED_TOP_BITS`]
    /// bits set, or an access with no stage to make it in (the spec allows only the
    /// accesses its stages support). These are values a host left uninitialised. Stage and
    /// access bits below those are not checked against a list: every extension adds some.
    fn check(self, what: &str) -> Result<()> {
        let top = !(u64::MAX >> UNDEFINED_TOP_BITS);
        let (stage, access) = (self.stage.as_raw(), self.access.as_raw());
        if stage & top != 0 || access & top != 0 {
            return invalid(format!(
                "FrameInput::{what} has stage mask {stage:#x} and access mask {access:#x}: \
                 no Vulkan version defines bits {} to 63 of either",
                64 - UNDEFINED_TOP_BITS
            ));
        }
        if stage == 0 && access != 0 {
            return invalid(format!(
                "FrameInput::{what} has access mask {access:#x} with no stage (stage mask 0)"
            ));
        }
        self.check_layout(what)
    }

    /// Refuses a layout that discards the image's contents (UNDEFINED, PREINITIALIZED) for
    /// an image vkao reads, or hands back.
    fn check_holds_contents(self, what: &str) -> Result<()> {
        use vk::ImageLayout as L;
        match self.layout {
            L::UNDEFINED | L::PREINITIALIZED => invalid(format!(
                "FrameInput::{what} has layout {:?}, which holds no contents to read or hand back",
                self.layout
            )),
            _ => Ok(()),
        }
    }

    /// Refuses a value that no Vulkan version or extension can define as a layout: the
    /// core values 0 to 8, and an extension's, which Vulkan numbers 1000000000 + 1000 x
    /// (extension - 1) + a small offset. Layouts of extensions vkao does not know
    /// (RENDERING_LOCAL_READ, ATTACHMENT_FEEDBACK_LOOP_OPTIMAL, ...) pass, as masks' bits
    /// do; an uninitialised field does not.
    fn check_layout(self, what: &str) -> Result<()> {
        let raw = self.layout.as_raw();
        let core = (0..=8).contains(&raw);
        let extension = (1_000_000_000..2_000_000_000).contains(&raw) && raw % 1000 < 100;
        match core || extension {
            true => Ok(()),
            false => invalid(format!(
                "FrameInput::{what} has layout {raw}, which is no image layout"
            )),
        }
    }
}

/// The usages of which an image in `layout` must have one, where the layout asks any (the
/// spec's valid usage of a layout transition): SHADER_READ_ONLY_OPTIMAL needs SAMPLED or
/// INPUT_ATTACHMENT, TRANSFER_SRC_OPTIMAL needs TRANSFER_SRC, and so on.
fn usage_for_layout(layout: vk::ImageLayout) -> Option<vk::ImageUsageFlags> {
    use vk::ImageLayout as L;
    use vk::ImageUsageFlags as U;
    let read = U::SAMPLED | U::INPUT_ATTACHMENT;
    Some(match layout {
        L::SHADER_READ_ONLY_OPTIMAL => read,
        L::COLOR_ATTACHMENT_OPTIMAL => U::COLOR_ATTACHMENT,
        L::DEPTH_STENCIL_ATTACHMENT_OPTIMAL
        | L::DEPTH_STENCIL_READ_ONLY_OPTIMAL
        | L::DEPTH_READ_ONLY_STENCIL_ATTACHMENT_OPTIMAL
        | L::DEPTH_ATTACHMENT_STENCIL_READ_ONLY_OPTIMAL
        | L::DEPTH_ATTACHMENT_OPTIMAL
        | L::STENCIL_ATTACHMENT_OPTIMAL => U::DEPTH_STENCIL_ATTACHMENT,
        L::DEPTH_READ_ONLY_OPTIMAL | L::STENCIL_READ_ONLY_OPTIMAL | L::READ_ONLY_OPTIMAL => {
            read | U::DEPTH_STENCIL_ATTACHMENT
        }
        L::ATTACHMENT_OPTIMAL => U::COLOR_ATTACHMENT | U::DEPTH_STENCIL_ATTACHMENT,
        L::TRANSFER_SRC_OPTIMAL => U::TRANSFER_SRC,
        L::TRANSFER_DST_OPTIMAL => U::TRANSFER_DST,
        _ => return None,
    })
}

/// Refuses a state whose layout `image` cannot be in: vkao's barrier from or to it would
/// break the spec (an output handed back in SHADER_READ_ONLY_OPTIMAL without SAMPLED usage
/// gave one engine 1536 validation errors, all in vkao's own barrier).
fn check_layout_usage(what: &str, image: &HostImage, state: HostState, field: &str) -> Result<()> {
    match usage_for_layout(state.layout) {
        Some(needed) if !image.usage.intersects(needed) => invalid(format!(
            "FrameInput::{field} puts the {what} image in {:?}, which needs {needed:?} usage; \
             it was created with {:?}",
            state.layout, image.usage
        )),
        _ => Ok(()),
    }
}

/// How many of the 64 bits of a stage or access mask no Vulkan version defines, with room
/// to spare: ash's header 1.3.281 defines stage bits up to 41 and access bits up to 45, and
/// later headers add a few more (accesses into the low 50s), all below bit 56.
const UNDEFINED_TOP_BITS: u32 = 8;

/// Refuses a host image whose handle or view is VK_NULL_HANDLE.
fn check_handles(what: &str, image: &HostImage) -> Result<()> {
    if image.image == vk::Image::null() || image.view == vk::ImageView::null() {
        return invalid(format!("the {what} image or its view is VK_NULL_HANDLE"));
    }
    Ok(())
}

/// Refuses what no frame can be recorded with: a state that is no state, a matrix to view
/// space that is not finite or flattens normals.
fn check_frame_input(input: &FrameInput) -> Result<()> {
    input.depth_state.check("depth_state")?;
    input.depth_state.check_holds_contents("depth_state")?;
    input.output_state.check("output_state")?;
    input.output_final.check("output_final")?;
    input.output_final.check_holds_contents("output_final")?;
    check_jitter("FrameInput::jitter", input.jitter)?;
    if let Some(normals) = &input.normals {
        normals.state.check("normals.state")?;
        normals.state.check_holds_contents("normals.state")?;
        let det = normals.to_view.determinant();
        if !(normals.to_view.is_finite() && det.abs() > 1e-6) {
            return invalid(format!(
                "FrameInput::normals.to_view must be a finite matrix that keeps directions \
                 apart (its determinant is {det}; the identity for view-space normals)"
            ));
        }
    }
    if let Some(vectors) = &input.motion_vectors {
        vectors.state.check("motion_vectors.state")?;
        vectors.state.check_holds_contents("motion_vectors.state")?;
        if !vectors.scale.iter().all(|s| s.is_finite()) {
            return invalid(format!(
                "FrameInput::motion_vectors.scale must be finite, got {:?}",
                vectors.scale
            ));
        }
    }
    Ok(())
}

/// How vkao writes each output image.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OutputWrite {
    /// A blit from vkao's image (TRANSFER_DST usage; R8_UNORM, R16_SFLOAT or R32_SFLOAT).
    Blit,
    /// A compute pass stores k_A (STORAGE usage; R8_UNORM, R16_SFLOAT or R32_SFLOAT).
    #[default]
    Store,
    /// A compute pass multiplies the value already there by k_A, every channel but alpha
    /// (STORAGE usage; R8_UNORM, R16_SFLOAT, R32_SFLOAT or R16G16B16A16_SFLOAT): AO applied
    /// to a light buffer with no pass of the host's own.
    Multiply,
}

/// What an [`EngineAo`] computes and how it writes it.
#[derive(Debug, Clone)]
pub struct EngineConfig {
    /// The view inside the depth image when the host renders depth with a guard band (the
    /// depth larger than the output); the outputs are this rectangle's size. `None`: the
    /// whole depth image, the size of the outputs.
    pub view: Option<vk::Rect2D>,
    /// The methods (`settings.methods`, one output image each, in order: one linearisation
    /// of the depth serves them all), radius, sample counts, thickness, blur and depth tile.
    pub settings: AoSettings,
    /// How the outputs are written.
    pub output: OutputWrite,
    /// The host's normal image (G-buffer normals), read by hemi, hbao and gtao in place of
    /// normals reconstructed from depth while `settings.normals` is
    /// [`NormalSource::Given`](crate::settings::normals::NormalSource::Given). `None`: normals from
    /// depth only.
    pub normals: Option<NormalsInput>,
    /// The host's motion vectors (for temporal accumulation, `settings.temporal_frames`):
    /// an image the size of the depth with SAMPLED usage and a float or SNORM format whose
    /// texels' xy, times `FrameInput::motion_vectors`'s scale, are the offset in pixels from
    /// each pixel to where its surface was in the previous frame. Accumulation then
    /// reprojects through them (object motion included) instead of the camera's motion.
    /// `None`: through `FrameInput::previous_from_current`.
    pub motion_vectors: Option<HostImage>,
    /// The host's bent-normal image, which receives the bent normals of the first method
    /// that has them (hemi, hbao or gtao) while `settings.bent_normals` is on: each pixel's
    /// cosine-weighted mean open direction, a unit vector in vkao's view space (x right, y
    /// up, z towards the viewer) in xyz, w 0, and zero on background; blurred with the AO.
    /// R16G16B16A16_SFLOAT or R32G32B32A32_SFLOAT, the outputs' size, TRANSFER_DST usage
    /// (vkao blits into it); its states on entry and exit are the outputs'
    /// (`FrameInput::output_state`, `output_final`). Required for `settings.bent_normals`.
    pub bent_normals: Option<HostImage>,
    /// How many frames recorded with this object may be in flight at once, 1 to
    /// [`MAX_FRAMES_IN_FLIGHT`] (the module's "Frames in flight").
    pub frames_in_flight: u32,
    /// How many views each frame has, 1 to [`MAX_VIEWS`]: 2 for the two eyes of a stereo
    /// (multiview) frame. With more than one, the depth image, every output and the
    /// bent-normal image have (at least) that many array layers, view `i` at layer `i`;
    /// vkao makes the 2D view of each layer it needs itself ([`HostImage::view`] is not
    /// read), and [`EngineAo::record_views`] records every view of a frame, in turn,
    /// through one set of intermediates and pipelines; temporal accumulation keeps a
    /// history for each view. Several views take stored depth (a depth format) and
    /// normals reconstructed from it, without motion vectors: each would be one more image
    /// per view for the kernels to bind.
    pub views: u32,
}

/// The most frames in flight an [`EngineAo`] serves.
pub const MAX_FRAMES_IN_FLIGHT: u32 = 8;

/// The most views one [`EngineAo`] records in a frame ([`EngineConfig::views`]).
pub const MAX_VIEWS: u32 = 4;

/// The motion vectors' state and scale in one frame.
#[derive(Debug, Clone, Copy)]
pub struct MotionVectorsFrame {
    /// Their state on entry (and on exit, as for the normals).
    pub state: HostState,
    /// What turns a texel's xy into an offset in pixels to the previous position: the image
    /// size for vectors in UV units, negated for vectors that point from the previous
    /// position to the current one, and a y flip for a y-up convention.
    pub scale: [f32; 2],
}

/// A host's normal image: the size of the depth image, SAMPLED usage, read with an
/// unfiltered fetch at each depth pixel.
#[derive(Debug, Clone, Copy)]
pub struct NormalsInput {
    /// The image (a colour format of `encoding`, [`NormalEncoding::formats`]).
    pub image: HostImage,
    /// How its texels hold normals.
    pub encoding: NormalEncoding,
}

/// The normal image's state and space in one frame.
#[derive(Debug, Clone, Copy)]
pub struct NormalsFrame {
    /// Its state on entry (and on exit): vkao samples it in compute, in the same layout
    /// unless that is not a read layout (then in READ_ONLY_OPTIMAL, or GENERAL without
    /// synchronization2), and hands it back as it came.
    pub state: HostState,
    /// From the normals' space to vkao's view space (x right, y up, z towards the viewer):
    /// the identity for such view-space normals, the view matrix's rotation for world-space
    /// ones, a flip for a y-down view space.
    pub to_view: Mat3,
}

/// What changes every frame.
#[derive(Debug, Clone, Copy)]
pub struct FrameInput {
    /// The host's projection, as its depth was rendered with (column-major, right-handed,
    /// Vulkan depth range; reversed and infinite projections are detected): off-centre
    /// terms (an asymmetric frustum, a TAA's jitter) included, which vkao reconstructs
    /// with ([`Frustum`]). Ignored for linear depth input except for its x and y terms.
    pub projection: Mat4,
    /// Dynamic resolution: the frame's depth fills only the top-left `extent` of the depth
    /// image (the viewport the host rendered it with, which `projection` maps NDC onto),
    /// and vkao writes AO to the top-left `extent` of each output (and of the bent-normal
    /// image); nothing is recreated, no pass reads or runs beyond it, and what lies beyond
    /// it in an output is not kept (but with [`OutputWrite::Multiply`]). From 1 to the depth
    /// image's size on each axis, and only without [`EngineConfig::view`]; a change of it
    /// starts temporal accumulation afresh. `None`: the whole image.
    pub extent: Option<vk::Extent2D>,
    /// The TAA jitter inside `projection`, in pixels of the depth image (x right, y down):
    /// how far it moved the point where the view axis lands ([`Frustum::offset`] times
    /// half the image size, less the unjittered matrix's). A right-handed perspective
    /// matrix (clip w = -z) jittered by adding `2 dx / width` to `projection.z_axis.x` and
    /// `2 dy / height` to `z_axis.y` moves it by `(-dx, -dy)`. Temporal accumulation keeps its
    /// history on the unjittered grid, so that each pixel averages its jittered samples as
    /// the TAA resolves them; the AO itself is computed where the depth was rendered.
    /// `[0, 0]` without a TAA; at most [`crate::view::MAX_JITTER_PIXELS`] on each axis.
    pub jitter: [f32; 2],
    /// The clip-space depth range `projection` maps to: Vulkan's 0 to 1 (the default), or
    /// -1 to 1 under `VK_EXT_depth_clip_control` (`negativeOneToOne`), which the matrix
    /// alone cannot tell.
    pub clip_depth: ClipDepth,
    /// Chooses the frame's sample pattern ([`FrameNoise::of_frame`]): give successive
    /// values (the host's frame counter) so that a temporal filter averages new directions
    /// and steps every frame. 0 every frame is the fixed pattern.
    pub frame_index: u32,
    /// The depth image's state on entry (and on exit).
    pub depth_state: HostState,
    /// Each output's state on entry: what vkao's write must wait for (the host's last read
    /// or write of it). Its contents are kept only for [`OutputWrite::Multiply`].
    pub output_state: HostState,
    /// Where each output must be on exit.
    pub output_final: HostState,
    /// The normal image's state and space, when `EngineConfig::normals` gave one (`None`
    /// then is an error).
    pub normals: Option<NormalsFrame>,
    /// For temporal accumulation (`settings.temporal_frames`): the transform from this
    /// frame's view space to the previous frame's (`previous_view * inverse(view)`; the
    /// identity for a still camera). Read only with accumulation on, and without motion
    /// vectors; then it must be finite and affine (last row 0, 0, 0, 1), or the frame is
    /// refused.
    pub previous_from_current: Mat4,
    /// The motion vectors' state and scale, when `EngineConfig::motion_vectors` gave some
    /// (`None` then is an error).
    pub motion_vectors: Option<MotionVectorsFrame>,
}

/// What an [`EngineAo`] allocates ([`EngineAo::memory_needed`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MemoryNeeds {
    /// Each intermediate image (the temporal histories as one entry) and its bytes.
    pub images: Vec<ImageBytes>,
    /// Their sum: the device-local bytes the object's allocations take.
    pub device_bytes: u64,
}

/// The GPU times of one frame recorded with an [`EngineAo`].
#[derive(Debug, Clone, PartialEq)]
pub struct FrameTimings {
    /// Which frame: 0 for the first [`EngineAo::record`], counting every call since.
    pub frame: u64,
    /// Each pass's time, in the order of [`EngineAo::passes`] when the frame was recorded.
    pub passes: Vec<PassTime>,
}

/// One host output and how it is written.
struct Output {
    image: HostImage,
    /// One for each view (bound to its layer); none for a blit.
    passes: Vec<OutputPass>,
}

impl Output {
    fn combine(&self) -> Option<Combine> {
        self.passes.first().map(OutputPass::combine)
    }
}

/// The 2D views of single layers of the host's images that vkao made for several views,
/// destroyed with it (after the passes bound to them).
struct LayerViews {
    ctx: Arc<Context>,
    views: Vec<vk::ImageView>,
}

impl LayerViews {
    /// A 2D view of `layer` of `image` (its depth aspect alone for a depth format).
    fn make(&mut self, image: &HostImage, layer: u32) -> Result<vk::ImageView> {
        let aspect = match depth_aspect_format(image.format) {
            true => vk::ImageAspectFlags::DEPTH,
            false => vk::ImageAspectFlags::COLOR,
        };
        let info = vk::ImageViewCreateInfo::default()
            .image(image.image)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(image.format)
            .subresource_range(vk::ImageSubresourceRange {
                aspect_mask: aspect,
                base_mip_level: 0,
                level_count: 1,
                base_array_layer: layer,
                layer_count: 1,
            });
        // SAFETY: the image is the host's, alive while this object is (EngineAo::new's
        // contract); the view is destroyed in drop, after everything bound to it.
        let view = unsafe { self.ctx.device().create_image_view(&info, None) }
            .map_err(Error::vk("vkCreateImageView"))?;
        self.views.push(view);
        Ok(view)
    }

    /// The 2D views of `image`'s first `views` layers: its own view for one view, views
    /// made by [`Self::make`] for several.
    fn of(&mut self, image: &HostImage, views: u32) -> Result<Vec<vk::ImageView>> {
        match views {
            1 => Ok(vec![image.view]),
            n => (0..n).map(|layer| self.make(image, layer)).collect(),
        }
    }
}

impl Drop for LayerViews {
    fn drop(&mut self) {
        for &view in &self.views {
            // SAFETY: made by `make` on this device; the passes bound to it were dropped
            // before (EngineAo's field order) and no frame using it is still running
            // (EngineAo's drop contract).
            unsafe { self.ctx.device().destroy_image_view(view, None) };
        }
    }
}

/// AO for one host depth image into one output image per method.
pub struct EngineAo {
    // Output passes hold descriptors of the chain's image: declared first, dropped first.
    outputs: Vec<Output>,
    /// The host's bent-normal image, if it gave one.
    bent_normals: Option<HostImage>,
    chain: AoChain,
    /// The layers' views the output passes and the chain's linearisations are bound to
    /// (with several views): after both, dropped after them.
    _layer_views: LayerViews,
    ctx: Arc<Context>,
    depth: HostImage,
    normals: Option<HostImage>,
    motion_vectors: Option<HostImage>,
    /// One timestamp pool per frame in flight: frame f uses `timers[f % len]`.
    timers: Vec<PassTimer>,
    /// Frames recorded so far.
    recorded: u64,
    /// The latest frame whose times were read.
    timings: Option<FrameTimings>,
    /// Each view's unjittered projection terms in the last frame recorded, for the
    /// accumulation's reprojection.
    last_frustum: Vec<Option<Frustum>>,
}

fn depth_aspect_format(format: vk::Format) -> bool {
    matches!(
        format,
        vk::Format::D16_UNORM
            | vk::Format::X8_D24_UNORM_PACK32
            | vk::Format::D24_UNORM_S8_UINT
            | vk::Format::D32_SFLOAT
            | vk::Format::D32_SFLOAT_S8_UINT
    )
}

/// The aspects a barrier on an image of `format` must name: both of a combined
/// depth-stencil format (vkao does not require separateDepthStencilLayouts).
fn barrier_aspect(format: vk::Format) -> vk::ImageAspectFlags {
    match format {
        vk::Format::D24_UNORM_S8_UINT | vk::Format::D32_SFLOAT_S8_UINT => {
            vk::ImageAspectFlags::DEPTH | vk::ImageAspectFlags::STENCIL
        }
        vk::Format::R32_SFLOAT => vk::ImageAspectFlags::COLOR,
        _ => vk::ImageAspectFlags::DEPTH,
    }
}

fn invalid<T>(message: String) -> Result<T> {
    Err(Error::invalid("engine input", message))
}

/// Checks that the host created `image` with `needed` usage, for `why`.
fn require_usage(
    what: &str,
    image: &HostImage,
    needed: vk::ImageUsageFlags,
    why: &str,
) -> Result<()> {
    if image.usage.contains(needed) {
        return Ok(());
    }
    invalid(format!(
        "the {what} image needs {needed:?} usage ({why}); it has {:?}",
        image.usage
    ))
}

/// The view rectangle inside a depth image of `extent`, checked.
fn view_rect(view: Option<vk::Rect2D>, extent: vk::Extent2D) -> Result<vk::Rect2D> {
    let view = view.unwrap_or(vk::Rect2D {
        offset: vk::Offset2D::default(),
        extent,
    });
    let inside = view.offset.x >= 0
        && view.offset.y >= 0
        && u64::from(view.offset.x as u32) + u64::from(view.extent.width)
            <= u64::from(extent.width)
        && u64::from(view.offset.y as u32) + u64::from(view.extent.height)
            <= u64::from(extent.height);
    if !inside || view.extent.width == 0 || view.extent.height == 0 {
        return invalid("the view rectangle is empty or leaves the depth image".into());
    }
    Ok(view)
}

/// Refuses a view count out of range, and several views with what each view would need
/// an image of its own for in the kernels.
fn check_views(config: &EngineConfig, depth: &HostImage) -> Result<()> {
    let views = config.views;
    if !(1..=MAX_VIEWS).contains(&views) {
        return invalid(format!("views must be 1 to {MAX_VIEWS}, got {views}"));
    }
    if views == 1 {
        return Ok(());
    }
    let refused = [
        (depth.format == LINEAR_DEPTH_FORMAT, "linear depth input"),
        (config.normals.is_some(), "a normal image"),
        (config.motion_vectors.is_some(), "motion vectors"),
    ];
    match refused.iter().find(|(given, _)| *given) {
        Some((_, what)) => invalid(format!(
            "{views} views take stored depth without {what}: the kernels would bind one for \
             each view (record them with one EngineAo each)"
        )),
        None => Ok(()),
    }
}

/// Checks the depth image: a linear one ([`DepthSource::Linear`]) or a stored one the
/// linearisation samples ([`DepthSource::Stored`]).
fn check_depth(depth: &HostImage) -> Result<()> {
    if depth.extent.width == 0 || depth.extent.height == 0 {
        return invalid("the depth image is empty".into());
    }
    if depth.format == LINEAR_DEPTH_FORMAT {
        let why = "linear depth is read with imageLoad";
        return require_usage("depth", depth, vk::ImageUsageFlags::STORAGE, why);
    }
    if !depth_aspect_format(depth.format) {
        return invalid(format!(
            "unsupported depth format {:?} (D16_UNORM, X8_D24_UNORM_PACK32, D24_UNORM_S8_UINT, \
             D32_SFLOAT, D32_SFLOAT_S8_UINT, or R32_SFLOAT holding linear depth)",
            depth.format
        ));
    }
    let why = "the linearisation samples it";
    require_usage("depth", depth, vk::ImageUsageFlags::SAMPLED, why)
}

/// Checks one output against the view and the write: how its pass combines (`None` for a
/// blit).
fn check_output(
    image: &HostImage,
    write: OutputWrite,
    view: vk::Rect2D,
) -> Result<Option<Combine>> {
    if image.extent != view.extent {
        return invalid(format!(
            "output {}x{} differs from the view {}x{}",
            image.extent.width, image.extent.height, view.extent.width, view.extent.height
        ));
    }
    let (combine, formats) = match write {
        OutputWrite::Blit => (None, "R8_UNORM, R16_SFLOAT or R32_SFLOAT"),
        OutputWrite::Store => (Some(Combine::Store), "R8_UNORM, R16_SFLOAT or R32_SFLOAT"),
        OutputWrite::Multiply => (
            Some(Combine::Multiply),
            "R8_UNORM, R16_SFLOAT, R32_SFLOAT or R16G16B16A16_SFLOAT",
        ),
    };
    if output_shader(image.format, combine.unwrap_or(Combine::Store)).is_none() {
        return invalid(format!(
            "unsupported output format {:?} for {write:?} ({formats})",
            image.format
        ));
    }
    match combine {
        None => require_usage(
            "output",
            image,
            vk::ImageUsageFlags::TRANSFER_DST,
            "vkao blits into it",
        )?,
        Some(_) => {
            let why = "vkao writes it from a compute shader";
            require_usage("output", image, vk::ImageUsageFlags::STORAGE, why)?
        }
    }
    Ok(combine)
}

/// Checks the host's bent-normal image: the view's size, a float RGBA format, TRANSFER_DST.
fn check_bent_normal_output(image: &HostImage, view: vk::Rect2D) -> Result<()> {
    if image.extent != view.extent {
        return invalid("the bent-normal image is not the outputs' size".into());
    }
    let formats = [
        vk::Format::R16G16B16A16_SFLOAT,
        vk::Format::R32G32B32A32_SFLOAT,
    ];
    if !formats.contains(&image.format) {
        return invalid(format!(
            "unsupported bent-normal format {:?} (R16G16B16A16_SFLOAT or R32G32B32A32_SFLOAT)",
            image.format
        ));
    }
    let why = "vkao blits into it";
    require_usage("bent-normal", image, vk::ImageUsageFlags::TRANSFER_DST, why)
}

/// Bent normals need an image to go to.
fn check_bent_normals_asked(settings: &AoSettings, has_image: bool) -> Result<()> {
    if settings.bent_normals && !has_image {
        return invalid("settings.bent_normals with no EngineConfig::bent_normals image".into());
    }
    if settings.bent_normals && !settings.methods.iter().any(|m| m.has_bent_normals()) {
        return invalid(
            "settings.bent_normals with no method that computes them (hemi, hbao or gtao): \
             the bent-normal image would never be written"
                .into(),
        );
    }
    Ok(())
}

/// The formats motion vectors may have: float or SNORM, x and y in the first two channels.
const MOTION_VECTOR_FORMATS: [vk::Format; 8] = [
    vk::Format::R16G16_SFLOAT,
    vk::Format::R32G32_SFLOAT,
    vk::Format::R16G16B16A16_SFLOAT,
    vk::Format::R32G32B32A32_SFLOAT,
    vk::Format::R8G8_SNORM,
    vk::Format::R16G16_SNORM,
    vk::Format::R8G8B8A8_SNORM,
    vk::Format::R16G16B16A16_SNORM,
];

/// Refuses an image no device can have (a side of 0 or beyond `maxImageDimension2D`) and
/// outputs that alias each other or the depth: what `vkCreateImage` or a barrier would only
/// fail on later, or a hazard no barrier of one image can order.
fn check_images(
    ctx: &Context,
    config: &EngineConfig,
    depth: &HostImage,
    outputs: &[HostImage],
) -> Result<()> {
    let max = ctx.info().max_image_dimension_2d;
    let vk::Extent2D { width, height } = depth.extent;
    if width == 0 || height == 0 || width > max || height > max {
        return invalid(format!(
            "the depth image is {width}x{height}; each side must be 1 to {max} \
             (maxImageDimension2D)"
        ));
    }
    // Every image in one role only: vkao reads some while it writes others.
    let mut roles = vec![("the depth image".to_string(), depth.image)];
    roles.extend(
        outputs
            .iter()
            .enumerate()
            .map(|(i, o)| (format!("output {i}"), o.image)),
    );
    let optional = [
        (
            "the normal image",
            config.normals.as_ref().map(|n| n.image.image),
        ),
        (
            "the motion-vector image",
            config.motion_vectors.as_ref().map(|m| m.image),
        ),
        (
            "the bent-normal image",
            config.bent_normals.as_ref().map(|b| b.image),
        ),
    ];
    roles.extend(
        optional
            .into_iter()
            .filter_map(|(name, image)| Some((name.to_string(), image?))),
    );
    for (i, (name, image)) in roles.iter().enumerate() {
        if let Some((other, _)) = roles[..i].iter().find(|(_, earlier)| earlier == image) {
            return invalid(format!(
                "{name} is the same image as {other}: each role needs its own image"
            ));
        }
    }
    Ok(())
}

/// Checks the host's normal image: the depth's size, a format of its encoding, SAMPLED.
fn check_normals(normals: &NormalsInput, extent: vk::Extent2D) -> Result<NormalImage> {
    let image = &normals.image;
    if image.extent != extent {
        return invalid(format!(
            "the normal image is {}x{}, the depth {}x{}",
            image.extent.width, image.extent.height, extent.width, extent.height
        ));
    }
    normals.encoding.check_format(image.format)?;
    let why = "the kernels sample it";
    require_usage("normal", image, vk::ImageUsageFlags::SAMPLED, why)?;
    Ok(NormalImage {
        view: image.view,
        encoding: normals.encoding,
    })
}

impl EngineAo {
    /// Creates the passes and intermediates for `depth` and one output per method of
    /// `config.settings.methods`, in that order, binding their views. Formats, sizes and
    /// usage flags are checked here; the rest of the host's side is the caller's to keep
    /// (docs/engine.md has every requirement in one table).
    ///
    /// # Safety
    /// The handles in `depth` and `outputs` (and the config's images) are live objects of
    /// the context's device, each `view` a 2D view of its image's one level and layer (the
    /// depth aspect alone of a depth-stencil image), and the `format`, `extent` and `usage`
    /// they were created with; with several views ([`EngineConfig::views`]) the depth, each
    /// output and the bent-normal image have at least that many array layers (vkao makes
    /// a view of each). They outlive the `EngineAo` and every frame recorded with it.
    pub unsafe fn new(
        ctx: &Arc<Context>,
        config: EngineConfig,
        depth: HostImage,
        outputs: &[HostImage],
    ) -> Result<EngineAo> {
        let settings = &config.settings;
        if settings.methods.is_empty() {
            return invalid("no method to compute (settings.methods is empty)".into());
        }
        if !(1..=MAX_FRAMES_IN_FLIGHT).contains(&config.frames_in_flight) {
            return invalid(format!(
                "frames_in_flight must be 1 to {MAX_FRAMES_IN_FLIGHT}, got {}",
                config.frames_in_flight
            ));
        }
        check_views(&config, &depth)?;
        if outputs.len() != settings.methods.len() {
            return invalid(format!(
                "{} output images for {} methods (one each)",
                outputs.len(),
                settings.methods.len()
            ));
        }
        check_handles("depth", &depth)?;
        for output in outputs {
            check_handles("output", output)?;
        }
        check_images(ctx, &config, &depth, outputs)?;
        let optional = [
            ("normal", config.normals.as_ref().map(|n| &n.image)),
            ("motion vector", config.motion_vectors.as_ref()),
            ("bent-normal", config.bent_normals.as_ref()),
        ];
        for (what, image) in optional {
            image.map(|image| check_handles(what, image)).transpose()?;
        }
        check_depth(&depth)?;
        let view = view_rect(config.view, depth.extent)?;
        let normals = match config.normals {
            Some(normals) => Some(check_normals(&normals, depth.extent)?),
            None => None,
        };
        if let Some(vectors) = &config.motion_vectors {
            if vectors.extent != depth.extent {
                return invalid("the motion vectors are not the depth image's size".into());
            }
            let why = "the accumulation samples them";
            require_usage("motion vector", vectors, vk::ImageUsageFlags::SAMPLED, why)?;
            if !MOTION_VECTOR_FORMATS.contains(&vectors.format) {
                return invalid(format!(
                    "motion vectors of format {:?}: they must be float or SNORM with x and y \
                     first ({MOTION_VECTOR_FORMATS:?})",
                    vectors.format
                ));
            }
        }
        if let Some(bent) = &config.bent_normals {
            check_bent_normal_output(bent, view)?;
        }
        check_bent_normals_asked(settings, config.bent_normals.is_some())?;
        // Everything is checked before anything is created.
        let combines = outputs
            .iter()
            .map(|image| check_output(image, config.output, view))
            .collect::<Result<Vec<_>>>()?;
        let mut layer_views = LayerViews {
            ctx: ctx.clone(),
            views: Vec::new(),
        };
        // Several views: the linearisation reads each layer through a view of its own.
        let depth_views = layer_views.of(&depth, config.views)?;
        let source = match depth.format {
            LINEAR_DEPTH_FORMAT => DepthSource::Linear(depth.view),
            _ => DepthSource::Stored(&depth_views),
        };
        let chain = AoChain::new(
            ctx,
            ChainDesc {
                settings,
                extent: depth.extent,
                depth: source,
                normals,
                motion_vectors: config.motion_vectors.map(|v| v.view),
                view,
            },
        )?;
        let ao_view = chain.result_view().ok_or_else(|| {
            Error::Invariant("an AO chain with methods has no result image".into())
        })?;
        let outputs = outputs
            .iter()
            .zip(combines)
            .map(|(&image, combine)| {
                let Some(c) = combine else {
                    return Ok(Output {
                        image,
                        passes: Vec::new(),
                    });
                };
                let passes = layer_views
                    .of(&image, config.views)?
                    .into_iter()
                    .map(|target| OutputPass::new(ctx, ao_view, target, image.format, c))
                    .collect::<Result<_>>()?;
                Ok(Output { image, passes })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(EngineAo {
            outputs,
            bent_normals: config.bent_normals,
            ctx: ctx.clone(),
            depth,
            normals: config.normals.map(|n| n.image),
            motion_vectors: config.motion_vectors,
            timers: (0..config.frames_in_flight)
                .map(|_| {
                    let passes = Self::most_passes(settings.methods.len()) * config.views;
                    PassTimer::new(ctx, passes)
                })
                .collect::<Result<_>>()?,
            chain,
            _layer_views: layer_views,
            recorded: 0,
            timings: None,
            last_frustum: vec![None; config.views as usize],
        })
    }

    /// What an `EngineAo` of `config` on `depth` will allocate on `ctx`'s device, before
    /// creating it: its intermediate images one by one, by the same plan that records its
    /// frames (so the two cannot disagree). vkao allocates no host-visible memory on a
    /// host's device. Settings changed later keep what earlier ones made: an object that
    /// has had several holds the union of theirs. Checks nothing of `config` beyond what
    /// the sizes need.
    pub fn memory_needed(ctx: &Context, config: &EngineConfig, depth: &HostImage) -> MemoryNeeds {
        let inputs = PlanInputs {
            linearizes: depth.format != LINEAR_DEPTH_FORMAT,
            normals: config.normals.map(|n| n.encoding),
            orthographic: false,
            cpu_device: ctx.info().is_cpu(),
            views: config.views,
        };
        let plan = Plan::new(&config.settings, inputs);
        let images = plan.device_images(depth.extent, HISTORY_TEXEL_BYTES);
        MemoryNeeds {
            device_bytes: images.iter().map(|i| i.bytes).sum(),
            images,
        }
    }

    /// Timer scopes enough for any settings with `methods` methods: the longest plan, with
    /// the output and the bent normals' output after each method.
    fn most_passes(methods: usize) -> u32 {
        Plan::most_passes(methods, 2)
    }

    /// Changes the settings for the frames recorded from now on: radius, counts,
    /// thickness, bias, blur, depth tile, resolution (full or half), the artistic controls
    /// (any value but their default departs from the physical k_A), and the methods
    /// themselves (as many as there are outputs). Nothing is recreated for the size; a pipeline the new settings need is
    /// built on the first change that needs it and kept, so that switching back and forth
    /// costs nothing after that. Frames already recorded keep their own settings (they were
    /// recorded as push constants), so this may be called with frames in flight.
    pub fn set_settings(&mut self, settings: AoSettings) -> Result<()> {
        self.check_settings(&settings)?;
        self.chain.set_settings(&settings)
    }

    /// Builds now everything each of `settings` will need, in both projections (the
    /// orthographic kernels that [`FrameInput::projection`] selects), with this object's
    /// given normals, motion vectors and bent-normal image: after it, neither
    /// [`Self::set_settings`] to any of them nor [`Self::record`] creates a pipeline or an
    /// image ([`Context::pipelines_created`] stays put). The current settings stay. Call it
    /// at load time, or from a loading thread; pipelines are shared by every object on the
    /// context, so a second object with the same settings builds nothing.
    pub fn prepare(&mut self, settings: &[AoSettings]) -> Result<()> {
        for s in settings {
            self.check_settings(s)?;
        }
        for s in settings {
            self.chain.prepare_settings(s)?;
        }
        // The current settings in the other projection too.
        let current = self.chain.settings().clone();
        self.chain.prepare_settings(&current)
    }

    /// Refuses settings this object cannot record (as [`Self::set_settings`] would).
    fn check_settings(&self, settings: &AoSettings) -> Result<()> {
        check_bent_normals_asked(settings, self.bent_normals.is_some())?;
        if settings.methods.len() != self.outputs.len() {
            return invalid(format!(
                "{} methods for {} output images (one each; a new count needs a new EngineAo)",
                settings.methods.len(),
                self.outputs.len()
            ));
        }
        Ok(())
    }

    /// How many frames recorded with this object may be in flight at once
    /// ([`EngineConfig::frames_in_flight`]).
    pub fn frames_in_flight(&self) -> u32 {
        self.timers.len() as u32
    }

    /// The methods recorded, in the order of the outputs.
    pub fn methods(&self) -> &[Method] {
        &self.chain.settings().methods
    }

    /// The settings in use.
    pub fn settings(&self) -> &AoSettings {
        self.chain.settings()
    }

    /// The passes the current settings record, in order.
    pub fn passes(&self) -> Vec<PassId> {
        // The output follows each method's last pass.
        let bent_method = self.bent_normal_method();
        self.chain.plan().passes(|method| {
            let mut passes = vec![PassId::Output];
            if Some(method) == bent_method {
                passes.push(PassId::BentNormalOutput);
            }
            passes
        })
    }

    /// The method whose bent normals go to the host's bent-normal image, if any.
    fn bent_normal_method(&self) -> Option<Method> {
        let settings = self.chain.settings();
        let methods = settings.methods.iter().copied();
        methods
            .filter(|_| settings.bent_normals)
            .find(|m| m.has_bent_normals())
    }

    /// Refuses states that this object's images cannot be in or that lose what it reads:
    /// layouts their usage does not allow (the depth's, each output's and the bent
    /// normals' on entry and exit, the normals' and motion vectors'), and an entry layout of
    /// UNDEFINED or PREINITIALIZED for an output that is multiplied into (its contents are
    /// read).
    fn check_states(&self, input: &FrameInput) -> Result<()> {
        check_layout_usage("depth", &self.depth, input.depth_state, "depth_state")?;
        let multiplies = self
            .outputs
            .iter()
            .any(|o| o.combine() == Some(Combine::Multiply));
        if multiplies {
            input
                .output_state
                .check_holds_contents("output_state (multiplied into)")?;
        }
        let outputs = self.outputs.iter().map(|o| ("output", &o.image));
        let bent = self.bent_normals.iter().map(|image| ("bent-normal", image));
        for (what, image) in outputs.chain(bent) {
            check_layout_usage(what, image, input.output_state, "output_state")?;
            check_layout_usage(what, image, input.output_final, "output_final")?;
        }
        if let (Some(image), Some(frame)) = (&self.normals, &input.normals) {
            check_layout_usage("normal", image, frame.state, "normals.state")?;
        }
        if let (Some(image), Some(frame)) = (&self.motion_vectors, &input.motion_vectors) {
            check_layout_usage("motion vector", image, frame.state, "motion_vectors.state")?;
        }
        Ok(())
    }

    /// Records the frame's AO into `cmd` (see the module docs for the states on entry and
    /// exit). First reads the times of the frame recorded `frames_in_flight` frames before,
    /// which the contract says has finished ([`Self::last_timings`]). For an object of one
    /// view ([`EngineConfig::views`]); [`Self::record_views`] records several.
    ///
    /// # Safety
    /// `cmd` is recording on the context's device, outside any render pass, in the queue
    /// family the context was created with; the host images given to [`EngineAo::new`] are
    /// alive and in the states `input` states; the frame recorded with this `EngineAo`
    /// `frames_in_flight` frames before this one has finished on the GPU (with one frame in
    /// flight: the previous frame), and this frame is submitted after every earlier one, to
    /// the same queue.
    pub unsafe fn record(&mut self, cmd: vk::CommandBuffer, input: &FrameInput) -> Result<()> {
        // SAFETY: the same contract.
        unsafe { self.record_views(cmd, std::slice::from_ref(input)) }
    }

    /// Records every view of a multiview frame into `cmd`, one after the other through the
    /// same intermediates: `inputs[i]` is view `i`'s (its projection, jitter and motion,
    /// and the states of its layer of each image). As many inputs as
    /// [`EngineConfig::views`], all perspective or all orthographic. Each input is checked
    /// before anything is recorded. The timings list each view's passes in turn.
    ///
    /// # Safety
    /// As for [`Self::record`], for every view's layers.
    pub unsafe fn record_views(
        &mut self,
        cmd: vk::CommandBuffer,
        inputs: &[FrameInput],
    ) -> Result<()> {
        if inputs.len() != self.chain.views() {
            return invalid(format!(
                "{} frame inputs for an object of {} views (one each)",
                inputs.len(),
                self.chain.views()
            ));
        }
        let views = inputs
            .iter()
            .enumerate()
            .map(|(i, input)| self.view_frame(input, i))
            .collect::<Result<Vec<_>>>()?;
        let orthographic = views[0].chain.mapping.orthographic;
        if views
            .iter()
            .any(|v| v.chain.mapping.orthographic != orthographic)
        {
            return invalid(
                "the views' projections are not all perspective or all orthographic".into(),
            );
        }
        self.chain.set_projection(orthographic)?;
        let slot = (self.recorded % self.timers.len() as u64) as usize;
        // The frame that last used this slot's timer has finished (the function's
        // contract): its times are read before the pool is reset.
        if let Some(frame) = self.recorded.checked_sub(self.timers.len() as u64) {
            self.read_timings(frame)?;
        }
        let device = self.ctx.device().clone();
        let mut tracker = BarrierTracker::for_context(&self.ctx);
        // Every view's layers are tracked before anything is recorded (a missing input is
        // refused first).
        let hosts = inputs
            .iter()
            .enumerate()
            .map(|(layer, input)| self.track_host_images(&mut tracker, input, layer as u32))
            .collect::<Result<Vec<_>>>()?;
        let bent_method = self.bent_normal_method();
        let mut rec = PassRecorder {
            device: &device,
            cmd,
            tracker: &mut tracker,
            timer: &mut self.timers[slot],
        };
        // SAFETY: per the function's contract, `cmd` is recording outside a render pass.
        unsafe { rec.timer.reset(cmd) };
        for (layer, ((input, view), host)) in inputs.iter().zip(&views).zip(&hosts).enumerate() {
            let targets = ResultTargets {
                outputs: &self.outputs,
                ids: &host.outputs,
                bent: self.bent_normals.zip(host.bent_normals),
                bent_method,
                view: view.rect,
                layer: layer as u32,
            };
            let mut next = 0;
            let write_result = |rec: &mut PassRecorder, result: ChainResult| {
                // SAFETY: the outputs are the host's live images (the function's contract)
                // and the result is the chain's.
                unsafe { targets.write(rec, next, &result)? };
                next += 1;
                Ok(())
            };
            let chain_inputs = ChainInputs {
                view: layer as u32,
                depth: host.depth.id,
                normals: host.normals.map(|n| n.id),
                motion_vectors: host.motion_vectors.map(|m| m.id),
            };
            // SAFETY: per the function's contract; the chain's images live as long as `self`.
            unsafe {
                self.chain
                    .record(&mut rec, chain_inputs, &view.chain, write_result)?
            };
            // SAFETY: as above.
            unsafe { rec.hand_over(&host.hand_back(input.output_final.access())) };
        }
        for (last, view) in self.last_frustum.iter_mut().zip(&views) {
            *last = Some(view.chain.motion.frustum);
        }
        self.recorded += 1;
        Ok(())
    }

    /// One view's frame from its input, checked: the chain's constants and the rectangle
    /// its results are read from.
    fn view_frame(&self, input: &FrameInput, view: usize) -> Result<ViewFrame> {
        check_frame_input(input)?;
        self.check_states(input)?;
        let projection = input.clip_depth.to_zero_to_one(input.projection);
        let (mapping, frustum) = DepthMapping::from_matrix(projection)?;
        let (extent, rect) = self
            .chain
            .frame_area(input.extent.unwrap_or(self.depth.extent))?;
        let unjittered = frustum.unjittered(input.jitter, [extent.width, extent.height]);
        let reprojects = self.chain.settings().temporal_frames > 0 && self.motion_vectors.is_none();
        if reprojects && !CameraMotion::is_rigid(input.previous_from_current) {
            return invalid(
                "FrameInput::previous_from_current is not a finite affine transform (a camera's \
                 motion: its last row must be 0, 0, 0, 1)"
                    .into(),
            );
        }
        let chain = ChainFrame {
            motion: CameraMotion {
                previous_from_current: input.previous_from_current,
                frustum: unjittered,
                previous_frustum: self.last_frustum[view].unwrap_or(unjittered),
                // Set from the tracked image's scale where the object has motion vectors.
                motion_scale: input.motion_vectors.map_or([0.0; 2], |m| m.scale),
            },
            mapping,
            frustum,
            noise: FrameNoise::of_frame(input.frame_index),
            depth_error: if self.depth.format == LINEAR_DEPTH_FORMAT {
                DepthError::linear()
            } else {
                DepthError::stored(self.depth.format, &mapping)
            },
            normal_to_view: input.normals.map_or(Mat3::IDENTITY, |n| n.to_view),
            extent,
            earlier_frames_running: self.timers.len() > 1,
        };
        Ok(ViewFrame { chain, rect })
    }

    /// Tracks the host's images (their `layer`: the view's) in the states `input` gives;
    /// refuses a frame without the normals or motion vectors the object was created with.
    fn track_host_images(
        &self,
        tracker: &mut BarrierTracker,
        input: &FrameInput,
        layer: u32,
    ) -> Result<HostIds> {
        let colour = vk::ImageAspectFlags::COLOR;
        let depth_access = input.depth_state.access();
        let depth = HostId {
            id: tracker.track_image_layer(
                "host depth",
                self.depth.image,
                barrier_aspect(self.depth.format),
                layer,
                depth_access,
            ),
            access: depth_access,
        };
        let normals = track_optional(
            tracker,
            "normals",
            self.normals,
            input.normals.map(|n| n.state),
        )?
        .map(|(id, access)| HostId { id, access });
        let vectors = input.motion_vectors.map(|m| m.state);
        let motion_vectors =
            track_optional(tracker, "motion_vectors", self.motion_vectors, vectors)?
                .map(|(id, access)| HostId { id, access });
        let output = input.output_state.access();
        let bent_normals = self.bent_normals.map(|image| {
            tracker.track_image_layer("host bent normals", image.image, colour, layer, output)
        });
        let outputs = self
            .outputs
            .iter()
            .map(|o| tracker.track_image_layer("host output", o.image.image, colour, layer, output))
            .collect();
        Ok(HostIds {
            depth,
            normals,
            motion_vectors,
            bent_normals,
            outputs,
        })
    }

    /// Forgets the temporal history (after a camera cut): the next frame accumulates from
    /// itself alone. Changes of settings and of projection kind reset it themselves.
    pub fn reset_history(&mut self) {
        self.chain.reset_history();
    }

    /// Tells vkao that the last frame recorded with this `EngineAo` has finished on the GPU,
    /// so that [`Self::last_timings`] gives its times now rather than at the next
    /// [`Self::record`]. Never waits.
    ///
    /// # Safety
    /// The last frame recorded has finished on the GPU (the host waited for its fence, or a
    /// later submission's), or no frame was recorded.
    pub unsafe fn frame_finished(&mut self) -> Result<()> {
        match self.recorded.checked_sub(1) {
            Some(frame) => self.read_timings(frame),
            None => Ok(()),
        }
    }

    /// Reads the times of `frame`, which has finished, unless a later frame's are known.
    fn read_timings(&mut self, frame: u64) -> Result<()> {
        if self.timings.as_ref().is_some_and(|t| t.frame >= frame) {
            return Ok(());
        }
        let timer = &self.timers[(frame % self.timers.len() as u64) as usize];
        // The queries were reset and written by that frame's command buffer, which has
        // finished: reading them is defined.
        if let Some(passes) = timer.try_read()? {
            self.timings = Some(FrameTimings { frame, passes });
        }
        Ok(())
    }

    /// The times of the latest frame known to have finished: the one `frames_in_flight`
    /// frames before the last [`Self::record`] (the contract of `record` says it had
    /// finished), or the last one after [`Self::frame_finished`]. `None` until then; never
    /// waits and makes no Vulkan call.
    pub fn last_timings(&self) -> Option<&FrameTimings> {
        self.timings.as_ref()
    }
}

/// Tracks an optional host image, the `field` of [`FrameInput`] stating its `state`: when
/// the object has it and the frame states it (the object having it and the frame not is an
/// error).
fn track_optional(
    tracker: &mut BarrierTracker,
    field: &str,
    image: Option<HostImage>,
    state: Option<HostState>,
) -> Result<Option<(ResourceId, Access)>> {
    match (image, state) {
        (Some(image), Some(state)) => {
            let access = state.access();
            let name = format!("host {}", field.replace('_', " "));
            let colour = vk::ImageAspectFlags::COLOR;
            let id = tracker.track_image(&name, image.image, colour, access);
            Ok(Some((id, access)))
        }
        (Some(_), None) => invalid(format!("FrameInput::{field} is missing for its image")),
        (None, _) => Ok(None),
    }
}

/// An image with its tracker id in this frame.
#[derive(Debug, Clone, Copy)]
struct TrackedImage {
    id: ResourceId,
    image: vk::Image,
}

/// A host image's tracker id this frame, and the access it came in with.
#[derive(Debug, Clone, Copy)]
struct HostId {
    id: ResourceId,
    access: Access,
}

/// One view of a frame: the chain's constants, and the rectangle of its results the
/// outputs receive.
struct ViewFrame {
    chain: ChainFrame,
    rect: vk::Rect2D,
}

/// The host's images, tracked for one frame.
struct HostIds {
    depth: HostId,
    normals: Option<HostId>,
    motion_vectors: Option<HostId>,
    bent_normals: Option<ResourceId>,
    outputs: Vec<ResourceId>,
}

impl HostIds {
    /// What hands the host's images back: the outputs (and bent normals) in `output_final`,
    /// depth, normals and motion vectors as they came.
    fn hand_back(&self, output_final: Access) -> Vec<Use> {
        let outputs = self.outputs.iter().chain(&self.bent_normals);
        let mut uses: Vec<Use> = outputs.map(|&id| Use::keep(id, output_final)).collect();
        uses.push(Use::keep(self.depth.id, self.depth.access));
        let normals = self.normals.map(|n| (n.id, n.access));
        let vectors = self.motion_vectors.map(|m| (m.id, m.access));
        for (id, access) in normals.into_iter().chain(vectors) {
            uses.push(Use::keep(id, access));
        }
        uses
    }
}

/// Where each method's result goes: its output (through its pass, or a blit), and for the
/// method whose bent normals the host takes, the bent-normal image.
struct ResultTargets<'a> {
    outputs: &'a [Output],
    ids: &'a [ResourceId],
    bent: Option<(HostImage, ResourceId)>,
    bent_method: Option<Method>,
    view: vk::Rect2D,
    /// The host images' layer the view writes.
    layer: u32,
}

impl ResultTargets<'_> {
    /// Writes `result` into output `index` (and the bent normals, for their method).
    ///
    /// # Safety
    /// `rec` records outside a render pass; the host's images and the result's are alive
    /// until the work has finished, and the ids track them.
    unsafe fn write(
        &self,
        rec: &mut PassRecorder,
        index: usize,
        result: &ChainResult,
    ) -> Result<()> {
        let (output, &target) = self
            .outputs
            .get(index)
            .zip(self.ids.get(index))
            .ok_or_else(|| Error::Invariant("more results than outputs".into()))?;
        match output.passes.get(self.layer as usize) {
            Some(pass) => {
                let images = OutputImages {
                    ao: result.id,
                    target,
                };
                // SAFETY: per the function's contract.
                unsafe { pass.run(rec, PassId::Output, &images, &self.view)? }
            }
            None => {
                // Into the host's output format (a blit converts R16F to R8 or R32F).
                let from = TrackedImage {
                    id: result.id,
                    image: result.image.raw,
                };
                let to = TrackedImage {
                    id: target,
                    image: output.image.image,
                };
                // SAFETY: per the function's contract.
                unsafe { blit_view(rec, PassId::Output, from, to, (self.view, self.layer))? }
            }
        }
        match (result.bent_normals, self.bent) {
            (Some((id, image)), Some((host, host_id)))
                if Some(result.method) == self.bent_method =>
            {
                let from = TrackedImage {
                    id,
                    image: image.raw,
                };
                let to = TrackedImage {
                    id: host_id,
                    image: host.image,
                };
                let at = (self.view, self.layer);
                // SAFETY: per the function's contract.
                unsafe { blit_view(rec, PassId::BentNormalOutput, from, to, at) }
            }
            _ => Ok(()),
        }
    }
}

/// Records `pass`: a blit of `view`'s rectangle of vkao's image `from` onto the top-left
/// corner of `layer` of the host's image `to`, after their barriers.
///
/// # Safety
/// `rec` records outside a render pass; both images are alive until the work has finished
/// and the ids track them.
unsafe fn blit_view(
    rec: &mut PassRecorder,
    pass: PassId,
    from: TrackedImage,
    to: TrackedImage,
    (view, layer): (vk::Rect2D, u32),
) -> Result<()> {
    let uses = [
        Use::keep(from.id, Access::TransferRead),
        Use::overwrite(to.id, Access::TransferWrite),
    ];
    let regions = [blit_region(view, layer)];
    let info = vk::BlitImageInfo2::default()
        .src_image(from.image)
        .src_image_layout(Access::TransferRead.info().layout)
        .dst_image(to.image)
        .dst_image_layout(Access::TransferWrite.info().layout)
        .regions(&regions)
        .filter(vk::Filter::NEAREST);
    let device = rec.device.clone();
    // SAFETY: per the function's contract; `check` confirms the barriers before the blit.
    unsafe {
        rec.pass(pass, &uses, |cmd, tracker| {
            check(tracker, &uses)?;
            device.cmd_blit_image2(cmd, &info);
            Ok(())
        })
    }
}

/// The blit of `view`'s rectangle of vkao's image onto the top-left corner of the output's
/// `layer`.
fn blit_region(view: vk::Rect2D, layer: u32) -> vk::ImageBlit2<'static> {
    let corner = |x: i32, y: i32, z: i32| vk::Offset3D { x, y, z };
    let (w, h) = (view.extent.width as i32, view.extent.height as i32);
    let (x0, y0) = (view.offset.x, view.offset.y);
    let layers = vk::ImageSubresourceLayers {
        aspect_mask: vk::ImageAspectFlags::COLOR,
        mip_level: 0,
        base_array_layer: 0,
        layer_count: 1,
    };
    vk::ImageBlit2::default()
        .src_subresource(layers)
        .src_offsets([corner(x0, y0, 0), corner(x0 + w, y0 + h, 1)])
        .dst_subresource(vk::ImageSubresourceLayers {
            base_array_layer: layer,
            ..layers
        })
        .dst_offsets([corner(0, 0, 0), corner(w, h, 1)])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input() -> FrameInput {
        let state = HostState {
            layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            stage: vk::PipelineStageFlags2::FRAGMENT_SHADER,
            access: vk::AccessFlags2::SHADER_SAMPLED_READ,
        };
        FrameInput {
            projection: Mat4::IDENTITY,
            clip_depth: ClipDepth::ZeroToOne,
            jitter: [0.0; 2],
            extent: None,
            frame_index: 0,
            depth_state: state,
            output_state: state,
            output_final: state,
            previous_from_current: Mat4::IDENTITY,
            motion_vectors: None,
            normals: None,
        }
    }

    #[test]
    fn layouts_of_any_extension_pass_and_garbage_does_not() {
        use vk::ImageLayout as L;
        let state = |layout| HostState {
            layout,
            stage: vk::PipelineStageFlags2::ALL_COMMANDS,
            access: vk::AccessFlags2::NONE,
        };
        for fine in [
            L::UNDEFINED,
            L::PREINITIALIZED,
            L::PRESENT_SRC_KHR,
            L::SHARED_PRESENT_KHR,
            L::ATTACHMENT_FEEDBACK_LOOP_OPTIMAL_EXT,
            L::from_raw(1_000_232_000), // RENDERING_LOCAL_READ (Vulkan 1.4)
        ] {
            assert!(state(fine).check_layout("depth_state").is_ok(), "{fine:?}");
        }
        for garbage in [9, -1, 999_999_999, 1_000_000_500, 0x7fff_0000, i32::MIN] {
            assert!(state(L::from_raw(garbage))
                .check_layout("depth_state")
                .is_err());
        }
    }

    #[test]
    fn each_layout_asks_the_usage_its_transitions_need() {
        use vk::ImageLayout as L;
        use vk::ImageUsageFlags as U;
        assert_eq!(
            usage_for_layout(L::SHADER_READ_ONLY_OPTIMAL),
            Some(U::SAMPLED | U::INPUT_ATTACHMENT)
        );
        assert_eq!(
            usage_for_layout(L::TRANSFER_SRC_OPTIMAL),
            Some(U::TRANSFER_SRC)
        );
        assert_eq!(
            usage_for_layout(L::DEPTH_READ_ONLY_OPTIMAL),
            Some(U::SAMPLED | U::INPUT_ATTACHMENT | U::DEPTH_STENCIL_ATTACHMENT)
        );
        for free in [L::UNDEFINED, L::GENERAL, L::PRESENT_SRC_KHR] {
            assert_eq!(usage_for_layout(free), None, "{free:?}");
        }
    }

    #[test]
    fn a_frame_input_with_no_layout_or_a_flattening_normal_matrix_is_refused() {
        assert!(check_frame_input(&input()).is_ok());
        let garbage = HostState {
            layout: vk::ImageLayout::from_raw(0x7fff_0000),
            ..input().output_state
        };
        let refused = check_frame_input(&FrameInput {
            output_final: garbage,
            ..input()
        });
        let message = refused.unwrap_err().to_string();
        assert!(
            message.contains("FrameInput::output_final has layout 2147418112"),
            "{message}"
        );
        for to_view in [
            Mat3::ZERO,
            Mat3::from_diagonal(glam::Vec3::new(1.0, 1.0, f32::NAN)),
        ] {
            let normals = NormalsFrame {
                state: input().depth_state,
                to_view,
            };
            let refused = check_frame_input(&FrameInput {
                normals: Some(normals),
                ..input()
            });
            let message = refused.unwrap_err().to_string();
            assert!(
                message.contains("normals.to_view must be a finite matrix"),
                "{message}"
            );
        }
        // A mask with bits no Vulkan defines, or an access with no stage.
        let state = input().depth_state;
        let masks = [
            (state.stage.as_raw() | 1 << 60, state.access.as_raw()),
            (state.stage.as_raw(), 0xdead_beef_dead_beef),
            (0, vk::AccessFlags2::SHADER_SAMPLED_READ.as_raw()),
        ];
        for (stage, access) in masks {
            let garbage = HostState {
                stage: vk::PipelineStageFlags2::from_raw(stage),
                access: vk::AccessFlags2::from_raw(access),
                ..state
            };
            let refused = check_frame_input(&FrameInput {
                depth_state: garbage,
                ..input()
            });
            let message = refused.unwrap_err().to_string();
            assert!(
                message.contains("FrameInput::depth_state has "),
                "{message}"
            );
            assert!(message.contains(&format!("{access:#x}")), "{message}");
        }
        // States that hold no contents, where contents are read or handed back.
        for layout in [vk::ImageLayout::UNDEFINED, vk::ImageLayout::PREINITIALIZED] {
            let discarded = HostState { layout, ..state };
            for (field, input) in [
                (
                    "depth_state",
                    FrameInput {
                        depth_state: discarded,
                        ..input()
                    },
                ),
                (
                    "output_final",
                    FrameInput {
                        output_final: discarded,
                        ..input()
                    },
                ),
            ] {
                let message = check_frame_input(&input).unwrap_err().to_string();
                assert!(
                    message.contains(&format!("FrameInput::{field} has layout {layout:?}")),
                    "{message}"
                );
            }
            // An output vkao overwrites may come in with no contents.
            assert!(check_frame_input(&FrameInput {
                output_state: discarded,
                ..input()
            })
            .is_ok());
        }
        let nan_scale = MotionVectorsFrame {
            state,
            scale: [1.0, f32::NAN],
        };
        let message = check_frame_input(&FrameInput {
            motion_vectors: Some(nan_scale),
            ..input()
        })
        .unwrap_err()
        .to_string();
        assert!(
            message.contains("motion_vectors.scale must be finite"),
            "{message}"
        );
        // A TAA jitter is sub-pixel; more, or not a number, is a mistake.
        for jitter in [[1.5, 0.0], [0.0, -2.0], [f32::NAN, 0.0]] {
            let message = check_frame_input(&FrameInput { jitter, ..input() })
                .unwrap_err()
                .to_string();
            assert!(message.contains("FrameInput::jitter"), "{message}");
        }
        assert!(check_frame_input(&FrameInput {
            jitter: [0.5, -1.0],
            ..input()
        })
        .is_ok());
        // Bits of today's extensions pass, and NONE with no access.
        for (stage, access) in [
            (1 << 41, 1 << 45),
            (0, 0),
            (vk::PipelineStageFlags2::ALL_COMMANDS.as_raw(), 0),
        ] {
            let fine = HostState {
                stage: vk::PipelineStageFlags2::from_raw(stage),
                access: vk::AccessFlags2::from_raw(access),
                ..state
            };
            assert!(check_frame_input(&FrameInput {
                depth_state: fine,
                ..input()
            })
            .is_ok());
        }
        let rotated = NormalsFrame {
            state: input().depth_state,
            to_view: Mat3::from_rotation_y(0.5),
        };
        assert!(check_frame_input(&FrameInput {
            normals: Some(rotated),
            ..input()
        })
        .is_ok());
    }
}
