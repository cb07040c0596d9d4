//! The engine-facing API: AO recorded into a host renderer's own command buffer, from its
//! own depth image, into its own output image.
//!
//! ```text
//! Context::from_host(instance, device, physical_device, queue_family)   once
//! EngineAo::new(ctx, config, depth, output)     once per size (binds the host's views)
//! EngineAo::record(cmd, &FrameInput)            every frame, between the host's passes
//! EngineAo::last_timings()                      whenever; never waits, no Vulkan call
//! EngineAo::frame_finished()                    optional, once the host knows a frame ran
//! ```
//!
//! # States on entry and exit (in the manner of the HBAO+ and CACAO headers)
//!
//! - **Depth** (`FrameInput::depth_state`): on entry in the layout, after the stage and
//!   access the host states. vkao reads it in compute and on exit leaves it in the same
//!   layout, made available for the same stage and access. Formats: D16_UNORM,
//!   X8_D24_UNORM_PACK32, D24_UNORM_S8_UINT, D32_SFLOAT or D32_SFLOAT_S8_UINT (a view of the
//!   depth aspect only, sampled by the linearisation pass), or R32_SFLOAT already holding
//!   linear view depth: finite values, 0 for background, positive elsewhere (a colour view;
//!   no linearisation pass is created and nothing cleans the values, and the image needs
//!   STORAGE usage: the AO and blur passes read it with `imageLoad`, in GENERAL layout).
//! - **Output**: an R8_UNORM, R16_SFLOAT or R32_SFLOAT image the size of the view (the whole
//!   depth image, or `EngineConfig::view` inside it when the host renders a guard band) with
//!   TRANSFER_DST usage, holding k_A after the frame. Its contents on entry are discarded;
//!   on exit it is in `FrameInput::output_final` (layout, and made visible to that stage and
//!   access).
//! - Everything else vkao touches is its own. vkao records barriers for all of it, never
//!   submits, and never waits.
//!
//! # Frames in flight
//!
//! `record` writes no descriptor and reuses vkao's intermediate images every frame, so the
//! host must not record a frame before the previous one recorded with the same `EngineAo`
//! has finished on the GPU, or must keep one `EngineAo` per frame in flight (as it would for
//! its own per-frame images). Dropping an `EngineAo` or its [`Context`] is safe once the GPU
//! has finished every command buffer they were recorded into.

use std::sync::Arc;

use ash::vk;
use glam::Mat4;

use crate::chain::{AoChain, ChainDesc, ChainFrame, ChainResult, DepthSource};
use crate::error::{Error, Result};
use crate::method::Method;
use crate::pass_id::PassId;
use crate::passes::linear_depth::LINEAR_DEPTH_FORMAT;
use crate::scene::DepthMapping;
use crate::settings::AoSettings;
use crate::vk::recorder::{check, Recorder, Use};
use crate::vk::{Access, BarrierTracker, Context, PassTime, Timer};

/// A host's image: its handle, a view, its format and size.
#[derive(Debug, Clone, Copy)]
pub struct HostImage {
    /// The image (for barriers and copies).
    pub image: vk::Image,
    /// A 2D view of its one level and layer (the depth aspect of a depth image).
    pub view: vk::ImageView,
    /// Its format.
    pub format: vk::Format,
    /// Its size.
    pub extent: vk::Extent2D,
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
}

/// One method and its settings (`settings.methods` is ignored).
#[derive(Debug, Clone)]
pub struct EngineConfig {
    /// The screen-space method to record.
    pub method: Method,
    /// The view inside the depth image when the host renders depth with a guard band (the
    /// depth larger than the output); the output is this rectangle's size. `None`: the whole
    /// depth image, the size of the output.
    pub view: Option<vk::Rect2D>,
    /// Radius, sample counts, thickness, blur and depth tile.
    pub settings: AoSettings,
}

