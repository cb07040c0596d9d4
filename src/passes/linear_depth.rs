//! Linearises the prepass depth into linear view depth (R32F), background 0.
//!
//! Its uses ([`Pass::uses`]): the depth image read as
//! [`Access::ComputeSampledRead`], the linear depth image overwritten as
//! [`Access::ComputeStorageWrite`].

use std::sync::Arc;

use ash::vk;

use super::Pass;
use crate::error::Result;
use crate::shaders;
use crate::view::DepthMapping;
use crate::vk::pipeline::{group_count, Binding, ComputeKernel};
use crate::vk::recorder::Use;
use crate::vk::{Access, Context, ResourceId};

/// The format of linear depth.
pub const LINEAR_DEPTH_FORMAT: vk::Format = vk::Format::R32_SFLOAT;

use crate::shader_constants::LINEAR_DEPTH_GROUP as GROUP_SIZE;

/// Push constants of `glsl/linear_depth.comp` (std430 push block).
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LinearDepthConstants {
    /// Image width and height in pixels.
    pub extent: [u32; 2],
    /// [`DepthMapping::c0`]: the constant term of `d = c0 + c1 / L`.
    pub c0: f32,
    /// [`DepthMapping::c1`]: the `1 / L` term of `d = c0 + c1 / L`.
    pub c1: f32,
    /// [`DepthMapping::background`]: the stored depth of a pixel that shows no geometry.
    pub background: f32,
    /// 1 for an orthographic projection ([`DepthMapping::orthographic`]), 0 otherwise.
    pub orthographic: u32,
}

/// The linearisation kernel, bound to one depth image and one output image.
pub struct LinearDepthPass {
    kernel: ComputeKernel,
}

impl LinearDepthPass {
    /// Bound to a depth view (depth aspect) and an R32F storage view.
    pub fn new(
        ctx: &Arc<Context>,
        depth: vk::ImageView,
        linear: vk::ImageView,
    ) -> Result<LinearDepthPass> {
        let kernel = ComputeKernel::new(
            ctx,
            shaders::LINEAR_DEPTH_COMP,
            &[Binding::SampledImage, Binding::StorageImage],
            std::mem::size_of::<LinearDepthConstants>() as u32,
            &[],
        )?;
        // SAFETY: the set was just allocated and is not in use; the images outlive this pass
        // (its owner drops the pass first).
        unsafe { kernel.bind_images(&[depth, linear]) };
        Ok(LinearDepthPass { kernel })
    }
}

/// The images one linearisation reads and writes.
#[derive(Debug, Clone, Copy)]
pub struct LinearDepthImages {
    /// The stored depth, read as [`Access::ComputeSampledRead`].
    pub depth: ResourceId,
    /// The linear depth, overwritten as [`Access::ComputeStorageWrite`].
    pub linear: ResourceId,
}

/// What one linearisation takes besides its images.
#[derive(Debug, Clone, Copy)]
pub struct LinearDepthParams {
    /// The images' size.
    pub extent: vk::Extent2D,
    /// How the stored depth maps to linear depth.
    pub mapping: DepthMapping,
}

impl Pass for LinearDepthPass {
    type Images = LinearDepthImages;
    type Params = LinearDepthParams;

    fn uses(&self, images: &LinearDepthImages) -> Vec<Use> {
        vec![
            Use::keep(images.depth, Access::ComputeSampledRead),
            Use::overwrite(images.linear, Access::ComputeStorageWrite),
        ]
    }

    unsafe fn dispatch(
        &self,
        cmd: vk::CommandBuffer,
        _: &LinearDepthImages,
        params: &LinearDepthParams,
    ) -> Result<()> {
        let (extent, mapping) = (params.extent, params.mapping);
        let constants = LinearDepthConstants {
            extent: [extent.width, extent.height],
            c0: mapping.c0,
            c1: mapping.c1,
            background: mapping.background,
            orthographic: u32::from(mapping.orthographic),
        };
        // SAFETY: per the trait's contract.
        unsafe {
            self.kernel
                .dispatch(cmd, &constants, group_count(extent, GROUP_SIZE))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::offset_of;

    #[test]
    fn push_constant_layout_matches_the_std430_block() {
        assert_eq!(std::mem::size_of::<LinearDepthConstants>(), 24);
        assert_eq!(offset_of!(LinearDepthConstants, c0), 8);
        assert_eq!(offset_of!(LinearDepthConstants, c1), 12);
        assert_eq!(offset_of!(LinearDepthConstants, background), 16);
        assert_eq!(offset_of!(LinearDepthConstants, orthographic), 20);
    }
}
