//! What a method's kernel slot runs when `vkao timing` and the bench measure it: the
//! method's own kernel, or a measurement kernel in its place, optionally instrumented to
//! count its operations, optionally shading background too. They all have the same
//! bindings, push constants, workgroups and dispatch, so their times compare side by side in
//! one frame. None of this reaches the engine-facing settings.

use std::borrow::Cow;
use std::sync::Arc;

use super::op_count::{instrument, OpClass};
use super::slowed::repeat_entry_point;
use vkao::error::Result;
use vkao::headless::Frame;
use vkao::headless::Mesh;
use vkao::instrument::KernelCode;
use vkao::settings::method::Method;
use vkao::settings::{AoSettings, FrameSettings};
use vkao::shaders;
use vkao::vk::Context;

/// The shader of a kernel slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum KernelShader {
    /// The method's own kernel.
    #[default]
    Method,
    /// `glsl/memory_floor.comp`: reads each pixel's depth and writes it, the least memory
    /// traffic of any AO kernel.
    MemoryFloor,
    /// `glsl/arithmetic_probe.comp`: `samples` rounds of independent operations of one
    /// class per pixel, to measure the device's arithmetic rate.
    ArithmeticProbe(OpClass),
    /// The method's own kernel with its entry point run this many times over: the same
    /// output for that many times the work. Test-only: a deliberately slowed kernel, for
    /// checking that `--baseline` marks it (`VKAO_TEST_SLOW_KERNEL`).
    Repeated(u32),
}

/// The kernel a slot runs, whether it writes its results or its operation counts, and
/// whether it skips background.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct KernelVariant {
    /// Which shader.
    pub shader: KernelShader,
    /// Some: the shader instrumented to write, instead of its result, how many operations of
    /// this class each pixel executed (`op_count`).
    pub count_ops: Option<OpClass>,
    /// Background pixels return 1 at once (the product's behaviour); false only to measure
    /// what that saves: they then run the whole kernel at a stand-in depth and still
    /// return 1.
    #[serde(skip)]
    pub skip_empty: bool,
}

impl Default for KernelVariant {
    /// The method's own kernel, as the library runs it.
    fn default() -> Self {
        KernelVariant {
            shader: KernelShader::Method,
            count_ops: None,
            skip_empty: true,
        }
    }
}

impl KernelVariant {
    /// What runs in `method`'s slot: with `bent_normals`, the method's own kernel writes
    /// them (the measurement kernels have none).
    pub(crate) fn code(&self, method: Method, bent_normals: bool) -> Result<KernelCode> {
        let own = KernelCode::for_method(method, None, bent_normals)?;
        let spirv = match self.shader {
            KernelShader::Method => own.spirv,
            KernelShader::MemoryFloor => Cow::Borrowed(shaders::MEMORY_FLOOR_COMP),
            KernelShader::ArithmeticProbe(_) => Cow::Borrowed(shaders::ARITHMETIC_PROBE_COMP),
            KernelShader::Repeated(times) => {
                Cow::Owned(repeat_entry_point(method.spec().shader, times)?)
            }
        };
        let spirv = match self.count_ops {
            Some(class) => Cow::Owned(instrument(&spirv, class)?),
            None => spirv,
        };
        Ok(KernelCode {
            spirv,
            // The measurement kernels reconstruct normals.
            normals: None,
            bent_normals: own.bent_normals && self.shader == KernelShader::Method,
            skip_empty: self.skip_empty,
            probe_class: u32::from(matches!(
                self.shader,
                KernelShader::ArithmeticProbe(OpClass::Transcendental)
            )),
        })
    }

    /// A headless frame whose kernel slots run this variant.
    pub fn frame(
        &self,
        ctx: &Arc<Context>,
        mesh: &Mesh,
        settings: FrameSettings,
        ao: AoSettings,
    ) -> Result<Frame> {
        // SAFETY: every variant's shader has the method's bindings, push constants and
        // specialization constants (the measurement kernels include the same headers; the
        // instrumented and repeated ones are the method's own SPIR-V rewritten).
        unsafe {
            vkao::instrument::frame_with_code(ctx, mesh, settings, ao, |method, _, bent| {
                self.code(method, bent)
            })
        }
    }
}
