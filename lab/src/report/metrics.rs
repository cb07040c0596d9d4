//! Error metrics of an AO image against the reference, over the pixels that show geometry:
//! once over all of them, once over those at least one pixel away from a depth
//! discontinuity (where raster and ray cast can disagree on what a pixel sees), and once
//! over the rest, the edge pixels (where a blur or an upsample that crosses depth steps
//! fails first).

use serde::Serialize;

/// Error figures of one set of pixels. Over no pixels at all (a view without geometry, or
/// with none away from discontinuities) there are no figures: every one is `None` (`null`
/// in JSON), never a perfect score.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorStats {
    /// How many pixels the figures cover.
    pub pixels: usize,
    /// Root-mean-square error.
    pub rmse: Option<f64>,
    /// Mean absolute error.
    pub mae: Option<f64>,
    /// Mean signed error (estimate - reference): positive is too bright.
    pub bias: Option<f64>,
    /// 99th percentile of the absolute error.
    pub p99: Option<f64>,
    /// 10 log10(1 / MSE) in dB (peak 1); `None` when the images are equal (or there are no
    /// pixels).
    pub psnr: Option<f64>,
}

/// Error figures over all geometry pixels and over those away from discontinuities.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorReport {
    /// Over every pixel that shows geometry.
    pub all: ErrorStats,
    /// Over the geometry pixels at least one pixel away from a depth discontinuity.
    pub interior: ErrorStats,
    /// Over the other geometry pixels: within one pixel of a discontinuity.
    pub edge: ErrorStats,
}

/// Figures of `estimate` against `reference` over the pixels `select` keeps.
fn stats(estimate: &[f32], reference: &[f32], select: impl Fn(usize) -> bool) -> ErrorStats {
    let mut errors: Vec<f64> = (0..estimate.len())
        .filter(|&i| select(i))
        .map(|i| f64::from(estimate[i]) - f64::from(reference[i]))
        .collect();
    let n = errors.len();
    if n == 0 {
        return ErrorStats {
            pixels: 0,
            rmse: None,
            mae: None,
            bias: None,
            p99: None,
            psnr: None,
        };
    }
    let count = n as f64;
    let mse = errors.iter().map(|e| e * e).sum::<f64>() / count;
    let bias = errors.iter().sum::<f64>() / count;
    errors.iter_mut().for_each(|e| *e = e.abs());
    let mae = errors.iter().sum::<f64>() / count;
    errors.sort_by(f64::total_cmp);
    let p99 = errors[((0.99 * count).ceil() as usize).clamp(1, n) - 1];
    ErrorStats {
        pixels: n,
        rmse: Some(mse.sqrt()),
        mae: Some(mae),
        bias: Some(bias),
        p99: Some(p99),
        psnr: (mse > 0.0).then(|| 10.0 * (1.0 / mse).log10()),
    }
}

/// Marks pixels within one pixel of a depth discontinuity, or of background: a pixel is a
/// discontinuity when, on either axis, its depth leaves the line through its two neighbours
/// by more than 2% of its depth (planes at any tilt pass; silhouettes and creases do not).
pub fn near_discontinuity(depth: &[f32], width: usize, height: usize) -> Vec<bool> {
    let at = |x: isize, y: isize| -> f64 {
        if x < 0 || y < 0 || x >= width as isize || y >= height as isize {
            0.0
        } else {
            f64::from(depth[y as usize * width + x as usize])
        }
    };
    let broken = |x: isize, y: isize| {
        let c = at(x, y);
        if c <= 0.0 {
            return true;
        }
        [(1, 0), (0, 1)].iter().any(|&(dx, dy)| {
            let (a, b) = (at(x - dx, y - dy), at(x + dx, y + dy));
            a <= 0.0 || b <= 0.0 || (a + b - 2.0 * c).abs() > 0.02 * c
        })
    };
    let mut marks = vec![false; width * height];
    for y in 0..height as isize {
        for x in 0..width as isize {
            if broken(x, y) {
                for ny in (y - 1).max(0)..=(y + 1).min(height as isize - 1) {
                    for nx in (x - 1).max(0)..=(x + 1).min(width as isize - 1) {
                        marks[ny as usize * width + nx as usize] = true;
                    }
                }
            }
        }
    }
    marks
}

/// The pixels [`ErrorReport::interior`] covers: geometry at least one pixel away from a
/// depth discontinuity.
pub fn interior(depth: &[f32], width: usize, height: usize) -> Vec<bool> {
    let near = near_discontinuity(depth, width, height);
    depth
        .iter()
        .zip(near)
        .map(|(&d, n)| d > 0.0 && !n)
        .collect()
}

/// The error report of `estimate` against `reference`, over pixels with `depth > 0`.
pub fn compare(
    estimate: &[f32],
    reference: &[f32],
    depth: &[f32],
    width: usize,
    height: usize,
) -> ErrorReport {
    let interior = interior(depth, width, height);
    ErrorReport {
        all: stats(estimate, reference, |i| depth[i] > 0.0),
        interior: stats(estimate, reference, |i| interior[i]),
        edge: stats(estimate, reference, |i| depth[i] > 0.0 && !interior[i]),
    }
}

/// The figures of `estimate` against `reference` over the pixels `mask` marks.
pub fn compare_masked(estimate: &[f32], reference: &[f32], mask: &[bool]) -> ErrorStats {
    stats(estimate, reference, |i| mask[i])
}

/// Pixels whose reference k_A is below this have too few open directions for a bent normal
/// to compare: at 256 rays a pixel, at least 128 of them open, so that the reference's own
/// direction is good to a few degrees.
pub const BENT_NORMAL_MIN_K: f32 = 0.5;

