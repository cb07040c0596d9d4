//! A scene the headless renderer draws: a mesh with its own default view. The built-in
//! scenes are generated here; scene files are read by the lab (`vkao-lab`).

use glam::DVec3;

use super::builtin;
use super::mesh::Mesh;
use crate::error::{Error, Result};
use crate::view::{Bounds, Camera, Far, Projection};

pub use super::builtin::{BUILTIN_SCENES, DEFAULT_SCENE};

/// A scene's own idea of how to look at it: used for every setting not given explicitly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneView {
    /// The default camera.
    pub camera: Camera,
    /// The default projection.
    pub projection: Projection,
    /// Occlusion radius in world units.
    pub radius: f64,
}

/// A loaded, validated scene.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Its name: `builtin:NAME`, or the path of the file it was read from.
    pub name: String,
    /// The scene's geometry.
    pub mesh: Mesh,
    /// How to look at it when the caller does not say.
    pub default_view: SceneView,
}

impl Scene {
    /// The built-in scene `name` (one of [`BUILTIN_SCENES`]), named `builtin:NAME`.
    pub fn builtin(name: &str) -> Result<Scene> {
        let (mesh, default_view) = builtin::builtin(name).ok_or_else(|| {
            Error::invalid(
                "scene",
                format!(
                    "unknown built-in scene `{name}` (choose from {})",
                    BUILTIN_SCENES.join(", ")
                ),
            )
        })?;
        Ok(Scene {
            name: format!("builtin:{name}"),
            mesh,
            default_view,
        })
    }
}

/// A view of the whole bounding box from the front, slightly above and to the right, with a
/// depth range and AO radius proportional to the scene's size.
pub fn framing_view(mesh: &Mesh) -> SceneView {
    let bounds = mesh.bounds().unwrap_or(Bounds {
        min: DVec3::ZERO,
        max: DVec3::ONE,
    });
    let fov_y_degrees: f64 = 60.0;
    // A flat or point-like mesh still gets a usable camera distance.
    let radius = bounds
        .radius()
        .max(bounds.center().abs().max_element() * 1e-6)
        .max(1e-9);
    // The bounding sphere just fits the view; the object itself, usually smaller, fills it.
    let distance = radius / (fov_y_degrees.to_radians() * 0.5).sin() * 0.9;
    let direction = DVec3::new(0.45, 0.4, 1.0).normalize();
    let target = bounds.center();
    SceneView {
        camera: Camera::new(target + direction * distance, target, DVec3::Y),
        projection: Projection {
            fov_y_degrees,
            near: distance * 1e-3,
            far: Far::Finite(distance + radius * 4.0),
            reverse_z: false,
        },
        radius: radius * 0.15,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_builtin_names_the_choices() {
        let message = Scene::builtin("nope").unwrap_err().to_string();
        assert!(message.contains("courtyard"), "{message}");
    }

    #[test]
    fn framing_view_sees_the_bounding_box() {
        let (mesh, _) = builtin::builtin("boxes").unwrap();
        let view = framing_view(&mesh);
        view.camera.validate().unwrap();
        view.projection.validate().unwrap();
        let bounds = mesh.bounds().unwrap();
        let to_center = (bounds.center() - view.camera.eye).length();
        assert!(to_center > bounds.radius());
    }
}
