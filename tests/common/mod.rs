//! Headless setup shared by the Vulkan tests: a lavapipe (or any) device with the validation
//! layer and synchronization validation on, and a check that it delivered no message.
//!
//! There is no skipping: a machine without Vulkan fails these tests loudly.

#![allow(dead_code)] // Each test binary uses a different part of this module.

use std::sync::Arc;

use glam::DVec3;
use vkao::headless::Mesh;
use vkao::headless::{Frame, FrameResult};
use vkao::settings::{AoSettings, FrameSettings};
use vkao::view::{Camera, Far, Projection};
use vkao::vk::{Context, ContextOptions};

/// A validated context; panics with the reason when Vulkan or the layer is missing.
pub fn context() -> Arc<Context> {
    let options = ContextOptions {
        device_filter: std::env::var("VKAO_DEVICE").ok(),
        validate: true,
        echo_validation: false,
    };
    match Context::new(&options) {
        Ok(ctx) => ctx,
        Err(e) => panic!("Vulkan tests need a device and the validation layer: {e}"),
    }
}

/// Fails the test on any validation warning or error delivered so far.
pub fn assert_no_validation_messages(ctx: &Context) {
    let log = ctx.validation().expect("test contexts validate");
    let messages = log.messages();
    assert!(
        messages.is_empty(),
        "{} validation messages:\n{}",
        messages.len(),
        messages.join("\n")
    );
}

/// Renders linear depth, asserting a clean validation log before and after dropping the
/// frame (destruction is validated too).
pub fn render_depth(mesh: &Mesh, settings: FrameSettings) -> Vec<f32> {
    render(mesh, settings, AoSettings::default()).linear_depth
}

/// Renders a frame with AO, asserting a clean validation log (destruction included).
pub fn render(mesh: &Mesh, settings: FrameSettings, ao: AoSettings) -> FrameResult {
    let ctx = context();
    let result = {
        let mut frame = Frame::new(&ctx, mesh, settings, ao).expect("frame");
        frame.render().expect("render")
    };
    assert_no_validation_messages(&ctx);
    result
}

/// The boxes and their default view at `width` x `height` with a 16-pixel guard band:
/// the accuracy tests' configuration.
pub fn boxes_view(width: u32, height: u32) -> (vkao::headless::Scene, FrameSettings) {
    let scene = vkao::headless::Scene::builtin("boxes").unwrap();
    let view = scene.default_view;
    let frame = FrameSettings {
        guard_band: 16,
        ..FrameSettings::new(width, height, view.camera, view.projection)
    };
    (scene, frame)
}

#[allow(unused_imports)] // Not every test binary draws squares.
pub use vkao::headless::square;

/// The four depth conventions: (far plane, reversed Z).
pub const CONVENTIONS: [(Option<f64>, bool); 4] = [
    (Some(50.0), false),
    (Some(50.0), true),
    (None, false),
    (None, true),
];

pub fn projection(fov_y_degrees: f64, near: f64, far: Option<f64>, reverse_z: bool) -> Projection {
    Projection {
        fov_y_degrees,
        near,
        far: far.map_or(Far::Infinite, Far::Finite),
        reverse_z,
    }
}

pub fn settings(width: u32, height: u32, camera: Camera, projection: Projection) -> FrameSettings {
    FrameSettings::new(width, height, camera, projection)
}

/// The world-space ray through the centre of pixel (x, y), written from the conventions
/// alone (independent of the library's matrices): row 0 is the top of the view. The
/// direction's component along the view axis is 1, so the ray parameter of a hit is its
/// linear depth.
pub fn pixel_ray(
    camera: &Camera,
    fov_y_degrees: f64,
    width: u32,
    height: u32,
    x: u32,
    y: u32,
) -> DVec3 {
    let forward = (camera.target - camera.eye).normalize();
    let right = forward.cross(camera.up).normalize();
    let up = right.cross(forward);
    let half = (fov_y_degrees.to_radians() * 0.5).tan();
    let aspect = f64::from(width) / f64::from(height);
    let sx = (2.0 * (f64::from(x) + 0.5) / f64::from(width) - 1.0) * half * aspect;
    let sy = (1.0 - 2.0 * (f64::from(y) + 0.5) / f64::from(height)) * half;
    forward + right * sx + up * sy
}

/// The nearest hit parameter of a ray against every triangle (Moeller-Trumbore in f64).
pub fn ray_cast(mesh: &Mesh, origin: DVec3, direction: DVec3) -> Option<f64> {
    let mut best: Option<f64> = None;
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
        let (e1, e2) = (b - a, c - a);
        let p = direction.cross(e2);
        let det = e1.dot(p);
        if det.abs() < 1e-300 {
            continue;
        }
        let inv = 1.0 / det;
        let s = origin - a;
        let u = s.dot(p) * inv;
        let q = s.cross(e1);
        let v = direction.dot(q) * inv;
        if u < 0.0 || v < 0.0 || u + v > 1.0 {
            continue;
        }
        let hit = e2.dot(q) * inv;
        if hit > 0.0 && best.is_none_or(|b| hit < b) {
            best = Some(hit);
        }
    }
    best
}

/// The surface point seen through the centre of pixel `index` (row-major), by ray cast.
pub fn surface_point(
    mesh: &Mesh,
    camera: &Camera,
    fov_y_degrees: f64,
    width: u32,
    height: u32,
    index: usize,
) -> Option<DVec3> {
    let (x, y) = (index as u32 % width, index as u32 / width);
    let dir = pixel_ray(camera, fov_y_degrees, width, height, x, y);
    ray_cast(mesh, camera.eye, dir).map(|t| camera.eye + dir * t)
}

