//! `vkao bench`: every method's GPU time and error against the reference over presets and
//! sample counts; writes bench.md, bench.json, bench.csv, pareto.png and compare.png.

use std::process::ExitCode;

use anyhow::Result;
use vkao::headless::Frame;
use vkao::settings::resolution::Resolution;
use vkao::settings::AoSettings;
use vkao::Method;
use vkao_lab::bench::tables;
use vkao_lab::bench::{
    configurations, measure_skip, run_bench, BenchOptions, BenchReport, BenchRow,
};
use vkao_lab::method::LabMethod;
use vkao_lab::output::{ao_for_eyes, write_png_gray, OutputSet};
use vkao_lab::progress::Progress;
use vkao_lab::reference::render_reference;
use vkao_lab::report::error_map::{self, add_error_maps};
use vkao_lab::report::metrics::compare_bent_normals;
use vkao_lab::report::pages::bench_page;
use vkao_lab::report::plot;
use vkao_lab::report::run::{ReferenceSummary, RunHeader, RunSettings, ViewSummary};
use vkao_lab::timing::compare::Kind;

use super::args::BenchArgs;
use super::view::{
    check_out_folder, check_runs, check_view, create_context, create_out_folder, for_device,
    print_validation, reference_settings, reference_stage, scene_and_base,
};

/// Every file either kind of bench writes besides bench.json: a run removes what an earlier
/// run of the other kind left, so that a folder holds one run's set.
pub const BENCH_FILES: [&str; 7] = [
    "bench.md",
    "bench.csv",
    "pareto.png",
    "compare.png",
    "path.csv",
    "errors.png",
    "report.html",
];

/// Every name either kind of bench can write besides bench.json: [`BENCH_FILES`], and each
/// method's image at its default preset, the reference's and the error maps.
pub fn owned_names() -> Vec<String> {
    let mut names: Vec<String> = BENCH_FILES.map(String::from).to_vec();
    for method in LabMethod::all() {
        names.push(format!("ao-{}.png", method.name()));
    }
    for method in Method::ALL {
        names.extend(error_map::file_names(method.name()));
    }
    names
}

