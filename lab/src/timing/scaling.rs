//! How kernel time scales with the projected radius (which `max_radius_px` bounds for hbao
//! and gtao), with the sample counts of the presets and with the resolution the kernels run
//! at, at one image size.

use serde::Serialize;

use vkao::error::Result;
use vkao::headless::Frame;
use vkao::settings::denoise::Denoise;
use vkao::settings::method::Method;
use vkao::settings::preset::Preset;
use vkao::settings::resolution::Resolution;
use vkao::settings::{AoSettings, FrameSettings};

use super::{count_ops, count_traffic, time_slot, OpsPerPixel, Slot, Spread, TrafficPerPixel};

/// Radii timed, as multiples of the setting's own.
const RADIUS_FACTORS: [f64; 6] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0];

/// One method at one radius.
#[derive(Debug, Clone, Serialize)]
pub struct RadiusRow {
    /// The method timed.
    pub method: Method,
    /// R in world units.
    pub radius: f64,
    /// Mean over the pixels with geometry of the pixels R projects to.
    pub radius_px: f64,
    /// The same after the method's clamp (hbao and gtao clamp at `max_radius_px`).
    pub sampled_px: f64,
    /// The kernel's time.
    pub kernel_ms: Spread,
    /// Operations per pixel.
    pub ops_per_pixel: OpsPerPixel,
}

/// One method at one preset.
#[derive(Debug, Clone, Serialize)]
pub struct QualityRow {
    /// The method timed.
    pub method: Method,
    /// The preset whose sample counts it ran with.
    pub preset: Preset,
    /// Samples per pixel (ssao, hemi) or directions x steps (hbao, gtao).
    pub samples: String,
    /// The kernel's time.
    pub kernel_ms: Spread,
    /// Operations per pixel.
    pub ops_per_pixel: OpsPerPixel,
}

/// One method at one resolution with one denoise.
#[derive(Debug, Clone, Serialize)]
pub struct ResolutionRow {
    /// The method timed.
    pub method: Method,
    /// Where its kernel ran.
    pub resolution: Resolution,
    /// The denoise that ran (the separable blur at half resolution).
    pub denoise: Denoise,
    /// The kernel's time.
    pub kernel_ms: Spread,
    /// The denoise: the one pass, or both blur passes.
    pub blur_ms: Spread,
    /// The depth downsample and the upsample (0 at full resolution).
    pub resample_ms: Spread,
    /// The whole frame.
    pub frame_ms: Spread,
    /// The arithmetic its kernel executed, per pixel of the full-resolution view.
    pub kernel_ops_per_pixel: OpsPerPixel,
    /// Its kernel's image and shared-memory traffic, per pixel of the full-resolution view.
    pub kernel_traffic_per_pixel: TrafficPerPixel,
}

/// The counts of `slot`'s kernel per pixel of its full-resolution view. At half resolution
/// the kernel runs over a view of half the width and height (rounded up), counted as a
/// full-resolution frame of that size: the same kernel over the same depth but where the
/// half-size depth takes the nearest of each 2 x 2 block (along silhouettes), each count then
/// spread over the four pixels its half pixel stands for.
fn kernel_counts(slot: &Slot) -> Result<(OpsPerPixel, TrafficPerPixel)> {
    if slot.ao.resolution == Resolution::Full {
        return Ok((count_ops(slot)?, count_traffic(slot)?));
    }
    let full = &slot.settings;
    let half = Slot {
        settings: FrameSettings {
            width: full.width.div_ceil(2),
            height: full.height.div_ceil(2),
            guard_band: full.guard_band.div_ceil(2),
            ..*full
        },
        ao: AoSettings {
            resolution: Resolution::Full,
            ..slot.ao.clone()
        },
        ..slot.clone()
    };
    let share =
        f64::from(half.settings.width * half.settings.height) / f64::from(full.width * full.height);
    let (ops, traffic) = (count_ops(&half)?, count_traffic(&half)?);
    Ok((ops.scaled(share), traffic.scaled(share)))
}

/// Every method at full resolution with the one-pass denoise and with the separable blur,
/// and at half resolution (which runs the blur), with `slot`'s other settings (without bent
/// normals, which half resolution does not compute: every row times the AO alone), each
/// with its kernel's counts ([`kernel_counts`]).
pub fn resolution_scaling(slot: &Slot) -> Result<Vec<ResolutionRow>> {
    let mut rows = Vec::new();
    let levels = [
        (Resolution::Full, Denoise::Single),
        (Resolution::Full, Denoise::Separable),
        (Resolution::Half, Denoise::Separable),
    ];
    for method in Method::ALL {
        for (resolution, denoise) in levels {
            let at = Slot {
                ao: AoSettings {
                    methods: vec![method],
                    resolution,
                    denoise,
                    bent_normals: false,
                    ..slot.ao.clone()
                },
                ..slot.clone()
            };
            let times = time_slot(&at, method)?;
            let (kernel_ops_per_pixel, kernel_traffic_per_pixel) = kernel_counts(&at)?;
            rows.push(ResolutionRow {
                method,
                resolution,
                denoise,
                kernel_ms: times.kernel,
                blur_ms: times.blur,
                resample_ms: times.resample,
                frame_ms: times.frame,
                kernel_ops_per_pixel,
                kernel_traffic_per_pixel,
            });
        }
    }
    Ok(rows)
}

/// Every method at radii from a quarter to 8 times `slot`'s own.
pub fn radius_scaling(slot: &Slot) -> Result<Vec<RadiusRow>> {
    let depth = {
        let no_ao = AoSettings {
            methods: Vec::new(),
            ..slot.ao.clone()
        };
        Frame::new(slot.ctx, slot.mesh, slot.settings, no_ao)?
            .render()?
            .linear_depth
    };
    let seen: Vec<f64> = depth
        .iter()
        .filter(|&&d| d > 0.0)
        .map(|&d| f64::from(d))
        .collect();
    let mean =
        |f: &dyn Fn(f64) -> f64| seen.iter().map(|&d| f(d)).sum::<f64>() / seen.len().max(1) as f64;
    let mut rows = Vec::new();
    for method in Method::ALL {
        for factor in RADIUS_FACTORS {
            let radius = slot.ao.radius * factor;
            let at_radius = Slot {
                ao: AoSettings {
                    methods: vec![method],
                    radius,
                    ..slot.ao.clone()
                },
                ..slot.clone()
            };
            let clamp = if method.spec().clamps_radius_px {
                slot.ao.max_radius_px
            } else {
                f64::INFINITY
            };
            rows.push(RadiusRow {
                method,
                radius,
                radius_px: mean(&|d| slot.settings.radius_px(radius, d)),
                sampled_px: mean(&|d| slot.settings.radius_px(radius, d).min(clamp)),
                kernel_ms: time_slot(&at_radius, method)?.kernel,
                ops_per_pixel: count_ops(&at_radius)?,
            });
        }
    }
    Ok(rows)
}

/// Every method at the sample counts of every preset.
pub fn quality_scaling(slot: &Slot) -> Result<Vec<QualityRow>> {
    let mut rows = Vec::new();
    for method in Method::ALL {
        for preset in Preset::ALL {
            let at_preset = Slot {
                ao: AoSettings {
                    methods: vec![method],
                    ..slot.ao.clone()
                }
                .with_quality(preset.quality()),
                ..slot.clone()
            };
            let samples = method.preset_count(preset).to_string();
            rows.push(QualityRow {
                method,
                preset,
                samples,
                kernel_ms: time_slot(&at_preset, method)?.kernel,
                ops_per_pixel: count_ops(&at_preset)?,
            });
        }
    }
    Ok(rows)
}
