//! How the camera moved since the previous frame: what temporal accumulation reprojects its
//! history with.

use glam::Mat4;

use super::Frustum;

/// What one frame's accumulation needs to know about the camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraMotion {
    /// From this frame's view space to the previous frame's (the identity for a still
    /// camera).
    pub previous_from_current: Mat4,
    /// This frame's projection terms without its TAA jitter: the history is kept on the
    /// unjittered pixel grid, so that it averages each pixel's jittered samples over the
    /// pixel as a TAA does, and a still camera takes each pixel's history from itself.
    pub frustum: Frustum,
    /// The previous frame's, without its jitter (this frame's, if the projection is the
    /// same).
    pub previous_frustum: Frustum,
    /// For a pass reading motion vectors instead: what turns a texel's xy into pixels.
    pub motion_scale: [f32; 2],
}

impl CameraMotion {
    /// The rows of the affine part of `previous_from_current` (its last row is 0, 0, 0, 1:
    /// [`CameraMotion::is_rigid`], which the engine checks of a host's transform).
    pub fn affine_rows(&self) -> [[f32; 4]; 3] {
        let m = self.previous_from_current;
        [m.row(0).into(), m.row(1).into(), m.row(2).into()]
    }

    /// Whether `m` can be a camera's motion from one view space to another: finite, with
    /// the last row of an affine transform (within rounding), so that
    /// [`CameraMotion::affine_rows`] keeps all of it.
    pub fn is_rigid(m: Mat4) -> bool {
        m.is_finite() && (m.row(3) - glam::Vec4::W).abs().max_element() <= 1e-5
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rows_of_a_motion_transform_a_point_as_the_matrix_does() {
        let m = Mat4::from_rotation_y(0.3) * Mat4::from_translation(glam::vec3(1.0, -2.0, 0.5));
        let motion = CameraMotion {
            previous_from_current: m,
            frustum: Frustum::centred([1.0; 2]),
            previous_frustum: Frustum::centred([1.0; 2]),
            motion_scale: [0.0; 2],
        };
        let rows = motion.affine_rows();
        let p = glam::vec4(0.25, 4.0, -7.0, 1.0);
        let by_rows: Vec<f32> = rows.iter().map(|r| glam::Vec4::from(*r).dot(p)).collect();
        let want = m * p;
        for (got, want) in by_rows.iter().zip([want.x, want.y, want.z]) {
            assert!((got - want).abs() < 1e-5, "{got} against {want}");
        }
    }
}
