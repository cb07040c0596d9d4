//! The horizon kernels (`hbao`, `gtao`) against closed forms and the behaviours their options
//! promise: a step seen from above where screen space sees every occluder, and seen level
//! towards the bottom of a wide view, a grazing view of a plane, the thickness model, the
//! pixel-radius clamp and the guard band.

mod common;

use common::*;
use glam::DVec3;
use vkao::headless::Mesh;
use vkao::settings::preset::Preset;
use vkao::settings::AoSettings;
use vkao::view::Camera;
use vkao::Method;

#[test]
fn step_truth_has_the_known_limits() {
    // A wall far taller than R is the corner: 1/2 at the crease.
    assert!((step_truth(1e-9, 100.0, 1.0) - 0.5).abs() < 2e-3);
    assert_eq!(step_truth(1.1, 0.3, 1.0), 1.0);
    assert!(step_truth(0.1, 0.3, 1.0) < step_truth(0.5, 0.3, 1.0));
}

/// gtao alone at radius R with `slices` x `steps` and no denoise: the kernel itself (a
/// one-sided blur next to a step would brighten it).
fn gtao_kernel(radius: f64, slices: u32, steps: u32) -> AoSettings {
    AoSettings {
        methods: vec![Method::Gtao],
        radius,
        blur_radius: 0,
        gtao: vkao::settings::preset::HorizonSteps::new(slices, steps),
        ..AoSettings::from_preset(Preset::Ultra)
    }
}

#[test]
fn gtao_matches_the_closed_form_of_a_step_seen_from_above() {
    // A floor, and a block of height 0.3 R filling z < 0. Seen straight from above with a
    // narrow field of view, the block's top edge is visible to every floor point that the
    // wall occludes, so the heightfield holds everything the ground truth needs.
    let (radius, height) = (1.0, 0.3);
    let mesh = step_scene(height);
    let camera = step_camera();
    // 0.05 world units per pixel: R spans 20 pixels.
    let (width, height_px, fov) = (96, 64, 6.0);
    let s = settings(width, height_px, camera, projection(fov, 0.5, None, true));
    let result = render(&mesh, s, gtao_kernel(radius, 8, 16));
    let gtao = &result.ao[0].1;
    let (mut sum, mut count, mut worst_band) = (0.0, 0, 0.0f64);
    let mut bands = vec![(0.0, 0.0, 0usize); 12];
    // The closed form tabulated every 0.002 R and interpolated (a 400 x 400 integral per
    // pixel is slow in a debug build).
    let table: Vec<f64> = (0..=600)
        .map(|i| step_truth(f64::from(i) * 0.002, height, radius))
        .collect();
    let truth_at = |d: f64| {
        let x = (d / 0.002).min(599.999);
        let i = x as usize;
        table[i] + (table[i + 1] - table[i]) * (x - i as f64)
    };
    for (i, &k) in gtao.iter().enumerate() {
        let p = surface_point(&mesh, &camera, fov, width, height_px, i).expect("covered");
        let truth = if p.z > 1e-6 { truth_at(p.z) } else { 1.0 };
        let err = (f64::from(k) - truth).abs();
        sum += err;
        count += 1;
        if p.z > 0.0 && p.z < 1.2 {
            let band = &mut bands[(p.z / 0.1) as usize];
            band.0 += f64::from(k);
            band.1 += truth;
            band.2 += 1;
        }
    }
    for (got, truth, n) in bands.iter().skip(1) {
        worst_band = worst_band.max(((got - truth) / *n as f64).abs());
    }
    let mean = sum / f64::from(count);
    // Measured: mean 0.0080; the worst band (0.1 to 0.2 R from the step) is 0.047 bright,
    // because the first depth sample past the block's edge lies up to a step gap plus half
    // a pixel beyond it (0.063 with 8 steps, 0.033 with 32 and the blur).
    assert!(mean < 0.03, "mean |error| {mean}");
    assert!(
        worst_band < 0.055,
        "worst band error {worst_band}: {bands:?}"
    );
}

