//! The SPIR-V instrumentation that counts the arithmetic of every pixel (`timing::op_count`),
//! checked against counts derived by hand from the GLSL of the measurement kernels, on
//! lavapipe with validation on (which also runs spirv-val on the rewritten modules).

#[path = "../../tests/common/mod.rs"]
mod common;

use common::*;
use glam::DVec3;
use vkao::headless::Mesh;
use vkao::settings::tile::DepthTile;
use vkao::settings::{AoSettings, FrameSettings};
use vkao::view::Camera;
use vkao::Method;
use vkao_lab::timing::op_count::OpClass;
use vkao_lab::timing::variant::{KernelShader, KernelVariant};

/// A square that covers part of the view, so that some pixels are background.
fn plane_mesh() -> Mesh {
    square(DVec3::new(0.0, 0.0, -5.0), DVec3::X, DVec3::Y, 3.0)
}

fn view() -> FrameSettings {
    let camera = Camera::new(DVec3::ZERO, DVec3::NEG_Z, DVec3::Y);
    settings(24, 16, camera, projection(60.0, 0.1, None, true))
}

/// Per-pixel counts of `shader` instrumented for `class`, with `samples` rounds.
fn counts(shader: KernelShader, class: OpClass, samples: u32, method: Method) -> Vec<f32> {
    let ao = AoSettings {
        methods: vec![method],
        samples,
        blur_radius: 0,
        ..AoSettings::default()
    };
    let variant = KernelVariant {
        shader,
        count_ops: Some(class),
        ..KernelVariant::default()
    };
    let ctx = context();
    let values = {
        let mut frame = variant.frame(&ctx, &plane_mesh(), view(), ao).unwrap();
        frame.render().unwrap().ao.remove(0).1
    };
    assert_no_validation_messages(&ctx);
    values
}

fn only_value(values: &[f32]) -> f32 {
    assert!(values.iter().all(|&v| v == values[0]), "{values:?}");
    values[0]
}

#[test]
fn the_memory_floor_does_five_operations_per_pixel() {
    // The dispatch's origin added to the pixel (two integer adds), and the bounds test: two
    // integer comparisons and their any().
    for (class, expected) in [(OpClass::Basic, 5.0), (OpClass::Transcendental, 0.0)] {
        let c = counts(KernelShader::MemoryFloor, class, 1, Method::Ssao);
        assert_eq!(only_value(&c), expected, "{class:?}");
    }
}

#[test]
fn memory_is_counted_by_image_and_shared_access() {
    // The memory floor reads its depth once and writes once, every pixel, no shared memory.
    for (class, expected) in [
        (OpClass::ImageReads, 1.0),
        (OpClass::ImageWrites, 1.0),
        (OpClass::SharedReads, 0.0),
        (OpClass::SharedWrites, 0.0),
    ] {
        let c = counts(KernelShader::MemoryFloor, class, 1, Method::Ssao);
        assert_eq!(only_value(&c), expected, "{class:?}");
    }
    // ssao with 16 samples reading depth directly: on geometry its own depth (1), its four
    // neighbours for the slope (4) and one fetch a sample (16): 21 where every sample lands
    // on screen (most pixels here), fewer near the edges; background reads its depth and
    // stops. Through the shared tile the same 21 reads come
    // from shared memory, which every thread first fills (a 12 x 12 tile over 8 x 8
    // threads: 2 or 3 stores each).
    let depth = render(&plane_mesh(), view(), AoSettings::default()).linear_depth;
    let with = |reads: DepthTile, class| {
        let ao = AoSettings {
            methods: vec![Method::Ssao],
            samples: 16,
            blur_radius: 0,
            tile: reads,
            ..AoSettings::default()
        };
        let variant = KernelVariant {
            count_ops: Some(class),
            ..KernelVariant::default()
        };
        let ctx = context();
        let mut frame = variant.frame(&ctx, &plane_mesh(), view(), ao).unwrap();
        let values = frame.render().unwrap().ao.remove(0).1;
        assert_no_validation_messages(&ctx);
        values
    };
    let direct = with(DepthTile::default().direct(), OpClass::ImageReads);
    let (mut covered, mut all_on_screen) = (0, 0);
    for (&reads, &d) in direct.iter().zip(&depth) {
        if d > 0.0 {
            assert!((2.0..=21.0).contains(&reads), "{reads}");
            covered += 1;
            all_on_screen += usize::from(reads == 21.0);
        } else {
            assert_eq!(reads, 1.0);
        }
    }
    assert!(2 * all_on_screen > covered, "{all_on_screen} of {covered}");
    let none = with(DepthTile::default().direct(), OpClass::SharedReads);
    assert!(none.iter().all(|&n| n == 0.0));
    let shared_reads = with(DepthTile::default().shared(), OpClass::SharedReads);
    let shared_writes = with(DepthTile::default().shared(), OpClass::SharedWrites);
    assert!(
        shared_writes.iter().all(|&n| n == 2.0 || n == 3.0),
        "{shared_writes:?}"
    );
    assert_eq!(shared_reads, direct);
}

