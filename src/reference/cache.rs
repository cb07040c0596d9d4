//! The on-disk cache of reference images, keyed by everything that determines them: the
//! scene's content, the camera and projection, the size, R, spp and seed.
//!
//! Files are `ref-KEY.f32` (little-endian k_A values after an 8-byte magic), written
//! atomically; a file of the wrong size or magic is ignored and recomputed.

use std::path::{Path, PathBuf};

use super::ReferenceSettings;
use crate::checksum::Fnv;
use crate::input::read_regular;
use crate::output::{remove_litter, write_atomic};
use crate::scene::Mesh;
use crate::settings::FrameSettings;

const MAGIC: &[u8; 8] = b"vkaoref1";

/// `$VKAO_CACHE_DIR`, else `$XDG_CACHE_HOME/vkao`, else `$HOME/.cache/vkao`.
pub fn default_dir() -> Option<PathBuf> {
    let var = |name| {
        std::env::var_os(name)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    var("VKAO_CACHE_DIR")
        .or_else(|| var("XDG_CACHE_HOME").map(|d| d.join("vkao")))
        .or_else(|| var("HOME").map(|d| d.join(".cache/vkao")))
}

pub fn key(mesh: &Mesh, frame: &FrameSettings, radius: f64, settings: &ReferenceSettings) -> u64 {
    let mut h = Fnv::default();
    h.bytes(MAGIC);
    for p in &mesh.positions {
        p.to_array().iter().for_each(|&c| h.f64(c));
    }
    for t in &mesh.triangles {
        t.iter().for_each(|i| h.bytes(&i.to_le_bytes()));
    }
    let camera = frame.camera;
    for v in [camera.eye, camera.target, camera.up] {
        v.to_array().iter().for_each(|&c| h.f64(c));
    }
    h.f64(frame.projection.fov_y_degrees);
    h.bytes(&frame.width.to_le_bytes());
    h.bytes(&frame.height.to_le_bytes());
    h.f64(radius);
    h.bytes(&settings.spp.to_le_bytes());
    h.bytes(&settings.seed.to_le_bytes());
    h.0
}

fn path(dir: &Path, key: u64) -> PathBuf {
    dir.join(format!("ref-{key:016x}.f32"))
}

pub fn load(dir: &Path, key: u64, pixels: usize) -> Option<Vec<f32>> {
    // Only a regular file of exactly the expected size is read: a FIFO or device at the
    // cache's path is a miss (recomputed and replaced), never a hang or an endless read.
    let expected = (MAGIC.len() + pixels * 4) as u64;
    let bytes = read_regular(&path(dir, key), expected).ok()?;
    let body = bytes.strip_prefix(MAGIC.as_slice())?;
    if body.len() != pixels * 4 {
        return None;
    }
    let values: Vec<f32> = body
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    values
        .iter()
        .all(|k| (0.0..=1.0).contains(k))
        .then_some(values)
}

pub fn store(dir: &Path, key: u64, values: &[f32]) -> crate::Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| crate::Error::Output {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    let mut bytes = MAGIC.to_vec();
    values
        .iter()
        .for_each(|v| bytes.extend_from_slice(&v.to_le_bytes()));
    remove_litter(dir);
    write_atomic(&path(dir, key), &bytes)
}
