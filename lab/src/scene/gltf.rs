//! glTF 2.0 scenes (`.gltf` JSON or `.glb` binary) through the `gltf` crate.
//!
//! The crate parses and validates the JSON; vkao reads everything else itself: the file and
//! each external buffer as regular files only, within a size limit (as for OBJ, through
//! [`read_regular`]), `data:` URIs decoded here, and every accessor read with each offset and
//! length checked against its buffer, so that a malformed file is an error, never a panic
//! or a read out of bounds. Images are never opened: materials play no part in AO.
//!
//! External buffers stay inside the scene file's folder unless the caller allows more
//! ([`ExternalFiles`]): a URI is percent-decoded, joined to that folder and resolved with
//! every symlink followed, and the file read is the resolved one, so neither `../`
//! (`%2e%2e/` included) nor a symlink pointing out can make a scene read another file.
//!
//! What is read: every triangle, strip and fan primitive of every mesh that a node of the
//! default scene (else the first scene) reaches, positioned by the node transforms composed
//! down the hierarchy. Points and lines are left out, as OBJ loading leaves them out. Where a
//! node's transform mirrors (negative determinant) each triangle's order is reversed, as the
//! glTF specification asks, so that front faces stay front faces.

use std::path::{Path, PathBuf};

use glam::{DMat4, DVec3};

use super::{GeometryBudget, LoadOptions};
use crate::input::{io_error, read_regular};
use vkao::error::{Error, Result};
use vkao::headless::Mesh;
use vkao::view::{Camera, Far, Projection};

/// The most bytes vkao reads for one glTF scene (1 GiB): the file and all its buffers
/// together, each read into memory whole.
pub const MAX_GLTF_BYTES: u64 = 1 << 30;

/// The most elements vkao reads from one accessor (2^26, 64 Mi vertices or indices).
pub const MAX_ACCESSOR_ELEMENTS: usize = 1 << 26;

/// Which files a glTF scene's buffer URIs may name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ExternalFiles {
    /// Files inside the scene file's folder (or below it), symlinks resolved: the default.
    #[default]
    SceneFolder,
    /// Any file the user can read (`--scene-files-anywhere`), for scenes that share buffers
    /// across folders.
    Anywhere,
}

/// What loading costs at its peak, for the geometry budget, measured (peak resident memory
/// of `vkao render` less a built-in scene's, over sparse accessors of 4-12 M vertices):
/// 77 bytes a vertex for a triangle list, 80 for a strip, 59 for a list placed twice. Per
/// vertex (read in f32, the sparse base, placed in f64, appended, the f32 upload copy):
const VERTEX_BYTES: u64 = 64;

/// Per index read (u32, then a triangle's corner).
const INDEX_BYTES: u64 = 8;

/// Per triangle made (its three u32 corners, in the mesh and its upload copy).
const TRIANGLE_BYTES: u64 = 24;

/// A glTF file's geometry and, when it has one, the view of its first perspective camera.
#[derive(Debug, Clone)]
pub struct GltfScene {
    /// Every triangle of the scene, in world units.
    pub mesh: Mesh,
    /// The first perspective camera met walking the scene's nodes depth first.
    pub camera: Option<(Camera, Projection)>,
}

/// Loads a glTF 2.0 file and validates its mesh (see the module documentation), its
/// external buffers read and its geometry bounded as `options` say.
pub fn load_gltf(path: &Path, options: &LoadOptions) -> Result<GltfScene> {
    let load_error = |message: String| Error::SceneLoad {
        path: path.to_path_buf(),
        message,
    };
    let bytes = read_regular(path, MAX_GLTF_BYTES).map_err(|e| load_error(e.to_string()))?;
    // `scene.gltf` has the parent "", the working folder.
    let dir = match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    let folder = BufferFolder {
        dir,
        files: options.files,
    };
    let budget = MAX_GLTF_BYTES - bytes.len() as u64;
    let scene = parse_gltf(&bytes, folder, budget, &options.geometry).map_err(load_error)?;
    scene.mesh.validate(&path.display().to_string())?;
    Ok(scene)
}

/// Where external buffers are read from: the scene file's folder, and whether they must stay
/// in it.
#[derive(Debug, Clone, Copy)]
struct BufferFolder<'a> {
    dir: &'a Path,
    files: ExternalFiles,
}

