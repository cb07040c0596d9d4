//! Temporal accumulation on lavapipe with validation on: an open plane stays exactly 1 under
//! it, a camera cut resets it to a fresh object's first frame, a camera that moved and then
//! held still settles to what a still camera accumulates there, and a still camera's
//! accumulation of gtao medium with the per-frame pattern approaches gtao at 32 x 32.

use glam::DVec3;
use vkao::headless::Frame;
use vkao::headless::Scene;
use vkao::settings::denoise::Denoise;
use vkao::settings::preset::HorizonSteps;
use vkao::settings::AoSettings;
use vkao::settings::FrameSettings;
use vkao::view::Camera;
use vkao::vk::{Context, ContextOptions};
use vkao::Method;

fn context() -> std::sync::Arc<Context> {
    Context::new(&ContextOptions {
        device_filter: std::env::var("VKAO_DEVICE").ok(),
        validate: true,
        echo_validation: true,
    })
    .unwrap()
}

fn assert_silent(ctx: &Context) {
    let log = ctx.validation().unwrap();
    assert_eq!(
        (log.warnings(), log.errors()),
        (0, 0),
        "{:#?}",
        log.messages()
    );
}

/// Renders frames 0 to `count - 1` (each with its own sample pattern) and returns the last.
fn accumulate(frame: &mut Frame, first: u32, count: u32) -> Vec<f32> {
    let mut last = Vec::new();
    for i in first..first + count {
        frame.set_frame_index(i);
        last = frame.render().unwrap().ao[0].1.clone();
    }
    last
}

fn mean_abs_difference(a: &[f32], b: &[f32]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| f64::from((x - y).abs()))
        .sum::<f64>()
        / a.len() as f64
}

#[test]
fn an_open_plane_stays_exactly_one_under_accumulation() {
    let ctx = context();
    let scene = Scene::builtin("plane").unwrap();
    let view = scene.default_view;
    let settings = FrameSettings::new(48, 32, view.camera, view.projection);
    for method in Method::ALL {
        let ao = AoSettings {
            methods: vec![method],
            radius: view.radius,
            temporal_frames: 16,
            ..AoSettings::default()
        };
        let mut frame = Frame::new(&ctx, &scene.mesh, settings, ao).unwrap();
        for i in 0..20 {
            frame.set_frame_index(i);
            let result = frame.render().unwrap();
            let darkest = result.ao[0].1.iter().copied().fold(1.0f32, f32::min);
            assert_eq!(darkest, 1.0, "{method:?} frame {i}");
            let passes: Vec<String> = result
                .pass_times
                .iter()
                .map(|p| p.pass.to_string())
                .collect();
            // The default one-pass denoise accumulates in the same dispatch.
            assert!(
                passes.contains(&format!("{}.temporal_denoise", method.name())),
                "{passes:?}"
            );
        }
    }
    assert_silent(&ctx);
}

#[test]
fn under_accumulation_the_blur_runs_at_half_its_radius() {
    // A first frame accumulates nothing (its history is empty): it is the frame alone, blurred
    // at half the radius, bit for bit (hbao: gtao's kernel samples half slices under
    // accumulation).
    let ctx = context();
    let scene = Scene::builtin("boxes").unwrap();
    let view = scene.default_view;
    let settings = FrameSettings::new(48, 32, view.camera, view.projection);
    let render = |blur_radius, temporal_frames| {
        let ao = AoSettings {
            methods: vec![Method::Hbao, Method::Ssao],
            radius: view.radius,
            blur_radius,
            // The one-pass denoise keeps its footprint whatever the radius.
            denoise: Denoise::Separable,
            temporal_frames,
            ..AoSettings::default()
        };
        assert_eq!(
            ao.blur_radius_run(),
            if temporal_frames > 0 {
                blur_radius.div_ceil(2)
            } else {
                blur_radius
            }
        );
        Frame::new(&ctx, &scene.mesh, settings, ao)
            .unwrap()
            .render()
            .unwrap()
            .ao
    };
    let accumulated = render(4, 16);
    assert_eq!(accumulated, render(2, 0));
    assert_ne!(accumulated, render(4, 0));
    assert_eq!(render(3, 8), render(2, 0));
    assert_eq!(render(1, 8), render(1, 0));
    assert_silent(&ctx);
}

