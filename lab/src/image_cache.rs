//! The on-disk cache of images the lab computes on the CPU (the reference, the march),
//! each keyed by everything that determines it.
//!
//! Files are `PREFIX-KEY.f32`, written atomically: a 32-byte header, then the body, the k_A
//! of every pixel as little-endian f32, row by row, then every pixel's bent normal as three
//! such floats, then its normal as three more. The header is four little-endian 64-bit
//! fields: the kind's magic, the key (the same as in the name), the number of pixels and the
//! FNV-1a checksum of the body ([`vkao::vk::checksum`]). A file whose header or checksum does
//! not match, that holds a k_A outside [0, 1] or a bent normal or normal that is neither zero
//! nor of unit length, is a miss: it is recomputed and replaced, never used.

use std::path::{Path, PathBuf};

use crate::input::read_regular;
use crate::output::{remove_litter, write_atomic};
use vkao::vk::checksum::fnv1a64;

/// What a cache holds: its files' name prefix and magic (a new magic for each change of
/// what the images mean, so that an older file is a miss).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CacheKind {
    /// The start of its files' names.
    pub prefix: &'static str,
    /// The first eight bytes of its files.
    pub magic: &'static [u8; 8],
}

/// Floats a pixel: k_A, the bent normal's three components and the normal's.
const FLOATS_PER_PIXEL: usize = 7;

/// What a cache file holds, a value a pixel each.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Entry {
    /// k_A per pixel.
    pub k: Vec<f32>,
    /// The bent normal per pixel (unit or zero).
    pub bent: Vec<[f32; 3]>,
    /// The surface normal per pixel (unit or zero).
    pub normal: Vec<[f32; 3]>,
}

/// The same, borrowed, to write.
#[derive(Debug, Clone, Copy)]
pub struct EntryRef<'a> {
    /// k_A per pixel.
    pub k: &'a [f32],
    /// The bent normal per pixel.
    pub bent: &'a [[f32; 3]],
    /// The surface normal per pixel.
    pub normal: &'a [[f32; 3]],
}

/// Magic, key, pixel count and body checksum.
const HEADER_BYTES: usize = 32;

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

fn path(dir: &Path, kind: CacheKind, key: u64) -> PathBuf {
    dir.join(format!("{}-{key:016x}.f32", kind.prefix))
}

/// The entry of `key`'s file, if it is a valid one.
pub fn load(dir: &Path, kind: CacheKind, key: u64, pixels: usize) -> Option<Entry> {
    // Only a regular file of exactly the expected size is read: a FIFO or device at the
    // cache's path is a miss (recomputed and replaced), never a hang or an endless read.
    let expected = (HEADER_BYTES + pixels * 4 * FLOATS_PER_PIXEL) as u64;
    let bytes = read_regular(&path(dir, kind, key), expected).ok()?;
    decode(&bytes, kind, key, pixels)
}

/// The values of a cache file's bytes, if its header is that of `key` and `pixels` and its
/// body matches its checksum.
fn decode(bytes: &[u8], kind: CacheKind, key: u64, pixels: usize) -> Option<Entry> {
    if bytes.len() != HEADER_BYTES + pixels * 4 * FLOATS_PER_PIXEL {
        return None;
    }
    let (header, body) = bytes.split_at(HEADER_BYTES);
    let field = |i: usize| {
        let mut b = [0u8; 8];
        b.copy_from_slice(&header[i * 8..i * 8 + 8]);
        b
    };
    if field(0) != *kind.magic
        || u64::from_le_bytes(field(1)) != key
        || u64::from_le_bytes(field(2)) != pixels as u64
        || u64::from_le_bytes(field(3)) != fnv1a64(body)
    {
        return None;
    }
    let values: Vec<f32> = body
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    let (k, rest) = values.split_at(pixels);
    let (bent, normal) = rest.split_at(3 * pixels);
    let vectors =
        |v: &[f32]| -> Vec<[f32; 3]> { v.chunks_exact(3).map(|v| [v[0], v[1], v[2]]).collect() };
    let entry = Entry {
        k: k.to_vec(),
        bent: vectors(bent),
        normal: vectors(normal),
    };
    let unit_or_zero = |v: &[f32; 3]| {
        let len2 = v.iter().map(|c| c * c).sum::<f32>();
        len2 == 0.0 || (len2 - 1.0).abs() < 1e-4
    };
    let valid = entry.k.iter().all(|k| (0.0..=1.0).contains(k))
        && entry.bent.iter().chain(&entry.normal).all(unit_or_zero);
    valid.then_some(entry)
}

