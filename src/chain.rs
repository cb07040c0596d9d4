//! The AO chain: everything after a depth buffer exists, shared by the headless renderer
//! ([`crate::frame::Frame`]) and the engine API ([`crate::engine::EngineAo`]).
//!
//! It owns the optional linearisation pass, one kernel per method, the blur and their
//! intermediate images; it records them from a depth resource and the per-frame constants,
//! and lists the passes it records ([`AoChain::passes`]), from which its owners size their
//! timers. Each method's result is handed to the owner as soon as it is ready (a readback,
//! a copy into the host's image), because the methods share the intermediates.
//!
//! Only what the configuration uses is created: no linearisation for linear depth input, no
//! blur images or pipelines with a blur radius of 0.

use std::sync::Arc;

use ash::vk;

use crate::error::{Error, Result};
use crate::method::Method;
use crate::pass_id::PassId;
use crate::passes::ao_kernel::{AoKernel, KernelCode};
use crate::passes::blur::{BilateralBlur, BlurAxis, BlurResources};
use crate::passes::linear_depth::{LinearDepthPass, LINEAR_DEPTH_FORMAT};
use crate::scene::DepthMapping;
use crate::settings::AoSettings;
use crate::vk::recorder::Recorder;
use crate::vk::{Access, Context, Image, ImageDesc, ResourceId};

/// The format of every AO image.
pub const AO_FORMAT: vk::Format = vk::Format::R32_SFLOAT;

/// Where the chain reads depth from.
#[derive(Debug, Clone, Copy)]
pub enum DepthSource {
    /// A view of the depth aspect of a depth image, as a rasteriser stored it: the chain
    /// linearises it first, reading it as a sampled image.
    Stored(vk::ImageView),
    /// An R32F storage image already holding linear view depth (0 for background), read
    /// directly by the kernels and the blur.
    Linear(vk::ImageView),
}

/// What a chain is created for.
#[derive(Debug, Clone, Copy)]
pub struct ChainDesc<'a> {
    /// The methods, recorded in this order; each must be screen-space. None: the chain
    /// only linearises depth.
    pub methods: &'a [Method],
    /// Radius, counts, blur and depth tile.
    pub settings: &'a AoSettings,
    /// The size of the depth image, which every pass runs at.
    pub extent: vk::Extent2D,
    /// The depth image.
    pub depth: DepthSource,
    /// Whether the owner copies the linear depth out (TRANSFER_SRC usage on it).
    pub readable_linear_depth: bool,
}

/// What changes from frame to frame.
#[derive(Debug, Clone, Copy)]
pub struct ChainFrame {
    /// How stored depth maps to linear depth (unused for linear input).
    pub mapping: DepthMapping,
    /// `(x scale, y scale)` of the projection, as the kernels use them.
    pub proj_scale: [f32; 2],
}

/// One method's result, ready for [`Access::TransferRead`] or any other access the owner
/// declares next.
#[derive(Clone, Copy)]
pub struct ChainResult<'a> {
    /// The method.
    pub method: Method,
    /// Its tracker id in this frame.
    pub id: ResourceId,
    /// The R32F image holding k_A (valid until the next method's kernel).
    pub image: &'a Image,
}

/// The blur's passes and the two images it writes.
struct BlurStage {
    passes: BilateralBlur,
    temporary: Image,
    output: Image,
}

/// Stored depth to linear depth: the pass and the image it writes.
struct Linearization {
    // The pass holds a descriptor pointing at the image: declared first, dropped first.
    pass: LinearDepthPass,
    image: Image,
}

/// The methods' kernels, the blur, and the raw AO image they share.
struct AoStage {
    // Passes hold descriptors pointing at the images: declared first, dropped first.
    kernels: Vec<AoKernel>,
    blur: Option<BlurStage>,
    raw: Image,
}

/// The passes and intermediates of AO for one depth image.
pub struct AoChain {
    // The AO passes read the linear depth image: declared first, dropped first.
    /// Absent without methods.
    ao: Option<AoStage>,
    /// Absent for linear depth input.
    linearization: Option<Linearization>,
    settings: AoSettings,
    extent: vk::Extent2D,
}

