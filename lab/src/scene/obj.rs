//! Wavefront OBJ scenes through tobj: triangulated, one index per vertex, every model merged.

use std::io::Cursor;
use std::path::Path;

use glam::DVec3;

use super::GeometryBudget;
use crate::input::read_regular;
use vkao::error::{Error, Result};
use vkao::headless::Mesh;

/// The largest OBJ file vkao reads, in bytes (1 GiB): the file is read into memory whole.
pub const MAX_OBJ_BYTES: u64 = 1 << 30;

/// What reading an OBJ costs at its peak, for the geometry budget, measured (peak resident
/// memory less a built-in scene's, a 63 MB grid of 1 M vertices and 2 M triangles: 323 MB):
/// the file itself, and per vertex line tobj's f32 copy, its one-index map entry and the
/// mesh's f64 vertex and f32 upload copy.
const VERTEX_BYTES: u64 = 160;

/// Per `vt` or `vn` line (tobj's f32 copy of it).
const ATTRIBUTE_BYTES: u64 = 12;

/// Per face corner read (its index, then a triangle's corner).
const CORNER_BYTES: u64 = 8;

/// Per triangle made (its three u32 corners, in the mesh and its upload copy).
const TRIANGLE_BYTES: u64 = 24;

/// Loads every model of an OBJ file into one mesh and validates it. Only a regular file of at
/// most `MAX_OBJ_BYTES` (1 GiB) is read, and nothing else: `mtllib` lines are ignored (no material
/// file is ever opened), since materials play no part in AO. Before anything is parsed, the
/// memory the file's vertices and faces will take is counted from its lines and held to
/// `budget`.
pub fn load_obj(path: &Path, budget: &GeometryBudget) -> Result<Mesh> {
    let load_error = |message: String| Error::SceneLoad {
        path: path.to_path_buf(),
        message,
    };
    let over_budget = || {
        load_error(format!(
            "its vertices and faces would take more than {}",
            budget.describe()
        ))
    };
    // The file alone already counts: refused before it is read.
    if std::fs::metadata(path).is_ok_and(|m| m.len() > budget.bytes) {
        return Err(over_budget());
    }
    let bytes = read_regular(path, MAX_OBJ_BYTES.min(budget.bytes))
        .map_err(|e| load_error(e.to_string()))?;
    if geometry_bytes(&bytes) > budget.bytes {
        return Err(over_budget());
    }
    let mesh = parse_obj(&bytes).map_err(load_error)?;
    mesh.validate(&path.display().to_string())?;
    Ok(mesh)
}

