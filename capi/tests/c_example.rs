//! The C API from C: `examples/c/depth_ao.c`, built here with the system C compiler against
//! libvkao_c, creates its own instance (validation and synchronization validation on) and
//! device, uploads a depth buffer and records vkao's gtao into its own command buffer. Its
//! AO must be vkao's own frame of the same depth, bit for bit, with no validation message.
//! The header also compiles as C11 and C++17 with every warning an error, its structures
//! have the library's sizes in both, and in C++ its fields hold typed enumerations.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use vkao::settings::AoSettings;

use vkao::headless::Frame;
use vkao::headless::Scene;
use vkao::settings::FrameSettings;
use vkao::vk::{Context, ContextOptions};
use vkao::Method;

/// The repository root (this crate is `capi/` in it).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// A command running `program`, which links libvkao_c, with [`library_dir`]'s library: the
/// loader path cargo sets for tests may hold an older libvkao_c.so of another build, and
/// it would win over the program's rpath.
fn linked(program: &Path) -> Command {
    let mut command = Command::new(program);
    command.env("LD_LIBRARY_PATH", library_dir());
    command
}

/// The folder of a libvkao_c.so built from this source tree. `cargo test` builds no shared
/// library (only the rlib the tests link), so the test builds it, with the cargo that runs
/// it, into a target folder of its own beside the running build's (a cargo on the running
/// build's own folder would wait for that build's lock); once built and up to date, that
/// costs a second.
fn library_dir() -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        // The test runs from `target/<profile>/deps`.
        let exe = std::env::current_exe().unwrap();
        let target = exe.ancestors().nth(3).unwrap().to_path_buf();
        let own = target.join("capi-test");
        let output = Command::new(env!("CARGO"))
            .args([
                "build",
                "--quiet",
                "-p",
                "vkao-capi",
                "--lib",
                "--target-dir",
            ])
            .arg(&own)
            .current_dir(root())
            .output()
            .expect("cargo runs");
        assert!(
            output.status.success(),
            "building libvkao_c failed:\n{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let dir = own.join("debug");
        assert!(
            dir.join("libvkao_c.so").is_file(),
            "no libvkao_c.so in {dir:?}"
        );
        dir
    })
    .clone()
}

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vkao-capi-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Compiles C (or C++) sources with `flags`, linking the shared library (which brings its
/// own dependencies); returns the binary.
fn compile(compiler: &str, flags: &[&str], sources: &[PathBuf], out: &Path) -> PathBuf {
    let mut command = Command::new(compiler);
    command
        .args(flags)
        .args(["-Wall", "-Wextra", "-Werror", "-I"])
        .arg(root().join("include"))
        .args(sources)
        .arg("-L")
        .arg(library_dir())
        .arg(format!("-Wl,-rpath,{}", library_dir().display()))
        .args(["-lvkao_c", "-lvulkan", "-lm", "-o"])
        .arg(out);
    let output = command.output().expect("the system C compiler runs");
    assert!(
        output.status.success(),
        "{compiler} failed:\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    out.to_path_buf()
}

fn floats_to_file(path: &Path, values: &[f32]) {
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_ne_bytes()).collect();
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn the_header_compiles_as_c11_and_cpp17_and_matches_the_library() {
    let dir = scratch("layout");
    let header = root().join("include/vkao.h");
    let syntax = Command::new("c++")
        .args([
            "-std=c++17",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-fsyntax-only",
            "-x",
            "c++",
        ])
        .arg(&header)
        .output()
        .unwrap();
    assert!(
        syntax.status.success(),
        "{}",
        String::from_utf8_lossy(&syntax.stderr)
    );
    // The sizes, with the C types and with the C++ ones (enumerations for uint32_t).
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/layout.c");
    for (compiler, flags, name) in [
        ("cc", &["-std=c11"][..], "layout-c"),
        ("c++", &["-std=c++17", "-x", "c++"][..], "layout-cpp"),
    ] {
        let layout = compile(
            compiler,
            flags,
            std::slice::from_ref(&source),
            &dir.join(name),
        );
        let run = linked(&layout).output().unwrap();
        let stdout = String::from_utf8_lossy(&run.stdout);
        assert!(run.status.success(), "{name}: {stdout}");
        assert_eq!(stdout.trim(), "0 mismatches", "{name}");
    }
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/enums.cpp");
    let enums = compile("c++", &["-std=c++17"], &[source], &dir.join("enums"));
    let run = linked(&enums).output().unwrap();
    assert_eq!(String::from_utf8_lossy(&run.stdout).trim(), "defaults");
    assert!(run.status.success());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_c_example_gives_vkaos_own_frame_of_the_same_scene() {
    let dir = scratch("example");
    let scene = Scene::builtin("boxes").unwrap();
    let view = scene.default_view;
    assert!(!view.projection.reverse_z, "the example renders standard Z");
    let settings = FrameSettings::new(48, 32, view.camera, view.projection);
    // vkao's own frame of the boxes: its prepass and gtao with the C API's default settings
    // (the medium preset) and the scene's radius.
    let ctx = Context::new(&ContextOptions {
        device_filter: std::env::var("VKAO_DEVICE").ok(),
        validate: true,
        echo_validation: true,
    })
    .unwrap();
    let ao = AoSettings {
        methods: vec![Method::Gtao],
        radius: view.radius,
        ..AoSettings::default()
    };
    let mut frame = Frame::new(&ctx, &scene.mesh, settings, ao).unwrap();
    let expected = frame.render().unwrap().ao[0].1.clone();
    let log = ctx.validation().unwrap();
    assert_eq!((log.warnings(), log.errors()), (0, 0));

    // The same scene for the C host: vkao's prepass vertex shader, the vertices relative to
    // the eye and the view-projection, as vkao's own frame draws them.
    let file = |name: &str| dir.join(name);
    let positions: Vec<f32> = scene
        .mesh
        .positions_relative_to(view.camera.eye)
        .into_iter()
        .flatten()
        .collect();
    floats_to_file(&file("vertices.f32"), &positions);
    let indices: Vec<u8> = scene
        .mesh
        .triangles
        .iter()
        .flatten()
        .flat_map(|i| i.to_ne_bytes())
        .collect();
    std::fs::write(file("indices.u32"), indices).unwrap();
    std::fs::write(file("prepass.spv"), vkao::shaders::PREPASS_VERT).unwrap();
    let view_projection = settings.render_matrix() * view.camera.view_rotation();
    floats_to_file(
        &file("view_projection.f32"),
        &view_projection.as_mat4().to_cols_array(),
    );
    floats_to_file(
        &file("projection.f32"),
        &settings.render_matrix().as_mat4().to_cols_array(),
    );
    let source = root().join("examples/c/depth_ao.c");
    let binary = compile("cc", &["-std=c11", "-O1"], &[source], &dir.join("depth_ao"));
    let run = linked(&binary)
        .args([
            file("vertices.f32"),
            file("indices.u32"),
            file("prepass.spv"),
            file("view_projection.f32"),
            file("projection.f32"),
        ])
        .args(["48", "32"])
        .arg(view.radius.to_string())
        .arg(file("ao.f32"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stdout}{stderr}");
    assert!(
        stdout.contains("validation: 0 messages"),
        "{stdout}{stderr}"
    );
    // It queries its memory before creating its object: gtao with the one-pass denoise,
    // 10 bytes a pixel of the depth image (R32F linear depth, R16F AO, RG16F weights; no
    // blur temporary, which gtao's weighted denoise does not read).
    let extent = settings.render_extent();
    let needed = 10 * u64::from(extent.width) * u64::from(extent.height);
    assert!(
        stdout.contains(&format!("device memory needed: {needed} bytes")),
        "{stdout}{stderr}"
    );
    // Image by image (the example checks that they sum to the total).
    let pixels = u64::from(extent.width) * u64::from(extent.height);
    for (image, bytes) in [("linear depth", 4), ("ao", 2), ("weights", 4)] {
        let line = format!("  {image}: {} bytes", bytes * pixels);
        assert!(stdout.contains(&line), "{line}: {stdout}{stderr}");
    }
    // The example prepares its settings, then checks that its frame compiled nothing.
    assert!(stdout.contains(", none in the frame"), "{stdout}{stderr}");
    for pass in ["linear_depth", "gtao", "gtao.denoise", "output"] {
        assert!(stdout.contains(&format!(": {pass}: ")), "{pass}: {stdout}");
    }
    let got: Vec<f32> = std::fs::read(file("ao.f32"))
        .unwrap()
        .chunks_exact(4)
        .map(|b| f32::from_ne_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    assert_eq!(got, expected, "the C host's AO is vkao's own frame");
    assert!(got.iter().any(|&k| k < 0.9), "the boxes occlude");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs `command`, failing the test with its output unless it succeeds; returns its stdout.
fn succeeds(what: &str, command: &mut Command) -> String {
    let output = command.output().unwrap_or_else(|e| panic!("{what}: {e}"));
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(
        output.status.success(),
        "{what}:\n{stdout}{}",
        String::from_utf8_lossy(&output.stderr)
    );
    stdout
}

#[test]
fn the_installed_package_serves_cmake_and_pkg_config() {
    // Installed as an engine installs it, from the library this tree builds.
    let dir = scratch("package");
    let prefix = dir.join("prefix");
    succeeds(
        "scripts/install-c",
        Command::new(root().join("scripts/install-c"))
            .arg(&prefix)
            .arg(library_dir()),
    );
    for file in [
        "include/vkao.h",
        "lib/libvkao_c.a",
        "lib/libvkao_c.so",
        "lib/pkgconfig/vkao.pc",
        "lib/cmake/vkao/vkaoConfig.cmake",
        "lib/cmake/vkao/vkaoConfigVersion.cmake",
    ] {
        assert!(prefix.join(file).is_file(), "{file}");
    }
    // A C++ project that knows vkao only by find_package(vkao), against the shared and the
    // static library.
    let build = dir.join("build");
    succeeds(
        "cmake configure",
        Command::new("cmake")
            .arg("-S")
            .arg(root().join("examples/cpp-cmake"))
            .arg("-B")
            .arg(&build)
            .arg(format!("-DCMAKE_PREFIX_PATH={}", prefix.display())),
    );
    succeeds(
        "cmake build",
        Command::new("cmake").arg("--build").arg(&build),
    );
    for program in ["settings_check", "settings_check_static"] {
        let stdout = succeeds(
            program,
            Command::new(build.join(program)).env("LD_LIBRARY_PATH", prefix.join("lib")),
        );
        assert_eq!(stdout.trim(), "vkao package ok", "{program}");
    }
    // A version the package is not is refused by find_package.
    let wrong = dir.join("wrong");
    std::fs::create_dir_all(&wrong).unwrap();
    std::fs::write(
        wrong.join("CMakeLists.txt"),
        "cmake_minimum_required(VERSION 3.16)\nproject(w LANGUAGES C)\nfind_package(vkao 7.0 REQUIRED)\n",
    )
    .unwrap();
    let refused = Command::new("cmake")
        .arg("-S")
        .arg(&wrong)
        .arg("-B")
        .arg(wrong.join("build"))
        .arg(format!("-DCMAKE_PREFIX_PATH={}", prefix.display()))
        .output()
        .unwrap();
    assert!(!refused.status.success());
    // pkg-config gives the flags a plain C build needs.
    let flags = succeeds(
        "pkg-config",
        Command::new("pkg-config")
            .args(["--cflags", "--libs", "vkao"])
            .env("PKG_CONFIG_PATH", prefix.join("lib/pkgconfig")),
    );
    assert!(
        flags.contains(&format!("-I{}", prefix.join("include").display()))
            && flags.contains("-lvkao_c")
            && flags.contains("-lvulkan"),
        "{flags}"
    );
    let program = dir.join("pkg.c");
    std::fs::write(
        &program,
        "#include <vkao.h>\nint main(void) { VkaoSettings s; return vkao_settings_default(&s) == VKAO_SUCCESS ? 0 : 1; }\n",
    )
    .unwrap();
    let mut cc = Command::new("cc");
    cc.arg(&program)
        .arg("-o")
        .arg(dir.join("pkg"))
        .args(flags.split_whitespace());
    succeeds("cc with pkg-config's flags", &mut cc);
    succeeds(
        "the pkg-config build",
        Command::new(dir.join("pkg")).env("LD_LIBRARY_PATH", prefix.join("lib")),
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
