//! The separable depth-aware (bilateral) blur: a horizontal pass into a temporary image,
//! then a vertical pass into the output (`glsl/blur.comp`).
//!
//! Their uses ([`BilateralBlur::uses`]): the horizontal pass reads linear depth and the AO
//! input as [`Access::ComputeStorageRead`] and overwrites the temporary as
//! [`Access::ComputeStorageWrite`]; the vertical pass reads linear depth and the temporary
//! and overwrites the output.

use std::sync::Arc;

use ash::vk;

use crate::error::{Error, Result};
use crate::passes::controls::ControlValues;
use crate::shaders;
use crate::vk::pipeline::{Binding, ComputeKernel};
use crate::vk::recorder::{check, Use};
use crate::vk::{Access, BarrierTracker, Context, ResourceId};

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
    /// The controls, for a vertical pass made to apply them ([`BilateralBlur::new`]).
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

/// Both blur passes, bound to their images; the radius is given with each pass (a push
/// constant), so one blur serves every radius.
pub struct BilateralBlur {
    horizontal: ComputeKernel,
    vertical: ComputeKernel,
}

impl BilateralBlur {
    /// A blur from `input` through `temporary` into `output` (which may be `input` itself:
    /// the horizontal pass has read it by then). `shared_span`: each workgroup loads its span
    /// into shared memory first (for GPUs); otherwise every tap reads the images (faster on
    /// CPU devices; the same result). `controls`: the vertical pass applies the artistic
    /// controls to its result.
    pub fn new(
        ctx: &Arc<Context>,
        (shared_span, controls): (bool, bool),
        linear_depth: vk::ImageView,
        input: vk::ImageView,
        temporary: vk::ImageView,
        output: vk::ImageView,
    ) -> Result<BilateralBlur> {
        let views = [linear_depth, input, temporary, output];
        Self::with_shader(
            ctx,
            shaders::BLUR_COMP,
            (shared_span, controls),
            views,
            None,
        )
    }

    /// The same blur of bent normals ([`crate::passes::ao_kernel::BENT_NORMAL_FORMAT`]
    /// images, `input` through `temporary` into `output`), with the same weights, of their
    /// bend from `normals` (the normals they bend from): the vertical pass adds each
    /// pixel's normal back and makes the sum unit length.
    pub fn for_bent_normals(
        ctx: &Arc<Context>,
        shared_span: bool,
        linear_depth: vk::ImageView,
        (input, temporary, output): (vk::ImageView, vk::ImageView, vk::ImageView),
        normals: vk::ImageView,
    ) -> Result<BilateralBlur> {
        let views = [linear_depth, input, temporary, output];
        let spirv = shaders::BLUR_COMP_VECTORS;
        Self::with_shader(ctx, spirv, (shared_span, false), views, Some(normals))
    }

    fn with_shader(
        ctx: &Arc<Context>,
        spirv: &[u8],
        (shared_span, controls): (bool, bool),
        [linear_depth, input, temporary, output]: [vk::ImageView; 4],
        normals: Option<vk::ImageView>,
    ) -> Result<BilateralBlur> {
        let bindings = vec![Binding::StorageImage; 3 + usize::from(normals.is_some())];
        let size = std::mem::size_of::<BlurConstants>() as u32;
        let kernel = |controls: bool| {
            let specialization = [
                (SPEC_SHARED_SPAN, u32::from(shared_span)),
                (SPEC_CONTROLS, u32::from(controls)),
            ];
            ComputeKernel::new(ctx, spirv, &bindings, size, &specialization)
        };
        let (horizontal, vertical) = (kernel(false)?, kernel(controls)?);
        // SAFETY: the sets are new and unused; the owner drops the blur before the images.
        unsafe {
            let with_normals = |views: [vk::ImageView; 3]| {
                let mut all = views.to_vec();
                all.extend(normals);
                all
            };
            horizontal.bind_images(&with_normals([linear_depth, input, temporary]));
            vertical.bind_images(&with_normals([linear_depth, temporary, output]));
        }
        Ok(BilateralBlur {
            horizontal,
            vertical,
        })
    }

    /// How one pass uses the images.
    pub fn uses(axis: BlurAxis, r: &BlurResources) -> Vec<Use> {
        let (input, output) = match axis {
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

    /// Records one pass after checking [`Self::uses`] against the tracker.
    ///
    /// # Safety
    /// `cmd` is recording on this device; `resources` track the images this blur was
    /// created with, of the given extent.
    pub unsafe fn record(
        &self,
        cmd: vk::CommandBuffer,
        tracker: &mut BarrierTracker,
        (axis, resources): (BlurAxis, &BlurResources),
        extent: vk::Extent2D,
        params: &BlurParams,
    ) -> Result<()> {
        let radius = params.radius;
        if radius == 0 || radius > MAX_BLUR_RADIUS {
            return Err(Error::Invariant(format!("a blur pass of radius {radius}")));
        }
        check(tracker, &Self::uses(axis, resources))?;
        let (kernel, length, across, vertical) = match axis {
            BlurAxis::Horizontal => (&self.horizontal, extent.width, extent.height, 0),
            BlurAxis::Vertical => (&self.vertical, extent.height, extent.width, 1),
        };
        let constants = BlurConstants {
            extent: [extent.width, extent.height],
            radius,
            vertical,
            world_radius: params.world_radius,
            sharpness: params.sharpness,
            controls: params.controls,
        };
        // SAFETY: per the function's contract; the accesses were checked above.
        unsafe { kernel.dispatch(cmd, &constants, [length.div_ceil(GROUP), across, 1]) }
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
