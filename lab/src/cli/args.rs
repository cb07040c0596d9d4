//! Command-line arguments of the `vkao` binary.

use std::ffi::{OsStr, OsString};
use std::path::PathBuf;
use std::sync::LazyLock;

use clap::{Args, Parser, Subcommand};
use glam::DVec3;
use vkao::settings::controls::Fade;
use vkao::settings::denoise::Denoise;
use vkao::settings::denoise::DEFAULT_BLUR_RADIUS;
use vkao::settings::normals::NormalSource;
use vkao::settings::resolution::Resolution;
use vkao::view::Far;
use vkao::Method;
use vkao_lab::method::LabMethod;

/// `render --method`'s help: the names it takes.
fn method_help() -> &'static str {
    static HELP: LazyLock<String> = LazyLock::new(|| {
        let names: Vec<&str> = LabMethod::all().iter().map(|m| m.name()).collect();
        format!(
            "AO methods, comma-separated: {}; `all` (every one of them); or `none` for depth only",
            names.join(", ")
        )
    });
    &HELP
}

/// `render --method`'s default: every screen-space method.
fn default_methods() -> &'static str {
    static LIST: LazyLock<String> = LazyLock::new(|| Method::ALL.map(Method::name).join(","));
    &LIST
}

/// Screen-space ambient occlusion on raw Vulkan, measured against a ray-traced ground truth.
///
/// With no subcommand, `vkao` runs `render` (its flags may be given directly): by default the
/// built-in `courtyard` scene, written into ./out/.
#[derive(Debug, Parser)]
#[command(name = "vkao", version, propagate_version = true)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,

    #[command(flatten)]
    pub render: RenderArgs,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render depth (and AO) of one view of a scene into --out.
    Render(RenderArgs),
    /// Measure every method's GPU time and error against the reference over presets and
    /// sample counts, into a table, JSON, CSV, a Pareto plot and a comparison strip.
    Bench(BenchArgs),
    /// Run the numerical-stability matrix (scales, translation, depth conventions, grazing
    /// views, stiff frames, radius extremes, degenerate geometry, image sizes, sample counts,
    /// garbage depth input) and print one row per case and method; exits 1 if any fails.
    Stress(StressArgs),
    /// Time every method at its default preset over image sizes, with the shared tile,
    /// direct fetch and a 16 x 16 workgroup side by side; writes timing.json and timing.png.
    Timing(TimingArgs),
    /// Instrument a compute shader's SPIR-V to count what each invocation executes: every
    /// image write then stores the invocation's count of one class of operations so far
    /// (the counter `vkao timing` runs over vkao's kernels, for another program's passes).
    CountOps(CountOpsArgs),
}

/// Everything `vkao count-ops` accepts.
#[derive(Debug, Args)]
pub struct CountOpsArgs {
    /// The compute shader's SPIR-V.
    #[arg(value_name = "IN.spv")]
    pub input: PathBuf,

    /// What to count: arithmetic (`basic`, `transcendental`), image accesses
    /// (`image-reads`, `image-writes`), the bytes they move at each image's texel size
    /// (`image-read-bytes`, `image-write-bytes`) or workgroup-shared memory accesses
    /// (`shared-reads`, `shared-writes`).
    #[arg(long, value_name = "CLASS")]
    pub class: vkao_lab::timing::op_count::OpClass,

    /// The texel size of the image at descriptor set SET, binding BINDING, for the byte
    /// classes (repeatable): needed where its SPIR-V declares no format (HLSL's textures),
    /// and used instead of a declared one.
    #[arg(long, value_name = "SET.BINDING=BYTES", value_parser = parse_texel_bytes)]
    pub texel_bytes: Vec<((u32, u32), u32)>,

    /// Where to write the instrumented SPIR-V.
    #[arg(long, value_name = "OUT.spv")]
    pub out: PathBuf,
}

