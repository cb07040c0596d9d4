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

/// The packages that hold shaderc and the archives it links against on Debian and Ubuntu.
const PACKAGES: &str = "libshaderc-dev glslang-dev spirv-tools";

/// Ends the build with one clear line, naming the packages, when the shaderc libraries are
/// not where the `shaderc-sys` build script looks on Linux (`SHADERC_LIB_DIR`, else the
/// system's library folders), or when Debian's combined archive is there without glslang's
/// (which would end the build in a page of undefined symbols at the link). Where shaderc is
/// missing altogether, `shaderc-sys`'s own build script usually fails first, with a panic
/// about cmake (it falls back to building shaderc from C++ source): the README's quick start
/// says what that means. `glslang_dirs` are the folders `main` takes glslang from.
fn check_shaderc_present(arch: &str, glslang_dirs: &[String]) {
    println!("cargo:rerun-if-env-changed=VULKAN_SDK");
    let linux = std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux");
    // A Vulkan SDK is searched by shaderc-sys itself.
    if !linux || std::env::var_os("VULKAN_SDK").is_some() {
        return;
    }
    let dirs: Vec<String> = match std::env::var("SHADERC_LIB_DIR") {
        Ok(dir) => vec![dir],
        Err(_) => vec![
            format!("/usr/lib/{arch}-linux-gnu"),
            "/usr/lib64".into(),
            "/usr/lib".into(),
            "/usr/local/lib".into(),
        ],
    };
    let in_any = |dirs: &[String], file: &str| {
        dirs.iter()
            .any(|d| !d.is_empty() && Path::new(d).join(file).exists())
    };
    let shared = in_any(&dirs, "libshaderc_shared.so") || in_any(&dirs, "libshaderc.so");
    let combined = in_any(&dirs, "libshaderc_combined.a");
    let missing = if !shared && !combined {
        "no libshaderc_combined.a or libshaderc_shared.so"
    } else if !shared
        && Path::new("/etc/debian_version").exists()
        && !in_any(glslang_dirs, "libglslang.a")
    {
        "libshaderc_combined.a without the libglslang.a it needs"
    } else {
        return;
    };
    eprintln!(
        "error: vkao compiles its shaders with shaderc and found {missing} in {}: install \
         them (Debian, Ubuntu: sudo apt-get install {PACKAGES}), or set SHADERC_LIB_DIR to \
         the folder that holds them",
        dirs.join(", ")
    );
    std::process::exit(1);
}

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
    check_shaderc_present(&arch, &candidates);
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