impl BufferFolder<'_> {
    /// The file `relative` (a decoded URI path) names, resolved, the one to read; an error
    /// if it does not exist or the policy keeps it out.
    fn resolve(&self, relative: &str) -> std::result::Result<PathBuf, String> {
        let resolved = self
            .dir
            .join(relative)
            .canonicalize()
            .map_err(|e| io_error(e).to_string())?;
        if self.files == ExternalFiles::Anywhere {
            return Ok(resolved);
        }
        let folder = self
            .dir
            .canonicalize()
            .map_err(|e| format!("its folder cannot be resolved ({e})"))?;
        if resolved.starts_with(&folder) {
            Ok(resolved)
        } else {
            Err(format!(
                "it resolves to {}, outside the scene's folder {} (--scene-files-anywhere \
                 allows that)",
                resolved.display(),
                folder.display()
            ))
        }
    }
}

/// The scene of a glTF file's bytes, external buffers read from `folder` within `budget`
/// bytes in all and the geometry within `geometry` (the mesh is not yet validated).
fn parse_gltf(
    bytes: &[u8],
    folder: BufferFolder,
    budget: u64,
    geometry: &GeometryBudget,
) -> std::result::Result<GltfScene, String> {
    let gltf = gltf::Gltf::from_slice_without_validation(bytes).map_err(describe_gltf_error)?;
    // The crate's validation indexes the accessors by each POSITION attribute unchecked (a
    // panic on a bad index): that one reference is checked here first.
    let root = gltf.document.as_json();
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let position = gltf::json::validation::Checked::Valid(gltf::Semantic::Positions);
            if let Some(index) = primitive.attributes.get(&position) {
                if index.value() >= root.accessors.len() {
                    return Err(format!(
                        "invalid glTF: meshes[{m}].primitives[{p}].attributes[\"POSITION\"]: \
                         index out of bounds"
                    ));
                }
            }
        }
    }
    let gltf = gltf::Gltf {
        document: gltf::Document::from_json(gltf.document.into_json())
            .map_err(describe_gltf_error)?,
        blob: gltf.blob,
    };
    let buffers = load_buffers(&gltf, folder, budget)?;
    let scene = gltf
        .default_scene()
        .or_else(|| gltf.scenes().next())
        .ok_or("the file has no scene")?;
    check_geometry_bytes(scene.clone(), geometry)?;
    let mut walk = Walk {
        buffers: &buffers,
        mesh: Mesh::default(),
        camera: None,
        visited: vec![false; gltf.nodes().len()],
    };
    for node in scene.nodes() {
        walk.tree(node)?;
    }
    Ok(GltfScene {
        mesh: walk.mesh,
        camera: walk.camera,
    })
}

/// Refuses a scene whose geometry, every placement counted, would take more than `budget`
/// ([`VERTEX_BYTES`] a vertex, [`INDEX_BYTES`] an index, [`TRIANGLE_BYTES`] a triangle),
/// from the accessors' counts alone:
/// before anything is read. Cycles and second parents are left to the walk (a node is
/// counted once).
fn check_geometry_bytes(
    scene: gltf::Scene,
    budget: &GeometryBudget,
) -> std::result::Result<(), String> {
    let mut counted = std::collections::HashSet::new();
    let mut pending: Vec<gltf::Node> = scene.nodes().collect();
    let mut bytes: u64 = 0;
    while let Some(node) = pending.pop() {
        if !counted.insert(node.index()) {
            continue;
        }
        for primitive in node.mesh().iter().flat_map(|m| m.primitives()) {
            let vertices = primitive
                .get(&gltf::Semantic::Positions)
                .map_or(0, |a| a.count() as u64);
            let indices = primitive.indices().map_or(vertices, |a| a.count() as u64);
            let triangles = match primitive.mode() {
                gltf::mesh::Mode::TriangleStrip | gltf::mesh::Mode::TriangleFan => {
                    indices.saturating_sub(2)
                }
                _ => indices / 3,
            };
            bytes = bytes
                .saturating_add(vertices.saturating_mul(VERTEX_BYTES))
                .saturating_add(indices.saturating_mul(INDEX_BYTES))
                .saturating_add(triangles.saturating_mul(TRIANGLE_BYTES));
        }
        if bytes > budget.bytes {
            return Err(format!(
                "the scene's meshes, with every node that places them, would take more than \
                 {}",
                budget.describe()
            ));
        }
        pending.extend(node.children());
    }
    Ok(())
}

