//! Linear depth at half width and height, for half-resolution AO (`glsl/downsample.comp`):
//! each half pixel takes the nearest geometry of the 2 x 2 full pixels it covers.
//!
//! Its uses ([`Pass::uses`]): full-resolution linear depth read as
//! [`Access::ComputeStorageRead`], the half-resolution image overwritten as
//! [`Access::ComputeStorageWrite`].

use std::sync::Arc;

use ash::vk;

use super::Pass;
use crate::error::Result;
use crate::settings::resolution::half_extent;
use crate::shader_constants::RESAMPLE_GROUP;
use crate::shaders;
use crate::vk::pipeline::{group_count, Binding, ComputeKernel};
use crate::vk::recorder::Use;
use crate::vk::{Access, Context, ResourceId};

/// Push constants of `glsl/downsample.comp` (std430 push block).
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct DownsampleConstants {
    full_extent: [u32; 2],
    half_extent: [u32; 2],
}

/// The downsample kernel, bound to full- and half-resolution linear depth.
pub struct DownsamplePass {
    kernel: ComputeKernel,
}

impl DownsamplePass {
    /// Bound to two R32F storage views: full-resolution linear depth and the half image.
    pub fn new(
        ctx: &Arc<Context>,
        full: vk::ImageView,
        half: vk::ImageView,
    ) -> Result<DownsamplePass> {
        let kernel = ComputeKernel::new(
            ctx,
            shaders::DOWNSAMPLE_COMP,
            &[Binding::StorageImage, Binding::StorageImage],
            std::mem::size_of::<DownsampleConstants>() as u32,
            &[],
        )?;
        // SAFETY: the set is new and unused; the owner drops this pass before the images.
        unsafe { kernel.bind_images(&[full, half]) };
        Ok(DownsamplePass { kernel })
    }
}

/// The images one downsample reads and writes.
#[derive(Debug, Clone, Copy)]
pub struct DownsampleImages {
    /// Full-resolution linear depth, read as [`Access::ComputeStorageRead`].
    pub full: ResourceId,
    /// The half-resolution image, overwritten as [`Access::ComputeStorageWrite`].
    pub half: ResourceId,
}

impl Pass for DownsamplePass {
    type Images = DownsampleImages;
    /// The full image's size (the half one is [`half_extent`] of it).
    type Params = vk::Extent2D;

    fn uses(&self, images: &DownsampleImages) -> Vec<Use> {
        vec![
            Use::keep(images.full, Access::ComputeStorageRead),
            Use::overwrite(images.half, Access::ComputeStorageWrite),
        ]
    }

    unsafe fn dispatch(
        &self,
        cmd: vk::CommandBuffer,
        _: &DownsampleImages,
        extent: &vk::Extent2D,
    ) -> Result<()> {
        let half = half_extent(*extent);
        let constants = DownsampleConstants {
            full_extent: [extent.width, extent.height],
            half_extent: [half.width, half.height],
        };
        // SAFETY: per the trait's contract.
        unsafe {
            self.kernel
                .dispatch(cmd, &constants, group_count(half, RESAMPLE_GROUP))
        }
    }
}
