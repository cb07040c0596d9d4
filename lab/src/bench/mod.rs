//! `vkao bench`: every method at every preset and at a grid of sample counts, with the blur
//! on and off, each timed with timestamps over repeated frames and compared with the
//! ray-traced reference: the error-against-run-time table a user picks a setting from.

pub mod path;
pub mod set;
pub mod set_tables;
pub mod tables;

use std::sync::Arc;

use serde::Serialize;

use crate::reference::ReferenceImage;
use crate::report::metrics::{compare, compare_bent_normals, interior, AngleStats, ErrorReport};
use crate::report::plot::MethodPoint;
use crate::report::power_fit::{fit_power, PowerFit};
use crate::report::run::{ReferenceSummary, RunHeader, RunSettings, ViewSummary};
use crate::timing::variant::KernelVariant;
use vkao::error::Result;
use vkao::headless::Frame;
use vkao::headless::Mesh;
use vkao::pass_id::PassId;
use vkao::pass_id::{PassStats, PassTime};
use vkao::settings::denoise::Denoise;
use vkao::settings::method::{Method, SampleCount};
use vkao::settings::normals::NormalSource;
use vkao::settings::preset::{HorizonSteps, Preset, Quality};
use vkao::settings::resolution::Resolution;
use vkao::settings::AoSettings;
use vkao::settings::FrameSettings;
use vkao::vk::{stats, summarize, Context};

/// One configuration to measure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchConfig {
    /// The method measured.
    pub method: Method,
    /// What is varied: a preset name, `DxS` or `limit`.
    pub label: String,
    /// Samples per pixel (`ssao`, `hemi`).
    pub samples: u32,
    /// Directions x steps (`hbao`, `gtao`).
    pub steps: HorizonSteps,
    /// Whether the denoise runs after the kernel.
    pub blur: bool,
    /// Which denoise, when it runs.
    pub denoise: Denoise,
    /// Where the kernel's normals come from (the prepass's geometric normals for `given`).
    pub normals: NormalSource,
    /// Where the kernel runs: full or half resolution.
    pub resolution: Resolution,
}

/// The measured figures of one configuration.
#[derive(Debug, Clone, Serialize)]
pub struct BenchRow {
    /// The configuration measured.
    #[serde(flatten)]
    pub config: BenchConfig,
    /// Median GPU ms of the method's passes (kernel, blur, upsample; at half resolution
    /// with the depth downsample).
    pub ao_ms: f64,
    /// Fastest frame's GPU ms of the method's passes.
    pub ao_min_ms: f64,
    /// Slowest frame's GPU ms of the method's passes.
    pub ao_max_ms: f64,
    /// 5th percentile of the method's passes' GPU ms over the timed frames (nearest rank,
    /// as `vkao timing`'s): the low end of the range `--baseline` compares.
    pub ao_p5_ms: f64,
    /// 95th percentile of the same.
    pub ao_p95_ms: f64,
    /// Median GPU ms of the whole frame (prepass, linear depth, kernel, blur).
    pub frame_ms: f64,
    /// Median, minimum and maximum of every pass.
    pub passes: Vec<PassStats>,
    /// Error against the reference (all geometry pixels, away from discontinuities, and
    /// near them).
    pub error: ErrorReport,
    /// The power of k_A that would bring this configuration closest to the reference over
    /// the interior pixels, and the RMSE left there: what a hand-tuned
    /// [`vkao::settings::controls::Controls::power`] hides on this scene (`None` without interior
    /// pixels).
    pub power_fit: Option<PowerFit>,
    /// With bent normals, the angle between the method's and the reference's
    /// ([`compare_bent_normals`]); `None` without them, for ssao and at half resolution.
    pub bent_normals: Option<AngleStats>,
}

impl BenchConfig {
    /// What the tables' blur column says: the denoise (`single` or `separable`) or `off`.
    pub fn blur_name(&self) -> &'static str {
        if self.blur {
            self.denoise.name()
        } else {
            "off"
        }
    }

    /// The sampling this configuration sets for its method.
    pub fn count(&self) -> SampleCount {
        let quality = Quality::uniform(self.samples, self.steps);
        self.method.spec().count.of(&quality)
    }
}