#[test]
fn a_camera_cut_resets_to_a_fresh_objects_first_frame() {
    let ctx = context();
    let scene = Scene::builtin("boxes").unwrap();
    let view = scene.default_view;
    let settings = FrameSettings::new(48, 32, view.camera, view.projection);
    let ao = AoSettings {
        methods: vec![Method::Gtao],
        radius: view.radius,
        temporal_frames: 16,
        ..AoSettings::default()
    };
    let mut live = Frame::new(&ctx, &scene.mesh, settings, ao.clone()).unwrap();
    let settled = accumulate(&mut live, 0, 6);
    // The cut: the same eye, looking elsewhere.
    let camera = view.camera;
    let cut = Camera::new(
        camera.eye,
        camera.target + DVec3::new(1.5, -0.5, 0.0),
        camera.up,
    );
    live.set_camera(cut).unwrap();
    live.reset_history();
    live.set_frame_index(6);
    let after_cut = live.render().unwrap().ao[0].1.clone();
    let fresh_settings = FrameSettings {
        camera: cut,
        ..settings
    };
    let mut fresh = Frame::new(&ctx, &scene.mesh, fresh_settings, ao).unwrap();
    fresh.set_frame_index(6);
    assert_eq!(after_cut, fresh.render().unwrap().ao[0].1);
    assert_ne!(after_cut, settled);
    assert_silent(&ctx);
}

#[test]
fn history_of_a_surface_that_turned_to_background_is_forgotten() {
    // A still camera over the boxes' depth, handed in: frames 1 and 2 have a hole of
    // background where frame 0 had boxes and floor, frame 3 has them again. Frame 2 writes
    // the buffer frame 0 wrote, whose texels in the hole held the surface: background must
    // overwrite them, so that in the hole frame 3 finds no history and is a fresh object's
    // frame bit for bit (a pass that skipped background's store there fails this).
    let ctx = context();
    let scene = Scene::builtin("boxes").unwrap();
    let view = scene.default_view;
    let settings = FrameSettings {
        guard_band: 0,
        ..FrameSettings::new(48, 32, view.camera, view.projection)
    };
    let ao = AoSettings {
        methods: vec![Method::Gtao, Method::Hbao],
        radius: view.radius,
        temporal_frames: 16,
        ..AoSettings::default()
    };
    let mut live = Frame::new(&ctx, &scene.mesh, settings, ao.clone()).unwrap();
    let mapping = view.projection.depth_mapping();
    let linear = live.render().unwrap().linear_depth;
    let in_hole = |i: usize| (10..38).contains(&(i % 48)) && (8..26).contains(&(i / 48));
    let stored: Vec<f32> = linear.iter().map(|&l| mapping.stored(l)).collect();
    let holed: Vec<f32> = (0..stored.len())
        .map(|i| {
            if in_hole(i) {
                mapping.stored(0.0)
            } else {
                stored[i]
            }
        })
        .collect();
    let mut last = Vec::new();
    for (i, depth) in [&stored, &holed, &holed, &stored].into_iter().enumerate() {
        live.set_frame_index(i as u32);
        last = live.render_from_depth(depth).unwrap().ao;
    }
    let mut fresh = Frame::new(&ctx, &scene.mesh, settings, ao).unwrap();
    fresh.set_frame_index(3);
    let alone = fresh.render_from_depth(&stored).unwrap().ao;
    let mut occluded = 0;
    for ((method, got), (_, want)) in last.iter().zip(&alone) {
        for i in (0..got.len()).filter(|&i| in_hole(i)) {
            assert_eq!(got[i].to_bits(), want[i].to_bits(), "{method:?} pixel {i}");
            occluded += usize::from(want[i] < 0.9);
        }
    }
    // The hole has occlusion, which a stale history would have moved.
    assert!(occluded > 20, "{occluded}");
    assert_silent(&ctx);
}

#[test]
fn a_camera_that_moved_then_held_still_settles_to_the_still_cameras_result() {
    let ctx = context();
    let scene = Scene::builtin("boxes").unwrap();
    let view = scene.default_view;
    let settings = FrameSettings::new(64, 40, view.camera, view.projection);
    let ao = AoSettings {
        methods: vec![Method::Gtao],
        radius: view.radius,
        temporal_frames: 16,
        ..AoSettings::default()
    };
    // An orbit of 1 degree a frame around the target for 8 frames, then 24 still frames.
    let orbit = |degrees: f64| {
        let c = view.camera;
        let arm = c.eye - c.target;
        let (s, co) = degrees.to_radians().sin_cos();
        let eye = c.target + DVec3::new(arm.x * co - arm.z * s, arm.y, arm.x * s + arm.z * co);
        Camera::new(eye, c.target, c.up)
    };
    let mut moving = Frame::new(&ctx, &scene.mesh, settings, ao.clone()).unwrap();
    for i in 0..8 {
        moving.set_camera(orbit(f64::from(i))).unwrap();
        moving.set_frame_index(i);
        let values = moving.render().unwrap().ao.remove(0).1;
        assert!(
            values
                .iter()
                .all(|k| k.is_finite() && (0.0..=1.0).contains(k)),
            "frame {i}"
        );
    }
    let moved = accumulate(&mut moving, 8, 24);
    let final_pose = FrameSettings {
        camera: orbit(7.0),
        ..settings
    };
    let mut still = Frame::new(&ctx, &scene.mesh, final_pose, ao).unwrap();
    let held = accumulate(&mut still, 8, 24);
    let difference = mean_abs_difference(&moved, &held);
    // The history of the moving frames is reprojected AO of the same surfaces: what is left
    // of it after 24 still frames moves the image by little.
    assert!(difference < 0.004, "mean difference {difference}");
    assert_silent(&ctx);
}

