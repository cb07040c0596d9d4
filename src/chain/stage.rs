//! What the chain's steps run on: the passes, built once per key the first time a plan needs
//! them, and the intermediate images, made the first time a plan uses them. Nothing here
//! decides what runs; [`AoStage::prepare`] builds what a [`Plan`] lists.

use std::sync::Arc;

use ash::vk;

use super::cache::Cache;
use super::plan::{ControlsAt, DenoiseStep, KernelKey, MethodPlan, Plan, Step};
use super::{NormalImage, AO_FORMAT, WEIGHT_FORMAT};
use crate::error::{Error, Result};
use crate::passes::ao_kernel::{
    AoKernel, KernelCode, KernelShape, KernelViews, BENT_NORMAL_FORMAT,
};
use crate::passes::blur::{BilateralBlur, BlurViews};
use crate::passes::controls::ControlsPass;
use crate::passes::denoise::DenoisePass;
use crate::passes::downsample::DownsamplePass;
use crate::passes::linear_depth::LINEAR_DEPTH_FORMAT;
use crate::passes::temporal::{Accumulation, TemporalPass, TemporalViews};
use crate::passes::upsample::UpsamplePass;
use crate::passes::FilterOptions;
use crate::settings::method::Method;
use crate::settings::normals::NormalEncoding;
use crate::settings::resolution::{half_extent, Resolution};
use crate::vk::{Context, Image, ImageDesc};

/// What chooses the code of a method's kernel slot: the method, the normal encoding its
/// kernel reads (`None`: it reconstructs normals) and whether it writes bent normals.
pub type KernelCodeFn<'a> = &'a dyn Fn(Method, Option<NormalEncoding>, bool) -> Result<KernelCode>;

/// The key of a method's accumulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TemporalKey {
    /// The method (its history is its own).
    pub method: Method,
    /// The projection kind its kernels are specialised for.
    pub orthographic: bool,
    /// The resolution of its history.
    pub resolution: Resolution,
    /// The one-pass denoise's options when it runs inside it.
    pub in_denoise: Option<FilterOptions>,
    /// The view whose history it holds.
    pub view: u32,
}

impl TemporalKey {
    /// The key of `method`'s accumulation in `view` under `plan`.
    pub fn new(
        plan: &Plan,
        method: Method,
        in_denoise: Option<FilterOptions>,
        view: u32,
    ) -> TemporalKey {
        TemporalKey {
            method,
            orthographic: plan.orthographic,
            resolution: plan.resolution,
            in_denoise,
            view,
        }
    }
}

/// The key of a denoise's passes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterKey {
    /// Which denoise.
    pub step: DenoiseStep,
    /// How it is built.
    pub options: FilterOptions,
    /// The resolution it runs at.
    pub resolution: Resolution,
}

impl FilterKey {
    /// The key of the denoise `step` under `plan`.
    pub fn new(plan: &Plan, step: DenoiseStep) -> FilterKey {
        FilterKey {
            step,
            options: plan.filter,
            resolution: plan.resolution,
        }
    }
}

/// The passes of one kind of denoise.
pub enum Filter {
    /// The separable blur.
    Separable(BilateralBlur),
    /// The one pass.
    Single(DenoisePass),
}

/// The images of one resolution that a plan makes when it first needs them.
#[derive(Default)]
pub struct LevelImages {
    /// The blur's temporary (the kernels' output under the one-pass denoise).
    pub blur_temporary: Option<Image>,
    /// gtao's k_A with its weight.
    pub weight: Option<Image>,
}

/// What half-resolution AO adds: linear depth and AO at half size, and the passes between
/// the two resolutions.
pub struct HalfStage {
    // The passes hold descriptors pointing at the images: declared first, dropped first.
    /// The downsample of linear depth.
    pub downsample: DownsamplePass,
    /// The upsamples, by whether they apply the artistic controls.
    pub upsamples: Cache<bool, UpsamplePass>,
    /// Half-resolution linear depth.
    pub depth: Image,
    /// Half-resolution AO.
    pub raw: Image,
    /// The level's other images.
    pub level: LevelImages,
}