/// Every configuration of a bench: each method at each preset, the sampling methods at the
/// presets' counts, the horizon methods at 2x2 to 16x8 and at their limit count if they
/// have one ([`vkao::settings::method::MethodSpec::limit`]); each with the denoise `denoise` and with
/// none, normals from `normals` and the kernels at `resolution`. Then, at full resolution
/// from depth normals, each method at each preset with the denoise on: with the other
/// denoise (what one pass against two costs and gives), with the prepass's geometric
/// normals (what true normals buy), and at half resolution (what half the pixels cost).
/// Duplicates are measured once.
pub fn configurations(
    normals: NormalSource,
    resolution: Resolution,
    denoise: Denoise,
) -> Vec<BenchConfig> {
    let medium = Preset::Medium.quality();
    let grid = [(2, 2), (4, 4), (8, 4), (8, 8), (16, 8)];
    // What runs (AoSettings::denoise_run): half resolution denoises with the separable blur.
    let main_denoise = match resolution {
        Resolution::Full => denoise,
        Resolution::Half => Denoise::Separable,
    };
    let mut configs: Vec<BenchConfig> = Vec::new();
    for blur in [true, false] {
        for method in Method::ALL {
            let mut add = |label: String, count: SampleCount| {
                let (samples, steps) = match count {
                    SampleCount::Samples(n) => (n, medium.hbao),
                    SampleCount::Horizons(steps) => (medium.samples, steps),
                };
                let config = BenchConfig {
                    method,
                    label,
                    samples,
                    steps,
                    blur,
                    denoise: main_denoise,
                    normals,
                    resolution,
                };
                let same = |c: &BenchConfig| {
                    c.method == config.method && c.blur == config.blur && c.count() == count
                };
                if !configs.iter().any(same) {
                    configs.push(config);
                }
            };
            for preset in Preset::ALL {
                add(preset.name().to_string(), method.preset_count(preset));
            }
            if matches!(
                method.preset_count(Preset::Medium),
                SampleCount::Horizons(_)
            ) {
                for (d, s) in grid {
                    add(
                        format!("{d}x{s}"),
                        SampleCount::Horizons(HorizonSteps::new(d, s)),
                    );
                }
            }
            if let Some(limit) = method.spec().limit {
                add("limit".to_string(), limit);
            }
        }
    }
    if (normals, resolution) == (NormalSource::Depth, Resolution::Full) {
        let preset_rows: Vec<BenchConfig> = Method::ALL
            .into_iter()
            .flat_map(|method| Preset::ALL.map(move |preset| (method, preset)))
            .filter_map(|(method, preset)| {
                configs
                    .iter()
                    .find(|c| c.method == method && c.blur && c.label == preset.name())
                    .cloned()
            })
            .collect();
        let other = match denoise {
            Denoise::Single => Denoise::Separable,
            Denoise::Separable => Denoise::Single,
        };
        for base in &preset_rows {
            configs.push(BenchConfig {
                denoise: other,
                ..base.clone()
            });
        }
        for base in &preset_rows {
            if base.method.spec().normals_shader.is_some() {
                configs.push(BenchConfig {
                    normals: NormalSource::Given,
                    ..base.clone()
                });
            }
        }
        // Half resolution denoises with the separable blur (AoSettings::denoise_run).
        for base in preset_rows {
            configs.push(BenchConfig {
                resolution: Resolution::Half,
                denoise: Denoise::Separable,
                ..base
            });
        }
    }
    configs
}

/// `bench.json` of `vkao bench`.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    /// Version, commit and device.
    #[serde(flatten)]
    pub header: RunHeader,
    /// Scene, camera, projection, size and guard band.
    #[serde(flatten)]
    pub view: ViewSummary,
    /// Occlusion radius in world units.
    pub radius: f64,
    /// Frames rendered and discarded before timing each configuration.
    pub warmup: u32,
    /// Frames timed per configuration.
    pub frames: u32,
    /// Everything but the method, sample counts and blur.
    pub base_settings: RunSettings,
    /// The reference the errors are against.
    pub reference: ReferenceSummary,
    /// Every configuration measured.
    pub rows: Vec<BenchRow>,
    /// What skipping background saved, per method.
    pub skip_saving: Vec<SkipSaving>,
    /// With bent normals: the surface normal's own angle to the reference's bent normals,
    /// the figure a row's bent normals must beat.
    pub bent_normal_baseline: Option<AngleStats>,
}

