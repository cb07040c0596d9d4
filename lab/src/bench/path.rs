//! `vkao bench --path`: error against time along a camera path. Every method at every
//! preset, with the blur, renders the same frames once with temporal accumulation and once
//! without; each frame is compared with that frame's reference. A row reports the error of
//! every frame, the settled error (the mean over the last half of the frames), the error on
//! the pixels each frame disoccludes (where a history that survives is a ghost), and the
//! time per frame.

use std::sync::Arc;

use serde::Serialize;

use crate::report::disocclusion::{disoccluded, ViewDepth};
use crate::report::metrics::{compare, compare_masked, ErrorStats};
use crate::report::plot::MethodPoint;
use crate::report::run::{ReferenceSummary, RunHeader, RunSettings, ViewSummary};
use vkao::error::Result;
use vkao::headless::Frame;
use vkao::headless::Mesh;
use vkao::pass_id::PassId;
use vkao::pass_id::PassStats;
use vkao::settings::method::Method;
use vkao::settings::preset::Preset;
use vkao::settings::AoSettings;
use vkao::settings::FrameSettings;
use vkao::vk::{stats, summarize, Context};

use super::method_ms;

/// One configuration along the path.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PathConfig {
    /// The method measured.
    pub method: Method,
    /// The preset it runs at.
    pub preset: Preset,
    /// Frames temporal accumulation averages (0: none).
    pub temporal_frames: u32,
}

/// Every method at every preset, without accumulation and with `temporal_frames` of it.
pub fn path_configurations(temporal_frames: u32) -> Vec<PathConfig> {
    let mut configs = Vec::new();
    for method in Method::ALL {
        for preset in Preset::ALL {
            for frames in [0, temporal_frames] {
                configs.push(PathConfig {
                    method,
                    preset,
                    temporal_frames: frames,
                });
            }
        }
    }
    configs
}

/// `bench.json` of `vkao bench --path`.
#[derive(Debug, Clone, Serialize)]
pub struct PathBenchReport {
    /// Version, commit and device.
    #[serde(flatten)]
    pub header: RunHeader,
    /// Scene, the first frame's camera, projection, size and guard band.
    #[serde(flatten)]
    pub view: ViewSummary,
    /// Occlusion radius in world units.
    pub radius: f64,
    /// The path as given (`orbit:DEGREES`, `dolly:DISTANCE`, `file:PATH`).
    pub path: String,
    /// Every frame's camera: eye and target.
    pub cameras: Vec<[[f64; 3]; 2]>,
    /// Frames the accumulated rows average.
    pub temporal_frames: u32,
    /// Everything but the method, preset and accumulation.
    pub base_settings: RunSettings,
    /// The last frame's reference (every frame has its own, cast the same way).
    pub reference: ReferenceSummary,
    /// How many of the frames' references came from the cache.
    pub references_from_cache: usize,
    /// Every configuration measured.
    pub rows: Vec<PathRow>,
    /// What accumulation costs each method, measured side by side.
    pub accumulation_cost: Vec<AccumulationCost>,
}

/// One frame's view and its reference k_A.
#[derive(Debug, Clone)]
pub struct PathView {
    /// The frame's size, camera and projection (the camera moves along the path).
    pub settings: FrameSettings,
    /// The reference of this view.
    pub reference: Vec<f32>,
}

/// One frame of a row.
#[derive(Debug, Clone, Serialize)]
pub struct PathFrameFigures {
    /// The frame's index along the path.
    pub index: u32,
    /// Interior RMSE against the frame's reference (`None`: no interior pixels).
    pub rmse: Option<f64>,
    /// GPU ms of the method's passes (kernel, accumulation, blur).
    pub ao_ms: f64,
    /// Pixels this frame disoccluded (none in frame 0, which has no previous frame).
    pub disoccluded: usize,
}

/// The figures of one configuration along the path.
#[derive(Debug, Clone, Serialize)]
pub struct PathRow {
    /// The configuration measured.
    #[serde(flatten)]
    pub config: PathConfig,
    /// Every frame.
    pub frames: Vec<PathFrameFigures>,
    /// The mean of the interior RMSE over the last half of the frames.
    pub settled_rmse: Option<f64>,
    /// The error over every frame's disoccluded pixels (all of them, edges included: a
    /// disocclusion borders an edge), pooled over the frames.
    pub disoccluded: ErrorStats,
    /// Median GPU ms of the method's passes.
    pub ao_ms: f64,
    /// Median GPU ms of the whole frame.
    pub frame_ms: f64,
    /// Median, minimum and maximum of every pass.
    pub passes: Vec<PassStats>,
}

