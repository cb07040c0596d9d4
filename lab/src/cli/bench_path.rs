//! `vkao bench --path`: error against time along a camera path, with and without temporal
//! accumulation; writes bench.md, bench.json, path.csv, errors.png and pareto.png.

use std::process::ExitCode;

use anyhow::{Context as _, Result};
use vkao::headless::footprint::Footprint;
use vkao::settings::preset::Preset;
use vkao::settings::resolution::Resolution;
use vkao::settings::AoSettings;
use vkao::settings::FrameSettings;
use vkao::Method;
use vkao_lab::bench::path::{
    measure_accumulation_cost, path_configurations, run_path_bench, PathBenchReport, PathRow,
    PathView,
};
use vkao_lab::bench::tables;
use vkao_lab::output::OutputSet;
use vkao_lab::progress::Progress;
use vkao_lab::reference::render_reference;
use vkao_lab::report::pages::path_bench_page;
use vkao_lab::report::plot::{self, MethodPoint};
use vkao_lab::report::run::{ReferenceSummary, RunHeader, RunSettings, ViewSummary};

use super::args::BenchArgs;
use super::bench::owned_names;
use super::path::CameraPath;
use super::view::{
    check_frames, check_out_folder, check_path_views, check_view, create_context,
    create_out_folder, for_device, print_validation, reference_settings, reference_stage,
    scene_and_base,
};

/// Frames the accumulated rows average when `--temporal` does not say.
const DEFAULT_TEMPORAL_FRAMES: u32 = 16;

pub fn run(args: &BenchArgs, path_text: &str) -> Result<ExitCode> {
    check_frames(args.frames)?;
    check_out_folder(&args.out, "bench.json", &owned_names())?;
    let path = CameraPath::parse(path_text)?;
    let (scene, settings, base) = scene_and_base(&args.view, &args.kernel, (320, 180))?;
    let cameras = path.cameras(settings.camera, args.frames)?;
    check_path_views(&settings, &cameras, &scene)?;
    let views: Vec<FrameSettings> = cameras
        .into_iter()
        .map(|camera| FrameSettings { camera, ..settings })
        .collect();
    let temporal_frames = match base.temporal_frames {
        0 => DEFAULT_TEMPORAL_FRAMES,
        n => n,
    };
    let radius = base.radius;
    let reference_options = reference_settings(&args.reference_args)?;
    vkao_lab::report::font::ensure_font()?;

    let ctx = create_context(args.view.validate, args.view.device.as_deref())?;
    let validation_log = ctx.validation().cloned();
    let base = for_device(base, ctx.info());
    // The largest frame a row renders: the ultra preset with accumulation, of the method
    // whose frame needs the most memory (a method writing weights has one image more).
    let largest = Method::ALL
        .into_iter()
        .map(|method| {
            AoSettings {
                methods: vec![method],
                temporal_frames,
                ..base.clone()
            }
            .with_quality(Preset::Ultra.quality())
        })
        .max_by_key(|ao| Footprint::of(&settings, ao, &scene.mesh, true).device_total())
        .context("no method to bench")?;
    check_view(&ctx, &settings, &scene, &largest, true)?;
    base.tile.validate(ctx.info())?;

    say!(
        "{} for each of {} frames",
        reference_stage(&settings, &reference_options),
        views.len()
    );
    let bar = Progress::new("references", views.len() as u64, "frames");
    let mut path_views = Vec::new();
    let mut from_cache = 0;
    let mut last_reference = None;
    for view in &views {
        let reference = render_reference(&scene.mesh, view, radius, &reference_options)?;
        from_cache += usize::from(reference.from_cache);
        path_views.push(PathView {
            settings: *view,
            reference: reference.k.clone(),
        });
        last_reference = Some(reference);
        bar.inc();
    }
    bar.finish();
    let configs = path_configurations(temporal_frames);
    let bar = Progress::new("bench", configs.len() as u64, "configurations");
    let rows = run_path_bench(&ctx, &scene.mesh, &path_views, &base, &configs, |c| {
        bar.set_message(format!("{} {}", c.method.name(), c.preset.name()));
        bar.inc();
    })?;
    bar.finish();
    let cost = measure_accumulation_cost(&ctx, &scene.mesh, &path_views, &base, temporal_frames)?;

    let out = &args.out;
    create_out_folder(out)?;
    let mut set = OutputSet::begin(out, "bench.json", &owned_names())?;
    let info = ctx.info();
    let title = format!(
        "{} {}x{}, R = {}, {} frames along {}, on {}",
        scene.name,
        settings.width,
        settings.height,
        radius,
        views.len(),
        path_text,
        info.name
    );
    let table = tables::path_markdown(&rows, &title) + &tables::accumulation_cost_markdown(&cost);
    set.add_bytes("bench.md", table.as_bytes())?;
    set.add_bytes("path.csv", tables::path_csv(&rows).as_bytes())?;
    let half = base.resolution == Resolution::Half;
    let per_frame = frame_points(&rows, Preset::Medium, half);
    set.add("errors.png", |p| plot::path_errors(p, &per_frame, &title))?;
    let settled: Vec<MethodPoint> = rows.iter().filter_map(|r| r.pareto_point(half)).collect();
    set.add("pareto.png", |p| plot::path_pareto(p, &settled, &title))?;
    let last_reference = last_reference.expect("at least one frame");
    let report = PathBenchReport {
        header: RunHeader::new(info),
        view: ViewSummary::new(&scene, &settings),
        radius,
        path: path_text.to_string(),
        cameras: views
            .iter()
            .map(|v| [v.camera.eye.to_array(), v.camera.target.to_array()])
            .collect(),
        temporal_frames,
        base_settings: RunSettings::of(&base),
        reference: ReferenceSummary::of(&reference_options, &last_reference),
        references_from_cache: from_cache,
        rows,
        accumulation_cost: cost,
    };
    let page = path_bench_page(&report, &|name| set.written(name)).html();
    set.add_bytes("report.html", page.as_bytes())?;
    // Last: bench.json, listing the files above with their sizes and checksums.
    set.finish(&report)?;

    super::view::say_machine(info);
    say!(
        "{} configurations along {} frames; wrote into {}:",
        configs.len(),
        views.len(),
        out.display()
    );
    for name in [
        "bench.md",
        "bench.json",
        "path.csv",
        "errors.png",
        "pareto.png",
        "report.html",
    ] {
        say!("  {}", out.join(name).display());
    }
    drop(ctx);
    print_validation(validation_log);
    Ok(ExitCode::SUCCESS)
}

/// Every frame's interior RMSE of the rows at `preset`, one line per method and
/// accumulation setting (`half`: at half resolution).
fn frame_points(rows: &[PathRow], preset: Preset, half: bool) -> Vec<MethodPoint> {
    rows.iter()
        .filter(|r| r.config.preset == preset)
        .flat_map(|r| {
            r.frames.iter().filter_map(move |f| {
                Some(MethodPoint {
                    method: r.config.method,
                    blur: r.config.temporal_frames > 0,
                    half,
                    x: f64::from(f.index),
                    y: f.rmse?,
                    label: None,
                })
            })
        })
        .collect()
}