/// Everything `vkao render` accepts. Camera and projection flags that are not given come
/// from the scene's default view (built-in scenes define one; an OBJ gets a camera framing
/// its bounding box). The view used is written to report.json.
#[derive(Debug, Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub view: ViewArgs,

    #[command(flatten)]
    pub sampling: SamplingArgs,

    #[command(flatten)]
    pub kernel: KernelArgs,

    #[command(flatten)]
    pub reference_args: ReferenceArgs,

    // Its help and default name every method of the lab's list (vkao_lab::method).
    #[arg(long, value_name = "LIST", help = method_help(), default_value = default_methods(), value_parser = Utf8)]
    pub method: String,

    /// Also ray-trace the reference and report every method's error against it (as
    /// `--method ...,reference` does).
    #[arg(long)]
    pub reference: bool,

    /// Render this many frames and report the median, minimum and maximum GPU time of each
    /// pass (1 to 1000); the images are the last frame's.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub frames: u32,

    /// Move the camera along a path over the --frames frames, frame 0 at the view's camera:
    /// `orbit:DEGREES` (about the target, per frame), `dolly:DISTANCE` (towards the
    /// target, per frame) or `file:PATH` (a line `EX,EY,EZ TX,TY,TZ` per frame). report.json
    /// then lists every frame's camera and GPU time and, with the reference (cast for every
    /// frame's view), its errors.
    #[arg(long, value_name = "PATH", value_parser = Utf8)]
    pub path: Option<String>,

    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
}

/// Everything `vkao bench` accepts: the view and the kernel options every configuration
/// shares; the bench varies the method, the sample counts and the blur itself.
#[derive(Debug, Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub view: ViewArgs,

    #[command(flatten)]
    pub kernel: KernelArgs,

    #[command(flatten)]
    pub reference_args: ReferenceArgs,

    /// Frames rendered before timing each configuration.
    #[arg(long, value_name = "N", default_value_t = 2)]
    pub warmup: u32,

    /// Frames timed per configuration (1 to 1000); figures are their medians.
    #[arg(long, value_name = "N", default_value_t = 5)]
    pub frames: u32,

    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR", default_value = "out/bench")]
    pub out: PathBuf,

    /// An earlier run's bench.json to compare with: each row both runs have, the new median over the old with both p5-p95 ranges, marked slower or faster only where the ranges do not overlap; a warning when the devices or drivers differ.
    #[arg(long, value_name = "OLD.json", conflicts_with = "path")]
    pub baseline: Option<PathBuf>,

    /// With --baseline: exit with status 1 when a row marked slower has a median more than RATIO times the baseline's.
    #[arg(long, value_name = "RATIO", requires = "baseline")]
    pub fail_above: Option<f64>,

    /// Measure along a camera path instead (as `vkao render --path`): every method at every preset, with the blur, renders --frames frames along it with temporal accumulation (--temporal N, 16 if not given) and without, each frame against its own reference; bench.md and bench.json then give every row's settled error (mean over the last half of the frames), its error on disoccluded pixels and its time per frame, path.csv every frame's error, errors.png the error per frame and pareto.png the settled error against time. --warmup does not apply.
    #[arg(long, value_name = "PATH", value_parser = Utf8)]
    pub path: Option<String>,

    /// Measure over a set of scenes instead: `builtin` (courtyard, boxes, house, arcade) or a manifest (JSON: {"name", "scenes": [{"name", "scene", "eye", "target", "fov_y", "near", "radius", "features"}]}, scene files relative to it; scripts/compose-rooms writes one). Every method at medium with each denoise and none, at its limit count, at half resolution and with --temporal 16 settled, gtao's limit and the march at slabs 0.25, 0.5, 1, 2 and inf, the reference at --seed and the next seed for its noise, and each method's error taken apart; writes set.md and set.json. --width and --height apply to every scene; the kernel flags too.
    #[arg(long, value_name = "NAME|MANIFEST", value_parser = Utf8, conflicts_with_all = ["path", "baseline", "scene", "eye", "target", "fov_y", "near", "radius"])]
    pub set: Option<String>,
}

/// Everything `vkao timing` accepts.
#[derive(Debug, Args)]
pub struct TimingArgs {
    #[command(flatten)]
    pub view: ViewArgs,

    #[command(flatten)]
    pub kernel: KernelArgs,

    /// Image sizes to time, comma-separated WxH.
    #[arg(long, value_name = "WxH,...", default_value = "640x360,1280x720,1920x1080", value_parser = parse_sizes)]
    pub sizes: Sizes,

    /// Frames rendered before timing each row.
    #[arg(long, value_name = "N", default_value_t = 2)]
    pub warmup: u32,

    /// Frames timed per row (1 to 1000).
    #[arg(long, value_name = "N", default_value_t = 10)]
    pub frames: u32,

    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR", default_value = "out/timing")]
    pub out: PathBuf,

