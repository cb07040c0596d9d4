//! Recording the chain: the plan's steps, each declared where it is recorded (its pass, its
//! images, its constants), after the frame's images are tracked once.

use ash::vk;

use super::plan::{whole, ControlsAt, DenoiseStep, KernelKey, MethodPlan, Plan, Step};
use super::stage::{AoStage, Filter, FilterKey, TemporalKey};
use super::{AoChain, ChainFrame, ChainInputs, ChainResult, History};
use crate::error::{Error, Result};
use crate::pass_id::{PassId, PassRecorder};
use crate::passes::ao_kernel::{AoConstants, KernelImages, KernelParams};
use crate::passes::blur::{BlurParams, BlurResources, FilterRun};
use crate::passes::controls::{ControlConstants, ControlValues, ControlsImages};
use crate::passes::denoise::DenoiseImages;
use crate::passes::downsample::DownsampleImages;
use crate::passes::linear_depth::{LinearDepthImages, LinearDepthParams};
use crate::passes::temporal::{TemporalConstants, TemporalImages, TemporalParams};
use crate::passes::upsample::{UpsampleImages, UpsampleParams};
use crate::passes::{FilterOptions, Pass};
use crate::settings::method::Method;
use crate::settings::resolution::{half_extent, Resolution};
use crate::settings::AoSettings;
use crate::vk::{Access, BarrierTracker, ResourceId};

/// The tracker ids of the images the kernels, accumulation and denoise run on.
#[derive(Debug, Clone, Copy)]
struct LevelIds {
    depth: ResourceId,
    raw: ResourceId,
    temporary: Option<ResourceId>,
    weight: Option<ResourceId>,
    extent: vk::Extent2D,
}

impl LevelIds {
    /// What a method's kernel and accumulation write: the AO image, or for a `noisy` one
    /// ([`MethodPlan::is_noisy`]) the one-pass denoise's input.
    fn kernel_output(&self, noisy: bool) -> Result<ResourceId> {
        match noisy {
            false => Ok(self.raw),
            true => self.temporary.ok_or_else(missing),
        }
    }
}

/// The tracker ids of the bent normals' images.
#[derive(Debug, Clone, Copy)]
struct BentIds {
    image: ResourceId,
    base: ResourceId,
    temporary: Option<ResourceId>,
}

/// The frame's tracker ids of every image the plan uses.
#[derive(Debug, Clone, Copy)]
struct FrameIds {
    /// Full-resolution linear depth.
    linear: ResourceId,
    /// The AO every result is in.
    raw: ResourceId,
    /// Half-resolution linear depth and AO.
    half: Option<[ResourceId; 2]>,
    level: LevelIds,
    bent: Option<BentIds>,
}

/// What every step of one method reads of the frame.
struct MethodFrame<'a> {
    stage: &'a AoStage,
    plan: &'a Plan,
    ids: &'a FrameIds,
    inputs: &'a ChainInputs,
    frame: &'a ChainFrame,
    settings: &'a AoSettings,
    /// The full-resolution size.
    extent: vk::Extent2D,
    /// The pixels whose results are read ([`super::ChainDesc::view`]).
    view: vk::Rect2D,
    /// The view's history.
    history: History,
}

fn missing() -> Error {
    Error::Invariant("an image or pass the plan uses was not made".into())
}

