//! `vkao timing`: per-pass GPU time of every method at its default preset over several image
//! sizes, with the shared-tile and direct-fetch variants and two workgroup shapes side by side
//! in one run, as a table and JSON a CI job can compare between commits.

use std::sync::Arc;

use serde::Serialize;

use crate::error::Result;
use crate::frame::{AoSettings, Frame};
use crate::method::Method;
use crate::passes::tile::DepthTile;
use crate::scene::Mesh;
use crate::settings::FrameSettings;
use crate::vk::{Context, PassTime};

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
    /// The spread of `values` (nearest-rank percentiles); zeros for no values.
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
}

/// The variants timed side by side: the default tile, direct fetch, and a 16 x 16 tile.
pub fn variants() -> Vec<(String, DepthTile)> {
    let tile = DepthTile::default();
    let wide = DepthTile { group: 16, ..tile };
    vec![
        ("tile 8x8".to_string(), tile),
        ("direct 8x8".to_string(), tile.direct()),
        ("tile 16x16".to_string(), wide),
    ]
}

/// Times every method at `base`'s settings over `sizes` (the view of `view` at each size),
/// after `warmup` frames, over `frames` frames; `progress` is called after each row.
#[allow(clippy::too_many_arguments)]
pub fn run_timing(
    ctx: &Arc<Context>,
    mesh: &Mesh,
    view: FrameSettings,
    sizes: &[(u32, u32)],
    warmup: u32,
    frames: u32,
    base: &AoSettings,
    mut progress: impl FnMut(&TimingRow),
) -> Result<Vec<TimingRow>> {
    let mut rows = Vec::new();
    for &(width, height) in sizes {
        let settings = FrameSettings {
            width,
            height,
            ..view
        };
        for method in Method::SCREEN_SPACE {
            for (variant, tile) in variants() {
                let ao = AoSettings {
                    methods: vec![method],
                    tile,
                    ..base.clone()
                };
                let mut frame = Frame::new(ctx, mesh, settings, ao)?;
                for _ in 0..warmup {
                    frame.render()?;
                }
                let (mut kernel, mut blur, mut total) = (Vec::new(), Vec::new(), Vec::new());
                for _ in 0..frames.max(1) {
                    let times = frame.render()?.pass_times;
                    let sum = |keep: &dyn Fn(&PassTime) -> bool| {
                        times.iter().filter(|p| keep(p)).map(|p| p.ms).sum::<f64>()
                    };
                    kernel.push(sum(&|p| p.name == method.name()));
                    blur.push(sum(&|p| {
                        p.name.starts_with(&format!("{}.blur", method.name()))
                    }));
                    total.push(sum(&|_| true));
                }
                let row = TimingRow {
                    method,
                    variant,
                    width,
                    height,
                    kernel_ms: Spread::of(&kernel),
                    blur_ms: Spread::of(&blur),
                    frame_ms: Spread::of(&total),
                };
                progress(&row);
                rows.push(row);
            }
        }
    }
    Ok(rows)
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
        assert!(v[0].1.enabled && !v[1].1.enabled && v[2].1.group == 16);
    }
}
