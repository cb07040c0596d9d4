//! Link lines for the `shaderc` crate on distributions that split shaderc from glslang.
//!
//! Debian 12's `libshaderc_combined.a` does not contain glslang and SPIRV-Tools, so linking
//! `shaderc` with `prefer-static-linking` leaves their symbols undefined. A package's own
//! build script cannot add link arguments to itself; a build-dependency's build script can,
//! because its `rustc-link-lib` lines reach every artifact that depends on it, vkao's
//! `build.rs` included. This crate has no code: its build script is the whole point.
