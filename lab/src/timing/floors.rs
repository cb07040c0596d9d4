//! The two floors a kernel's time is measured against: the memory floor (the time of
//! `glsl/memory_floor.comp`, which moves the fewest bytes any AO kernel must) and the
//! arithmetic floor (the operations the kernel executes, counted per pixel by the SPIR-V
//! instrumentation, at the rate the device runs `glsl/arithmetic_probe.comp`).
//!
//! A floor is what the device allows at best, so the floor kernels' times are their 5th
//! percentile over the timed frames, where a kernel's own time is its median.

use serde::Serialize;

use super::op_count::OpClass;
use super::variant::{KernelShader, KernelVariant};
use vkao::error::Result;
use vkao::settings::method::Method;
use vkao::settings::AoSettings;

use super::{count_ops, time_slot, OpsPerPixel, Slot};

/// Rounds of the multiply-add probe: about as many operations per pixel as the kernels.
const BASIC_ROUNDS: u32 = 32;
/// Rounds of the transcendental probe.
const TRANSCENDENTAL_ROUNDS: u32 = 16;

/// The device's arithmetic rate at one image size, from the two probes.
#[derive(Debug, Clone, Serialize)]
pub struct ArithmeticRate {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Basic operations per microsecond (multiply-adds, comparisons, conversions...).
    pub basic_per_us: f64,
    /// Transcendental operations per microsecond (sqrt, cos, acos...), their basic
    /// operations' share of the probe's time taken out.
    pub transcendental_per_us: f64,
}

impl ArithmeticRate {
    /// Measures both probes in `slot`'s frame setting.
    pub fn measure(slot: &Slot) -> Result<ArithmeticRate> {
        let probe = |class, rounds| -> Result<(f64, OpsPerPixel)> {
            let probe_slot = with_shader(slot, KernelShader::ArithmeticProbe(class), rounds);
            Ok((floor_time_ms(&probe_slot)?, count_ops(&probe_slot)?))
        };
        // The pixels the probes run on: the region a kernel of the slot's settings covers.
        let pixels = with_shader(slot, KernelShader::ArithmeticProbe(OpClass::Basic), 1).pixels();
        let (basic_ms, basic_ops) = probe(OpClass::Basic, BASIC_ROUNDS)?;
        let basic_per_us = basic_ops.basic * pixels / (basic_ms * 1e3);
        let (trans_ms, trans_ops) = probe(OpClass::Transcendental, TRANSCENDENTAL_ROUNDS)?;
        let basic_share_ms = trans_ops.basic * pixels / (basic_per_us * 1e3);
        // The probe's basic operations cannot take longer than the probe itself; a floor of
        // a tenth of its time keeps the rate finite when the timer's noise says they do.
        let trans_only_ms = (trans_ms - basic_share_ms).max(0.1 * trans_ms);
        Ok(ArithmeticRate {
            width: slot.settings.width,
            height: slot.settings.height,
            basic_per_us,
            transcendental_per_us: trans_ops.transcendental * pixels / (trans_only_ms * 1e3),
        })
    }

    /// The time `ops` per pixel over `pixels` pixels take at this rate, milliseconds.
    pub fn floor_ms(&self, ops: &OpsPerPixel, pixels: f64) -> f64 {
        (ops.basic / self.basic_per_us + ops.transcendental / self.transcendental_per_us) * pixels
            / 1e3
    }
}

/// The memory floor's kernel time (5th percentile) in `slot`'s setting, its workgroup
/// shape included.
pub fn memory_floor_ms(slot: &Slot) -> Result<f64> {
    floor_time_ms(&with_shader(
        slot,
        KernelShader::MemoryFloor,
        slot.ao.samples,
    ))
}

/// `slot` with a measurement kernel in its kernel slot (run `samples` rounds).
fn with_shader<'a>(slot: &Slot<'a>, shader: KernelShader, samples: u32) -> Slot<'a> {
    // The slot's denoise and accumulation stay, so that the floor's kernel covers the
    // pixels the measured one does (MethodPlan::kernel_region).
    let ao = AoSettings {
        methods: vec![Method::Ssao],
        samples,
        ..slot.ao.clone()
    };
    let variant = KernelVariant {
        shader,
        count_ops: None,
        ..slot.variant
    };
    Slot {
        ao,
        variant,
        ..*slot
    }
}

/// A floor kernel's time: its 5th percentile, and at least one timestamp tick, so that a
/// timer that reads 0 on a tiny image gives no infinite rate.
fn floor_time_ms(slot: &Slot) -> Result<f64> {
    let tick_ms = slot.ctx.info().timestamp_period_ns * 1e-6;
    Ok(time_slot(slot, Method::Ssao)?.kernel.p5.max(tick_ms))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_arithmetic_floor_adds_both_classes_at_their_rates() {
        let rate = ArithmeticRate {
            width: 10,
            height: 10,
            basic_per_us: 1000.0,
            transcendental_per_us: 100.0,
        };
        let ops = OpsPerPixel {
            basic: 2000.0,
            transcendental: 100.0,
        };
        // Per pixel 2 us of basic and 1 us of transcendental work: 3 ms for 1000 pixels.
        assert!((rate.floor_ms(&ops, 1000.0) - 3.0).abs() < 1e-12);
    }
}