    /// An earlier run's timing.json to compare with: each row both runs have, the new median over the old with both p5-p95 ranges, marked slower or faster only where the ranges do not overlap; a warning when the devices or drivers differ.
    #[arg(long, value_name = "OLD.json")]
    pub baseline: Option<PathBuf>,

    /// With --baseline: exit with status 1 when a row marked slower has a median more than RATIO times the baseline's.
    #[arg(long, value_name = "RATIO", requires = "baseline")]
    pub fail_above: Option<f64>,
}

/// `--sizes`: image sizes in pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct Sizes(pub Vec<(u32, u32)>);

fn parse_sizes(text: &str) -> Result<Sizes, String> {
    text.split(',')
        .map(|size| {
            let (w, h) = size
                .trim()
                .split_once('x')
                .ok_or_else(|| format!("`{size}` is not WxH"))?;
            let parse = |v: &str| {
                v.parse::<u32>()
                    .ok()
                    .filter(|&n| n > 0)
                    .ok_or_else(|| format!("`{size}` is not WxH with positive sizes"))
            };
            Ok((parse(w)?, parse(h)?))
        })
        .collect::<Result<Vec<_>, String>>()
        .and_then(|sizes| {
            // A size twice would be timed twice and give two rows of one key.
            for (i, (w, h)) in sizes.iter().enumerate() {
                if sizes[..i].contains(&(*w, *h)) {
                    return Err(format!("{w}x{h} is given twice"));
                }
            }
            Ok(Sizes(sizes))
        })
}

/// Everything `vkao stress` accepts.
#[derive(Debug, Args)]
pub struct StressArgs {
    /// Enable the Khronos validation layer with synchronization validation.
    #[arg(long)]
    pub validate: bool,

    /// Folder for stress.json (created if missing).
    #[arg(long, value_name = "DIR", default_value = "out/stress")]
    pub out: PathBuf,

    /// Use the first Vulkan device whose name contains SUBSTRING (also VKAO_DEVICE).
    #[arg(long, value_name = "SUBSTRING", value_parser = Utf8)]
    pub device: Option<String>,
}

/// The scene, the camera and the image.
#[derive(Debug, Clone, Args)]
pub struct ViewArgs {
    /// The scene: a Wavefront OBJ path, a glTF 2.0 path (.gltf or .glb), or builtin:NAME (courtyard, plane, corner, boxes, house, arcade).
    #[arg(
        long,
        value_name = "PATH|builtin:NAME",
        default_value = "builtin:courtyard",
        value_parser = Utf8
    )]
    pub scene: String,

    /// Let a glTF scene's buffer URIs name files outside the scene file's folder. By
    /// default each must resolve, symlinks followed, to a file in that folder or below it.
    #[arg(long)]
    pub scene_files_anywhere: bool,

    /// The most memory, in GiB, a scene's geometry may take once read and placed (every
    /// node that places a mesh counting its copy), checked before it is read. Default: the
    /// smaller of 4 GiB and half the host's available memory.
    #[arg(long, value_name = "GIB")]
    pub max_scene_gib: Option<f64>,

    /// Camera position, world units.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_negative_numbers = true)]
    pub eye: Option<DVec3>,

    /// The point the camera looks at.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_negative_numbers = true)]
    pub target: Option<DVec3>,

    /// The camera's up direction [default: 0,1,0].
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_negative_numbers = true)]
    pub up: Option<DVec3>,

    /// Full vertical field of view in degrees [default: the scene's, 60 for built-ins].
    #[arg(long, value_name = "DEGREES", allow_negative_numbers = true)]
    pub fov_y: Option<f64>,

    /// Image width in pixels [default: 960 for render, 320 for bench, 640 for timing's view].
    #[arg(long, value_name = "W")]
    pub width: Option<u32>,

    /// Image height in pixels [default: 540 for render, 180 for bench, 360 for timing's view].
    #[arg(long, value_name = "H")]
    pub height: Option<u32>,

    /// Where the view axis lands in NDC (x right, y down; the view spans -1 to 1): an
    /// asymmetric (off-centre) frustum, or a TAA jitter of (jx, jy) pixels as 2 jx / W,
    /// 2 jy / H. Pixels keep their size; the view looks past its centre.
    #[arg(long, value_name = "X,Y", value_parser = parse_off_centre, allow_negative_numbers = true, default_value = "0,0")]
    pub off_centre: [f64; 2],

    /// Near plane distance (positive).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub near: Option<f64>,

    /// Far plane distance, or `inf` for an infinite far plane.
    #[arg(long, value_name = "F|inf", value_parser = parse_far, allow_negative_numbers = true)]
    pub far: Option<Far>,

    /// Reversed Z: store 1 at the near plane and 0 at the far plane.
    #[arg(long)]
    pub reverse_z: bool,

    /// Occlusion radius in world units [default: the scene's].
    #[arg(long, value_name = "R", allow_negative_numbers = true)]
    pub radius: Option<f64>,

    /// Pixels rendered around the view on each side so that occluders just outside it count;
    /// every output is cropped back to exactly the requested view.
    #[arg(long, value_name = "PIXELS", default_value_t = 16)]
    pub guard_band: u32,

    /// Enable the Khronos validation layer with synchronization validation (also
    /// VKAO_VALIDATE=1); its messages are printed and counted in report.json.
    #[arg(long)]
    pub validate: bool,

    /// Use the first Vulkan device whose name contains SUBSTRING (also VKAO_DEVICE);
    /// otherwise a discrete GPU is preferred.
    #[arg(long, value_name = "SUBSTRING", value_parser = Utf8)]
    pub device: Option<String>,
}

