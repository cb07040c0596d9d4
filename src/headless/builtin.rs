//! Procedural scenes compiled into the program, selected with `--scene builtin:NAME`.

use glam::DVec3;

use super::mesh::Mesh;
use super::scene::SceneView;
use super::shapes::MeshBuilder;
use crate::view::{Camera, Far, Projection};

/// The names `builtin:NAME` accepts, the default first.
pub const BUILTIN_SCENES: &[&str] = &["courtyard", "plane", "corner", "boxes"];

/// The scene used when no `--scene` is given.
pub const DEFAULT_SCENE: &str = "courtyard";

/// The mesh and default view of a built-in scene, or `None` for an unknown name.
pub fn builtin(name: &str) -> Option<(Mesh, SceneView)> {
    let scene = match name {
        "plane" => plane(),
        "corner" => corner(),
        "boxes" => boxes(),
        "courtyard" => courtyard(),
        _ => return None,
    };
    Some(scene)
}

fn view(eye: [f64; 3], target: [f64; 3], far: f64, radius: f64) -> SceneView {
    SceneView {
        camera: Camera::new(DVec3::from(eye), DVec3::from(target), DVec3::Y),
        projection: Projection {
            fov_y_degrees: 60.0,
            near: 0.05,
            far: Far::Finite(far),
            reverse_z: false,
        },
        radius,
    }
}

/// A 20 x 20 ground plane: an open flat surface, fully visible (k_A = 1 everywhere).
fn plane() -> (Mesh, SceneView) {
    let mut b = MeshBuilder::default();
    b.floor(0.0, 10.0);
    (
        b.finish(),
        view([0.0, 2.0, 6.0], [0.0, 0.0, 0.0], 100.0, 0.5),
    )
}

/// A floor meeting a wall: one 90-degree crease.
fn corner() -> (Mesh, SceneView) {
    let mut b = MeshBuilder::default();
    b.floor(0.0, 5.0).quad([
        DVec3::new(-5.0, 0.0, -5.0),
        DVec3::new(5.0, 0.0, -5.0),
        DVec3::new(5.0, 5.0, -5.0),
        DVec3::new(-5.0, 5.0, -5.0),
    ]);
    (
        b.finish(),
        view([0.0, 2.5, 3.0], [0.0, 0.5, -5.0], 100.0, 0.5),
    )
}

/// Unit boxes on a floor: contact shadows and box-floor creases.
fn boxes() -> (Mesh, SceneView) {
    let mut b = MeshBuilder::default();
    b.floor(0.0, 6.0);
    for (x, z, h) in [
        (-2.0, -1.0, 1.0),
        (0.5, -2.0, 2.0),
        (2.0, 0.5, 1.0),
        (-0.5, 1.0, 0.5),
    ] {
        b.cuboid(
            DVec3::new(x - 0.5, 0.0, z - 0.5),
            DVec3::new(x + 0.5, h, z + 0.5),
        );
    }
    (
        b.finish(),
        view([0.5, 2.6, 4.2], [0.0, 0.4, -0.6], 100.0, 1.0),
    )
}

/// The showcase: a courtyard open to the sky with walls, pillars, steps, boxes, spheres and a
/// thin railing, so that creases, contact shadows, thin and thick occluders all appear.
fn courtyard() -> (Mesh, SceneView) {
    let mut b = MeshBuilder::default();
    b.floor(0.0, 8.0);
    // Back and left walls (thick), open towards the camera and the sky.
    b.cuboid(DVec3::new(-8.0, 0.0, -8.0), DVec3::new(8.0, 4.0, -7.5));
    b.cuboid(DVec3::new(-8.0, 0.0, -7.5), DVec3::new(-7.5, 4.0, 8.0));
    // A row of pillars in front of the back wall.
    for i in 0..5 {
        let x = -5.0 + 2.5 * f64::from(i);
        b.cylinder(DVec3::new(x, 0.0, -5.5), 0.35, 3.5, 20);
        b.cuboid(
            DVec3::new(x - 0.5, 3.5, -6.0),
            DVec3::new(x + 0.5, 3.8, -5.0),
        );
    }
    // Steps rising towards the right wall.
    for step in 0..4 {
        let s = f64::from(step);
        b.cuboid(
            DVec3::new(3.0 + 0.8 * s, 0.0, -3.0),
            DVec3::new(7.0, 0.25 * (s + 1.0), 1.0),
        );
    }
    // Boxes: a stack and a lone crate.
    b.cuboid(DVec3::new(-5.5, 0.0, -2.5), DVec3::new(-3.5, 1.5, -0.5));
    b.cuboid(DVec3::new(-5.0, 1.5, -2.0), DVec3::new(-4.0, 2.3, -1.0));
    b.cuboid(DVec3::new(-1.2, 0.0, 1.5), DVec3::new(-0.2, 1.0, 2.5));
    // Spheres resting on the floor and on the steps.
    b.sphere(DVec3::new(1.2, 0.7, -0.5), 0.7, 32);
    b.sphere(DVec3::new(-2.5, 0.4, 2.8), 0.4, 24);
    b.sphere(DVec3::new(5.5, 1.5, -1.0), 0.5, 24);
    // A thin railing: posts and a rail 3 cm thick, on the floor in front of the pillars.
    let (rail_z, thin) = (-3.5, 0.03);
    for i in 0..9 {
        let x = -6.0 + 0.75 * f64::from(i);
        b.cuboid(
            DVec3::new(x - thin, 0.0, rail_z - thin),
            DVec3::new(x + thin, 1.0, rail_z + thin),
        );
    }
    b.cuboid(
        DVec3::new(-6.0 - thin, 1.0, rail_z - thin),
        DVec3::new(0.0 + thin, 1.06, rail_z + thin),
    );
    (
        b.finish(),
        view([1.5, 5.0, 9.5], [-0.5, 0.8, -2.5], 200.0, 1.0),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_scene_is_valid_with_a_valid_view() {
        for name in BUILTIN_SCENES {
            let (mesh, view) = builtin(name).unwrap();
            mesh.validate(name).unwrap();
            view.camera.validate().unwrap();
            view.projection.validate().unwrap();
            assert!(view.radius > 0.0);
        }
        assert!(builtin("nope").is_none());
    }
}
