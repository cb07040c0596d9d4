//! Scene files: OBJ (through tobj) and glTF 2.0 (through gltf), read into the headless
//! renderer's [`Scene`] with their default view, beside the built-in scenes.

mod budget;
mod gltf;
mod obj;

use std::path::Path;

use vkao::error::{Error, Result};
use vkao::headless::{framing_view, Mesh, Scene, SceneView};

pub use budget::{host_available_bytes, GeometryBudget};
pub use gltf::{load_gltf, ExternalFiles, GltfScene, MAX_GLTF_BYTES};
pub use obj::load_obj;

/// How a scene file is read: which files a glTF scene's buffers may name, and how much
/// memory its geometry may take.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadOptions {
    /// Where external buffers may be.
    pub files: ExternalFiles,
    /// The most the geometry may take once read and placed, checked before it is read.
    pub geometry: GeometryBudget,
}

impl Default for LoadOptions {
    /// Buffers in the scene's folder, the geometry within this host's default budget.
    fn default() -> LoadOptions {
        LoadOptions {
            files: ExternalFiles::SceneFolder,
            geometry: GeometryBudget::for_this_host(),
        }
    }
}

/// Loads `builtin:NAME`, a glTF file (`.gltf`, `.glb`) or an OBJ file (any other path).
/// A glTF file's first perspective camera, when it has one, is its default view; it is read
/// with the [default options](LoadOptions::default).
pub fn load(spec: &str) -> Result<Scene> {
    load_with(spec, &LoadOptions::default())
}

/// [`load`], a scene file read as `options` say.
pub fn load_with(spec: &str, options: &LoadOptions) -> Result<Scene> {
    if let Some(name) = spec.strip_prefix("builtin:") {
        return Scene::builtin(name);
    }
    let (mesh, default_view) = load_file(Path::new(spec), options)?;
    Ok(Scene {
        name: spec.to_string(),
        mesh,
        default_view,
    })
}

/// Whether a path names a glTF file: its extension is `gltf` or `glb`, in any case.
pub fn is_gltf_path(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

fn load_file(path: &Path, options: &LoadOptions) -> Result<(Mesh, SceneView)> {
    if !is_gltf_path(path) {
        let mesh = load_obj(path, &options.geometry)?;
        let view = framing_view(&mesh);
        return Ok((mesh, view));
    }
    let scene = load_gltf(path, options)?;
    let mut view = framing_view(&scene.mesh);
    if let Some((camera, projection)) = scene.camera {
        camera
            .validate()
            .and_then(|()| projection.validate())
            .map_err(|e| Error::SceneLoad {
                path: path.to_path_buf(),
                // The camera's values are the file's, not flags: its setting names stay
                // plain words (the command line writes names in backticks as flags).
                message: format!(
                    "its first perspective camera cannot be used: {}",
                    e.to_string().replace('`', "")
                ),
            })?;
        view.camera = camera;
        view.projection = projection;
    }
    Ok((scene.mesh, view))
}