#[test]
fn accumulated_gtao_medium_converges_to_gtao_at_32_by_32() {
    // Without the blur, which hides the noise accumulation averages: after 64 frames of half
    // slices of 16 steps what is left is mostly the bias of their steps. Measured: 0.0386
    // for one frame, 0.0029 for 64 accumulated (0.0124 after 16, 0.0071 after 32; whole
    // slices of 8 steps a side settled at 0.0070, the bias of their steps).
    let ctx = context();
    let scene = Scene::builtin("boxes").unwrap();
    let view = scene.default_view;
    let settings = FrameSettings::new(64, 40, view.camera, view.projection);
    let medium = AoSettings {
        methods: vec![Method::Gtao],
        radius: view.radius,
        blur_radius: 0,
        ..AoSettings::default()
    };
    let one = |ao: AoSettings| {
        Frame::new(&ctx, &scene.mesh, settings, ao)
            .unwrap()
            .render()
            .unwrap()
            .ao
            .remove(0)
            .1
    };
    let converged = one(AoSettings {
        gtao: HorizonSteps::new(32, 32),
        ..medium.clone()
    });
    let single = mean_abs_difference(&one(medium.clone()), &converged);
    let accumulated = AoSettings {
        temporal_frames: 64,
        ..medium
    };
    let mut temporal = Frame::new(&ctx, &scene.mesh, settings, accumulated).unwrap();
    let settled = mean_abs_difference(&accumulate(&mut temporal, 0, 64), &converged);
    println!(
        "mean |gtao - gtao 32x32|, no blur: one frame {single:.5}, 64 accumulated {settled:.5}"
    );
    assert!(
        single > 0.03 && settled < 0.004,
        "{settled} against {single}"
    );
    assert_silent(&ctx);
}

/// The mean frame-to-frame change of the last `measured` of `frames` frames of `method`
/// (successive frame indices, a still camera) on the courtyard at 160 x 90, with
/// `temporal_frames` of accumulation (0: none).
fn steady_change(ctx: &std::sync::Arc<Context>, method: Method, temporal_frames: u32) -> f64 {
    let (frames, measured) = (60, 20);
    let scene = Scene::builtin("courtyard").unwrap();
    let view = scene.default_view;
    let settings = FrameSettings::new(160, 90, view.camera, view.projection);
    let ao = AoSettings {
        methods: vec![method],
        radius: view.radius,
        temporal_frames,
        ..AoSettings::default()
    };
    let mut frame = Frame::new(ctx, &scene.mesh, settings, ao).unwrap();
    let mut previous = Vec::new();
    let mut change = 0.0;
    for i in 0..frames {
        frame.set_frame_index(i);
        let current = frame.render().unwrap().ao.remove(0).1;
        if i >= frames - measured {
            change += mean_abs_difference(&current, &previous);
        }
        previous = current;
    }
    change / f64::from(measured)
}

#[test]
fn at_a_steady_state_accumulation_takes_out_most_of_the_frame_to_frame_change() {
    // docs/methods.md's table, first column: gtao keeps 0.129 of its raw frames' change,
    // hbao 0.172 (measured here). An outside engine read 0.43-0.48 for gtao: it changed
    // settings every 20 frames, and a change of settings starts the accumulation again.
    let ctx = context();
    for (method, most) in [(Method::Hbao, 0.2), (Method::Gtao, 0.16)] {
        let raw = steady_change(&ctx, method, 0);
        let accumulated = steady_change(&ctx, method, 16);
        let kept = accumulated / raw;
        println!("{method:?}: raw change {raw:.5}, accumulated {accumulated:.5}: {kept:.3} kept");
        assert!(raw > 0.0 && kept < most, "{method:?}: {kept} of {raw}");
    }
    assert_silent(&ctx);
}
