//! Emits the static archives that complete Debian's `libshaderc_combined.a`.

use std::path::Path;

/// The archives glslang and SPIRV-Tools ship on Debian 12, in link order (users first).
const ARCHIVES: &[&str] = &[
    "glslang",
    "MachineIndependent",
    "OSDependent",
    "GenericCodeGen",
    "OGLCompiler",
    "SPIRV",
    "SPIRV-Tools-opt",
    "SPIRV-Tools",
];

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=SHADERC_LIB_DIR");
    let arch = std::env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_else(|_| "x86_64".into());
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let candidates = [
        std::env::var("SHADERC_LIB_DIR").unwrap_or_default(),
        format!("/usr/lib/{arch}-linux-gnu"),
        "/usr/lib".to_string(),
        "/usr/local/lib".to_string(),
    ];
    let Some(dir) = candidates
        .iter()
        .find(|dir| !dir.is_empty() && Path::new(dir).join("libglslang.a").exists())
    else {
        // No split glslang: shaderc-sys finds a truly combined library by itself.
        return;
    };
    println!("cargo:rustc-link-search=native={dir}");
    for archive in ARCHIVES {
        if Path::new(dir).join(format!("lib{archive}.a")).exists() {
            println!("cargo:rustc-link-lib=static={archive}");
        }
    }
    if os == "macos" {
        println!("cargo:rustc-link-lib=dylib=c++");
    } else {
        println!("cargo:rustc-link-lib=dylib=stdc++");
    }
}