impl BenchRow {
    /// The row's point on the Pareto plot: interior RMSE against the AO passes' GPU time,
    /// labelled with its preset (or `limit`) when it is one; none when no pixel was interior.
    pub fn pareto_point(&self) -> Option<MethodPoint> {
        let label = Preset::ALL
            .iter()
            .map(|p| p.name())
            .chain(["limit"])
            .find(|&name| name == self.config.label);
        Some(MethodPoint {
            method: self.config.method,
            blur: self.config.blur,
            half: self.config.resolution == Resolution::Half,
            x: self.ao_ms.max(1e-3),
            y: self.error.interior.rmse?,
            label,
        })
    }
}

/// How to run a bench.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// Frames rendered and discarded before timing.
    pub warmup: u32,
    /// Frames timed; the figures are their medians.
    pub frames: u32,
    /// Everything but the method, sample counts and blur.
    pub base: AoSettings,
}

/// Measures every configuration against `reference` (the reference of the view: its k_A,
/// and with `options.base.bent_normals` its bent normals); `measured` is called after each
/// one with its last frame's k_A. With temporal accumulation, every frame (warm-up
/// included) takes the next frame index, as a running engine's frames do.
pub fn run_bench(
    ctx: &Arc<Context>,
    mesh: &Mesh,
    frame: FrameSettings,
    options: &BenchOptions,
    reference: &ReferenceImage,
    configs: &[BenchConfig],
    mut measured: impl FnMut(&BenchConfig, &[f32]),
) -> Result<Vec<BenchRow>> {
    let mut rows = Vec::new();
    for config in configs {
        let mut ao = options.base.clone();
        ao.methods = vec![config.method];
        ao.normals = config.normals;
        ao.resolution = config.resolution;
        // Bent normals are computed at full resolution only.
        ao.bent_normals &= config.resolution == Resolution::Full;
        ao.set_quality(Quality::uniform(config.samples, config.steps));
        ao.denoise = config.denoise;
        ao.blur_radius = if config.blur {
            options.base.blur_radius.max(1)
        } else {
            0
        };
        let temporal = ao.temporal_frames > 0;
        let mut renderer = Frame::new(ctx, mesh, frame, ao)?;
        let mut index = 0;
        let mut next_frame = |renderer: &mut Frame| {
            if temporal {
                renderer.set_frame_index(index);
                index += 1;
            }
            renderer.render()
        };
        for _ in 0..options.warmup {
            next_frame(&mut renderer)?;
        }
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..options.frames.max(1) {
            let mut result = next_frame(&mut renderer)?;
            times.push(std::mem::take(&mut result.pass_times));
            last = Some(result);
        }
        let result = last.expect("at least one frame");
        // The method's own passes (its kernel and its blur), and the whole frame, per frame.
        let ao_times: Vec<f64> = times.iter().map(|f| method_ms(f, config.method)).collect();
        let frame_times: Vec<f64> = times.iter().map(|f| f.iter().map(|p| p.ms).sum()).collect();
        let ao_stats = stats(&ao_times);
        let ao_spread = crate::timing::Spread::of(&ao_times);
        let (width, height) = (frame.width as usize, frame.height as usize);
        let ao = &result.ao[0].1;
        let error = compare(ao, &reference.k, &result.linear_depth, width, height);
        let mask = interior(&result.linear_depth, width, height);
        let power_fit = fit_power(ao, &reference.k, &mask);
        let bent_normals = result.bent_normals.first().map(|(_, bent)| {
            let size = (width, height);
            compare_bent_normals(
                bent,
                &reference.bent,
                &reference.k,
                &result.linear_depth,
                size,
            )
        });
        rows.push(BenchRow {
            config: config.clone(),
            ao_ms: ao_stats.ms,
            ao_min_ms: ao_stats.min_ms,
            ao_max_ms: ao_stats.max_ms,
            ao_p5_ms: ao_spread.p5,
            ao_p95_ms: ao_spread.p95,
            frame_ms: stats(&frame_times).ms,
            passes: summarize(&times),
            error,
            power_fit,
            bent_normals,
        });
        measured(config, ao);
    }
    Ok(rows)
}

