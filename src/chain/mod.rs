//! The AO chain: everything after a depth buffer exists, shared by the headless renderer
//! (the headless `Frame`) and the engine API ([`crate::engine::EngineAo`]).
//!
//! It owns the optional linearisation pass, one kernel per method, the blur and their
//! intermediate images; it records them from a depth resource and the per-frame constants,
//! and lists the passes it records ([`AoChain::passes`]), from which its owners size their
//! timers. Each method's result is handed to the owner as soon as it is ready (a readback,
//! a copy into the host's image), because the methods share the intermediates.
//!
//! Only what the configuration uses is created: no linearisation for linear depth input, no
//! blur images or pipelines while the blur radius is 0, no half-size images or passes at
//! full resolution, no controls pass while the artistic controls leave k_A as it is (and
//! none where the blur's vertical pass or the upsample runs last: it applies them).
//! Settings can change between frames ([`AoChain::set_settings`]): what new settings need
//! is built then, once, and kept.
//!
//! What runs is described once, by the [`plan::Plan`] of the settings: recording, the
//! passes built, the timed passes and the device memory ([`plan::Plan::device_bytes`]) all
//! come from it. The methods reuse the intermediates in turn.

mod cache;
pub mod plan;
mod record;
mod stage;

use std::sync::Arc;

use ash::vk;
use glam::Mat3;

use crate::error::{Error, Result};
use crate::pass_id::PassId;
use crate::passes::ao_kernel::KernelCode;
use crate::passes::linear_depth::{LinearDepthPass, LINEAR_DEPTH_FORMAT};
use crate::settings::method::Method;
use crate::settings::noise::FrameNoise;
use crate::settings::normals::{NormalEncoding, NormalSource};
use crate::settings::resolution::Resolution;
use crate::settings::AoSettings;
use crate::view::depth_error::DepthError;
use crate::view::{CameraMotion, DepthMapping, Frustum};
use crate::vk::{Access, Context, Image, ResourceId};
use plan::{Plan, PlanInputs};
use stage::{storage_image, AoStage, KernelCodeFn};

/// The format of every AO image (the kernels' result and the blur's temporary; the
/// shaders' `AO_IMAGE_FORMAT` in `glsl/ao_format.glsl`): R16F, values rounded to nearest.
pub const AO_FORMAT: vk::Format = vk::Format::R16_SFLOAT;

/// The format of gtao's weight image: k_A and its weight as two half floats in one texel
/// (`glsl/ao_format.glsl`'s `weighted_texel`), so that the denoise reads both in one load,
/// converted by the load (unpacking them from an R32F texel by hand cost the denoise a
/// quarter of its time on lavapipe).
pub const WEIGHT_FORMAT: vk::Format = vk::Format::R16G16_SFLOAT;

/// Where the chain reads depth from.
#[derive(Debug, Clone, Copy)]
pub enum DepthSource<'a> {
    /// Views of the depth aspect of a depth image, as a rasteriser stored it, one for each
    /// view the chain serves (the layers of a multiview frame; one for a single view): the
    /// chain linearises each first, reading it as a sampled image.
    Stored(&'a [vk::ImageView]),
    /// An R32F storage image already holding linear view depth (0 for background), read
    /// directly by the kernels and the blur.
    Linear(vk::ImageView),
}

/// What a chain is created for.
#[derive(Debug, Clone, Copy)]
pub struct ChainDesc<'a> {
    /// The methods (recorded in the order of `settings.methods`, each screen-space; none:
    /// the chain only linearises depth), radius, counts, blur and depth tile.
    pub settings: &'a AoSettings,
    /// The size of the depth image, which every pass runs at.
    pub extent: vk::Extent2D,
    /// The depth image.
    pub depth: DepthSource<'a>,
    /// A normal image the size of the depth image, for settings with
    /// [`NormalSource::Given`] (sampled; the owner tracks it in [`ChainInputs`]).
    pub normals: Option<NormalImage>,
    /// Motion vectors the size of the depth image (sampled), through which temporal
    /// accumulation reprojects instead of the camera's motion.
    pub motion_vectors: Option<vk::ImageView>,
    /// The pixels whose AO the owner reads (the view inside a guard band, or the whole
    /// image): the one-pass denoise computes these alone, and every other pixel of a
    /// result is undefined.
    pub view: vk::Rect2D,
}

