//! Every screen-space AO kernel (`ssao`, `hemi`, `hbao`, `gtao`) with its blur on lavapipe
//! with validation on: open planes stay unoccluded, a corner darkens towards its crease and
//! `hemi` and `gtao` follow the ground-truth definition there, the tile changes nothing,
//! results are deterministic, background is exactly 1 and every value is finite and in
//! [0, 1].

#[path = "../../tests/common/mod.rs"]
mod common;

use common::*;
use glam::DVec3;
use vkao::headless::Scene;
use vkao::settings::tile::DepthTile;
use vkao::settings::AoSettings;
use vkao::view::Camera;
use vkao::Method;
use vkao_lab::timing::variant::KernelVariant;

const METHODS: [Method; 4] = [Method::Ssao, Method::Hemi, Method::Hbao, Method::Gtao];

fn ao_settings(methods: &[Method], radius: f64, blur_radius: u32) -> AoSettings {
    AoSettings {
        methods: methods.to_vec(),
        radius,
        blur_radius,
        ..AoSettings::default()
    }
}

fn assert_valid_range(values: &[f32], what: &str) {
    for (i, &k) in values.iter().enumerate() {
        assert!(
            k.is_finite() && (0.0..=1.0).contains(&k),
            "{what}: pixel {i} = {k}"
        );
    }
}

#[test]
fn an_open_plane_is_unoccluded_at_every_tilt() {
    let camera = Camera::new(DVec3::ZERO, DVec3::NEG_Z, DVec3::Y);
    // The point-sampling methods are specified to 80 degrees, the horizon methods to 85.
    for tilt in [0.0f64, 30.0, 60.0, 80.0, 85.0] {
        let methods: &[Method] = if tilt > 80.0 { &METHODS[2..] } else { &METHODS };
        let t = tilt.to_radians();
        // The plane's normal leans away from the view axis by `tilt` (about the x axis).
        let normal = DVec3::new(0.0, t.sin(), t.cos());
        let u = DVec3::X;
        let v = normal.cross(u);
        let mesh = square(DVec3::new(0.0, 0.0, -5.0), u, v, 500.0);
        for blur in [0, 4] {
            let s = settings(64, 48, camera, projection(60.0, 0.05, None, true));
            let result = render(&mesh, s, ao_settings(methods, 1.0, blur));
            for (method, ao) in &result.ao {
                assert_valid_range(ao, method.name());
                let seen: Vec<f32> = (0..ao.len())
                    .filter(|&i| result.linear_depth[i] > 0.0)
                    .map(|i| ao[i])
                    .collect();
                assert!(
                    seen.len() > ao.len() / 3,
                    "tilt {tilt}: plane covers the view"
                );
                let worst = seen.iter().copied().fold(1.0f32, f32::min);
                assert!(
                    worst >= 0.98,
                    "{} tilt {tilt} blur {blur}: min k_A {worst}",
                    method.name()
                );
            }
        }
    }
}

#[test]
fn corner_truth_has_the_known_limits() {
    // At the crease half the hemisphere (the wall side) is blocked, cosine-weighted: 1/2.
    assert!((corner_truth(0.0, 1.0) - 0.5).abs() < 1e-3);
    assert_eq!(corner_truth(1.0, 1.0), 1.0);
    assert!(corner_truth(0.3, 1.0) > corner_truth(0.1, 1.0));
}