#[test]
fn a_grazing_view_of_a_large_plane_is_unoccluded() {
    let mesh = square(DVec3::ZERO, DVec3::X, DVec3::Z, 1000.0);
    for elevation in [0.5f64, 2.0, 5.0] {
        // Looking along the plane, `elevation` degrees down from the horizon.
        let e = elevation.to_radians();
        let camera = Camera::new(
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0 - e.tan(), -1.0),
            DVec3::Y,
        );
        let s = settings(64, 48, camera, projection(40.0, 0.01, None, true));
        let ao = AoSettings {
            methods: vec![Method::Hbao, Method::Gtao],
            radius: 0.5,
            ..AoSettings::default()
        };
        let result = render(&mesh, s, ao);
        for (method, values) in &result.ao {
            let seen: Vec<f32> = values
                .iter()
                .zip(&result.linear_depth)
                .filter(|(_, d)| **d > 0.0)
                .map(|(k, _)| *k)
                .collect();
            assert!(!seen.is_empty());
            let worst = seen.iter().copied().fold(1.0f32, f32::min);
            assert!(
                worst >= 0.98,
                "{} at {elevation} degrees: min {worst}",
                method.name()
            );
        }
    }
}

/// A floor with a thin plate floating 0.2 above it, seen from above and to the side.
fn plate_scene() -> (Mesh, Camera) {
    let mut mesh = square(DVec3::ZERO, DVec3::X, DVec3::Z, 20.0);
    mesh.append(&square(DVec3::new(0.0, 0.2, 0.0), DVec3::X, DVec3::Z, 1.0));
    let camera = Camera::new(
        DVec3::new(0.0, 3.0, 4.0),
        DVec3::new(0.0, 0.0, 0.5),
        DVec3::Y,
    );
    (mesh, camera)
}

#[test]
fn thickness_lets_light_under_a_thin_plate_that_a_heightfield_blocks() {
    let (mesh, camera) = plate_scene();
    let (width, height, fov) = (80, 60, 50.0);
    let s = settings(width, height, camera, projection(fov, 0.05, None, true));
    // The floor just in front of the plate's near edge, where R reaches under it.
    let floor_pixels: Vec<usize> = (0..(width * height) as usize)
        .filter(|&i| {
            surface_point(&mesh, &camera, fov, width, height, i)
                .is_some_and(|p| p.y.abs() < 1e-9 && p.z > 1.05 && p.z < 1.3 && p.x.abs() < 0.8)
        })
        .collect();
    assert!(floor_pixels.len() > 10);
    let mean = |thickness: Option<f64>, method: Method| {
        let ao = AoSettings {
            methods: vec![method],
            radius: 1.0,
            thickness,
            ..AoSettings::default()
        };
        let result = render(&mesh, s, ao);
        floor_pixels
            .iter()
            .map(|&i| f64::from(result.ao[0].1[i]))
            .sum::<f64>()
            / floor_pixels.len() as f64
    };
    for method in [Method::Hbao, Method::Gtao] {
        let (thin, solid) = (mean(Some(0.05), method), mean(None, method));
        assert!(
            thin > solid + 0.05,
            "{}: thin {thin} vs solid {solid}",
            method.name()
        );
    }
}

#[test]
fn a_close_up_with_a_huge_radius_stays_finite_and_the_clamp_bounds_its_reach() {
    // Close to a floor-wall crease with R far larger than the scene: the radius projects to
    // millions of pixels and only the clamp bounds the search.
    let mut mesh = square(DVec3::ZERO, DVec3::X, DVec3::Z, 20.0);
    mesh.append(&square(
        DVec3::new(0.0, 0.0, -1.0),
        DVec3::X,
        DVec3::Y,
        20.0,
    ));
    let camera = Camera::new(
        DVec3::new(0.0, 0.3, -0.6),
        DVec3::new(0.0, 0.0, -1.0),
        DVec3::Y,
    );
    let s = settings(48, 32, camera, projection(60.0, 0.001, None, true));
    let mut means = Vec::new();
    for max_radius_px in [1.0, 8.0, 64.0] {
        let ao = AoSettings {
            methods: vec![Method::Hbao, Method::Gtao],
            radius: 1e6,
            max_radius_px,
            ..AoSettings::default()
        };
        let result = render(&mesh, s, ao);
        for (method, values) in &result.ao {
            let name = method.name();
            assert!(
                values
                    .iter()
                    .all(|k| k.is_finite() && (0.0..=1.0).contains(k)),
                "{name}"
            );
            let mean = values.iter().map(|&k| f64::from(k)).sum::<f64>() / values.len() as f64;
            means.push((name, max_radius_px, mean));
        }
    }
    // More reach finds more of the crease: darker on average, for both methods.
    for method in ["hbao", "gtao"] {
        let series: Vec<f64> = means
            .iter()
            .filter(|m| m.0 == method)
            .map(|m| m.2)
            .collect();
        assert!(
            series[0] > series[1] && series[1] > series[2],
            "{method}: {means:?}"
        );
        assert!(series[2] < 0.9, "{method}: {means:?}");
    }
}