/// Sample counts of the AO methods.
#[derive(Debug, Args)]
pub struct SamplingArgs {
    /// Quality preset: low, medium, high or ultra (samples of ssao/hemi, directions x steps
    /// of hbao/gtao; see the README). Explicit --samples, --directions, --steps override it.
    #[arg(long, value_name = "NAME", default_value = "medium", value_parser = Utf8)]
    pub preset: String,

    /// Samples per pixel of ssao and hemi (1 to 1024) [default: the preset's, 16 for medium].
    #[arg(long, value_name = "N")]
    pub samples: Option<u32>,

    /// Directions of hbao, slices of gtao (1 to 64) [default: the preset's].
    #[arg(long, value_name = "D")]
    pub directions: Option<u32>,

    /// Steps per direction of hbao, per slice side of gtao (1 to 64) [default: the preset's].
    #[arg(long, value_name = "S")]
    pub steps: Option<u32>,
}

/// Options of the kernels and the blur.
#[derive(Debug, Args)]
pub struct KernelArgs {
    /// Tangent bias angle of hbao and gtao in degrees (0 to 60), against self-occlusion on slopes.
    #[arg(
        long,
        value_name = "DEGREES",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub bias: f64,

    /// Occluder thickness behind each depth sample for hbao, gtao and marched, as a fraction
    /// of the radius, or `inf` for the classic infinitely thick heightfield.
    #[arg(long, value_name = "T|inf", default_value = "0.5", value_parser = parse_thickness, allow_negative_numbers = true)]
    pub thickness: Thickness,

