//! `vkao render`: one view of a scene into depth.exr, depth.png and report.json.

use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result};
use serde_json::json;
use vkao::frame::{DepthFrame, FrameSettings};
use vkao::output::{depth_for_eyes, write_atomic, write_exr, write_png_gray};
use vkao::scene::{Camera, Far, Projection, Scene};
use vkao::vk::{Context, ContextOptions};

use super::args::RenderArgs;
use super::methods::{check_available, parse_methods};

/// The settings of a run after the scene's defaults filled in what the flags left out.
struct Resolved {
    settings: FrameSettings,
    radius: f64,
}

fn resolve(args: &RenderArgs, scene: &Scene) -> Result<Resolved> {
    let view = scene.default_view;
    let camera = Camera::new(
        args.eye.unwrap_or(view.camera.eye),
        args.target.unwrap_or(view.camera.target),
        args.up.unwrap_or(view.camera.up),
    );
    let projection = Projection {
        fov_y_degrees: args.fov_y.unwrap_or(view.projection.fov_y_degrees),
        near: args.near.unwrap_or(view.projection.near),
        far: args.far.unwrap_or(view.projection.far),
        reverse_z: args.reverse_z,
    };
    camera.validate()?;
    projection.validate()?;
    let radius = args.radius.unwrap_or(view.radius);
    if !(radius.is_finite() && radius > 0.0) {
        anyhow::bail!("invalid radius: --radius must be positive and finite, got {radius}");
    }
    Ok(Resolved {
        settings: FrameSettings {
            width: args.width,
            height: args.height,
            camera,
            projection,
        },
        radius,
    })
}

pub fn run(args: &RenderArgs) -> Result<()> {
    // Everything that needs no device is checked first, so bad input fails fast.
    let methods = parse_methods(&args.method)?;
    check_available(&methods)?;
    let scene = Scene::load(&args.scene)?;
    let Resolved { settings, radius } = resolve(args, &scene)?;

    let mut options = ContextOptions::from_env();
    options.validate |= args.validate;
    // Messages are printed after a successful run: a failed one prints only its error line.
    options.echo_validation = false;
    if let Some(device) = &args.device {
        options.device_filter = Some(device.clone());
    }
    let ctx = Context::new(&options)?;
    let validation_log = ctx.validation().cloned();
    let mut frame = DepthFrame::new(&ctx, &scene.mesh, settings)?;
    let result = frame.render()?;

    let out = &args.out;
    std::fs::create_dir_all(out)
        .with_context(|| format!("cannot create output folder {}", out.display()))?;
    let (w, h) = (settings.width, settings.height);
    let depth_exr = out.join("depth.exr");
    write_exr(&depth_exr, w, h, &result.linear_depth)?;
    let depth_png = out.join("depth.png");
    write_png_gray(&depth_png, w, h, &depth_for_eyes(&result.linear_depth))?;

    let validation = ctx
        .validation()
        .map(|log| json!({ "warnings": log.warnings(), "errors": log.errors() }));
    let info = ctx.info();
    let total_ms: f64 = result.pass_times.iter().map(|p| p.ms).sum();
    let report = json!({
        "vkao_version": env!("CARGO_PKG_VERSION"),
        "scene": {
            "name": scene.name,
            "vertices": scene.mesh.positions.len(),
            "triangles": scene.mesh.triangles.len(),
        },
        "camera": {
            "eye": settings.camera.eye,
            "target": settings.camera.target,
            "up": settings.camera.up,
            "fov_y_degrees": settings.projection.fov_y_degrees,
        },
        "projection": {
            "near": settings.projection.near,
            "far": settings.projection.far,
            "depth_convention": if settings.projection.reverse_z { "reversed-z" } else { "standard-z" },
            "far_plane": match settings.projection.far { Far::Finite(_) => "finite", Far::Infinite => "infinite" },
            "depth_format": "D32_SFLOAT",
            "depth_range": [0.0, 1.0],
        },
        "resolution": { "width": w, "height": h },
        "radius": radius,
        "methods": methods,
        "device": { "name": info.name, "driver": info.driver },
        "passes": result.pass_times,
        "gpu_total_ms": total_ms,
        "validation": validation,
        "outputs": ["depth.exr", "depth.png", "report.json"],
    });
    let report_path = out.join("report.json");
    let text = serde_json::to_string_pretty(&report)?;
    write_atomic(&report_path, text.as_bytes())?;

    print_summary(
        out,
        &[depth_exr, depth_png, report_path],
        &result.pass_times,
        info,
    );
    // Destruction is validated too: report once the device is gone.
    drop(frame);
    drop(ctx);
    if let Some(log) = validation_log {
        for message in log.messages() {
            eprintln!("{message}");
        }
        eprintln!(
            "validation: {} warnings, {} errors",
            log.warnings(),
            log.errors()
        );
    }
    Ok(())
}

fn print_summary(
    out: &Path,
    files: &[PathBuf],
    passes: &[vkao::vk::PassTime],
    info: &vkao::vk::DeviceInfo,
) {
    println!("device: {} ({})", info.name, info.driver);
    for pass in passes {
        println!("  {:<14} {:>9.3} ms", pass.name, pass.ms);
    }
    println!("wrote into {}:", out.display());
    for file in files {
        println!("  {}", file.display());
    }
}