/// What changes every frame.
#[derive(Debug, Clone, Copy)]
pub struct FrameInput {
    /// The host's projection (column-major, right-handed, Vulkan depth range; reversed and
    /// infinite projections are detected). Ignored for linear depth input except for its
    /// x and y scales.
    pub projection: Mat4,
    /// The depth image's state on entry (and on exit).
    pub depth_state: HostState,
    /// Where the output must be on exit.
    pub output_final: HostState,
}

/// The GPU times of one frame recorded with an [`EngineAo`].
#[derive(Debug, Clone, PartialEq)]
pub struct FrameTimings {
    /// Which frame: 0 for the first [`EngineAo::record`], counting every call since.
    pub frame: u64,
    /// Each pass's time, in the order of [`EngineAo::passes`].
    pub passes: Vec<PassTime>,
}

/// AO for one host depth image and one output image.
pub struct EngineAo {
    ctx: Arc<Context>,
    method: Method,
    depth: HostImage,
    output: HostImage,
    view: vk::Rect2D,
    chain: AoChain,
    timer: Timer,
    /// Frames recorded so far.
    recorded: u64,
    /// The latest frame whose times were read.
    timings: Option<FrameTimings>,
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

impl EngineAo {
    /// Creates the passes and intermediates for `depth` and `output` (which must be the
    /// same size), binding their views.
    pub fn new(
        ctx: &Arc<Context>,
        config: EngineConfig,
        depth: HostImage,
        output: HostImage,
    ) -> Result<EngineAo> {
        let invalid = |message: String| Err(Error::invalid("engine input", message));
        if !config.method.is_screen_space() {
            return invalid("the reference is not a GPU method".into());
        }
        let linear_input = depth.format == LINEAR_DEPTH_FORMAT;
        if !linear_input && !depth_aspect_format(depth.format) {
            return invalid(format!("unsupported depth format {:?}", depth.format));
        }
        if !matches!(
            output.format,
            vk::Format::R8_UNORM | vk::Format::R16_SFLOAT | vk::Format::R32_SFLOAT
        ) {
            return invalid(format!(
                "unsupported output format {:?} (R8_UNORM, R16_SFLOAT or R32_SFLOAT)",
                output.format
            ));
        }
        let extent = depth.extent;
        if extent.width == 0 || extent.height == 0 {
            return invalid("the depth image is empty".into());
        }
        let view = config.view.unwrap_or(vk::Rect2D {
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
        if output.extent != view.extent {
            return invalid(format!(
                "output {}x{} differs from the view {}x{}",
                output.extent.width, output.extent.height, view.extent.width, view.extent.height
            ));
        }
        let mut settings = config.settings.clone();
        settings.methods = vec![config.method];
        let source = if linear_input {
            DepthSource::Linear(depth.view)
        } else {
            DepthSource::Stored(depth.view)
        };
        let chain = AoChain::new(
            ctx,
            ChainDesc {
                methods: &settings.methods,
                settings: &settings,
                extent,
                depth: source,
                readable_linear_depth: false,
            },
        )?;
        Ok(EngineAo {
            ctx: ctx.clone(),
            method: config.method,
            depth,
            output,
            view,
            timer: Timer::new(ctx, chain.passes().len() as u32 + 1)?,
            chain,
            recorded: 0,
            timings: None,
        })
    }

    /// The method recorded.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The settings in use.
    pub fn settings(&self) -> &AoSettings {
        self.chain.settings()
    }

    /// The passes this configuration records, in order.
    pub fn passes(&self) -> Vec<PassId> {
        let mut passes = self.chain.passes();
        passes.push(PassId::Output);
        passes
    }

    /// Records the frame's AO into `cmd` (see the module docs for the states on entry and
    /// exit). First reads the previous frame's times, which the contract says have finished
    /// ([`Self::last_timings`]).
    ///
    /// # Safety
    /// `cmd` is recording on the context's device, outside any render pass, in the queue
    /// family the context was created with; the host images given to [`EngineAo::new`] are
    /// alive and in the states `input` states; the previous frame recorded with this
    /// `EngineAo` has finished on the GPU.
    pub unsafe fn record(&mut self, cmd: vk::CommandBuffer, input: &FrameInput) -> Result<()> {
        let (mapping, proj_scale) = DepthMapping::from_matrix(input.projection)?;
        // SAFETY: per the function's contract, the previous frame has finished.
        unsafe { self.frame_finished()? };
        let device = self.ctx.device().clone();
        let mut tracker = BarrierTracker::new();
        let host_depth = input.depth_state.access();
        let depth = tracker.track_image(
            "host depth",
            self.depth.image,
            barrier_aspect(self.depth.format),
            host_depth,
        );
        let output = tracker.track_image(
            "host output",
            self.output.image,
            vk::ImageAspectFlags::COLOR,
            Access::Nothing,
        );
        let mut rec = Recorder {
            device: &device,
            cmd,
            tracker: &mut tracker,
            timer: &mut self.timer,
        };
        let frame = ChainFrame {
            mapping,
            proj_scale,
        };
        let (view, output_image) = (self.view, self.output.image);
        // SAFETY: per the function's contract, `cmd` is recording outside a render pass.
        unsafe { rec.timer.reset(cmd) };
        let blit_result = |rec: &mut Recorder, result: ChainResult| {
            let uses = [
                Use::keep(result.id, Access::TransferRead),
                Use::overwrite(output, Access::TransferWrite),
            ];
            let regions = [blit_region(view)];
            let info = vk::BlitImageInfo2::default()
                .src_image(result.image.raw)
                .src_image_layout(Access::TransferRead.info().layout)
                .dst_image(output_image)
                .dst_image_layout(Access::TransferWrite.info().layout)
                .regions(&regions)
                .filter(vk::Filter::NEAREST);
            // Into the host's output format (a blit converts R32F to R8 or R16F): the view's
            // rectangle of vkao's image onto the whole output.
            // SAFETY: the output is the host's live image (the function's contract) and the
            // result is the chain's; `check` confirms the barriers before the blit.
            unsafe {
                rec.pass(PassId::Output, &uses, |cmd, tracker| {
                    check(tracker, &uses)?;
                    device.cmd_blit_image2(cmd, &info);
                    Ok(())
                })
            }
        };
        // SAFETY: per the function's contract; the chain's images live as long as `self`.
        unsafe { self.chain.record(&mut rec, depth, &frame, blit_result)? };
        // Hand both host images back: the output as asked, the depth as it came.
        // SAFETY: as above.
        unsafe {
            rec.hand_over(&[
                Use::keep(output, input.output_final.access()),
                Use::keep(depth, host_depth),
            ])
        };
        self.recorded += 1;
        Ok(())
    }

    /// Tells vkao that the last frame recorded with this `EngineAo` has finished on the GPU,
    /// so that [`Self::last_timings`] gives its times now rather than at the next
    /// [`Self::record`]. Never waits.
    ///
    /// # Safety
    /// The last frame recorded has finished on the GPU (the host waited for its fence, or a
    /// later submission's), or no frame was recorded.
    pub unsafe fn frame_finished(&mut self) -> Result<()> {
        let Some(frame) = self.recorded.checked_sub(1) else {
            return Ok(());
        };
        if self.timings.as_ref().is_some_and(|t| t.frame == frame) {
            return Ok(());
        }
        // The queries were reset and written by that frame's command buffer, which has
        // finished: reading them is defined (before the first frame has run, the pool was
        // never reset, and is never read).
        if let Some(passes) = self.timer.try_read()? {
            self.timings = Some(FrameTimings { frame, passes });
        }
        Ok(())
    }

    /// The times of the latest frame known to have finished: the one before the last
    /// [`Self::record`] (the contract of `record` says it had finished), or the last one
    /// after [`Self::frame_finished`]. `None` until then; never waits and makes no Vulkan
    /// call.
    pub fn last_timings(&self) -> Option<&FrameTimings> {
        self.timings.as_ref()
    }
}

/// The blit of `view`'s rectangle of vkao's image onto the whole output.
fn blit_region(view: vk::Rect2D) -> vk::ImageBlit2<'static> {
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
        .dst_subresource(layers)
        .dst_offsets([corner(0, 0, 0), corner(w, h, 1)])
}
