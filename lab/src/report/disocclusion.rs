//! Which pixels a frame sees that the previous frame did not: the disoccluded pixels, where
//! temporal accumulation has no history and any it keeps is a ghost. Found from the two
//! frames' cameras and linear depths alone (not from what the accumulation pass decided), so
//! that the bench measures the pass's rejection against geometry.
//!
//! A geometry pixel of the current frame is disoccluded when its view point, carried into the
//! previous frame's view, projects off that view, lands where the previous frame shows
//! background, or lands where none of the four previous pixels around it holds a depth within
//! [`DISOCCLUSION_TOLERANCE`] of the point's depth there (something else was in front, or the
//! point was behind the surface the previous frame saw).

use glam::{DMat4, DVec2, DVec3, DVec4};

use vkao::settings::FrameSettings;

/// The largest relative depth difference at which a previous pixel still shows the same
/// surface: 1%, tighter than the accumulation's own test, so that the bench does not count a
/// ghost as a match.
pub const DISOCCLUSION_TOLERANCE: f64 = 0.01;

/// One frame's view (its camera and projection, without the guard band: the view's pixels)
/// and its linear depth, row 0 at the top, 0 or less for background.
#[derive(Debug, Clone, Copy)]
pub struct ViewDepth<'a> {
    /// The frame's size, camera and projection.
    pub settings: &'a FrameSettings,
    /// `settings.width * settings.height` linear depths.
    pub depth: &'a [f32],
}

/// The pixel of view `settings` a world point falls on (continuous, (0, 0) the top-left
/// corner), and its linear depth; `None` behind the camera.
fn project(settings: &FrameSettings, point: DVec3) -> Option<(DVec2, f64)> {
    let view = settings.camera.view().transform_point3(point);
    let depth = -view.z;
    let clip = settings.view_matrix() * view.extend(1.0);
    if depth <= 0.0 || clip.w <= 0.0 {
        return None;
    }
    let ndc = DVec2::new(clip.x, clip.y) / clip.w;
    let size = DVec2::new(f64::from(settings.width), f64::from(settings.height));
    Some(((ndc + 1.0) * 0.5 * size, depth))
}

/// The world point of pixel `(x, y)` at linear depth `depth`: the view point with z = -depth
/// whose clip coordinates divide to the pixel centre's NDC (two linear equations in x and y,
/// so any projection matrix, perspective or orthographic, unprojects the same way).
fn unproject(
    settings: &FrameSettings,
    inverse_view: &DMat4,
    x: usize,
    y: usize,
    depth: f64,
) -> DVec3 {
    let m = settings.view_matrix();
    let ndc = DVec2::new(
        (x as f64 + 0.5) / f64::from(settings.width) * 2.0 - 1.0,
        (y as f64 + 0.5) / f64::from(settings.height) * 2.0 - 1.0,
    );
    let z = -depth;
    // Row r of clip = M (X, Y, z, 1): a_r X + b_r Y + c_r; clip.x = ndc.x clip.w, clip.y = ndc.y clip.w.
    let row = |r: usize| DVec4::new(m.col(0)[r], m.col(1)[r], m.col(2)[r] * z + m.col(3)[r], 0.0);
    let (rx, ry, rw) = (row(0), row(1), row(3));
    let ex = rx - rw * ndc.x;
    let ey = ry - rw * ndc.y;
    let det = ex.x * ey.y - ex.y * ey.x;
    let px = (-ex.z * ey.y + ey.z * ex.y) / det;
    let py = (-ey.z * ex.x + ex.z * ey.x) / det;
    inverse_view.transform_point3(DVec3::new(px, py, z))
}

