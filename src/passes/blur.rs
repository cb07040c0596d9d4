//! The separable depth-aware (bilateral) blur: a horizontal pass into a temporary image,
//! then a vertical pass into the output (`glsl/blur.comp`).
//!
//! Their uses ([`Pass::uses`] of each [`BlurPass`]): the horizontal pass reads linear depth and the AO
//! input as [`Access::ComputeStorageRead`] and overwrites the temporary as
//! [`Access::ComputeStorageWrite`]; the vertical pass reads linear depth and the temporary
//! and overwrites the output.

use std::sync::Arc;

use ash::vk;

use super::{FilterOptions, Pass};
use crate::error::{Error, Result};
use crate::pass_id::{PassId, PassRecorder};
use crate::passes::controls::ControlValues;
use crate::shaders;
use crate::vk::pipeline::{Binding, ComputeKernel};
use crate::vk::recorder::Use;
use crate::vk::{Access, Context, ResourceId};

pub use crate::shader_constants::MAX_BLUR_RADIUS;
use crate::shader_constants::{BLUR_GROUP as GROUP, SPEC_CONTROLS, SPEC_SHARED_SPAN};

/// Push constants of `glsl/blur.comp` (std430 push block).
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct BlurConstants {
    /// Image width and height in pixels.
    pub extent: [u32; 2],
    /// Blur radius in pixels on each side.
    pub radius: u32,
    /// 1 for the vertical pass, 0 for the horizontal.
    pub vertical: u32,
    /// The AO radius in world units: the blur's depth tolerance is at most a tenth of it.
    pub world_radius: f32,
    /// The depth term's sharpness ([`crate::settings::controls::Controls::blur_sharpness`]): the
    /// depth deviation at which a weight reaches zero is divided by it.
    pub sharpness: f32,
    /// The artistic controls a vertical pass made to apply them applies to its result.
    pub controls: ControlValues,
}

/// What one blur pass takes besides its images.
#[derive(Debug, Clone, Copy)]
pub struct BlurParams {
    /// Blur radius in pixels on each side (1 to [`MAX_BLUR_RADIUS`]).
    pub radius: u32,
    /// The AO radius the input was computed with, world units.
    pub world_radius: f32,
    /// The depth term's sharpness.
    pub sharpness: f32,
    /// The controls, for a pass made to apply them ([`FilterOptions::controls`]).
    pub controls: ControlValues,
}

/// The images one blur reads and writes, by tracker id.
#[derive(Debug, Clone, Copy)]
pub struct BlurResources {
    /// Linear view depth, for the depth-aware weights.
    pub linear_depth: ResourceId,
    /// The unblurred AO, read by the horizontal pass.
    pub input: ResourceId,
    /// The horizontal pass's result, read by the vertical pass.
    pub temporary: ResourceId,
    /// The blurred AO, written by the vertical pass.
    pub output: ResourceId,
    /// For the blur of bent normals: the normals they bend from, read by both passes.
    pub normals: Option<ResourceId>,
}

/// Which of the two passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BlurAxis {
    /// Along rows, from the input into the temporary.
    Horizontal,
    /// Along columns, from the temporary into the output.
    Vertical,
}

/// One pass of the blur, along one axis.
pub struct BlurPass {
    kernel: ComputeKernel,
    axis: BlurAxis,
}

/// Both blur passes, bound to their images; the radius is given with each pass (a push
/// constant), so one blur serves every radius.
pub struct BilateralBlur {
    /// Along rows, from the input into the temporary.
    pub horizontal: BlurPass,
    /// Along columns, from the temporary into the output.
    pub vertical: BlurPass,
}

/// What one pass of a depth-aware filter (a blur pass, the one-pass denoise) takes besides
/// its images.
#[derive(Debug, Clone, Copy)]
pub struct FilterRun {
    /// The images' size.
    pub extent: vk::Extent2D,
    /// Its radius, depth weights and controls.
    pub params: BlurParams,
    /// The pixels whose result is used afterwards (the view inside a guard band; the whole
    /// image for the separable blur, which filters everything): the one-pass denoise
    /// computes these alone.
    pub used: vk::Rect2D,
}

impl BilateralBlur {
    /// A blur from `input` through `temporary` into `output` (which may be `input` itself:
    /// the horizontal pass has read it by then); `options` say whether it reads through a
    /// shared span and whether the vertical pass applies the artistic controls.
    pub fn new(
        ctx: &Arc<Context>,
        options: FilterOptions,
        linear_depth: vk::ImageView,
        images: BlurViews,
    ) -> Result<BilateralBlur> {
        Self::with_shader(ctx, shaders::BLUR_COMP, options, linear_depth, images, None)
    }

