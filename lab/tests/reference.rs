//! The ray-traced reference against closed forms and an independent ray tracer, its
//! determinism and its cache.

#[path = "../../tests/common/mod.rs"]
mod common;

use std::f64::consts::PI;

use common::*;
use glam::DVec3;
use vkao::headless::{Mesh, Scene};
use vkao::settings::FrameSettings;
use vkao::view::Camera;
use vkao_lab::reference::{render_reference, ReferenceSettings};

fn settings(spp: u32, cache_dir: Option<std::path::PathBuf>) -> ReferenceSettings {
    ReferenceSettings {
        spp,
        seed: 1,
        cache_dir,
        progress: false,
    }
}

fn corner_scene(size: f64) -> (Mesh, Camera) {
    let mut mesh = square(DVec3::ZERO, DVec3::X, DVec3::Z, size);
    mesh.append(&square(
        DVec3::new(0.0, 0.0, -3.0),
        DVec3::X,
        DVec3::Y,
        size,
    ));
    let camera = Camera::new(
        DVec3::new(0.0, 2.5, 1.0),
        DVec3::new(0.0, 0.0, -1.5),
        DVec3::Y,
    );
    (mesh, camera)
}

#[test]
fn an_open_plane_is_exactly_one() {
    let mesh = square(DVec3::ZERO, DVec3::X, DVec3::Z, 100.0);
    let camera = Camera::new(DVec3::new(0.0, 2.0, 3.0), DVec3::ZERO, DVec3::Y);
    let frame = FrameSettings::new(32, 24, camera, projection(60.0, 0.1, None, false));
    let image = render_reference(&mesh, &frame, 1.0, &settings(64, None)).unwrap();
    assert!(image.k.iter().all(|&k| k == 1.0));
    assert!(image.rays > 0 && !image.from_cache);
}

#[test]
fn a_corner_matches_its_closed_form_within_the_monte_carlo_noise() {
    let spp = 256;
    for (radius, size) in [(1.0, 50.0), (1e6, 1e9)] {
        let (mesh, camera) = corner_scene(size);
        let (width, height, fov) = (32, 24, 60.0);
        let frame = FrameSettings::new(width, height, camera, projection(fov, 0.05, None, true));
        let image = render_reference(&mesh, &frame, radius, &settings(spp, None)).unwrap();
        let (mut floor_pixels, mut sum_err, mut sum_var) = (0, 0.0, 0.0);
        for (i, &k) in image.k.iter().enumerate() {
            let p = surface_point(&mesh, &camera, fov, width, height, i).expect("covered");
            if p.y.abs() > 1e-6 {
                continue; // the wall
            }
            let d = p.z + 3.0;
            // With R infinite every direction towards the wall hits it: exactly 1/2.
            let truth = if radius > 1e5 {
                0.5
            } else {
                corner_truth(d, radius)
            };
            if truth == 1.0 {
                assert_eq!(k, 1.0, "R = {radius} < d = {d} must give exactly 1");
                continue;
            }
            let sigma = (truth * (1.0 - truth) / f64::from(spp)).sqrt();
            let err = f64::from(k) - truth;
            assert!(
                err.abs() <= 3.0 * sigma + 1e-3,
                "R {radius} d {d}: {k} vs {truth} (sigma {sigma})"
            );
            floor_pixels += 1;
            sum_err += err;
            sum_var += sigma * sigma;
        }
        assert!(floor_pixels > 50);
        // The mean error over all floor pixels is within three standard errors too.
        let bound = 3.0 * sum_var.sqrt() / f64::from(floor_pixels);
        let mean = sum_err / f64::from(floor_pixels);
        assert!(
            mean.abs() <= bound,
            "R {radius}: mean error {mean} vs {bound}"
        );
    }
}

