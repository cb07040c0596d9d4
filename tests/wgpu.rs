//! vkao inside a headless wgpu 30 application on lavapipe, with validation and
//! synchronization validation on: `examples/wgpu_headless.rs` renders depth with wgpu,
//! records gtao with vkao from wgpu's textures on wgpu's queue, and copies the AO out with
//! wgpu. Its AO must be vkao's own frame of the same depth, bit for bit, with no validation
//! message.

#[path = "../examples/wgpu_headless.rs"]
mod example;

use vkao::frame::{AoSettings, Frame};
use vkao::scene::Scene;
use vkao::vk::{Context, ContextOptions};
use vkao::Method;

#[test]
fn the_wgpu_example_gives_vkaos_own_frame_of_wgpus_depth_with_no_validation_message() {
    let run = example::run(64, 40).expect("the example runs");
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
    let scene = Scene::load("builtin:boxes").unwrap();
    let settings = AoSettings {
        methods: vec![Method::Gtao],
        radius: run.radius,
        ..AoSettings::default()
    };
    let mut frame = Frame::new(&ctx, &scene.mesh, run.settings, settings).unwrap();
    let own = frame.render_from_depth(&run.depth).unwrap();
    assert_eq!(
        run.ao, own.ao[0].1,
        "wgpu's AO is vkao's own frame of the same depth"
    );
    assert!(run.ao.iter().any(|&k| k < 0.9), "the boxes occlude");
    let log = ctx.validation().unwrap();
    assert_eq!((log.warnings(), log.errors()), (0, 0));
    let names: Vec<&str> = run.passes.iter().map(|(p, _)| p.as_str()).collect();
    assert_eq!(
        names,
        [
            "linear_depth",
            "gtao",
            "gtao.blur_h",
            "gtao.blur_v",
            "output"
        ]
    );
}