#[test]
fn the_guard_band_sees_occluders_outside_the_view_and_keeps_the_view_exact() {
    // A wall just outside the right edge of the view darkens the floor at that edge.
    let mut mesh = square(DVec3::ZERO, DVec3::X, DVec3::Z, 20.0);
    let wall_x = 1.45;
    mesh.append(&square(
        DVec3::new(wall_x, 1.0, 0.0),
        DVec3::Z,
        DVec3::Y,
        5.0,
    ));
    // Straight down, the right edge of a 40-degree view at height 4 is at x = 1.456 * aspect.
    let camera = Camera::new(DVec3::new(0.0, 4.0, 0.0), DVec3::ZERO, DVec3::NEG_Z);
    let (width, height) = (48, 48);
    let plain = settings(width, height, camera, projection(40.0, 0.05, None, true));
    assert!(plain.frustum().scale[0] > 0.0);
    let guarded = vkao::settings::FrameSettings {
        guard_band: 16,
        ..plain
    };
    let ao = AoSettings {
        methods: vec![Method::Gtao],
        radius: 1.0,
        blur_radius: 0,
        ..AoSettings::default()
    };
    let a = render(&mesh, plain, ao.clone());
    let b = render(&mesh, guarded, ao);
    assert_eq!(a.linear_depth.len(), (width * height) as usize);
    assert_eq!(
        a.linear_depth, b.linear_depth,
        "the view is the same with a guard band"
    );
    let column_mean = |values: &[f32], x: u32| {
        (0..height)
            .map(|y| f64::from(values[(y * width + x) as usize]))
            .sum::<f64>()
            / f64::from(height)
    };
    let edge_plain = column_mean(&a.ao[0].1, width - 1);
    let edge_guarded = column_mean(&b.ao[0].1, width - 1);
    assert!(
        edge_guarded < edge_plain - 0.05,
        "edge {edge_plain} -> {edge_guarded}"
    );
    // Far from the border nothing changes.
    assert!((column_mean(&a.ao[0].1, 4) - column_mean(&b.ao[0].1, 4)).abs() < 1e-6);
}

#[test]
fn gtao_reaches_a_wall_within_r_towards_the_edge_of_the_view() {
    // The step of the test above with a wall as tall as R, seen level from 2 R up with a
    // 90 degree field of view: the floor in front of the wall fills the bottom of the view,
    // 35 to 45 degrees below its axis. There the R-sphere around a floor point reaches 1.23
    // to 1.41 times further up the screen than R at the point's depth, and the wall's upper
    // part lies in that extra reach; and slices spaced evenly on screen are spaced unevenly
    // about the view ray, fewer of them pointing up at the wall.
    let (radius, wall) = (1.0, 1.0);
    let mesh = step_scene(wall);
    let camera = Camera::new(
        DVec3::new(0.0, 2.0, 2.9),
        DVec3::new(0.0, 2.0, -10.0),
        DVec3::Y,
    );
    let (width, height_px, fov) = (128, 72, 90.0);
    let s = settings(width, height_px, camera, projection(fov, 0.1, None, true));
    let result = render(&mesh, s, gtao_kernel(radius, 16, 16));
    let gtao = &result.ao[0].1;
    let (mut signed, mut absolute, mut count) = (0.0, 0.0, 0usize);
    for (i, &k) in gtao.iter().enumerate() {
        let Some(p) = surface_point(&mesh, &camera, fov, width, height_px, i) else {
            continue;
        };
        // Floor points between 0.1 R and 0.9 R in front of the wall.
        if p.y.abs() < 1e-6 && p.z > 0.1 && p.z < 0.9 {
            let error = f64::from(k) - step_truth(p.z, wall, radius);
            signed += error;
            absolute += error.abs();
            count += 1;
        }
    }
    assert!(count > 200, "{count} floor pixels");
    let (bias, mean) = (signed / count as f64, absolute / count as f64);
    // Measured: bias +0.018, mean |error| 0.020 (steps past the wall's top edge, as above).
    // Steps over R at the point's depth, slices unweighted: +0.062; the reach alone: +0.050;
    // the weights alone: +0.039.
    println!("{count} floor pixels: bias {bias:+.4}, mean |error| {mean:.4}");
    assert!(
        bias.abs() < 0.03 && mean < 0.035,
        "bias {bias}, mean |error| {mean}"
    );
}
