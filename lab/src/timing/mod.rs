//! `vkao timing`: per-pass GPU time of every method at its default preset over several image
//! sizes, with the shared-tile and direct-fetch variants and two workgroup shapes side by side
//! in one run, each against its memory and arithmetic floors, and the scaling with the
//! projected radius and the sample counts; as tables and JSON a CI job can compare between
//! commits.

use std::sync::Arc;

use serde::Serialize;

pub mod compare;
mod floors;
pub mod op_count;
mod scaling;
mod slowed;
pub mod texels;
pub mod variant;

pub use floors::{memory_floor_ms, ArithmeticRate};
pub use scaling::{
    quality_scaling, radius_scaling, resolution_scaling, QualityRow, RadiusRow, ResolutionRow,
};

use crate::report::plot::MethodPoint;
use crate::report::run::{RunHeader, RunSettings};
use op_count::OpClass;
use variant::{KernelShader, KernelVariant};
use vkao::chain::plan::{Plan, PlanInputs};
use vkao::error::Result;
use vkao::headless::Mesh;
use vkao::pass_id::PassId;
use vkao::pass_id::PassTime;
use vkao::settings::method::Method;
use vkao::settings::resolution::{half_extent, Resolution};
use vkao::settings::tile::DepthTile;
use vkao::settings::AoSettings;
use vkao::settings::FrameSettings;
use vkao::vk::Context;

/// How many times over the deliberately slowed kernel runs its method's kernel.
pub const SLOWED_REPEATS: u32 = 8;

/// Median and spread of a set of times, milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spread {
    /// Median.
    pub median: f64,
    /// 5th percentile.
    pub p5: f64,
    /// 95th percentile.
    pub p95: f64,
}

impl Spread {
    /// The spread of `values`: the sorted value at rank round(q (n - 1)) for each quantile q
    /// (for two values the median is the larger); zeros for no values.
    pub fn of(values: &[f64]) -> Spread {
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let at = |q: f64| {
            if sorted.is_empty() {
                0.0
            } else {
                sorted[((q * (sorted.len() - 1) as f64).round() as usize).min(sorted.len() - 1)]
            }
        };
        Spread {
            median: at(0.5),
            p5: at(0.05),
            p95: at(0.95),
        }
    }
}

/// Operations per pixel of a kernel, by class (mean over the image's pixels).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OpsPerPixel {
    /// Basic arithmetic operations.
    pub basic: f64,
    /// Transcendental operations.
    pub transcendental: f64,
}

impl OpsPerPixel {
    /// Each count times `share` (per pixel of another image).
    pub fn scaled(self, share: f64) -> OpsPerPixel {
        OpsPerPixel {
            basic: self.basic * share,
            transcendental: self.transcendental * share,
        }
    }
}

/// The memory traffic of a kernel per pixel, counted by instruction (mean over the image's
/// pixels): what a GPU feels whatever CPU runs lavapipe.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrafficPerPixel {
    /// Image reads: texel fetches, image loads, samples.
    pub image_reads: f64,
    /// Image writes.
    pub image_writes: f64,
    /// Loads from workgroup-shared memory (the depth tile).
    pub shared_reads: f64,
    /// Stores to workgroup-shared memory.
    pub shared_writes: f64,
    /// The bytes the image reads fetch, at each image's texel size.
    pub image_read_bytes: f64,
    /// The bytes the image writes store, at each image's texel size.
    pub image_write_bytes: f64,
}

impl TrafficPerPixel {
    /// Each count times `share` (per pixel of another image).
    pub fn scaled(self, share: f64) -> TrafficPerPixel {
        TrafficPerPixel {
            image_reads: self.image_reads * share,
            image_writes: self.image_writes * share,
            shared_reads: self.shared_reads * share,
            shared_writes: self.shared_writes * share,
            image_read_bytes: self.image_read_bytes * share,
            image_write_bytes: self.image_write_bytes * share,
        }
    }
}