fn describe_gltf_error(error: gltf::Error) -> String {
    match error {
        gltf::Error::Validation(errors) => match errors.first() {
            Some((path, error)) => {
                format!("invalid glTF: {path}: {}", error.to_string().to_lowercase())
            }
            None => "invalid glTF".into(),
        },
        gltf::Error::Deserialize(e) => format!("not glTF JSON ({e})"),
        other => format!("not a glTF file ({other})"),
    }
}

/// Every buffer's bytes, in the document's order.
fn load_buffers(
    gltf: &gltf::Gltf,
    folder: BufferFolder,
    mut budget: u64,
) -> std::result::Result<Vec<Vec<u8>>, String> {
    let mut buffers = Vec::new();
    let mut blob_read = false;
    for buffer in gltf.buffers() {
        let index = buffer.index();
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => {
                let blob = gltf.blob.as_ref().ok_or(format!(
                    "buffer {index} refers to a GLB binary chunk the file lacks"
                ))?;
                // The file's size counted the chunk once; every further buffer naming it
                // is another copy, and counts.
                if std::mem::replace(&mut blob_read, true) {
                    budget = budget.checked_sub(blob.len() as u64).ok_or(format!(
                        "buffer {index}: the buffers that copy the GLB binary chunk exceed \
                         the {MAX_GLTF_BYTES} bytes vkao reads for a scene"
                    ))?;
                }
                blob.clone()
            }
            gltf::buffer::Source::Uri(uri) => {
                // Schemes are case-insensitive (RFC 3986).
                let data_uri = uri
                    .get(..5)
                    .is_some_and(|s| s.eq_ignore_ascii_case("data:"));
                if data_uri {
                    decode_data_uri(&uri[5..])
                        .ok_or(format!("buffer {index}: malformed base64 data URI"))?
                } else {
                    let relative = relative_path(uri).map_err(|why| {
                        format!(
                            "buffer {index}: `{}` is not a relative file path{why}",
                            shown(uri)
                        )
                    })?;
                    let error = |e: String| format!("buffer {index} (`{}`): {e}", shown(&relative));
                    let file = folder.resolve(&relative).map_err(error)?;
                    let data = read_regular(&file, budget).map_err(|e| error(e.to_string()))?;
                    budget -= data.len() as u64;
                    data
                }
            }
        };
        if data.len() < buffer.length() {
            return Err(format!(
                "buffer {index} has {} bytes but its byteLength is {}",
                data.len(),
                buffer.length()
            ));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// `uri` as an error line shows it: control characters escaped, at most 100 characters.
fn shown(uri: &str) -> String {
    let escaped: String = uri.escape_debug().collect();
    match escaped.char_indices().nth(100) {
        Some((end, _)) => format!("{}...", &escaped[..end]),
        None => escaped,
    }
}

/// A buffer URI as a path relative to the glTF file, percent-decoded; refused, with the
/// reason that finishes "is not a relative file path", for anything with a scheme
/// (`http:`, `file:`) or an absolute path, before or after decoding (`%2F`), and for a
/// path that is not UTF-8, holds a NUL or has a broken `%` escape.
fn relative_path(uri: &str) -> std::result::Result<String, &'static str> {
    let scheme = uri
        .split_once(':')
        .is_some_and(|(s, _)| !s.is_empty() && !s.contains('/'));
    if scheme {
        return Err(" (it has a scheme)");
    }
    if uri.starts_with('/') || uri.is_empty() {
        return Err("");
    }
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    let bad_escape = " (a % not followed by two hex digits)";
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes.get(i + 1..i + 3).ok_or(bad_escape)?;
            let hex = std::str::from_utf8(hex).map_err(|_| bad_escape)?;
            out.push(u8::from_str_radix(hex, 16).map_err(|_| bad_escape)?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    let decoded =
        String::from_utf8(out).map_err(|_| " (it decodes to bytes that are not UTF-8)")?;
    if decoded.starts_with('/') || Path::new(&decoded).is_absolute() {
        return Err(" (it decodes to an absolute path)");
    }
    if decoded.contains('\0') {
        return Err(" (it decodes to a NUL)");
    }
    Ok(decoded)
}

/// The bytes of a `data:` URI after `data:`: a media type, `;base64,` and base64 text.
fn decode_data_uri(data: &str) -> Option<Vec<u8>> {
    let (header, text) = data.split_once(',')?;
    if !header.ends_with(";base64") {
        return None;
    }
    let mut out = Vec::with_capacity(text.len() / 4 * 3);
    let (mut acc, mut bits) = (0u32, 0u32);
    let text = text.trim_end_matches('=');
    for c in text.bytes() {
        let value = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            _ => return None,
        };
        acc = (acc << 6) | u32::from(value);
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}

struct Walk<'b> {
    buffers: &'b [Vec<u8>],
    mesh: Mesh,
    camera: Option<(Camera, Projection)>,
    /// Nodes already met: a node reached twice (a cycle, or two parents) is an error.
    visited: Vec<bool>,
}

impl Walk<'_> {
    /// Walks `root` and everything below it depth first, parents before children, with a
    /// stack of its own: a file's nesting never deepens the call stack.
    fn tree(&mut self, root: gltf::Node) -> std::result::Result<(), String> {
        let mut pending = vec![(root, DMat4::IDENTITY)];
        while let Some((node, parent)) = pending.pop() {
            let world = self.node(&node, parent)?;
            let children: Vec<gltf::Node> = node.children().collect();
            pending.extend(children.into_iter().rev().map(|child| (child, world)));
        }
        Ok(())
    }

    /// Reads one node's meshes and camera under `parent`; returns its world transform.
    fn node(&mut self, node: &gltf::Node, parent: DMat4) -> std::result::Result<DMat4, String> {
        let index = node.index();
        if std::mem::replace(&mut self.visited[index], true) {
            return Err(format!(
                "node {index} is reached twice in the scene (a cycle or a second parent)"
            ));
        }
        let local = node.transform().matrix().map(|c| c.map(f64::from));
        let world = parent * DMat4::from_cols_array_2d(&local);
        if !world.is_finite() {
            return Err(format!("node {index} has a non-finite transform"));
        }
        if let Some(mesh) = node.mesh() {
            for primitive in mesh.primitives() {
                let name = format!("mesh {} primitive {}", mesh.index(), primitive.index());
                self.primitive(&primitive, world)
                    .map_err(|e| format!("{name}: {e}"))?;
            }
        }
        if let (None, Some(camera)) = (self.camera, node.camera()) {
            if let gltf::camera::Projection::Perspective(p) = camera.projection() {
                self.camera = Some(camera_view(world, &p)?);
            }
        }
        Ok(world)
    }

    fn primitive(
        &mut self,
        primitive: &gltf::Primitive,
        world: DMat4,
    ) -> std::result::Result<(), String> {
        use gltf::accessor::{DataType, Dimensions};
        use gltf::mesh::Mode;
        let mode = primitive.mode();
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            return Ok(());
        }
        let positions = primitive
            .get(&gltf::Semantic::Positions)
            .ok_or("no POSITION attribute")?;
        if positions.data_type() != DataType::F32 || positions.dimensions() != Dimensions::Vec3 {
            return Err("POSITION is not a VEC3 of floats".into());
        }
        let positions: Vec<DVec3> = read_accessor(&positions, self.buffers, 12, |b| {
            let f = |i: usize| f64::from(f32::from_bits(le_u32(&b[i..])));
            DVec3::new(f(0), f(4), f(8))
        })?;
        let indices: Vec<u32> = match primitive.indices() {
            None => (0..positions.len() as u32).collect(),
            Some(accessor) => {
                if accessor.dimensions() != Dimensions::Scalar {
                    return Err("the indices are not scalars".into());
                }
                match accessor.data_type() {
                    DataType::U8 => read_accessor(&accessor, self.buffers, 1, |b| b[0].into())?,
                    DataType::U16 => read_accessor(&accessor, self.buffers, 2, |b| {
                        u16::from_le_bytes([b[0], b[1]]).into()
                    })?,
                    DataType::U32 => read_accessor(&accessor, self.buffers, 4, le_u32)?,
                    _ => return Err("the indices are not unsigned integers".into()),
                }
            }
        };
        if let Some((i, &v)) = indices
            .iter()
            .enumerate()
            .find(|(_, &v)| v as usize >= positions.len())
        {
            return Err(format!(
                "index {i} refers to vertex {v} but there are only {} vertices",
                positions.len()
            ));
        }
        let mut triangles = triangles(mode, &indices)?;
        if world.determinant() < 0.0 {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        let positions = positions
            .iter()
            .map(|&p| world.transform_point3(p))
            .collect();
        self.mesh.append(&Mesh {
            positions,
            triangles,
        });
        Ok(())
    }
}

