//! The engine-facing API: AO recorded into a host renderer's own command buffer, from its
//! own depth image, into its own output image.
//!
//! ```text
//! Context::from_host(instance, device, physical_device, queue_family)   once
//! EngineAo::new(ctx, config, depth, output)     once per size (binds the host's views)
//! EngineAo::record(cmd, &FrameInput)            every frame, between the host's passes
//! EngineAo::last_timings()                      whenever; never waits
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

use crate::error::{Error, Result};
use crate::frame::storage_image;
use crate::frame::Recorder;
use crate::method::Method;
use crate::passes::ao_kernel::AoKernel;
use crate::passes::blur::{BilateralBlur, BlurResources};
use crate::passes::linear_depth::{LinearDepthPass, LINEAR_DEPTH_FORMAT};
use crate::scene::DepthMapping;
use crate::settings::AoSettings;
use crate::vk::{Access, BarrierTracker, Context, Image, PassTime, Timer};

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

/// AO for one host depth image and one output image.
pub struct EngineAo {
    ctx: Arc<Context>,
    config: EngineConfig,
    depth: HostImage,
    output: HostImage,
    view: vk::Rect2D,
    // Passes hold descriptors pointing at the images: declared first, dropped first.
    linearize: Option<LinearDepthPass>,
    kernel: AoKernel,
    blur: Option<(BilateralBlur, Image, Image)>,
    raw: Image,
    linear: Option<Image>,
    timer: Timer,
    recorded: bool,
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
        settings.validate()?;
        settings.tile.validate(ctx.info())?;
        let storage = |name: &str, usage| storage_image(ctx, name, extent, usage);
        let linear = if linear_input {
            None
        } else {
            Some(storage("linear depth", vk::ImageUsageFlags::empty())?)
        };
        let linear_view = linear.as_ref().map_or(depth.view, |l| l.view);
        let blurred = settings.blur_radius > 0;
        let raw = storage(
            "ao",
            if blurred {
                vk::ImageUsageFlags::empty()
            } else {
                vk::ImageUsageFlags::TRANSFER_SRC
            },
        )?;
        let blur = if blurred {
            let temporary = storage("ao blur temporary", vk::ImageUsageFlags::empty())?;
            let result = storage("ao blurred", vk::ImageUsageFlags::TRANSFER_SRC)?;
            let passes = BilateralBlur::new(
                ctx,
                settings.blur_radius,
                settings.tile.enabled,
                linear_view,
                raw.view,
                temporary.view,
                result.view,
            )?;
            Some((passes, temporary, result))
        } else {
            None
        };
        let linearize = match &linear {
            Some(l) => Some(LinearDepthPass::new(ctx, depth.view, l.view)?),
            None => None,
        };
        let kernel = AoKernel::new(
            ctx,
            (config.method, settings.variant),
            settings.tile,
            linear_view,
            raw.view,
        )?;
        Ok(EngineAo {
            ctx: ctx.clone(),
            config: EngineConfig {
                method: config.method,
                view: Some(view),
                settings,
            },
            depth,
            output,
            view,
            linearize,
            kernel,
            blur,
            raw,
            linear,
            timer: Timer::new(ctx, 5)?,
            recorded: false,
        })
    }

    /// The passes this configuration records, in order.
    pub fn passes(&self) -> Vec<String> {
        let name = self.config.method.name();
        let mut passes = Vec::new();
        if self.linearize.is_some() {
            passes.push("linear_depth".to_string());
        }
        passes.push(name.to_string());
        if self.blur.is_some() {
            passes.push(format!("{name}.blur_h"));
            passes.push(format!("{name}.blur_v"));
        }
        passes.push("output".to_string());
        passes
    }

    /// Records the frame's AO into `cmd` (see the module docs for the states on entry and
    /// exit).
    ///
    /// # Safety
    /// `cmd` is recording on the context's device, outside any render pass, in the queue
    /// family the context was created with; the host images given to [`EngineAo::new`] are
    /// alive and in the states `input` states; the previous frame recorded with this
    /// `EngineAo` has finished on the GPU.
    pub unsafe fn record(&mut self, cmd: vk::CommandBuffer, input: &FrameInput) -> Result<()> {
        let (mapping, proj_scale) = DepthMapping::from_matrix(input.projection)?;
        let device = self.ctx.device().clone();
        let extent = self.depth.extent;
        let constants = self
            .config
            .settings
            .constants_for(self.config.method, extent, proj_scale);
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
        let raw = self.raw.track(&mut tracker, "ao", Access::Nothing);
        let mut rec = Recorder {
            device: &device,
            cmd,
            tracker: &mut tracker,
            timer: &mut self.timer,
        };
        // SAFETY (for the whole body): per the function's contract; every vkao image is
        // alive for as long as `self` is, and barriers precede every access (checked by
        // the tracker).
        unsafe {
            rec.timer.reset(cmd);
            let linear = match (&self.linearize, &self.linear) {
                (Some(pass), Some(image)) => {
                    let linear = image.track(rec.tracker, "linear depth", Access::Nothing);
                    rec.tracker.transition(depth, Access::ComputeSampledRead);
                    rec.tracker.discard(linear, Access::ComputeStorageWrite);
                    rec.timed("linear_depth", |cmd, tracker| {
                        pass.record(cmd, tracker, (depth, linear), extent, mapping)
                    })?;
                    linear
                }
                _ => depth,
            };
            let blur = self.blur.as_ref().map(|(passes, temporary, blurred)| {
                let ids = BlurResources {
                    linear_depth: linear,
                    input: raw,
                    temporary: temporary.track(rec.tracker, "ao blur temporary", Access::Nothing),
                    output: blurred.track(rec.tracker, "ao blurred", Access::Nothing),
                };
                (passes, ids, blurred)
            });
            let result_id = rec.kernel_and_blur(
                &self.kernel,
                (linear, raw),
                blur.as_ref().map(|(passes, ids, _)| (*passes, ids)),
                &constants,
                extent,
            )?;
            let result = (
                result_id,
                blur.as_ref().map_or(&self.raw, |(_, _, blurred)| *blurred),
            );
            // Into the host's output format (a blit converts R32F to R8 or R16F): the view's
            // rectangle of vkao's image onto the whole output.
            rec.tracker.transition(result.0, Access::TransferRead);
            rec.tracker.discard(output, Access::TransferWrite);
            let view = self.view;
            let corner = |x: i32, y: i32| vk::Offset3D { x, y, z: 0 };
            let (w, h) = (view.extent.width as i32, view.extent.height as i32);
            let (x0, y0) = (view.offset.x, view.offset.y);
            let layers = vk::ImageSubresourceLayers {
                aspect_mask: vk::ImageAspectFlags::COLOR,
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            };
            let regions = [vk::ImageBlit2::default()
                .src_subresource(layers)
                .src_offsets([
                    corner(x0, y0),
                    vk::Offset3D {
                        z: 1,
                        ..corner(x0 + w, y0 + h)
                    },
                ])
                .dst_subresource(layers)
                .dst_offsets([
                    corner(0, 0),
                    vk::Offset3D {
                        z: 1,
                        ..corner(w, h)
                    },
                ])];
            let blit = vk::BlitImageInfo2::default()
                .src_image(result.1.raw)
                .src_image_layout(Access::TransferRead.info().layout)
                .dst_image(self.output.image)
                .dst_image_layout(Access::TransferWrite.info().layout)
                .regions(&regions)
                .filter(vk::Filter::NEAREST);
            rec.timed("output", |cmd, tracker| {
                tracker.use_as(result.0, Access::TransferRead)?;
                tracker.use_as(output, Access::TransferWrite)?;
                device.cmd_blit_image2(cmd, &blit);
                Ok(())
            })?;
            // Hand both host images back: the output as asked, the depth as it came.
            rec.tracker.transition(output, input.output_final.access());
            rec.tracker.transition(depth, host_depth);
            rec.tracker.record(&device, cmd);
        }
        self.recorded = true;
        Ok(())
    }

    /// The GPU times of the last frame whose results are available, without waiting;
    /// `None` before the first frame completes.
    pub fn last_timings(&self) -> Result<Option<Vec<PassTime>>> {
        if !self.recorded {
            return Ok(None);
        }
        self.timer.try_read()
    }
}