/// An independent estimate of k_A: brute-force f64 ray casting (tests/common) with plain
/// random cosine-weighted directions from a different generator.
fn independent_reference(mesh: &Mesh, frame: &FrameSettings, radius: f64, spp: u32) -> Vec<f64> {
    let (w, h) = (frame.width, frame.height);
    let fov = frame.projection.fov_y_degrees;
    let mut state = 0x1234_5678_9ABC_DEF1u64;
    let mut next = move || {
        // xorshift64*
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..w * h)
        .map(|i| {
            let dir = pixel_ray(&frame.camera, fov, w, h, i % w, i / w).normalize();
            let Some(t) = ray_cast(mesh, frame.camera.eye, dir) else {
                return 1.0;
            };
            let p = frame.camera.eye + dir * t;
            // The geometric normal of the nearest triangle the ray hits.
            let n = mesh
                .triangles
                .iter()
                .map(|tri| tri.map(|v| mesh.positions[v as usize]))
                .filter_map(|[a, b, c]| {
                    let single = Mesh {
                        positions: vec![a, b, c],
                        triangles: vec![[0, 1, 2]],
                    };
                    let hit = ray_cast(&single, frame.camera.eye, dir)?;
                    ((hit - t).abs() < 1e-9 * t.max(1.0)).then(|| (b - a).cross(c - a).normalize())
                })
                .next()
                .expect("the hit triangle");
            let n = if n.dot(dir) > 0.0 { -n } else { n };
            let (u, v) = n.any_orthonormal_pair();
            let origin = p + n * 1e-7 * p.abs().max_element().max(1.0);
            let open = (0..spp)
                .filter(|_| {
                    let (r1, r2) = (next(), next());
                    let (s, phi) = (r1.sqrt(), 2.0 * PI * r2);
                    let w = u * (s * phi.cos()) + v * (s * phi.sin()) + n * (1.0 - r1).sqrt();
                    ray_cast(mesh, origin, w).is_none_or(|hit| hit > radius)
                })
                .count();
            open as f64 / f64::from(spp)
        })
        .collect()
}

#[test]
fn the_reference_agrees_with_an_independent_ray_tracer() {
    let scene = Scene::builtin("boxes").unwrap();
    let view = scene.default_view;
    let frame = FrameSettings::new(24, 16, view.camera, view.projection);
    let ours = render_reference(&scene.mesh, &frame, view.radius, &settings(256, None)).unwrap();
    let theirs = independent_reference(&scene.mesh, &frame, view.radius, 256);
    let n = ours.k.len() as f64;
    let diffs: Vec<f64> = ours
        .k
        .iter()
        .zip(&theirs)
        .map(|(a, b)| f64::from(*a) - b)
        .collect();
    let rmse = (diffs.iter().map(|d| d * d).sum::<f64>() / n).sqrt();
    let bias = diffs.iter().sum::<f64>() / n;
    assert!(rmse < 0.035, "RMSE {rmse}");
    assert!(bias.abs() < 0.005, "bias {bias}");
    assert!(
        ours.k.iter().any(|&k| k < 0.8),
        "the boxes occlude something"
    );
}

#[test]
fn runs_repeat_exactly_and_the_cache_returns_the_same_image() {
    let dir = std::env::temp_dir().join(format!("vkao-ref-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let scene = Scene::builtin("corner").unwrap();
    let view = scene.default_view;
    let frame = FrameSettings::new(20, 12, view.camera, view.projection);
    let uncached = render_reference(&scene.mesh, &frame, view.radius, &settings(32, None)).unwrap();
    let again = render_reference(&scene.mesh, &frame, view.radius, &settings(32, None)).unwrap();
    assert_eq!(uncached.k, again.k);
    let first = render_reference(
        &scene.mesh,
        &frame,
        view.radius,
        &settings(32, Some(dir.clone())),
    )
    .unwrap();
    let cached = render_reference(
        &scene.mesh,
        &frame,
        view.radius,
        &settings(32, Some(dir.clone())),
    )
    .unwrap();
    assert!(!first.from_cache && cached.from_cache);
    assert_eq!(first.k, uncached.k);
    assert_eq!(cached.k, uncached.k);
    // A different radius is a different entry.
    let other = render_reference(
        &scene.mesh,
        &frame,
        view.radius * 2.0,
        &settings(32, Some(dir.clone())),
    )
    .unwrap();
    assert!(!other.from_cache);
    std::fs::remove_dir_all(&dir).unwrap();
}