    /// The most pixels the radius may project to in hbao and gtao (bounds their cost when the
    /// camera is close).
    #[arg(
        long,
        value_name = "PIXELS",
        default_value_t = 128.0,
        allow_negative_numbers = true
    )]
    pub max_radius_px: f64,

    /// Radius in pixels of the depth-aware blur after each AO kernel (0 to 32); 0 turns the
    /// blur passes off entirely.
    #[arg(long, value_name = "K", default_value_t = DEFAULT_BLUR_RADIUS)]
    pub blur_radius: u32,

    /// How the AO is denoised (while --blur-radius is not 0): `separable`, the blur of that
    /// radius in a horizontal and a vertical pass, or `single`, one pass of 5 x 5 taps whose
    /// weights cancel the kernels' 4 x 4 noise pattern (same depth weights; its footprint
    /// does not follow the radius; with --temporal it also accumulates, in the same pass).
    /// --resolution half keeps the separable blur; bent normals always take it (their own
    /// passes), whichever denoises the AO.
    #[arg(long, value_name = "separable|single", default_value = "single", value_parser = parse_denoise)]
    pub denoise: Denoise,

    /// Read every depth sample from the image instead of the shared-memory tile, and the
    /// blur's taps from the images instead of a shared span (the result is identical).
    /// Without this flag or --shared-tile, CPU devices (lavapipe) read directly, where it
    /// is faster, and GPUs through the tile.
    #[arg(long, conflicts_with = "shared_tile")]
    pub direct_fetch: bool,

    /// Read depth through the shared-memory tile, and the blur through its shared span, on
    /// every device, CPUs included.
    #[arg(long)]
    pub shared_tile: bool,

    /// Where hemi, hbao and gtao take surface normals from: `depth` reconstructs them from
    /// the depth of each pixel's neighbours; `geometric` has the prepass write each
    /// triangle's true normal, which the kernels read instead (as an engine's G-buffer
    /// normals).
    #[arg(long, value_name = "SOURCE", default_value = "depth", value_parser = parse_normals)]
    pub normals: NormalSource,

    /// Temporal accumulation: each pixel averages up to N frames (0 to 256; 0: off). With
    /// `--frames`, each frame then takes the next sample pattern (frame index), and the
    /// images are the last frame's accumulation.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub temporal: u32,

    /// Artistic control: the output is k_A to the power P (0.0625 to 16; 1: off). Any value
    /// but the default departs from the ray-traced reference (`vkao bench` reports the
    /// power that would fit it best).
    #[arg(
        long,
        value_name = "P",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    pub power: f64,

    /// Artistic control: the output is 1 - S (1 - k_A), clamped to [0, 1] (0 to 8; 1: off;
    /// 0 removes AO), after --power. Any value but the default departs from the reference.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    pub intensity: f64,

    /// Artistic control: AO fades out to 1 between the linear view depths NEAR and FAR
    /// (world units, 0 <= NEAR < FAR), after --power and --intensity. Off unless given;
    /// departs from the reference.
    #[arg(long, value_name = "NEAR,FAR", value_parser = parse_fade, allow_negative_numbers = true)]
    pub fade: Option<Fade>,

    /// Artistic control: the sharpness of the blur's depth term (0 to 64; 1: the default):
    /// the depth deviation at which a neighbour stops counting is divided by K, so 0
    /// ignores depth and larger values blur less across slopes and steps. Any value but
    /// the default departs from the reference.
    #[arg(
        long,
        value_name = "K",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    pub blur_sharpness: f64,

    /// Where the AO kernels run: `full` resolution, or `half` the width and height (with
    /// linear depth downsampled to the nearest geometry of each 2 x 2 block, and each
    /// method's result upsampled to full resolution by a depth-aware filter that does not
    /// cross depth steps, after the accumulation and the blur, which run at half size too).
    /// Half resolution reconstructs normals from depth (not with `--normals geometric`).
    #[arg(long, value_name = "full|half", default_value = "full", value_parser = parse_resolution)]
    pub resolution: Resolution,
    /// hemi, hbao and gtao also compute each pixel's bent normal (the cosine-weighted mean
    /// open direction, view space), and so does the reference: `render` writes
    /// bent-METHOD.exr and .png and reports the mean angle to the reference's; `bench`
    /// reports it per row.
    #[arg(long)]
    pub bent_normals: bool,

    /// Side of the AO kernels' square workgroups, in pixels.
    #[arg(long, value_name = "N", default_value_t = 8)]
    pub workgroup: u32,

    /// Pixels of depth loaded into the shared tile around each workgroup, on each side.
    #[arg(long, value_name = "N", default_value_t = 2)]
    pub apron: u32,
}

/// The ray-traced reference.
#[derive(Debug, Args)]
pub struct ReferenceArgs {
    /// Rays per pixel of the reference.
    #[arg(long, value_name = "N", default_value_t = 256)]
    pub spp: u32,

    /// Seed of the reference's sample pattern.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub seed: u64,

    /// Compute the reference even when a cached result exists (the cache is in
    /// $VKAO_CACHE_DIR, else $XDG_CACHE_HOME/vkao, else ~/.cache/vkao).
    #[arg(long)]
    pub no_cache: bool,
}

/// A text value that names its flag when it is not UTF-8 (clap's own message names no
/// argument).
#[derive(Debug, Clone, Copy)]
struct Utf8;

impl clap::builder::TypedValueParser for Utf8 {
    type Value = String;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> Result<String, clap::Error> {
        value.to_str().map(str::to_string).ok_or_else(|| {
            let flag = arg
                .and_then(|a| a.get_long())
                .map_or("a value".to_string(), |l| format!("--{l}"));
            clap::Error::raw(
                clap::error::ErrorKind::InvalidUtf8,
                format!(
                    "{flag} must be UTF-8 text, got `{}`\n",
                    value.to_string_lossy()
                ),
            )
            .with_cmd(cmd)
        })
    }
}

