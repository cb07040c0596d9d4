//! Property tests over the files a user hands vkao: glTF and GLB scenes and timing
//! baselines, mutated at random from valid ones (proptest, a bounded number of cases per
//! run). Whatever the bytes, loading never panics, and what it accepts holds its
//! guarantees: a scene of finite vertices and in-range indices, a baseline of finite,
//! positive, ordered times; what it refuses is refused with one line. A failing case is
//! kept by proptest in a `proptest-regressions` file beside the test and replayed first on
//! every later run: commit that file with the fix, so the case stays a test.

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use serde_json::{json, Value};
use vkao_lab::timing::compare::{read_run_bytes, Kind};

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vkao-fuzz-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A square: four vertices and two u16-indexed triangles, 60 bytes of buffer.
fn square_bin() -> Vec<u8> {
    let positions: [f32; 12] = [0., 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0.];
    let mut bin: Vec<u8> = positions.iter().flat_map(|f| f.to_le_bytes()).collect();
    bin.extend([0u16, 1, 2, 0, 2, 3].iter().flat_map(|i| i.to_le_bytes()));
    bin
}

/// The square's document, its accessors, views, nodes and mode set from `shape`.
fn square_json(shape: &Shape, byte_length: usize) -> Value {
    json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [{ "nodes": shape.roots }],
        "nodes": shape.children.iter().map(|c| json!({ "mesh": 0, "children": c })).collect::<Vec<_>>(),
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 }, "indices": 1, "mode": shape.mode }] }],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": shape.vertex_count, "type": "VEC3",
              "byteOffset": shape.offset, "min": [0, 0, 0], "max": [1, 1, 0] },
            { "bufferView": 1, "componentType": shape.index_type, "count": shape.index_count, "type": "SCALAR" }
        ],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 48, "byteStride": shape.stride },
            { "buffer": 0, "byteOffset": 48, "byteLength": 12 }
        ],
        "buffers": [{ "byteLength": byte_length }],
    })
}

/// The GLB of a document and its binary chunk.
fn glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut text = json.to_string().into_bytes();
    while text.len() % 4 != 0 {
        text.push(b' ');
    }
    let mut bin = bin.to_vec();
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + text.len() + 8 + bin.len();
    let mut out = b"glTF".to_vec();
    for word in [2, total as u32, text.len() as u32] {
        out.extend(word.to_le_bytes());
    }
    out.extend(b"JSON");
    out.extend(text);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(bin);
    out
}

/// The values a generated document takes where the valid square has its own.
#[derive(Debug, Clone)]
struct Shape {
    roots: Vec<usize>,
    children: Vec<Vec<usize>>,
    mode: u32,
    vertex_count: u64,
    index_count: u64,
    index_type: u32,
    offset: u64,
    stride: u64,
}

fn shapes() -> impl Strategy<Value = Shape> {
    let counts = prop_oneof![0u64..8, Just(1 << 26), Just((1 << 26) + 1), Just(1 << 40)];
    (
        prop::collection::vec(0usize..5, 1..3),
        prop::collection::vec(prop::collection::vec(0usize..5, 0..3), 1..5),
        0u32..8,
        counts.clone(),
        counts,
        prop::sample::select(vec![5121u32, 5123, 5125, 5126, 5122]),
        prop_oneof![Just(0u64), 0u64..64, Just(u64::from(u32::MAX))],
        prop_oneof![Just(12u64), 0u64..256],
    )
        .prop_map(
            |(roots, children, mode, vertex_count, index_count, index_type, offset, stride)| {
                Shape {
                    roots,
                    children,
                    mode,
                    vertex_count,
                    index_count,
                    index_type,
                    offset,
                    stride,
                }
            },
        )
}

/// Loads `bytes` as the scene file `name` and checks the loader's contract.
fn check_scene(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), TestCaseError> {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    match vkao_lab::scene::load(path.to_str().unwrap()) {
        Ok(scene) => {
            let mesh = &scene.mesh;
            prop_assert!(!mesh.triangles.is_empty());
            prop_assert!(mesh.positions.iter().all(|p| p.is_finite()));
            let n = mesh.positions.len() as u32;
            prop_assert!(mesh.triangles.iter().flatten().all(|&i| i < n));
        }
        Err(e) => prop_assert!(!e.to_string().contains('\n'), "{e}"),
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn a_mutated_glb_loads_whole_or_is_refused_in_one_line(
        edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
        cut in prop::option::of(any::<prop::sample::Index>()),
    ) {
        let bin = square_bin();
        let shape = Shape {
            roots: vec![0], children: vec![vec![]], mode: 4, vertex_count: 4, index_count: 6,
            index_type: 5123, offset: 0, stride: 12,
        };
        let mut bytes = glb(&square_json(&shape, bin.len()), &bin);
        for (at, byte) in &edits {
            let i = at.index(bytes.len());
            bytes[i] = *byte;
        }
        if let Some(cut) = cut {
            bytes.truncate(cut.index(bytes.len()));
        }
        check_scene(&temp_dir("glb"), "mutated.glb", &bytes)?;
    }

    #[test]
    fn a_generated_document_loads_whole_or_is_refused_in_one_line(shape in shapes()) {
        let bin = square_bin();
        let bytes = glb(&square_json(&shape, bin.len()), &bin);
        check_scene(&temp_dir("doc"), "generated.glb", &bytes)?;
    }

    #[test]
    fn a_mutated_baseline_is_read_checked_or_refused(
        edits in prop::collection::vec(
            (any::<prop::sample::Index>(), prop::sample::select(b"0123456789-+.eE\",:{}[] nul".to_vec())),
            1..6,
        ),
    ) {
        let mut bytes = include_bytes!("../../docs/timing/lavapipe-timing-320x180.json").to_vec();
        for (at, byte) in &edits {
            let i = at.index(bytes.len());
            bytes[i] = *byte;
        }
        match read_run_bytes(&bytes, Kind::Timing) {
            Ok(run) => {
                for row in &run.rows {
                    let t = row.time;
                    prop_assert!(t.median.is_finite() && t.median > 0.0, "{}", row.name);
                    prop_assert!(t.p5 > 0.0 && t.p5 <= t.median && t.median <= t.p95);
                }
            }
            Err(message) => prop_assert!(!message.contains('\n'), "{message}"),
        }
    }
}

#[test]
fn the_unmutated_seeds_are_accepted() {
    // Without this, every property above could pass by refusing everything.
    let bin = square_bin();
    let shape = Shape {
        roots: vec![0],
        children: vec![vec![]],
        mode: 4,
        vertex_count: 4,
        index_count: 6,
        index_type: 5123,
        offset: 0,
        stride: 12,
    };
    let dir = temp_dir("seed");
    let path = dir.join("seed.glb");
    std::fs::write(&path, glb(&square_json(&shape, bin.len()), &bin)).unwrap();
    let scene = vkao_lab::scene::load(path.to_str().unwrap()).unwrap();
    assert_eq!(scene.mesh.triangles.len(), 2);
    let baseline = include_bytes!("../../docs/timing/lavapipe-timing-320x180.json");
    assert!(!read_run_bytes(baseline, Kind::Timing)
        .unwrap()
        .rows
        .is_empty());
    std::fs::remove_dir_all(dir).unwrap();
}
