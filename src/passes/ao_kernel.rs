//! The AO kernels: `ssao` (Crytek sphere), `hemi` (normal-oriented hemisphere), `hbao`
//! (horizon-based) and `gtao` (ground-truth-based horizons). All four share one host side:
//! the same bindings and push constants, each reading linear depth through the shared depth
//! tile; they differ only in their shader ([`Method::shader`]).
//!
//! Its uses ([`AoKernel::uses`]): linear depth read as [`Access::ComputeStorageRead`]
//! (`imageLoad`: on CPU devices an image load costs about half a sampled fetch, which handles
//! mip levels per lane); the AO image (R32F, k_A) overwritten as
//! [`Access::ComputeStorageWrite`].

use std::borrow::Cow;
use std::sync::Arc;

use ash::vk;

use super::tile::DepthTile;
use crate::error::Result;
use crate::method::Method;
use crate::shader_constants::{
    SPEC_PROBE_CLASS, SPEC_SKIP_EMPTY, SPEC_TILE_APRON, SPEC_TILE_GROUP, SPEC_USE_TILE,
};
use crate::vk::pipeline::{Binding, ComputeKernel};
use crate::vk::recorder::{check, Use};
use crate::vk::{Access, BarrierTracker, Context, ResourceId};

/// Push constants of `glsl/ao_inputs.glsl` (std430 push block).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct AoConstants {
    /// Rendered image width and height in pixels.
    pub extent: [u32; 2],
    /// `(focal / aspect, focal)` of the projection.
    pub proj_scale: [f32; 2],
    /// Occlusion radius in world units.
    pub radius: f32,
    /// Samples per pixel (`ssao` and `hemi`).
    pub samples: u32,
    /// Directions, or slices for `gtao` (`hbao` and `gtao`).
    pub directions: u32,
    /// Steps per direction, per side for `gtao` (`hbao` and `gtao`).
    pub steps: u32,
    /// The most pixels the radius may project to (`hbao` and `gtao`).
    pub max_radius_px: f32,
    /// World units behind each depth sample; 0 means infinitely thick.
    pub thickness: f32,
    /// Sine of the tangent bias angle (`hbao` and `gtao`).
    pub sin_bias: f32,
    /// The frame's rotation offset ([`crate::noise::FrameNoise::rotation`]).
    pub rotation_noise: f32,
    /// The frame's jitter offset ([`crate::noise::FrameNoise::jitter`]).
    pub jitter_noise: f32,
    /// [`crate::depth_error::DepthError::sq`] of the frame's depth.
    pub depth_error_sq: f32,
    /// [`crate::depth_error::DepthError::lin`] of the frame's depth.
    pub depth_error_lin: f32,
}

/// What runs in a method's kernel slot: its SPIR-V and the specialization constants after
/// the tile's. A method's own kernel unless the measurement code swaps in another.
#[derive(Debug, Clone)]
pub(crate) struct KernelCode {
    /// The shader.
    pub spirv: Cow<'static, [u8]>,
    /// Background pixels return 1 at once (specialization constant 3); false only to
    /// measure what that saves.
    pub skip_empty: bool,
    /// Specialization constant 4, read only by the arithmetic probe.
    pub probe_class: u32,
}

impl KernelCode {
    /// The method's own kernel.
    pub fn of(method: Method) -> Result<KernelCode> {
        Ok(KernelCode {
            spirv: Cow::Borrowed(method.shader()?),
            skip_empty: true,
            probe_class: 0,
        })
    }
}

/// One AO kernel, bound to its input and output images.
pub struct AoKernel {
    method: Method,
    tile: DepthTile,
    kernel: ComputeKernel,
}

impl AoKernel {
    /// The kernel of a screen-space `method` (an error for [`Method::Reference`]), bound to
    /// a linear depth view and an R32F output view, both storage images.
    pub fn new(
        ctx: &Arc<Context>,
        method: Method,
        tile: DepthTile,
        linear_depth: vk::ImageView,
        output: vk::ImageView,
    ) -> Result<AoKernel> {
        Self::with_code(
            ctx,
            method,
            &KernelCode::of(method)?,
            tile,
            (linear_depth, output),
        )
    }

    /// As [`Self::new`], running `code` in the method's slot.
    pub(crate) fn with_code(
        ctx: &Arc<Context>,
        method: Method,
        code: &KernelCode,
        tile: DepthTile,
        (linear_depth, output): (vk::ImageView, vk::ImageView),
    ) -> Result<AoKernel> {
        let [group, apron, use_tile] = tile.specialization();
        let kernel = ComputeKernel::new(
            ctx,
            &code.spirv,
            &[Binding::StorageImage, Binding::StorageImage],
            std::mem::size_of::<AoConstants>() as u32,
            &[
                (SPEC_TILE_GROUP, group),
                (SPEC_TILE_APRON, apron),
                (SPEC_USE_TILE, use_tile),
                (SPEC_SKIP_EMPTY, u32::from(code.skip_empty)),
                (SPEC_PROBE_CLASS, code.probe_class),
            ],
        )?;
        // SAFETY: the set is new and unused; the chain that owns the images drops this pass
        // before them.
        unsafe { kernel.bind_images(&[linear_depth, output]) };
        Ok(AoKernel {
            method,
            tile,
            kernel,
        })
    }

    /// The method this kernel computes.
    pub fn method(&self) -> Method {
        self.method
    }

    /// How the kernel uses its images.
    pub fn uses((linear_depth, output): (ResourceId, ResourceId)) -> [Use; 2] {
        [
            Use::keep(linear_depth, Access::ComputeStorageRead),
            Use::overwrite(output, Access::ComputeStorageWrite),
        ]
    }

    /// Records the dispatch after checking [`Self::uses`] against the tracker.
    ///
    /// # Safety
    /// `cmd` is recording on this device; the ids track the images this pass was created
    /// with, and `constants.extent` is their extent.
    pub unsafe fn record(
        &self,
        cmd: vk::CommandBuffer,
        tracker: &mut BarrierTracker,
        images: (ResourceId, ResourceId),
        constants: &AoConstants,
    ) -> Result<()> {
        check(tracker, &Self::uses(images))?;
        let extent = vk::Extent2D {
            width: constants.extent[0],
            height: constants.extent[1],
        };
        // SAFETY: per the function's contract; the accesses were checked above.
        unsafe {
            self.kernel
                .dispatch(cmd, constants, self.tile.groups(extent))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::offset_of;

    #[test]
    fn push_constant_layout_matches_the_std430_block() {
        assert_eq!(std::mem::size_of::<AoConstants>(), 60);
        assert_eq!(offset_of!(AoConstants, proj_scale), 8);
        assert_eq!(offset_of!(AoConstants, radius), 16);
        assert_eq!(offset_of!(AoConstants, samples), 20);
        assert_eq!(offset_of!(AoConstants, directions), 24);
        assert_eq!(offset_of!(AoConstants, steps), 28);
        assert_eq!(offset_of!(AoConstants, max_radius_px), 32);
        assert_eq!(offset_of!(AoConstants, thickness), 36);
        assert_eq!(offset_of!(AoConstants, sin_bias), 40);
        assert_eq!(offset_of!(AoConstants, rotation_noise), 44);
        assert_eq!(offset_of!(AoConstants, jitter_noise), 48);
        assert_eq!(offset_of!(AoConstants, depth_error_sq), 52);
        assert_eq!(offset_of!(AoConstants, depth_error_lin), 56);
    }
}