/// One method, variant and size.
#[derive(Debug, Clone, Serialize)]
pub struct TimingRow {
    /// The method timed.
    pub method: Method,
    /// The depth-read variant and workgroup shape, such as `tile 8x8`.
    pub variant: String,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// The AO kernel alone.
    pub kernel_ms: Spread,
    /// Both blur passes.
    pub blur_ms: Spread,
    /// The whole frame: prepass, linear depth, kernel and blur.
    pub frame_ms: Spread,
    /// The memory floor kernel's time with this workgroup shape (its 5th percentile).
    pub memory_floor_ms: f64,
    /// The arithmetic the kernel executed per pixel (counted, not estimated).
    pub ops_per_pixel: OpsPerPixel,
    /// The image and shared-memory accesses it made per pixel (counted).
    pub traffic_per_pixel: TrafficPerPixel,
    /// Those operations at the device's measured rate.
    pub arithmetic_floor_ms: f64,
    /// The kernel's median time over the larger of its two floors.
    pub floor_ratio: f64,
}

/// Everything one `vkao timing` run measures.
#[derive(Debug, Clone, Serialize)]
pub struct TimingReport {
    /// Every method, variant and size.
    pub rows: Vec<TimingRow>,
    /// The device's arithmetic rate at each size.
    #[serde(rename = "arithmetic_rates")]
    pub rates: Vec<ArithmeticRate>,
    /// Time against the projected radius, at the first size.
    #[serde(rename = "radius_scaling")]
    pub radius: Vec<RadiusRow>,
    /// Time against the sample counts of the presets, at the first size.
    #[serde(rename = "quality_scaling")]
    pub quality: Vec<QualityRow>,
    /// Every method at full and at half resolution, at the first size.
    #[serde(rename = "resolution_scaling")]
    pub resolution: Vec<ResolutionRow>,
}

/// `timing.json` of `vkao timing`: what a CI job compares between commits.
#[derive(Debug, Clone, Serialize)]
pub struct TimingDocument {
    /// Version, commit and device.
    #[serde(flatten)]
    pub header: RunHeader,
    /// The scene timed, as `--scene` named it.
    pub scene: String,
    /// Frames rendered and discarded before timing.
    pub warmup: u32,
    /// Frames timed.
    pub frames: u32,
    /// The settings every row starts from.
    pub settings: RunSettings,
    /// The measurements.
    #[serde(flatten)]
    pub report: TimingReport,
}

impl TimingRow {
    /// The row's point on the timing plot (the default variant's rows): kernel and blur ms
    /// against the number of pixels.
    pub fn plot_point(&self) -> Option<MethodPoint> {
        (self.variant == DEFAULT_VARIANT).then(|| MethodPoint {
            method: self.method,
            blur: true,
            half: false,
            x: f64::from(self.width) * f64::from(self.height),
            y: (self.kernel_ms.median + self.blur_ms.median).max(1e-3),
            label: None,
        })
    }
}

/// The name of the default variant: the library's default tile, read through shared memory
/// (the reads a GPU gets by default).
pub const DEFAULT_VARIANT: &str = "tile 8x8";

/// The variants timed side by side, the same whatever the device and the depth-read flags:
/// the default tile, direct fetch, and a 16 x 16 tile.
pub fn variants() -> Vec<(String, DepthTile)> {
    let tile = DepthTile::default().shared();
    let wide = DepthTile { group: 16, ..tile };
    vec![
        (DEFAULT_VARIANT.to_string(), tile),
        ("direct 8x8".to_string(), tile.direct()),
        ("tile 16x16".to_string(), wide),
    ]
}

/// One frame configuration to time: a scene, a view and an AO setting, with the warm-up
/// frames and timed frames of every measurement.
#[derive(Clone)]
pub struct Slot<'a> {
    /// The device.
    pub ctx: &'a Arc<Context>,
    /// The scene.
    pub mesh: &'a Mesh,
    /// The view.
    pub settings: FrameSettings,
    /// The AO setting (its first method is the one measured).
    pub ao: AoSettings,
    /// What runs in the kernel slot.
    pub variant: KernelVariant,
    /// Frames rendered before timing.
    pub warmup: u32,
    /// Frames timed.
    pub frames: u32,
}

