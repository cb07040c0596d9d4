//! `vkao timing`: the timing table, timing.json and timing.png.

use std::process::ExitCode;

use anyhow::{anyhow, bail, Result};
use vkao_lab::output::OutputSet;
use vkao_lab::report::plot::timing_plot;
use vkao_lab::report::run::{RunHeader, RunSettings};
use vkao_lab::timing::compare::Kind;
use vkao_lab::timing::{run_timing, TimingDocument, TimingReport, TimingRow};

use super::args::TimingArgs;
use super::view::{
    check_out_folder, check_runs, check_view, create_context, create_out_folder, print_validation,
    scene_and_base,
};

/// The environment variable naming a method whose rows time a deliberately slowed kernel
/// (its own, run several times over): for the tests of `--baseline` only.
pub const SLOW_KERNEL_VAR: &str = "VKAO_TEST_SLOW_KERNEL";

/// The files a timing run writes besides `timing.json`, removed from an older set.
const OWNED: [&str; 1] = ["timing.png"];

pub fn run(args: &TimingArgs) -> Result<ExitCode> {
    check_runs(args.frames, args.warmup)?;
    check_out_folder(&args.out, "timing.json", &OWNED.map(String::from))?;
    let baseline = super::baseline::load(args.baseline.as_deref(), args.fail_above, Kind::Timing)?;
    let slowed = match std::env::var(SLOW_KERNEL_VAR) {
        Ok(name) => Some(vkao::Method::named(&name).ok_or_else(|| {
            anyhow!("{SLOW_KERNEL_VAR} must name a screen-space method, got `{name}`")
        })?),
        Err(_) => None,
    };
    let (scene, view, base) = scene_and_base(&args.view, &args.kernel, (640, 360))?;
    if base.resolution != vkao::settings::resolution::Resolution::Full {
        bail!(
            "invalid resolution: vkao timing times its rows at full resolution against their \
             floors and both resolutions side by side itself (resolution scaling); \
             --resolution is for render and bench"
        );
    }
    vkao_lab::report::font::ensure_font()?;
    let ctx = create_context(args.view.validate, args.view.device.as_deref())?;
    let log = ctx.validation().cloned();
    for &(w, h) in &args.sizes.0 {
        let sized = vkao::settings::FrameSettings {
            width: w,
            height: h,
            ..view
        };
        check_view(&ctx, &sized, &scene, &base, false)?;
    }
    let info = ctx.info().clone();
    super::view::say_machine(&info);
    say!(
        "{:<6} {:<11} {:>10} {:>10} {:>9} {:>9} {:>10} {:>9} {:>10} {:>8} {:>10} {:>8} {:>8}",
        "method",
        "variant",
        "size",
        "kernel ms",
        "p5",
        "p95",
        "mem floor",
        "ops/px",
        "alu floor",
        "ratio",
        "frame ms",
        "reads/px",
        "shm r/px"
    );
    let report = run_timing(
        &ctx,
        &scene.mesh,
        view,
        &args.sizes.0,
        args.warmup,
        args.frames,
        &base,
        slowed,
        |r| {
            say!(
                "{:<6} {:<11} {:>10} {:>10.3} {:>9.3} {:>9.3} {:>10.3} {:>9.0} {:>10.3} {:>8.2} {:>10.3} {:>8.1} {:>8.1}",
                r.method.name(),
                r.variant,
                format!("{}x{}", r.width, r.height),
                r.kernel_ms.median,
                r.kernel_ms.p5,
                r.kernel_ms.p95,
                r.memory_floor_ms,
                r.ops_per_pixel.basic + r.ops_per_pixel.transcendental,
                r.arithmetic_floor_ms,
                r.floor_ratio,
                r.frame_ms.median,
                r.traffic_per_pixel.image_reads,
                r.traffic_per_pixel.shared_reads
            );
        },
    )?;
    print_scaling(&report);
    let out = &args.out;
    create_out_folder(out)?;
    let mut set = OutputSet::begin(out, "timing.json", &OWNED.map(String::from))?;
    let document = TimingDocument {
        header: RunHeader::new(&info),
        scene: scene.name.clone(),
        warmup: args.warmup,
        frames: args.frames,
        settings: RunSettings::of(&base),
        report,
    };
    let title = format!("{} on {}", scene.name, info.name);
    let points: Vec<_> = document
        .report
        .rows
        .iter()
        .filter_map(TimingRow::plot_point)
        .collect();
    set.add("timing.png", |p| timing_plot(p, &points, &title))?;
    // Last: timing.json, listing timing.png with its size and checksum.
    set.finish(&document)?;
    say!(
        "wrote {} and {}",
        out.join("timing.json").display(),
        out.join("timing.png").display()
    );
    let code = match &baseline {
        Some(baseline) => baseline.report(&document)?,
        None => ExitCode::SUCCESS,
    };
    drop(ctx);
    print_validation(log);
    Ok(code)
}

/// The arithmetic rates and the radius, quality and resolution tables, after the main one.
fn print_scaling(report: &TimingReport) {
    say!("\narithmetic rate (operations per microsecond)");
    say!("{:>10} {:>10} {:>15}", "size", "basic", "transcendental");
    for r in &report.rates {
        say!(
            "{:>10} {:>10.0} {:>15.0}",
            format!("{}x{}", r.width, r.height),
            r.basic_per_us,
            r.transcendental_per_us
        );
    }
    say!(
        "\nradius scaling (first size; depth reads as --workgroup, --apron and --direct-fetch say)"
    );
    say!(
        "{:<6} {:>8} {:>10} {:>10} {:>10} {:>9}",
        "method",
        "R",
        "R px",
        "sampled px",
        "kernel ms",
        "ops/px"
    );
    for r in &report.radius {
        say!(
            "{:<6} {:>8.3} {:>10.1} {:>10.1} {:>10.3} {:>9.0}",
            r.method.name(),
            r.radius,
            r.radius_px,
            r.sampled_px,
            r.kernel_ms.median,
            r.ops_per_pixel.basic + r.ops_per_pixel.transcendental
        );
    }
    say!("\nquality scaling (first size; depth reads as for the radius scaling)");
    say!(
        "{:<6} {:<7} {:>11} {:>10} {:>9}",
        "method",
        "preset",
        "samples",
        "kernel ms",
        "ops/px"
    );
    for r in &report.quality {
        say!(
            "{:<6} {:<7} {:>11} {:>10.3} {:>9.0}",
            r.method.name(),
            r.preset.name(),
            r.samples,
            r.kernel_ms.median,
            r.ops_per_pixel.basic + r.ops_per_pixel.transcendental
        );
    }
    say!("\nresolution and denoise scaling (first size; medians; the kernel's counts per view pixel)");
    say!(
        "{:<6} {:<10} {:<9} {:>10} {:>10} {:>11} {:>9} {:>8} {:>8}",
        "method",
        "resolution",
        "denoise",
        "kernel ms",
        "denoise ms",
        "resample ms",
        "frame ms",
        "ops/px",
        "reads/px"
    );
    for r in &report.resolution {
        let ops = r.kernel_ops_per_pixel;
        say!(
            "{:<6} {:<10} {:<9} {:>10.3} {:>10.3} {:>11.3} {:>9.3} {:>8.0} {:>8.1}",
            r.method.name(),
            r.resolution.name(),
            r.denoise.name(),
            r.kernel_ms.median,
            r.blur_ms.median,
            r.resample_ms.median,
            r.frame_ms.median,
            ops.basic + ops.transcendental,
            r.kernel_traffic_per_pixel.image_reads
        );
    }
}
