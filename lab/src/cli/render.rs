//! `vkao render`: one view of a scene into depth.exr, depth.png and report.json.

use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result};
use vkao::headless::{Frame, FrameResult};
use vkao::pass_id::PassStats;
use vkao::settings::preset::Preset;
use vkao::settings::AoSettings;
use vkao::settings::FrameSettings;
use vkao::vk::summarize;
use vkao::Method;
use vkao_lab::marched::{march, MarchFrame, MarchSettings, MarchedImage};
use vkao_lab::method::LabMethod;
use vkao_lab::output::{
    ao_for_eyes, depth_for_eyes, vectors_for_eyes, write_exr, write_exr_rgb, write_png_gray,
    write_png_rgb, OutputSet,
};
use vkao_lab::progress::Progress;
use vkao_lab::reference::{render_reference, ReferenceImage};
use vkao_lab::report::coverage::coverage;
use vkao_lab::report::error_map::{self, add_error_map, add_error_maps};
use vkao_lab::report::metrics::{compare, compare_bent_normals, AngleStats, ErrorReport};
use vkao_lab::report::pages::render_page;
use vkao_lab::report::run::{
    ByMethod, PathFrame, PathReport, ReferenceSummary, RenderReport, RunHeader, RunSettings,
    ValidationSummary, ViewSummary,
};

use super::args::RenderArgs;
use super::path::CameraPath;
use super::view::{
    check_frames, check_out_folder, check_path_views, check_view, create_context,
    create_out_folder, for_device, load_scene, print_validation, reference_settings,
    reference_stage, resolve_view, with_kernel_args,
};

