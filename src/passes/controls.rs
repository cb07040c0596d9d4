//! Applies the artistic controls' power, intensity and fade to a method's final AO, in place
//! (`glsl/controls.comp`; the formula is [`crate::settings::controls`]'s, in `glsl/controls.glsl`).
//! The chain records it only for settings whose controls change k_A
//! ([`Controls::leaves_k_a`] false) and where no blur or upsample runs last to apply them
//! itself (their [`ControlValues`] and the specialization constant `SPEC_CONTROLS`).
//!
//! Its uses ([`Pass::uses`]): linear depth read as [`Access::ComputeStorageRead`],
//! the AO image read and written as [`Access::ComputeStorageReadWrite`].

use std::sync::Arc;

use ash::vk;

use super::Pass;
use crate::error::Result;
use crate::settings::controls::Controls;
use crate::shader_constants::CONTROLS_GROUP;
use crate::shaders;
use crate::vk::pipeline::{group_count, Binding, ComputeKernel};
use crate::vk::recorder::Use;
use crate::vk::{Access, Context, ResourceId};

/// The controls as every shader that applies them takes them (four floats of its push
/// block, `glsl/controls.glsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ControlValues {
    /// The exponent of k_A.
    pub power: f32,
    /// The share of the occlusion kept.
    pub intensity: f32,
    /// Linear depth where the fade starts.
    pub fade_near: f32,
    /// Linear depth where AO has faded to 1.
    pub fade_far: f32,
}

impl ControlValues {
    /// The values of `controls`; without a fade, one that starts beyond any finite depth
    /// (and divides by no zero).
    pub fn of(controls: &Controls) -> ControlValues {
        let (fade_near, fade_far) = controls.fade.map_or((f32::MAX / 2.0, f32::MAX), |f| {
            (f.near as f32, f.far as f32)
        });
        ControlValues {
            power: controls.power as f32,
            intensity: controls.intensity as f32,
            fade_near,
            fade_far,
        }
    }
}

/// Push constants of `glsl/controls.comp` (std430 push block).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ControlConstants {
    /// Image width and height in pixels.
    pub extent: [u32; 2],
    /// The controls.
    pub values: ControlValues,
}

/// The controls kernel, bound to linear depth and one AO image.
pub struct ControlsPass {
    kernel: ComputeKernel,
}

impl ControlsPass {
    /// Bound to an R32F linear depth view and an AO view ([`crate::chain::AO_FORMAT`]) of
    /// the same size.
    pub fn new(
        ctx: &Arc<Context>,
        linear_depth: vk::ImageView,
        ao: vk::ImageView,
    ) -> Result<ControlsPass> {
        let kernel = ComputeKernel::new(
            ctx,
            shaders::CONTROLS_COMP,
            &[Binding::StorageImage, Binding::StorageImage],
            std::mem::size_of::<ControlConstants>() as u32,
            &[],
        )?;
        // SAFETY: the set is new and unused; the owner drops this pass before the images.
        unsafe { kernel.bind_images(&[linear_depth, ao]) };
        Ok(ControlsPass { kernel })
    }
}

/// The images the controls pass reads and writes.
#[derive(Debug, Clone, Copy)]
pub struct ControlsImages {
    /// Linear depth, read as [`Access::ComputeStorageRead`] (for the fade).
    pub linear_depth: ResourceId,
    /// The AO, reshaped in place as [`Access::ComputeStorageReadWrite`].
    pub ao: ResourceId,
}

impl Pass for ControlsPass {
    type Images = ControlsImages;
    type Params = ControlConstants;

    fn uses(&self, images: &ControlsImages) -> Vec<Use> {
        vec![
            Use::keep(images.linear_depth, Access::ComputeStorageRead),
            Use::keep(images.ao, Access::ComputeStorageReadWrite),
        ]
    }

    unsafe fn dispatch(
        &self,
        cmd: vk::CommandBuffer,
        _: &ControlsImages,
        constants: &ControlConstants,
    ) -> Result<()> {
        let [width, height] = constants.extent;
        let groups = group_count(vk::Extent2D { width, height }, CONTROLS_GROUP);
        // SAFETY: per the trait's contract.
        unsafe { self.kernel.dispatch(cmd, constants, groups) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::controls::Fade;

    #[test]
    fn constants_are_six_words_and_no_fade_never_starts() {
        assert_eq!(std::mem::size_of::<ControlConstants>(), 24);
        let off = ControlValues::of(&Controls::default());
        assert!(off.fade_near > 1e38 && off.fade_far > off.fade_near);
        let fade = Controls {
            fade: Some(Fade {
                near: 2.0,
                far: 5.0,
            }),
            ..Controls::default()
        };
        let on = ControlValues::of(&fade);
        assert_eq!((on.fade_near, on.fade_far, on.power), (2.0, 5.0, 1.0));
    }
}