impl PathRow {
    /// The row's point on the path's Pareto plot: settled RMSE against the method's GPU
    /// time, the accumulated rows as the bold lines; `half` if the bench ran at half
    /// resolution.
    pub fn pareto_point(&self, half: bool) -> Option<MethodPoint> {
        Some(MethodPoint {
            method: self.config.method,
            blur: self.config.temporal_frames > 0,
            half,
            x: self.ao_ms.max(1e-3),
            y: self.settled_rmse?,
            label: Some(self.config.preset.name()),
        })
    }
}

/// The mean of the last half of `values` (with the middle one for an odd count); `None` if
/// any of them is missing or there are none.
pub fn settled_mean(values: &[Option<f64>]) -> Option<f64> {
    let half = &values[values.len() / 2..];
    let sum: Option<f64> = half.iter().copied().sum();
    (!half.is_empty()).then_some(sum? / half.len() as f64)
}

/// Renders `views` in order with each configuration (the blur on, everything else from
/// `base`) and compares every frame with its reference; `progress` is called after each
/// configuration.
pub fn run_path_bench(
    ctx: &Arc<Context>,
    mesh: &Mesh,
    views: &[PathView],
    base: &AoSettings,
    configs: &[PathConfig],
    mut progress: impl FnMut(&PathConfig),
) -> Result<Vec<PathRow>> {
    let Some(first) = views.first() else {
        return Ok(Vec::new());
    };
    let (w, h) = (
        first.settings.width as usize,
        first.settings.height as usize,
    );
    let mut rows = Vec::new();
    for config in configs {
        let ao = AoSettings {
            methods: vec![config.method],
            blur_radius: base.blur_radius.max(1),
            temporal_frames: config.temporal_frames,
            ..base.clone()
        }
        .with_quality(config.preset.quality());
        let mut frame = Frame::new(ctx, mesh, first.settings, ao)?;
        let mut frames = Vec::new();
        let mut times = Vec::new();
        // Every frame's disoccluded pixels, estimates and references, end to end.
        let (mut mask, mut estimates, mut references) = (Vec::new(), Vec::new(), Vec::new());
        let mut previous_depth: Option<Vec<f32>> = None;
        for (i, view) in views.iter().enumerate() {
            frame.set_camera(view.settings.camera)?;
            // Without accumulation every frame takes the fixed pattern, as a frame-only user
            // renders it.
            if config.temporal_frames > 0 {
                frame.set_frame_index(i as u32);
            }
            let mut result = frame.render()?;
            let pass_times = std::mem::take(&mut result.pass_times);
            let values = &result.ao[0].1;
            let error = compare(values, &view.reference, &result.linear_depth, w, h);
            let new = match &previous_depth {
                Some(depth) => disoccluded(
                    ViewDepth {
                        settings: &views[i - 1].settings,
                        depth,
                    },
                    ViewDepth {
                        settings: &view.settings,
                        depth: &result.linear_depth,
                    },
                ),
                None => vec![false; w * h],
            };
            frames.push(PathFrameFigures {
                index: i as u32,
                rmse: error.interior.rmse,
                ao_ms: method_ms(&pass_times, config.method),
                disoccluded: new.iter().filter(|&&m| m).count(),
            });
            mask.extend_from_slice(&new);
            estimates.extend_from_slice(values);
            references.extend_from_slice(&view.reference);
            times.push(pass_times);
            previous_depth = Some(result.linear_depth);
        }
        let ao_times: Vec<f64> = frames.iter().map(|f| f.ao_ms).collect();
        let frame_times: Vec<f64> = times.iter().map(|f| f.iter().map(|p| p.ms).sum()).collect();
        let rmse: Vec<Option<f64>> = frames.iter().map(|f| f.rmse).collect();
        rows.push(PathRow {
            config: config.clone(),
            settled_rmse: settled_mean(&rmse),
            disoccluded: compare_masked(&estimates, &references, &mask),
            ao_ms: stats(&ao_times).ms,
            frame_ms: stats(&frame_times).ms,
            passes: summarize(&times),
            frames,
        });
        progress(config);
    }
    Ok(rows)
}