/// An R32F image the compute passes write (plus `usage`).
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

impl AoStage {
    /// The kernels of `desc`'s methods and the blur, reading linear depth from `linear_view`.
    fn new(
        ctx: &Arc<Context>,
        desc: &ChainDesc,
        linear_view: vk::ImageView,
        code: impl Fn(Method) -> Result<KernelCode>,
    ) -> Result<AoStage> {
        let (settings, extent) = (desc.settings, desc.extent);
        let blurred = settings.blur_radius > 0;
        // Blurred, the raw AO is only read by the blur; otherwise it is the result, copied
        // out by the owner.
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
            let passes = BilateralBlur::new(
                ctx,
                settings.blur_radius,
                settings.tile.enabled,
                linear_view,
                raw.view,
                temporary.view,
                output.view,
            )?;
            Some(BlurStage {
                passes,
                temporary,
                output,
            })
        } else {
            None
        };
        let kernels = desc
            .methods
            .iter()
            .map(|&method| {
                AoKernel::with_code(
                    ctx,
                    method,
                    &code(method)?,
                    settings.tile,
                    (linear_view, raw.view),
                )
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(AoStage { kernels, blur, raw })
    }
}

impl AoChain {
    /// Creates the passes and images `desc` needs, after checking the settings.
    pub fn new(ctx: &Arc<Context>, desc: ChainDesc) -> Result<AoChain> {
        Self::with_code(ctx, desc, KernelCode::of)
    }

    /// As [`Self::new`], with `code` choosing what runs in each method's kernel slot.
    pub(crate) fn with_code(
        ctx: &Arc<Context>,
        desc: ChainDesc,
        code: impl Fn(Method) -> Result<KernelCode>,
    ) -> Result<AoChain> {
        let settings = desc.settings;
        settings.validate()?;
        let with_ao = !desc.methods.is_empty();
        if with_ao {
            settings.tile.validate(ctx.info())?;
        }
        if let Some(&method) = desc.methods.iter().find(|m| !m.is_screen_space()) {
            return Err(Error::invalid(
                "method",
                format!("`{}` is not a screen-space method", method.name()),
            ));
        }
        let extent = desc.extent;
        let linearization = match desc.depth {
            DepthSource::Stored(depth) => {
                let usage = if desc.readable_linear_depth {
                    vk::ImageUsageFlags::TRANSFER_SRC
                } else {
                    vk::ImageUsageFlags::empty()
                };
                let image = Image::new(
                    ctx,
                    "linear depth",
                    ImageDesc {
                        extent,
                        format: LINEAR_DEPTH_FORMAT,
                        usage: vk::ImageUsageFlags::STORAGE | usage,
                        aspect: vk::ImageAspectFlags::COLOR,
                    },
                )?;
                let pass = LinearDepthPass::new(ctx, depth, image.view)?;
                Some(Linearization { pass, image })
            }
            DepthSource::Linear(_) => None,
        };
        let linear_view = match (&linearization, desc.depth) {
            (Some(l), _) => l.image.view,
            (None, DepthSource::Linear(view) | DepthSource::Stored(view)) => view,
        };
        let ao = if with_ao {
            Some(AoStage::new(ctx, &desc, linear_view, code)?)
        } else {
            None
        };
        Ok(AoChain {
            ao,
            linearization,
            settings: settings.clone(),
            extent,
        })
    }

    /// The settings the chain was created with.
    pub fn settings(&self) -> &AoSettings {
        &self.settings
    }

    /// The methods, in the order [`Self::record`] hands their results over.
    pub fn methods(&self) -> impl Iterator<Item = Method> + '_ {
        self.ao
            .iter()
            .flat_map(|ao| ao.kernels.iter().map(AoKernel::method))
    }

    /// The timed passes [`Self::record`] records, in order.
    pub fn passes(&self) -> Vec<PassId> {
        let mut passes = Vec::new();
        if self.linearization.is_some() {
            passes.push(PassId::LinearDepth);
        }
        let blurred = self.ao.as_ref().is_some_and(|ao| ao.blur.is_some());
        for method in self.methods() {
            passes.push(PassId::Kernel(method));
            if blurred {
                passes.push(PassId::BlurHorizontal(method));
                passes.push(PassId::BlurVertical(method));
            }
        }
        passes
    }