impl FrameIds {
    /// Tracks the stage's images that `plan` uses as `earlier` (every one is written
    /// before it is read in the frame: [`ChainFrame::intermediates_before`]).
    fn track(
        stage: &AoStage,
        plan: &Plan,
        tracker: &mut BarrierTracker,
        (linear, earlier): (ResourceId, Access),
        extent: vk::Extent2D,
    ) -> Result<FrameIds> {
        let raw = stage.raw.track(tracker, "ao", earlier);
        let half = match (plan.resolution, &stage.half) {
            (Resolution::Full, _) => None,
            (Resolution::Half, Some(half)) => Some([
                half.depth.track(tracker, "half linear depth", earlier),
                half.raw.track(tracker, "half ao", earlier),
            ]),
            (Resolution::Half, None) => return Err(missing()),
        };
        let images = stage.level_images(plan.resolution);
        let weight = images.weight.as_ref().filter(|_| plan.images.weight);
        let weight = weight.map(|image| image.track(tracker, "ao weight", earlier));
        let temporary = images.blur_temporary.as_ref();
        let temporary = temporary.filter(|_| plan.images.blur_temporary);
        let temporary = temporary.map(|image| image.track(tracker, "ao blur temporary", earlier));
        let (depth, level_raw, level_extent) = match half {
            Some([depth, raw]) => (depth, raw, half_extent(extent)),
            None => (linear, raw, extent),
        };
        let bent = match (&stage.bent, plan.images.bent_normals) {
            (Some(bent), true) => Some(BentIds {
                image: bent.image.track(tracker, "bent normals", earlier),
                base: bent.base.track(tracker, "bent normal base", earlier),
                temporary: bent
                    .temporary
                    .as_ref()
                    .filter(|_| plan.images.bent_blur_temporary)
                    .map(|t| t.track(tracker, "bent normal blur temporary", earlier)),
            }),
            (None, true) => return Err(missing()),
            (_, false) => None,
        };
        Ok(FrameIds {
            linear,
            raw,
            half,
            level: LevelIds {
                depth,
                raw: level_raw,
                temporary,
                weight,
                extent: level_extent,
            },
            bent,
        })
    }
}