/// The disoccluded pixels of `current` after `previous` (see the module's rules): one flag
/// per pixel of `current`, false on background.
pub fn disoccluded(previous: ViewDepth, current: ViewDepth) -> Vec<bool> {
    let (w, h) = (
        current.settings.width as usize,
        current.settings.height as usize,
    );
    let (pw, ph) = (
        previous.settings.width as i64,
        previous.settings.height as i64,
    );
    let inverse_view = current.settings.camera.view().inverse();
    let previous_at = |x: i64, y: i64| -> f64 {
        if (0..pw).contains(&x) && (0..ph).contains(&y) {
            f64::from(previous.depth[(y * pw + x) as usize])
        } else {
            0.0
        }
    };
    (0..w * h)
        .map(|i| {
            let depth = f64::from(current.depth[i]);
            // Background (and any value that is not a positive depth) is never new.
            if depth.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return false;
            }
            let point = unproject(current.settings, &inverse_view, i % w, i / w, depth);
            let Some((at, expected)) = project(previous.settings, point) else {
                return true;
            };
            let corner = at - 0.5;
            let (bx, by) = (corner.x.floor() as i64, corner.y.floor() as i64);
            let seen = (0..4).any(|t| {
                let (x, y) = (bx + (t & 1), by + (t >> 1));
                let d = previous_at(x, y);
                // The tap's surface carried to the point's position along its own slope
                // (the gentler one-sided difference on each axis, which does not reach
                // across an edge), so that a plane seen at a grazing angle matches.
                let slope = |(ax, ay): (i64, i64)| {
                    let (back, ahead) = (previous_at(x - ax, y - ay), previous_at(x + ax, y + ay));
                    [ahead - d, d - back]
                        .into_iter()
                        .zip([ahead, back])
                        .filter(|&(_, n)| n > 0.0)
                        .map(|(g, _)| g)
                        .min_by(|a, b| a.abs().total_cmp(&b.abs()))
                        .unwrap_or(0.0)
                };
                let offset = at - DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                let carried = d + slope((1, 0)) * offset.x + slope((0, 1)) * offset.y;
                d > 0.0 && (carried - expected).abs() <= DISOCCLUSION_TOLERANCE * expected
            });
            !seen
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use vkao::view::{Camera, Far, Projection};

    /// A view of `size` from `eye` looking down -z.
    fn settings(eye: DVec3, size: (u32, u32)) -> FrameSettings {
        let camera = Camera::new(eye, eye - DVec3::Z, DVec3::Y);
        let projection = Projection {
            fov_y_degrees: 60.0,
            near: 0.1,
            far: Far::Finite(100.0),
            reverse_z: false,
        };
        FrameSettings::new(size.0, size.1, camera, projection)
    }

    /// The analytic depth of a square of half-size `half` at depth `front` in front of a wall
    /// at depth `back`, both facing a camera at `eye` (on the z = 0 plane looking down -z).
    fn square_on_wall(s: &FrameSettings, half: f64, front: f64, back: f64) -> Vec<f32> {
        let inverse_view = s.camera.view().inverse();
        let (w, h) = (s.width as usize, s.height as usize);
        (0..w * h)
            .map(|i| {
                let p = unproject(s, &inverse_view, i % w, i / w, front);
                let inside = p.x.abs() <= half && p.y.abs() <= half;
                (if inside { front } else { back }) as f32
            })
            .collect()
    }

    #[test]
    fn unprojection_inverts_projection() {
        let s = settings(DVec3::new(0.3, -0.2, 1.0), (64, 40));
        let inverse_view = s.camera.view().inverse();
        for (x, y, d) in [(0, 0, 1.0), (63, 39, 7.5), (20, 31, 1e3)] {
            let p = unproject(&s, &inverse_view, x, y, d);
            let (at, depth) = project(&s, p).unwrap();
            assert!((at - DVec2::new(x as f64 + 0.5, y as f64 + 0.5)).length() < 1e-9);
            assert!((depth - d).abs() < 1e-9 * d);
        }
    }

    #[test]
    fn a_sideways_step_uncovers_the_wall_strip_parallax_predicts() {
        // The camera moves by t along x: a point at depth d moves by f t / d pixels, so the
        // wall behind the square's trailing edge is uncovered over f t (1/front - 1/back)
        // pixels of each row through the square; nothing else is new but the wall entering
        // at the image's edge, f t / back pixels wide.
        let (w, h) = (160u32, 100u32);
        let before = settings(DVec3::ZERO, (w, h));
        let t = 0.3;
        let after = settings(DVec3::new(t, 0.0, 0.0), (w, h));
        let (front, back) = (2.0, 10.0);
        let depth_before = square_on_wall(&before, 0.4, front, back);
        let depth_after = square_on_wall(&after, 0.4, front, back);
        let mask = disoccluded(
            ViewDepth {
                settings: &before,
                depth: &depth_before,
            },
            ViewDepth {
                settings: &after,
                depth: &depth_after,
            },
        );
        let f = 0.5 * f64::from(h) * after.frustum().scale[1] as f64;
        let strip = f * t * (1.0 / front - 1.0 / back);
        let edge = f * t / back;
        let row = (h / 2) as usize * w as usize;
        let new_in_row = mask[row..row + w as usize].iter().filter(|&&m| m).count() as f64;
        assert!(
            (new_in_row - (strip + edge)).abs() <= 1.5,
            "{new_in_row} new pixels in the middle row, expected {strip:.1} + {edge:.1}"
        );
        // A row above the square sees only the edge.
        let top = &mask[5 * w as usize..6 * w as usize];
        let new_in_top = top.iter().filter(|&&m| m).count() as f64;
        assert!(
            (new_in_top - edge).abs() <= 1.0,
            "{new_in_top} against {edge:.1}"
        );
        // A still camera uncovers nothing.
        let still = disoccluded(
            ViewDepth {
                settings: &after,
                depth: &depth_after,
            },
            ViewDepth {
                settings: &after,
                depth: &depth_after,
            },
        );
        assert!(still.iter().all(|&m| !m));
    }
}
