//! `vkao bench --set`: every method over a set of scenes (a manifest or a built-in set);
//! writes set.md and set.json.

use std::collections::BTreeMap;
use std::process::ExitCode;

use anyhow::{Context as _, Result};
use glam::DVec3;
use vkao::settings::AoSettings;
use vkao::Method;
use vkao_lab::bench::set::{
    decompose, set_configurations, MarchRow, SceneMeasure, SceneSet, SetRow,
    TEMPORAL_SETTLE_FRAMES, THICKNESSES,
};
use vkao_lab::bench::set_tables::{markdown, summary, SetReport};
use vkao_lab::bench::{run_bench, BenchOptions};
use vkao_lab::marched::{march, MarchFrame, MarchSettings};
use vkao_lab::output::OutputSet;
use vkao_lab::reference::{render_reference, ReferenceSettings};
use vkao_lab::report::metrics::{compare, compare_masked, interior};
use vkao_lab::report::run::RunHeader;

use super::args::BenchArgs;
use super::view::{
    check_out_folder, check_runs, check_view, create_context, create_out_folder, for_device,
    print_validation, reference_settings, reference_stage, say_machine, scene_and_base,
};

/// The files a set's run writes besides set.json.
const SET_FILES: [&str; 1] = ["set.md"];

pub fn run(args: &BenchArgs, spec: &str) -> Result<ExitCode> {
    check_runs(args.frames, args.warmup)?;
    let owned: Vec<String> = SET_FILES.map(String::from).to_vec();
    check_out_folder(&args.out, "set.json", &owned)?;
    let set = SceneSet::load(spec, args.view.scene_files_anywhere)?;
    let rays = reference_settings(&args.reference_args)?;
    // Every scene read and its view resolved before any work.
    let mut scenes = Vec::new();
    for entry in &set.scenes {
        let mut view = args.view.clone();
        view.scene = entry.scene.clone();
        view.eye = entry.eye.map(DVec3::from).or(view.eye);
        view.target = entry.target.map(DVec3::from).or(view.target);
        view.fov_y = entry.fov_y.or(view.fov_y);
        view.near = entry.near.or(view.near);
        view.radius = entry.radius.or(view.radius);
        let loaded = scene_and_base(&view, &args.kernel, (320, 180))
            .with_context(|| format!("scene {} of set {}", entry.name, set.name))?;
        scenes.push((entry, loaded));
    }
    let ctx = create_context(args.view.validate, args.view.device.as_deref())?;
    let validation_log = ctx.validation().cloned();
    let mut measured = Vec::new();
    for (entry, (scene, frame, base)) in &scenes {
        let base = for_device(base.clone(), ctx.info());
        let widest = AoSettings {
            methods: Method::ALL.to_vec(),
            ..base.clone()
        };
        check_view(&ctx, frame, scene, &widest, true)
            .with_context(|| format!("scene {}", entry.name))?;
        say!(
            "scene {} ({} triangles, R = {}): {}",
            entry.name,
            scene.mesh.triangles.len(),
            base.radius,
            reference_stage(frame, &rays)
        );
        let truth = render_reference(&scene.mesh, frame, base.radius, &rays)?;
        let second = ReferenceSettings {
            seed: rays.seed.wrapping_add(1),
            ..rays.clone()
        };
        let other = render_reference(&scene.mesh, frame, base.radius, &second)?;
        let input = MarchFrame::render(&ctx, &scene.mesh, *frame)?;
        let depth = input.view_depth();
        let (w, h) = (frame.width as usize, frame.height as usize);
        let mask = interior(&depth, w, h);
        let noise = compare_masked(&truth.k, &other.k, &mask)
            .rmse
            .map(|r| r / std::f64::consts::SQRT_2);

        let mut rows = Vec::new();
        let mut images = BTreeMap::new();
        for config in set_configurations(base.thickness) {
            let options = BenchOptions {
                warmup: match config.temporal {
                    0 => args.warmup,
                    _ => TEMPORAL_SETTLE_FRAMES,
                },
                frames: args.frames,
                base: AoSettings {
                    thickness: config.thickness,
                    temporal_frames: config.temporal,
                    ..base.clone()
                },
            };
            let bench = std::slice::from_ref(&config.bench);
            let mut image = Vec::new();
            let row = run_bench(
                &ctx,
                &scene.mesh,
                *frame,
                &options,
                &truth,
                bench,
                |_, ao| {
                    image = ao.to_vec();
                },
            )?;
            rows.push(SetRow::of(&config, &row[0]));
            images.insert(config.key.clone(), image);
        }
        let settings = MarchSettings {
            progress: false,
            ..MarchSettings::of_reference(&rays)
        };
        let marches = march(&input.input(), base.radius, &THICKNESSES, &settings)?;
        let marched: Vec<MarchRow> = THICKNESSES
            .into_iter()
            .zip(&marches)
            .map(|(thickness, image)| MarchRow {
                thickness,
                interior: compare(&image.k, &truth.k, &depth, w, h).interior,
            })
            .collect();
        let decomposition = decompose(&rows, &images, &mask, base.thickness);
        let scene_measure = SceneMeasure {
            name: entry.name.clone(),
            features: entry.features.clone(),
            triangles: scene.mesh.triangles.len(),
            radius: base.radius,
            interior_pixels: mask.iter().filter(|&&m| m).count(),
            reference_noise: noise,
            rows,
            marched,
            decomposition,
        };
        if let Some(row) = scene_measure.row("gtao medium single") {
            let best = |best: Option<(Option<f64>, f64)>| {
                best.map_or("-".into(), |(_, r)| format!("{r:.4}"))
            };
            say!(
                "  gtao medium {:.4}, marched best {}, gtao limit best with geometric normals {}",
                row.interior.rmse.unwrap_or(f64::NAN),
                best(scene_measure.best_march()),
                best(scene_measure.best_gtao_given_normals())
            );
        }
        measured.push(scene_measure);
    }

    let report = SetReport {
        header: RunHeader::new(ctx.info()),
        set: set.name.clone(),
        width: scenes.first().map_or(0, |(_, (_, f, _))| f.width),
        height: scenes.first().map_or(0, |(_, (_, f, _))| f.height),
        warmup: args.warmup,
        frames: args.frames,
        spp: rays.spp,
        seeds: [rays.seed, rays.seed.wrapping_add(1)],
        summary: summary(&measured),
        scenes: measured,
    };
    let out = &args.out;
    create_out_folder(out)?;
    let mut files = OutputSet::begin(out, "set.json", &owned)?;
    files.add_bytes("set.md", markdown(&report).as_bytes())?;
    files.finish(&report)?;
    say_machine(ctx.info());
    say!("wrote into {}:", out.display());
    for name in ["set.md", "set.json"] {
        say!("  {}", out.join(name).display());
    }
    drop(ctx);
    print_validation(validation_log);
    Ok(ExitCode::SUCCESS)
}
