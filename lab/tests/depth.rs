//! The depth prepass against analytic answers and an independent ray cast, in every depth
//! convention, on lavapipe with validation on.

#[path = "../../tests/common/mod.rs"]
mod common;

use common::*;
use glam::DVec3;
use vkao::view::Camera;

fn max_relative_error(depth: &[f32], expected: impl Fn(usize) -> f64) -> f64 {
    depth
        .iter()
        .enumerate()
        .map(|(i, &d)| {
            let e = expected(i);
            assert!(d > 0.0, "pixel {i} shows no geometry (expected depth {e})");
            (f64::from(d) - e).abs() / e
        })
        .fold(0.0, f64::max)
}

#[test]
fn a_plane_facing_the_camera_has_its_distance_at_every_pixel() {
    // Near the origin and 1e5 units away: the eye is subtracted in f64 before upload.
    for eye in [DVec3::ZERO, DVec3::new(1e5, -2e5, 3e5)] {
        for (far, reverse_z) in CONVENTIONS {
            let distance = 7.3;
            let mesh = square(eye - DVec3::Z * distance, DVec3::X, DVec3::Y, 100.0);
            let camera = Camera::new(eye, eye - DVec3::Z, DVec3::Y);
            let s = settings(40, 30, camera, projection(60.0, 0.1, far, reverse_z));
            let depth = render_depth(&mesh, s);
            let err = max_relative_error(&depth, |_| distance);
            assert!(
                err < 1e-5,
                "eye {eye} far {far:?} reversed {reverse_z}: {err:e}"
            );
        }
    }
}

#[test]
fn a_tilted_plane_matches_the_ray_plane_intersection_at_every_pixel_centre() {
    let (width, height, fov) = (48, 32, 70.0);
    let point = DVec3::new(0.3, -0.2, -6.0);
    let normal = DVec3::new(0.2, 0.6, 1.0).normalize();
    let u = normal.cross(DVec3::X).normalize();
    let v = normal.cross(u);
    let mesh = square(point, u, v, 60.0);
    let camera = Camera::new(DVec3::ZERO, DVec3::new(0.1, 0.05, -1.0), DVec3::Y);
    for (far, reverse_z) in CONVENTIONS {
        let s = settings(width, height, camera, projection(fov, 0.05, far, reverse_z));
        let depth = render_depth(&mesh, s);
        let err = max_relative_error(&depth, |i| {
            let (x, y) = (i as u32 % width, i as u32 / width);
            let dir = pixel_ray(&camera, fov, width, height, x, y);
            (point - camera.eye).dot(normal) / dir.dot(normal)
        });
        // Measured on lavapipe: about 5e-7 with reversed Z, 7.6e-5 with standard Z (its
        // precision falls with distance, times the rasteriser's interpolation over a large
        // triangle).
        let tolerance = if reverse_z { 1e-5 } else { 1e-4 };
        assert!(err < tolerance, "far {far:?} reversed {reverse_z}: {err:e}");
    }
}

#[test]
fn an_object_above_and_right_of_centre_lands_in_the_upper_right() {
    let mesh = square(DVec3::new(1.5, 1.0, -5.0), DVec3::X, DVec3::Y, 0.4);
    let camera = Camera::new(DVec3::ZERO, DVec3::NEG_Z, DVec3::Y);
    let (width, height) = (32, 24);
    for (far, reverse_z) in CONVENTIONS {
        let depth = render_depth(
            &mesh,
            settings(width, height, camera, projection(60.0, 0.1, far, reverse_z)),
        );
        let covered: Vec<(u32, u32)> = (0..width * height)
            .filter(|&i| depth[i as usize] > 0.0)
            .map(|i| (i % width, i / width))
            .collect();
        assert!(covered.len() > 4, "the square is visible");
        assert!(
            covered
                .iter()
                .all(|&(x, y)| y < height / 2 && x > width / 2),
            "{covered:?}"
        );
    }
}

/// Pixels whose 3x3 neighbourhood in the ray cast is all geometry within 10% of the centre's
/// depth (no silhouette; a floor at 64x48 changes by a few percent a pixel): there,
/// raster and ray cast must agree on the surface seen.
fn interior(reference: &[Option<f64>], width: usize, height: usize, i: usize) -> bool {
    let (x, y) = (i % width, i / width);
    let Some(centre) = reference[i] else {
        return false;
    };
    if x == 0 || y == 0 || x + 1 == width || y + 1 == height {
        return false;
    }
    (y - 1..=y + 1).all(|ny| {
        (x - 1..=x + 1)
            .all(|nx| reference[ny * width + nx].is_some_and(|d| (d - centre).abs() < centre * 0.1))
    })
}

#[test]
fn an_obj_scene_matches_an_independent_ray_cast_in_every_convention() {
    let dir = std::env::temp_dir().join(format!("vkao-depth-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let obj = dir.join("boxes.obj");
    // A floor, one box as quads (triangulated by the loader) and a triangle in a second object.
    std::fs::write(
        &obj,
        "o floor\nv -4 0 -4\nv 4 0 -4\nv 4 0 4\nv -4 0 4\nf 1 2 3 4\n\
         o box\nv -1 0 -1\nv 1 0 -1\nv 1 1.5 -1\nv -1 1.5 -1\nv -1 0 1\nv 1 0 1\nv 1 1.5 1\nv -1 1.5 1\n\
         f 5 6 7 8\nf 9 10 11 12\nf 5 9 12 8\nf 6 10 11 7\nf 8 7 11 12\n\
         o tri\nv 2 0.5 2\nv 3 0.5 1\nv 2.5 2 1.5\nf 13 14 15\n",
    )
    .unwrap();
    let scene = vkao_lab::scene::load(obj.to_str().unwrap()).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(scene.mesh.triangles.len(), 2 + 10 + 1);

    let (width, height, fov) = (64, 48, 60.0);
    let camera = Camera::new(
        DVec3::new(3.0, 4.0, 6.5),
        DVec3::new(0.0, 0.5, 0.0),
        DVec3::Y,
    );
    let reference: Vec<Option<f64>> = (0..width * height)
        .map(|i| {
            let dir = pixel_ray(&camera, fov, width, height, i % width, i / width);
            ray_cast(&scene.mesh, camera.eye, dir)
        })
        .collect();
    for (far, reverse_z) in CONVENTIONS {
        let s = settings(width, height, camera, projection(fov, 0.1, far, reverse_z));
        let depth = render_depth(&scene.mesh, s);
        let (mut compared, mut worst) = (0, 0.0f64);
        for (i, &d) in depth.iter().enumerate() {
            match reference[i] {
                None => assert_eq!(d, 0.0, "pixel {i} should be background"),
                Some(expected) if interior(&reference, width as usize, height as usize, i) => {
                    let err = (f64::from(d) - expected).abs() / expected;
                    worst = worst.max(err);
                    compared += 1;
                }
                Some(_) => {}
            }
        }
        let hits = reference.iter().filter(|r| r.is_some()).count();
        assert!(
            compared > hits / 2,
            "only {compared} pixels compared, {hits} hits"
        );
        // Measured on lavapipe: 1.2e-5 standard Z, 5e-7 reversed Z.
        assert!(worst < 1e-4, "far {far:?} reversed {reverse_z}: {worst:e}");
    }
}
