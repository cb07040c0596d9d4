//! The `vkao` binary: every bad input ends with exit status 2, exactly one `error:` line and
//! no output files; a good run writes depth.exr, depth.png and report.json with validation
//! on and no validation message.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use vkao::Method;
use vkao_lab::timing::op_count::{instrument, instrument_with, OpClass};

/// The library's methods, every one of which a run without `--method` computes.
const METHODS: usize = Method::ALL.len();

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vkao-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The lines of `stderr` that are warnings.
fn warning_lines(stderr: &str) -> Vec<&str> {
    stderr
        .lines()
        .filter(|l| l.starts_with("warning:"))
        .collect()
}

/// A JSON file the command wrote.
fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn vkao(args: &[&str]) -> Output {
    vkao_with_env(args, &[])
}

fn vkao_with_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let cache = std::env::temp_dir().join(format!("vkao-cli-cache-{}", std::process::id()));
    Command::new(env!("CARGO_BIN_EXE_vkao"))
        .args(args)
        .env_remove("VKAO_DEVICE")
        .env("VKAO_CACHE_DIR", cache)
        .envs(env.iter().copied())
        .output()
        .expect("the vkao binary runs")
}

/// Checks that a run with `--validate` succeeded and that the layer delivered no message;
/// returns its stdout. `context` prefixes the failure messages.
fn assert_clean_success(context: &str, output: &Output) -> String {
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{context}{stdout}{stderr}");
    assert!(
        stderr.contains("validation: 0 warnings, 0 errors"),
        "{context}{stderr}"
    );
    stdout
}

/// Runs `vkao render ARGS --out DIR` and checks the error contract; returns the error line.
fn expect_error(tag: &str, args: &[&str]) -> String {
    expect_error_with_env(tag, args, &[])
}

fn expect_error_with_env(tag: &str, args: &[&str], env: &[(&str, &str)]) -> String {
    let dir = temp_dir(tag);
    let out = dir.join("out");
    let mut all = vec!["render", "--validate"];
    all.extend_from_slice(args);
    // Small images, unless the case is about the size.
    for (flag, value) in [("--width", "16"), ("--height", "12")] {
        if !args.contains(&flag) {
            all.extend_from_slice(&[flag, value]);
        }
    }
    all.extend_from_slice(&["--out", out.to_str().unwrap()]);
    let output = vkao_with_env(&all, env);
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(2), "{tag}: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{tag}: expected one line, got {stderr:?}");
    assert!(lines[0].starts_with("error: "), "{tag}: {stderr:?}");
    assert!(!stderr.contains("panicked"), "{tag}: {stderr:?}");
    assert!(!out.exists(), "{tag}: output folder was created");
    std::fs::remove_dir_all(&dir).unwrap();
    lines[0].to_string()
}

fn write_obj(tag: &str, content: &str) -> (PathBuf, String) {
    let dir = temp_dir(&format!("obj-{tag}"));
    let path = dir.join(format!("{tag}.obj"));
    std::fs::write(&path, content).unwrap();
    let text = path.to_str().unwrap().to_string();
    (dir, text)
}

