//! Wavefront OBJ scenes through tobj: triangulated, one index per vertex, every model merged.

use std::io::Cursor;
use std::path::Path;

use glam::DVec3;

use crate::input::read_regular;
use vkao::error::{Error, Result};
use vkao::headless::Mesh;

/// The largest OBJ file vkao reads, in bytes (1 GiB): the file is read into memory whole.
pub const MAX_OBJ_BYTES: u64 = 1 << 30;

/// Loads every model of an OBJ file into one mesh and validates it. Only a regular file of at
/// most `MAX_OBJ_BYTES` (1 GiB) is read, and nothing else: `mtllib` lines are ignored (no material
/// file is ever opened), since materials play no part in AO.
pub fn load_obj(path: &Path) -> Result<Mesh> {
    let load_error = |message: String| Error::SceneLoad {
        path: path.to_path_buf(),
        message,
    };
    let bytes = read_regular(path, MAX_OBJ_BYTES).map_err(|e| load_error(e.to_string()))?;
    let mesh = parse_obj(&bytes).map_err(load_error)?;
    mesh.validate(&path.display().to_string())?;
    Ok(mesh)
}

/// The mesh of an OBJ file's bytes (not yet validated), or why it is not an OBJ file.
fn parse_obj(bytes: &[u8]) -> std::result::Result<Mesh, String> {
    // A UTF-8 byte order mark is not part of the first line (tobj would read `\u{feff}v` as
    // an unknown keyword and drop the first vertex).
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let models = load_models(bytes).map_err(|e| {
        format!(
            "line {}: {}",
            first_failing_line(bytes),
            describe_tobj_error(&e)
        )
    })?;
    let mut mesh = Mesh::default();
    for model in &models {
        let part = &model.mesh;
        if part.positions.len() % 3 != 0 || part.indices.len() % 3 != 0 {
            return Err(format!(
                "model `{}` has incomplete positions or faces",
                model.name
            ));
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
    Ok(mesh)
}

/// tobj's models of an OBJ file's bytes.
fn load_models(bytes: &[u8]) -> std::result::Result<Vec<tobj::Model>, tobj::LoadError> {
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    // The material loader opens nothing: an `mtllib` line may name any path (a device, a
    // FIFO), and materials are irrelevant to AO.
    let (models, _materials) = tobj::load_obj_buf(&mut Cursor::new(bytes), &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })?;
    Ok(models)
}

/// The 1-based number of the line at which tobj fails on `bytes` (which it does): the
/// fewest lines whose prefix of the file it refuses, by bisection (tobj reports no line).
fn first_failing_line(bytes: &[u8]) -> usize {
    let ends: Vec<usize> = bytes
        .iter()
        .enumerate()
        .filter(|(_, &b)| b == b'\n')
        .map(|(i, _)| i + 1)
        .chain((bytes.last() != Some(&b'\n')).then_some(bytes.len()))
        .collect();
    if ends.is_empty() {
        return 1;
    }
    let fails = |lines: usize| load_models(&bytes[..ends[lines - 1]]).is_err();
    let (mut good, mut bad) = (0, ends.len());
    while bad - good > 1 {
        let middle = good + (bad - good) / 2;
        if fails(middle) {
            bad = middle;
        } else {
            good = middle;
        }
    }
    bad.max(1)
}

fn describe_tobj_error(error: &tobj::LoadError) -> String {
    use tobj::LoadError as E;
    let text = match error {
        E::OpenFileFailed => "cannot open the file",
        E::ReadError => "not UTF-8 text (not an OBJ file?)",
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_their_line() {
        let text = b"# a triangle\nv 0 0 0\nv 1 0 0\r\nv 0 1 oops\nf 1 2 3\n";
        assert_eq!(
            parse_obj(text).unwrap_err(),
            "line 4: malformed vertex position"
        );
        let face = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n# end\n";
        assert_eq!(
            parse_obj(face).unwrap_err(),
            "line 5: a face refers to a vertex that does not exist"
        );
        assert_eq!(
            parse_obj(b"v 0 0 x").unwrap_err(),
            "line 1: malformed vertex position"
        );
    }

    #[test]
    fn a_byte_order_mark_keeps_the_first_vertex() {
        let text = b"\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        let mesh = parse_obj(text).unwrap();
        assert_eq!(mesh.positions.len(), 3);
        assert_eq!(mesh.triangles, [[0, 1, 2]]);
    }
}