pub fn run(args: &RenderArgs) -> Result<()> {
    // Everything that needs no device is checked first, so bad input fails fast.
    let methods = LabMethod::parse_list(&args.method)?;
    check_frames(args.frames)?;
    check_out_folder(&args.out, "report.json", &owned_names())?;
    let path = args.path.as_deref().map(CameraPath::parse).transpose()?;
    let sampling = &args.sampling;
    let mut ao = AoSettings::from_preset(Preset::parse(&sampling.preset)?);
    // The reference is ray-traced on the CPU; the frame computes the screen-space methods.
    ao.methods = methods.iter().filter_map(|m| m.screen_space()).collect();
    // Until the scene gives the default radius, the flag's or 1.0: every other setting is
    // checked before the scene is read.
    ao.radius = args.view.radius.unwrap_or(1.0);
    let mut quality = ao.quality();
    quality.samples = sampling.samples.unwrap_or(quality.samples);
    for steps in quality.horizons_mut() {
        steps.directions = sampling.directions.unwrap_or(steps.directions);
        steps.steps = sampling.steps.unwrap_or(steps.steps);
    }
    ao.set_quality(quality);
    let mut ao = with_kernel_args(ao, &args.kernel)?;
    ao.validate()?;
    let scene = load_scene(&args.view)?;
    let (mut settings, radius) = resolve_view(&args.view, &scene, (960, 540))?;
    ao.radius = radius;
    let marched = methods.contains(&LabMethod::Marched);
    let traced = args.reference || methods.contains(&LabMethod::Reference);
    if traced {
        // The error maps' legends need the font: found before the work, not after it.
        vkao_lab::report::font::ensure_font()?;
    }
    // The reference's rays (--spp, --seed), which the march follows too.
    let rays = match traced || marched {
        true => Some(reference_settings(&args.reference_args)?),
        false => None,
    };
    let reference_options = rays.clone().filter(|_| traced);
    // The march takes the kernels' slab.
    let march_options = rays
        .as_ref()
        .filter(|_| marched)
        .map(MarchSettings::of_reference);
    // Every frame's camera, checked before anything is created.
    let cameras = match &path {
        Some(path) => Some(path.cameras(settings.camera, args.frames)?),
        None => None,
    };

    let path_warnings = match &cameras {
        Some(cameras) => check_path_views(&settings, cameras, &scene)?,
        None => Vec::new(),
    };
    let ctx = create_context(args.view.validate, args.view.device.as_deref())?;
    let validation_log = ctx.validation().cloned();
    let ao = for_device(ao, ctx.info());
    let checked = check_view(&ctx, &settings, &scene, &ao, reference_options.is_some())?;
    let mut frame = Frame::new(&ctx, &scene.mesh, settings, ao.clone())?;
    // Several frames: a bar on a terminal, lines with the time left elsewhere.
    let bar = match args.frames {
        1 => Progress::hidden(),
        n => Progress::new("frames", u64::from(n), "frames"),
    };
    let mut path_frames = Vec::new();
    let started = std::time::Instant::now();
    let mut frame_times = Vec::new();
    let mut result = None;
    for i in 0..args.frames {
        if let Some(cameras) = &cameras {
            settings.camera = cameras[i as usize];
            frame.set_camera(settings.camera)?;
        }
        // Accumulation averages successive sample patterns; without it every frame is the
        // same (the fixed pattern), for the timing medians.
        if ao.temporal_frames > 0 {
            frame.set_frame_index(i);
        }
        let mut rendered = frame.render()?;
        let times = std::mem::take(&mut rendered.pass_times);
        if cameras.is_some() {
            let errors = match &reference_options {
                Some(r) => {
                    let reference = render_reference(&scene.mesh, &settings, ao.radius, r)?;
                    frame_errors(&rendered, &reference, &settings)
                }
                None => Vec::new(),
            };
            let (eye, target) = (settings.camera.eye, settings.camera.target);
            path_frames.push(PathFrame {
                index: i,
                eye: eye.to_array(),
                target: target.to_array(),
                gpu_ms: times.iter().map(|p| p.ms).sum(),
                errors: ByMethod(errors),
            });
        }
        frame_times.push(times);
        result = Some(rendered);
        bar.inc();
    }
    let result = result.context("no frame was rendered")?;
    bar.finish();
    say!(
        "rendered {} frame{} in {:.2} s",
        args.frames,
        if args.frames == 1 { "" } else { "s" },
        started.elapsed().as_secs_f64()
    );
    let passes = summarize(&frame_times);
    let reference = match &reference_options {
        Some(r) => {
            say!("{}", reference_stage(&settings, r));
            Some(render_reference(&scene.mesh, &settings, ao.radius, r)?)
        }
        None => None,
    };
    // The march, over the last frame's depth buffer.
    let marched = match &march_options {
        Some(options) => {
            say!(
                "marched: {} rays per pixel over the depth buffer",
                options.spp
            );
            let input = MarchFrame::render(&ctx, &scene.mesh, settings)?;
            let images = march(&input.input(), ao.radius, &[ao.thickness], options)?;
            let image = images
                .into_iter()
                .next()
                .context("the march gave no image")?;
            print_march(&image);
            Some(image)
        }
        None => None,
    };
    let (w, h) = (settings.width, settings.height);
    let mut errors = match &reference {
        Some(r) => frame_errors(&result, r, &settings),
        None => Vec::new(),
    };
    if let (Some(r), Some(m)) = (&reference, &marched) {
        let report = compare(&m.k, &r.k, &result.linear_depth, w as usize, h as usize);
        errors.push((LabMethod::Marched, report));
    }
    let mut images: Vec<(&str, &[f32])> = result
        .ao
        .iter()
        .map(|(m, v)| (m.name(), v.as_slice()))
        .collect();
    if let Some(m) = &marched {
        images.push((LabMethod::Marched.name(), &m.k));
    }
    if let Some(r) = &reference {
        images.push((LabMethod::Reference.name(), &r.k));
    }
    let mut bent_images: Vec<(&str, &[[f32; 3]])> = result
        .bent_normals
        .iter()
        .map(|(m, v)| (m.name(), v.as_slice()))
        .collect();
    if let (Some(m), true) = (&marched, ao.bent_normals) {
        bent_images.push((LabMethod::Marched.name(), &m.bent));
    }
    if let (Some(r), true) = (&reference, ao.bent_normals) {
        bent_images.push((LabMethod::Reference.name(), &r.bent));
    }
    let size = (w as usize, h as usize);
    let mut bent_errors: Vec<(LabMethod, AngleStats)> = match &reference {
        Some(r) => result
            .bent_normals
            .iter()
            .map(|(m, v)| {
                let angles = compare_bent_normals(v, &r.bent, &r.k, &result.linear_depth, size);
                (LabMethod::from(*m), angles)
            })
            .collect(),
        None => Vec::new(),
    };
    if let (Some(r), Some(m), true) = (&reference, &marched, ao.bent_normals) {
        let angles = compare_bent_normals(&m.bent, &r.bent, &r.k, &result.linear_depth, size);
        bent_errors.push((LabMethod::Marched, angles));
    }
    let bent_baseline = match (&reference, ao.bent_normals) {
        (Some(r), true) => Some(compare_bent_normals(
            &r.normal,
            &r.bent,
            &r.k,
            &result.linear_depth,
            size,
        )),
        _ => None,
    };

    let out = &args.out;
    create_out_folder(out)?;
    let mut set = OutputSet::begin(out, "report.json", &owned_names())?;
    set.add("depth.exr", |p| write_exr(p, w, h, &result.linear_depth))?;
    set.add("depth.png", |p| {
        write_png_gray(p, w, h, &depth_for_eyes(&result.linear_depth))
    })?;
    for (name, values) in &images {
        set.add(&format!("ao-{name}.exr"), |p| write_exr(p, w, h, values))?;
        set.add(&format!("ao-{name}.png"), |p| {
            write_png_gray(p, w, h, &ao_for_eyes(values))
        })?;
    }
    for (name, vectors) in &bent_images {
        set.add(&format!("bent-{name}.exr"), |p| {
            write_exr_rgb(p, w, h, vectors)
        })?;
        set.add(&format!("bent-{name}.png"), |p| {
            write_png_rgb(p, w, h, &vectors_for_eyes(vectors))
        })?;
    }
    // Where the error lies: each method's signed error against the reference.
    if let Some(r) = &reference {
        let view = (result.linear_depth.as_slice(), (w, h));
        add_error_maps(&mut set, &result.ao, &result.bent_normals, r, view)?;
        if let Some(m) = &marched {
            add_error_map(&mut set, LabMethod::Marched.name(), &m.k, r, view)?;
        }
    }

    let validation = ctx.validation().map(|log| ValidationSummary {
        warnings: log.warnings(),
        errors: log.errors(),
    });
    let info = ctx.info();
    let report = RenderReport {
        header: RunHeader::new(info),
        view: ViewSummary::new(&scene, &settings),
        radius: ao.radius,
        methods: methods.clone(),
        preset: args.sampling.preset.clone(),
        settings: RunSettings::of(&ao),
        frames: args.frames,
        gpu_total_ms: passes.iter().map(|p| p.times.ms).sum(),
        passes: passes.clone(),
        // What the kernels left out, by their own rules (background returns 1 at once; R
        // under a pixel takes no samples; the blur is absent when its radius is 0).
        left_out: coverage(
            &result.linear_depth,
            (w as usize, h as usize),
            settings.guard_band as usize,
            ao.tile.group as usize,
            |d| settings.radius_px(ao.radius, d) >= 1.0,
        ),
        reference: reference
            .as_ref()
            .zip(reference_options.as_ref())
            .map(|(image, options)| ReferenceSummary::of(options, image)),
        errors: ByMethod(errors.clone()),
        bent_normal_errors: ByMethod(bent_errors.clone()),
        bent_normal_baseline: bent_baseline,
        validation,
        memory: checked.memory,
        path: args.path.clone().map(|path| PathReport {
            path,
            frames: path_frames,
        }),
        warnings: [checked.warnings, path_warnings].concat(),
    };
    // The page of the run, from the same report, with the images written above inlined.
    let page = render_page(&report, &|name| set.written(name)).html();
    set.add_bytes("report.html", page.as_bytes())?;
    let mut written: Vec<PathBuf> = set.files().iter().map(|f| out.join(&f.file)).collect();
    // Last: the report, listing every file above with its size and checksum.
    written.push(set.finish(&report)?);

    print_summary(out, &written, &passes, info);
    if let Some(r) = &reference {
        print_errors(&errors, &passes, r);
        let named = bent_baseline.map(|b| ("normal", b));
        let rows = bent_errors.iter().map(|(m, a)| (m.name(), *a)).chain(named);
        for (name, angles) in rows {
            if let (Some(mean), Some(p90)) = (angles.mean_degrees, angles.p90_degrees) {
                say!(
                    "  {name:<8} bent normals {mean:.1} deg from the reference's (p90 {p90:.1}, {} pixels)",
                    angles.pixels
                );
            }
        }
    }
    // Destruction is validated too: report once the device is gone.
    drop(frame);
    drop(ctx);
    print_validation(validation_log);
    Ok(())
}