/// The bytes of a cache file of `entry` under `key`.
fn encode(kind: CacheKind, key: u64, entry: EntryRef) -> Vec<u8> {
    let (k, bent, normal) = (entry.k, entry.bent, entry.normal);
    let body: Vec<u8> = k
        .iter()
        .chain(bent.iter().flatten())
        .chain(normal.iter().flatten())
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let mut bytes = Vec::with_capacity(HEADER_BYTES + body.len());
    bytes.extend_from_slice(kind.magic);
    bytes.extend_from_slice(&key.to_le_bytes());
    bytes.extend_from_slice(&(k.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&fnv1a64(&body).to_le_bytes());
    bytes.extend_from_slice(&body);
    bytes
}

/// Writes the entry of `key`.
pub fn store(dir: &Path, kind: CacheKind, key: u64, entry: EntryRef) -> vkao::Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| vkao::Error::Output {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    remove_litter(dir);
    write_atomic(&path(dir, kind, key), &encode(kind, key, entry))
}

#[cfg(test)]
mod tests {
    use super::*;

    const KIND: CacheKind = CacheKind {
        prefix: "test",
        magic: b"vkaotst2",
    };

    #[test]
    fn only_an_intact_entry_of_its_own_key_and_size_is_used() {
        let up = [0.0, 1.0, 0.0];
        let entry = Entry {
            k: vec![0.0, 0.25, 1.0, 0.5, 0.75, 1.0],
            bent: vec![[0.0; 3], up, [0.6, 0.0, 0.8], up, up, [0.0; 3]],
            normal: vec![[0.0; 3], up, up, [0.0, 0.0, 1.0], up, [0.0; 3]],
        };
        let encode_entry = |e: &Entry| {
            let borrowed = EntryRef {
                k: &e.k,
                bent: &e.bent,
                normal: &e.normal,
            };
            encode(KIND, 7, borrowed)
        };
        let good = encode_entry(&entry);
        assert_eq!(decode(&good, KIND, 7, 6), Some(entry.clone()));
        // Another key, another size, a header followed by zeros, one flipped bit, an
        // entry of the earlier formats.
        assert_eq!(decode(&good, KIND, 8, 6), None);
        assert_eq!(decode(&good, KIND, 7, 5), None);
        let mut zeros = good.clone();
        zeros[HEADER_BYTES..].fill(0);
        assert_eq!(decode(&zeros, KIND, 7, 6), None);
        let mut flipped = good.clone();
        flipped[HEADER_BYTES + 5] ^= 1;
        assert_eq!(decode(&flipped, KIND, 7, 6), None);
        // Another kind's file of the same key: its magic differs.
        for magic in [b"vkaotst1", b"vkaoref4"] {
            let mut old = magic.to_vec();
            old.extend_from_slice(&good[8..]);
            assert_eq!(decode(&old, KIND, 7, 6), None);
        }
        // A checksum that matches a body out of range is still refused: a k_A above 1, a
        // bent normal or a normal of length 2.
        let two = [0.0, 2.0, 0.0];
        let pair = |k: [f32; 2], bent: [[f32; 3]; 2], normal: [[f32; 3]; 2]| Entry {
            k: k.to_vec(),
            bent: bent.to_vec(),
            normal: normal.to_vec(),
        };
        for bad in [
            pair([0.5, 2.0], [up, up], [up, up]),
            pair([0.5, 0.5], [up, two], [up, up]),
            pair([0.5, 0.5], [up, up], [two, up]),
        ] {
            assert_eq!(decode(&encode_entry(&bad), KIND, 7, 2), None, "{bad:?}");
        }
    }
}