#[test]
fn a_radius_the_scene_chose_is_not_reported_as_a_flag() {
    let (dir, scene) = write_obj(
        "vast",
        "v -1e20 0 -1e20\nv 1e20 0 -1e20\nv 1e20 0 1e20\nf 1 2 3\n",
    );
    let line = expect_error("vast-default", &["--scene", &scene]);
    assert_eq!(
        line,
        format!(
            "error: invalid scene {scene}: its size makes the default radius 2.121e19, beyond \
             what 32-bit floats can square in the kernels (at most 1e18); scale the scene \
             towards 1"
        )
    );
    // Given, the radius is named as the flag it came from.
    let line = expect_error("vast-given", &["--scene", &scene, "--radius", "1e19"]);
    assert!(
        line.starts_with("error: invalid radius: --radius 1e19 is beyond"),
        "{line}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_garbage_driver_manifest_reads_as_no_driver_not_as_host_memory() {
    let dir = temp_dir("garbage-icd-manifest");
    let manifest = dir.join("icd.json");
    // Debian 12's loader (1.3.239) returns VK_ERROR_OUT_OF_HOST_MEMORY for a manifest that
    // is not JSON.
    std::fs::write(&manifest, "garbage{").unwrap();
    let manifest = manifest.to_str().unwrap();
    let line = expect_error_with_env("garbage-icd", &[], &[("VK_ICD_FILENAMES", manifest)]);
    assert!(
        line.starts_with("error: no Vulkan driver could be loaded (vkCreateInstance: "),
        "{line}"
    );
    assert!(line.contains("VK_ICD_FILENAMES"), "{line}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn each_rejected_obj_names_the_file_and_the_problem() {
    let cases = [
        (
            "malformed",
            "# header\nv 0 0 0\nv 1 2 oops\nf 1 2 3\n",
            ": line 3: malformed vertex position",
        ),
        ("empty", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no triangles"),
        (
            "nan",
            "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
            "non-finite",
        ),
        (
            "infinite",
            "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n",
            "non-finite",
        ),
        (
            "range",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n",
            "vertex that does not exist",
        ),
    ];
    for (tag, content, expected) in cases {
        let (dir, path) = write_obj(tag, content);
        let line = expect_error(tag, &["--scene", &path]);
        assert!(line.contains(&path), "{tag}: {line}");
        assert!(line.contains(expected), "{tag}: {line}");
        std::fs::remove_dir_all(dir).unwrap();
    }
    // A binary file that is not an OBJ at all.
    let dir = temp_dir("obj-binary");
    let binary = dir.join("binary.obj");
    std::fs::write(&binary, (0..=255u8).cycle().take(4096).collect::<Vec<u8>>()).unwrap();
    let line = expect_error("binary", &["--scene", binary.to_str().unwrap()]);
    assert!(line.contains("binary.obj"), "{line}");
    std::fs::remove_dir_all(dir).unwrap();
    let line = expect_error("missing", &["--scene", "/no/such/scene.obj"]);
    assert!(
        line.contains("/no/such/scene.obj") && line.contains("no such file"),
        "{line}"
    );
}

/// Runs vkao like [`vkao_with_env`], but fails the test instead of waiting beyond `limit`
/// (a run that blocks on a FIFO or reads a device without end must not hang the suite).
fn vkao_within(args: &[&str], env: &[(&str, &str)], limit: std::time::Duration) -> Output {
    let cache = std::env::temp_dir().join(format!("vkao-cli-cache-{}", std::process::id()));
    let mut child = Command::new(env!("CARGO_BIN_EXE_vkao"))
        .args(args)
        .env_remove("VKAO_DEVICE")
        .env("VKAO_CACHE_DIR", cache)
        .envs(env.iter().copied())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the vkao binary runs");
    let started = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > limit {
            let _ = child.kill();
            let output = child.wait_with_output().unwrap();
            panic!(
                "vkao {args:?} still running after {limit:?}: {}",
                String::from_utf8_lossy(&output.stderr)
            );
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    child.wait_with_output().unwrap()
}

fn mkfifo(path: &Path) {
    let made = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(made.success(), "mkfifo {}", path.display());
}

#[test]
fn a_scene_that_is_not_a_regular_file_is_refused_at_once() {
    let dir = temp_dir("scene-kinds");
    let fifo = dir.join("scene.obj");
    mkfifo(&fifo);
    let folder = dir.join("folder.obj");
    std::fs::create_dir(&folder).unwrap();
    let out = dir.join("out");
    for (scene, expected) in [
        (fifo.to_str().unwrap(), "a FIFO, not a regular file"),
        ("/dev/zero", "a character device, not a regular file"),
        (folder.to_str().unwrap(), "a directory, not a regular file"),
    ] {
        let output = vkao_within(
            &[
                "render",
                "--scene",
                scene,
                "--method",
                "none",
                "--out",
                out.to_str().unwrap(),
            ],
            &[],
            std::time::Duration::from_secs(60),
        );
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{scene}: {stderr}");
        assert_eq!(
            stderr,
            format!("error: cannot load scene {scene}: {expected}\n"),
            "{scene}"
        );
        assert!(!out.exists(), "{scene}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn material_libraries_an_obj_names_are_never_opened() {
    // Each of these would block (a FIFO without a writer) or feed the reader without end
    // (/dev/zero) if opened; the triangle renders as if the line were absent.
    let dir = temp_dir("mtllib");
    let fifo = dir.join("materials.mtl");
    mkfifo(&fifo);
    for (tag, library) in [("zero", "/dev/zero"), ("fifo", "materials.mtl")] {
        let scene = dir.join(format!("{tag}.obj"));
        std::fs::write(
            &scene,
            format!(
                "mtllib {library}\nmtllib {}\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl wood\nf 1 2 3\n",
                fifo.display()
            ),
        )
        .unwrap();
        let out = dir.join(format!("out-{tag}"));
        let output = vkao_within(
            &[
                "render",
                "--scene",
                scene.to_str().unwrap(),
                "--width",
                "16",
                "--height",
                "12",
                "--method",
                "none",
                "--out",
                out.to_str().unwrap(),
            ],
            &[],
            std::time::Duration::from_secs(120),
        );
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(output.status.success(), "{tag}: {stderr}");
        assert_eq!(stderr, "", "{tag}");
        let report = read_json(&out.join("report.json"));
        assert_eq!(report["scene"]["triangles"], 1, "{tag}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A 12 x 8 render of the corner's reference into `out`: a cheap run that fills and reads
/// the reference cache.
fn cached_reference_render(out: &Path) -> Vec<&str> {
    vec![
        "render",
        "--scene",
        "builtin:corner",
        "--width",
        "12",
        "--height",
        "8",
        "--method",
        "reference",
        "--spp",
        "16",
        "--out",
        out.to_str().unwrap(),
    ]
}

#[test]
fn a_fifo_in_the_reference_cache_is_a_miss_not_a_hang() {
    let dir = temp_dir("cache-fifo");
    let cache = dir.join("cache");
    let out = dir.join("out");
    let args = cached_reference_render(&out);
    let env = [("VKAO_CACHE_DIR", cache.to_str().unwrap())];
    let limit = std::time::Duration::from_secs(120);
    let first = vkao_within(&args, &env, limit);
    assert!(first.status.success(), "{first:?}");
    let entries: Vec<PathBuf> = std::fs::read_dir(&cache)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(entries.len(), 1, "{entries:?}");
    let (entry, computed) = (&entries[0], std::fs::read(&entries[0]).unwrap());
    std::fs::remove_file(entry).unwrap();
    mkfifo(entry);
    let second = vkao_within(&args, &env, limit);
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert!(second.status.success(), "{stderr}");
    assert_eq!(
        read_json(&out.join("report.json"))["reference"]["from_cache"],
        false
    );
    // The FIFO was replaced by the recomputed entry, identical to the first.
    assert!(entry.is_file());
    assert_eq!(std::fs::read(entry).unwrap(), computed);
    let third = vkao_within(&args, &env, limit);
    assert!(third.status.success());
    assert_eq!(
        read_json(&out.join("report.json"))["reference"]["from_cache"],
        true
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Runs the cached reference render into `out` with the cache at `cache`; returns its AO
/// EXR's bytes and whether the reference came from the cache.
fn reference_with_cache(out: &Path, cache: &Path) -> (Vec<u8>, bool) {
    let output = vkao_with_env(
        &cached_reference_render(out),
        &[("VKAO_CACHE_DIR", cache.to_str().unwrap())],
    );
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let from_cache = read_json(&out.join("report.json"))["reference"]["from_cache"] == true;
    (
        std::fs::read(out.join("ao-reference.exr")).unwrap(),
        from_cache,
    )
}

#[test]
fn the_reference_cache_never_corrupts_a_result_or_a_users_file() {
    let dir = temp_dir("cache-hostile");
    let cache = dir.join("cache");
    let out = dir.join("out");
    let (computed, from_cache) = reference_with_cache(&out, &cache);
    assert!(!from_cache);
    let entry = std::fs::read_dir(&cache)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let stored = std::fs::read(&entry).unwrap();

    // The entry a symlink to a user's file: the file is never written; the link is replaced
    // by a real entry.
    let user = dir.join("notes.txt");
    std::fs::write(&user, "mine").unwrap();
    std::fs::remove_file(&entry).unwrap();
    std::os::unix::fs::symlink(&user, &entry).unwrap();
    assert_eq!(
        reference_with_cache(&out, &cache),
        (computed.clone(), false)
    );
    assert_eq!(std::fs::read_to_string(&user).unwrap(), "mine");
    assert!(!entry.symlink_metadata().unwrap().file_type().is_symlink());
    assert_eq!(std::fs::read(&entry).unwrap(), stored);

    // A cache that cannot be written (its folder's path runs through a file): the run
    // computes the reference and succeeds.
    let unwritable = user.join("cache");
    assert_eq!(
        reference_with_cache(&out, &unwritable),
        (computed.clone(), false)
    );

    // Two runs at once on an empty cache: both give the image, the entry is whole and no
    // temporary is left.
    std::fs::remove_dir_all(&cache).unwrap();
    let outs = [dir.join("out-a"), dir.join("out-b")];
    let runs: Vec<_> = outs
        .iter()
        .map(|out| {
            let (out, cache) = (out.clone(), cache.clone());
            std::thread::spawn(move || reference_with_cache(&out, &cache).0)
        })
        .collect();
    for run in runs {
        assert_eq!(run.join().unwrap(), computed);
    }
    let names: Vec<PathBuf> = std::fs::read_dir(&cache)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(names, std::slice::from_ref(&entry));
    assert_eq!(std::fs::read(&entry).unwrap(), stored);
    assert_eq!(reference_with_cache(&out, &cache), (computed, true));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn each_invalid_argument_gives_its_error() {
    let cases: &[(&str, &[&str], &str)] = &[
        (
            "builtin",
            &["--scene", "builtin:nowhere"],
            "unknown built-in scene `nowhere`",
        ),
        (
            "eye-target",
            &["--eye", "1,2,3", "--target", "1,2,3"],
            "eye and target are the same",
        ),
        ("up", &["--eye", "0,5,0", "--target", "0,0,0"], "parallel"),
        ("eye-format", &["--eye", "1,2"], "--eye"),
        ("eye-nan", &["--eye", "1,nan,2"], "not a finite number"),
        (
            "width-zero",
            &["--width", "0"],
            "--width must be between 1 and",
        ),
        (
            "height-huge",
            &["--height", "1000000"],
            "--height must be between 1 and",
        ),
        ("width-text", &["--width", "wide"], "--width"),
        (
            "radius-negative",
            &["--radius", "-1"],
            "--radius must be positive",
        ),
        (
            "radius-zero",
            &["--radius", "0"],
            "--radius must be positive",
        ),
        ("near-zero", &["--near", "0"], "--near must be positive"),
        (
            "far-before-near",
            &["--near", "2", "--far", "1"],
            "--far must be greater than near",
        ),
        ("far-text", &["--far", "never"], "not a number or `inf`"),
        (
            "fov",
            &["--fov-y", "180"],
            "--fov-y must be between 0 and 180",
        ),
        (
            "method",
            &["--method", "ssao,magic"],
            "unknown method `magic`",
        ),
        (
            "method-none-combined",
            &["--method", "none,ssao"],
            "`none` (depth only) stands alone in --method",
        ),
        // A flag with a value that may start with `-` never takes the next flag for it.
        (
            "radius-missing",
            &["--radius"],
            "error: a value is required for '--radius <R>' but none was supplied",
        ),
        (
            "eye-missing",
            &["--eye"],
            "error: a value is required for '--eye <X,Y,Z>' but none was supplied",
        ),
        (
            "eye-negative",
            &["--eye", "-1,2"],
            "expected three comma-separated numbers",
        ),
        (
            "near-negative",
            &["--near", "-1e-3"],
            "--near must be positive",
        ),
        // Numbers in messages stay short; an eye whose distance overflows is named so.
        (
            "near-huge",
            &["--near", "1e300"],
            "error: the default far must be greater than near (1e300), got 200 (no --far was given)",
        ),
        (
            "eye-overflow",
            &["--eye", "1e300,0,0"],
            "error: invalid camera: eye and target are too far apart",
        ),
        ("method-empty", &["--method", ""], "error: invalid method: --method is empty"),
        // What 32-bit floats cannot hold, named by its flag with what to use instead.
        (
            "near-standard-z",
            &["--near", "1e-7"],
            "error: invalid near plane: standard Z with --near 1e-7 stores depth in steps of 1224% of the distance at 20.53 units (the farthest geometry) and loses geometry beyond 3.355 units; use --reverse-z, or a --near of 1.2e-3 or more",
        ),
        (
            "radius-f32",
            &["--radius", "1e19"],
            "error: invalid radius: --radius 1e19 is beyond what 32-bit floats can square",
        ),
        (
            "fov-narrow",
            &["--fov-y", "0.0001"],
            "error: invalid field of view: --fov-y 0.0001 over 12 pixels makes one 32-bit depth step",
        ),
        (
            "fov-vanishing",
            &["--fov-y", "1e-300"],
            "error: invalid field of view: --fov-y 1e-300 over 12 pixels makes one 32-bit depth \
             step 1.68e298 pixels wide",
        ),
        (
            "power-vanishing",
            &["--power", "1e-300"],
            "error: --power must be between 0.0625 and 16 (1: off), got 1e-300",
        ),
        (
            "thickness-vanishing",
            &["--thickness", "1e-300"],
            "error: --thickness must be positive (at least 1.2e-38, a normal 32-bit float), or \
             infinite (`inf`), got 1e-300",
        ),
        ("unknown-flag", &["--colour"], "--colour"),
        // Library setting errors, named by their flags.
        (
            "blur-radius",
            &["--blur-radius", "99"],
            "--blur-radius must be between 0 and 32",
        ),
        (
            "steps",
            &["--steps", "0"],
            "--steps must be between 1 and 64",
        ),
        (
            "workgroup",
            &["--workgroup", "0"],
            "--workgroup must be a side of 1 to",
        ),
        ("bias", &["--bias", "61"], "--bias must be between 0 and 60"),
        (
            "resolution",
            &["--resolution", "quarter"],
            "`quarter` is not `full` or `half`",
        ),
        (
            "half-given-normals",
            &["--resolution", "half", "--normals", "geometric"],
            "--resolution must be `full` with given normals",
        ),
        // The artistic controls.
        ("power", &["--power", "0"], "--power must be between 0.0625 and 16"),
        (
            "power-nan",
            &["--power", "NaN"],
            "--power must be between 0.0625 and 16",
        ),
        (
            "intensity",
            &["--intensity", "-1"],
            "--intensity must be between 0 and 8",
        ),
        (
            "fade-order",
            &["--fade", "5,2"],
            "--fade must be two finite distances 0 <= near < far, got 5,2",
        ),
        (
            "fade-one",
            &["--fade", "5"],
            "expected two comma-separated distances NEAR,FAR",
        ),
        (
            "off-centre-one",
            &["--off-centre", "0.5"],
            "expected two comma-separated NDC coordinates X,Y",
        ),
        (
            "off-centre-nan",
            &["--off-centre", "0.5,nan"],
            "`nan` is not a finite number",
        ),
        (
            "blur-sharpness",
            &["--blur-sharpness", "100"],
            "--blur-sharpness must be between 0 and 64",
        ),
        (
            "depth-reads",
            &["--direct-fetch", "--shared-tile"],
            "cannot be used with",
        ),
        (
            "device",
            &["--device", "no-such-gpu-anywhere"],
            "no Vulkan device found whose name contains",
        ),
        // Extreme numbers print short.
        (
            "near-tiny",
            &["--near", "1e-300"],
            "stores depth in steps of 1.2e294 times the distance at 20.53 units",
        ),
        // A negative number for an unsigned flag names the flag, not an unexpected `-1`.
        (
            "temporal-negative",
            &["--temporal", "-1"],
            "invalid value '-1' for '--temporal <N>': it takes a count, which cannot be negative",
        ),
        (
            "frames-negative",
            &["--frames", "-2"],
            "invalid value '-2' for '--frames <N>'",
        ),
    ];
    for (tag, args, expected) in cases {
        let line = expect_error(tag, args);
        assert!(line.contains(expected), "{tag}: {line}");
    }
}

#[test]
fn other_commands_name_a_missing_flag_and_a_repeated_size_in_one_line() {
    let dir = temp_dir("command-messages");
    let out = dir.join("out");
    let out = out.to_str().unwrap();
    for (args, expected) in [
        (
            &["bench", "--fail-above", "1.1", "--out", out][..],
            "error: the following required arguments were not provided: --baseline <OLD.json>",
        ),
        (
            &["timing", "--sizes", "16x9,8x8,16x9", "--out", out][..],
            "error: invalid value '16x9,8x8,16x9' for '--sizes <WxH,...>': 16x9 is given twice",
        ),
    ] {
        let output = vkao(args);
        assert_eq!(output.status.code(), Some(2), "{args:?}");
        assert_eq!(
            String::from_utf8_lossy(&output.stderr),
            format!("{expected}\n")
        );
        assert!(!Path::new(out).exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_frame_of_a_camera_path_passes_the_checks_a_single_view_gets() {
    // An infinite far plane through a narrow field of view: the first view is fine, but
    // the dolly backs the camera away until a depth step spans pixels, which a single view
    // of that camera would be refused for. Refused before the first frame renders, naming
    // the frame; the frame before it warns, also naming itself.
    let dir = temp_dir("path-checks");
    for command in ["render", "bench"] {
        let out = dir.join(command);
        let mut args = vec![
            command,
            "--far",
            "inf",
            "--fov-y",
            "0.5",
            "--path",
            "dolly:-700",
            "--frames",
            "4",
            "--width",
            "64",
            "--height",
            "36",
            "--out",
            out.to_str().unwrap(),
        ];
        if command == "render" {
            args.extend(["--method", "hbao,gtao"]);
        }
        let output = vkao(&args);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{command}: {stderr}");
        let lines: Vec<&str> = stderr.lines().collect();
        assert!(
            lines
                .iter()
                .any(|l| l.starts_with("warning: frame 1 of 4 of the path: --fov-y 0.5 ")),
            "{command}: {stderr}"
        );
        let last = lines.last().unwrap();
        assert!(
            last.starts_with("error: frame 2 of 4 of the path: invalid field of view: --fov-y 0.5"),
            "{command}: {stderr}"
        );
        assert!(!out.exists(), "{command}: nothing was written");
    }
    // The camera of frame 2 alone is refused the same way.
    let output = vkao(&[
        "render",
        "--far",
        "inf",
        "--fov-y",
        "0.5",
        "--eye=219.058,461.872,1314.849",
        "--target=-0.5,0.8,-2.5",
        "--width",
        "64",
        "--height",
        "36",
        "--out",
        dir.join("single").to_str().unwrap(),
    ]);
    assert_eq!(output.status.code(), Some(2), "{output:?}");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("6.98 pixels wide at 1419.44 units"),
        "the same figures as the path's frame 2: {stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_path_warning_is_printed_once_whatever_its_figures_in_later_frames() {
    let (_, obj) = write_obj("path-warning", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    let dir = temp_dir("path-warning-out");
    let output = vkao(&[
        "render",
        "--scene",
        &obj,
        "--width",
        "32",
        "--height",
        "18",
        "--method",
        "gtao",
        "--near",
        "1e-4",
        "--path",
        "dolly:0.45",
        "--frames",
        "12",
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    let warnings = warning_lines(&stderr);
    // Frame 6's depth-step warning (its figures are not the first view's), then the first
    // view's own; frames 7 to 11, which each printed the same warning with other figures,
    // print nothing.
    assert_eq!(warnings.len(), 2, "{stderr}");
    assert!(
        warnings[0].starts_with("warning: frame 6 of 12 of the path: standard Z with --near"),
        "{stderr}"
    );
    assert!(
        warnings[1].starts_with("warning: standard Z with --near 1e-4 stores depth in steps"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_obj_is_held_to_the_geometry_budget_before_it_is_parsed() {
    // A square: 4 vertex lines and one face of 4 corners (2 triangles), 160 + 8 + 24 bytes
    // of each and the file's own 44 bytes: 764 bytes.
    let (_, obj) = write_obj(
        "obj-budget",
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n",
    );
    let dir = temp_dir("obj-budget-out");
    let render = |gib: &str| {
        vkao(&[
            "render",
            "--scene",
            &obj,
            "--width",
            "16",
            "--height",
            "12",
            "--method",
            "gtao",
            "--max-scene-gib",
            gib,
            "--out",
            dir.join(gib).to_str().unwrap(),
        ])
    };
    let refused = render("6e-7");
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{stderr}");
    assert_eq!(
        stderr.trim_end(),
        format!(
            "error: cannot load scene {obj}: its vertices and faces would take more than the \
             6.00e-7 GiB --max-scene-gib allows a scene's geometry"
        )
    );
    // Smaller than the file itself: refused before it is read.
    let tiny = render("1e-8");
    assert!(String::from_utf8_lossy(&tiny.stderr).contains("its vertices and faces"));
    let accepted = render("1e-6");
    assert!(accepted.status.success(), "{accepted:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn checks_that_need_no_scene_come_before_the_scene_is_read() {
    // The scene does not exist, so any error about it would show the checks came after.
    let dir = temp_dir("before-scene");
    let dangling = dir.join("dangling");
    std::os::unix::fs::symlink(dir.join("gone/away"), &dangling).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, b"x").unwrap();
    let cameras = dir.join("cameras.txt");
    std::fs::write(&cameras, "0,1,5 0,nan,0\n").unwrap();
    let path = format!("file:{}", cameras.display());
    let missing = dir.join("missing.obj");
    let scene = missing.to_str().unwrap();
    let out = dir.join("out");
    let out = out.to_str().unwrap();
    let cases: Vec<(Vec<&str>, String)> =
        vec![
        (
            vec!["render", "--scene", scene, "--out", dangling.to_str().unwrap()],
            format!(
                "error: cannot create output folder {}: it is a symbolic link to {}, which does \
                 not exist",
                dangling.display(),
                dir.join("gone/away").display()
            ),
        ),
        (
            vec!["bench", "--scene", scene, "--out", file.to_str().unwrap()],
            format!(
                "error: cannot create output folder {}: a file of that name exists and is not a \
                 folder",
                file.display()
            ),
        ),
        (
            vec!["render", "--scene", scene, "--radius", "-1", "--out", out],
            "error: --radius must be positive and finite, got -1".to_string(),
        ),
        (
            vec!["timing", "--scene", scene, "--radius", "1e-30", "--out", out],
            "error: invalid radius: --radius 1e-30 is below what 32-bit floats can square in the \
             kernels; use at least 1e-18 (with a scene scaled towards 1)"
                .to_string(),
        ),
        (
            vec!["render", "--scene", scene, "--power", "99", "--out", out],
            "error: --power must be between 0.0625 and 16 (1: off), got 99".to_string(),
        ),
        (
            vec!["render", "--scene", scene, "--samples", "0", "--out", out],
            "error: --samples must be between 1 and 1024, got 0".to_string(),
        ),
        (
            vec!["render", "--scene", scene, "--path", &path, "--frames", "2", "--out", out],
            format!(
                "error: invalid path: {} line 1: takes a finite number, got `nan`",
                cameras.display()
            ),
        ),
    ];
    for (args, expected) in cases {
        let output = vkao(&args);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.trim_end(), expected, "{args:?}");
    }
    // A folder whose permission bits allow root but where nothing can be made (/proc): the
    // probe finds it before the scene is read.
    let output = vkao(&["render", "--scene", scene, "--out", "/proc/vkao-out"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.starts_with(
            "error: cannot create output folder /proc/vkao-out: /proc is not writable"
        ),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_output_folder_that_cannot_be_made_is_refused_before_any_work() {
    // A file, a path through a file, and a folder that cannot be written: each subcommand
    // names it in its one error line before it renders, traces or times anything (its
    // stdout holds no line of work).
    let dir = temp_dir("out-before-work");
    let file = dir.join("a-file");
    std::fs::write(&file, b"not a folder").unwrap();
    let locked = dir.join("locked");
    std::fs::create_dir(&locked).unwrap();
    let mut permissions = std::fs::metadata(&locked).unwrap().permissions();
    std::os::unix::fs::PermissionsExt::set_mode(&mut permissions, 0o500);
    std::fs::set_permissions(&locked, permissions).unwrap();
    // root may write anywhere: the locked folder then only counts where the mode binds.
    let mode_binds = std::fs::write(locked.join("probe"), b"").is_err();
    let mut outs = vec![
        (
            file.clone(),
            "a file of that name exists and is not a folder".to_string(),
        ),
        (
            file.join("inside"),
            format!("{} is not a folder", file.display()),
        ),
    ];
    if mode_binds {
        outs.push((
            locked.join("out"),
            format!("{} is not writable", locked.display()),
        ));
    }
    let small = ["--width", "16", "--height", "12"];
    for (out, why) in outs {
        let out_text = out.to_str().unwrap();
        let runs: Vec<Vec<&str>> = vec![
            [
                &["render", "--method", "gtao", "--reference", "--spp", "4"][..],
                &small,
            ]
            .concat(),
            [
                &["bench", "--frames", "1", "--warmup", "0", "--spp", "4"][..],
                &small,
            ]
            .concat(),
            vec![
                "timing", "--sizes", "16x12", "--frames", "1", "--warmup", "0",
            ],
            vec!["stress"],
        ];
        for mut args in runs {
            args.extend(["--out", out_text]);
            let output = vkao(&args);
            let stderr = String::from_utf8_lossy(&output.stderr);
            assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
            assert_eq!(
                stderr,
                format!("error: cannot create output folder {out_text}: {why}\n"),
                "{args:?}"
            );
            assert_eq!(String::from_utf8_lossy(&output.stdout), "", "{args:?}");
        }
    }
    let mut permissions = std::fs::metadata(&locked).unwrap().permissions();
    std::os::unix::fs::PermissionsExt::set_mode(&mut permissions, 0o700);
    std::fs::set_permissions(&locked, permissions).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_output_folder_that_cannot_be_made_is_a_clear_error() {
    let output = vkao(&[
        "render",
        "--scene",
        "builtin:plane",
        "--width",
        "8",
        "--height",
        "8",
        "--method",
        "none",
        "--out",
        "/dev/null/cannot/be/a/folder",
    ]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with("error: cannot create output folder /dev/null/cannot"),
        "{stderr}"
    );
    // A file where the folder should be is named as such.
    let output = vkao(&[
        "render",
        "--width",
        "8",
        "--height",
        "8",
        "--method",
        "none",
        "--out",
        "/dev/null",
    ]);
    assert_eq!(output.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&output.stderr),
        "error: cannot create output folder /dev/null: a file of that name exists and is not a folder\n"
    );
}

#[test]
fn stress_prints_every_row_passing() {
    let dir = temp_dir("stress");
    let out = dir.join("out");
    let output = vkao(&["stress", "--validate", "--out", out.to_str().unwrap()]);
    let stdout = assert_clean_success("", &output);
    let report = read_json(&out.join("stress.json"));
    assert_eq!(report["failed"], 0);
    assert!(report["device"]["name"]
        .as_str()
        .is_some_and(|n| !n.is_empty()));
    let rows: Vec<&str> = stdout
        .lines()
        .filter(|l| l.ends_with("pass") || l.ends_with("FAIL"))
        .collect();
    assert!(rows.len() > 100, "{stdout}");
    assert!(rows.iter().all(|l| l.ends_with("pass")), "{stdout}");
    assert!(
        stdout.contains(&format!(
            "{} rows, {} passed, 0 failed",
            rows.len(),
            rows.len()
        )),
        "{stdout}"
    );
    assert_eq!(report["rows"].as_array().unwrap().len(), rows.len());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn no_vulkan_driver_is_a_clear_error() {
    // The loader finds no driver manifest: as on a machine without mesa-vulkan-drivers.
    let no_driver = [
        ("VK_ICD_FILENAMES", "/nonexistent/icd.json"),
        ("VK_DRIVER_FILES", "/nonexistent/icd.json"),
    ];
    let line = expect_error_with_env("no-driver", &[], &no_driver);
    assert!(line.contains("no Vulkan device found"), "{line}");
    assert!(line.contains("mesa-vulkan-drivers"), "{line}");
}

fn read_exr(path: &Path) -> (u32, u32, Vec<f32>) {
    let image = image::open(path).unwrap().to_rgb32f();
    let values = image.pixels().map(|p| p.0[0]).collect();
    (image.width(), image.height(), values)
}

#[test]
fn render_writes_depth_and_a_report_in_every_convention() {
    // builtin:plane seen from its default camera: the upper rows are sky, unless the view
    // axis (18 degrees below the horizon) lands on the top row.
    for (tag, extra) in [
        ("standard", &[][..]),
        ("reversed-infinite", &["--reverse-z", "--far", "inf"][..]),
        ("off-centre", &["--off-centre", "0,-1"][..]),
    ] {
        let dir = temp_dir(tag);
        let out = dir.join("nested/out");
        let mut args = vec![
            "render",
            "--scene",
            "builtin:plane",
            "--width",
            "40",
            "--height",
            "30",
            "--eye",
            "0,2,6",
            "--target",
            "0,0,0",
            "--validate",
            "--method",
            "none",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let output = vkao(&args);
        let stdout = assert_clean_success(&format!("{tag}: "), &output);
        assert!(
            stdout.contains("depth.exr") && stdout.contains("prepass"),
            "{stdout}"
        );

        let (w, h, depth) = read_exr(&out.join("depth.exr"));
        assert_eq!((w, h), (40, 30));
        let off_centre = extra.contains(&"--off-centre");
        assert!(
            depth[..40].iter().all(|&d| (d == 0.0) != off_centre),
            "{tag}: top row is sky, or floor off-centre"
        );
        // The bottom centre pixel sees the floor: its depth follows from the camera.
        let bottom = depth[29 * 40 + 20];
        assert!(bottom > 1.0 && bottom < 6.5, "{tag}: {bottom}");
        assert!(depth.iter().all(|d| d.is_finite() && *d >= 0.0));
        let png = image::open(out.join("depth.png")).unwrap().to_luma8();
        assert_eq!(png.get_pixel(0, 0).0[0] == 0, !off_centre);
        assert!(png.get_pixel(20, 29).0[0] > 200);

        let report: serde_json::Value = read_json(&out.join("report.json"));
        assert_eq!(report["scene"]["name"], "builtin:plane");
        assert_eq!(report["scene"]["triangles"], 2);
        assert_eq!(report["camera"]["eye"], serde_json::json!([0.0, 2.0, 6.0]));
        assert_eq!(report["resolution"]["width"], 40);
        assert_eq!(report["validation"]["errors"], 0);
        assert_eq!(report["validation"]["warnings"], 0);
        let passes = report["passes"].as_array().unwrap();
        let names: Vec<&str> = passes.iter().map(|p| p["name"].as_str().unwrap()).collect();
        // The prepass writes linear depth itself.
        assert_eq!(names, ["prepass"]);
        assert!(passes.iter().all(|p| p["ms"].as_f64().unwrap() > 0.0));
        let reversed = extra.contains(&"--reverse-z");
        let convention = if reversed { "reversed-z" } else { "standard-z" };
        assert_eq!(report["projection"]["depth_convention"], convention);
        let far = if reversed {
            serde_json::json!("inf")
        } else {
            serde_json::json!(100.0)
        };
        assert_eq!(report["projection"]["far"], far);
        let axis = if off_centre { [0.0, -1.0] } else { [0.0; 2] };
        assert_eq!(report["projection"]["off_centre"], serde_json::json!(axis));
        // Nothing but the three outputs (no temporary files) is left behind.
        let mut files: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        files.sort();
        assert_eq!(
            files,
            ["depth.exr", "depth.png", "report.html", "report.json"]
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

#[test]
fn render_writes_every_methods_images_and_only_runs_the_passes_it_needs() {
    for (blur, denoise, expected_passes) in [
        (
            "4",
            "single",
            &[
                "prepass",
                "ssao",
                "ssao.denoise",
                "hemi",
                "hemi.denoise",
                "hbao",
                "hbao.denoise",
                "gtao",
                "gtao.denoise",
            ][..],
        ),
        (
            "4",
            "separable",
            &[
                "prepass",
                "ssao",
                "ssao.blur_h",
                "ssao.blur_v",
                "hemi",
                "hemi.blur_h",
                "hemi.blur_v",
                "hbao",
                "hbao.blur_h",
                "hbao.blur_v",
                "gtao",
                "gtao.blur_h",
                "gtao.blur_v",
            ][..],
        ),
        (
            "0",
            "single",
            &["prepass", "ssao", "hemi", "hbao", "gtao"][..],
        ),
    ] {
        let dir = temp_dir(&format!("ao-blur-{blur}-{denoise}"));
        let out = dir.join("out");
        let output = vkao(&[
            "render",
            "--scene",
            "builtin:boxes",
            "--width",
            "48",
            "--height",
            "32",
            "--method",
            "ssao,hemi,hbao,gtao,reference",
            "--blur-radius",
            blur,
            "--denoise",
            denoise,
            "--validate",
            "--out",
            out.to_str().unwrap(),
        ]);
        let stdout = assert_clean_success("", &output);
        for method in ["ssao", "hemi", "hbao", "gtao"] {
            let (w, h, ao) = read_exr(&out.join(format!("ao-{method}.exr")));
            assert_eq!((w, h), (48, 32));
            assert!(ao.iter().all(|k| (0.0..=1.0).contains(k)), "{method}");
            assert!(
                ao.iter().any(|&k| k < 0.9),
                "{method}: the boxes are occluded somewhere"
            );
            let png = image::open(out.join(format!("ao-{method}.png")))
                .unwrap()
                .to_luma8();
            // The PNG is round(k_A * 255) of the EXR.
            for (p, k) in png.pixels().zip(&ao) {
                assert_eq!(p.0[0], (k * 255.0).round() as u8);
            }
            assert!(stdout.contains(method), "{stdout}");
        }
        let report: serde_json::Value = read_json(&out.join("report.json"));
        // The four kernels and the reference, as asked.
        assert_eq!(
            report["methods"],
            serde_json::json!(["ssao", "hemi", "hbao", "gtao", "reference"])
        );
        assert!(out.join("ao-reference.exr").exists());
        assert_eq!(report["settings"]["samples"], 16);
        assert_eq!(
            report["settings"]["hbao"],
            serde_json::json!({"directions": 4, "steps": 8})
        );
        assert_eq!(
            report["settings"]["gtao"],
            serde_json::json!({"directions": 1, "steps": 8})
        );
        assert_eq!(report["preset"], "medium");
        let names: Vec<&str> = report["passes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["name"].as_str().unwrap())
            .collect();
        assert_eq!(names, expected_passes);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

#[test]
fn the_artistic_controls_are_in_the_report_with_their_pass() {
    let dir = temp_dir("controls");
    let out = dir.join("out");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "render",
            "--scene",
            "builtin:boxes",
            "--width",
            "24",
            "--height",
            "16",
            "--method",
            "gtao",
            "--validate",
            "--out",
        ];
        args.push(out.to_str().unwrap());
        args.extend_from_slice(extra);
        assert_clean_success("", &vkao(&args));
        let report = read_json(&out.join("report.json"));
        let names: Vec<String> = report["passes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["name"].as_str().unwrap().to_string())
            .collect();
        (report["settings"]["controls"].clone(), names)
    };
    let (off, passes) = run(&[]);
    assert_eq!(
        off,
        serde_json::json!({"power": 1.0, "intensity": 1.0, "fade": null, "blur_sharpness": 1.0})
    );
    assert!(!passes.contains(&"gtao.controls".to_string()), "{passes:?}");
    let (on, passes) = run(&[
        "--power",
        "2",
        "--intensity",
        "0.5",
        "--fade",
        "1,9",
        "--blur-sharpness",
        "3",
    ]);
    assert_eq!(
        on,
        serde_json::json!({"power": 2.0, "intensity": 0.5, "fade": {"near": 1.0, "far": 9.0},
            "blur_sharpness": 3.0})
    );
    // The denoise applies them (the blur's vertical pass when it is separable); without a
    // denoise, a pass of their own.
    assert_eq!(passes.last().map(String::as_str), Some("gtao.denoise"));
    let (_, passes) = run(&["--power", "2", "--denoise", "separable"]);
    assert_eq!(passes.last().map(String::as_str), Some("gtao.blur_v"));
    let (_, passes) = run(&["--power", "2", "--blur-radius", "0"]);
    assert_eq!(passes.last().map(String::as_str), Some("gtao.controls"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn depth_reads_are_direct_on_a_cpu_device_unless_a_flag_says_otherwise() {
    // The tests run on lavapipe, a CPU device.
    let dir = temp_dir("depth-reads");
    for (flags, reads) in [
        (&[][..], "direct"),
        (&["--shared-tile"][..], "shared"),
        (&["--direct-fetch"][..], "direct"),
    ] {
        let out = dir.join("out");
        let mut args = vec![
            "render", "--width", "16", "--height", "9", "--method", "gtao",
        ];
        args.extend_from_slice(flags);
        args.extend_from_slice(&["--out", out.to_str().unwrap()]);
        let output = vkao(&args);
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let report: serde_json::Value = read_json(&out.join("report.json"));
        assert_eq!(report["settings"]["tile"]["reads"], reads, "{flags:?}");
        // The measurement knobs, reported beside the settings: the method's own kernel.
        assert_eq!(report["settings"]["tile"]["skip_empty"], true);
        assert_eq!(report["settings"]["variant"]["shader"], "method");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn render_with_the_reference_writes_it_and_every_methods_error() {
    let dir = temp_dir("reference");
    let out = dir.join("out");
    let output = vkao(&[
        "render",
        "--scene",
        "builtin:boxes",
        "--width",
        "40",
        "--height",
        "24",
        "--method",
        "gtao,reference",
        "--spp",
        "64",
        "--validate",
        "--no-cache",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    let (w, h, reference) = read_exr(&out.join("ao-reference.exr"));
    assert_eq!((w, h), (40, 24));
    assert!(
        reference.iter().any(|&k| k < 0.9) && reference.iter().all(|k| (0.0..=1.0).contains(k))
    );
    let report: serde_json::Value = read_json(&out.join("report.json"));
    assert_eq!(report["methods"], serde_json::json!(["gtao", "reference"]));
    // A frame alone keeps whole slices.
    assert_eq!(report["settings"]["half_slices"], serde_json::json!([]));
    assert_eq!(report["reference"]["spp"], 64);
    assert_eq!(report["reference"]["from_cache"], false);
    let gtao = &report["errors"]["gtao"];
    for set in ["all", "interior"] {
        let rmse = gtao[set]["rmse"].as_f64().unwrap();
        assert!(rmse > 0.0 && rmse < 0.2, "{set}: {rmse}");
        assert!(gtao[set]["pixels"].as_u64().unwrap() > 100);
    }
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("RMSE") && stdout.contains("Mrays/s"),
        "{stdout}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A floor of 8 x 6 (y = 0, x in [-4, 4], z in [-3, 3]) with a back wall 3 high at z = -3:
/// open floor meeting the sky along its edges and the wall's top.
const FLOOR_AND_WALL_OBJ: &str =
    "v -4 0 -3\nv 4 0 -3\nv 4 0 3\nv -4 0 3\nv -4 3 -3\nv 4 3 -3\nf 1 2 3 4\nf 1 2 6 5\n";

/// The view of the floor and wall the first outside engine reported from, and its radius.
const FLOOR_AND_WALL_VIEW: [&str; 5] = [
    "--eye=2.8,2.2,3.6",
    "--target",
    "0,0.4,-0.6",
    "--radius",
    "0.5",
];

#[test]
fn half_resolution_leaves_open_floor_along_the_sky_as_open_as_full_resolution() {
    // The outside engine's command line: at half resolution, hbao read 0.027 and gtao
    // 0.0083 below 1 along the sky on floor that full resolution gives exactly 1, the
    // downsample's kink at the silhouette seen as a horizon.
    let dir = temp_dir("half-sky");
    let scene = dir.join("floor-and-wall.obj");
    std::fs::write(&scene, FLOOR_AND_WALL_OBJ).unwrap();
    let methods = ["ssao", "hemi", "hbao", "gtao"];
    let (width, height) = (320usize, 180usize);
    let render = |resolution: &str| {
        let out = dir.join(resolution);
        let mut args = vec!["render", "--scene", scene.to_str().unwrap()];
        args.extend(FLOOR_AND_WALL_VIEW);
        args.extend(["--width", "320", "--height", "180", "--guard-band", "0"]);
        args.extend([
            "--method",
            "ssao,hemi,hbao,gtao",
            "--resolution",
            resolution,
        ]);
        args.extend(["--out", out.to_str().unwrap()]);
        let output = vkao(&args);
        assert!(output.status.success(), "{output:?}");
        out
    };
    let (full, half) = (render("full"), render("half"));
    let (_, _, depth) = read_exr(&full.join("depth.exr"));
    let sky: Vec<bool> = depth.iter().map(|&d| d <= 0.0).collect();
    // The pixels within `reach` of pixel i.
    let around = |i: usize, reach: isize| {
        let (x, y) = ((i % width) as isize, (i / width) as isize);
        (-reach..=reach)
            .flat_map(move |dy| (-reach..=reach).map(move |dx| (x + dx, y + dy)))
            .filter(|&(x, y)| x >= 0 && y >= 0 && x < width as isize && y < height as isize)
            .map(|(x, y)| y as usize * width + x as usize)
    };
    for method in methods {
        let file = format!("ao-{method}.exr");
        let (_, _, at_full) = read_exr(&full.join(&file));
        let (_, _, at_half) = read_exr(&half.join(&file));
        // Floor within 3 pixels of the sky whose full-resolution neighbourhood is open: no
        // occlusion within the 6 pixels the half-resolution denoise and upsample reach (a
        // wall's real occlusion spreads that far at half resolution, at the floor's ends).
        let open_along_the_sky: Vec<usize> = (0..depth.len())
            .filter(|&i| !sky[i] && around(i, 3).any(|j| sky[j]))
            .filter(|&i| around(i, 6).all(|j| sky[j] || at_full[j] == 1.0))
            .collect();
        assert!(
            open_along_the_sky.len() > 1500,
            "{method}: {} pixels",
            open_along_the_sky.len()
        );
        let darkest = open_along_the_sky
            .iter()
            .map(|&i| at_half[i])
            .fold(1.0f32, f32::min);
        assert!(
            darkest >= 1.0 - 1e-3,
            "{method}: {darkest} at half resolution"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The `data-value` numbers of the row of `report.html`'s first table that starts with the
/// cell `name`.
fn page_row(page: &str, name: &str) -> Vec<f64> {
    let cell = format!("<tr><td class=\"text\">{name}</td>");
    let at = page.find(&cell).unwrap_or_else(|| panic!("no row {name}"));
    let row = &page[at..at + page[at..].find("</tr>").unwrap()];
    row.split("data-value=\"")
        .skip(1)
        .map(|s| s[..s.find('"').unwrap()].parse().unwrap())
        .collect()
}

#[test]
fn render_with_the_reference_writes_error_maps_and_a_page_of_the_reports_figures() {
    let dir = temp_dir("error-maps");
    // A scene path with characters HTML gives a meaning: the page escapes it.
    let scene = dir.join("a<b>&'.obj");
    std::fs::write(&scene, FLOOR_AND_WALL_OBJ).unwrap();
    let out = dir.join("out");
    let mut args = vec!["render", "--scene", scene.to_str().unwrap()];
    args.extend(FLOOR_AND_WALL_VIEW);
    args.extend(["--width", "48", "--height", "32", "--method", "hbao,gtao"]);
    args.extend(["--reference", "--bent-normals", "--spp", "32", "--no-cache"]);
    args.extend(["--out", out.to_str().unwrap()]);
    let output = vkao(&args);
    assert!(output.status.success(), "{output:?}");
    let report = read_json(&out.join("report.json"));
    let listed: Vec<&str> = report["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["file"].as_str().unwrap())
        .collect();
    for method in ["hbao", "gtao"] {
        // The signed error map's values are the method's minus the reference's where the
        // metrics measure, 0 elsewhere.
        let (_, _, ao) = read_exr(&out.join(format!("ao-{method}.exr")));
        let (_, _, reference) = read_exr(&out.join("ao-reference.exr"));
        let (w, h, error) = read_exr(&out.join(format!("error-{method}.exr")));
        assert_eq!((w, h), (48, 32));
        let wrong = error.iter().filter(|&&e| e != 0.0).count();
        assert!(wrong > 20, "{method}: {wrong} pixels off the reference");
        for ((e, a), r) in error.iter().zip(&ao).zip(&reference) {
            assert!(*e == 0.0 || (e - (a - r)).abs() < 1e-6, "{e} {a} {r}");
        }
        let (pw, ph) = image::image_dimensions(out.join(format!("error-{method}.png"))).unwrap();
        assert_eq!((pw, ph), (48, 32 + 36), "{method}: the map with its legend");
        for file in [
            format!("error-{method}.exr"),
            format!("error-{method}.png"),
            format!("bent-error-{method}.png"),
        ] {
            assert!(listed.contains(&file.as_str()), "{file} in the manifest");
        }
        // The page's figures are the report's.
        let page = std::fs::read_to_string(out.join("report.html")).unwrap();
        let figures = page_row(&page, method);
        let errors = &report["errors"][method];
        let want = [
            errors["interior"]["rmse"].as_f64().unwrap(),
            errors["interior"]["bias"].as_f64().unwrap(),
            errors["interior"]["mae"].as_f64().unwrap(),
            errors["interior"]["p99"].as_f64().unwrap(),
            errors["edge"]["rmse"].as_f64().unwrap(),
            errors["interior"]["pixels"].as_f64().unwrap(),
        ];
        assert_eq!(figures[1..], want, "{method}");
        let gpu: f64 = report["passes"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|p| {
                let name = p["name"].as_str().unwrap();
                name == method || name.starts_with(&format!("{method}."))
            })
            .map(|p| p["ms"].as_f64().unwrap())
            .sum();
        // The sum of the method's passes (summed in the page, hence to rounding).
        assert!(
            (figures[0] - gpu).abs() < 1e-9,
            "{method}: GPU ms {figures:?} {gpu}"
        );
    }
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(listed.contains(&"report.html"));
    assert!(
        page.contains("a&lt;b&gt;&amp;&#39;.obj"),
        "the scene's path, escaped"
    );
    assert!(!page.contains("a<b>"));
    assert!(
        !page.contains("http://")
            || page.matches("http://").count()
                == page.matches("xmlns=\"http://www.w3.org/2000/svg\"").count()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bench_on_a_tiny_image_writes_all_five_files_with_a_time_and_an_error_for_every_method() {
    let dir = temp_dir("bench");
    let out = dir.join("bench");
    let output = vkao(&[
        "bench",
        "--scene",
        "builtin:boxes",
        "--width",
        "32",
        "--height",
        "18",
        "--frames",
        "1",
        "--warmup",
        "0",
        "--spp",
        "16",
        "--no-cache",
        "--validate",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_clean_success("", &output);
    for method in ["ssao", "hemi", "hbao", "gtao"] {
        for file in [format!("error-{method}.png"), format!("ao-{method}.png")] {
            assert!(out.join(&file).is_file(), "{file}");
        }
    }
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(page.contains("Error against GPU time") && page.contains("slider"));
    // Piped, the long work prints lines with the time left instead of a bar: at least the
    // last of the reference's rows and of the configurations.
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr
            .lines()
            .any(|l| l.starts_with("reference: 18/18 rows, about ") && l.ends_with(" left")),
        "{stderr}"
    );
    let configurations = stderr.lines().rfind(|l| {
        l.starts_with("bench: ") && l.contains(" configurations (") && l.ends_with(" left")
    });
    let last = configurations
        .and_then(|l| l.split(' ').nth(1))
        .unwrap_or("");
    let (done, total) = last.split_once('/').unwrap_or(("", "-"));
    assert_eq!(done, total, "{stderr}");
    for name in [
        "bench.md",
        "bench.json",
        "bench.csv",
        "pareto.png",
        "compare.png",
    ] {
        assert!(out.join(name).is_file(), "{name} missing");
    }
    let mut expected: Vec<String> = ["bench.md", "bench.csv", "pareto.png", "compare.png"]
        .map(String::from)
        .to_vec();
    for method in ["ssao", "hemi", "hbao", "gtao", "reference"] {
        expected.push(format!("ao-{method}.png"));
    }
    for method in ["ssao", "hemi", "hbao", "gtao"] {
        expected.push(format!("error-{method}.exr"));
        expected.push(format!("error-{method}.png"));
    }
    expected.push("report.html".into());
    assert_eq!(assert_complete_set(&out, "bench.json"), expected);
    let report: serde_json::Value = read_json(&out.join("bench.json"));
    let rows = report["rows"].as_array().unwrap();
    for method in ["ssao", "hemi", "hbao", "gtao"] {
        let of: Vec<&serde_json::Value> = rows.iter().filter(|r| r["method"] == method).collect();
        assert!(of.len() >= 8, "{method}: {} rows", of.len());
        for row in of {
            assert!(row["ao_ms"].as_f64().unwrap() > 0.0, "{row}");
            let rmse = row["error"]["interior"]["rmse"].as_f64().unwrap();
            assert!((0.0..1.0).contains(&rmse), "{row}");
            // The fitted power leaves at most the error of power 1, within the controls'
            // range; edge pixels have their own figures.
            let fit = &row["power_fit"];
            let power = fit["power"].as_f64().unwrap();
            assert!((0.0625..=16.0).contains(&power), "{row}");
            assert!(fit["rmse"].as_f64().unwrap() <= rmse + 1e-9, "{row}");
            assert!(
                row["error"]["edge"]["pixels"].as_u64().unwrap() > 0,
                "{row}"
            );
        }
    }
    assert!(rows.iter().any(|r| r["label"] == "limit"));
    let skip = report["skip_saving"].as_array().unwrap();
    assert_eq!(skip.len(), METHODS);
    for s in skip {
        assert!(
            s["skip_ms"].as_f64().unwrap() > 0.0 && s["no_skip_ms"].as_f64().unwrap() > 0.0,
            "{s}"
        );
    }
    let csv = std::fs::read_to_string(out.join("bench.csv")).unwrap();
    assert_eq!(csv.lines().count(), rows.len() + 1);
    let table = std::fs::read_to_string(out.join("bench.md")).unwrap();
    assert_eq!(
        table.lines().filter(|l| l.starts_with("| ")).count(),
        rows.len() + 1 + METHODS + 1
    );
    let (w, h) = image::image_dimensions(out.join("compare.png")).unwrap();
    // No AO, every method and the reference.
    let panels = METHODS as u32 + 2;
    assert_eq!((w, h), (panels * 32 + (panels - 1) * 4, 18 + 36));
    for row in rows {
        let (p5, median, p95) = (
            row["ao_p5_ms"].as_f64().unwrap(),
            row["ao_ms"].as_f64().unwrap(),
            row["ao_p95_ms"].as_f64().unwrap(),
        );
        assert!(p5 <= median && median <= p95, "{row}");
    }
    // --baseline: a copy of this run whose first row took no time and every other row a
    // second, on another driver: that row is slower, the rest faster, and --fail-above 2
    // names it and exits with 1 after writing every file.
    let mut old = report.clone();
    old["device"]["driver"] = serde_json::json!("another driver");
    for (i, row) in old["rows"].as_array_mut().unwrap().iter_mut().enumerate() {
        let ms = if i == 0 { 1e-9 } else { 1000.0 };
        for key in ["ao_ms", "ao_p5_ms", "ao_p95_ms"] {
            row[key] = serde_json::json!(ms);
        }
    }
    let baseline = dir.join("old.json");
    std::fs::write(&baseline, old.to_string()).unwrap();
    let again = dir.join("again");
    let output = vkao(&[
        "bench",
        "--scene",
        "builtin:boxes",
        "--width",
        "32",
        "--height",
        "18",
        "--frames",
        "1",
        "--warmup",
        "0",
        "--spp",
        "16",
        "--validate",
        "--out",
        again.to_str().unwrap(),
        "--baseline",
        baseline.to_str().unwrap(),
        "--fail-above",
        "2",
    ]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stdout}{stderr}");
    assert!(again.join("bench.json").is_file());
    let first = &rows[0];
    let name = format!(
        "{} {} blur {} normals {}",
        first["method"].as_str().unwrap(),
        first["label"].as_str().unwrap(),
        if first["blur"].as_bool().unwrap() {
            first["denoise"].as_str().unwrap()
        } else {
            "off"
        },
        first["normals"].as_str().unwrap()
    );
    let marked = |mark: &str| stdout.lines().filter(|l| l.ends_with(mark)).count();
    assert_eq!(marked("slower"), 1, "{stdout}");
    assert_eq!(marked("faster"), rows.len() - 1, "{stdout}");
    assert!(
        stdout
            .lines()
            .any(|l| l.starts_with(&name) && l.ends_with("slower")),
        "{stdout}"
    );
    let lines: Vec<&str> = stderr.lines().filter(|l| !is_progress(l)).collect();
    assert!(
        lines[0].starts_with("warning: the baseline ran on ")
            && lines[0].contains("(another driver)"),
        "{stderr}"
    );
    assert!(
        lines[1].starts_with("slower than the baseline by more than 2x: ")
            && lines[1].contains(&name),
        "{stderr}"
    );
    assert!(
        stderr.contains("validation: 0 warnings, 0 errors"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The names of the rows a `--baseline` table marks `mark`.
/// Whether a line of stderr is a progress line of piped long work (`LABEL: N/M UNIT ...,
/// about T left`).
fn is_progress(line: &str) -> bool {
    let count = line.split(' ').nth(1).unwrap_or("");
    line.ends_with(" left")
        && count
            .split_once('/')
            .is_some_and(|(a, b)| a.parse::<u64>().is_ok() && b.parse::<u64>().is_ok())
}

fn marked_rows(stdout: &str, mark: &str) -> Vec<String> {
    stdout
        .lines()
        .filter(|l| l.ends_with(mark))
        .map(|l| l.split("  ").next().unwrap().trim().to_string())
        .collect()
}

#[test]
fn a_baseline_is_checked_before_the_run_and_a_gate_that_compares_nothing_fails() {
    let dir = temp_dir("baseline-checks");
    let timing = |out: &Path, extra: &[&str]| {
        let mut args = vec![
            "timing",
            "--scene",
            "builtin:boxes",
            "--sizes",
            "32x18",
            "--frames",
            "2",
            "--warmup",
            "0",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        vkao(&args)
    };
    let first = timing(&dir.join("first"), &[]);
    assert!(first.status.success(), "{first:?}");
    let document = read_json(&dir.join("first/timing.json"));
    let doctored = |tag: &str, edit: &dyn Fn(&mut serde_json::Value)| {
        let mut copy = document.clone();
        edit(&mut copy);
        let path = dir.join(format!("{tag}.json"));
        std::fs::write(&path, serde_json::to_vec(&copy).unwrap()).unwrap();
        path
    };
    // Times that are not finite positive milliseconds: refused before any work, naming the
    // row.
    let zero = doctored("zero", &|d| {
        d["rows"][0]["kernel_ms"] = serde_json::json!({"median": 0.0, "p5": 0.0, "p95": 0.0});
    });
    let negative = doctored("negative", &|d| {
        d["rows"][1]["kernel_ms"]["median"] = serde_json::json!(-12.0);
    });
    for (path, row) in [(&zero, 1), (&negative, 2)] {
        let output = timing(
            &dir.join("refused"),
            &["--baseline", path.to_str().unwrap()],
        );
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{stderr}");
        assert!(
            stderr.starts_with(&format!(
                "error: cannot read baseline {}: row {row} of the timing.json: ",
                path.display()
            )),
            "{stderr}"
        );
        assert!(!dir.join("refused/timing.json").exists(), "nothing ran");
    }
    // A baseline that shares no row with the run: with --fail-above the gate fails (exit 1,
    // the reason said); without, a warning.
    let strangers = doctored("strangers", &|d| {
        for row in d["rows"].as_array_mut().unwrap() {
            row["variant"] = serde_json::json!("a variant this run has not");
        }
    });
    let baseline = ["--baseline", strangers.to_str().unwrap()];
    let gated = timing(
        &dir.join("gated"),
        &[&baseline[..], &["--fail-above", "2"]].concat(),
    );
    let stderr = String::from_utf8_lossy(&gated.stderr);
    assert_eq!(gated.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains(&format!(
            "error: the baseline {} shares no row with this run: nothing was compared",
            strangers.display()
        )),
        "{stderr}"
    );
    let warned = timing(&dir.join("warned"), &baseline);
    let stderr = String::from_utf8_lossy(&warned.stderr);
    assert_eq!(warned.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains("warning: the baseline "), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn timing_against_a_baseline_marks_a_deliberately_slowed_kernel() {
    let dir = temp_dir("baseline");
    let run = |name: &str, extra: &[&str], env: &[(&str, &str)]| {
        let out = dir.join(name);
        let mut args = vec![
            "timing",
            "--scene",
            "builtin:boxes",
            "--sizes",
            "160x90",
            "--frames",
            "5",
            "--warmup",
            "1",
            "--validate",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let output = vkao_with_env(&args, env);
        let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
        assert!(
            stderr.contains("validation: 0 warnings, 0 errors"),
            "{stderr}"
        );
        assert!(out.join("timing.json").is_file(), "{stderr}");
        (
            output.status.code(),
            String::from_utf8_lossy(&output.stdout).into_owned(),
            stderr,
        )
    };
    let (code, _, _) = run("plain", &[], &[]);
    assert_eq!(code, Some(0));
    let plain = dir.join("plain/timing.json");
    // gtao's kernel run 8 times over: its three rows (one per variant) are marked slower,
    // by more than 3x, and --fail-above 3 exits with 1 naming them.
    let (code, stdout, stderr) = run(
        "slowed",
        &["--baseline", plain.to_str().unwrap(), "--fail-above", "3"],
        &[("VKAO_TEST_SLOW_KERNEL", "gtao")],
    );
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    let rows = 3 * METHODS;
    assert!(
        stdout.contains(&format!("{rows} of {rows} rows in both")),
        "{stdout}"
    );
    let slower = marked_rows(&stdout, "slower");
    let gtao = [
        "gtao tile 8x8 160x90",
        "gtao direct 8x8 160x90",
        "gtao tile 16x16 160x90",
    ];
    for name in gtao {
        assert!(slower.iter().any(|s| s == name), "{name}: {stdout}");
        let line = stdout.lines().find(|l| l.starts_with(name)).unwrap();
        let ratio: f64 = line
            .split_whitespace()
            .rev()
            .nth(3)
            .unwrap()
            .parse()
            .unwrap();
        assert!(ratio > 3.0, "{line}");
    }
    let failing = stderr
        .lines()
        .find(|l| l.starts_with("slower than the baseline"))
        .unwrap();
    assert!(gtao.iter().all(|n| failing.contains(n)), "{failing}");
    // The slowed run as the baseline of a plain one: gtao's rows are faster, none is more
    // than 3x slower, the exit status is 0; a baseline from another driver is warned about.
    let slowed = dir.join("slowed/timing.json");
    let mut other: serde_json::Value = read_json(&slowed);
    assert!(other["cpu"]["threads"].as_u64().unwrap() >= 1, "{other}");
    other["device"]["driver"] = serde_json::json!("another driver");
    other["cpu"]["name"] = serde_json::json!("another CPU");
    let other_path = dir.join("other.json");
    std::fs::write(&other_path, other.to_string()).unwrap();
    let (code, stdout, stderr) = run(
        "fixed",
        &[
            "--baseline",
            other_path.to_str().unwrap(),
            "--fail-above",
            "3",
        ],
        &[],
    );
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    let faster = marked_rows(&stdout, "faster");
    assert!(
        gtao.iter().all(|n| faster.iter().any(|f| f == n)),
        "{stdout}"
    );
    let warnings: Vec<&str> = stderr.lines().filter(|l| !is_progress(l)).collect();
    assert!(
        warnings[0].starts_with("warning: the baseline ran on ")
            && warnings[0].contains("(another driver)"),
        "{stderr}"
    );
    assert!(
        warnings[1].starts_with("warning: the baseline ran on the CPU another CPU ("),
        "{stderr}"
    );
    // A baseline from before runs named their CPU is warned of too.
    let mut unnamed: serde_json::Value = read_json(&slowed);
    unnamed.as_object_mut().unwrap().remove("cpu");
    // Its commit, a file's string, cannot start a line of the output.
    unnamed["commit"] = serde_json::json!("abc\nerror: injected");
    let unnamed_path = dir.join("unnamed.json");
    std::fs::write(&unnamed_path, unnamed.to_string()).unwrap();
    let (code, stdout, stderr) = run(
        "fixed",
        &["--baseline", unnamed_path.to_str().unwrap()],
        &[],
    );
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    assert!(
        stdout.contains("(commit abc\\nerror: injected)")
            && !stdout.lines().any(|l| l.starts_with("error: injected")),
        "{stdout}"
    );
    let warnings = warning_lines(&stderr);
    assert_eq!(warnings.len(), 1, "{stderr}");
    assert!(
        warnings[0].starts_with("warning: the baseline names no CPU"),
        "{stderr}"
    );
    // Bad baselines and ratios: exit 2 and one line, before any work.
    std::fs::write(dir.join("text.json"), "not json").unwrap();
    let bench_like = dir.join("bench.json");
    std::fs::write(
        &bench_like,
        r#"{"device": {"name": "x", "driver": "y"}, "rows": [{"method": "ssao"}]}"#,
    )
    .unwrap();
    let missing = dir.join("none.json");
    let text = dir.join("text.json");
    let cases: [(&[&str], String); 6] = [
        (
            &["--baseline", missing.to_str().unwrap()],
            format!(
                "error: cannot read baseline {}: no such file",
                missing.display()
            ),
        ),
        (
            &["--baseline", text.to_str().unwrap()],
            format!("error: cannot read baseline {}: not JSON", text.display()),
        ),
        (
            &["--baseline", bench_like.to_str().unwrap()],
            format!(
                "error: cannot read baseline {}: not a timing.json of vkao",
                bench_like.display()
            ),
        ),
        (
            &["--baseline", dir.to_str().unwrap()],
            "a directory, not a regular file".to_string(),
        ),
        (
            &["--baseline", plain.to_str().unwrap(), "--fail-above", "0"],
            "error: --fail-above must be a positive ratio, got 0".to_string(),
        ),
        (
            &["--fail-above", "2"],
            "error: the following required arguments were not provided".to_string(),
        ),
    ];
    for (extra, expected) in cases {
        let mut args = vec!["timing", "--sizes", "16x16", "--out", "/nonexistent/never"];
        args.extend_from_slice(extra);
        let output = vkao(&args);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{extra:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{extra:?}: {stderr}");
        assert!(
            stderr.starts_with("error: ") && stderr.contains(&expected),
            "{extra:?}: {stderr}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn timing_writes_a_row_per_method_variant_and_size() {
    let dir = temp_dir("timing");
    let out = dir.join("timing");
    let output = vkao(&[
        "timing",
        "--scene",
        "builtin:boxes",
        "--sizes",
        "32x18,64x36",
        "--frames",
        "2",
        "--warmup",
        "0",
        "--validate",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_clean_success("", &output);
    let report: serde_json::Value = read_json(&out.join("timing.json"));
    assert!(report["scene"].is_string(), "{}", report["scene"]);
    assert_eq!(report["settings"]["variant"]["shader"], "method");
    let rows = report["rows"].as_array().unwrap();
    // Every method x 3 variants x 2 sizes.
    assert_eq!(rows.len(), METHODS * 3 * 2);
    for row in rows {
        let kernel = &row["kernel_ms"];
        let (p5, median, p95) = (
            kernel["p5"].as_f64().unwrap(),
            kernel["median"].as_f64().unwrap(),
            kernel["p95"].as_f64().unwrap(),
        );
        assert!(0.0 < p5 && p5 <= median && median <= p95, "{row}");
        assert!(
            row["frame_ms"]["median"].as_f64().unwrap() >= median,
            "{row}"
        );
        let memory = row["memory_floor_ms"].as_f64().unwrap();
        let arithmetic = row["arithmetic_floor_ms"].as_f64().unwrap();
        assert!(memory > 0.0 && arithmetic > 0.0, "{row}");
        let ratio = row["floor_ratio"].as_f64().unwrap();
        assert!(
            (ratio - median / memory.max(arithmetic)).abs() < 1e-9 * ratio,
            "{row}"
        );
    }
    // Counted operations: hbao at 4 x 8 does more than ssao at 16 samples, at every size.
    let ops = |method: &str, size: u64| {
        rows.iter()
            .find(|r| r["method"] == method && r["width"] == size && r["variant"] == "tile 8x8")
            .map(|r| r["ops_per_pixel"]["basic"].as_f64().unwrap())
            .unwrap()
    };
    for size in [32, 64] {
        assert!(ops("hbao", size) > 2.0 * ops("ssao", size));
    }
    // Counted traffic: reading depth directly, every read is an image read and none is
    // shared; through the tile most reads are shared, so fewer reach the image.
    let traffic = |method: &str, variant: &str, field: &str| {
        rows.iter()
            .find(|r| r["method"] == method && r["width"] == 32 && r["variant"] == variant)
            .map(|r| r["traffic_per_pixel"][field].as_f64().unwrap())
            .unwrap()
    };
    for method in ["ssao", "hemi", "hbao", "gtao"] {
        assert_eq!(
            traffic(method, "direct 8x8", "shared_reads"),
            0.0,
            "{method}"
        );
        // One AO value a pixel, and gtao its weight too: an R16F texel (2 bytes) and an
        // RG16F one (4).
        let (writes, written_bytes) = if method == "gtao" {
            (2.0, 6.0)
        } else {
            (1.0, 2.0)
        };
        assert_eq!(
            traffic(method, "direct 8x8", "image_writes"),
            writes,
            "{method}"
        );
        assert_eq!(
            traffic(method, "direct 8x8", "image_write_bytes"),
            written_bytes,
            "{method}"
        );
        // Reading depth directly, every read is an R32F texel of linear depth.
        assert_eq!(
            traffic(method, "direct 8x8", "image_read_bytes"),
            4.0 * traffic(method, "direct 8x8", "image_reads"),
            "{method}"
        );
        assert!(
            traffic(method, "tile 8x8", "shared_reads") > 0.0,
            "{method}"
        );
        assert!(
            traffic(method, "tile 8x8", "image_reads")
                < traffic(method, "direct 8x8", "image_reads"),
            "{method}"
        );
    }
    let rates = report["arithmetic_rates"].as_array().unwrap();
    assert_eq!(rates.len(), 2);
    for rate in rates {
        assert!(rate["basic_per_us"].as_f64().unwrap() > 0.0, "{rate}");
        assert!(
            rate["transcendental_per_us"].as_f64().unwrap() > 0.0,
            "{rate}"
        );
    }
    // Radius scaling: every method x 6 radii; the projected radius is proportional to R,
    // and the methods that clamp it (hbao and gtao) sample no farther than their clamp.
    let radius = report["radius_scaling"].as_array().unwrap();
    assert_eq!(radius.len(), METHODS * 6);
    let px_per_r = radius[0]["radius_px"].as_f64().unwrap() / radius[0]["radius"].as_f64().unwrap();
    for row in radius {
        let (r, px, sampled) = (
            row["radius"].as_f64().unwrap(),
            row["radius_px"].as_f64().unwrap(),
            row["sampled_px"].as_f64().unwrap(),
        );
        assert!((px / r - px_per_r).abs() < 1e-9 * px_per_r, "{row}");
        let method = Method::named(row["method"].as_str().unwrap()).unwrap();
        match method.spec().clamps_radius_px {
            true => assert!(sampled <= 128.0 && sampled <= px, "{row}"),
            false => assert_eq!(sampled, px, "{row}"),
        }
    }
    // Quality scaling: every method x 4 presets, more operations at every higher preset.
    let quality = report["quality_scaling"].as_array().unwrap();
    assert_eq!(quality.len(), METHODS * 4);
    for method in quality.chunks(4) {
        for pair in method.windows(2) {
            let basic = |r: &serde_json::Value| r["ops_per_pixel"]["basic"].as_f64().unwrap();
            assert!(basic(&pair[1]) > basic(&pair[0]), "{pair:?}");
        }
    }
    // Resolution and denoise scaling: every method at full resolution with each denoise
    // and at half resolution (the separable blur); only half resolution has a downsample
    // and an upsample, and every row a denoise.
    let resolution = report["resolution_scaling"].as_array().unwrap();
    assert_eq!(resolution.len(), METHODS * 3);
    for rows in resolution.chunks(3) {
        let ms = |r: &serde_json::Value, key: &str| r[key]["median"].as_f64().unwrap();
        let level = |r: &serde_json::Value| {
            (
                r["resolution"].as_str().unwrap().to_string(),
                r["denoise"].as_str().unwrap().to_string(),
            )
        };
        let levels: Vec<_> = rows.iter().map(level).collect();
        let want = [
            ("full", "single"),
            ("full", "separable"),
            ("half", "separable"),
        ];
        let want: Vec<_> = want.map(|(r, d)| (r.to_string(), d.to_string())).into();
        assert_eq!(levels, want);
        assert!(ms(&rows[0], "resample_ms") == 0.0 && ms(&rows[1], "resample_ms") == 0.0);
        assert!(ms(&rows[2], "resample_ms") > 0.0, "{rows:?}");
        assert!(rows
            .iter()
            .all(|r| ms(r, "kernel_ms") > 0.0 && ms(r, "blur_ms") > 0.0));
        // The kernel's counts per view pixel: the same kernel with either denoise, and at
        // half resolution about a quarter of it (one half pixel for four; the half-size
        // view's silhouettes and rounding move it a little).
        let ops = |r: &serde_json::Value| r["kernel_ops_per_pixel"]["basic"].as_f64().unwrap();
        let bytes = |r: &serde_json::Value| {
            r["kernel_traffic_per_pixel"]["image_write_bytes"]
                .as_f64()
                .unwrap()
        };
        assert_eq!(ops(&rows[0]), ops(&rows[1]), "{rows:?}");
        let quarter = ops(&rows[2]) / ops(&rows[0]);
        assert!(quarter > 0.2 && quarter < 0.35, "{quarter}: {rows:?}");
        // Every half pixel writes its AO (and gtao its weight): a quarter of the view's
        // bytes, over a half-size view rounded up.
        let written = bytes(&rows[2]) / bytes(&rows[0]);
        assert!((0.25..0.3).contains(&written), "{written}: {rows:?}");
    }
    assert!(report["device"]["name"].as_str().unwrap().len() > 3);
    assert!(image::image_dimensions(out.join("timing.png")).is_ok());
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("direct 8x8") && stdout.contains("tile 16x16"),
        "{stdout}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
    let half = vkao(&["timing", "--resolution", "half", "--sizes", "16x9"]);
    let stderr = String::from_utf8_lossy(&half.stderr);
    assert_eq!(half.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.starts_with("error: invalid resolution: vkao timing"),
        "{stderr}"
    );
    let bad = vkao(&["timing", "--sizes", "64x0"]);
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with("error: ") && stderr.contains("--sizes"),
        "{stderr}"
    );
}

#[test]
fn help_explains_every_flag() {
    let output = vkao(&["render", "--help"]);
    assert!(output.status.success());
    let help = String::from_utf8_lossy(&output.stdout);
    for flag in [
        "--scene",
        "--eye",
        "--target",
        "--up",
        "--fov-y",
        "--width",
        "--height",
        "--near",
        "--far",
        "--reverse-z",
        "--radius",
        "--method",
        "--out",
        "--validate",
        "--device",
        "--power",
        "--intensity",
        "--fade",
        "--blur-sharpness",
        "--resolution",
    ] {
        assert!(help.contains(flag), "{flag} missing from help");
    }
    // The bias is both horizon methods'; the size defaults name every command's.
    assert!(help.contains("bias angle of hbao and gtao"), "{help}");
    assert!(help.contains("640 for timing"), "{help}");
    let top = vkao(&["--help"]);
    assert!(String::from_utf8_lossy(&top.stdout).contains("`courtyard`"));
}

#[test]
fn bench_checks_every_setting_before_any_work() {
    // Each of these was found only after the reference's ray tracing (or made it panic:
    // a zero width gave "chunk_size must not be zero").
    let cases: &[(&[&str], &str)] = &[
        (&["--width", "0"], "error: --width must be between 1 and "),
        (&["--height", "0"], "error: --height must be between 1 and "),
        (
            &["--width", "100000", "--height", "100000"],
            "error: --width must be between 1 and ",
        ),
        (
            &["--workgroup", "999"],
            "error: --workgroup must be a side of 1 to ",
        ),
    ];
    let dir = temp_dir("bench-order");
    let out = dir.join("out");
    for (flags, expected) in cases {
        let mut args = vec!["bench", "--no-cache", "--out", out.to_str().unwrap()];
        args.extend_from_slice(flags);
        let started = std::time::Instant::now();
        let output = vkao_within(&args, &[], std::time::Duration::from_secs(120));
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{flags:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{flags:?}: {stderr}");
        assert!(stderr.starts_with(expected), "{flags:?}: {stderr}");
        // The default 320 x 180 reference alone takes longer than this on lavapipe's CPUs.
        assert!(
            started.elapsed().as_secs() < 20,
            "{flags:?}: {:?}",
            started.elapsed()
        );
        assert!(!out.exists(), "{flags:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Runs vkao with stdout connected to `stdout`; returns the status and stderr.
fn vkao_with_stdout(args: &[&str], stdout: std::process::Stdio) -> (Option<i32>, String) {
    let cache = std::env::temp_dir().join(format!("vkao-cli-cache-{}", std::process::id()));
    let output = Command::new(env!("CARGO_BIN_EXE_vkao"))
        .args(args)
        .env_remove("VKAO_DEVICE")
        .env("VKAO_CACHE_DIR", cache)
        .stdout(stdout)
        .stderr(std::process::Stdio::piped())
        .output()
        .expect("the vkao binary runs");
    (
        output.status.code(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

/// A pipe whose reading end is already closed, as in `vkao render | true`.
fn closed_pipe() -> std::process::Stdio {
    let mut child = Command::new("true")
        .stdin(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let pipe = child.stdin.take().unwrap();
    child.wait().unwrap();
    pipe.into()
}

fn small_runs(out: &Path) -> Vec<(Vec<&str>, &'static str)> {
    let out = out.to_str().unwrap();
    vec![
        (
            vec![
                "render",
                "--scene",
                "builtin:boxes",
                "--width",
                "16",
                "--height",
                "12",
                "--method",
                "gtao",
                "--out",
                out,
            ],
            "report.json",
        ),
        (
            vec![
                "timing",
                "--scene",
                "builtin:boxes",
                "--sizes",
                "16x12",
                "--frames",
                "1",
                "--warmup",
                "0",
                "--out",
                out,
            ],
            "timing.json",
        ),
        (vec!["render", "--help"], ""),
    ]
}

#[test]
fn a_closed_stdout_ends_the_printing_quietly_and_the_run_completes() {
    let dir = temp_dir("closed-stdout");
    let out = dir.join("out");
    for (args, written) in small_runs(&out) {
        let (code, stderr) = vkao_with_stdout(&args, closed_pipe());
        assert_eq!(code, Some(0), "{args:?}: {stderr}");
        assert_eq!(stderr, "", "{args:?}");
        if !written.is_empty() {
            assert!(read_json(&out.join(written)).is_object(), "{args:?}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_full_stdout_is_one_error_line() {
    let dir = temp_dir("full-stdout");
    let out = dir.join("out");
    for (args, _) in small_runs(&out) {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let (code, stderr) = vkao_with_stdout(&args, full.into());
        assert_eq!(code, Some(2), "{args:?}: {stderr}");
        assert_eq!(
            stderr,
            "error: cannot write to standard output: No space left on device (os error 28)\n",
            "{args:?}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The names in a folder, sorted.
fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    names
}

#[test]
fn temporaries_never_follow_a_planted_symlink_and_old_litter_is_removed() {
    let dir = temp_dir("planted");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let victim = dir.join("victim");
    std::fs::write(&victim, b"precious").unwrap();
    // Litter of a killed run: a temporary of a process that has ended.
    let mut ended = Command::new("true").spawn().unwrap();
    let ended_pid = ended.id();
    ended.wait().unwrap();
    let litter = out.join(format!(".depth.exr.vkao-{ended_pid}-0.tmp"));
    std::fs::write(&litter, b"half an image").unwrap();
    // A user's file of the same shape without vkao's mark is not litter.
    let users = out.join(format!(".notes.{ended_pid}-1.tmp"));
    std::fs::write(&users, b"mine").unwrap();
    // The shell plants a link at every temporary name the run would try first (and at the
    // names earlier versions used, `.NAME.PID.tmp` and `.NAME.PID-N.tmp`), then becomes
    // vkao (exec keeps its process id, `$$`).
    let outputs = [
        "depth.exr",
        "depth.png",
        "ao-gtao.exr",
        "ao-gtao.png",
        "report.html",
        "report.json",
    ];
    let script = format!(
        "for name in {}; do ln -s \"$VICTIM\" \"$OUT/.$name.$$.tmp\"; for n in $(seq 0 15); do ln -s \"$VICTIM\" \"$OUT/.$name.$$-$n.tmp\"; ln -s \"$VICTIM\" \"$OUT/.$name.vkao-$$-$n.tmp\"; done; done; ln -s \"$VICTIM\" \"$OUT/.staging.vkao-$$-0.tmp\"; exec \"$VKAO\" render --scene builtin:boxes --width 16 --height 12 --method gtao --out \"$OUT\"",
        outputs.join(" ")
    );
    let cache = std::env::temp_dir().join(format!("vkao-cli-cache-{}", std::process::id()));
    let output = Command::new("sh")
        .args(["-c", &script])
        .env("VICTIM", &victim)
        .env("OUT", &out)
        .env("VKAO", env!("CARGO_BIN_EXE_vkao"))
        .env("VKAO_CACHE_DIR", cache)
        .env_remove("VKAO_DEVICE")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
    assert!(!litter.exists(), "the ended run's temporary is gone");
    assert_eq!(std::fs::read(&users).unwrap(), b"mine");
    let names = names_in(&out);
    let links: Vec<&String> = names.iter().filter(|n| n.starts_with('.')).collect();
    let user_files = 1;
    assert_eq!(
        links.len(),
        outputs.len() * 33 + 1 + user_files,
        "{names:?}"
    );
    assert!(
        links
            .iter()
            .all(|l| out.join(l).is_symlink() || out.join(l) == users),
        "{names:?}"
    );
    let mut files: Vec<&String> = names.iter().filter(|n| !n.starts_with('.')).collect();
    files.sort();
    let mut expected = outputs.to_vec();
    expected.sort();
    assert_eq!(files, expected);
    assert_eq!(read_exr(&out.join("ao-gtao.exr")).0, 16);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// 64-bit FNV-1a, written here from its definition (not vkao's code).
fn fnv1a64(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h = (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Checks that `out` holds exactly one complete set: the manifest and the files it lists,
/// each of its listed size and checksum. Returns the listed names in order.
fn assert_complete_set(out: &Path, manifest: &str) -> Vec<String> {
    let report = read_json(&out.join(manifest));
    let mut listed = Vec::new();
    for entry in report["outputs"].as_array().unwrap() {
        let name = entry["file"].as_str().unwrap();
        let bytes = std::fs::read(out.join(name)).unwrap();
        assert_eq!(entry["bytes"], bytes.len() as u64, "{name}");
        assert_eq!(entry["fnv1a64"], fnv1a64(&bytes), "{name}");
        listed.push(name.to_string());
    }
    let mut expected: Vec<String> = listed.clone();
    expected.push(manifest.to_string());
    expected.sort();
    assert_eq!(names_in(out), expected);
    listed
}

#[test]
fn a_failed_run_leaves_the_earlier_set_whole_and_a_later_one_replaces_it() {
    let dir = temp_dir("output-set");
    let out = dir.join("out");
    let render = |methods: &str| {
        vkao(&[
            "render",
            "--scene",
            "builtin:boxes",
            "--width",
            "16",
            "--height",
            "12",
            "--method",
            methods,
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let first_set = [
        "depth.exr",
        "depth.png",
        "ao-ssao.exr",
        "ao-ssao.png",
        "ao-gtao.exr",
        "ao-gtao.png",
        "report.html",
    ];
    let first = render("ssao,gtao");
    assert!(first.status.success(), "{first:?}");
    assert_eq!(assert_complete_set(&out, "report.json"), first_set);
    // The injected failure: a directory where the second run writes ao-hbao.png.
    std::fs::create_dir(out.join("ao-hbao.png")).unwrap();
    let second = render("hbao,gtao");
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    // Found before any work (the late form of the same failure, at the set's final move,
    // is lib's output tests'; a late write failure is the file-size test's below).
    assert_eq!(
        stderr.trim_end(),
        format!(
            "error: cannot write into {}: {} is a folder, where vkao writes a file of that name",
            out.display(),
            out.join("ao-hbao.png").display()
        ),
    );
    // The first run's set is whole, checksums and all, beside the directory; nothing of the
    // second run is left, its staging folder included.
    assert!(out.join("ao-hbao.png").is_dir());
    std::fs::remove_dir(out.join("ao-hbao.png")).unwrap();
    assert_eq!(assert_complete_set(&out, "report.json"), first_set);
    let third = render("hbao,gtao");
    assert!(third.status.success(), "{third:?}");
    assert_eq!(
        assert_complete_set(&out, "report.json"),
        [
            "depth.exr",
            "depth.png",
            "ao-hbao.exr",
            "ao-hbao.png",
            "ao-gtao.exr",
            "ao-gtao.png",
            "report.html"
        ]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A render of the boxes into `out` at `width` x `width / 2` with gtao only.
fn boxes_render(out: &Path, width: u32) -> Command {
    let cache = std::env::temp_dir().join(format!("vkao-cli-cache-{}", std::process::id()));
    let mut command = Command::new(env!("CARGO_BIN_EXE_vkao"));
    command
        .args(["render", "--scene", "builtin:boxes", "--method", "gtao"])
        .args(["--width", &width.to_string()])
        .args(["--height", &(width / 2).to_string()])
        .arg("--out")
        .arg(out)
        .env_remove("VKAO_DEVICE")
        .env("VKAO_CACHE_DIR", cache);
    command
}

/// Every entry in `dir` with its bytes (none for a folder).
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    names_in(dir)
        .into_iter()
        .map(|name| {
            let bytes = std::fs::read(dir.join(&name)).unwrap_or_default();
            (name, bytes)
        })
        .collect()
}

#[cfg(target_os = "linux")]
#[test]
fn a_signal_while_the_set_is_written_leaves_the_last_set_whole_and_nothing_of_its_own() {
    use std::os::unix::process::ExitStatusExt;
    let dir = temp_dir("signals");
    let out = dir.join("out");
    let first = boxes_render(&out, 16).output().unwrap();
    assert!(first.status.success(), "{first:?}");
    let before = contents(&out);
    for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGALRM] {
        // The signal is sent as soon as the staging folder appears, while the (large) set
        // is being written into it; a run that finished before it was seen is run again
        // larger.
        let mut caught = false;
        for width in [1280, 2560, 4096] {
            let mut child = boxes_render(&out, width)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap();
            let staged = loop {
                if names_in(&out)
                    .iter()
                    .any(|n| n.starts_with(".staging.vkao-"))
                {
                    break true;
                }
                if child.try_wait().unwrap().is_some() {
                    break false;
                }
                std::thread::sleep(std::time::Duration::from_millis(1));
            };
            if staged {
                // SAFETY: kill sends a signal to the child's pid, which we have not reaped.
                assert_eq!(unsafe { libc::kill(child.id() as i32, signal) }, 0);
            }
            let ended = child.wait_with_output().unwrap();
            if !staged {
                assert!(ended.status.success(), "{ended:?}");
                continue;
            }
            assert_eq!(ended.status.signal(), Some(signal), "{ended:?}");
            assert!(ended.stderr.is_empty(), "{ended:?}");
            caught = true;
            break;
        }
        assert!(
            caught,
            "no run was slow enough to be signalled while writing"
        );
        assert!(contents(&out) == before, "{:?}", names_in(&out));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[cfg(target_os = "linux")]
#[test]
fn a_file_size_limit_is_one_error_line_and_leaves_the_last_set_whole() {
    use std::os::unix::process::CommandExt;
    let dir = temp_dir("file-size");
    let out = dir.join("out");
    let first = boxes_render(&out, 16).output().unwrap();
    assert!(first.status.success(), "{first:?}");
    let before = contents(&out);
    let mut command = boxes_render(&out, 320);
    // SAFETY: the closure runs in the child between fork and exec and only calls
    // setrlimit, which is async-signal-safe.
    unsafe {
        command.pre_exec(|| {
            let limit = libc::rlimit {
                rlim_cur: 8192,
                rlim_max: 8192,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &limit) == 0 {
                Ok(())
            } else {
                Err(std::io::Error::last_os_error())
            }
        });
    }
    let limited = command.output().unwrap();
    let stderr = String::from_utf8_lossy(&limited.stderr);
    assert_eq!(limited.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with("error: cannot write ") && stderr.contains("File too large"),
        "{stderr}"
    );
    assert!(contents(&out) == before, "{:?}", names_in(&out));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn timing_lists_its_files_in_its_report() {
    let dir = temp_dir("sets");
    let out = dir.join("out");
    let output = vkao(&[
        "timing",
        "--scene",
        "builtin:boxes",
        "--sizes",
        "16x12",
        "--frames",
        "1",
        "--warmup",
        "0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{output:?}");
    assert_eq!(assert_complete_set(&out, "timing.json"), ["timing.png"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_cache_entry_whose_body_is_not_its_own_is_recomputed() {
    let dir = temp_dir("cache-body");
    let cache = dir.join("cache");
    let out = dir.join("out");
    let args = cached_reference_render(&out);
    let env = [("VKAO_CACHE_DIR", cache.to_str().unwrap())];
    let run = || {
        let output = vkao_with_env(&args, &env);
        assert!(output.status.success(), "{output:?}");
        let report = read_json(&out.join("report.json"));
        let image = read_exr(&out.join("ao-reference.exr")).2;
        (report["reference"]["from_cache"].as_bool().unwrap(), image)
    };
    let (cached, computed) = run();
    assert!(!cached);
    assert!(computed.iter().any(|&k| k < 0.9), "the corner is occluded");
    let entry = std::fs::read_dir(&cache)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let intact = std::fs::read(&entry).unwrap();
    assert_eq!(run(), (true, computed.clone()));
    // The header kept, the body zeros (k_A = 0 everywhere, plausible values): recomputed,
    // and the entry rewritten; then one flipped bit in the body.
    let header = 32;
    let mut zeros = intact.clone();
    zeros[header..].fill(0);
    let mut flipped = intact.clone();
    flipped[header + 13] ^= 0x01;
    for corrupted in [zeros, flipped] {
        std::fs::write(&entry, &corrupted).unwrap();
        assert_eq!(run(), (false, computed.clone()));
        assert_eq!(std::fs::read(&entry).unwrap(), intact);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_text_argument_that_is_not_utf8_names_its_flag() {
    use std::os::unix::ffi::OsStrExt;
    for flag in ["--scene", "--method", "--preset", "--device"] {
        let output = Command::new(env!("CARGO_BIN_EXE_vkao"))
            .args([std::ffi::OsStr::new("render"), std::ffi::OsStr::new(flag)])
            .arg(std::ffi::OsStr::from_bytes(b"caf\xe9"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{flag}: {stderr}");
        assert_eq!(
            stderr,
            format!("error: {flag} must be UTF-8 text, got `caf\u{fffd}`\n")
        );
    }
}

#[test]
fn an_obj_with_a_byte_order_mark_keeps_its_first_vertex() {
    let (dir, path) = write_obj("bom", "\u{feff}v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    let out = dir.join("out");
    let output = vkao(&[
        "render",
        "--scene",
        &path,
        "--width",
        "8",
        "--height",
        "8",
        "--method",
        "none",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{output:?}");
    let report = read_json(&out.join("report.json"));
    assert_eq!(report["scene"]["vertices"], 3);
    assert_eq!(report["scene"]["triangles"], 1);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn figures_over_no_pixels_are_no_figures() {
    // Looking straight up from the plane: nothing but sky, so nothing to compare.
    let dir = temp_dir("no-pixels");
    let out = dir.join("out");
    let output = vkao(&[
        "render",
        "--scene",
        "builtin:plane",
        "--eye",
        "0,1,0",
        "--target",
        "0,10,0",
        "--up",
        "1,0,0",
        "--width",
        "16",
        "--height",
        "12",
        "--method",
        "gtao,reference",
        "--spp",
        "4",
        "--no-cache",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{output:?}");
    let stdout = String::from_utf8_lossy(&output.stdout);
    // The error table's row (the last line about gtao; the pass times come first).
    let line = stdout
        .lines()
        .rev()
        .find(|l| l.trim_start().starts_with("gtao "))
        .unwrap();
    assert!(line.ends_with("no pixels"), "{stdout}");
    let report = read_json(&out.join("report.json"));
    for set in ["all", "interior"] {
        assert_eq!(
            report["errors"]["gtao"][set],
            serde_json::json!({"pixels": 0, "rmse": null, "mae": null, "bias": null,
                "p99": null, "psnr": null}),
            "{set}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_view_near_the_limits_of_f32_warns_and_records_it() {
    let dir = temp_dir("precision-warning");
    let out = dir.join("out");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "render",
            "--width",
            "16",
            "--height",
            "12",
            "--method",
            "gtao",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        vkao(&args)
    };
    let output = run(&["--near", "1e-4"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    // The courtyard's farthest corner is 20.53 units away: depth steps of 1.23% there,
    // 0.14 pixels wide at 12 pixels over 60 degrees.
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(
        lines,
        [
            "warning: standard Z with --near 1e-4 stores depth in steps of 1.22% of the distance at 20.53 units (the farthest geometry); the AO may be off by about as much (see docs/robustness.md); --reverse-z, or a --near of 1.2e-3 or more, avoids it",
            "warning: the default fov-y 60 over 12 pixels makes one 32-bit depth step 0.14 pixels wide at 20.53 units; hbao and gtao may darken open surfaces (--reverse-z makes the step far smaller)",
        ],
        "{stderr}"
    );
    let report = read_json(&out.join("report.json"));
    let recorded: Vec<String> = lines
        .iter()
        .map(|l| l.strip_prefix("warning: ").unwrap().to_string())
        .collect();
    assert_eq!(report["warnings"], serde_json::json!(recorded));
    // The same view in reversed Z holds its depth: no warning.
    let output = run(&["--near", "1e-4", "--reverse-z"]);
    assert!(output.status.success());
    assert_eq!(String::from_utf8_lossy(&output.stderr), "");
    assert_eq!(
        read_json(&out.join("report.json"))["warnings"],
        serde_json::json!([])
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn long_work_announces_each_stage_and_the_memory_estimate_up_front() {
    let dir = temp_dir("stages");
    let out = dir.join("out");
    let output = vkao(&[
        "render",
        "--scene",
        "builtin:boxes",
        "--width",
        "16",
        "--height",
        "12",
        "--frames",
        "3",
        "--method",
        "all",
        "--spp",
        "4",
        "--no-cache",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{output:?}");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    // In order, before the results: the frame and its memory, the frames, the reference.
    assert!(
        lines[0].starts_with("frame: 16x12 (48x44 rendered), about ")
            && lines[0].contains(" of device memory and "),
        "{stdout}"
    );
    assert!(lines[1].starts_with("rendered 3 frames in "), "{stdout}");
    assert_eq!(
        lines[2],
        "reference: 16x12 at 4 spp, up to 0.001 Mrays (unless cached)"
    );
    // Then the march, over the last frame's depth buffer.
    assert_eq!(lines[3], "marched: 4 rays per pixel over the depth buffer");
    assert!(
        lines[4].starts_with("marched: ") && lines[4].ends_with(" s"),
        "{stdout}"
    );
    assert!(lines[5].starts_with("device: "), "{stdout}");
    assert!(lines[6].starts_with("cpu: "), "{stdout}");
    // The estimate is in the report: readbacks of 48 x 44 of linear depth (4 bytes a
    // pixel) and of 16 x 12 of each method's AO (2 bytes); at 48 x 44 the D32 depth and linear depth (4
    // each), the R16F AO and the one-pass denoise's temporary (2 each) and gtao's weights
    // (4), and the mesh, against heaps the device reports.
    let report = read_json(&out.join("report.json"));
    let memory = &report["memory"];
    assert_eq!(
        memory["estimate"]["readback_bytes"],
        4 * 48 * 44 + METHODS * 2 * 16 * 12
    );
    let device = memory["estimate"]["device_bytes"].as_u64().unwrap();
    let triangles = report["scene"]["triangles"].as_u64().unwrap();
    let vertices = report["scene"]["vertices"].as_u64().unwrap();
    assert_eq!(
        device,
        (4 + 4 + 2 + 2 + 4) * 48 * 44 + 12 * (vertices + triangles)
    );
    assert!(memory["device"]["total"].as_u64().unwrap() > device);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn geometric_normals_are_a_flag_and_the_report_says_which_normals_ran() {
    let dir = temp_dir("normals");
    let out = dir.join("out");
    let output = vkao(&[
        "render",
        "--validate",
        "--scene",
        "builtin:boxes",
        "--width",
        "48",
        "--height",
        "32",
        "--method",
        "gtao,reference",
        "--spp",
        "16",
        "--normals",
        "geometric",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_clean_success("--normals geometric: ", &output);
    let report = read_json(&out.join("report.json"));
    assert_eq!(report["settings"]["normals"], "given", "{report:#}");
    let rmse = report["errors"]["gtao"]["all"]["rmse"].as_f64().unwrap();
    assert!(rmse > 0.0 && rmse < 0.2, "{rmse}");
    let message = expect_error("normals-bad", &["--normals", "given"]);
    assert!(message.contains("--normals"), "{message}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_camera_path_renders_every_frame_with_its_own_reference_and_accumulation() {
    let dir = temp_dir("path");
    let out = dir.join("out");
    let output = vkao(&[
        "render",
        "--validate",
        "--scene",
        "builtin:boxes",
        "--width",
        "32",
        "--height",
        "20",
        "--method",
        "gtao,reference",
        "--spp",
        "16",
        "--frames",
        "4",
        "--temporal",
        "8",
        "--path",
        "orbit:2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_clean_success("--path orbit: ", &output);
    let report = read_json(&out.join("report.json"));
    assert_eq!(report["settings"]["temporal_frames"], 8);
    let frames = report["path"]["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 4);
    // Each frame has its own camera, a time and an error against its own reference.
    let eyes: Vec<String> = frames.iter().map(|f| f["eye"].to_string()).collect();
    assert!(eyes.windows(2).all(|w| w[0] != w[1]), "{eyes:?}");
    for frame in frames {
        assert!(frame["gpu_ms"].as_f64().unwrap() > 0.0);
        let rmse = frame["errors"]["gtao"]["all"]["rmse"].as_f64().unwrap();
        assert!(rmse > 0.0 && rmse < 0.3, "{frame}");
    }
    // The last frame's camera is the report's view.
    assert_eq!(report["camera"]["eye"], frames[3]["eye"]);
    let passes: Vec<&str> = report["passes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    // The default one-pass denoise accumulates in the same dispatch, and gtao samples half
    // slices.
    assert!(passes.contains(&"gtao.temporal_denoise"), "{passes:?}");
    // Every method whose description takes half slices would (gtao).
    let halves: Vec<&str> = Method::ALL
        .into_iter()
        .filter(|m| m.spec().half_slices)
        .map(Method::name)
        .collect();
    assert_eq!(report["settings"]["half_slices"], serde_json::json!(halves));
    assert!(!passes.contains(&"gtao.denoise"), "{passes:?}");
    for (args, expected) in [
        (&["--path", "spin:3"][..], "--path must be orbit:DEGREES"),
        (
            &["--path", "orbit:fast"][..],
            "--path orbit:DEGREES takes a finite number",
        ),
        (
            &["--temporal", "999"][..],
            "--temporal must be between 0 and 256",
        ),
        // The third frame's eye is not a number: refused before anything is rendered,
        // naming the frame.
        (
            &["--path", "orbit:1e308", "--frames", "3"][..],
            "invalid path: frame 2 of 3: invalid camera",
        ),
    ] {
        let message = expect_error("path-bad", args);
        assert!(message.contains(expected), "{message}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_path_bench_reports_every_frame_the_settled_error_and_the_disoccluded_pixels() {
    let dir = temp_dir("path-bench");
    let out = dir.join("out");
    let bench = |path: &str, out: &Path| {
        vkao(&[
            "bench",
            "--validate",
            "--scene",
            "builtin:boxes",
            "--width",
            "48",
            "--height",
            "30",
            "--spp",
            "16",
            "--frames",
            "4",
            "--temporal",
            "8",
            "--path",
            path,
            "--out",
            out.to_str().unwrap(),
        ])
    };
    // An earlier ordinary bench's files in the folder are removed: it holds one run's set.
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("compare.png"), b"stale").unwrap();
    assert_clean_success("bench --path orbit:3", &bench("orbit:3", &out));
    assert_eq!(
        assert_complete_set(&out, "bench.json"),
        [
            "bench.md",
            "path.csv",
            "errors.png",
            "pareto.png",
            "report.html"
        ]
    );
    let report = read_json(&out.join("bench.json"));
    assert_eq!(report["cameras"].as_array().unwrap().len(), 4);
    assert_eq!(report["temporal_frames"], 8);
    let rows = report["rows"].as_array().unwrap();
    assert_eq!(rows.len(), METHODS * 4 * 2);
    let disoccluded = rows[0]["disoccluded"]["pixels"].as_u64().unwrap();
    for row in rows {
        let frames = row["frames"].as_array().unwrap();
        assert_eq!(frames.len(), 4);
        let rmse: Vec<f64> = frames.iter().map(|f| f["rmse"].as_f64().unwrap()).collect();
        assert!(rmse.iter().all(|e| (0.0..0.3).contains(e)), "{row}");
        // Settled: the mean over the last half of the frames.
        let settled = row["settled_rmse"].as_f64().unwrap();
        assert!((settled - (rmse[2] + rmse[3]) / 2.0).abs() < 1e-12, "{row}");
        // Frame 0 has no previous frame; the orbit uncovers pixels in every later one, the
        // same for every configuration (the geometry decides, not the method).
        assert_eq!(frames[0]["disoccluded"], 0);
        assert!(frames[1..]
            .iter()
            .all(|f| f["disoccluded"].as_u64().unwrap() > 0));
        assert_eq!(row["disoccluded"]["pixels"].as_u64().unwrap(), disoccluded);
        let passes: Vec<&str> = row["passes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["name"].as_str().unwrap())
            .collect();
        let method = row["method"].as_str().unwrap();
        let accumulates = row["temporal_frames"] != 0;
        // The bench's rows denoise in one pass, which accumulates where the row does.
        let (denoise, accumulating) = (
            format!("{method}.denoise"),
            format!("{method}.temporal_denoise"),
        );
        assert_eq!(
            (
                passes.contains(&denoise.as_str()),
                passes.contains(&accumulating.as_str())
            ),
            (!accumulates, accumulates),
            "{passes:?}"
        );
    }
    // Rows come in pairs, without accumulation and with it. Accumulation starts from the
    // frame alone (tests/temporal.rs checks it bit for bit): its first frame differs from
    // the per-frame row's only by the blur at half the radius.
    for pair in rows.chunks(2) {
        assert_eq!(
            (
                pair[0]["temporal_frames"].as_u64(),
                pair[1]["temporal_frames"].as_u64()
            ),
            (Some(0), Some(8))
        );
        let first = |row: &serde_json::Value| row["frames"][0]["rmse"].as_f64().unwrap();
        assert!((first(&pair[0]) - first(&pair[1])).abs() < 0.01, "{pair:?}");
    }
    // The side-by-side cost: every method's kernel both ways, the accumulating denoise and
    // the denoise without accumulation were timed; with the one-pass denoise no other pass
    // denoises under accumulation.
    let costs = report["accumulation_cost"].as_array().unwrap();
    assert_eq!(costs.len(), METHODS);
    for cost in costs {
        for key in [
            "kernel_ms",
            "kernel_alone_ms",
            "temporal_ms",
            "blur_alone_ms",
        ] {
            assert!(cost[key].as_f64().unwrap() > 0.0, "{key}: {cost}");
        }
        assert_eq!(cost["blur_ms"].as_f64(), Some(0.0), "{cost}");
    }
    let csv = std::fs::read_to_string(out.join("path.csv")).unwrap();
    assert_eq!(csv.lines().count(), rows.len() * 4 + 1);
    let table = std::fs::read_to_string(out.join("bench.md")).unwrap();
    assert_eq!(
        table.lines().filter(|l| l.starts_with("| ")).count(),
        rows.len() + 1 + costs.len() + 1
    );
    // A still camera uncovers nothing.
    let still = dir.join("still");
    assert_clean_success("bench --path orbit:0", &bench("orbit:0", &still));
    let report = read_json(&still.join("bench.json"));
    for row in report["rows"].as_array().unwrap() {
        assert_eq!(row["disoccluded"]["pixels"], 0, "{row}");
    }
    // A path bench has no rows a --baseline could compare with.
    let refused = vkao(&["bench", "--path", "orbit:1", "--baseline", "old.json"]);
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{stderr}");
    let first = stderr.lines().next().unwrap_or_default();
    assert!(
        first.starts_with("error: ") && first.contains("--baseline"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn render_with_bent_normals_writes_them_and_their_angle_to_the_references() {
    let dir = temp_dir("bent");
    let out = dir.join("out");
    let output = vkao(&[
        "render",
        "--validate",
        "--scene",
        "builtin:corner",
        "--width",
        "48",
        "--height",
        "32",
        "--method",
        "ssao,gtao,reference",
        "--bent-normals",
        "--spp",
        "64",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = assert_clean_success("--bent-normals", &output);
    // ssao has none; gtao and the reference do, as float EXR and PNG.
    let files = assert_complete_set(&out, "report.json");
    for name in [
        "bent-gtao.exr",
        "bent-gtao.png",
        "bent-reference.exr",
        "bent-reference.png",
    ] {
        assert!(
            files.iter().any(|f| f == name),
            "{name} missing from {files:?}"
        );
    }
    assert!(!out.join("bent-ssao.exr").exists());
    let report = read_json(&out.join("report.json"));
    assert_eq!(report["settings"]["bent_normals"], true);
    let gtao = &report["bent_normal_errors"]["gtao"];
    assert!(report["bent_normal_errors"]["ssao"].is_null(), "{report}");
    let baseline = &report["bent_normal_baseline"];
    let (mean, unbent) = (
        gtao["mean_degrees"].as_f64().unwrap(),
        baseline["mean_degrees"].as_f64().unwrap(),
    );
    assert!(gtao["pixels"].as_u64().unwrap() > 100, "{report}");
    // Both within a few degrees here (tests/bent_normals.rs holds them to the exact
    // integral; at 64 rays a pixel the reference's own direction is good to a degree or two).
    assert!(
        mean < 5.0 && unbent < 5.0,
        "gtao {mean}, the normal {unbent}"
    );
    assert!(stdout.contains("gtao     bent normals"), "{stdout}");
    // The EXR holds unit vectors on geometry and zero on background.
    let (w, h, bent) = read_exr_rgb(&out.join("bent-gtao.exr"));
    assert_eq!((w, h), (48, 32));
    for v in bent {
        let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        assert!(len == 0.0 || (len - 1.0).abs() < 2e-3, "{v:?}");
    }
    // Bent normals are not upsampled: half resolution refuses them.
    let message = expect_error("bent-half", &["--bent-normals", "--resolution", "half"]);
    assert!(
        message.contains("--resolution must be `full` with bent normals"),
        "{message}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn read_exr_rgb(path: &Path) -> (u32, u32, Vec<[f32; 3]>) {
    let image = image::open(path).unwrap().to_rgb32f();
    let (w, h) = image.dimensions();
    (w, h, image.pixels().map(|p| p.0).collect())
}

#[test]
fn render_marches_the_depth_buffer_beside_the_reference() {
    let dir = temp_dir("marched");
    let run = |tag: &str, extra: &[&str]| {
        let out = dir.join(tag);
        let mut args = vec![
            "render",
            "--scene",
            "builtin:boxes",
            "--width",
            "48",
            "--height",
            "27",
            "--spp",
            "32",
            "--validate",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let stdout = assert_clean_success(&format!("{tag}: "), &vkao(&args));
        (out, stdout)
    };
    let (out, stdout) = run("all", &["--method", "gtao,marched,reference"]);
    for name in [
        "ao-marched.exr",
        "ao-marched.png",
        "error-marched.exr",
        "error-marched.png",
    ] {
        assert!(out.join(name).is_file(), "{name}");
    }
    let (w, h, marched) = read_exr(&out.join("ao-marched.exr"));
    assert_eq!((w, h), (48, 27));
    assert!(marched.iter().all(|k| (0.0..=1.0).contains(k)));
    assert!(
        marched.iter().any(|&k| k < 0.9),
        "the boxes occlude the floor"
    );
    let report = read_json(&out.join("report.json"));
    assert_eq!(
        report["methods"],
        serde_json::json!(["gtao", "marched", "reference"])
    );
    let rmse = report["errors"]["marched"]["interior"]["rmse"]
        .as_f64()
        .unwrap();
    assert!(rmse > 0.0 && rmse < 0.1, "{rmse}");
    assert!(
        stdout
            .lines()
            .any(|l| l.trim_start().starts_with("marched ") && l.contains(" - ")),
        "the march's row has no GPU time: {stdout}"
    );
    // Alone, it is an image without an error; a thinner slab (the kernels' --thickness)
    // occludes less.
    let (alone, _) = run("alone", &["--method", "marched"]);
    assert!(!alone.join("ao-reference.exr").exists() && !alone.join("error-marched.exr").exists());
    assert_eq!(read_exr(&alone.join("ao-marched.exr")).2, marched);
    let (thin, _) = run("thin", &["--method", "marched", "--thickness", "0.05"]);
    let thinner = read_exr(&thin.join("ao-marched.exr")).2;
    let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
    assert!(mean(&thinner) > mean(&marched) + 0.005);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_over_a_set_measures_every_scene_and_takes_the_error_apart() {
    let dir = temp_dir("set");
    let manifest = dir.join("set.json");
    // A scene file beside the manifest (named relative to it) and a built-in scene.
    std::fs::write(
        dir.join("step.obj"),
        "v -4 0 -4\nv 4 0 -4\nv 4 0 4\nv -4 0 4\nf 1 2 3 4\n\
         v -1 0 -1\nv 1 0 -1\nv 1 1 -1\nv -1 1 -1\nf 5 6 7 8\n",
    )
    .unwrap();
    std::fs::write(
        &manifest,
        r#"{"name": "tiny", "scenes": [
            {"name": "wall", "scene": "step.obj", "eye": [0, 1.2, 1.5], "target": [0, 0.3, -1],
             "near": 0.05, "radius": 1.0, "features": ["overhang"]},
            {"name": "boxes", "scene": "builtin:boxes"}]}"#,
    )
    .unwrap();
    let out = dir.join("out");
    let args = [
        "bench",
        "--set",
        manifest.to_str().unwrap(),
        "--width",
        "64",
        "--height",
        "36",
        "--guard-band",
        "4",
        "--frames",
        "1",
        "--warmup",
        "0",
        "--spp",
        "16",
        "--validate",
        "--out",
        out.to_str().unwrap(),
    ];
    assert_clean_success("set: ", &vkao(&args));
    let report = read_json(&out.join("set.json"));
    assert_eq!(report["set"], "tiny");
    let scenes = report["scenes"].as_array().unwrap();
    assert_eq!(scenes.len(), 2);
    assert_eq!(scenes[0]["name"], "wall");
    assert_eq!(scenes[0]["triangles"], 4);
    assert_eq!(scenes[0]["radius"], 1.0);
    for scene in scenes {
        let keys: Vec<&str> = scene["rows"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["config"]["key"].as_str().unwrap())
            .collect();
        assert_eq!(keys.len(), 33, "{keys:?}");
        assert!(keys.contains(&"gtao limit off Tinf") && keys.contains(&"hbao medium half"));
        // gtao's limit from the march's input: the prepass's geometric normals.
        let given = scene["rows"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["config"]["key"] == "gtao limit off T0.5 normals geometric")
            .unwrap();
        assert_eq!(given["config"]["bench"]["normals"], "given", "{given}");
        assert_eq!(scene["marched"].as_array().unwrap().len(), 5);
        let parts = scene["decomposition"].as_array().unwrap();
        assert_eq!(parts.len(), METHODS);
        for part in parts {
            for field in ["total_rmse", "model_rmse", "sampling_rmse", "denoise_shift"] {
                assert!(part[field].is_number(), "{field}: {part}");
            }
        }
        let noise = scene["reference_noise"].as_f64().unwrap();
        assert!(noise > 0.0 && noise < 0.2, "{noise}");
    }
    // The summary: a mean over both scenes for every kernel row and every slab of the march.
    let summary = report["summary"].as_array().unwrap();
    assert_eq!(summary.len(), 33 + 5);
    let mean = |key: &str| {
        let row = summary.iter().find(|r| r["key"] == key).unwrap();
        row["mean_rmse"].as_f64().unwrap()
    };
    let rmse = |scene: usize, key: &str| {
        let rows = scenes[scene]["rows"].as_array().unwrap();
        let row = rows.iter().find(|r| r["config"]["key"] == key).unwrap();
        row["interior"]["rmse"].as_f64().unwrap()
    };
    let key = "gtao medium single";
    assert!((mean(key) - (rmse(0, key) + rmse(1, key)) / 2.0).abs() < 1e-12);
    let md = std::fs::read_to_string(out.join("set.md")).unwrap();
    assert!(
        md.contains("| configuration | wall | boxes | mean | worst | mean ms |"),
        "{md}"
    );
    assert!(md.contains("| marched T0.5 |") && md.contains("## The error taken apart"));
    assert!(
        md.contains("| marched best | gtao best, geometric normals |"),
        "{md}"
    );
    // Refused: a set that does not exist, and --set with a scene of its own.
    for (tag, extra, expected) in [
        (
            "set-missing",
            &["--set", "nowhere.json"][..],
            "not `builtin` nor a readable manifest",
        ),
        (
            "set-scene",
            &["--set", "builtin", "--scene", "builtin:plane"][..],
            "cannot be used with",
        ),
    ] {
        let err_out = dir.join(tag);
        let mut all = vec!["bench", "--out", err_out.to_str().unwrap()];
        all.extend_from_slice(extra);
        let output = vkao(&all);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{tag}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{tag}: {stderr}");
        assert!(stderr.contains(expected), "{tag}: {stderr}");
        assert!(!err_out.exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `vkao count-ops --class CLASS INPUT --out OUT`.
fn count_ops(class: &str, input: &Path, out: &Path) -> Output {
    vkao(&[
        "count-ops",
        "--class",
        class,
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
}

#[test]
fn count_ops_writes_the_instrumented_spirv_or_one_error_line_and_nothing() {
    let dir = temp_dir("count-ops");
    let input = Path::new(env!("CARGO_MANIFEST_DIR")).join("../spirv/memory_floor.comp.spv");
    let spirv = std::fs::read(&input).unwrap();
    // The file is the library's instrumentation of the input for the class asked for.
    for (flag, class) in [
        ("image-writes", OpClass::ImageWrites),
        ("basic", OpClass::Basic),
    ] {
        let out = dir.join(format!("{flag}.spv"));
        let output = count_ops(flag, &input, &out);
        assert!(output.status.success(), "{output:?}");
        let written = std::fs::read(&out).unwrap();
        assert_eq!(written, instrument(&spirv, class).unwrap(), "{flag}");
        assert_ne!(written, spirv);
    }
    assert_ne!(
        std::fs::read(dir.join("basic.spv")).unwrap(),
        std::fs::read(dir.join("image-writes.spv")).unwrap()
    );
    // Bytes, with a texel size given for a binding.
    let bytes = dir.join("bytes.spv");
    let output = vkao(&[
        "count-ops",
        "--class",
        "image-read-bytes",
        "--texel-bytes",
        "0.0=2",
        input.to_str().unwrap(),
        "--out",
        bytes.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{output:?}");
    let given = [((0, 0), 2)].into();
    let written = std::fs::read(&bytes).unwrap();
    assert_eq!(
        written,
        instrument_with(&spirv, OpClass::ImageReadBytes, given).unwrap()
    );
    // The size given changes the count: R32F depth is 4 bytes a texel without it.
    assert_ne!(
        written,
        instrument(&spirv, OpClass::ImageReadBytes).unwrap()
    );
    let output = vkao(&[
        "count-ops",
        "--class",
        "image-read-bytes",
        "--texel-bytes",
        "0.0=32",
        input.to_str().unwrap(),
        "--out",
        dir.join("refused.spv").to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("a texel is 1 to 16 bytes, got 32"),
        "{stderr}"
    );
    let garbage = dir.join("garbage.spv");
    std::fs::write(&garbage, b"not SPIR-V").unwrap();
    let missing = dir.join("missing.spv");
    for (input, class, expected) in [
        (&missing, "basic", "error: cannot read"),
        (&garbage, "basic", "cannot instrument SPIR-V"),
        (
            &garbage,
            "everything",
            "error: invalid value 'everything' for '--class",
        ),
    ] {
        let out = dir.join("refused.spv");
        let output = count_ops(class, input, &out);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.contains(expected), "{stderr}");
        assert!(!out.exists(), "{stderr}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