/// Each method's error in `result` against `reference`, over the view of `settings`.
fn frame_errors(
    result: &FrameResult,
    reference: &ReferenceImage,
    settings: &FrameSettings,
) -> Vec<(LabMethod, ErrorReport)> {
    let (w, h) = (settings.width as usize, settings.height as usize);
    result
        .ao
        .iter()
        .map(|(m, values)| {
            (
                LabMethod::from(*m),
                compare(values, &reference.k, &result.linear_depth, w, h),
            )
        })
        .collect()
}

/// Every name a render can write besides report.json: an earlier run's files of these names
/// are removed before this run writes its own.
fn owned_names() -> Vec<String> {
    let mut names = vec![
        "depth.exr".to_string(),
        "depth.png".to_string(),
        "report.html".to_string(),
    ];
    for method in LabMethod::all() {
        for extension in ["exr", "png"] {
            names.push(format!("ao-{}.{extension}", method.name()));
            names.push(format!("bent-{}.{extension}", method.name()));
        }
    }
    for method in Method::ALL
        .map(LabMethod::from)
        .into_iter()
        .chain([LabMethod::Marched])
    {
        names.extend(error_map::file_names(method.name()));
    }
    names
}

fn print_march(image: &MarchedImage) {
    match image.from_cache {
        true => say!("marched: from the cache"),
        false => say!("marched: {:.1} s", image.seconds),
    }
}