impl MethodFrame<'_> {
    /// Records `method`'s steps; returns its result.
    ///
    /// # Safety
    /// As for [`AoChain::record`].
    unsafe fn record(
        &self,
        rec: &mut PassRecorder,
        method: &MethodPlan,
    ) -> Result<ChainResult<'_>> {
        let m = method.method;
        let mut constants = AoConstants::new(
            self.settings,
            m,
            self.ids.level.extent,
            self.frame.frustum,
            self.frame.noise,
            self.frame.depth_error,
        );
        if self.plan.resolution == Resolution::Half {
            // The clamp bounds the same reach on screen as at full resolution.
            constants.max_radius_px *= 0.5;
        }
        let params = BlurParams {
            radius: self.plan.blur_radius,
            world_radius: constants.radius,
            sharpness: self.settings.controls.blur_sharpness as f32,
            controls: ControlValues::of(&self.settings.controls),
        };
        let mut bent_normals = None;
        for &step in &method.steps {
            // SAFETY: per the function's contract.
            unsafe {
                match step {
                    Step::Kernel(key) => {
                        bent_normals = self.ids.bent.filter(|_| key.bent_normals);
                        let region =
                            method.kernel_region(self.view, self.extent, self.ids.level.extent);
                        self.kernel(rec, m, key, (&constants, region), bent_normals)?;
                    }
                    Step::Accumulate { in_denoise } => {
                        self.accumulate(rec, method, in_denoise, &params)?
                    }
                    Step::Denoise(denoise) => self.denoise(rec, m, denoise, &params)?,
                    Step::BentBlur => self.bent_blur(rec, m, &params)?,
                    Step::Upsample => self.upsample(rec, m, &params)?,
                    Step::Controls => self.controls(rec, m, &params)?,
                }
            }
        }
        Ok(ChainResult {
            method: m,
            id: self.ids.raw,
            image: &self.stage.raw,
            bent_normals: match (bent_normals, &self.stage.bent) {
                (Some(ids), Some(bent)) => Some((ids.image, &bent.image)),
                _ => None,
            },
        })
    }

    /// # Safety
    /// As for [`AoChain::record`].
    unsafe fn kernel(
        &self,
        rec: &mut PassRecorder,
        method: Method,
        key: KernelKey,
        (constants, region): (&AoConstants, vk::Rect2D),
        bent: Option<BentIds>,
    ) -> Result<()> {
        let kernel = self.stage.kernels.built(&key, "the kernel")?;
        let level = &self.ids.level;
        let images = KernelImages {
            linear_depth: level.depth,
            output: level.kernel_output(key.noisy)?,
            normals: self.inputs.normals,
            bent_normals: bent.map(|b| [b.image, b.base]),
            weight: level.weight.filter(|_| method.writes_weight()),
        };
        let params = KernelParams {
            constants: *constants,
            region,
            normal_to_view: self.frame.normal_to_view,
        };
        // SAFETY: per the function's contract; the kernel was made for these images.
        unsafe { kernel.run(rec, PassId::Kernel(method), &images, &params) }
    }

    /// # Safety
    /// As for [`AoChain::record`].
    unsafe fn accumulate(
        &self,
        rec: &mut PassRecorder,
        method: &MethodPlan,
        in_denoise: Option<FilterOptions>,
        params: &BlurParams,
    ) -> Result<()> {
        let (noisy, method) = (method.is_noisy(), method.method);
        let key = TemporalKey::new(self.plan, method, in_denoise, self.inputs.view);
        let pass = self.stage.temporal.built(&key, "the accumulation")?;
        let level = &self.ids.level;
        let parity = self.history.parity;
        let (history_in, history_out) = pass.track(rec.tracker, parity);
        let (denoised, id) = match in_denoise {
            None => (None, PassId::Temporal(method)),
            Some(_) => (Some(level.raw), PassId::TemporalDenoise(method)),
        };
        let images = TemporalImages {
            linear_depth: level.depth,
            ao: level.kernel_output(noisy)?,
            denoised,
            history_in,
            history_out,
            motion_vectors: self.inputs.motion_vectors,
            weight: level.weight.filter(|_| method.writes_weight()),
        };
        let motion = &self.frame.motion;
        let constants = TemporalConstants {
            previous_from_current: motion.affine_rows(),
            extent: [level.extent.width, level.extent.height],
            frustum: motion.frustum,
            previous_frustum: motion.previous_frustum,
            motion_scale: motion.motion_scale,
            max_frames: self.settings.temporal_frames as f32,
            history_valid: u32::from(self.history.valid),
            world_radius: params.world_radius,
            sharpness: params.sharpness,
            controls: params.controls,
        };
        let params = TemporalParams { parity, constants };
        // SAFETY: per the function's contract; the pass was made for these images.
        unsafe { pass.run(rec, id, &images, &params) }
    }

    /// # Safety
    /// As for [`AoChain::record`].
    unsafe fn denoise(
        &self,
        rec: &mut PassRecorder,
        method: Method,
        denoise: DenoiseStep,
        params: &BlurParams,
    ) -> Result<()> {
        let key = FilterKey::new(self.plan, denoise);
        let level = &self.ids.level;
        let temporary = level.temporary.ok_or_else(missing);
        // At full resolution only the view's results are read; half resolution's are
        // upsampled from all of them.
        let used = match level.extent == self.extent {
            true => self.view,
            false => whole(level.extent),
        };
        let run = FilterRun {
            extent: level.extent,
            params: *params,
            used,
        };
        match self.stage.filters.built(&key, "the denoise")? {
            Filter::Separable(blur) => {
                let images = BlurResources {
                    linear_depth: level.depth,
                    input: level.raw,
                    temporary: temporary?,
                    output: level.raw,
                    normals: None,
                };
                let ids = [PassId::BlurHorizontal(method), PassId::BlurVertical(method)];
                // SAFETY: per the function's contract; the blur was made for these images.
                unsafe { blur.run(rec, ids, &images, &run) }
            }
            Filter::Single(pass) => {
                let weighted = matches!(denoise, DenoiseStep::Single { weighted: true });
                // A weighted pass reads its weight image, not the noisy AO (its kernel wrote
                // the AO image, which it overwrites).
                let input = match weighted {
                    true => level.raw,
                    false => temporary?,
                };
                let images = DenoiseImages {
                    linear_depth: level.depth,
                    input,
                    output: level.raw,
                    weight: level.weight.filter(|_| weighted),
                };
                // SAFETY: per the function's contract; the pass was made for these images.
                unsafe { pass.run(rec, PassId::Denoise(method), &images, &run) }
            }
        }
    }

    /// The bent normals' blur, with the AO's weights (bent normals are full resolution
    /// only: the level is the full one).
    ///
    /// # Safety
    /// As for [`AoChain::record`].
    unsafe fn bent_blur(
        &self,
        rec: &mut PassRecorder,
        method: Method,
        params: &BlurParams,
    ) -> Result<()> {
        let blur = self
            .stage
            .bent_blurs
            .built(&self.plan.filter.shared_span, "the bent blur")?;
        let bent = self.ids.bent.ok_or_else(missing)?;
        let images = BlurResources {
            linear_depth: self.ids.linear,
            input: bent.image,
            temporary: bent.temporary.ok_or_else(missing)?,
            output: bent.image,
            normals: Some(bent.base),
        };
        let run = FilterRun {
            extent: self.extent,
            params: *params,
            used: whole(self.extent),
        };
        let ids = [
            PassId::BentBlurHorizontal(method),
            PassId::BentBlurVertical(method),
        ];
        // SAFETY: per the function's contract; the blur was made for these images.
        unsafe { blur.run(rec, ids, &images, &run) }
    }

    /// # Safety
    /// As for [`AoChain::record`].
    unsafe fn upsample(
        &self,
        rec: &mut PassRecorder,
        method: Method,
        params: &BlurParams,
    ) -> Result<()> {
        let half = self.stage.half.as_ref().ok_or_else(missing)?;
        let controls = self.plan.controls_at == ControlsAt::Upsample;
        let pass = half.upsamples.built(&controls, "the upsample")?;
        let [half_depth, half_ao] = self.ids.half.ok_or_else(missing)?;
        let images = UpsampleImages {
            full_depth: self.ids.linear,
            half_depth,
            half_ao,
            full_ao: self.ids.raw,
        };
        let params = UpsampleParams {
            extent: self.extent,
            world_radius: params.world_radius,
            controls: params.controls,
        };
        // SAFETY: per the function's contract; the pass was made for these images.
        unsafe { pass.run(rec, PassId::Upsample(method), &images, &params) }
    }

    /// # Safety
    /// As for [`AoChain::record`].
    unsafe fn controls(
        &self,
        rec: &mut PassRecorder,
        method: Method,
        params: &BlurParams,
    ) -> Result<()> {
        let pass = self.stage.controls.as_ref().ok_or_else(missing)?;
        let images = ControlsImages {
            linear_depth: self.ids.linear,
            ao: self.ids.raw,
        };
        let constants = ControlConstants {
            extent: [self.extent.width, self.extent.height],
            values: params.controls,
        };
        // SAFETY: per the function's contract; the pass was made for these images.
        unsafe { pass.run(rec, PassId::Controls(method), &images, &constants) }
    }
}