/// The triangles of a triangle list, strip or fan of `indices`, each in the primitive's
/// front-face order.
fn triangles(
    mode: gltf::mesh::Mode,
    indices: &[u32],
) -> std::result::Result<Vec<[u32; 3]>, String> {
    use gltf::mesh::Mode;
    let n = indices.len();
    Ok(match mode {
        Mode::Triangles => {
            if n % 3 != 0 {
                return Err(format!(
                    "{n} indices for a triangle list, not a multiple of 3"
                ));
            }
            indices
                .chunks_exact(3)
                .map(|t| [t[0], t[1], t[2]])
                .collect()
        }
        // Every other triangle of a strip is reversed so that all keep one winding.
        Mode::TriangleStrip => (0..n.saturating_sub(2))
            .map(|i| match i % 2 {
                0 => [indices[i], indices[i + 1], indices[i + 2]],
                _ => [indices[i + 1], indices[i], indices[i + 2]],
            })
            .collect(),
        Mode::TriangleFan => (1..n.saturating_sub(1))
            .map(|i| [indices[0], indices[i], indices[i + 1]])
            .collect(),
        _ => Vec::new(),
    })
}

/// The elements of an accessor (`size` bytes each, decoded by `decode`), sparse
/// substitutions applied, every range checked against its buffer.
fn read_accessor<T: Clone>(
    accessor: &gltf::Accessor,
    buffers: &[Vec<u8>],
    size: usize,
    decode: impl Fn(&[u8]) -> T,
) -> std::result::Result<Vec<T>, String> {
    let count = accessor.count();
    let name = format!("accessor {}", accessor.index());
    // An accessor without a buffer view costs no bytes of the file: its count is capped
    // too, so that no file asks for more memory than its size warrants.
    if count > MAX_ACCESSOR_ELEMENTS || count.saturating_mul(size) as u64 > MAX_GLTF_BYTES {
        return Err(format!(
            "{name} has {count} elements, more than vkao reads ({MAX_ACCESSOR_ELEMENTS})"
        ));
    }
    let mut values = match accessor.view() {
        Some(view) => {
            let stride = view.stride().unwrap_or(size);
            if stride < size {
                return Err(format!(
                    "{name}: byteStride {stride} is below the element size {size}"
                ));
            }
            let bytes = view_elements(&view, buffers, accessor.offset(), stride, size, count)
                .ok_or(format!(
                    "{name} reaches past the end of its buffer view or buffer"
                ))?;
            (0..count)
                .map(|i| decode(&bytes[i * stride..i * stride + size]))
                .collect()
        }
        // No buffer view: zeros, which only a sparse accessor changes.
        None => vec![decode(&vec![0u8; size]); count],
    };
    if let Some(sparse) = accessor.sparse() {
        let n = sparse.count();
        let indices = sparse.indices();
        let index_size = indices.index_type().size();
        let index_bytes = view_elements(
            &indices.view(),
            buffers,
            indices.offset(),
            index_size,
            index_size,
            n,
        )
        .ok_or(format!(
            "{name}: its sparse indices reach past their buffer"
        ))?;
        let value_bytes = view_elements(
            &sparse.values().view(),
            buffers,
            sparse.values().offset(),
            size,
            size,
            n,
        )
        .ok_or(format!("{name}: its sparse values reach past their buffer"))?;
        for k in 0..n {
            let b = &index_bytes[k * index_size..(k + 1) * index_size];
            let target = match index_size {
                1 => usize::from(b[0]),
                2 => usize::from(u16::from_le_bytes([b[0], b[1]])),
                _ => le_u32(b) as usize,
            };
            let slot = values.get_mut(target).ok_or(format!(
                "{name}: sparse index {target} is not below its count {count}"
            ))?;
            *slot = decode(&value_bytes[k * size..(k + 1) * size]);
        }
    }
    Ok(values)
}

