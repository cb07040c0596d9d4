//! glTF 2.0 scenes: files the test writes (each index type and primitive mode, a node
//! hierarchy with a mirroring scale, sparse accessors, data URIs, external buffers, GLB, a
//! camera), Debian's `assimp-testmodels` glTF 2.0 models, bad files (exit status 2, one
//! `error:` line), buffers that try to leave the scene's folder, and the AO of a glTF scene against the same geometry as OBJ, rendered with
//! validation on.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use glam::DVec3;
use serde_json::{json, Value};
use vkao::headless::Scene;

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vkao-gltf-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn vkao(args: &[&str]) -> Output {
    let cache = std::env::temp_dir().join(format!("vkao-gltf-cache-{}", std::process::id()));
    Command::new(env!("CARGO_BIN_EXE_vkao"))
        .args(args)
        .env_remove("VKAO_DEVICE")
        .env("VKAO_CACHE_DIR", cache)
        .output()
        .expect("the vkao binary runs")
}

/// Runs `vkao render --scene SCENE` and checks the error contract; returns the error line.
fn expect_error(scene: &Path) -> String {
    let out = scene.with_extension("out");
    let output = vkao(&[
        "render",
        "--validate",
        "--scene",
        scene.to_str().unwrap(),
        "--width",
        "16",
        "--height",
        "12",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(
        output.status.code(),
        Some(2),
        "{}: {stderr}",
        scene.display()
    );
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "expected one line, got {stderr:?}");
    assert!(lines[0].starts_with("error: "), "{stderr:?}");
    assert!(!out.exists(), "output folder was created");
    lines[0].to_string()
}

/// A glTF document under construction: one binary buffer, its views and accessors.
#[derive(Default)]
struct Doc {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
    meshes: Vec<Value>,
    nodes: Vec<Value>,
    extra: serde_json::Map<String, Value>,
}

const FLOAT: u32 = 5126;

impl Doc {
    /// Appends `bytes` as a buffer view (4-byte aligned); returns its index.
    fn view(&mut self, bytes: &[u8]) -> usize {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        self.views.push(json!({
            "buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()
        }));
        self.bin.extend_from_slice(bytes);
        self.views.len() - 1
    }

    fn accessor(&mut self, value: Value) -> usize {
        self.accessors.push(value);
        self.accessors.len() - 1
    }

    /// A VEC3 float accessor of `points` with its min and max.
    fn positions(&mut self, points: &[[f32; 3]]) -> usize {
        let bytes: Vec<u8> = points
            .iter()
            .flatten()
            .flat_map(|f| f.to_le_bytes())
            .collect();
        let view = self.view(&bytes);
        let min: Vec<f32> = (0..3)
            .map(|a| points.iter().map(|p| p[a]).fold(f32::MAX, f32::min))
            .collect();
        let max: Vec<f32> = (0..3)
            .map(|a| points.iter().map(|p| p[a]).fold(f32::MIN, f32::max))
            .collect();
        self.accessor(json!({
            "bufferView": view, "componentType": FLOAT, "count": points.len(),
            "type": "VEC3", "min": min, "max": max
        }))
    }

    /// A SCALAR index accessor of component type 5121 (u8), 5123 (u16) or 5125 (u32).
    fn indices(&mut self, component: u32, indices: &[u32]) -> usize {
        let bytes: Vec<u8> = indices
            .iter()
            .flat_map(|&i| match component {
                5121 => vec![i as u8],
                5123 => (i as u16).to_le_bytes().to_vec(),
                _ => i.to_le_bytes().to_vec(),
            })
            .collect();
        let view = self.view(&bytes);
        self.accessor(json!({
            "bufferView": view, "componentType": component, "count": indices.len(),
            "type": "SCALAR"
        }))
    }

    /// A mesh of one primitive; returns its index.
    fn mesh(&mut self, position: usize, indices: Option<usize>, mode: u32) -> usize {
        let mut primitive = json!({ "attributes": { "POSITION": position }, "mode": mode });
        if let Some(i) = indices {
            primitive["indices"] = json!(i);
        }
        self.meshes.push(json!({ "primitives": [primitive] }));
        self.meshes.len() - 1
    }

    fn node(&mut self, node: Value) -> usize {
        self.nodes.push(node);
        self.nodes.len() - 1
    }

    /// The JSON, the scene holding `roots`, with `buffer` as the buffer's own fields.
    fn json(&self, roots: &[usize], buffer: Value) -> Value {
        let mut buffer = buffer;
        buffer["byteLength"] = json!(self.bin.len());
        let mut root = json!({
            "asset": { "version": "2.0" },
            "scene": 0,
            "scenes": [{ "nodes": roots }],
            "nodes": self.nodes,
            "meshes": self.meshes,
            "accessors": self.accessors,
            "bufferViews": self.views,
            "buffers": [buffer],
        });
        for (k, v) in &self.extra {
            root[k] = v.clone();
        }
        root
    }

    /// Writes `NAME.gltf` with the buffer in `NAME.bin` beside it.
    fn write_external(&self, dir: &Path, name: &str, roots: &[usize]) -> PathBuf {
        std::fs::write(dir.join(format!("{name}.bin")), &self.bin).unwrap();
        let path = dir.join(format!("{name}.gltf"));
        let text = self.json(roots, json!({ "uri": format!("{name}.bin") }));
        std::fs::write(&path, text.to_string()).unwrap();
        path
    }

    /// Writes `NAME.gltf` with the buffer as a base64 data URI.
    fn write_embedded(&self, dir: &Path, name: &str, roots: &[usize]) -> PathBuf {
        let uri = format!("data:application/octet-stream;base64,{}", base64(&self.bin));
        let path = dir.join(format!("{name}.gltf"));
        std::fs::write(&path, self.json(roots, json!({ "uri": uri })).to_string()).unwrap();
        path
    }

    /// Writes `NAME.glb`: the JSON chunk and the buffer as its binary chunk.
    fn write_glb(&self, dir: &Path, name: &str, roots: &[usize]) -> PathBuf {
        let mut text = self.json(roots, json!({})).to_string().into_bytes();
        while text.len() % 4 != 0 {
            text.push(b' ');
        }
        let mut bin = self.bin.clone();
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        let total = 12 + 8 + text.len() + 8 + bin.len();
        let mut glb = Vec::new();
        glb.extend_from_slice(b"glTF");
        glb.extend_from_slice(&2u32.to_le_bytes());
        glb.extend_from_slice(&(total as u32).to_le_bytes());
        glb.extend_from_slice(&(text.len() as u32).to_le_bytes());
        glb.extend_from_slice(b"JSON");
        glb.extend_from_slice(&text);
        glb.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        glb.extend_from_slice(b"BIN\0");
        glb.extend_from_slice(&bin);
        let path = dir.join(format!("{name}.glb"));
        std::fs::write(&path, glb).unwrap();
        path
    }
}

fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let n = chunk.len();
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let v = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= n {
                out.push(ALPHABET[(v >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// A unit square of four vertices in the z = 0 plane.
const SQUARE: [[f32; 3]; 4] = [[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]];

fn normal(scene: &Scene, t: usize) -> DVec3 {
    let [a, b, c] = scene.mesh.triangles[t].map(|i| scene.mesh.positions[i as usize]);
    (b - a).cross(c - a).normalize()
}

#[test]
fn every_index_type_and_triangle_mode_gives_the_same_square() {
    let dir = temp_dir("modes");
    // (mode, indices): a list, a strip and a fan of the same two triangles.
    let cases: [(u32, &[u32]); 3] = [
        (4, &[0, 1, 2, 0, 2, 3]),
        (5, &[0, 1, 3, 2]),
        (6, &[0, 1, 2, 3]),
    ];
    for (mode, indices) in cases {
        for component in [None, Some(5121), Some(5123), Some(5125)] {
            let mut doc = Doc::default();
            let (positions, index) = match component {
                Some(c) => (doc.positions(&SQUARE), Some(doc.indices(c, indices))),
                // No index buffer: the vertices in the order the indices give.
                None => {
                    let points: Vec<_> = indices.iter().map(|&i| SQUARE[i as usize]).collect();
                    (doc.positions(&points), None)
                }
            };
            let mesh = doc.mesh(positions, index, mode);
            let node = doc.node(json!({ "mesh": mesh }));
            let name = format!("m{mode}-{component:?}");
            let path = doc.write_external(&dir, &name, &[node]);
            let scene = vkao_lab::scene::load(path.to_str().unwrap()).unwrap();
            assert_eq!(scene.mesh.triangles.len(), 2, "{name}");
            for t in 0..2 {
                // Counter-clockwise seen from +Z: every triangle faces +Z.
                assert!(
                    (normal(&scene, t) - DVec3::Z).length() < 1e-12,
                    "{name} {t}"
                );
            }
            let bounds = scene.mesh.bounds().unwrap();
            assert_eq!(
                (bounds.min, bounds.max),
                (DVec3::ZERO, DVec3::new(1., 1., 0.))
            );
        }
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn uri_schemes_are_case_insensitive_and_decoded_absolute_paths_stay_refused() {
    let dir = temp_dir("schemes");
    let mut doc = Doc::default();
    let positions = doc.positions(&SQUARE);
    let indices = doc.indices(5123, &[0, 1, 2, 0, 2, 3]);
    let mesh = doc.mesh(positions, Some(indices), 4);
    let node = doc.node(json!({ "mesh": mesh }));
    let path = doc.write_embedded(&dir, "lower", &[node]);
    let text = std::fs::read_to_string(&path).unwrap();
    for scheme in ["DATA:", "Data:"] {
        let upper = dir.join(format!("{scheme}.gltf").replace(':', ""));
        std::fs::write(&upper, text.replace("\"data:", &format!("\"{scheme}"))).unwrap();
        let scene = vkao_lab::scene::load(upper.to_str().unwrap()).unwrap();
        assert_eq!(scene.mesh.triangles.len(), 2, "{scheme}");
    }
    // `%2F` decodes to an absolute path: refused even where files may be anywhere.
    let outside = dir.join("outside.bin");
    std::fs::write(&outside, &doc.bin).unwrap();
    let encoded = outside.to_str().unwrap().replace('/', "%2F");
    let absolute = dir.join("encoded.gltf");
    let json = doc.json(&[node], json!({ "uri": encoded }));
    std::fs::write(&absolute, json.to_string()).unwrap();
    let options = vkao_lab::scene::LoadOptions {
        files: vkao_lab::scene::ExternalFiles::Anywhere,
        ..Default::default()
    };
    let error = vkao_lab::scene::load_with(absolute.to_str().unwrap(), &options)
        .unwrap_err()
        .to_string();
    assert!(error.contains("is not a relative file path"), "{error}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_geometry_budget_is_the_flags_when_given_and_the_hosts_otherwise() {
    let dir = temp_dir("budget-flag");
    let mut doc = Doc::default();
    let positions = doc.positions(&SQUARE);
    let indices = doc.indices(5123, &[0, 1, 2, 0, 2, 3]);
    let mesh = doc.mesh(positions, Some(indices), 4);
    // Three placements of four vertices, six indices and two triangles: 3 x (4 x 64 + 6 x 8
    // + 2 x 24) = 1056 bytes once read and placed.
    let placed: Vec<usize> = (0..3).map(|_| doc.node(json!({ "mesh": mesh }))).collect();
    let path = doc.write_external(&dir, "square", &placed);
    let render = |budget: &str| {
        vkao(&[
            "render",
            "--scene",
            path.to_str().unwrap(),
            "--max-scene-gib",
            budget,
            "--method",
            "gtao",
            "--width",
            "16",
            "--height",
            "12",
            "--out",
            dir.join(format!("out-{budget}")).to_str().unwrap(),
        ])
    };
    // 966 bytes (9e-7 GiB) is too little, 1073 (1e-6 GiB) enough.
    let refused = render("9e-7");
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{stderr}");
    assert_eq!(
        stderr.trim_end(),
        format!(
            "error: cannot load scene {}: the scene's meshes, with every node that places them, \
             would take more than the 9.00e-7 GiB --max-scene-gib allows a scene's geometry",
            path.display()
        )
    );
    let accepted = render("1e-6");
    assert!(accepted.status.success(), "{accepted:?}");
    for bad in ["0", "-1", "nan", "inf", "1e12"] {
        let output = render(bad);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{bad}: {stderr}");
        assert!(
            stderr.starts_with("error: --max-scene-gib must be a positive number of GiB"),
            "{bad}: {stderr}"
        );
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn node_transforms_compose_down_the_hierarchy_and_mirrors_keep_the_winding() {
    let dir = temp_dir("hierarchy");
    let mut doc = Doc::default();
    let positions = doc.positions(&SQUARE);
    let indices = doc.indices(5123, &[0, 1, 2, 0, 2, 3]);
    let mesh = doc.mesh(positions, Some(indices), 4);
    // A grandchild mirrored in x, under a child scaled by 2, under a root moved by (10, 0, 0)
    // and a matrix that moves by (0, 5, 0).
    let mirrored = doc.node(json!({ "mesh": mesh, "scale": [-1.0, 1.0, 1.0] }));
    let scaled =
        doc.node(json!({ "mesh": mesh, "scale": [2.0, 2.0, 2.0], "children": [mirrored] }));
    let moved = doc.node(json!({
        "matrix": [1.0, 0.0, 0.0, 0.0,  0.0, 1.0, 0.0, 0.0,  0.0, 0.0, 1.0, 0.0,  0.0, 5.0, 0.0, 1.0],
        "children": [scaled]
    }));
    let root = doc.node(json!({ "translation": [10.0, 0.0, 0.0], "children": [moved] }));
    let plain = doc.node(json!({ "mesh": mesh }));
    let path = doc.write_embedded(&dir, "tree", &[root, plain]);
    let scene = vkao_lab::scene::load(path.to_str().unwrap()).unwrap();
    assert_eq!(scene.mesh.triangles.len(), 6);
    assert_eq!(scene.mesh.positions.len(), 12);
    let p = &scene.mesh.positions;
    // The scaled square: (10, 5, 0) to (12, 7, 0).
    assert_eq!(p[2], DVec3::new(12.0, 7.0, 0.0));
    // The mirrored one: x from 10 down to 8.
    assert_eq!(p[6], DVec3::new(8.0, 7.0, 0.0));
    // The plain one at the origin.
    assert_eq!(p[10], DVec3::new(1.0, 1.0, 0.0));
    for t in 0..6 {
        assert!(
            (normal(&scene, t) - DVec3::Z).length() < 1e-12,
            "triangle {t}"
        );
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn external_embedded_and_binary_files_and_sparse_accessors_read_alike() {
    let dir = temp_dir("sources");
    let mut doc = Doc::default();
    // Positions all zero but for a sparse substitution of vertices 1, 2 and 3.
    let values: Vec<u8> = SQUARE[1..]
        .iter()
        .flatten()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    let values = doc.view(&values);
    let sparse_indices = doc.view(&[1, 2, 3, 0]);
    let positions = doc.accessor(json!({
        "componentType": FLOAT, "count": 4, "type": "VEC3",
        "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0],
        "sparse": {
            "count": 3,
            "indices": { "bufferView": sparse_indices, "componentType": 5121 },
            "values": { "bufferView": values }
        }
    }));
    let indices = doc.indices(5125, &[0, 1, 2, 0, 2, 3]);
    let mesh = doc.mesh(positions, Some(indices), 4);
    let node = doc.node(json!({ "mesh": mesh }));
    let mut meshes = Vec::new();
    for path in [
        doc.write_external(&dir, "external", &[node]),
        doc.write_embedded(&dir, "embedded", &[node]),
        doc.write_glb(&dir, "binary", &[node]),
    ] {
        meshes.push(vkao_lab::scene::load(path.to_str().unwrap()).unwrap().mesh);
    }
    let expected: Vec<DVec3> = SQUARE
        .iter()
        .map(|p| DVec3::from(p.map(f64::from)))
        .collect();
    assert_eq!(meshes[0].positions, expected);
    assert_eq!(meshes[0].triangles, [[0, 1, 2], [0, 2, 3]]);
    assert_eq!(meshes[1], meshes[0]);
    assert_eq!(meshes[2], meshes[0]);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_first_perspective_camera_is_the_default_view() {
    let dir = temp_dir("camera");
    let mut doc = Doc::default();
    let positions = doc.positions(&SQUARE);
    let mesh = doc.mesh(positions, None, 6);
    let square = doc.node(json!({ "mesh": mesh }));
    doc.extra.insert(
        "cameras".into(),
        json!([
            { "type": "orthographic", "orthographic": { "xmag": 1, "ymag": 1, "znear": 0.1, "zfar": 10 } },
            { "type": "perspective", "perspective": { "yfov": 0.5, "znear": 0.05 } },
            { "type": "perspective", "perspective": { "yfov": 1.0, "znear": 0.1, "zfar": 50 } }
        ]),
    );
    // The orthographic camera comes first and is passed over; the perspective one sits at
    // (0, 0, 3) under a parent turned 90 degrees about Y, so it ends at (3, 0, 0) looking -X.
    let ortho = doc.node(json!({ "camera": 0 }));
    let first = doc.node(json!({ "camera": 1, "translation": [0.0, 0.0, 3.0] }));
    let turn = std::f32::consts::FRAC_1_SQRT_2;
    let parent = doc.node(json!({ "rotation": [0.0, turn, 0.0, turn], "children": [first] }));
    let second = doc.node(json!({ "camera": 2 }));
    let path = doc.write_external(&dir, "cameras", &[square, ortho, parent, second]);
    let view = vkao_lab::scene::load(path.to_str().unwrap())
        .unwrap()
        .default_view;
    assert!(
        (view.camera.eye - DVec3::new(3.0, 0.0, 0.0)).length() < 1e-6,
        "{view:?}"
    );
    let forward = (view.camera.target - view.camera.eye).normalize();
    assert!((forward - DVec3::NEG_X).length() < 1e-6, "{view:?}");
    assert!((view.projection.fov_y_degrees - 0.5f64.to_degrees()).abs() < 1e-12);
    assert_eq!(view.projection.near, 0.05);
    assert_eq!(view.projection.far, vkao::view::Far::Infinite);
    std::fs::remove_dir_all(dir).unwrap();
}

/// A change to a document's JSON and its buffer.
type Edit = dyn Fn(&mut Value, &mut Vec<u8>);

/// A valid one-square document with `edit` applied to its JSON, written as NAME.gltf.
fn edited(dir: &Path, name: &str, edit: impl Fn(&mut Value, &mut Vec<u8>)) -> PathBuf {
    let mut doc = Doc::default();
    let positions = doc.positions(&SQUARE);
    let indices = doc.indices(5123, &[0, 1, 2, 0, 2, 3]);
    let mesh = doc.mesh(positions, Some(indices), 4);
    let node = doc.node(json!({ "mesh": mesh }));
    let mut json = doc.json(&[node], json!({ "uri": format!("{name}.bin") }));
    let mut bin = doc.bin.clone();
    edit(&mut json, &mut bin);
    std::fs::write(dir.join(format!("{name}.bin")), &bin).unwrap();
    let path = dir.join(format!("{name}.gltf"));
    std::fs::write(&path, json.to_string()).unwrap();
    path
}

#[test]
fn each_bad_file_is_one_error_line_naming_the_problem() {
    let dir = temp_dir("bad");
    let cases: Vec<(&str, Box<Edit>, &str)> = vec![
        (
            "index-range",
            Box::new(|_, bin| bin[48..50].copy_from_slice(&9u16.to_le_bytes())),
            "mesh 0 primitive 0: index 0 refers to vertex 9 but there are only 4 vertices",
        ),
        (
            "nan",
            Box::new(|_, bin| bin[4..8].copy_from_slice(&f32::NAN.to_le_bytes())),
            "vertex 1 has a non-finite coordinate",
        ),
        (
            "missing-bin",
            Box::new(|j, _| j["buffers"][0]["uri"] = json!("none.bin")),
            "buffer 0 (`none.bin`): no such file",
        ),
        (
            "absolute-uri",
            Box::new(|j, _| j["buffers"][0]["uri"] = json!("/dev/zero")),
            "buffer 0: `/dev/zero` is not a relative file path",
        ),
        (
            "short-bin",
            Box::new(|_, bin| bin.truncate(20)),
            "buffer 0 has 20 bytes but its byteLength is 60",
        ),
        (
            "past-view",
            Box::new(|j, _| j["accessors"][0]["count"] = json!(5)),
            "accessor 0 reaches past the end of its buffer view or buffer",
        ),
        (
            "huge-count",
            Box::new(|j, _| j["accessors"][1]["count"] = json!((1u64 << 26) + 1)),
            "accessor 1 has 67108865 elements, more than vkao reads (67108864)",
        ),
        (
            "vast-count",
            Box::new(|j, _| j["accessors"][0]["count"] = json!(1u64 << 40)),
            "GiB vkao allows a scene's geometry",
        ),
        (
            "list-of-5",
            Box::new(|j, _| j["accessors"][1]["count"] = json!(5)),
            "5 indices for a triangle list, not a multiple of 3",
        ),
        (
            "float-indices",
            Box::new(|j, _| j["accessors"][1]["componentType"] = json!(FLOAT)),
            "the indices are not unsigned integers",
        ),
        (
            "only-points",
            Box::new(|j, _| j["meshes"][0]["primitives"][0]["mode"] = json!(0)),
            "the mesh has no triangles",
        ),
        (
            "no-scene",
            Box::new(|j, _| {
                j.as_object_mut().unwrap().remove("scene");
                j["scenes"] = json!([]);
            }),
            "the file has no scene",
        ),
        (
            "cycle",
            Box::new(|j, _| j["nodes"][0]["children"] = json!([0])),
            "node 0 is reached twice in the scene",
        ),
        (
            "bad-data-uri",
            Box::new(|j, _| {
                j["buffers"][0]["uri"] = json!("data:application/octet-stream;base64,@@")
            }),
            "buffer 0: malformed base64 data URI",
        ),
        (
            "bad-camera",
            Box::new(|j, _| {
                j["cameras"] = json!([{ "type": "perspective", "perspective": { "yfov": 0.5, "znear": 2.0, "zfar": 1.0 } }]);
                j["nodes"][0]["camera"] = json!(0);
            }),
            "its first perspective camera cannot be used: zfar must be finite and greater \
             than znear (2), got 1",
        ),
        (
            "wide-camera",
            Box::new(|j, _| {
                j["cameras"] = json!([{ "type": "perspective", "perspective": { "yfov": 4.0, "znear": 0.1 } }]);
                j["nodes"][0]["camera"] = json!(0);
            }),
            "its first perspective camera cannot be used: yfov must be between 0 and pi \
             radians, got 4",
        ),
        (
            "bad-reference",
            Box::new(|j, _| j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(7)),
            "invalid glTF: meshes[0].primitives[0].attributes[\"POSITION\"]: index out of bounds",
        ),
    ];
    for (name, edit, expected) in &cases {
        let path = edited(&dir, name, edit);
        let line = expect_error(&path);
        assert!(line.contains(path.to_str().unwrap()), "{name}: {line}");
        assert!(line.contains(expected), "{name}: {line}");
    }
    // Not glTF at all, a truncated GLB, and a buffer that is a directory.
    std::fs::write(dir.join("text.gltf"), "{ not json").unwrap();
    assert!(expect_error(&dir.join("text.gltf")).contains("not glTF JSON"));
    let mut doc = Doc::default();
    let positions = doc.positions(&SQUARE);
    let mesh = doc.mesh(positions, None, 6);
    let node = doc.node(json!({ "mesh": mesh }));
    let glb = std::fs::read(doc.write_glb(&dir, "whole", &[node])).unwrap();
    std::fs::write(dir.join("cut.glb"), &glb[..glb.len() - 10]).unwrap();
    assert!(expect_error(&dir.join("cut.glb")).contains("not a glTF file"));
    std::fs::create_dir(dir.join("folder.bin")).unwrap();
    let path = edited(&dir, "folder-bin", |j, _| {
        j["buffers"][0]["uri"] = json!("folder.bin")
    });
    assert!(
        expect_error(&path).contains("buffer 0 (`folder.bin`): a directory, not a regular file")
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_file_that_asks_for_more_than_it_holds_is_refused_before_the_memory_is_taken() {
    let dir = temp_dir("budget");
    // 20000 nested nodes, the mesh at the bottom: read with a stack of vkao's own (the
    // recursion this replaced overflowed a test thread's stack).
    let mut doc = Doc::default();
    let positions = doc.positions(&SQUARE);
    let indices = doc.indices(5123, &[0, 1, 2, 0, 2, 3]);
    let mesh = doc.mesh(positions, Some(indices), 4);
    const DEPTH: usize = 20_000;
    for i in 0..DEPTH {
        let node = if i + 1 < DEPTH {
            json!({ "children": [i + 1] })
        } else {
            json!({ "mesh": mesh, "translation": [0.0, 0.0, 1.0] })
        };
        doc.node(node);
    }
    let deep = doc.write_external(&dir, "deep", &[0]);
    let scene = vkao_lab::scene::load(deep.to_str().unwrap()).unwrap();
    assert_eq!(scene.mesh.triangles.len(), 2);
    assert!(scene.mesh.positions.iter().all(|p| p.z == 1.0));

    // A sparse 2^25-vertex accessor without a buffer view (zeros but one, 16 bytes in the
    // file) placed by three nodes: 4.8 GB once read, refused from the counts before any is
    // read.
    let mut doc = Doc::default();
    let sparse_index = doc.view(&0u32.to_le_bytes());
    let sparse_value = doc.view(&[0; 12]);
    let empty = doc.accessor(json!({
        "componentType": FLOAT, "count": 1 << 25, "type": "VEC3",
        "min": [0.0, 0.0, 0.0], "max": [0.0, 0.0, 0.0],
        "sparse": {
            "count": 1,
            "indices": { "bufferView": sparse_index, "componentType": 5125 },
            "values": { "bufferView": sparse_value }
        }
    }));
    let mesh = doc.mesh(empty, None, 4);
    let placed: Vec<usize> = (0..3).map(|_| doc.node(json!({ "mesh": mesh }))).collect();
    let instanced = doc.write_external(&dir, "instanced", &placed);
    // Placed once, 2.7 GB: within the default 4 GiB, but not under `ulimit -v` 3 GiB,
    // whose half is the budget then (a limit that MemAvailable does not show).
    let once = doc.write_external(&dir, "once", &placed[..1]);
    let mut limited = Command::new(env!("CARGO_BIN_EXE_vkao"));
    limited
        .args(["render", "--width", "16", "--height", "12", "--scene"])
        .arg(&once)
        .arg("--out")
        .arg(dir.join("limited-out"));
    // SAFETY: the closure runs in the child between fork and exec and only calls
    // setrlimit, which is async-signal-safe.
    unsafe {
        std::os::unix::process::CommandExt::pre_exec(&mut limited, || {
            let limit = libc::rlimit {
                rlim_cur: 3 << 30,
                rlim_max: 3 << 30,
            };
            match libc::setrlimit(libc::RLIMIT_AS, &limit) {
                0 => Ok(()),
                _ => Err(std::io::Error::last_os_error()),
            }
        });
    }
    let output = limited.output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("would take more than the ")
            && stderr.contains("GiB vkao allows a scene's geometry here, half the "),
        "{stderr}"
    );
    // A budget given beyond what the process may map is refused, not tried.
    let output = limited.args(["--max-scene-gib", "8"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.starts_with(
            "error: --max-scene-gib 8 is more than this process may still map (ulimit -v \
             allows 3 GiB, "
        ),
        "{stderr}"
    );
    let line = expect_error(&instanced);
    assert!(
        line.contains("with every node that places them, would take more than the "),
        "{line}"
    );

    // A GLB whose 1 MiB binary chunk 1100 buffers name: each a copy, 1.1 GiB in all.
    let mut doc = Doc::default();
    let positions = doc.positions(&SQUARE);
    let mesh = doc.mesh(positions, None, 6);
    let node = doc.node(json!({ "mesh": mesh }));
    doc.view(&vec![0; 1 << 20]);
    let length = doc.bin.len();
    doc.extra.insert(
        "buffers".into(),
        json!(vec![json!({ "byteLength": length }); 1100]),
    );
    let copies = doc.write_glb(&dir, "copies", &[node]);
    let line = expect_error(&copies);
    assert!(
        line.contains("the buffers that copy the GLB binary chunk exceed"),
        "{line}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

/// `vkao render` of `scene` at 16 x 12 from `cwd`, with `flags`.
fn render_from(cwd: &Path, scene: &str, flags: &[&str]) -> Output {
    let out = cwd.join("render-out");
    let _ = std::fs::remove_dir_all(&out);
    let mut args = vec![
        "render", "--scene", scene, "--width", "16", "--height", "12",
    ];
    args.extend_from_slice(flags);
    args.extend_from_slice(&["--out", out.to_str().unwrap()]);
    Command::new(env!("CARGO_BIN_EXE_vkao"))
        .args(args)
        .current_dir(cwd)
        .env_remove("VKAO_DEVICE")
        .env("VKAO_CACHE_DIR", cwd.join("cache"))
        .output()
        .expect("the vkao binary runs")
}

#[test]
fn buffers_stay_in_the_scenes_folder_unless_the_user_allows_more() {
    let dir = temp_dir("confined");
    // A good buffer outside the scene's folder, and one inside a subfolder of it.
    edited(&dir, "outside", |_, _| {});
    let scene = dir.join("scene");
    std::fs::create_dir_all(scene.join("sub")).unwrap();
    let inside = edited(&scene.join("sub"), "inside", |_, _| {});
    std::os::unix::fs::symlink("../outside.bin", scene.join("link.bin")).unwrap();
    std::os::unix::fs::symlink("..", scene.join("up")).unwrap();
    std::os::unix::fs::symlink("sub/inside.bin", scene.join("near.bin")).unwrap();
    let uri = |name: &str, uri: &str| {
        let uri = uri.to_string();
        edited(&scene, name, move |j, _| {
            j["buffers"][0]["uri"] = json!(uri)
        })
    };
    // Every way out: `..`, percent-encoded dots, `..` behind a real subfolder, a symlinked
    // file and a symlinked folder.
    let escapes = [
        uri("dots", "../outside.bin"),
        uri("encoded", "%2e%2e/outside.bin"),
        uri("behind", "sub/../../outside.bin"),
        uri("file-link", "link.bin"),
        uri("folder-link", "up/outside.bin"),
    ];
    for path in &escapes {
        let line = expect_error(path);
        assert!(
            line.contains("outside the scene's folder") && line.contains("--scene-files-anywhere"),
            "{line}"
        );
    }
    // The flag allows them; the same scenes then render.
    for path in &escapes {
        let output = render_from(&dir, path.to_str().unwrap(), &["--scene-files-anywhere"]);
        assert!(
            output.status.success(),
            "{}: {}",
            path.display(),
            String::from_utf8_lossy(&output.stderr)
        );
    }
    // Inside the folder is read by default: a subfolder, `..` that stays in, a link to a file
    // inside, and a scene named relative to the working folder (its folder is "").
    let staying = [
        uri("down", "sub/inside.bin"),
        uri("in-and-out", "sub/../sub/inside.bin"),
        uri("near", "near.bin"),
    ];
    for path in staying.iter().chain([&inside]) {
        let output = render_from(&dir, path.to_str().unwrap(), &[]);
        assert!(
            output.status.success(),
            "{}: {}",
            path.display(),
            String::from_utf8_lossy(&output.stderr)
        );
    }
    let output = render_from(&scene, "dots.gltf", &[]);
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("outside the scene's folder"));
    let output = render_from(&scene, "down.gltf", &[]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    std::fs::remove_dir_all(dir).unwrap();
}

const ASSIMP: &str = "/usr/share/assimp/models/glTF2";

#[test]
fn the_assimp_test_models_load_or_are_refused_with_their_reason() {
    assert!(
        Path::new(ASSIMP).is_dir(),
        "{ASSIMP} is missing: install the Debian package assimp-testmodels"
    );
    // (file, triangles) of the models that load.
    let good = [
        ("BoxTextured-glTF/BoxTextured.gltf", 12),
        ("BoxTextured-glTF-Binary/BoxTextured.glb", 12),
        ("BoxTextured-glTF-Embedded/BoxTextured.gltf", 12),
        ("2CylinderEngine-glTF-Binary/2CylinderEngine.glb", 121496),
        ("ClearCoat-glTF/ClearCoatTest.gltf", 37116),
        ("cameras/Cameras.gltf", 2),
        ("simple_skin/simple_skin.gltf", 8),
        (
            "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_04.gltf",
            2,
        ),
        (
            "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_05.gltf",
            2,
        ),
        (
            "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_06.gltf",
            2,
        ),
        (
            "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_11.gltf",
            2,
        ),
        (
            "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_12.gltf",
            2,
        ),
        (
            "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_13.gltf",
            2,
        ),
    ];
    for (file, triangles) in good {
        let scene = vkao_lab::scene::load(&format!("{ASSIMP}/{file}"))
            .unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(scene.mesh.triangles.len(), triangles, "{file}");
    }
    // Cameras.gltf: its perspective camera at (0.5, 0.5, 3), 0.7 radians, 0.01 to 100.
    let view = vkao_lab::scene::load(&format!("{ASSIMP}/cameras/Cameras.gltf"))
        .unwrap()
        .default_view;
    assert_eq!(view.camera.eye, DVec3::new(0.5, 0.5, 3.0));
    assert_eq!(
        (view.projection.near, view.projection.far),
        (0.01, vkao::view::Far::Finite(100.0))
    );
    let bad = [
        (
            "IndexOutOfRange/IndexOutOfRange.gltf",
            "index 0 refers to vertex 255 but there are only 24 vertices",
        ),
        (
            "MissingBin/BoxTextured.gltf",
            "buffer 0 (`BoxTextured0.bin`): no such file",
        ),
        (
            "RecursiveNodes/RecursiveNodes.gltf",
            "node 0 is reached twice",
        ),
        (
            "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_00.gltf",
            "the mesh has no triangles",
        ),
        ("wrongTypes/badNumber.gltf", "not glTF JSON"),
        (
            "BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb",
            "invalid glTF",
        ),
    ];
    for (file, expected) in bad {
        let line = expect_error(Path::new(&format!("{ASSIMP}/{file}")));
        assert!(line.contains(expected), "{file}: {line}");
    }
}

/// The AO image a render wrote.
fn read_exr(path: &Path) -> Vec<f32> {
    image::open(path)
        .unwrap()
        .to_rgb32f()
        .pixels()
        .map(|p| p[0])
        .collect()
}

#[test]
fn a_gltf_scene_has_the_ao_of_the_same_geometry_as_obj() {
    let dir = temp_dir("ao");
    // A box on a floor, nested under a translated and a mirrored node, against the OBJ of the
    // transformed vertices.
    let floor = [[-2., 0., -2.], [2., 0., -2.], [2., 0., 2.], [-2., 0., 2.]];
    let cube: Vec<[f32; 3]> = (0..8)
        .map(|i| [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32])
        .collect();
    let cube_faces: [u32; 36] = [
        0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6,
        1, 3, 5, 3, 7, 5,
    ];
    let mut doc = Doc::default();
    let floor_positions = doc.positions(&floor);
    let floor_indices = doc.indices(5121, &[0, 2, 1, 0, 3, 2]);
    let floor_mesh = doc.mesh(floor_positions, Some(floor_indices), 4);
    let cube_positions = doc.positions(&cube);
    let cube_indices = doc.indices(5123, &cube_faces);
    let cube_mesh = doc.mesh(cube_positions, Some(cube_indices), 4);
    let child = doc.node(json!({ "mesh": cube_mesh, "scale": [-1.0, 1.0, 1.0] }));
    let parent = doc.node(json!({ "translation": [0.5, 0.0, -0.5], "children": [child] }));
    let ground = doc.node(json!({ "mesh": floor_mesh }));
    let gltf = doc.write_glb(&dir, "scene", &[ground, parent]);
    let mut obj = String::new();
    for p in &floor {
        obj += &format!("v {} {} {}\n", p[0], p[1], p[2]);
    }
    for p in &cube {
        obj += &format!("v {} {} {}\n", 0.5 - p[0], p[1], p[2] - 0.5);
    }
    obj += "f 1 3 2\nf 1 4 3\n";
    for t in cube_faces.chunks(3) {
        // The mirror reverses each triangle, as the glTF loader does.
        obj += &format!("f {} {} {}\n", t[0] + 5, t[2] + 5, t[1] + 5);
    }
    std::fs::write(dir.join("scene.obj"), obj).unwrap();
    let mut images = Vec::new();
    for scene in [gltf, dir.join("scene.obj")] {
        let out = dir.join(scene.extension().unwrap());
        let output = vkao(&[
            "render",
            "--validate",
            "--scene",
            scene.to_str().unwrap(),
            "--method",
            "gtao,hbao",
            "--eye",
            "2.5,2,3",
            "--target",
            "0,0.3,0",
            "--width",
            "48",
            "--height",
            "32",
            "--near",
            "0.1",
            "--far",
            "20",
            "--radius",
            "0.5",
            "--out",
            out.to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(output.status.success(), "{stderr}");
        assert!(
            stderr.contains("validation: 0 warnings, 0 errors"),
            "{stderr}"
        );
        let report: Value =
            serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
        assert_eq!(report["scene"]["triangles"], 14);
        images.push([
            read_exr(&out.join("ao-gtao.exr")),
            read_exr(&out.join("ao-hbao.exr")),
        ]);
    }
    assert_eq!(images[0], images[1]);
    // Something is occluded: the box darkens the floor beside it.
    assert!(images[0][0].iter().any(|&a| a < 0.8), "no occlusion at all");
    std::fs::remove_dir_all(dir).unwrap();
}
