//! Bent normals (`AoSettings::bent_normals`) of hemi, hbao and gtao, and of the reference,
//! on lavapipe with validation on: an open plane's bent normal is its normal, background has
//! none, the AO is the same with them as without, and at a corner every method's bent normal
//! and the reference's follow the exact cosine-weighted mean open direction.

#[path = "../../tests/common/mod.rs"]
mod common;

use common::*;
use glam::{DVec3, Vec3};
use vkao::settings::AoSettings;
use vkao::view::Camera;
use vkao::Method;
use vkao_lab::reference::{render_reference, ReferenceSettings};

const METHODS: [Method; 3] = [Method::Hemi, Method::Hbao, Method::Gtao];

fn with_bent_normals(methods: &[Method], radius: f64, bent_normals: bool) -> AoSettings {
    AoSettings {
        methods: methods.to_vec(),
        radius,
        bent_normals,
        ..AoSettings::default()
    }
}

fn degrees_between(a: [f32; 3], b: DVec3) -> f64 {
    Vec3::from(a).as_dvec3().angle_between(b).to_degrees()
}

#[test]
fn an_open_plane_bends_nothing_and_background_has_no_bent_normal() {
    let camera = Camera::new(DVec3::ZERO, DVec3::NEG_Z, DVec3::Y);
    for tilt in [0.0f64, 40.0, 70.0] {
        let t = tilt.to_radians();
        // The plane's normal leans away from the view axis by `tilt`; a plane this size
        // leaves the image's top (or nothing) to background.
        let normal = DVec3::new(0.0, t.sin(), t.cos());
        let u = DVec3::X;
        let mesh = square(DVec3::new(0.0, 0.0, -5.0), u, normal.cross(u), 30.0);
        let s = settings(64, 48, camera, projection(60.0, 0.05, None, true));
        let with = render(&mesh, s, with_bent_normals(&METHODS, 1.0, true));
        let without = render(&mesh, s, with_bent_normals(&METHODS, 1.0, false));
        // The AO is the same with bent normals as without, bit for bit.
        assert_eq!(with.ao, without.ao, "tilt {tilt}");
        assert!(without.bent_normals.is_empty());
        assert_eq!(with.bent_normals.len(), 3);
        // The camera looks down -z: view space is world space.
        for (method, bent) in &with.bent_normals {
            let mut seen = 0;
            for (i, b) in bent.iter().enumerate() {
                if with.linear_depth[i] > 0.0 {
                    let angle = degrees_between(*b, normal);
                    assert!(angle < 0.05, "{method:?} tilt {tilt}: {angle} deg at {i}");
                    seen += 1;
                } else {
                    assert_eq!(*b, [0.0; 3], "{method:?}: background at {i}");
                }
            }
            assert!(
                seen > bent.len() / 3,
                "{method:?}: the plane covers the view"
            );
        }
    }
}

#[test]
fn at_a_corner_every_bent_normal_leans_from_the_wall_as_the_exact_integral_says() {
    let (mesh, camera) = corner_scene();
    let (width, height, fov, radius) = (96, 72, 60.0, 1.0);
    let s = settings(width, height, camera, projection(fov, 0.05, None, true));
    let result = render(&mesh, s, with_bent_normals(&METHODS, radius, true));
    let reference =
        render_reference(&mesh, &s, radius, &ReferenceSettings::uncached(256, 1)).unwrap();
    // The floor pixels within R of the crease (away from the image's border and the
    // crease's own pixel row), with their exact bent normals in view space.
    let to_view = camera.view_rotation();
    let floor: Vec<(usize, DVec3)> = (0..(width * height) as usize)
        .filter_map(|i| {
            let (x, y) = (i as u32 % width, i as u32 / width);
            if x < 2 || y < 2 || x + 2 >= width || y + 2 >= height {
                return None;
            }
            let p = surface_point(&mesh, &camera, fov, width, height, i)?;
            let d = p.z + 3.0;
            (p.y.abs() < 1e-6 && (0.05..radius).contains(&d))
                .then(|| (i, to_view.transform_vector3(corner_bent_truth(d, radius))))
        })
        .collect();
    assert!(floor.len() > 300, "{} floor pixels", floor.len());
    let mean_angle = |bent: &[[f32; 3]]| {
        let sum: f64 = floor
            .iter()
            .map(|&(i, truth)| degrees_between(bent[i], truth))
            .sum();
        sum / floor.len() as f64
    };
    // The normal itself is far off near the crease: a bent normal must do better.
    let normal = to_view.transform_vector3(DVec3::Y).as_vec3().to_array();
    let unbent = mean_angle(&vec![normal; (width * height) as usize]);
    assert!(unbent > 10.0, "the normal is {unbent} deg from the truth");
    // The reference's is the truth within its Monte-Carlo error (256 rays a pixel).
    let from_reference = mean_angle(&reference.bent);
    let mut report = format!("normal {unbent:.2}, reference {from_reference:.2}");
    assert!(from_reference < 1.0, "{report}");
    // Measured: the normal 11.4, the reference 0.4, hemi 8.0, hbao 6.7, gtao 2.5 degrees on
    // average over this band (the medium preset, blurred with the AO). Near the crease half
    // the hemisphere is the wall: hemi's 16 samples and hbao's 4 directions place it
    // coarsely, gtao's closed-form arcs exactly.
    for (method, bent) in &result.bent_normals {
        let angle = mean_angle(bent);
        report += &format!(", {} {angle:.2}", method.name());
        let bound = match method {
            Method::Hemi => 9.5,
            Method::Hbao => 8.0,
            Method::Gtao => 3.5,
            other => panic!("no measured bound for {other:?}'s bent normals"),
        };
        assert!(angle < bound, "{method:?}: {report}");
    }
    println!("mean angle to the exact bent normal (deg): {report}");
    assert_no_validation_messages(&context());
}