impl Slot<'_> {
    /// Pixels the slot's kernel runs on: the region its later steps read
    /// ([`MethodPlan::kernel_region`](vkao::chain::plan::MethodPlan::kernel_region)), the
    /// view and the denoise's reach, or with the guard band where they read all of it; 0
    /// without a method.
    pub fn pixels(&self) -> f64 {
        let inputs = PlanInputs {
            linearizes: false,
            normals: None,
            orthographic: false,
            cpu_device: self.ctx.info().is_cpu(),
            views: 1,
        };
        let plan = Plan::new(&self.ao, inputs);
        let full = self.settings.render_extent();
        let Some(method) = plan.methods.first() else {
            return 0.0;
        };
        let level = match self.ao.resolution {
            Resolution::Full => full,
            Resolution::Half => half_extent(full),
        };
        let region = method.kernel_region(self.settings.view_rect(), full, level);
        f64::from(region.extent.width) * f64::from(region.extent.height)
    }
}

/// Kernel, blur and whole-frame time of `method` in a slot.
pub struct SlotTimes {
    /// The kernel.
    pub kernel: Spread,
    /// Both blur passes.
    pub blur: Spread,
    /// The downsample and the upsample of half resolution (0 at full resolution).
    pub resample: Spread,
    /// Every pass of the frame.
    pub frame: Spread,
}

/// Times `slot` (whose kernel slot runs under `method`'s name).
pub fn time_slot(slot: &Slot, method: Method) -> Result<SlotTimes> {
    let mut frame = slot
        .variant
        .frame(slot.ctx, slot.mesh, slot.settings, slot.ao.clone())?;
    for _ in 0..slot.warmup {
        frame.render()?;
    }
    let (mut kernel, mut blur, mut total) = (Vec::new(), Vec::new(), Vec::new());
    let mut resample = Vec::new();
    for _ in 0..slot.frames.max(1) {
        let times = frame.render()?.pass_times;
        // From +0: an empty sum of f64 is -0, which prints as `-0.000`.
        let sum = |keep: &dyn Fn(&PassTime) -> bool| {
            times
                .iter()
                .filter(|p| keep(p))
                .fold(0.0, |total, p| total + p.ms)
        };
        kernel.push(sum(&|p| p.pass == PassId::Kernel(method)));
        blur.push(sum(&|p| {
            p.pass.is_blur() && p.pass.method() == Some(method)
        }));
        resample.push(sum(&|p| {
            p.pass == PassId::Downsample || p.pass == PassId::Upsample(method)
        }));
        total.push(sum(&|_| true));
    }
    Ok(SlotTimes {
        kernel: Spread::of(&kernel),
        blur: Spread::of(&blur),
        resample: Spread::of(&resample),
        frame: Spread::of(&total),
    })
}

/// The mean per pixel of `class` operations of `slot`'s kernel, counted by its
/// instrumented twin (over the view, which stands for the guard band too).
fn mean_count(slot: &Slot, class: OpClass) -> Result<f64> {
    let ao = AoSettings {
        blur_radius: 0,
        ..slot.ao.clone()
    };
    let variant = KernelVariant {
        count_ops: Some(class),
        ..slot.variant
    };
    let mut frame = variant.frame(slot.ctx, slot.mesh, slot.settings, ao)?;
    let counts = frame.render()?.ao.remove(0).1;
    Ok(counts.iter().map(|&c| f64::from(c)).sum::<f64>() / counts.len().max(1) as f64)
}

/// The operations per pixel of `slot`'s kernel ([`mean_count`]).
pub fn count_ops(slot: &Slot) -> Result<OpsPerPixel> {
    Ok(OpsPerPixel {
        basic: mean_count(slot, OpClass::Basic)?,
        transcendental: mean_count(slot, OpClass::Transcendental)?,
    })
}

/// The memory accesses per pixel of `slot`'s kernel ([`mean_count`]).
pub fn count_traffic(slot: &Slot) -> Result<TrafficPerPixel> {
    Ok(TrafficPerPixel {
        image_reads: mean_count(slot, OpClass::ImageReads)?,
        image_writes: mean_count(slot, OpClass::ImageWrites)?,
        shared_reads: mean_count(slot, OpClass::SharedReads)?,
        shared_writes: mean_count(slot, OpClass::SharedWrites)?,
        image_read_bytes: mean_count(slot, OpClass::ImageReadBytes)?,
        image_write_bytes: mean_count(slot, OpClass::ImageWriteBytes)?,
    })
}

