//! Linear depth at half width and height, for half-resolution AO (`glsl/downsample.comp`):
//! each half pixel takes the nearest geometry of the 2 x 2 full pixels it covers.
//!
//! Its uses ([`DownsamplePass::uses`]): full-resolution linear depth read as
//! [`Access::ComputeStorageRead`], the half-resolution image overwritten as
//! [`Access::ComputeStorageWrite`].

use std::sync::Arc;

use ash::vk;

use crate::error::Result;
use crate::settings::resolution::half_extent;
use crate::shader_constants::RESAMPLE_GROUP;
use crate::shaders;
use crate::vk::pipeline::{group_count, Binding, ComputeKernel};
use crate::vk::recorder::{check, Use};
use crate::vk::{Access, BarrierTracker, Context, ResourceId};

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

    /// How the pass uses the full and half images.
    pub fn uses((full, half): (ResourceId, ResourceId)) -> [Use; 2] {
        [
            Use::keep(full, Access::ComputeStorageRead),
            Use::overwrite(half, Access::ComputeStorageWrite),
        ]
    }

    /// Records the dispatch for a full image of `extent` after checking [`Self::uses`].
    ///
    /// # Safety
    /// `cmd` is recording on this device; the ids track the images this pass was bound to,
    /// the full one of `extent`, the half one of [`half_extent`] of it.
    pub unsafe fn record(
        &self,
        cmd: vk::CommandBuffer,
        tracker: &mut BarrierTracker,
        images: (ResourceId, ResourceId),
        extent: vk::Extent2D,
    ) -> Result<()> {
        check(tracker, &Self::uses(images))?;
        let half = half_extent(extent);
        let constants = DownsampleConstants {
            full_extent: [extent.width, extent.height],
            half_extent: [half.width, half.height],
        };
        // SAFETY: per the function's contract; the accesses were checked above.
        unsafe {
            self.kernel
                .dispatch(cmd, &constants, group_count(half, RESAMPLE_GROUP))
        }
    }
}