/// The long names of the flags whose values may start with `-` (negative numbers and
/// vectors such as `-1,2,3`): those marked `allow_negative_numbers` in every subcommand;
/// and of every flag that takes a value.
fn value_flags() -> (Vec<String>, Vec<String>) {
    fn collect(cmd: &clap::Command, signed: &mut Vec<String>, valued: &mut Vec<String>) {
        for arg in cmd.get_arguments() {
            let Some(long) = arg.get_long() else {
                continue;
            };
            if arg.is_allow_negative_numbers_set() {
                signed.push(format!("--{long}"));
            }
            if arg.get_action().takes_values() {
                valued.push(format!("--{long}"));
            }
        }
        cmd.get_subcommands()
            .for_each(|sub| collect(sub, signed, valued));
    }
    let (mut signed, mut valued) = (Vec::new(), Vec::new());
    collect(
        &<Cli as clap::CommandFactory>::command(),
        &mut signed,
        &mut valued,
    );
    for names in [&mut signed, &mut valued] {
        names.sort();
        names.dedup();
    }
    (signed, valued)
}

/// The command line with each value that starts with `-` and follows a signed flag joined
/// to it (`--eye -1,2,3` becomes `--eye=-1,2,3`). clap would otherwise take `-1,2,3` for
/// short flags; and no flag may take the next flag for its value (`--radius --out DIR` is a
/// missing radius, not a radius of `--out`), so a value starting with `--` is never joined.
/// A negative number after any other flag that takes a value is joined too, so that clap's
/// error names that flag (`--temporal -1`: an invalid value for `--temporal`), not an
/// unexpected `-1`.
pub fn join_signed_values(args: impl IntoIterator<Item = OsString>) -> Vec<OsString> {
    let (signed, valued) = value_flags();
    let is = |names: &[String], arg: &OsString| {
        arg.to_str().is_some_and(|a| names.iter().any(|s| s == a))
    };
    let mut joined = Vec::new();
    let mut args = args.into_iter().peekable();
    while let Some(arg) = args.next() {
        if arg == "--" {
            joined.push(arg);
            joined.extend(args);
            break;
        }
        let next = args.peek().and_then(|n| n.to_str()).unwrap_or_default();
        let next_is_signed = next.starts_with('-') && !next.starts_with("--");
        let next_is_negative = next
            .strip_prefix('-')
            .is_some_and(|rest| rest.starts_with(|c: char| c.is_ascii_digit() || c == '.'));
        if (is(&signed, &arg) && next_is_signed) || (is(&valued, &arg) && next_is_negative) {
            let mut flag = arg;
            flag.push("=");
            flag.push(args.next().unwrap_or_default());
            joined.push(flag);
        } else {
            joined.push(arg);
        }
    }
    joined
}

/// One finite number of a comma-separated list.
fn finite_number(s: &str) -> Result<f64, String> {
    s.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("`{s}` is not a finite number"))
}

fn parse_vec3(text: &str) -> Result<DVec3, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [x, y, z] = parts[..] else {
        return Err("expected three comma-separated numbers X,Y,Z".into());
    };
    Ok(DVec3::new(
        finite_number(x)?,
        finite_number(y)?,
        finite_number(z)?,
    ))
}

/// Two comma-separated finite numbers; `expected` names them for the error.
fn number_pair(text: &str, expected: &str) -> Result<[f64; 2], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [a, b] = parts[..] else {
        return Err(format!("expected two comma-separated {expected}"));
    };
    Ok([finite_number(a)?, finite_number(b)?])
}

/// `--fade NEAR,FAR`: two numbers (their order and range are checked with the settings).
fn parse_fade(text: &str) -> Result<Fade, String> {
    let [near, far] = number_pair(text, "distances NEAR,FAR")?;
    Ok(Fade { near, far })
}

/// `--texel-bytes SET.BINDING=BYTES`: a binding and its texel size, 1 to 16 bytes.
fn parse_texel_bytes(text: &str) -> Result<((u32, u32), u32), String> {
    let bad = || format!("expected SET.BINDING=BYTES such as 0.2=1, got `{text}`");
    let (binding, bytes) = text.split_once('=').ok_or_else(bad)?;
    let (set, binding) = binding.split_once('.').ok_or_else(bad)?;
    let number = |s: &str| s.trim().parse::<u32>().map_err(|_| bad());
    let bytes = number(bytes)?;
    if !(1..=16).contains(&bytes) {
        return Err(format!("a texel is 1 to 16 bytes, got {bytes}"));
    }
    Ok(((number(set)?, number(binding)?), bytes))
}