/// The bytes of `count` elements of `size` bytes, `stride` apart, from `offset` in a buffer
/// view; `None` where they do not fit in the view or the view in its buffer.
fn view_elements<'b>(
    view: &gltf::buffer::View,
    buffers: &'b [Vec<u8>],
    offset: usize,
    stride: usize,
    size: usize,
    count: usize,
) -> Option<&'b [u8]> {
    let buffer = buffers.get(view.buffer().index())?;
    let view_end = view.offset().checked_add(view.length())?;
    let view_bytes = buffer.get(view.offset()..view_end)?;
    if count == 0 {
        return Some(&[]);
    }
    let end = stride
        .checked_mul(count - 1)?
        .checked_add(size)?
        .checked_add(offset)?;
    view_bytes.get(offset..end)
}

/// The camera and projection of a perspective glTF camera at a node's world transform: it
/// looks down the node's -Z with +Y up; no far plane means an infinite one. Its values are
/// checked in the file's own terms first (yfov in radians, znear, zfar), so that an error
/// names what the file says.
fn camera_view(
    world: DMat4,
    p: &gltf::camera::Perspective,
) -> std::result::Result<(Camera, Projection), String> {
    let (yfov, znear) = (f64::from(p.yfov()), f64::from(p.znear()));
    let cannot = |why: String| format!("its first perspective camera cannot be used: {why}");
    if !(yfov.is_finite() && yfov > 0.0 && yfov < std::f64::consts::PI) {
        return Err(cannot(format!(
            "yfov must be between 0 and pi radians, got {yfov}"
        )));
    }
    if !(znear.is_finite() && znear > 0.0) {
        return Err(cannot(format!(
            "znear must be positive and finite, got {znear}"
        )));
    }
    if let Some(zfar) = p.zfar().map(f64::from) {
        if !(zfar.is_finite() && zfar > znear) {
            return Err(cannot(format!(
                "zfar must be finite and greater than znear ({znear}), got {zfar}"
            )));
        }
    }
    let eye = world.transform_point3(DVec3::ZERO);
    let forward = world.transform_vector3(DVec3::NEG_Z);
    let up = world.transform_vector3(DVec3::Y);
    let camera = Camera::new(eye, eye + forward.normalize_or_zero(), up);
    let projection = Projection {
        fov_y_degrees: decimal(p.yfov()).to_degrees(),
        near: decimal(p.znear()),
        far: p.zfar().map_or(Far::Infinite, |f| Far::Finite(decimal(f))),
        reverse_z: false,
    };
    Ok((camera, projection))
}