#[test]
fn a_corner_darkens_towards_its_crease_and_hemi_follows_the_ground_truth() {
    let (mesh, camera) = corner_scene();
    let (width, height, fov, radius) = (80, 60, 60.0, 1.0);
    let s = settings(width, height, camera, projection(fov, 0.05, None, true));
    let result = render(&mesh, s, ao_settings(&METHODS, radius, 4));
    // Distance of each pixel's surface point from the crease, from an exact ray cast.
    let distance: Vec<Option<f64>> = (0..width * height)
        .map(|i| {
            let p = surface_point(&mesh, &camera, fov, width, height, i as usize)?;
            Some(if p.y.abs() < 1e-6 { p.z + 3.0 } else { p.y })
        })
        .collect();
    for (method, ao) in &result.ao {
        assert_valid_range(ao, method.name());
        // Mean k_A in bands of distance from the crease, 0.1 R wide, up to 1.5 R.
        let bands = 15;
        let mut sums = vec![(0.0, 0usize); bands];
        for (i, d) in distance.iter().enumerate() {
            if let Some(d) = d {
                let band = (d / (0.1 * radius)) as usize;
                if band < bands {
                    sums[band].0 += f64::from(ao[i]);
                    sums[band].1 += 1;
                }
            }
        }
        let means: Vec<f64> = sums.iter().map(|(s, n)| s / (*n).max(1) as f64).collect();
        assert!(sums.iter().all(|(_, n)| *n >= 10), "{sums:?}");
        let name = method.name();
        assert!(means[0] < 0.9, "{name}: crease band {means:?}");
        for pair in means.windows(2) {
            assert!(pair[1] >= pair[0] - 0.02, "{name}: not monotonic {means:?}");
        }
        assert!(
            means[bands - 1] > 0.97,
            "{name}: far from the crease {means:?}"
        );
        if matches!(method, Method::Hemi | Method::Gtao) {
            let errors: Vec<f64> = distance
                .iter()
                .enumerate()
                .filter_map(|(i, d)| Some(f64::from(ao[i]) - corner_truth((*d)?, radius)))
                .collect();
            let rmse = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
            assert!(
                rmse < 0.15,
                "hemi RMSE against the corner's ground truth: {rmse}"
            );
        }
    }
}

#[test]
fn the_tile_changes_nothing_and_runs_repeat_exactly() {
    let scene = Scene::builtin("boxes").unwrap();
    let view = scene.default_view;
    // 67 x 41: neither side a multiple of any workgroup.
    let s = settings(67, 41, view.camera, view.projection);
    // Each read named, since the default resolves to direct fetch on lavapipe.
    let wide = DepthTile {
        group: 16,
        apron: 8,
        ..DepthTile::default()
    }
    .shared();
    for blur in [0, 3] {
        let tiled = AoSettings {
            tile: DepthTile::default().shared(),
            ..ao_settings(&METHODS, view.radius, blur)
        };
        let a = render(&scene.mesh, s, tiled.clone());
        let b = render(&scene.mesh, s, tiled.clone());
        for tile in [
            DepthTile::default().direct(),
            DepthTile::default(),
            wide,
            wide.direct(),
        ] {
            let other = render(
                &scene.mesh,
                s,
                AoSettings {
                    tile,
                    ..tiled.clone()
                },
            );
            for i in 0..METHODS.len() {
                let name = a.ao[i].0.name();
                assert_eq!(a.ao[i].1, other.ao[i].1, "{name}: {tile:?} differs");
            }
        }
        // The measurement variant that shades background too gives the same image.
        let ctx = context();
        let no_skip = KernelVariant {
            skip_empty: false,
            ..KernelVariant::default()
        }
        .frame(&ctx, &scene.mesh, s, tiled.clone())
        .unwrap()
        .render()
        .unwrap();
        assert_no_validation_messages(&ctx);
        for i in 0..METHODS.len() {
            let name = a.ao[i].0.name();
            assert_eq!(
                a.ao[i].1, no_skip.ao[i].1,
                "{name}: shading background differs"
            );
        }
        for i in 0..METHODS.len() {
            let name = a.ao[i].0.name();
            assert_eq!(a.ao[i].1, b.ao[i].1, "{name}: two runs differ");
            assert_valid_range(&a.ao[i].1, name);
            let occluded = a.ao[i].1.iter().filter(|&&k| k < 0.95).count();
            assert!(
                occluded > 40,
                "{name}: the boxes show AO ({occluded} pixels)"
            );
            for (k, d) in a.ao[i].1.iter().zip(&a.linear_depth) {
                if *d == 0.0 {
                    assert_eq!(*k, 1.0, "{name}: background must be exactly 1");
                }
            }
        }
    }
}

#[test]
fn a_radius_under_one_pixel_gives_exactly_one() {
    let (mesh, camera) = corner_scene();
    let s = settings(40, 30, camera, projection(60.0, 0.05, Some(100.0), false));
    let result = render(&mesh, s, ao_settings(&METHODS, 1e-4, 0));
    for (method, ao) in &result.ao {
        assert!(ao.iter().all(|&k| k == 1.0), "{}", method.name());
    }
}