/// What bent normals add (at full resolution only): the image the kernels write them into,
/// the normals they bend from, and for blurred settings the blur's temporary.
pub struct BentImages {
    /// The bent normals of the method just recorded ([`BENT_NORMAL_FORMAT`]).
    pub image: Image,
    /// The normals they bend from, which the blur averages the bend from.
    pub base: Image,
    /// The blur's temporary.
    pub temporary: Option<Image>,
}

/// The views of one resolution the kernels, accumulation and denoise run on.
#[derive(Clone, Copy)]
pub struct LevelViews {
    /// Linear depth.
    pub depth: vk::ImageView,
    /// The AO (also the denoise's result).
    pub raw: vk::ImageView,
    /// The blur's temporary, once made.
    pub temporary: Option<vk::ImageView>,
    /// The weight image, once made.
    pub weight: Option<vk::ImageView>,
    /// Their size.
    pub extent: vk::Extent2D,
}

/// The methods' passes and the images they share.
pub struct AoStage {
    // Passes hold descriptors pointing at the images: declared first, dropped first.
    /// The kernels.
    pub kernels: Cache<KernelKey, AoKernel>,
    /// The denoises.
    pub filters: Cache<FilterKey, Filter>,
    /// Each method's accumulation and history.
    pub temporal: Cache<TemporalKey, TemporalPass>,
    /// The bent normals' blurs, by whether they read through a shared span.
    pub bent_blurs: Cache<bool, BilateralBlur>,
    /// The controls' own pass.
    pub controls: Option<ControlsPass>,
    /// Half resolution's passes and images.
    pub half: Option<HalfStage>,
    /// Bent normals' images.
    pub bent: Option<BentImages>,
    /// The full resolution's images besides the AO.
    pub level: LevelImages,
    /// The AO every result is in (full resolution).
    pub raw: Image,
    /// Full-resolution linear depth.
    pub linear_view: vk::ImageView,
    /// The owner's normal image.
    pub normals: Option<NormalImage>,
    /// The owner's motion vectors.
    pub motion_vectors: Option<vk::ImageView>,
}

/// A colour image of `format` the compute passes read and write as a storage image (plus
/// `usage`).
pub fn storage_image(
    ctx: &Arc<Context>,
    name: &str,
    extent: vk::Extent2D,
    format: vk::Format,
    usage: vk::ImageUsageFlags,
) -> Result<Image> {
    let desc = ImageDesc {
        extent,
        format,
        usage: vk::ImageUsageFlags::STORAGE | usage,
        aspect: vk::ImageAspectFlags::COLOR,
    };
    Image::new(ctx, name, desc)
}

/// The view of `slot`'s image, made as `name` of `format` the first time.
fn made(
    ctx: &Arc<Context>,
    slot: &mut Option<Image>,
    name: &str,
    extent: vk::Extent2D,
    format: vk::Format,
) -> Result<vk::ImageView> {
    Ok(match slot {
        Some(image) => image.view,
        empty => {
            let usage = vk::ImageUsageFlags::empty();
            let image = storage_image(ctx, name, extent, format, usage)?;
            empty.insert(image).view
        }
    })
}

impl AoStage {
    /// The AO image for a depth image of `extent`, reading linear depth from
    /// `linear_view`; everything else comes with [`Self::prepare`].
    pub fn new(
        ctx: &Arc<Context>,
        extent: vk::Extent2D,
        linear_view: vk::ImageView,
        normals: Option<NormalImage>,
        motion_vectors: Option<vk::ImageView>,
    ) -> Result<Self> {
        // The owner copies each result out of it.
        let usage = vk::ImageUsageFlags::TRANSFER_SRC;
        let raw = storage_image(ctx, "ao", extent, AO_FORMAT, usage)?;
        Ok(AoStage {
            kernels: Cache::new(),
            filters: Cache::new(),
            temporal: Cache::new(),
            bent_blurs: Cache::new(),
            controls: None,
            half: None,
            bent: None,
            level: LevelImages::default(),
            raw,
            linear_view,
            normals,
            motion_vectors,
        })
    }

    /// The images of `resolution` besides depth and AO (the full resolution's until the
    /// half-resolution images exist).
    pub fn level_images(&self, resolution: Resolution) -> &LevelImages {
        match (resolution, &self.half) {
            (Resolution::Half, Some(half)) => &half.level,
            _ => &self.level,
        }
    }