#[test]
fn each_probe_round_counts_what_its_glsl_does() {
    let basic = KernelShader::ArithmeticProbe(OpClass::Basic);
    let transcendental = KernelShader::ArithmeticProbe(OpClass::Transcendental);
    let at = |shader, class, samples| only_value(&counts(shader, class, samples, Method::Ssao));
    // Multiply-add probe: four vec4 multiply-adds (32) and the loop's increment and test (2)
    // per round, no transcendental.
    let base = at(basic, OpClass::Basic, 1) - 34.0;
    for rounds in [2, 5] {
        assert_eq!(
            at(basic, OpClass::Basic, rounds),
            base + 34.0 * rounds as f32
        );
        assert_eq!(at(basic, OpClass::Transcendental, rounds), 0.0);
    }
    // Transcendental probe: 4 sqrt, 4 cos and 4 acos per round, with the two vec4 operations
    // that keep them in range (8) and the loop's 2.
    let base = at(transcendental, OpClass::Basic, 1) - 10.0;
    for rounds in [1, 2, 5] {
        assert_eq!(
            at(transcendental, OpClass::Transcendental, rounds),
            12.0 * rounds as f32
        );
        assert_eq!(
            at(transcendental, OpClass::Basic, rounds),
            base + 10.0 * rounds as f32
        );
    }
}

#[test]
fn an_instrumented_kernel_counts_its_own_loop() {
    // ssao with 16 samples: 8 antipodal pairs, each with one sqrt, one cos and one sin;
    // background returns before the loop.
    let c = counts(
        KernelShader::Method,
        OpClass::Transcendental,
        16,
        Method::Ssao,
    );
    let depth = render(&plane_mesh(), view(), AoSettings::default()).linear_depth;
    assert_eq!(c.len(), depth.len());
    let (mut covered, mut background) = (0, 0);
    for (&count, &d) in c.iter().zip(&depth) {
        if d > 0.0 {
            assert_eq!(count, 24.0);
            covered += 1;
        } else {
            assert_eq!(count, 0.0);
            background += 1;
        }
    }
    assert!(covered > 0 && background > 0);
    // Every kernel's counts are whole numbers, more on geometry than on background.
    for method in Method::ALL {
        let c = counts(KernelShader::Method, OpClass::Basic, 16, method);
        let (lo, hi) = c
            .iter()
            .zip(&depth)
            .fold((f32::MAX, 0.0f32), |(lo, hi), (&n, &d)| {
                assert!(n.fract() == 0.0 && n > 0.0, "{method:?}: {n}");
                if d > 0.0 {
                    (lo, hi.max(n))
                } else {
                    (lo.min(n), hi)
                }
            });
        assert!(
            hi > 10.0 * lo,
            "{method:?}: background {lo}, geometry up to {hi}"
        );
    }
}
