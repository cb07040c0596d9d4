//! Wavefront OBJ scenes through tobj: triangulated, one index per vertex, every model merged.

use std::path::Path;

use glam::DVec3;

use super::mesh::Mesh;
use crate::error::{Error, Result};

/// Loads every model of an OBJ file into one mesh and validates it. Materials are not loaded.
pub fn load_obj(path: &Path) -> Result<Mesh> {
    let load_error = |message: String| Error::SceneLoad {
        path: path.to_path_buf(),
        message,
    };
    if !path.is_file() {
        return Err(load_error("no such file".into()));
    }
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    // Materials are irrelevant to AO: a missing or broken .mtl is ignored.
    let (models, _materials) =
        tobj::load_obj(path, &options).map_err(|e| load_error(describe_tobj_error(&e)))?;
    let mut mesh = Mesh::default();
    for model in &models {
        let part = &model.mesh;
        if part.positions.len() % 3 != 0 || part.indices.len() % 3 != 0 {
            return Err(load_error(format!(
                "model `{}` has incomplete positions or faces",
                model.name
            )));
        }
        let positions = part
            .positions
            .chunks_exact(3)
            .map(|p| DVec3::new(p[0].into(), p[1].into(), p[2].into()))
            .collect();
        let triangles = part
            .indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        mesh.append(&Mesh {
            positions,
            triangles,
        });
    }
    mesh.validate(&path.display().to_string())?;
    Ok(mesh)
}

fn describe_tobj_error(error: &tobj::LoadError) -> String {
    use tobj::LoadError as E;
    let text = match error {
        E::OpenFileFailed => "cannot open the file",
        E::ReadError => "cannot read the file",
        E::UnrecognizedCharacter => "unrecognised character (not an OBJ file?)",
        E::PositionParseError => "malformed vertex position",
        E::NormalParseError => "malformed vertex normal",
        E::TexcoordParseError => "malformed texture coordinate",
        E::FaceParseError => "malformed face",
        E::FaceVertexOutOfBounds => "a face refers to a vertex that does not exist",
        E::FaceTexCoordOutOfBounds => "a face refers to a texture coordinate that does not exist",
        E::FaceNormalOutOfBounds => "a face refers to a normal that does not exist",
        E::FaceColorOutOfBounds => "a face refers to a vertex colour that does not exist",
        other => return format!("malformed OBJ file ({other})"),
    };
    text.to_string()
}