/// A normal image the chain's kernels can read.
#[derive(Debug, Clone, Copy)]
pub struct NormalImage {
    /// A 2D colour view.
    pub view: vk::ImageView,
    /// How its texels hold normals.
    pub encoding: NormalEncoding,
}

/// The owner's images the chain reads in one frame, by tracker id.
#[derive(Debug, Clone, Copy)]
pub struct ChainInputs {
    /// Which of the chain's views this is (its depth view in [`DepthSource::Stored`]; 0 for
    /// one view). A frame records its views in order, into one command buffer.
    pub view: u32,
    /// The depth image (that view's layer) the chain was created with.
    pub depth: ResourceId,
    /// The normal image of [`ChainDesc::normals`], if there is one.
    pub normals: Option<ResourceId>,
    /// The motion vectors of [`ChainDesc::motion_vectors`], if there are some.
    pub motion_vectors: Option<ResourceId>,
}

/// What changes from frame to frame.
#[derive(Debug, Clone, Copy)]
pub struct ChainFrame {
    /// How the camera moved since the previous frame (for temporal accumulation).
    pub motion: CameraMotion,
    /// How stored depth maps to linear depth (unused for linear input).
    pub mapping: DepthMapping,
    /// The projection's x and y terms, as the kernels use them.
    pub frustum: Frustum,
    /// The frame's sample-pattern offsets ([`FrameNoise::of_frame`]).
    pub noise: FrameNoise,
    /// The largest error of the frame's linear depth (from the depth format and `mapping`).
    pub depth_error: DepthError,
    /// From the normal image's space to view space (the identity for view-space normals).
    pub normal_to_view: Mat3,
    /// The part of the images this frame covers, from their top-left corner: the chain's
    /// extent, or less for dynamic resolution (only with the whole image as the view,
    /// [`ChainDesc::view`]). Every pass runs over it alone and reads nothing beyond it; a
    /// change of it starts the temporal history afresh.
    pub extent: vk::Extent2D,
    /// Whether frames recorded before this one may still be running on the GPU (several
    /// frames in flight): then each intermediate's first use waits for what they do with it
    /// ([`crate::vk::Access::EarlierFrames`]). With one frame in flight the previous frame
    /// has finished, and nothing is waited for.
    pub earlier_frames_running: bool,
}

impl ChainFrame {
    /// What the frame tracks an intermediate's last access as, before its first use.
    pub fn intermediates_before(&self) -> Access {
        match self.earlier_frames_running {
            true => Access::EarlierFrames,
            false => Access::Nothing,
        }
    }
}

/// One method's result, ready for any access the owner declares next (a copy out).
#[derive(Clone, Copy)]
pub struct ChainResult<'a> {
    /// The method.
    pub method: Method,
    /// Its tracker id in this frame.
    pub id: ResourceId,
    /// The image holding k_A ([`AO_FORMAT`]; valid until the next method's kernel;
    /// TRANSFER_SRC and STORAGE usage).
    pub image: &'a Image,
    /// Its bent normals, when the settings ask for them and the method has them: their id
    /// in this frame and their image ([`crate::passes::ao_kernel::BENT_NORMAL_FORMAT`], valid until the next method's
    /// kernel; TRANSFER_SRC and STORAGE usage).
    pub bent_normals: Option<(ResourceId, &'a Image)>,
}

/// Stored depth to linear depth: the pass and the image it writes.
struct Linearization {
    // The passes hold descriptors pointing at the image: declared first, dropped first.
    /// One for each view's depth; each writes the one image.
    passes: Vec<LinearDepthPass>,
    image: Image,
}

/// One view's temporal history: which of each method's two history buffers its next frame
/// reads, and whether they hold its previous frame's accumulation.
#[derive(Debug, Clone, Copy)]
struct History {
    parity: usize,
    /// False at first, after a reset, a change of settings, projection or size.
    valid: bool,
    /// The frame extent the history was written at.
    extent: vk::Extent2D,
}