/// Angles between two sets of directions, in degrees. Over no pixels, no figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AngleStats {
    /// How many pixels the figures cover.
    pub pixels: usize,
    /// Mean angle.
    pub mean_degrees: Option<f64>,
    /// 90th percentile of the angle.
    pub p90_degrees: Option<f64>,
}

/// The angles between `estimate`'s bent normals and the reference's, over the geometry
/// pixels at least one pixel from a depth discontinuity whose reference k_A is at least
/// [`BENT_NORMAL_MIN_K`] (and where both give a direction).
pub fn compare_bent_normals(
    estimate: &[[f32; 3]],
    reference: &[[f32; 3]],
    reference_k: &[f32],
    depth: &[f32],
    (width, height): (usize, usize),
) -> AngleStats {
    let near = near_discontinuity(depth, width, height);
    let unit = |v: &[f32; 3]| glam::DVec3::from(v.map(f64::from)).try_normalize();
    let mut angles: Vec<f64> = (0..estimate.len())
        .filter(|&i| depth[i] > 0.0 && !near[i] && reference_k[i] >= BENT_NORMAL_MIN_K)
        .filter_map(|i| Some(unit(&estimate[i])?.angle_between(unit(&reference[i])?)))
        .map(f64::to_degrees)
        .collect();
    angles.sort_by(f64::total_cmp);
    let n = angles.len();
    AngleStats {
        pixels: n,
        mean_degrees: (n > 0).then(|| angles.iter().sum::<f64>() / n as f64),
        p90_degrees: (n > 0).then(|| angles[((0.9 * n as f64).ceil() as usize).clamp(1, n) - 1]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_images_give_known_figures() {
        let reference = [0.5f32, 0.5, 0.5, 0.5, 1.0];
        let estimate = [0.6f32, 0.4, 0.6, 0.6, 0.0];
        // The last pixel is background and does not count.
        let depth = [1.0f32, 1.0, 1.0, 1.0, 0.0];
        let s = stats(&estimate, &reference, |i| depth[i] > 0.0);
        assert_eq!(s.pixels, 4);
        assert!((s.rmse.unwrap() - 0.1).abs() < 1e-6);
        assert!((s.mae.unwrap() - 0.1).abs() < 1e-6);
        assert!((s.bias.unwrap() - 0.05).abs() < 1e-6);
        assert!((s.p99.unwrap() - 0.1).abs() < 1e-6);
        assert!((s.psnr.unwrap() - 20.0).abs() < 1e-4);
        let same = stats(&reference, &reference, |_| true);
        assert_eq!((same.rmse, same.psnr), (Some(0.0), None));
        // No pixels: no figures, not a perfect score.
        let none = stats(&estimate, &reference, |_| false);
        assert_eq!(
            serde_json::to_value(none).unwrap(),
            serde_json::json!({"pixels": 0, "rmse": null, "mae": null, "bias": null,
                "p99": null, "psnr": null})
        );
    }

    #[test]
    fn bent_normal_angles_count_only_open_enough_interior_pixels() {
        // A 7 x 5 plane: only the middle row's pixels 2 to 4 are two pixels from the image's
        // border (the rest count as near a discontinuity).
        let (w, h) = (7, 5);
        let depth = vec![2.0f32; w * h];
        let up = [0.0f32, 1.0, 0.0];
        let tilted = [0.0f32, 0.5f32.sqrt(), 0.5f32.sqrt()];
        let reference = vec![up; w * h];
        let mut estimate = vec![up; w * h];
        let row = 2 * w;
        estimate[row + 2] = tilted;
        estimate[row + 3] = [0.0, 0.0, 1.0];
        // Too occluded to count, however wrong; and a border pixel, also wrong.
        let mut k = vec![1.0f32; w * h];
        k[row + 4] = 0.2;
        estimate[row + 4] = [0.0, -1.0, 0.0];
        estimate[row] = [0.0, -1.0, 0.0];
        let s = compare_bent_normals(&estimate, &reference, &k, &depth, (w, h));
        assert_eq!(s.pixels, 2);
        assert!(
            (s.mean_degrees.unwrap() - (45.0 + 90.0) / 2.0).abs() < 1e-4,
            "{s:?}"
        );
        assert!((s.p90_degrees.unwrap() - 90.0).abs() < 1e-4);
        let none = compare_bent_normals(&estimate, &reference, &vec![0.0; w * h], &depth, (w, h));
        assert_eq!((none.pixels, none.mean_degrees), (0, None));
    }

    #[test]
    fn the_99th_percentile_picks_the_tail() {
        let reference = vec![0.0f32; 200];
        let mut estimate = vec![0.0f32; 200];
        estimate[..2].copy_from_slice(&[0.5, 0.25]);
        let s = stats(&estimate, &reference, |_| true);
        // 99% of 200 is 198: the 198th smallest error is 0, the two largest are above it.
        assert_eq!(s.p99, Some(0.0));
        estimate[2] = 0.125;
        assert_eq!(stats(&estimate, &reference, |_| true).p99, Some(0.125));
    }

    #[test]
    fn planes_are_interior_and_steps_are_not() {
        // A tilted plane (depth linear in x) with a step at x = 5.
        let (w, h) = (10, 5);
        let depth: Vec<f32> = (0..w * h)
            .map(|i| {
                let x = (i % w) as f32;
                if x < 5.0 {
                    10.0 + x
                } else {
                    30.0 + x
                }
            })
            .collect();
        let near = near_discontinuity(&depth, w, h);
        let row = |y: usize| (0..w).map(|x| near[y * w + x]).collect::<Vec<_>>();
        // Image borders count as background; x = 3..=6 border the step.
        assert_eq!(
            row(2),
            [true, true, false, true, true, true, true, false, true, true]
        );
        assert!(row(0).iter().all(|&m| m));
    }
}
