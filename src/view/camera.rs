//! The look-at camera of the conventions, in f64.
//!
//! The view is right-handed (the camera looks down -Z of view space, as glam's `look_at_rh`).
//! Geometry is uploaded relative to the eye, so the view used on the GPU is the rotation of a
//! camera at the origin: a scene far from the origin keeps its precision.

use glam::{DMat4, DVec3};
use serde::Serialize;

use crate::error::{Error, Result};

/// Where the camera is and where it looks, in world units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Camera {
    /// The camera's position.
    pub eye: DVec3,
    /// The point it looks at.
    pub target: DVec3,
    /// The world direction that appears up in the image; need not be unit length or
    /// orthogonal to the view direction, only not parallel to it.
    pub up: DVec3,
}

impl Camera {
    /// A camera at `eye` looking at `target`, with `up` as the image's up.
    pub fn new(eye: DVec3, target: DVec3, up: DVec3) -> Self {
        Camera { eye, target, up }
    }

    /// Rejects a camera that has no well-defined view: non-finite values, the eye on the
    /// target, or `up` parallel to the view direction.
    pub fn validate(&self) -> Result<()> {
        let finite = self.eye.is_finite() && self.target.is_finite() && self.up.is_finite();
        if !finite {
            return Err(Error::invalid(
                "camera",
                "eye, target and up must be finite",
            ));
        }
        let forward = self.target - self.eye;
        if !forward.length().is_finite() {
            return Err(Error::invalid(
                "camera",
                "eye and target are too far apart: their distance overflows a 64-bit float",
            ));
        }
        let scale = self
            .eye
            .abs()
            .max_element()
            .max(self.target.abs().max_element());
        // The eye-target distance must be resolvable in f64 at the coordinates' magnitude.
        if forward.length() <= scale * 1e-12 || forward.length() == 0.0 {
            return Err(Error::invalid(
                "camera",
                "eye and target are the same point",
            ));
        }
        if self.up.length() == 0.0 {
            return Err(Error::invalid("camera", "up vector is zero"));
        }
        if forward.normalize().cross(self.up.normalize()).length() < 1e-9 {
            return Err(Error::invalid(
                "camera",
                "up vector is parallel to the view direction",
            ));
        }
        Ok(())
    }

    /// Unit view direction (view space -Z) in world space.
    pub fn forward(&self) -> DVec3 {
        (self.target - self.eye).normalize()
    }

    /// The view matrix of this camera moved to the origin: world directions to view space.
    pub fn view_rotation(&self) -> DMat4 {
        DMat4::look_at_rh(DVec3::ZERO, self.target - self.eye, self.up)
    }

    /// The full right-handed look-at view matrix (world points to view space).
    pub fn view(&self) -> DMat4 {
        DMat4::look_at_rh(self.eye, self.target, self.up)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn view_rotation_maps_forward_to_minus_z() {
        let cam = Camera::new(
            DVec3::new(1e5, 3.0, -2.0),
            DVec3::new(1e5 + 1.0, 3.0, -2.0),
            DVec3::Y,
        );
        let v = cam.view_rotation().transform_vector3(cam.forward());
        assert!((v - DVec3::NEG_Z).length() < 1e-12, "{v}");
        let up = cam.view_rotation().transform_vector3(DVec3::Y);
        assert!((up - DVec3::Y).length() < 1e-12, "{up}");
    }

    #[test]
    fn degenerate_cameras_are_rejected() {
        let at = DVec3::new(1.0, 2.0, 3.0);
        assert!(Camera::new(at, at, DVec3::Y).validate().is_err());
        assert!(Camera::new(at, at + DVec3::Y, DVec3::Y).validate().is_err());
        assert!(Camera::new(at, at + DVec3::X, DVec3::ZERO)
            .validate()
            .is_err());
        assert!(Camera::new(DVec3::NAN, at, DVec3::Y).validate().is_err());
        assert!(Camera::new(at, at + DVec3::X, DVec3::Y).validate().is_ok());
    }
}
