//! The AO kernels: `ssao` (Crytek sphere), `hemi` (normal-oriented hemisphere), `hbao`
//! (horizon-based) and `gtao` (ground-truth-based horizons). All four share one host side:
//! the same bindings and push constants, each reading linear depth through the shared depth
//! tile; they differ only in their shader.
//!
//! Reads: linear depth as [`Access::ComputeStorageRead`] (`imageLoad`: on CPU devices an
//! image load costs about half a sampled fetch, which handles mip levels per lane).
//! Writes: the AO image (R32F, k_A) as [`Access::ComputeStorageWrite`].

use std::sync::Arc;

use ash::vk;

use super::kernel_variant::{KernelShader, KernelVariant};
use super::tile::DepthTile;
use crate::error::{Error, Result};
use crate::method::Method;
use crate::vk::op_count::instrument;
use crate::vk::pipeline::{Binding, ComputeKernel};
use crate::vk::{shaders, Access, BarrierTracker, Context, ResourceId};

/// Push constants of `glsl/ao_inputs.glsl` (std430 push block).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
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
}

/// One AO kernel, bound to its input and output images.
pub struct AoKernel {
    method: Method,
    tile: DepthTile,
    kernel: ComputeKernel,
}

impl AoKernel {
    /// The kernel of a screen-space `method` (not [`Method::Reference`]), or the measurement
    /// kernel `variant` puts in its place.
    pub fn new(
        ctx: &Arc<Context>,
        (method, variant): (Method, KernelVariant),
        tile: DepthTile,
        linear_depth: vk::ImageView,
        output: vk::ImageView,
    ) -> Result<AoKernel> {
        let method_spirv = match method {
            Method::Ssao => shaders::SSAO_COMP,
            Method::Hemi => shaders::HEMI_COMP,
            Method::Hbao => shaders::HBAO_COMP,
            Method::Gtao => shaders::GTAO_COMP,
            Method::Reference => {
                return Err(Error::invalid(
                    "method",
                    "the reference is ray-traced on the CPU, not a screen-space kernel",
                ))
            }
        };
        let spirv = match variant.shader {
            KernelShader::Method => method_spirv,
            KernelShader::MemoryFloor => shaders::MEMORY_FLOOR_COMP,
            KernelShader::ArithmeticProbe(_) => shaders::ARITHMETIC_PROBE_COMP,
        };
        let instrumented;
        let spirv = match variant.count_ops {
            Some(class) => {
                instrumented = instrument(spirv, class)?;
                &instrumented
            }
            None => spirv,
        };
        let [group, apron, use_tile, skip_empty] = tile.specialization();
        let kernel = ComputeKernel::new(
            ctx,
            spirv,
            &[Binding::StorageImage, Binding::StorageImage],
            std::mem::size_of::<AoConstants>() as u32,
            &[group, apron, use_tile, skip_empty, variant.specialization()],
        )?;
        // SAFETY: the set is new and unused; the frame that owns the images drops this pass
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

    /// Records the dispatch.
    ///
    /// # Safety
    /// `cmd` is recording on this device; the ids track the images this pass was created
    /// with, and `constants.extent` is their extent.
    pub unsafe fn record(
        &self,
        cmd: vk::CommandBuffer,
        tracker: &mut BarrierTracker,
        (linear_depth, output): (ResourceId, ResourceId),
        constants: &AoConstants,
    ) -> Result<()> {
        tracker.use_as(linear_depth, Access::ComputeStorageRead)?;
        tracker.use_as(output, Access::ComputeStorageWrite)?;
        let extent = vk::Extent2D {
            width: constants.extent[0],
            height: constants.extent[1],
        };
        // SAFETY: per the function's contract; the accesses were checked above.
        unsafe {
            self.kernel
                .dispatch(cmd, constants, self.tile.groups(extent))
        };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::offset_of;

    #[test]
    fn push_constant_layout_matches_the_std430_block() {
        assert_eq!(std::mem::size_of::<AoConstants>(), 44);
        assert_eq!(offset_of!(AoConstants, proj_scale), 8);
        assert_eq!(offset_of!(AoConstants, radius), 16);
        assert_eq!(offset_of!(AoConstants, samples), 20);
        assert_eq!(offset_of!(AoConstants, directions), 24);
        assert_eq!(offset_of!(AoConstants, steps), 28);
        assert_eq!(offset_of!(AoConstants, max_radius_px), 32);
        assert_eq!(offset_of!(AoConstants, thickness), 36);
        assert_eq!(offset_of!(AoConstants, sin_bias), 40);
    }
}
