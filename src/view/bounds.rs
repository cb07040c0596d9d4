//! The axis-aligned box a scene's geometry lies in: what the precision checks and a frame's
//! default view are computed from.

use glam::DVec3;

/// An axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// The smallest coordinate on each axis.
    pub min: DVec3,
    /// The largest coordinate on each axis.
    pub max: DVec3,
}

impl Bounds {
    /// The centre of the box.
    pub fn center(&self) -> DVec3 {
        (self.min + self.max) * 0.5
    }

    /// Radius of the sphere around [`Self::center`] that holds the box.
    pub fn radius(&self) -> f64 {
        (self.max - self.min).length() * 0.5
    }
}
