//! Half-resolution AO back to full resolution (`glsl/upsample.comp`): a bilinear blend of
//! the four half pixels around each pixel, weighted by how close their depth is to the
//! pixel's own, so that AO does not cross depth steps; background stays exactly 1.
//!
//! Its uses ([`Pass::uses`]): full- and half-resolution linear depth and the half
//! AO read as [`Access::ComputeStorageRead`], the full AO overwritten as
//! [`Access::ComputeStorageWrite`].

use std::sync::Arc;

use ash::vk;

use super::Pass;
use crate::error::Result;
use crate::passes::controls::ControlValues;
use crate::settings::resolution::half_extent;
use crate::shader_constants::{RESAMPLE_GROUP, SPEC_CONTROLS};
use crate::shaders;
use crate::vk::pipeline::{group_count, Binding, ComputeKernel};
use crate::vk::recorder::Use;
use crate::vk::{Access, Context, ResourceId};

/// Push constants of `glsl/upsample.comp` (std430 push block).
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct UpsampleConstants {
    full_extent: [u32; 2],
    half_extent: [u32; 2],
    world_radius: f32,
    controls: ControlValues,
}

/// The images of one upsample, by tracker id.
#[derive(Debug, Clone, Copy)]
pub struct UpsampleImages {
    /// Full-resolution linear depth.
    pub full_depth: ResourceId,
    /// Half-resolution linear depth (what the kernel saw).
    pub half_depth: ResourceId,
    /// The half-resolution AO.
    pub half_ao: ResourceId,
    /// The full-resolution AO written.
    pub full_ao: ResourceId,
}

/// The upsample kernel, bound to its four images.
pub struct UpsamplePass {
    kernel: ComputeKernel,
}

impl UpsamplePass {
    /// Bound to full and half linear depth (R32F), the half AO and the full AO
    /// ([`crate::chain::AO_FORMAT`]), in that order; `controls`: it applies the artistic
    /// controls to its result.
    pub fn new(
        ctx: &Arc<Context>,
        views: [vk::ImageView; 4],
        controls: bool,
    ) -> Result<UpsamplePass> {
        let kernel = ComputeKernel::new(
            ctx,
            shaders::UPSAMPLE_COMP,
            &[Binding::StorageImage; 4],
            std::mem::size_of::<UpsampleConstants>() as u32,
            &[(SPEC_CONTROLS, u32::from(controls))],
        )?;
        // SAFETY: the set is new and unused; the owner drops this pass before the images.
        unsafe { kernel.bind_images(&views) };
        Ok(UpsamplePass { kernel })
    }
}

/// What one upsample takes besides its images.
#[derive(Debug, Clone, Copy)]
pub struct UpsampleParams {
    /// The full image's size (the half one is [`half_extent`] of it).
    pub extent: vk::Extent2D,
    /// The AO radius, world units.
    pub world_radius: f32,
    /// The artistic controls a pass made to apply them applies.
    pub controls: ControlValues,
}

impl Pass for UpsamplePass {
    type Images = UpsampleImages;
    type Params = UpsampleParams;

    fn uses(&self, images: &UpsampleImages) -> Vec<Use> {
        vec![
            Use::keep(images.full_depth, Access::ComputeStorageRead),
            Use::keep(images.half_depth, Access::ComputeStorageRead),
            Use::keep(images.half_ao, Access::ComputeStorageRead),
            Use::overwrite(images.full_ao, Access::ComputeStorageWrite),
        ]
    }

    unsafe fn dispatch(
        &self,
        cmd: vk::CommandBuffer,
        _: &UpsampleImages,
        params: &UpsampleParams,
    ) -> Result<()> {
        let extent = params.extent;
        let half = half_extent(extent);
        let constants = UpsampleConstants {
            full_extent: [extent.width, extent.height],
            half_extent: [half.width, half.height],
            world_radius: params.world_radius,
            controls: params.controls,
        };
        // SAFETY: per the trait's contract.
        unsafe {
            self.kernel
                .dispatch(cmd, &constants, group_count(extent, RESAMPLE_GROUP))
        }
    }
}
