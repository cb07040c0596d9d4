//! vkao inside a headless wgpu 30 application on lavapipe, with validation and
//! synchronization validation on: `examples/wgpu_headless.rs` renders depth with wgpu,
//! records gtao with vkao from wgpu's textures on wgpu's queue, and copies the AO out with
//! wgpu. Its AO must be vkao's own frame of the same depth, bit for bit, with no validation
//! message: for one frame, and for frames accumulated over wgpu's submissions.

#[path = "../examples/wgpu_headless.rs"]
mod example;

use vkao::settings::AoSettings;

use vkao::headless::Frame;
use vkao::headless::Scene;
use vkao::vk::{Context, ContextOptions};
use vkao::Method;

/// Runs the example for `frames` frames, up to `in_flight` at once, and compares its AO
/// with as many frames of vkao's own, from the same depth; returns the names of the passes
/// vkao timed.
fn compare_with_vkaos_own_frames(frames: u32, in_flight: u32) -> Vec<String> {
    let run = example::run(64, 40, frames, in_flight).expect("the example runs");
    assert!(run.validation.is_empty(), "{:#?}", run.validation);
    let mapping = run.settings.projection.depth_mapping();
    assert!(
        run.depth.iter().any(|&d| d != mapping.background),
        "wgpu rendered geometry"
    );
    // vkao's own frame, from the depth wgpu rendered.
    let ctx = Context::new(&ContextOptions {
        device_filter: std::env::var("VKAO_DEVICE").ok(),
        validate: true,
        echo_validation: true,
    })
    .unwrap();
    let scene = Scene::builtin("boxes").unwrap();
    let settings = AoSettings {
        methods: vec![Method::Gtao],
        radius: run.radius,
        temporal_frames: if frames > 1 { frames } else { 0 },
        ..AoSettings::default()
    };
    let mut frame = Frame::new(&ctx, &scene.mesh, run.settings, settings).unwrap();
    let mut own = Vec::new();
    let mut first = Vec::new();
    for index in 0..frames {
        frame.set_frame_index(index);
        own = frame.render_from_depth(&run.depth).unwrap().ao.remove(0).1;
        if index == 0 {
            first = own.clone();
        }
    }
    // Accumulated frames are not the first frame again.
    assert_eq!(frames > 1, own != first, "{frames} frames");
    assert_eq!(
        run.ao, own,
        "wgpu's AO is vkao's own frame of the same depth ({frames} frames)"
    );
    assert!(run.ao.iter().any(|&k| k < 0.9), "the boxes occlude");
    let log = ctx.validation().unwrap();
    assert_eq!((log.warnings(), log.errors()), (0, 0));
    run.passes.into_iter().map(|(p, _)| p).collect()
}

#[test]
fn the_wgpu_example_gives_vkaos_own_frame_of_wgpus_depth_with_no_validation_message() {
    assert_eq!(
        compare_with_vkaos_own_frames(1, 1),
        ["linear_depth", "gtao", "gtao.denoise", "output"]
    );
}

#[test]
fn accumulation_over_wgpus_submissions_gives_vkaos_own_accumulated_frames() {
    // Four frames, each a submission of its own on wgpu's queue: the history carries over,
    // with one frame in flight and with two (each waiting only for the one two back).
    assert_eq!(
        compare_with_vkaos_own_frames(4, 2),
        compare_with_vkaos_own_frames(4, 1)
    );
    assert_eq!(
        compare_with_vkaos_own_frames(4, 3),
        [
            "linear_depth",
            "gtao",
            // The one-pass denoise accumulates in the same dispatch.
            "gtao.temporal_denoise",
            "output"
        ]
    );
}