    fn level_images_mut(&mut self, resolution: Resolution) -> &mut LevelImages {
        match (resolution, &mut self.half) {
            (Resolution::Half, Some(half)) => &mut half.level,
            _ => &mut self.level,
        }
    }

    /// The views of `resolution`, for a depth image of `extent`.
    pub fn level(&self, resolution: Resolution, extent: vk::Extent2D) -> Result<LevelViews> {
        let view = |image: &Option<Image>| image.as_ref().map(|i| i.view);
        match (resolution, &self.half) {
            (Resolution::Full, _) => Ok(LevelViews {
                depth: self.linear_view,
                raw: self.raw.view,
                temporary: view(&self.level.blur_temporary),
                weight: view(&self.level.weight),
                extent,
            }),
            (Resolution::Half, Some(half)) => Ok(LevelViews {
                depth: half.depth.view,
                raw: half.raw.view,
                temporary: view(&half.level.blur_temporary),
                weight: view(&half.level.weight),
                extent: half_extent(extent),
            }),
            (Resolution::Half, None) => Err(Error::Invariant(
                "half-resolution images were not created".into(),
            )),
        }
    }

    /// Makes the images `plan` uses for a depth image of `extent` that the stage does not
    /// have yet.
    fn make_images(&mut self, ctx: &Arc<Context>, plan: &Plan, extent: vk::Extent2D) -> Result<()> {
        let images = plan.images;
        if images.half && self.half.is_none() {
            let size = half_extent(extent);
            let none = vk::ImageUsageFlags::empty();
            let depth = storage_image(ctx, "half linear depth", size, LINEAR_DEPTH_FORMAT, none)?;
            let raw = storage_image(ctx, "half ao", size, AO_FORMAT, none)?;
            self.half = Some(HalfStage {
                downsample: DownsamplePass::new(ctx, self.linear_view, depth.view)?,
                upsamples: Cache::new(),
                depth,
                raw,
                level: LevelImages::default(),
            });
        }
        let size = self.level(plan.resolution, extent)?.extent;
        let level = self.level_images_mut(plan.resolution);
        if images.blur_temporary {
            made(
                ctx,
                &mut level.blur_temporary,
                "ao blur temporary",
                size,
                AO_FORMAT,
            )?;
        }
        if images.weight {
            made(ctx, &mut level.weight, "ao weight", size, WEIGHT_FORMAT)?;
        }
        if images.bent_normals && self.bent.is_none() {
            let format = BENT_NORMAL_FORMAT;
            // The owner copies each result out of it.
            let usage = vk::ImageUsageFlags::TRANSFER_SRC;
            let none = vk::ImageUsageFlags::empty();
            self.bent = Some(BentImages {
                image: storage_image(ctx, "bent normals", extent, format, usage)?,
                base: storage_image(ctx, "bent normal base", extent, format, none)?,
                temporary: None,
            });
        }
        if let (true, Some(bent)) = (images.bent_blur_temporary, &mut self.bent) {
            let name = "bent normal blur temporary";
            made(ctx, &mut bent.temporary, name, extent, BENT_NORMAL_FORMAT)?;
        }
        Ok(())
    }

    /// Builds what `plan` lists for a depth image of `extent` and the stage does not have
    /// yet: its images, then each step's pass (a kernel's code from `code`).
    pub fn prepare(
        &mut self,
        ctx: &Arc<Context>,
        plan: &Plan,
        extent: vk::Extent2D,
        code: KernelCodeFn,
    ) -> Result<()> {
        self.make_images(ctx, plan, extent)?;
        let level = self.level(plan.resolution, extent)?;
        for method in &plan.methods {
            for &step in &method.steps {
                self.prepare_step(ctx, plan, method, step, level, code)?;
            }
        }
        Ok(())
    }

    /// What a method's kernel and accumulation write at `level`: the AO image, or for a
    /// `noisy` one ([`MethodPlan::is_noisy`]) the one-pass denoise's input.
    pub fn kernel_output(noisy: bool, level: &LevelViews) -> Result<vk::ImageView> {
        match noisy {
            false => Ok(level.raw),
            true => level
                .temporary
                .ok_or_else(|| Error::Invariant("the blur's temporary was not made".into())),
        }
    }