/// Times every method at `base`'s settings over `sizes` (the view of `view` at each size),
/// each variant with its floors, then the radius, quality and resolution scaling at the
/// first size;
/// `progress` is called after each row. `slowed` (for tests only) names a method whose rows
/// time its kernel run [`SLOWED_REPEATS`] times over instead.
#[allow(clippy::too_many_arguments)]
pub fn run_timing(
    ctx: &Arc<Context>,
    mesh: &Mesh,
    view: FrameSettings,
    sizes: &[(u32, u32)],
    warmup: u32,
    frames: u32,
    base: &AoSettings,
    slowed: Option<Method>,
    mut progress: impl FnMut(&TimingRow),
) -> Result<TimingReport> {
    let mut report = TimingReport {
        rows: Vec::new(),
        rates: Vec::new(),
        radius: Vec::new(),
        quality: Vec::new(),
        resolution: Vec::new(),
    };
    for &(width, height) in sizes {
        let sized = Slot {
            ctx,
            mesh,
            settings: FrameSettings {
                width,
                height,
                ..view
            },
            ao: base.clone(),
            variant: KernelVariant::default(),
            warmup,
            frames,
        };
        let rate = ArithmeticRate::measure(&sized)?;
        // The floor kernel reads no tile: one measurement per workgroup shape.
        let mut floors_by_group = std::collections::HashMap::new();
        for (variant, tile) in variants() {
            let tiled = Slot {
                ao: AoSettings {
                    tile,
                    ..base.clone()
                },
                ..sized.clone()
            };
            let memory_floor_ms = match floors_by_group.get(&tile.group) {
                Some(&ms) => ms,
                None => {
                    let ms = memory_floor_ms(&tiled)?;
                    floors_by_group.insert(tile.group, ms);
                    ms
                }
            };
            for method in Method::ALL {
                let mut slot = Slot {
                    ao: AoSettings {
                        methods: vec![method],
                        ..tiled.ao.clone()
                    },
                    ..tiled.clone()
                };
                if slowed == Some(method) {
                    slot.variant.shader = KernelShader::Repeated(SLOWED_REPEATS);
                }
                let times = time_slot(&slot, method)?;
                let ops_per_pixel = count_ops(&slot)?;
                let traffic_per_pixel = count_traffic(&slot)?;
                let arithmetic_floor_ms = rate.floor_ms(&ops_per_pixel, slot.pixels());
                let row = TimingRow {
                    method,
                    variant: variant.clone(),
                    width,
                    height,
                    floor_ratio: times.kernel.median / memory_floor_ms.max(arithmetic_floor_ms),
                    kernel_ms: times.kernel,
                    blur_ms: times.blur,
                    frame_ms: times.frame,
                    memory_floor_ms,
                    ops_per_pixel,
                    traffic_per_pixel,
                    arithmetic_floor_ms,
                };
                progress(&row);
                report.rows.push(row);
            }
        }
        if report.rates.is_empty() {
            report.radius = radius_scaling(&sized)?;
            report.quality = quality_scaling(&sized)?;
            report.resolution = resolution_scaling(&sized)?;
        }
        report.rates.push(rate);
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spreads_use_nearest_ranks() {
        let values: Vec<f64> = (1..=21).map(f64::from).collect();
        assert_eq!(
            Spread::of(&values),
            Spread {
                median: 11.0,
                p5: 2.0,
                p95: 20.0
            }
        );
        assert_eq!(
            Spread::of(&[3.0]),
            Spread {
                median: 3.0,
                p5: 3.0,
                p95: 3.0
            }
        );
        assert_eq!(Spread::of(&[]).median, 0.0);
    }

    #[test]
    fn the_variants_are_the_tile_direct_fetch_and_a_wider_group() {
        let v = variants();
        assert_eq!(v.len(), 3);
        assert!(v[0].1.is_shared() && !v[1].1.is_shared() && v[2].1.group == 16);
    }
}