    /// The same blur of bent normals ([`crate::passes::ao_kernel::BENT_NORMAL_FORMAT`]
    /// images), with the same weights, of their bend from `normals` (the normals they bend
    /// from): the vertical pass adds each pixel's normal back and makes the sum unit length.
    pub fn for_bent_normals(
        ctx: &Arc<Context>,
        shared_span: bool,
        linear_depth: vk::ImageView,
        images: BlurViews,
        normals: vk::ImageView,
    ) -> Result<BilateralBlur> {
        let options = FilterOptions {
            shared_span,
            controls: false,
        };
        let spirv = shaders::BLUR_COMP_VECTORS;
        Self::with_shader(ctx, spirv, options, linear_depth, images, Some(normals))
    }

    fn with_shader(
        ctx: &Arc<Context>,
        spirv: &[u8],
        options: FilterOptions,
        linear_depth: vk::ImageView,
        views: BlurViews,
        normals: Option<vk::ImageView>,
    ) -> Result<BilateralBlur> {
        let bindings = vec![Binding::StorageImage; 3 + usize::from(normals.is_some())];
        let size = std::mem::size_of::<BlurConstants>() as u32;
        let pass = |axis: BlurAxis, [input, output]: [vk::ImageView; 2]| {
            let controls = options.controls && axis == BlurAxis::Vertical;
            let specialization = [
                (SPEC_SHARED_SPAN, u32::from(options.shared_span)),
                (SPEC_CONTROLS, u32::from(controls)),
            ];
            let kernel = ComputeKernel::new(ctx, spirv, &bindings, size, &specialization)?;
            let mut bound = vec![linear_depth, input, output];
            bound.extend(normals);
            // SAFETY: the set is new and unused; the owner drops the blur before the images.
            unsafe { kernel.bind_images(&bound) };
            Ok(BlurPass { kernel, axis })
        };
        Ok(BilateralBlur {
            horizontal: pass(BlurAxis::Horizontal, [views.input, views.temporary])?,
            vertical: pass(BlurAxis::Vertical, [views.temporary, views.output])?,
        })
    }

    /// Records both passes on `images`, timed as `ids` (horizontal, then vertical).
    ///
    /// # Safety
    /// As for [`Pass::run`].
    pub unsafe fn run(
        &self,
        rec: &mut PassRecorder,
        ids: [PassId; 2],
        images: &BlurResources,
        run: &FilterRun,
    ) -> Result<()> {
        for (pass, id) in [&self.horizontal, &self.vertical].into_iter().zip(ids) {
            // SAFETY: per the function's contract.
            unsafe { pass.run(rec, id, images, run)? };
        }
        Ok(())
    }
}

/// The views a blur is bound to besides linear depth.
#[derive(Debug, Clone, Copy)]
pub struct BlurViews {
    /// What the horizontal pass reads.
    pub input: vk::ImageView,
    /// Between the passes.
    pub temporary: vk::ImageView,
    /// What the vertical pass writes (may be `input`).
    pub output: vk::ImageView,
}

impl Pass for BlurPass {
    type Images = BlurResources;
    type Params = FilterRun;

    fn uses(&self, r: &BlurResources) -> Vec<Use> {
        let (input, output) = match self.axis {
            BlurAxis::Horizontal => (r.input, r.temporary),
            BlurAxis::Vertical => (r.temporary, r.output),
        };
        let mut uses = vec![
            Use::keep(r.linear_depth, Access::ComputeStorageRead),
            Use::keep(input, Access::ComputeStorageRead),
            Use::overwrite(output, Access::ComputeStorageWrite),
        ];
        uses.extend(r.normals.map(|n| Use::keep(n, Access::ComputeStorageRead)));
        uses
    }

    unsafe fn dispatch(
        &self,
        cmd: vk::CommandBuffer,
        _: &BlurResources,
        run: &FilterRun,
    ) -> Result<()> {
        let (extent, params) = (run.extent, &run.params);
        let radius = params.radius;
        if radius == 0 || radius > MAX_BLUR_RADIUS {
            return Err(Error::Invariant(format!("a blur pass of radius {radius}")));
        }
        let (length, across, vertical) = match self.axis {
            BlurAxis::Horizontal => (extent.width, extent.height, 0),
            BlurAxis::Vertical => (extent.height, extent.width, 1),
        };
        let constants = BlurConstants {
            extent: [extent.width, extent.height],
            radius,
            vertical,
            world_radius: params.world_radius,
            sharpness: params.sharpness,
            controls: params.controls,
        };
        // SAFETY: per the trait's contract.
        unsafe {
            self.kernel
                .dispatch(cmd, &constants, [length.div_ceil(GROUP), across, 1])
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn push_constants_are_ten_words() {
        assert_eq!(std::mem::size_of::<BlurConstants>(), 40);
    }
}
