//! Scenes: meshes from OBJ or glTF files or built-in generators, their default views, the camera and
//! the projection.

mod builtin;
mod camera;
#[cfg(feature = "lab")]
mod gltf_scene;
mod mesh;
#[cfg(feature = "lab")]
mod obj;
mod projection;
mod shapes;

use std::path::Path;

use glam::DVec3;

pub use builtin::{BUILTIN_SCENES, DEFAULT_SCENE};
pub use camera::Camera;
#[cfg(feature = "lab")]
pub use gltf_scene::{load_gltf, GltfScene, MAX_GLTF_BYTES};
pub use mesh::{Bounds, Mesh};
#[cfg(feature = "lab")]
pub use obj::load_obj;
pub use projection::{DepthMapping, Far, Projection};
pub use shapes::square;

use crate::error::{Error, Result};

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
    /// What `--scene` said (`builtin:NAME` or the path).
    pub name: String,
    /// The scene's geometry.
    pub mesh: Mesh,
    /// How to look at it when the caller does not say.
    pub default_view: SceneView,
}

impl Scene {
    /// Loads `builtin:NAME`, a glTF file (`.gltf`, `.glb`) or an OBJ file (any other path).
    /// A glTF file's first perspective camera, when it has one, is its default view.
    pub fn load(spec: &str) -> Result<Scene> {
        let (mesh, default_view) = match spec.strip_prefix("builtin:") {
            Some(name) => builtin::builtin(name).ok_or_else(|| {
                Error::invalid(
                    "scene",
                    format!(
                        "unknown built-in scene `{name}` (choose from {})",
                        BUILTIN_SCENES.join(", ")
                    ),
                )
            })?,
            None => load_scene_file(Path::new(spec))?,
        };
        Ok(Scene {
            name: spec.to_string(),
            mesh,
            default_view,
        })
    }
}

/// Whether a path names a glTF file: its extension is `gltf` or `glb`, in any case.
pub fn is_gltf_path(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

#[cfg(feature = "lab")]
fn load_scene_file(path: &Path) -> Result<(Mesh, SceneView)> {
    if !is_gltf_path(path) {
        let mesh = load_obj(path)?;
        let view = framing_view(&mesh);
        return Ok((mesh, view));
    }
    let scene = load_gltf(path)?;
    let mut view = framing_view(&scene.mesh);
    if let Some((camera, projection)) = scene.camera {
        camera
            .validate()
            .and_then(|()| projection.validate())
            .map_err(|e| Error::SceneLoad {
                path: path.to_path_buf(),
                message: format!("its first perspective camera cannot be used: {e}"),
            })?;
        view.camera = camera;
        view.projection = projection;
    }
    Ok((scene.mesh, view))
}

#[cfg(not(feature = "lab"))]
fn load_scene_file(path: &Path) -> Result<(Mesh, SceneView)> {
    Err(Error::SceneLoad {
        path: path.to_path_buf(),
        message: "scene files are read by the `lab` feature of vkao, which this build leaves out"
            .into(),
    })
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
        let message = Scene::load("builtin:nope").unwrap_err().to_string();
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
