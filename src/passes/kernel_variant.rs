//! What a method's kernel slot runs: the method's own kernel, or one of the measurement
//! kernels `vkao timing` puts in its place. They all have the same bindings, push constants,
//! workgroups and dispatch, so their times compare side by side in one frame.

use crate::vk::op_count::OpClass;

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
}

/// The kernel a slot runs, and whether it writes its results or its operation counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct KernelVariant {
    /// Which shader.
    pub shader: KernelShader,
    /// Some: the shader instrumented to write, instead of its result, how many operations of
    /// this class each pixel executed (`vk::op_count`).
    pub count_ops: Option<OpClass>,
}

impl KernelVariant {
    /// The value of specialization constant 4 (the probe's operation class).
    pub fn specialization(&self) -> u32 {
        u32::from(matches!(
            self.shader,
            KernelShader::ArithmeticProbe(OpClass::Transcendental)
        ))
    }
}