/// What parsing `bytes` will take at its peak ([`VERTEX_BYTES`] a `v` line and a face
/// corner with a `/`, [`ATTRIBUTE_BYTES`] a `vt` or `vn` line, [`CORNER_BYTES`] a face
/// corner, [`TRIANGLE_BYTES`] a triangle of a face fanned out), the file's own bytes
/// included, from one pass over its lines.
fn geometry_bytes(bytes: &[u8]) -> u64 {
    let (mut vertices, mut corners, mut triangles) = (0u64, 0u64, 0u64);
    let mut attributes = 0u64;
    for line in bytes.split(|&b| b == b'\n') {
        let mut words = line
            .split(|b| b.is_ascii_whitespace())
            .filter(|w| !w.is_empty());
        match words.next() {
            Some(b"v") => vertices += 1,
            Some(b"vt") | Some(b"vn") => attributes += 1,
            Some(b"f") => {
                // With texture coordinates or normals a corner may be a vertex of its own
                // (tobj makes one per distinct v/vt/vn): counted as one, an upper bound.
                let (mut n, mut own) = (0u64, 0u64);
                for corner in words {
                    n += 1;
                    own += u64::from(corner.contains(&b'/'));
                }
                corners += n;
                vertices += own;
                triangles += n.saturating_sub(2);
            }
            _ => {}
        }
    }
    (bytes.len() as u64)
        .saturating_add(vertices.saturating_mul(VERTEX_BYTES))
        .saturating_add(attributes.saturating_mul(ATTRIBUTE_BYTES))
        .saturating_add(corners.saturating_mul(CORNER_BYTES))
        .saturating_add(triangles.saturating_mul(TRIANGLE_BYTES))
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

/// The 1-based number of the line at which tobj fails on `bytes` (which it does). tobj
/// reports no line, so it is found by parsing prefixes: first the line a quick scan takes
/// for the culprit ([`suspect_line`]), confirmed with two parses; otherwise by bisection
/// over byte offsets, about log2 of the file's size parses and no memory per line.
fn first_failing_line(bytes: &[u8]) -> usize {
    let fails = |end: usize| load_models(&bytes[..end]).is_err();
    let start = match suspect_line(bytes) {
        Some((start, end)) if fails(end) && !fails(start) => start,
        _ => bisect_failing_line(bytes, fails),
    };
    1 + bytes[..start].iter().filter(|&&b| b == b'\n').count()
}

/// The start of the first line whose prefix of `bytes` `fails`, by bisection over the line
/// boundaries between a prefix that parses (none, at first) and one that fails (the file).
fn bisect_failing_line(bytes: &[u8], fails: impl Fn(usize) -> bool) -> usize {
    let (mut good, mut bad) = (0, bytes.len());
    loop {
        // A line boundary strictly between good and bad, near their middle.
        let middle = good + (bad - good) / 2;
        let after = bytes[middle..bad.saturating_sub(1).max(middle)]
            .iter()
            .position(|&b| b == b'\n')
            .map(|i| middle + i + 1);
        let before = || {
            bytes[good..middle]
                .iter()
                .rposition(|&b| b == b'\n')
                .map(|i| good + i + 1)
                .filter(|&b| b > good)
        };
        let Some(boundary) = after.filter(|&b| b < bad).or_else(before) else {
            return good;
        };
        if fails(boundary) {
            bad = boundary;
        } else {
            good = boundary;
        }
    }
}

/// The first line (its start and end offsets, the end past its newline) that tobj refuses
/// for a reason a line shows by itself: a `v`, `vn` or `vt` line whose numbers do not
/// parse, or an `f` line whose indices do not parse or point past the vertices so far.
fn suspect_line(bytes: &[u8]) -> Option<(usize, usize)> {
    let (mut vertices, mut texcoords, mut normals) = (0i64, 0i64, 0i64);
    let mut start = 0;
    for line in bytes.split_inclusive(|&b| b == b'\n') {
        let end = start + line.len();
        let text = String::from_utf8_lossy(line);
        let mut words = text.split_whitespace();
        let numbers = |words: std::str::SplitWhitespace, least: usize| {
            let values: Vec<Option<f32>> = words.map(|w| w.parse().ok()).collect();
            values.len() >= least && values.iter().all(Option::is_some)
        };
        let in_range = |index: &str, count: i64| {
            index.parse::<i64>().is_ok_and(|i| {
                (i > 0 && i <= count) || (i < 0 && i.unsigned_abs() <= count.unsigned_abs())
            })
        };
        let bad = match words.next() {
            Some("v") => {
                vertices += 1;
                !numbers(words, 3)
            }
            Some("vt") => {
                texcoords += 1;
                !numbers(words, 1)
            }
            Some("vn") => {
                normals += 1;
                !numbers(words, 3)
            }
            Some("f") => !words.all(|corner| {
                let mut parts = corner.split('/');
                let position = parts.next().is_some_and(|p| in_range(p, vertices));
                let texcoord = parts
                    .next()
                    .is_none_or(|t| t.is_empty() || in_range(t, texcoords));
                let normal = parts
                    .next()
                    .is_none_or(|n| n.is_empty() || in_range(n, normals));
                position && texcoord && normal
            }),
            _ => false,
        };
        if bad {
            return Some((start, end));
        }
        start = end;
    }
    None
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
    fn bisection_finds_the_first_failing_line_in_log_parses() {
        let text: String = (0..1000).map(|i| format!("line {i}\n")).collect();
        let bytes = text.as_bytes();
        let starts: Vec<usize> = std::iter::once(0)
            .chain(
                bytes
                    .iter()
                    .enumerate()
                    .filter(|(_, &b)| b == b'\n')
                    .map(|(i, _)| i + 1),
            )
            .take(1000)
            .collect();
        for bad_line in [0, 1, 499, 998, 999] {
            let calls = std::cell::Cell::new(0);
            let fails = |end: usize| {
                calls.set(calls.get() + 1);
                end > starts[bad_line]
            };
            assert_eq!(
                bisect_failing_line(bytes, fails),
                starts[bad_line],
                "{bad_line}"
            );
            assert!(calls.get() <= 14, "{bad_line}: {} parses", calls.get());
        }
        // The last line without its newline.
        let cut = &bytes[..bytes.len() - 1];
        assert_eq!(
            bisect_failing_line(cut, |end| end > starts[999]),
            starts[999]
        );
    }

    #[test]
    fn the_scan_suspects_lines_that_show_their_fault() {
        let text = b"v 0 0 0\nvt 0.5\nvn 0 0 1\nf 1/1/1 -1 1\nf 1 2 3\n";
        assert_eq!(suspect_line(text), Some((37, 45)));
        assert_eq!(suspect_line(b"v 0 0\n"), Some((0, 6)));
        assert_eq!(suspect_line(b"v 0 0 0\nf 1/2 1 1\n"), Some((8, 18)));
        assert_eq!(suspect_line(b"v 0 0 0\n# f 9 9 9\nf 1 1 1\n"), None);
        // A bad last line of a long file: found by the scan, named by its number.
        let mut long = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec();
        long.extend(std::iter::repeat_n(b'\n', 100_000));
        long.extend(b"v 0 0 x\n");
        assert_eq!(
            parse_obj(&long).unwrap_err(),
            "line 100005: malformed vertex position"
        );
    }

    #[test]
    fn the_geometry_is_counted_from_the_lines() {
        let text = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n# f 1 2 3\nf 1 2 4 3\nf\t1 2 3\n";
        let (vertices, corners, triangles) = (4, 7, 3);
        assert_eq!(
            geometry_bytes(text),
            text.len() as u64
                + vertices * VERTEX_BYTES
                + corners * CORNER_BYTES
                + triangles * TRIANGLE_BYTES
        );
        // Corners with texture coordinates may each be a vertex of their own.
        let textured = b"v 0 0 0\nvt 0 0\nvt 1 0\nvt 1 1\nf 1/1 1/2 1/3\n";
        assert_eq!(
            geometry_bytes(textured),
            textured.len() as u64
                + (1 + 3) * VERTEX_BYTES
                + 3 * ATTRIBUTE_BYTES
                + 3 * CORNER_BYTES
                + TRIANGLE_BYTES
        );
        // An index of i64::MIN is suspected, not a panic.
        assert!(suspect_line(b"v 0 0 0\nf -9223372036854775808 1 1\n").is_some());
    }

    #[test]
    fn a_byte_order_mark_keeps_the_first_vertex() {
        let text = b"\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        let mesh = parse_obj(text).unwrap();
        assert_eq!(mesh.positions.len(), 3);
        assert_eq!(mesh.triangles, [[0, 1, 2]]);
    }
}
