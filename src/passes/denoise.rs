//! The one-pass depth-aware denoise (`glsl/denoise.comp`): each pixel the mean of the 5 x 5
//! around it under tent and depth weights, from the kernels' noisy AO into the AO image
//! ([`crate::settings::denoise`] says when it runs instead of the separable blur).
//!
//! Its uses ([`Pass::uses`]): linear depth and the noisy AO (for a weighted pass,
//! gtao's, the weight image instead) read as [`Access::ComputeStorageRead`], the AO
//! overwritten as [`Access::ComputeStorageWrite`]. It denoises only
//! [`FilterRun::used`] (the view inside a guard band): the AO image outside it is left
//! undefined.

use std::sync::Arc;

use ash::vk;

use super::{FilterOptions, Pass};
use crate::error::Result;
use crate::passes::blur::FilterRun;
use crate::passes::controls::ControlValues;
use crate::shader_constants::{DENOISE_GROUP, DENOISE_ROWS, SPEC_CONTROLS, SPEC_SHARED_SPAN};
use crate::shaders;
use crate::vk::pipeline::{Binding, ComputeKernel};
use crate::vk::recorder::Use;
use crate::vk::{Access, Context, ResourceId};

/// Push constants of `glsl/denoise.comp` (std430 push block).
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct DenoiseConstants {
    extent: [u32; 2],
    world_radius: f32,
    sharpness: f32,
    controls: ControlValues,
    /// The region denoised: its first pixel and its size.
    origin: [i32; 2],
    size: [u32; 2],
}

/// The workgroups of a one-pass denoise (`glsl/denoise.comp`, with or without the
/// accumulation) over `extent`: each covers [`DENOISE_GROUP`] pixels across and
/// [`DENOISE_GROUP`] x [`DENOISE_ROWS`] down, as each invocation denoises that many rows.
pub(crate) fn denoise_groups(extent: vk::Extent2D) -> [u32; 3] {
    [
        extent.width.div_ceil(DENOISE_GROUP),
        extent.height.div_ceil(DENOISE_GROUP * DENOISE_ROWS),
        1,
    ]
}

/// The images of one denoise, by tracker id.
#[derive(Debug, Clone, Copy)]
pub struct DenoiseImages {
    /// Linear view depth, for the depth weights.
    pub linear_depth: ResourceId,
    /// The noisy AO (the kernel's, after any accumulation).
    pub input: ResourceId,
    /// The denoised AO written.
    pub output: ResourceId,
    /// The weight of each noisy value, for a weighted pass.
    pub weight: Option<ResourceId>,
}

/// The denoise kernel, bound to its three images (four when weighted).
pub struct DenoisePass {
    kernel: ComputeKernel,
    weighted: bool,
}

impl DenoisePass {
    /// Bound to linear depth (R32F), the noisy AO and the output
    /// ([`crate::chain::AO_FORMAT`], two different images), built with `options`. With
    /// `weight` (a
    /// [`crate::chain::WEIGHT_FORMAT`] view holding k_A with its weight) it reads k_A from
    /// there, not from the noisy AO, and each tap also weighs its pixel's weight.
    pub fn new(
        ctx: &Arc<Context>,
        options: FilterOptions,
        views: [vk::ImageView; 3],
        weight: Option<vk::ImageView>,
    ) -> Result<DenoisePass> {
        let (spirv, bindings): (&[u8], &[Binding]) = match weight {
            None => (shaders::DENOISE_COMP, &[Binding::StorageImage; 3]),
            Some(_) => (shaders::DENOISE_COMP_WEIGHTED, &[Binding::StorageImage; 4]),
        };
        let kernel = ComputeKernel::new(
            ctx,
            spirv,
            bindings,
            std::mem::size_of::<DenoiseConstants>() as u32,
            &[
                (SPEC_SHARED_SPAN, u32::from(options.shared_span)),
                (SPEC_CONTROLS, u32::from(options.controls)),
            ],
        )?;
        let mut bound = views.to_vec();
        bound.extend(weight);
        // SAFETY: the set is new and unused; the owner drops this pass before the images.
        unsafe { kernel.bind_images(&bound) };
        Ok(DenoisePass {
            kernel,
            weighted: weight.is_some(),
        })
    }
}

impl Pass for DenoisePass {
    type Images = DenoiseImages;
    /// Of the blur's parameters it takes the AO radius, the sharpness and the controls (its
    /// footprint is fixed: not the radius).
    type Params = FilterRun;

    /// A weighted pass reads k_A from the weight image, not the noisy AO (which it leaves
    /// alone, so that the next kernel's write of it waits on the write before, not on a read
    /// that never happened).
    fn uses(&self, images: &DenoiseImages) -> Vec<Use> {
        let values = images.weight.unwrap_or(images.input);
        vec![
            Use::keep(images.linear_depth, Access::ComputeStorageRead),
            Use::keep(values, Access::ComputeStorageRead),
            Use::overwrite(images.output, Access::ComputeStorageWrite),
        ]
    }

    unsafe fn dispatch(
        &self,
        cmd: vk::CommandBuffer,
        images: &DenoiseImages,
        run: &FilterRun,
    ) -> Result<()> {
        if self.weighted != images.weight.is_some() {
            return Err(crate::error::Error::Invariant(
                "the denoise's weight image does not match its kernel".into(),
            ));
        }
        let (extent, params, used) = (run.extent, &run.params, run.used);
        let constants = DenoiseConstants {
            extent: [extent.width, extent.height],
            world_radius: params.world_radius,
            sharpness: params.sharpness,
            controls: params.controls,
            origin: [used.offset.x, used.offset.y],
            size: [used.extent.width, used.extent.height],
        };
        // Only the pixels whose result is used are denoised (their taps read around them).
        // SAFETY: per the trait's contract.
        unsafe {
            self.kernel
                .dispatch(cmd, &constants, denoise_groups(used.extent))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn denoise_groups_cover_every_row_of_sizes_that_are_not_multiples() {
        let e = |width, height| vk::Extent2D { width, height };
        // A group covers 8 pixels across and 16 down (two rows an invocation).
        assert_eq!(denoise_groups(e(1, 1)), [1, 1, 1]);
        assert_eq!(denoise_groups(e(8, 16)), [1, 1, 1]);
        assert_eq!(denoise_groups(e(9, 17)), [2, 2, 1]);
        assert_eq!(denoise_groups(e(324, 184)), [41, 12, 1]);
    }
}
