//! `vkao timing`: the timing table, timing.json and timing.png.

use anyhow::{Context as _, Result};
use serde_json::json;
use vkao::frame::AoSettings;
use vkao::output::write_atomic;
use vkao::report::plot::timing_plot;
use vkao::scene::Scene;
use vkao::timing::run_timing;

use super::args::TimingArgs;
use super::view::{check_runs, create_context, print_validation, resolve_view, with_kernel_args};

pub fn run(args: &TimingArgs) -> Result<()> {
    check_runs(args.frames, args.warmup)?;
    let scene = Scene::load(&args.view.scene)?;
    let (view, radius) = resolve_view(&args.view, &scene, (640, 360))?;
    let base = with_kernel_args(
        AoSettings {
            radius,
            ..AoSettings::default()
        },
        &args.kernel,
    )?;
    vkao::report::font::ensure_font()?;
    let ctx = create_context(args.view.validate, args.view.device.as_deref())?;
    let log = ctx.validation().cloned();
    for &(w, h) in &args.sizes.0 {
        vkao::settings::FrameSettings {
            width: w,
            height: h,
            ..view
        }
        .validate(&ctx)?;
    }
    let info = ctx.info().clone();
    println!("device: {} ({})", info.name, info.driver);
    println!(
        "{:<6} {:<11} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "method", "variant", "size", "kernel ms", "p5", "p95", "frame ms"
    );
    let rows = run_timing(
        &ctx,
        &scene.mesh,
        view,
        &args.sizes.0,
        args.warmup,
        args.frames,
        &base,
        |r| {
            println!(
                "{:<6} {:<11} {:>10} {:>10.3} {:>10.3} {:>10.3} {:>10.3}",
                r.method.name(),
                r.variant,
                format!("{}x{}", r.width, r.height),
                r.kernel_ms.median,
                r.kernel_ms.p5,
                r.kernel_ms.p95,
                r.frame_ms.median
            );
        },
    )?;
    let out = &args.out;
    std::fs::create_dir_all(out)
        .with_context(|| format!("cannot create output folder {}", out.display()))?;
    let report = json!({
        "vkao_version": env!("CARGO_PKG_VERSION"),
        "device": { "name": info.name, "driver": info.driver },
        "scene": scene.name,
        "warmup": args.warmup,
        "frames": args.frames,
        "settings": base,
        "rows": rows,
    });
    write_atomic(
        &out.join("timing.json"),
        serde_json::to_string_pretty(&report)?.as_bytes(),
    )?;
    let title = format!("{} on {}", scene.name, info.name);
    timing_plot(&out.join("timing.png"), &rows, &title)?;
    println!(
        "wrote {} and {}",
        out.join("timing.json").display(),
        out.join("timing.png").display()
    );
    drop(ctx);
    print_validation(log);
    Ok(())
}