/// What accumulation costs one method at the medium preset, with and without it rendered in
/// alternating frames of one run along the same path: GPU medians over the frames, ms.
#[derive(Debug, Clone, Serialize)]
pub struct AccumulationCost {
    /// The method measured.
    pub method: Method,
    /// Its kernel, with accumulation (gtao's then samples half slices).
    pub kernel_ms: f64,
    /// Its kernel without accumulation.
    pub kernel_alone_ms: f64,
    /// The pass that accumulates: the accumulation's own, or the accumulating one-pass
    /// denoise (which also denoises).
    pub temporal_ms: f64,
    /// The denoise passes with accumulation that do not accumulate (the separable blur at
    /// half its radius; none with the one-pass denoise).
    pub blur_ms: f64,
    /// The denoise passes without accumulation.
    pub blur_alone_ms: f64,
    /// The method's passes with accumulation.
    pub ao_ms: f64,
    /// The method's passes without it.
    pub ao_alone_ms: f64,
}

/// Renders every method at the medium preset along `views` with and without accumulation
/// of `temporal_frames`, alternating frame by frame, and takes the medians of each pass.
pub fn measure_accumulation_cost(
    ctx: &Arc<Context>,
    mesh: &Mesh,
    views: &[PathView],
    base: &AoSettings,
    temporal_frames: u32,
) -> Result<Vec<AccumulationCost>> {
    let Some(first) = views.first() else {
        return Ok(Vec::new());
    };
    let mut costs = Vec::new();
    for method in Method::ALL {
        let frame = |frames| {
            let ao = AoSettings {
                methods: vec![method],
                blur_radius: base.blur_radius.max(1),
                temporal_frames: frames,
                ..base.clone()
            }
            .with_quality(Preset::Medium.quality());
            Frame::new(ctx, mesh, first.settings, ao)
        };
        let (mut with, mut alone) = (frame(temporal_frames)?, frame(0)?);
        let mut times: [Vec<Vec<vkao::pass_id::PassTime>>; 2] = [Vec::new(), Vec::new()];
        for (i, view) in views.iter().enumerate() {
            with.set_camera(view.settings.camera)?;
            with.set_frame_index(i as u32);
            alone.set_camera(view.settings.camera)?;
            times[0].push(with.render()?.pass_times);
            times[1].push(alone.render()?.pass_times);
        }
        let median = |frames: &[Vec<vkao::pass_id::PassTime>], keep: &dyn Fn(PassId) -> bool| {
            let per_frame: Vec<f64> = frames
                .iter()
                .map(|f| f.iter().filter(|p| keep(p.pass)).map(|p| p.ms).sum())
                .collect();
            stats(&per_frame).ms
        };
        let own = |p: PassId| p.method() == Some(method);
        costs.push(AccumulationCost {
            method,
            kernel_ms: median(&times[0], &|p| p == PassId::Kernel(method)),
            kernel_alone_ms: median(&times[1], &|p| p == PassId::Kernel(method)),
            temporal_ms: median(&times[0], &|p| own(p) && p.accumulates()),
            blur_ms: median(&times[0], &|p| own(p) && p.is_blur() && !p.accumulates()),
            blur_alone_ms: median(&times[1], &|p| own(p) && p.is_blur()),
            ao_ms: median(&times[0], &own),
            ao_alone_ms: median(&times[1], &own),
        });
    }
    Ok(costs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_settled_mean_is_over_the_last_half() {
        assert_eq!(settled_mean(&[Some(9.0), Some(1.0), Some(3.0)]), Some(2.0));
        assert_eq!(
            settled_mean(&[Some(9.0), Some(9.0), Some(1.0), Some(3.0)]),
            Some(2.0)
        );
        assert_eq!(settled_mean(&[Some(1.0), None]), None);
        assert_eq!(settled_mean(&[]), None);
    }

    #[test]
    fn every_method_and_preset_runs_with_and_without_accumulation() {
        let configs = path_configurations(16);
        assert_eq!(configs.len(), Method::ALL.len() * Preset::ALL.len() * 2);
        for method in Method::ALL {
            for preset in Preset::ALL {
                for frames in [0, 16] {
                    let want = PathConfig {
                        method,
                        preset,
                        temporal_frames: frames,
                    };
                    assert!(configs.contains(&want), "{want:?}");
                }
            }
        }
    }
}