/// The passes and intermediates of AO for one depth image.
pub struct AoChain {
    ctx: Arc<Context>,
    // The AO passes read the linear depth image: declared first, dropped first.
    /// Absent without methods.
    ao: Option<AoStage>,
    /// Absent for linear depth input.
    linearization: Option<Linearization>,
    /// What the kernels read: the linearisation's image, or the linear input.
    linear_view: vk::ImageView,
    normals: Option<NormalImage>,
    motion_vectors: Option<vk::ImageView>,
    settings: AoSettings,
    /// What [`Self::record`] records for the settings and the projection.
    plan: Plan,
    /// Each view's history.
    histories: Vec<History>,
    extent: vk::Extent2D,
    /// [`ChainDesc::view`].
    view: vk::Rect2D,
}

/// Which of the optional images a chain was given.
#[derive(Debug, Clone, Copy)]
struct GivenImages {
    normals: bool,
    motion_vectors: bool,
}

/// Checks settings before anything is built for them, for a chain given `given`.
fn validate(ctx: &Context, settings: &AoSettings, given: GivenImages) -> Result<()> {
    settings.validate()?;
    // The kernels read given normals, and the accumulation motion vectors, at their own
    // pixels: at half resolution those would be the wrong ones.
    if settings.resolution == Resolution::Half {
        if settings.normals == NormalSource::Given {
            return Err(Error::setting(
                "resolution",
                "`full` with given normals (half-resolution kernels reconstruct them from depth)",
                "half",
            ));
        }
        if settings.temporal_frames > 0 && given.motion_vectors {
            return Err(Error::setting(
                "resolution",
                "`full` with temporal accumulation through motion vectors",
                "half",
            ));
        }
    }
    if settings.normals == NormalSource::Given && !given.normals {
        return Err(Error::setting(
            "normals",
            "`depth` when no normal image is given",
            "given",
        ));
    }
    if !settings.methods.is_empty() {
        settings.tile.validate(ctx.info())?;
    }
    Ok(())
}

impl AoChain {
    /// Creates the passes and images `desc` needs, after checking the settings.
    pub fn new(ctx: &Arc<Context>, desc: ChainDesc) -> Result<AoChain> {
        Self::with_code(ctx, desc, KernelCode::for_method)
    }

    /// As [`Self::new`], with `code` choosing what runs in each method's kernel slot.
    pub(crate) fn with_code(
        ctx: &Arc<Context>,
        desc: ChainDesc,
        code: impl Fn(Method, Option<NormalEncoding>, bool) -> Result<KernelCode>,
    ) -> Result<AoChain> {
        let settings = desc.settings;
        let given = GivenImages {
            normals: desc.normals.is_some(),
            motion_vectors: desc.motion_vectors.is_some(),
        };
        validate(ctx, settings, given)?;
        let extent = desc.extent;
        let (linearization, linear_view, views) = match desc.depth {
            DepthSource::Stored(depth) => {
                if depth.is_empty() {
                    return Err(Error::Invariant("a chain with no depth view".into()));
                }
                let usage = vk::ImageUsageFlags::empty();
                let format = LINEAR_DEPTH_FORMAT;
                let image = storage_image(ctx, "linear depth", extent, format, usage)?;
                let passes = depth
                    .iter()
                    .map(|&view| LinearDepthPass::new(ctx, view, image.view))
                    .collect::<Result<_>>()?;
                let view = image.view;
                (Some(Linearization { passes, image }), view, depth.len())
            }
            DepthSource::Linear(view) => (None, view, 1),
        };
        let inputs = PlanInputs {
            linearizes: linearization.is_some(),
            normals: desc.normals.map(|n| n.encoding),
            orthographic: false,
            cpu_device: ctx.info().is_cpu(),
            views: views as u32,
        };
        let mut chain = AoChain {
            ctx: ctx.clone(),
            ao: None,
            linearization,
            linear_view,
            normals: desc.normals,
            motion_vectors: desc.motion_vectors,
            settings: settings.clone(),
            plan: Plan::new(settings, inputs),
            histories: vec![
                History {
                    parity: 0,
                    valid: false,
                    extent,
                };
                views
            ],
            extent,
            view: desc.view,
        };
        let plan = chain.plan.clone();
        chain.prepare(&plan, &code)?;
        Ok(chain)
    }

