//! The point-sampling SSAO kernels: `ssao` (Crytek sphere) and `hemi` (normal-oriented
//! hemisphere). Both read linear depth through the shared depth tile.
//!
//! Reads: linear depth as [`Access::ComputeSampledRead`].
//! Writes: the AO image (R32F, k_A) as [`Access::ComputeStorageWrite`].

use std::sync::Arc;

use ash::vk;

use super::tile::DepthTile;
use crate::error::{Error, Result};
use crate::method::Method;
use crate::vk::pipeline::{Binding, ComputeKernel};
use crate::vk::{shaders, Access, BarrierTracker, Context, Image, ResourceId};

/// Push constants of `glsl/ao_inputs.glsl` (std430 push block).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct AoConstants {
    pub extent: [u32; 2],
    /// `(focal / aspect, focal)` of the projection.
    pub proj_scale: [f32; 2],
    pub radius: f32,
    pub samples: u32,
}

/// The most samples a kernel takes per pixel.
pub const MAX_SAMPLES: u32 = 1024;

/// Checks a sample count.
pub fn validate_samples(samples: u32) -> Result<()> {
    if samples == 0 || samples > MAX_SAMPLES {
        return Err(Error::invalid(
            "samples",
            format!("--samples must be between 1 and {MAX_SAMPLES}, got {samples}"),
        ));
    }
    Ok(())
}

/// One of the two point-sampling kernels, bound to its input and output images.
pub struct SsaoPass {
    method: Method,
    tile: DepthTile,
    kernel: ComputeKernel,
}

impl SsaoPass {
    /// `method` is [`Method::Ssao`] or [`Method::Hemi`].
    pub fn new(
        ctx: &Arc<Context>,
        method: Method,
        tile: DepthTile,
        linear_depth: &Image,
        output: &Image,
    ) -> Result<SsaoPass> {
        let spirv = match method {
            Method::Ssao => shaders::SSAO_COMP,
            Method::Hemi => shaders::HEMI_COMP,
            other => {
                return Err(Error::invalid(
                    "method",
                    format!("{} is not a point-sampling SSAO kernel", other.name()),
                ))
            }
        };
        let kernel = ComputeKernel::new(
            ctx,
            spirv,
            &[Binding::SampledImage, Binding::StorageImage],
            std::mem::size_of::<AoConstants>() as u32,
            &tile.specialization(),
        )?;
        // SAFETY: the set is new and unused; the frame that owns the images drops this pass
        // before them.
        unsafe { kernel.bind_images(&[linear_depth.view, output.view]) };
        Ok(SsaoPass {
            method,
            tile,
            kernel,
        })
    }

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
        tracker.use_as(linear_depth, Access::ComputeSampledRead)?;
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
        assert_eq!(std::mem::size_of::<AoConstants>(), 24);
        assert_eq!(offset_of!(AoConstants, proj_scale), 8);
        assert_eq!(offset_of!(AoConstants, radius), 16);
        assert_eq!(offset_of!(AoConstants, samples), 20);
    }

    #[test]
    fn sample_counts_are_checked() {
        assert!(validate_samples(0).is_err());
        assert!(validate_samples(1).is_ok());
        assert!(validate_samples(MAX_SAMPLES).is_ok());
        assert!(validate_samples(MAX_SAMPLES + 1).is_err());
    }
}