/// `--off-centre X,Y`: two NDC coordinates.
fn parse_off_centre(text: &str) -> Result<[f64; 2], String> {
    number_pair(text, "NDC coordinates X,Y")
}

/// `--thickness`: a fraction of the radius, or infinite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thickness(pub Option<f64>);

fn parse_thickness(text: &str) -> Result<Thickness, String> {
    match parse_far(text)? {
        Far::Infinite => Ok(Thickness(None)),
        Far::Finite(t) => Ok(Thickness(Some(t))),
    }
}

fn parse_resolution(text: &str) -> Result<Resolution, String> {
    match text.trim().to_ascii_lowercase().as_str() {
        "full" => Ok(Resolution::Full),
        "half" => Ok(Resolution::Half),
        _ => Err(format!("`{text}` is not `full` or `half`")),
    }
}

fn parse_denoise(text: &str) -> Result<Denoise, String> {
    match text.trim().to_ascii_lowercase().as_str() {
        "separable" => Ok(Denoise::Separable),
        "single" => Ok(Denoise::Single),
        _ => Err(format!("`{text}` is not `separable` or `single`")),
    }
}

fn parse_normals(text: &str) -> Result<NormalSource, String> {
    match text.trim().to_ascii_lowercase().as_str() {
        "depth" => Ok(NormalSource::Depth),
        "geometric" => Ok(NormalSource::Given),
        _ => Err(format!("`{text}` is not `depth` or `geometric`")),
    }
}

fn parse_far(text: &str) -> Result<Far, String> {
    match text.trim().to_ascii_lowercase().as_str() {
        "inf" | "infinity" | "infinite" => Ok(Far::Infinite),
        other => match other.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(Far::Finite(v)),
            _ => Err(format!("`{text}` is not a number or `inf`")),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn joined(args: &[&str]) -> Vec<String> {
        join_signed_values(args.iter().map(OsString::from))
            .into_iter()
            .map(|a| a.into_string().unwrap())
            .collect()
    }

    #[test]
    fn signed_values_join_their_flags_and_flags_never_become_values() {
        assert_eq!(
            joined(&["vkao", "--eye", "-1,2,3", "--radius", "-2", "--out", "-x"]),
            ["vkao", "--eye=-1,2,3", "--radius=-2", "--out", "-x"]
        );
        assert_eq!(
            joined(&["vkao", "--radius", "--out", "d", "--", "--near", "-1"]),
            ["vkao", "--radius", "--out", "d", "--", "--near", "-1"]
        );
        // A negative number after a flag that takes unsigned values joins it too, for
        // clap to name the flag; a value that only starts with `-` does not.
        assert_eq!(
            joined(&["vkao", "--temporal", "-1", "--frames", "-.5", "--out", "-x"]),
            ["vkao", "--temporal=-1", "--frames=-.5", "--out", "-x"]
        );
        let (signed, _) = value_flags();
        for flag in [
            "--eye", "--target", "--up", "--fov-y", "--near", "--far", "--radius",
        ] {
            assert!(signed.iter().any(|s| s == flag), "{flag}: {signed:?}");
        }
        for flag in ["--bias", "--thickness", "--max-radius-px"] {
            assert!(signed.iter().any(|s| s == flag), "{flag}: {signed:?}");
        }
    }

    #[test]
    fn vectors_and_far_planes_parse() {
        assert_eq!(parse_vec3("1, -2.5,3e2"), Ok(DVec3::new(1.0, -2.5, 300.0)));
        assert!(parse_vec3("1,2").is_err());
        assert!(parse_vec3("1,2,nan").is_err());
        assert_eq!(parse_far("inf"), Ok(Far::Infinite));
        assert_eq!(parse_far("250"), Ok(Far::Finite(250.0)));
        assert!(parse_far("far").is_err());
        assert_eq!(parse_sizes("64x36, 8x8"), Ok(Sizes(vec![(64, 36), (8, 8)])));
        assert!(parse_sizes("64x0").is_err() && parse_sizes("wide").is_err());
        assert_eq!(
            parse_sizes("16x9, 8x8,16x9"),
            Err("16x9 is given twice".to_string())
        );
        assert_eq!(parse_normals("geometric"), Ok(NormalSource::Given));
        assert_eq!(parse_normals("Depth"), Ok(NormalSource::Depth));
        assert!(parse_normals("given").is_err());
    }
}
