//! The march over the depth buffer against the ray-traced reference, where the depth buffer
//! shows every occluder, and its cache.

#[path = "../../tests/common/mod.rs"]
mod common;

use common::*;
use vkao::headless::Scene;
use vkao::settings::FrameSettings;
use vkao_lab::marched::{march, MarchFrame, MarchSettings};
use vkao_lab::reference::{render_reference, ReferenceSettings};
use vkao_lab::report::metrics::{compare, interior};

fn reference_settings(cache_dir: Option<std::path::PathBuf>) -> ReferenceSettings {
    ReferenceSettings {
        spp: 128,
        seed: 5,
        cache_dir,
        progress: false,
    }
}

#[test]
fn on_a_corner_the_march_equals_the_reference_within_its_noise() {
    // The corner's floor and wall face the camera and the guard band holds what lies
    // within R beyond the view: the depth buffer shows every occluder, so the march of the
    // reference's own rays differs from it only where a ray meets the wall between two
    // steps (in the last of 32 steps) or through the slab.
    let scene = Scene::builtin("corner").unwrap();
    let view = scene.default_view;
    let (width, height) = (96, 54);
    let frame = FrameSettings {
        guard_band: 16,
        ..FrameSettings::new(width, height, view.camera, view.projection)
    };
    let ctx = context();
    let input = MarchFrame::render(&ctx, &scene.mesh, frame).unwrap();
    assert_no_validation_messages(&ctx);
    let rays = reference_settings(None);
    let truth = render_reference(&scene.mesh, &frame, view.radius, &rays).unwrap();
    let settings = MarchSettings::of_reference(&rays);
    let marched = march(&input.input(), view.radius, &[None], &settings)
        .unwrap()
        .remove(0);
    let view_depth = input.view_depth();
    let report = compare(
        &marched.k,
        &truth.k,
        &view_depth,
        width as usize,
        height as usize,
    );
    let (rmse, bias) = (report.interior.rmse.unwrap(), report.interior.bias.unwrap());
    // Measured: RMSE 0.0010, bias -0.0000 (the reference's own noise at 128 rays is about
    // 0.03 a pixel; these are the same rays, so it cancels).
    println!("marched against the reference: RMSE {rmse:.4}, bias {bias:+.4}");
    assert!(report.interior.pixels > (width * height) as usize / 2);
    assert!(rmse < 0.004, "RMSE {rmse}");
    assert!(bias.abs() < 0.003, "bias {bias}");
    // Open floor away from edges: 1 where the reference gives 1, but for a ray now and
    // then that passes just behind the wall's top edge, within the slab behind what the
    // buffer shows (2 pixels of 3118 here, one ray each).
    let measured = interior(&view_depth, width as usize, height as usize);
    let open: Vec<f32> = (0..measured.len())
        .filter(|&i| measured[i] && truth.k[i] == 1.0)
        .map(|i| marched.k[i])
        .collect();
    let closed: Vec<&f32> = open.iter().filter(|&&k| k != 1.0).collect();
    assert!(open.len() > 1000);
    assert!(closed.len() * 200 < open.len(), "{closed:?}");
    assert!(
        closed.iter().all(|&&k| k >= 1.0 - 2.0 / 128.0),
        "{closed:?}"
    );
}

#[test]
fn the_cache_returns_the_same_march_and_the_slab_is_part_of_its_key() {
    let dir = std::env::temp_dir().join(format!("vkao-march-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let scene = Scene::builtin("boxes").unwrap();
    let view = scene.default_view;
    let frame = FrameSettings {
        guard_band: 4,
        ..FrameSettings::new(24, 16, view.camera, view.projection)
    };
    let ctx = context();
    let input = MarchFrame::render(&ctx, &scene.mesh, frame).unwrap();
    assert_no_validation_messages(&ctx);
    let rays = reference_settings(Some(dir.clone()));
    let cached = |thickness| {
        let settings = MarchSettings::of_reference(&rays);
        march(&input.input(), view.radius, &[thickness], &settings)
            .unwrap()
            .remove(0)
    };
    let uncached = march(
        &input.input(),
        view.radius,
        &[Some(1.0)],
        &MarchSettings::of_reference(&reference_settings(None)),
    )
    .unwrap()
    .remove(0);
    let (first, again) = (cached(Some(1.0)), cached(Some(1.0)));
    assert!(!first.from_cache && again.from_cache);
    assert_eq!(again.k, uncached.k);
    assert_eq!(again.bent, uncached.bent);
    // Another slab is another entry, and another image; marched with one already cached,
    // both are computed, and the same as alone.
    let thin = cached(Some(0.05));
    assert!(!thin.from_cache);
    assert_ne!(thin.k, first.k);
    let fresh = march(
        &input.input(),
        view.radius,
        &[Some(1.0), Some(0.2)],
        &MarchSettings::of_reference(&rays),
    )
    .unwrap();
    assert!(!fresh[0].from_cache && !fresh[1].from_cache);
    assert_eq!(fresh[0].k, uncached.k);
    // Another depth buffer (the view one pixel narrower) is another entry.
    let narrower = FrameSettings { width: 23, ..frame };
    let other = MarchFrame::render(&ctx, &scene.mesh, narrower).unwrap();
    let marched = march(
        &other.input(),
        view.radius,
        &[Some(1.0)],
        &MarchSettings::of_reference(&rays),
    )
    .unwrap();
    assert!(!marched[0].from_cache);
    assert_no_validation_messages(&ctx);
    std::fs::remove_dir_all(&dir).unwrap();
}