fn print_errors(
    errors: &[(LabMethod, ErrorReport)],
    passes: &[PassStats],
    reference: &ReferenceImage,
) {
    if reference.from_cache {
        say!("reference: from the cache");
    } else {
        say!(
            "reference: {:.1} s, {:.2} Mrays/s",
            reference.seconds,
            reference.rays_per_second() * 1e-6
        );
    }
    say!(
        "  {:<8} {:>9} {:>9} {:>9}",
        "method",
        "GPU ms",
        "RMSE",
        "bias"
    );
    for (method, report) in errors {
        // The lab's own methods run on the CPU: no GPU time.
        let ms = match method.screen_space() {
            Some(m) => {
                let passes = passes.iter().filter(|p| p.pass.method() == Some(m));
                format!("{:.3}", passes.map(|p| p.times.ms).sum::<f64>())
            }
            None => "-".to_string(),
        };
        match (report.interior.rmse, report.interior.bias) {
            (Some(rmse), Some(bias)) => {
                say!(
                    "  {:<8} {:>9} {:>9.4} {:>+9.4}",
                    method.name(),
                    ms,
                    rmse,
                    bias
                );
            }
            // Nothing to compare: no geometry away from discontinuities.
            _ => say!("  {:<8} {:>9.3} {:>19}", method.name(), ms, "no pixels"),
        }
    }
}

fn print_summary(out: &Path, files: &[PathBuf], passes: &[PassStats], info: &vkao::vk::DeviceInfo) {
    super::view::say_machine(info);
    for pass in passes {
        say!(
            "  {:<14} {:>9.3} ms  (min {:.3}, max {:.3})",
            pass.pass.to_string(),
            pass.times.ms,
            pass.times.min_ms,
            pass.times.max_ms
        );
    }
    say!("wrote into {}:", out.display());
    for file in files {
        say!("  {}", file.display());
    }
}