impl AoChain {
    /// Records every pass of the plan: linearisation (if any), the downsample, then each
    /// method's steps, calling `each_result` with each method's result before the next
    /// method reuses the intermediates. `inputs` track the images the chain was created
    /// with; returns the id of the linear depth the kernels read (the depth itself for
    /// linear input).
    ///
    /// # Safety
    /// `rec` records on the chain's device, outside a render pass; the depth image is alive
    /// until the recorded work has finished, and so is the chain.
    pub unsafe fn record(
        &mut self,
        rec: &mut PassRecorder,
        inputs: ChainInputs,
        frame: &ChainFrame,
        mut each_result: impl FnMut(&mut PassRecorder, ChainResult) -> Result<()>,
    ) -> Result<ResourceId> {
        let (extent, view) = self.frame_area(frame.extent)?;
        let index = inputs.view as usize;
        let views = self.views();
        let history = self
            .histories
            .get_mut(index)
            .ok_or_else(|| Error::Invariant(format!("view {index} of a chain of {views}")))?;
        if extent != history.extent {
            history.valid = false;
        }
        let history = *history;
        // A view after the first finds the intermediates as the view before it left them.
        let before = match inputs.view {
            0 => frame.intermediates_before(),
            _ => Access::EarlierFrames,
        };
        // SAFETY: per the function's contract.
        let linear = unsafe { self.record_linearization(rec, &inputs, frame, before)? };
        let (Some(stage), false) = (&self.ao, self.plan.methods.is_empty()) else {
            return Ok(linear);
        };
        if frame.mapping.orthographic != self.plan.orthographic {
            return Err(Error::Invariant(
                "the frame's projection is not the one the kernels were prepared for".into(),
            ));
        }
        let ids = FrameIds::track(stage, &self.plan, rec.tracker, (linear, before), extent)?;
        if let (Some(half), Some([half_depth, _])) = (&stage.half, ids.half) {
            let images = DownsampleImages {
                full: linear,
                half: half_depth,
            };
            // SAFETY: per the function's contract; the pass was made for these images.
            unsafe {
                half.downsample
                    .run(rec, PassId::Downsample, &images, &extent)?
            };
        }
        let method_frame = MethodFrame {
            stage,
            plan: &self.plan,
            ids: &ids,
            inputs: &inputs,
            frame,
            settings: &self.settings,
            extent,
            view,
            history,
        };
        for method in &self.plan.methods {
            // SAFETY: per the function's contract.
            let result = unsafe { method_frame.record(rec, method)? };
            each_result(rec, result)?;
        }
        self.history_written(inputs.view, extent);
        Ok(linear)
    }