/// The little-endian u32 of the first four bytes of `b` (which has them).
fn le_u32(b: &[u8]) -> u32 {
    u32::from_le_bytes([b[0], b[1], b[2], b[3]])
}

/// The f64 of the shortest decimal that reads back as `x`: a file's `0.05` stays 0.05, not
/// the f32's 0.0500000007.
fn decimal(x: f32) -> f64 {
    x.to_string().parse().unwrap_or(f64::from(x))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn data_uris_decode_and_paths_stay_relative() {
        assert_eq!(
            decode_data_uri("application/octet-stream;base64,AAECAw==").unwrap(),
            [0, 1, 2, 3]
        );
        assert_eq!(decode_data_uri("text/plain,abc"), None);
        assert_eq!(decode_data_uri(";base64,A*"), None);
        assert_eq!(relative_path("a%20b.bin").as_deref(), Ok("a b.bin"));
        assert_eq!(relative_path("sub/x.bin").as_deref(), Ok("sub/x.bin"));
        assert!(relative_path("/etc/passwd").is_err());
        assert_eq!(relative_path("file:///x.bin"), Err(" (it has a scheme)"));
        assert!(relative_path("http://h/x.bin").is_err());
        // Absolute once decoded, a NUL, bytes that are not UTF-8: no relative file path.
        for hostile in [
            "%2Ftmp%2Fx.bin",
            "%2fetc%2fpasswd",
            "in%00.bin",
            "%ff.bin",
            "%zz.bin",
        ] {
            assert!(relative_path(hostile).is_err(), "{hostile}");
        }
        for (hostile, why) in [
            ("%2Ftmp%2Fx.bin", " (it decodes to an absolute path)"),
            ("%ff.bin", " (it decodes to bytes that are not UTF-8)"),
            ("%zz.bin", " (a % not followed by two hex digits)"),
            ("in%00.bin", " (it decodes to a NUL)"),
        ] {
            assert_eq!(relative_path(hostile), Err(why), "{hostile}");
        }
        assert_eq!(shown("a\nb"), "a\\nb");
        let long = "x".repeat(500);
        assert_eq!(shown(&long), format!("{}...", "x".repeat(100)));
    }

    #[test]
    fn strips_and_fans_keep_one_winding() {
        use gltf::mesh::Mode;
        assert_eq!(
            triangles(Mode::TriangleStrip, &[0, 1, 2, 3, 4]).unwrap(),
            [[0, 1, 2], [2, 1, 3], [2, 3, 4]]
        );
        assert_eq!(
            triangles(Mode::TriangleFan, &[0, 1, 2, 3]).unwrap(),
            [[0, 1, 2], [0, 2, 3]]
        );
        assert!(triangles(Mode::Triangles, &[0, 1]).is_err());
        assert!(triangles(Mode::TriangleStrip, &[0, 1]).unwrap().is_empty());
    }
}
