//! Checks that the SPIR-V shipped in `spirv/` was built from the shaders in `glsl/` (and
//! `src/shader_constants.rs`) as they are, by their fingerprint (file contents, never file
//! times), and hands the commit being built to the crate. The SPIR-V itself is built by
//! `cargo run -p vkao-shader-build` (shaderc), so that a build of vkao needs no shader
//! compiler.

// The hasher alone is used here (fnv1a64 and f64 serve the library and the lab).
#[allow(dead_code)]
#[path = "src/vk/checksum.rs"]
mod checksum;
#[path = "src/shader_sources.rs"]
mod shader_sources;

use std::path::Path;

fn main() {
    embed_commit();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    println!("cargo:rerun-if-changed={}", root.join("glsl").display());
    println!("cargo:rerun-if-changed={}", root.join("spirv").display());
    println!("cargo:rerun-if-changed=src/shader_constants.rs");
    let sources = shader_sources::fingerprint(root).expect("glsl/ is readable");
    let recorded_path = root.join("spirv").join(shader_sources::FINGERPRINT_FILE);
    let recorded = std::fs::read_to_string(&recorded_path).unwrap_or_default();
    if recorded.trim() != sources {
        eprintln!(
            "error: the SPIR-V in spirv/ was built from other shader sources than glsl/ and \
             src/shader_constants.rs hold (theirs {sources}, spirv/ records `{}`): run \
             `cargo run -p vkao-shader-build` (needs libshaderc-dev glslang-dev spirv-tools) \
             and commit spirv/",
            recorded.trim()
        );
        std::process::exit(1);
    }
}

/// Hands the commit being built to the crate as `VKAO_COMMIT` (for the reports' run header),
/// when this is a git checkout with git at hand; otherwise the reports say `null`.
fn embed_commit() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // The git directory as git names it: `.git` itself, or in a worktree (where `.git` is a
    // file) the worktree's own folder, whose HEAD changes with each commit there.
    let git_dir = std::process::Command::new("git")
        .args(["rev-parse", "--git-dir", "--git-common-dir"])
        .current_dir(root)
        .output()
        .ok()
        .filter(|out| out.status.success())
        .and_then(|out| String::from_utf8(out.stdout).ok());
    for dir in git_dir.iter().flat_map(|dirs| dirs.lines()) {
        let dir = root.join(dir.trim());
        if dir.join("HEAD").is_file() {
            println!("cargo:rerun-if-changed={}", dir.join("HEAD").display());
            println!("cargo:rerun-if-changed={}", dir.join("refs").display());
        }
    }
    let commit = std::process::Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .current_dir(root)
        .output()
        .ok()
        .filter(|out| out.status.success())
        .and_then(|out| String::from_utf8(out.stdout).ok());
    if let Some(commit) = commit {
        println!("cargo:rustc-env=VKAO_COMMIT={}", commit.trim());
    }
}
