//! The fingerprint of the shaders' sources: what the SPIR-V shipped in `spirv/` was built
//! from. Shared by `build.rs`, which refuses to build against SPIR-V of other sources, and
//! `vkao-shader-build`, which writes it beside the SPIR-V (file contents, never file
//! times, which a clone scrambles). Not a module of the library: both include it by path,
//! with `src/vk/checksum.rs` as their `checksum` module.

use std::path::Path;

use crate::checksum::Fnv;

/// The file in `spirv/` that holds the fingerprint the SPIR-V was built from.
pub const FINGERPRINT_FILE: &str = "SOURCES.fnv1a64";

/// The extensions of `glsl/`'s shader sources: entry points and headers. Anything else
/// there (an editor's swap file, `.DS_Store`, a folder) is no source.
const SOURCE_EXTENSIONS: [&str; 4] = ["comp", "vert", "frag", "glsl"];

/// FNV-1a (64-bit) over every shader source of `glsl/` (sorted by name: its name, a NUL, its
/// text with CRLF line ends read as LF, so a checkout that converts them agrees, a NUL) and
/// then `src/shader_constants.rs`, under the crate root `root`; 16 hex digits.
pub fn fingerprint(root: &Path) -> std::io::Result<String> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(root.join("glsl"))? {
        let path = entry?.path();
        let source = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| SOURCE_EXTENSIONS.contains(&e));
        if source && path.is_file() {
            files.push(path);
        }
    }
    files.sort();
    files.push(root.join("src/shader_constants.rs"));
    let mut hash = Fnv::default();
    let mut eat = |bytes: &[u8]| hash.bytes(bytes);
    for path in &files {
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
        eat(name.unwrap_or_default().as_bytes());
        eat(&[0]);
        let bytes = std::fs::read(path)?;
        let mut previous = 0u8;
        for &b in &bytes {
            // A CR before LF is dropped: the LF stands for the line end.
            if previous == b'\r' && b != b'\n' {
                eat(b"\r");
            }
            if b != b'\r' {
                eat(&[b]);
            }
            previous = b;
        }
        if previous == b'\r' {
            eat(b"\r");
        }
        eat(&[0]);
    }
    Ok(format!("{:016x}", hash.0))
}