/// 1 minus the cosine-weighted fraction of the hemisphere for which `blocked(theta, phi)`
/// holds (theta from the normal, phi the azimuth, phi in (0, pi) on the side of interest and
/// only that side may block): k_A = 1 - (1/pi) * Integral of cos(theta) sin(theta) over the
/// blocked set, by the midpoint rule on 400 x 400 cells.
pub fn visibility_integral(blocked: impl Fn(f64, f64) -> bool) -> f64 {
    use std::f64::consts::PI;
    let n = 400;
    let (dt, dp) = (PI / 2.0 / f64::from(n), PI / f64::from(n));
    let mut sum = 0.0;
    for i in 0..n {
        let theta = (f64::from(i) + 0.5) * dt;
        for j in 0..n {
            let phi = (f64::from(j) + 0.5) * dp;
            if blocked(theta, phi) {
                sum += theta.cos() * theta.sin() * dt * dp;
            }
        }
    }
    1.0 - sum / PI
}

/// Ground truth k_A of a point at distance `d` from an infinite plane perpendicular to its
/// own surface (the other face of a 90-degree corner), for radius `r`. With the normal as the
/// pole, a direction at polar angle theta and azimuth phi heads towards the other plane with
/// component sin(theta) sin(phi) (phi in (0, pi)) and hits it at distance
/// d / (sin(theta) sin(phi)); it is blocked when that is at most r.
pub fn corner_truth(d: f64, r: f64) -> f64 {
    if d >= r {
        return 1.0;
    }
    visibility_integral(|theta, phi| theta.sin() * phi.sin() >= d / r)
}

/// A quad through four corners.
pub fn quad(corners: [DVec3; 4]) -> Mesh {
    Mesh {
        positions: corners.to_vec(),
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    }
}

/// A step: a floor (y = 0), and a block of height `height` filling z < 0 (its top, and its
/// face towards the floor), 100 units wide; with the camera straight above it of
/// [`step_camera`], the block's top edge is visible to every floor point its wall occludes.
pub fn step_scene(height: f64) -> Mesh {
    let mut mesh = square(DVec3::ZERO, DVec3::X, DVec3::Z, 50.0);
    let corner = DVec3::new;
    mesh.append(&quad([
        corner(-50.0, height, -50.0),
        corner(50.0, height, -50.0),
        corner(50.0, height, 0.0),
        corner(-50.0, height, 0.0),
    ]));
    mesh.append(&quad([
        corner(-50.0, 0.0, 0.0),
        corner(50.0, 0.0, 0.0),
        corner(50.0, height, 0.0),
        corner(-50.0, height, 0.0),
    ]));
    mesh
}

/// Straight down onto the step of [`step_scene`] from 30 units, centred 1 unit in front of
/// the wall.
pub fn step_camera() -> Camera {
    Camera::new(
        DVec3::new(0.0, 30.0, 1.0),
        DVec3::new(0.0, 0.0, 1.0),
        DVec3::NEG_Z,
    )
}

/// Ground truth k_A of a floor point at distance `d` from a wall of height `h` standing on
/// the floor: a direction at polar angle theta from the floor normal and azimuth phi towards
/// the wall (phi in (0, pi)) meets the wall's plane at distance t = d / (sin theta sin phi)
/// at height t cos theta; it is blocked when t <= r and that height is at most h. The
/// cosine-weighted blocked fraction is integrated by the midpoint rule on 400 x 400 cells.
pub fn step_truth(d: f64, h: f64, r: f64) -> f64 {
    visibility_integral(|theta, phi| {
        let t = d / (theta.sin() * phi.sin());
        t <= r && t * theta.cos() <= h
    })
}

/// The exact bent normal (the cosine-weighted mean open direction, a unit vector) of a point
/// on a floor (normal +y) at distance `d` from a wall perpendicular to it on its -z side,
/// for radius `r`: the integral of the open directions weighted by cos(theta), by the
/// midpoint rule on 200 x 800 cells of the hemisphere (theta from +y, phi the azimuth; a
/// direction heads towards the wall with component sin(theta) sin(phi) and is blocked when
/// that is at least d / r).
pub fn corner_bent_truth(d: f64, r: f64) -> DVec3 {
    use std::f64::consts::PI;
    let (n_theta, n_phi) = (200, 800);
    let (dt, dp) = (PI / 2.0 / f64::from(n_theta), 2.0 * PI / f64::from(n_phi));
    let mut sum = DVec3::ZERO;
    for i in 0..n_theta {
        let theta = (f64::from(i) + 0.5) * dt;
        for j in 0..n_phi {
            let phi = (f64::from(j) + 0.5) * dp;
            let towards_wall = theta.sin() * phi.sin();
            if towards_wall >= d / r {
                continue;
            }
            let w = DVec3::new(theta.sin() * phi.cos(), theta.cos(), -towards_wall);
            sum += w * (theta.cos() * theta.sin() * dt * dp);
        }
    }
    sum.normalize()
}

/// The corner scene: floor y = 0 and wall z = -3 (20 units each way), seen from the front
/// and above.
pub fn corner_scene() -> (Mesh, Camera) {
    let mut mesh = square(DVec3::new(0.0, 0.0, 0.0), DVec3::X, DVec3::Z, 20.0);
    mesh.append(&square(
        DVec3::new(0.0, 0.0, -3.0),
        DVec3::X,
        DVec3::Y,
        20.0,
    ));
    let camera = Camera::new(
        DVec3::new(0.0, 2.0, 2.0),
        DVec3::new(0.0, 0.5, -3.0),
        DVec3::Y,
    );
    (mesh, camera)
}
