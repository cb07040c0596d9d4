//! Writes k_A straight into a host's storage image (`glsl/output.comp`): the view's
//! rectangle of vkao's AO image onto the whole output, stored, or multiplied into the value
//! already there. The alternative to a blit, for outputs without TRANSFER_DST usage.
//!
//! Its uses ([`Pass::uses`]): the AO image read as [`Access::ComputeStorageRead`]; the
//! host's image overwritten as [`Access::ComputeStorageWrite`] (store), or read and written
//! as [`Access::ComputeStorageReadWrite`] (multiply).

use std::sync::Arc;

use ash::vk;

use super::Pass;
use crate::error::{Error, Result};
use crate::shader_constants::{OUTPUT_GROUP, SPEC_MULTIPLY};
use crate::shaders;
use crate::vk::pipeline::{group_count, Binding, ComputeKernel};
use crate::vk::recorder::Use;
use crate::vk::{Access, Context, ResourceId};

/// Push constants of `glsl/output.comp` (std430 push block).
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct OutputConstants {
    offset: [i32; 2],
    extent: [u32; 2],
}

/// What the pass does with the value already in the output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Combine {
    /// Replaces it with k_A.
    Store,
    /// Multiplies it by k_A (every channel but alpha).
    Multiply,
}

/// The formats the pass writes: R8_UNORM, R16_SFLOAT and R32_SFLOAT, and for
/// [`Combine::Multiply`] also R16G16B16A16_SFLOAT (a light buffer).
pub fn output_shader(format: vk::Format, combine: Combine) -> Option<&'static [u8]> {
    match (format, combine) {
        (vk::Format::R8_UNORM, _) => Some(shaders::OUTPUT_COMP_R8),
        (vk::Format::R16_SFLOAT, _) => Some(shaders::OUTPUT_COMP_R16F),
        (vk::Format::R32_SFLOAT, _) => Some(shaders::OUTPUT_COMP_R32F),
        (vk::Format::R16G16B16A16_SFLOAT, Combine::Multiply) => Some(shaders::OUTPUT_COMP_RGBA16F),
        _ => None,
    }
}

/// The output kernel, bound to vkao's AO image and one host image.
pub struct OutputPass {
    kernel: ComputeKernel,
    combine: Combine,
}

impl OutputPass {
    /// How it combines k_A with the target.
    pub fn combine(&self) -> Combine {
        self.combine
    }

    /// Bound to the AO view ([`crate::chain::AO_FORMAT`]) and the host's `target` view of
    /// `format`.
    pub fn new(
        ctx: &Arc<Context>,
        ao: vk::ImageView,
        target: vk::ImageView,
        format: vk::Format,
        combine: Combine,
    ) -> Result<OutputPass> {
        let spirv = output_shader(format, combine).ok_or_else(|| {
            Error::invalid(
                "engine output",
                format!("vkao cannot {combine:?} into {format:?}"),
            )
        })?;
        let kernel = ComputeKernel::new(
            ctx,
            spirv,
            &[Binding::StorageImage, Binding::StorageImage],
            std::mem::size_of::<OutputConstants>() as u32,
            &[(SPEC_MULTIPLY, u32::from(combine == Combine::Multiply))],
        )?;
        // SAFETY: the set is new and unused; the owner drops this pass before the images.
        unsafe { kernel.bind_images(&[ao, target]) };
        Ok(OutputPass { kernel, combine })
    }
}

/// The images one output pass reads and writes.
#[derive(Debug, Clone, Copy)]
pub struct OutputImages {
    /// The AO, read as [`Access::ComputeStorageRead`].
    pub ao: ResourceId,
    /// The host's image: overwritten, or read and written to multiply into it.
    pub target: ResourceId,
}

impl Pass for OutputPass {
    type Images = OutputImages;
    /// The rectangle of the AO image that lands on the target's top-left corner: the view,
    /// the whole target or (dynamic resolution) the top-left part of it the frame covers.
    type Params = vk::Rect2D;

    fn uses(&self, images: &OutputImages) -> Vec<Use> {
        let target = match self.combine {
            Combine::Store => Use::overwrite(images.target, Access::ComputeStorageWrite),
            Combine::Multiply => Use::keep(images.target, Access::ComputeStorageReadWrite),
        };
        vec![Use::keep(images.ao, Access::ComputeStorageRead), target]
    }

    unsafe fn dispatch(
        &self,
        cmd: vk::CommandBuffer,
        _: &OutputImages,
        view: &vk::Rect2D,
    ) -> Result<()> {
        let extent = view.extent;
        let constants = OutputConstants {
            offset: [view.offset.x, view.offset.y],
            extent: [extent.width, extent.height],
        };
        // SAFETY: per the trait's contract.
        unsafe {
            self.kernel
                .dispatch(cmd, &constants, group_count(extent, OUTPUT_GROUP))
        }
    }
}
