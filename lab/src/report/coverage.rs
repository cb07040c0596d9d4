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

/// Counts for a view of `width` x `height` with linear depth `depth`, rendered with
/// `guard_band` pixels around it and dispatched in tiles of `group` x `group` pixels from
/// the rendered image's corner; `sampled(d)` says whether a pixel at linear depth `d` takes
/// samples (R at least a pixel there). Tiles are those of the dispatch that hold view
/// pixels, judged by their view pixels (the guard band is not read back).
pub fn coverage(
    depth: &[f32],
    (width, height): (usize, usize),
    guard_band: usize,
    group: usize,
    sampled: impl Fn(f64) -> bool,
) -> Coverage {
    let sampled_at = |d: f32| d > 0.0 && sampled(f64::from(d));
    let background = depth
        .iter()
        .filter(|&&d| d.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater))
        .count();
    let sampled_count = depth.iter().filter(|&&d| sampled_at(d)).count();
    let group = group.max(1);
    // Tile index along one axis of view coordinate v.
    let tile_of = |v: usize| (v + guard_band) / group;
    // The first tile holding view pixels, on both axes (the guard band is the same).
    let first = tile_of(0);
    let tiles_x = tile_of(width.max(1) - 1) - first + 1;
    let tiles_y = tile_of(height.max(1) - 1) - first + 1;
    let mut busy = vec![false; tiles_x * tiles_y];
    for y in 0..height {
        for x in 0..width {
            if sampled_at(depth[y * width + x]) {
                busy[(tile_of(y) - first) * tiles_x + tile_of(x) - first] = true;
            }
        }
    }
    Coverage {
        pixels: depth.len(),
        background,
        under_a_pixel: depth.len() - background - sampled_count,
        sampled: sampled_count,
        tiles: busy.len(),
        empty_tiles: busy.iter().filter(|&&b| !b).count(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// R covers a pixel nearer than depth 100.
    fn near(d: f64) -> bool {
        d < 100.0
    }

    #[test]
    fn counts_follow_the_kernels_rules() {
        // 4 x 2 pixels: background, near, far (R under a pixel), near; then 4 near.
        let depth = [0.0, 1.0, 1e6, 1.0, 1.0, 1.0, 1.0, 1.0];
        let c = coverage(&depth, (4, 2), 0, 2, near);
        assert_eq!(
            (c.pixels, c.background, c.under_a_pixel, c.sampled),
            (8, 1, 1, 6)
        );
        assert_eq!((c.tiles, c.empty_tiles), (2, 0));
        let sky = coverage(&[0.0; 8], (4, 2), 0, 2, near);
        assert_eq!((sky.background, sky.empty_tiles), (8, 2));
    }

    #[test]
    fn tiles_are_the_dispatched_ones_when_the_guard_band_is_not_a_multiple_of_the_group() {
        // A 16 x 16 view inside a guard band of 5, in 8 x 8 groups: the dispatch's tiles
        // start 5 pixels before the view, so 3 x 3 of them hold view pixels, not 2 x 2.
        let mut depth = vec![0.0f32; 16 * 16];
        // View pixel (3, 0) lies in the dispatch's second tile column (rendered x = 8).
        depth[3] = 1.0;
        let c = coverage(&depth, (16, 16), 5, 8, near);
        assert_eq!((c.tiles, c.empty_tiles), (9, 8));
        // Without a guard band the grids agree.
        let c = coverage(&depth, (16, 16), 0, 8, near);
        assert_eq!((c.tiles, c.empty_tiles), (4, 3));
    }
}