/// What skipping background pixels saves: one kernel with and without the skip, timed in
/// alternating frames of one run.
#[derive(Debug, Clone, Serialize)]
pub struct SkipSaving {
    /// The kernel measured.
    pub method: Method,
    /// Fraction of the view's pixels that show no geometry.
    pub background_fraction: f64,
    /// Median GPU ms of the kernel with the skip (the default).
    pub skip_ms: f64,
    /// Median GPU ms of the measurement variant that shades background too.
    pub no_skip_ms: f64,
}

/// Times every method's kernel (blur off) with and without the background skip.
pub fn measure_skip(
    ctx: &Arc<Context>,
    mesh: &Mesh,
    frame: FrameSettings,
    options: &BenchOptions,
) -> Result<Vec<SkipSaving>> {
    let mut savings = Vec::new();
    for method in Method::ALL {
        let variant = |skip_empty: bool| {
            let mut ao = options.base.clone();
            ao.methods = vec![method];
            ao.blur_radius = 0;
            // What the skip saves the AO kernel alone.
            ao.bent_normals = false;
            KernelVariant {
                skip_empty,
                ..KernelVariant::default()
            }
            .frame(ctx, mesh, frame, ao)
        };
        let (mut with_skip, mut without) = (variant(true)?, variant(false)?);
        let kernel_ms = |times: &[PassTime]| {
            times
                .iter()
                .filter(|p| p.pass == PassId::Kernel(method))
                .map(|p| p.ms)
                .sum::<f64>()
        };
        let (mut a, mut b) = (Vec::new(), Vec::new());
        let mut background_fraction = 0.0;
        for i in 0..options.warmup + options.frames.max(1) {
            let ra = with_skip.render()?;
            let rb = without.render()?;
            if i >= options.warmup {
                a.push(kernel_ms(&ra.pass_times));
                b.push(kernel_ms(&rb.pass_times));
            }
            let sky = ra
                .linear_depth
                .iter()
                .filter(|&&d| d.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater))
                .count();
            background_fraction = sky as f64 / ra.linear_depth.len().max(1) as f64;
        }
        savings.push(SkipSaving {
            method,
            background_fraction,
            skip_ms: stats(&a).ms,
            no_skip_ms: stats(&b).ms,
        });
    }
    Ok(savings)
}

