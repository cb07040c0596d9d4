//! A triangle mesh in world units (f64), with the checks every scene passes before upload.

use glam::DVec3;

use crate::error::{Error, Result};
use crate::view::Bounds;

/// Indexed triangles. Positions are f64 so that a scene far from the origin loses nothing
/// before the eye is subtracted.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions in world units.
    pub positions: Vec<DVec3>,
    /// Each triangle's three indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// Checks that the mesh can be drawn: at least one triangle, finite positions, indices in
    /// range. `scene` names the mesh in the error.
    pub fn validate(&self, scene: &str) -> Result<()> {
        let invalid = |message: String| Error::InvalidScene {
            scene: scene.to_string(),
            message,
        };
        if self.triangles.is_empty() {
            return Err(invalid("the mesh has no triangles".into()));
        }
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(invalid(format!(
                "vertex {} has a non-finite coordinate {}",
                i + 1,
                self.positions[i]
            )));
        }
        let count = self.positions.len();
        for (t, triangle) in self.triangles.iter().enumerate() {
            if let Some(&index) = triangle.iter().find(|&&i| i as usize >= count) {
                return Err(invalid(format!(
                    "triangle {} refers to vertex {} but there are only {count} vertices",
                    t + 1,
                    u64::from(index) + 1
                )));
            }
        }
        Ok(())
    }

    /// The bounds of the vertices that triangles use. `None` for a mesh without triangles.
    pub fn bounds(&self) -> Option<Bounds> {
        let mut used = self
            .triangles
            .iter()
            .flatten()
            .map(|&i| self.positions[i as usize]);
        let first = used.next()?;
        let (min, max) = used.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p)));
        Some(Bounds { min, max })
    }

    /// Positions relative to `origin`, subtracted in f64 and then rounded to f32: what the
    /// GPU gets, so that precision follows the distance from the camera, not from the origin.
    pub fn positions_relative_to(&self, origin: DVec3) -> Vec<[f32; 3]> {
        self.positions
            .iter()
            .map(|&p| (p - origin).as_vec3().to_array())
            .collect()
    }

    /// Appends another mesh, offsetting its indices.
    pub fn append(&mut self, other: &Mesh) {
        let offset = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + offset, t[1] + offset, t[2] + offset]),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn triangle() -> Mesh {
        Mesh {
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::Y],
            triangles: vec![[0, 1, 2]],
        }
    }

    #[test]
    fn a_valid_triangle_passes() {
        assert!(triangle().validate("t").is_ok());
        let b = triangle().bounds().unwrap();
        assert_eq!(b.min, DVec3::ZERO);
        assert_eq!(b.max, DVec3::new(1.0, 1.0, 0.0));
    }

    #[test]
    fn empty_nan_and_out_of_range_are_rejected() {
        let empty = Mesh::default();
        assert!(empty
            .validate("e")
            .unwrap_err()
            .to_string()
            .contains("no triangles"));
        let mut nan = triangle();
        nan.positions[1].y = f64::NAN;
        assert!(nan
            .validate("n")
            .unwrap_err()
            .to_string()
            .contains("vertex 2"));
        let mut inf = triangle();
        inf.positions[2].z = f64::INFINITY;
        assert!(inf
            .validate("i")
            .unwrap_err()
            .to_string()
            .contains("non-finite"));
        let mut range = triangle();
        range.triangles[0][2] = 3;
        let message = range.validate("r").unwrap_err().to_string();
        assert!(message.contains("vertex 4"), "{message}");
    }

    #[test]
    fn relative_positions_keep_precision_far_from_the_origin() {
        let far = DVec3::splat(1e7);
        let mesh = Mesh {
            positions: vec![far + DVec3::new(0.001, 0.0, 0.0)],
            triangles: vec![],
        };
        let p = mesh.positions_relative_to(far);
        assert!((p[0][0] - 0.001).abs() < 1e-9);
    }

    #[test]
    fn append_offsets_indices() {
        let mut a = triangle();
        a.append(&triangle());
        assert_eq!(a.triangles[1], [3, 4, 5]);
        assert!(a.validate("a").is_ok());
    }
}
