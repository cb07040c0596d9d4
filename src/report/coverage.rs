//! What the kernels left out of a frame: background pixels (returned as 1 at once), pixels
//! where R projects under one pixel (no samples taken), and workgroup tiles with no geometry.
//! Counted on the CPU from the frame's linear depth by the same rules the kernels apply.

use serde::Serialize;

/// Pixel and tile counts of one frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Coverage {
    /// Pixels in the view.
    pub pixels: usize,
    /// Pixels showing no geometry: 1 without any work.
    pub background: usize,
    /// Geometry pixels where R projects under one pixel: 1 without samples.
    pub under_a_pixel: usize,
    /// Pixels that took samples.
    pub sampled: usize,
    /// Workgroup tiles over the view.
    pub tiles: usize,
    /// Tiles holding no pixel that takes samples.
    pub empty_tiles: usize,
}

/// Counts for a view of `width` x `height` with linear depth `depth`, radius `radius` and
/// vertical projection scale `proj_scale_y`, in tiles of `group` x `group` pixels.
pub fn coverage(
    depth: &[f32],
    width: usize,
    height: usize,
    radius: f64,
    proj_scale_y: f64,
    group: usize,
) -> Coverage {
    let sampled_at =
        |d: f32| d > 0.0 && radius * proj_scale_y * 0.5 * height as f64 / f64::from(d) >= 1.0;
    let background = depth
        .iter()
        .filter(|&&d| d.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater))
        .count();
    let sampled = depth.iter().filter(|&&d| sampled_at(d)).count();
    let group = group.max(1);
    let (tiles_x, tiles_y) = (width.div_ceil(group), height.div_ceil(group));
    let empty_tiles = (0..tiles_x * tiles_y)
        .filter(|t| {
            let (tx, ty) = (t % tiles_x, t / tiles_x);
            let xs = tx * group..((tx + 1) * group).min(width);
            let ys = ty * group..((ty + 1) * group).min(height);
            !ys.into_iter()
                .any(|y| xs.clone().any(|x| sampled_at(depth[y * width + x])))
        })
        .count();
    Coverage {
        pixels: depth.len(),
        background,
        under_a_pixel: depth.len() - background - sampled,
        sampled,
        tiles: tiles_x * tiles_y,
        empty_tiles,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_follow_the_kernels_rules() {
        // 4 x 2 pixels: background, near, far (R under a pixel), near; then 4 near.
        let depth = [0.0, 1.0, 1e6, 1.0, 1.0, 1.0, 1.0, 1.0];
        let c = coverage(&depth, 4, 2, 1.0, 1.0, 2);
        assert_eq!(
            (c.pixels, c.background, c.under_a_pixel, c.sampled),
            (8, 1, 1, 6)
        );
        assert_eq!((c.tiles, c.empty_tiles), (2, 0));
        let sky = coverage(&[0.0; 8], 4, 2, 1.0, 1.0, 2);
        assert_eq!((sky.background, sky.empty_tiles), (8, 2));
    }
}