/// GPU ms of `method`'s own passes in one frame of that method alone: its kernel, blur,
/// accumulation, upsample and controls, and the depth downsample that half resolution
/// adds.
pub fn method_ms(times: &[PassTime], method: Method) -> f64 {
    times
        .iter()
        .filter(|p| p.pass.method() == Some(method) || p.pass == PassId::Downsample)
        .map(|p| p.ms)
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn configurations_cover_presets_grid_and_limit_without_duplicates() {
        let configs: Vec<BenchConfig> =
            configurations(NormalSource::Depth, Resolution::Full, Denoise::Single)
                .into_iter()
                .filter(|c| c.normals == NormalSource::Depth && c.resolution == Resolution::Full)
                .filter(|c| c.denoise == Denoise::Single)
                .collect();
        for method in Method::ALL {
            for blur in [true, false] {
                let of = |c: &&BenchConfig| c.method == method && c.blur == blur;
                let labels: Vec<&str> = configs
                    .iter()
                    .filter(of)
                    .map(|c| c.label.as_str())
                    .collect();
                for preset in Preset::ALL {
                    assert!(labels.contains(&preset.name()), "{method:?} {labels:?}");
                }
                if matches!(
                    method.preset_count(Preset::Medium),
                    SampleCount::Horizons(_)
                ) {
                    // The grid (16x8 is hbao's ultra preset, measured once under that name).
                    assert!(
                        labels.contains(&"2x2") && labels.contains(&"8x8"),
                        "{labels:?}"
                    );
                }
                assert_eq!(
                    labels.contains(&"limit"),
                    method.spec().limit.is_some(),
                    "{method:?}"
                );
            }
        }
        // ssao/hemi sample counts 8, 16, 32, 64 are the presets'.
        let samples: Vec<u32> = configs
            .iter()
            .filter(|c| c.method == Method::Ssao && c.blur)
            .map(|c| c.samples)
            .collect();
        assert_eq!(samples, [8, 16, 32, 64]);
        // hbao's 16x8 is also its ultra preset: measured once.
        let hbao_16x8 = configs
            .iter()
            .filter(|c| c.method == Method::Hbao && c.blur && c.steps == HorizonSteps::new(16, 8))
            .count();
        assert_eq!(hbao_16x8, 1);
    }

    #[test]
    fn true_normals_get_a_row_per_preset_for_every_method_that_uses_normals() {
        let given: Vec<BenchConfig> =
            configurations(NormalSource::Depth, Resolution::Full, Denoise::Single)
                .into_iter()
                .filter(|c| c.normals == NormalSource::Given)
                .collect();
        for method in Method::ALL {
            let uses_normals = usize::from(method.spec().normals_shader.is_some());
            for preset in Preset::ALL {
                let rows = given
                    .iter()
                    .filter(|c| c.method == method && c.label == preset.name() && c.blur)
                    .count();
                assert_eq!(rows, uses_normals, "{method:?} {preset:?}");
            }
        }
        assert!(given.iter().all(|c| c.method != Method::Ssao));
        // Benched with given normals throughout, there is nothing to add.
        let all_given = configurations(NormalSource::Given, Resolution::Full, Denoise::Single);
        assert!(all_given.iter().all(|c| c.normals == NormalSource::Given));
        let depth = configurations(NormalSource::Depth, Resolution::Full, Denoise::Single);
        let half = depth
            .iter()
            .filter(|c| c.resolution == Resolution::Half)
            .count();
        let separable = depth
            .iter()
            .filter(|c| c.denoise == Denoise::Separable && c.resolution == Resolution::Full)
            .count();
        assert_eq!(
            all_given.len(),
            depth.len() - given.len() - half - separable
        );
    }

    #[test]
    fn the_other_denoise_gets_a_row_per_method_and_preset() {
        let other: Vec<BenchConfig> =
            configurations(NormalSource::Depth, Resolution::Full, Denoise::Single)
                .into_iter()
                .filter(|c| c.denoise == Denoise::Separable && c.resolution == Resolution::Full)
                .collect();
        assert_eq!(other.len(), Method::ALL.len() * Preset::ALL.len());
        assert!(other.iter().all(|c| c.blur
            && c.normals == NormalSource::Depth
            && c.resolution == Resolution::Full));
        let back = configurations(NormalSource::Depth, Resolution::Full, Denoise::Separable);
        assert_eq!(
            back.iter().filter(|c| c.denoise == Denoise::Single).count(),
            other.len()
        );
    }

    #[test]
    fn half_resolution_gets_a_row_per_method_and_preset() {
        let half: Vec<BenchConfig> =
            configurations(NormalSource::Depth, Resolution::Full, Denoise::Single)
                .into_iter()
                .filter(|c| c.resolution == Resolution::Half)
                .collect();
        assert_eq!(half.len(), Method::ALL.len() * Preset::ALL.len());
        assert!(half
            .iter()
            .all(|c| c.blur && c.normals == NormalSource::Depth));
        for preset in Preset::ALL {
            assert!(half
                .iter()
                .any(|c| c.method == Method::Gtao && c.label == preset.name()));
        }
        // Benched at half resolution throughout, every row is.
        let all_half = configurations(NormalSource::Depth, Resolution::Half, Denoise::Single);
        assert!(all_half.iter().all(|c| c.resolution == Resolution::Half));
        // Where the separable blur is what runs.
        assert!(half
            .iter()
            .chain(&all_half)
            .all(|c| c.denoise == Denoise::Separable));
    }
}