    /// The plan of `settings` under a projection, for this chain's inputs.
    fn plan_for(&self, settings: &AoSettings, orthographic: bool) -> Plan {
        let inputs = PlanInputs {
            linearizes: self.linearization.is_some(),
            normals: self.normals.map(|n| n.encoding),
            orthographic,
            cpu_device: self.ctx.info().is_cpu(),
            views: self.histories.len() as u32,
        };
        Plan::new(settings, inputs)
    }

    /// Builds what `plan` needs that the chain does not have yet.
    fn prepare(&mut self, plan: &Plan, code: KernelCodeFn) -> Result<()> {
        if plan.methods.is_empty() {
            return Ok(());
        }
        let ao = match &mut self.ao {
            Some(ao) => ao,
            empty => empty.insert(AoStage::new(
                &self.ctx,
                self.extent,
                self.linear_view,
                self.normals,
                self.motion_vectors,
            )?),
        };
        ao.prepare(&self.ctx, plan, self.extent, code)
    }

    /// Prepares the kernels for an orthographic projection or a perspective one (the
    /// kernels are specialised for either), for the frames recorded from now on: the first
    /// change to a projection builds its kernels for the current settings (a pipeline
    /// creation while recording), later ones build nothing.
    pub fn set_projection(&mut self, orthographic: bool) -> Result<()> {
        if orthographic != self.plan.orthographic {
            let plan = self.plan_for(&self.settings, orthographic);
            self.prepare(&plan, &KernelCode::for_method)?;
            self.plan = plan;
            self.reset_history();
        }
        Ok(())
    }

    /// Changes the settings (methods included) for the frames recorded from now on. The
    /// images stay; a kernel or blur the new settings need is built once and kept, so that
    /// going back to earlier settings builds nothing, and nothing a frame still in flight
    /// uses is destroyed. Kernels it builds are the methods' own; a kernel is kept by its
    /// key, so on a chain made with other code (`AoChain::with_code`, the timing tools'),
    /// settings that go back to a key built then get that code again.
    pub fn set_settings(&mut self, settings: &AoSettings) -> Result<()> {
        let given = GivenImages {
            normals: self.normals.is_some(),
            motion_vectors: self.motion_vectors.is_some(),
        };
        validate(&self.ctx, settings, given)?;
        let plan = self.plan_for(settings, self.plan.orthographic);
        self.prepare(&plan, &KernelCode::for_method)?;
        self.settings = settings.clone();
        self.plan = plan;
        self.reset_history();
        Ok(())
    }

    /// Builds what `settings` need in either projection, without changing the chain's
    /// settings: after it, [`Self::set_settings`] to them and [`Self::set_projection`]
    /// build nothing.
    pub fn prepare_settings(&mut self, settings: &AoSettings) -> Result<()> {
        let given = GivenImages {
            normals: self.normals.is_some(),
            motion_vectors: self.motion_vectors.is_some(),
        };
        validate(&self.ctx, settings, given)?;
        for orthographic in [false, true] {
            let plan = self.plan_for(settings, orthographic);
            self.prepare(&plan, &KernelCode::for_method)?;
        }
        Ok(())
    }

    /// Forgets the temporal history: the next frame accumulates from itself alone (after a
    /// camera cut; changes of settings, projection or size reset it themselves).
    pub fn reset_history(&mut self) {
        self.histories.iter_mut().for_each(|h| h.valid = false);
    }

    /// How many views the chain serves ([`DepthSource::Stored`]'s depth views).
    pub fn views(&self) -> usize {
        self.histories.len()
    }

    /// The settings in use.
    pub fn settings(&self) -> &AoSettings {
        &self.settings
    }

    /// What [`Self::record`] records for the settings and projection in use.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The methods, in the order [`Self::record`] hands their results over.
    pub fn methods(&self) -> impl Iterator<Item = Method> + '_ {
        self.settings.methods.iter().copied()
    }

    /// The timed passes [`Self::record`] records, in order.
    pub fn passes(&self) -> Vec<PassId> {
        self.plan.passes(|_| Vec::new())
    }

    /// The view of the image every result is in ([`ChainResult::image`]); `None` without
    /// methods.
    pub fn result_view(&self) -> Option<vk::ImageView> {
        self.ao.as_ref().map(|ao| ao.raw.view)
    }
}