    /// A frame's extent ([`ChainFrame::extent`]) and the view inside it, checked: what a
    /// frame of `extent` runs over and hands out.
    pub fn frame_area(&self, extent: vk::Extent2D) -> Result<(vk::Extent2D, vk::Rect2D)> {
        let (e, full) = (extent, self.extent);
        if e == full {
            return Ok((e, self.view));
        }
        if e.width == 0 || e.height == 0 || e.width > full.width || e.height > full.height {
            return Err(Error::invalid(
                "frame extent",
                format!(
                    "{}x{} is not a part of the {}x{} images (dynamic resolution takes 1 to \
                     their size on each axis)",
                    e.width, e.height, full.width, full.height
                ),
            ));
        }
        if self.view != whole(full) {
            return Err(Error::invalid(
                "frame extent",
                "dynamic resolution takes the whole image as the view (no guard band view)",
            ));
        }
        Ok((e, whole(e)))
    }

    /// The linearisation of stored depth, if the chain has one; returns the id of the
    /// linear depth the kernels read.
    ///
    /// # Safety
    /// As for [`Self::record`].
    unsafe fn record_linearization(
        &self,
        rec: &mut PassRecorder,
        inputs: &ChainInputs,
        frame: &ChainFrame,
        before: Access,
    ) -> Result<ResourceId> {
        let Some(l) = &self.linearization else {
            return Ok(inputs.depth);
        };
        let pass = l.passes.get(inputs.view as usize).ok_or_else(missing)?;
        let linear = l.image.track(rec.tracker, "linear depth", before);
        let images = LinearDepthImages {
            depth: inputs.depth,
            linear,
        };
        let params = LinearDepthParams {
            extent: frame.extent,
            mapping: frame.mapping,
        };
        // SAFETY: per the function's contract; the pass was made for these images.
        unsafe { pass.run(rec, PassId::LinearDepth, &images, &params)? };
        Ok(linear)
    }

    /// After `view`'s frame of `extent` that accumulated: its next frame reads what this
    /// one wrote.
    fn history_written(&mut self, view: u32, extent: vk::Extent2D) {
        if self.settings.temporal_frames == 0 {
            return;
        }
        let history = &mut self.histories[view as usize];
        let written = 1 - history.parity;
        *history = History {
            parity: written,
            valid: true,
            extent,
        };
        if let Some(ao) = &mut self.ao {
            for method in &self.plan.methods {
                for step in &method.steps {
                    if let Step::Accumulate { in_denoise } = *step {
                        let key = TemporalKey::new(&self.plan, method.method, in_denoise, view);
                        if let Some(pass) = ao.temporal.get_mut(&key) {
                            pass.mark_written(written);
                        }
                    }
                }
            }
        }
    }
}