    /// The linear depth image the chain writes (`None` for linear input).
    pub fn linear_depth(&self) -> Option<&Image> {
        self.linearization.as_ref().map(|l| &l.image)
    }

    /// Points the linearisation at another stored-depth view of the same size (a depth
    /// aspect, or an R32F image holding stored values); nothing for linear input.
    ///
    /// # Safety
    /// No pending GPU work uses the chain, and the view is alive while work using it is
    /// recorded.
    pub unsafe fn bind_stored_depth(&self, view: vk::ImageView) {
        if let Some(l) = &self.linearization {
            // SAFETY: per the function's contract.
            unsafe { l.pass.bind(view, l.image.view) };
        }
    }

    /// Records every pass: linearisation (if any), then each method's kernel and blur,
    /// calling `each_result` with each method's result before the next method reuses the
    /// intermediates. `depth` tracks the depth image the chain was created with; returns
    /// the id of the linear depth the kernels read (`depth` itself for linear input).
    ///
    /// # Safety
    /// `rec` records on the chain's device, outside a render pass; the depth image is alive
    /// until the recorded work has finished, and so is the chain.
    pub unsafe fn record(
        &self,
        rec: &mut Recorder,
        depth: ResourceId,
        frame: &ChainFrame,
        mut each_result: impl FnMut(&mut Recorder, ChainResult) -> Result<()>,
    ) -> Result<ResourceId> {
        let extent = self.extent;
        let linear = match &self.linearization {
            Some(l) => {
                let linear = l.image.track(rec.tracker, "linear depth", Access::Nothing);
                let uses = LinearDepthPass::uses((depth, linear));
                // SAFETY: per the function's contract; the pass was made for these images.
                unsafe {
                    rec.pass(PassId::LinearDepth, &uses, |cmd, tracker| {
                        l.pass
                            .record(cmd, tracker, (depth, linear), extent, frame.mapping)
                    })?;
                }
                linear
            }
            None => depth,
        };
        let Some(ao) = &self.ao else {
            return Ok(linear);
        };
        let raw = ao.raw.track(rec.tracker, "ao", Access::Nothing);
        let blur = ao.blur.as_ref().map(|stage| {
            let ids = BlurResources {
                linear_depth: linear,
                input: raw,
                temporary: stage
                    .temporary
                    .track(rec.tracker, "ao blur temporary", Access::Nothing),
                output: stage
                    .output
                    .track(rec.tracker, "ao blurred", Access::Nothing),
            };
            (stage, ids)
        });
        for kernel in &ao.kernels {
            let method = kernel.method();
            let constants = self
                .settings
                .constants_for(method, extent, frame.proj_scale);
            let uses = AoKernel::uses((linear, raw));
            // SAFETY: per the function's contract; the kernel was made for these images.
            unsafe {
                rec.pass(PassId::Kernel(method), &uses, |cmd, tracker| {
                    kernel.record(cmd, tracker, (linear, raw), &constants)
                })?;
            }
            let result = match &blur {
                Some((stage, ids)) => {
                    for (axis, pass) in [
                        (BlurAxis::Horizontal, PassId::BlurHorizontal(method)),
                        (BlurAxis::Vertical, PassId::BlurVertical(method)),
                    ] {
                        let uses = BilateralBlur::uses(axis, ids);
                        // SAFETY: as above.
                        unsafe {
                            rec.pass(pass, &uses, |cmd, tracker| {
                                stage.passes.record(
                                    cmd,
                                    tracker,
                                    axis,
                                    ids,
                                    extent,
                                    constants.radius,
                                )
                            })?;
                        }
                    }
                    ChainResult {
                        method,
                        id: ids.output,
                        image: &stage.output,
                    }
                }
                None => ChainResult {
                    method,
                    id: raw,
                    image: &ao.raw,
                },
            };
            each_result(rec, result)?;
        }
        Ok(linear)
    }
}