    fn prepare_step(
        &mut self,
        ctx: &Arc<Context>,
        plan: &Plan,
        method_plan: &MethodPlan,
        step: Step,
        level: LevelViews,
        code: KernelCodeFn,
    ) -> Result<()> {
        let method = method_plan.method;
        let output = Self::kernel_output(method_plan.is_noisy(), &level)?;
        let weight = level.weight.filter(|_| method.writes_weight());
        let missing = || Error::Invariant("an image the plan uses was not made".into());
        match step {
            Step::Kernel(key) => {
                let views = KernelViews {
                    linear_depth: level.depth,
                    output,
                    normals: self.normals.map(|n| n.view),
                    bent_normals: self.bent.as_ref().map(|b| [b.image.view, b.base.view]),
                    weight,
                };
                self.kernels.ensure(key, || {
                    let code = code(method, key.normals, key.bent_normals)?;
                    if code.bent_normals != key.bent_normals {
                        return Err(Error::invalid(
                            "bent_normals",
                            "the measurement kernels write no bent normals: run them without",
                        ));
                    }
                    let shape = KernelShape {
                        orthographic: key.orthographic,
                        half_slices: key.half_slices,
                    };
                    AoKernel::new(ctx, method, &code, key.tile, views, shape)
                })
            }
            Step::Accumulate { in_denoise } => {
                let views = TemporalViews {
                    linear_depth: level.depth,
                    ao: output,
                    weight,
                    motion_vectors: self.motion_vectors,
                };
                let accumulation = match in_denoise {
                    None => Accumulation::InPlace,
                    Some(options) => Accumulation::InDenoise {
                        output: level.raw,
                        options,
                    },
                };
                // Each view's history is its own.
                (0..plan.views).try_for_each(|view| {
                    let key = TemporalKey::new(plan, method, in_denoise, view);
                    self.temporal.ensure(key, || {
                        let orthographic = key.orthographic;
                        TemporalPass::new(ctx, level.extent, views, orthographic, accumulation)
                    })
                })
            }
            Step::Denoise(denoise) => {
                let key = FilterKey::new(plan, denoise);
                let temporary = level.temporary;
                self.filters.ensure(key, || {
                    Ok(match denoise {
                        DenoiseStep::Separable => {
                            let views = BlurViews {
                                input: level.raw,
                                temporary: temporary.ok_or_else(missing)?,
                                output: level.raw,
                            };
                            Filter::Separable(BilateralBlur::new(
                                ctx,
                                plan.filter,
                                level.depth,
                                views,
                            )?)
                        }
                        DenoiseStep::Single { weighted } => {
                            // A weighted pass reads no noisy AO: its input's binding, absent
                            // from its SPIR-V, takes the AO image where there is no temporary.
                            let input = match weighted {
                                true => temporary.unwrap_or(level.raw),
                                false => temporary.ok_or_else(missing)?,
                            };
                            let views = [level.depth, input, level.raw];
                            let weight = level.weight.filter(|_| weighted);
                            Filter::Single(DenoisePass::new(ctx, plan.filter, views, weight)?)
                        }
                    })
                })
            }
            Step::BentBlur => {
                let bent = self.bent.as_ref().ok_or_else(missing)?;
                let temporary = bent.temporary.as_ref().ok_or_else(missing)?.view;
                let views = BlurViews {
                    input: bent.image.view,
                    temporary,
                    output: bent.image.view,
                };
                let (linear, base) = (self.linear_view, bent.base.view);
                let shared_span = plan.filter.shared_span;
                self.bent_blurs.ensure(shared_span, || {
                    BilateralBlur::for_bent_normals(ctx, shared_span, linear, views, base)
                })
            }
            Step::Upsample => {
                let controls = plan.controls_at == ControlsAt::Upsample;
                let (linear, full) = (self.linear_view, self.raw.view);
                let half = self.half.as_mut().ok_or_else(missing)?;
                let views = [linear, half.depth.view, half.raw.view, full];
                half.upsamples
                    .ensure(controls, || UpsamplePass::new(ctx, views, controls))
            }
            Step::Controls => {
                if self.controls.is_none() {
                    self.controls = Some(ControlsPass::new(ctx, self.linear_view, self.raw.view)?);
                }
                Ok(())
            }
        }
    }
}