pub fn run(args: &BenchArgs) -> Result<ExitCode> {
    if let Some(path) = &args.path {
        return super::bench_path::run(args, path);
    }
    if let Some(set) = &args.set {
        return super::bench_set::run(args, set);
    }
    check_runs(args.frames, args.warmup)?;
    check_out_folder(&args.out, "bench.json", &owned_names())?;
    let baseline = super::baseline::load(args.baseline.as_deref(), args.fail_above, Kind::Bench)?;
    let (scene, settings, base) = scene_and_base(&args.view, &args.kernel, (320, 180))?;
    let radius = base.radius;
    let reference_options = reference_settings(&args.reference_args)?;
    vkao_lab::report::font::ensure_font()?;

    let ctx = create_context(args.view.validate, args.view.device.as_deref())?;
    let validation_log = ctx.validation().cloned();
    let base = for_device(base, ctx.info());
    // Everything the device decides (image size, workgroup), before the reference's
    // seconds of ray tracing.
    // The comparison strip's frame, with every method, is the bench's largest.
    let widest = AoSettings {
        methods: Method::ALL.to_vec(),
        ..base.clone()
    };
    check_view(&ctx, &settings, &scene, &widest, true)?;
    base.tile.validate(ctx.info())?;
    say!("{}", reference_stage(&settings, &reference_options));
    let reference = render_reference(&scene.mesh, &settings, radius, &reference_options)?;
    let configs = configurations(base.normals, base.resolution, base.denoise);
    let bar = Progress::new("bench", configs.len() as u64, "configurations");
    let options = BenchOptions {
        warmup: args.warmup,
        frames: args.frames,
        base: base.clone(),
    };
    let rows = run_bench(
        &ctx,
        &scene.mesh,
        settings,
        &options,
        &reference,
        &configs,
        |c, _| {
            bar.set_message(format!("{} {}", c.method.name(), c.label));
            bar.inc();
        },
    )?;
    bar.finish();
    let skip = measure_skip(&ctx, &scene.mesh, settings, &options)?;

    // The comparison strip: every method at its default preset with the blur on.
    let strip_settings = AoSettings {
        methods: Method::ALL.to_vec(),
        ..base.clone()
    };
    let strip = Frame::new(&ctx, &scene.mesh, settings, strip_settings)?.render()?;

    let out = &args.out;
    create_out_folder(out)?;
    let mut set = OutputSet::begin(out, "bench.json", &owned_names())?;
    let title = format!(
        "{} {}x{}, R = {}, on {}",
        scene.name,
        settings.width,
        settings.height,
        radius,
        ctx.info().name
    );
    let info = ctx.info();
    let bent_normal_baseline = base.bent_normals.then(|| {
        let size = (settings.width as usize, settings.height as usize);
        compare_bent_normals(
            &reference.normal,
            &reference.bent,
            &reference.k,
            &strip.linear_depth,
            size,
        )
    });
    let report = BenchReport {
        header: RunHeader::new(info),
        view: ViewSummary::new(&scene, &settings),
        radius,
        warmup: args.warmup,
        frames: args.frames,
        base_settings: RunSettings::of(&base),
        reference: ReferenceSummary::of(&reference_options, &reference),
        rows: rows.clone(),
        skip_saving: skip.clone(),
        bent_normal_baseline,
    };
    let table = tables::markdown(&rows, &title)
        + &tables::skip_markdown(&skip)
        + &tables::bent_markdown(&rows, bent_normal_baseline);
    set.add_bytes("bench.md", table.as_bytes())?;
    set.add_bytes("bench.csv", tables::csv(&rows).as_bytes())?;
    // Rows with the other normal source are another input, not another setting: the plot
    // keeps one curve per method and blur, and the table has them all.
    let points: Vec<_> = rows
        .iter()
        .filter(|r| r.config.normals == base.normals)
        // Not the rows of the other denoise (half resolution runs the separable blur).
        .filter(|r| r.config.resolution == Resolution::Half || r.config.denoise == base.denoise)
        .filter_map(BenchRow::pareto_point)
        .collect();
    set.add("pareto.png", |p| plot::pareto(p, &points, &title))?;
    let mut panels: Vec<(String, Option<&[f32]>)> = vec![("no AO".to_string(), None)];
    for (method, values) in &strip.ao {
        panels.push((method.name().to_string(), Some(values.as_slice())));
    }
    panels.push((
        LabMethod::Reference.name().to_string(),
        Some(reference.k.as_slice()),
    ));
    set.add("compare.png", |p| {
        plot::compare_strip(
            p,
            &strip.linear_depth,
            (settings.width, settings.height),
            &panels,
        )
    })?;
    // Each method at its default preset against the reference: its image and error map.
    let (w, h) = (settings.width, settings.height);
    let images = strip.ao.iter().map(|(m, v)| (m.name(), v.as_slice()));
    for (name, values) in images.chain([(LabMethod::Reference.name(), reference.k.as_slice())]) {
        set.add(&format!("ao-{name}.png"), |p| {
            write_png_gray(p, w, h, &ao_for_eyes(values))
        })?;
    }
    let view = (strip.linear_depth.as_slice(), (w, h));
    add_error_maps(&mut set, &strip.ao, &strip.bent_normals, &reference, view)?;
    let json = serde_json::to_value(&report)?;
    let compared = match &baseline {
        Some(baseline) => Some(baseline.compared(&json)?),
        None => None,
    };
    let page = bench_page(&report, &|name| set.written(name), compared.as_ref()).html();
    set.add_bytes("report.html", page.as_bytes())?;
    // Last: bench.json, listing the files above with their sizes and checksums.
    set.finish(&report)?;

    super::view::say_machine(info);
    say!(
        "{} configurations; wrote into {}:",
        rows.len(),
        out.display()
    );
    for name in [
        "bench.md",
        "bench.json",
        "bench.csv",
        "pareto.png",
        "compare.png",
        "report.html",
    ] {
        say!("  {}", out.join(name).display());
    }
    let code = match &baseline {
        Some(baseline) => baseline.report(&json)?,
        None => ExitCode::SUCCESS,
    };
    drop(ctx);
    print_validation(validation_log);
    Ok(code)
}
