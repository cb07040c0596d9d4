//! Procedural scenes compiled into the program, selected with `--scene builtin:NAME`.

use glam::DVec3;

use super::mesh::Mesh;
use super::scene::SceneView;
use super::shapes::MeshBuilder;
use crate::view::{Camera, Far, Projection};

/// The names `builtin:NAME` accepts, the default first.
pub const BUILTIN_SCENES: &[&str] = &["courtyard", "plane", "corner", "boxes", "house", "arcade"];

/// The scene used when no `--scene` is given.
pub const DEFAULT_SCENE: &str = "courtyard";

/// The mesh and default view of a built-in scene, or `None` for an unknown name.
pub fn builtin(name: &str) -> Option<(Mesh, SceneView)> {
    let scene = match name {
        "plane" => plane(),
        "corner" => corner(),
        "boxes" => boxes(),
        "courtyard" => courtyard(),
        "house" => house(),
        "arcade" => arcade(),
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

/// Thin posts `thin` wide and `height` high every `spacing` from `from` to `to` (on the
/// floor, in a straight line), with a rail along their tops: a railing.
fn railing(b: &mut MeshBuilder, from: DVec3, to: DVec3, height: f64, spacing: f64, thin: f64) {
    let posts = ((to - from).length() / spacing).round().max(1.0) as u32;
    let half = DVec3::new(thin, 0.0, thin) * 0.5;
    for i in 0..=posts {
        let p = from.lerp(to, f64::from(i) / f64::from(posts));
        b.cuboid(p - half, p + half + DVec3::Y * height);
    }
    let rail = DVec3::new(thin, thin * 1.5, thin);
    let top = DVec3::Y * height;
    b.cuboid(from.min(to) - rail + top, from.max(to) + rail + top);
}

/// A house: walls under a gable roof whose eaves overhang them by 0.6 on every side, a
/// recessed door and windows, and a stair up to a porch with thin railings. Real
/// architecture's overhangs (the eaves over the walls, the porch over the steps) and thin
/// parts (balusters) in one view.
fn house() -> (Mesh, SceneView) {
    let mut b = MeshBuilder::default();
    b.floor(0.0, 20.0);
    // A raised ground floor: the body of the house stands on a plinth 0.9 high.
    let (x0, x1, z0, z1, base, eaves) = (-3.0, 3.0, -6.0, -2.0, 0.9, 3.9);
    b.cuboid(DVec3::new(x0, 0.0, z0), DVec3::new(x1, base, z1));
    // Walls 0.25 thick, with a door and two windows cut into the front wall.
    let t = 0.25;
    b.cuboid(DVec3::new(x0, base, z0), DVec3::new(x1, eaves, z0 + t));
    b.cuboid(DVec3::new(x0, base, z0), DVec3::new(x0 + t, eaves, z1));
    b.cuboid(DVec3::new(x1 - t, base, z0), DVec3::new(x1, eaves, z1));
    let front = |b: &mut MeshBuilder, xa: f64, xb: f64, ya: f64, yb: f64| {
        b.cuboid(DVec3::new(xa, ya, z1 - t), DVec3::new(xb, yb, z1));
    };
    // Piers between the openings, sill and lintel bands.
    for (xa, xb) in [(x0, -2.2), (-1.0, -0.5), (0.5, 1.0), (2.2, x1)] {
        front(&mut b, xa, xb, base, eaves);
    }
    front(&mut b, -2.2, -1.0, base, base + 1.0);
    front(&mut b, 1.0, 2.2, base, base + 1.0);
    for (xa, xb) in [(-2.2, -1.0), (-0.5, 0.5), (1.0, 2.2)] {
        front(&mut b, xa, xb, base + 2.2, eaves);
    }
    // The back of the recesses: a glass plane 0.15 inside each opening.
    for (xa, xb, ya) in [
        (-2.2, -1.0, base + 1.0),
        (-0.5, 0.5, base),
        (1.0, 2.2, base + 1.0),
    ] {
        b.cuboid(
            DVec3::new(xa, ya, z1 - t - 0.02),
            DVec3::new(xb, base + 2.2, z1 - t + 0.02),
        );
    }
    // The gable roof: two slabs 0.15 thick sloping up to a ridge, overhanging by 0.6.
    let (over, ridge, slab) = (0.6, eaves + 1.8, 0.15);
    let (rz0, rz1, mid) = (z0 - over, z1 + over, 0.5 * (z0 + z1));
    let drop = (ridge - eaves) / (mid - z0) * over;
    for edge in [rz1, rz0] {
        let low = eaves - drop;
        let corner = |i: usize| {
            let x = if i & 1 != 0 { x1 + over } else { x0 - over };
            let thick = if i & 2 != 0 { slab } else { 0.0 };
            let (z, y) = if i & 4 != 0 {
                (edge, low)
            } else {
                (mid, ridge)
            };
            DVec3::new(x, y + thick, z)
        };
        b.hexahedron(std::array::from_fn(corner));
    }
    // Gable ends: the triangle under each end of the roof, as a stack of thin courses.
    let courses = 12;
    for i in 0..courses {
        let f = f64::from(i) / f64::from(courses);
        let half = (mid - z0) * (1.0 - f);
        let (ya, yb) = (
            eaves + (ridge - eaves) * f,
            eaves + (ridge - eaves) * (f + 1.0 / f64::from(courses)),
        );
        for (xa, xb) in [(x0, x0 + t), (x1 - t, x1)] {
            b.cuboid(
                DVec3::new(xa, ya, mid - half),
                DVec3::new(xb, yb, mid + half),
            );
        }
    }
    // A porch roof over the door on two thin posts, and a stair up to it with railings.
    b.cuboid(
        DVec3::new(-1.2, base + 2.5, z1),
        DVec3::new(1.2, base + 2.62, z1 + 1.4),
    );
    for x in [-1.1, 1.1] {
        b.cuboid(
            DVec3::new(x - 0.05, base, z1 + 1.25),
            DVec3::new(x + 0.05, base + 2.5, z1 + 1.35),
        );
    }
    b.cuboid(DVec3::new(-1.2, 0.0, z1), DVec3::new(1.2, base, z1 + 1.4));
    let steps = 5;
    for i in 0..steps {
        let s = f64::from(i);
        let rise = base / f64::from(steps);
        b.cuboid(
            DVec3::new(-0.9, 0.0, z1 + 1.4 + 0.3 * (f64::from(steps) - 1.0 - s)),
            DVec3::new(
                0.9,
                rise * (s + 1.0),
                z1 + 1.4 + 0.3 * (f64::from(steps) - s),
            ),
        );
    }
    for x in [-1.15, 1.15] {
        railing(
            &mut b,
            DVec3::new(x, base, z1 + 0.1),
            DVec3::new(x, base, z1 + 1.35),
            0.9,
            0.15,
            0.03,
        );
    }
    (
        b.finish(),
        view([4.5, 1.8, 2.5], [-0.5, 2.6, -4.0], 200.0, 0.5),
    )
}

/// An arcade: a covered walkway between a back wall and a row of arches, a flat roof slab
/// over it, a terrace railing on the roof and broad steps in front: overhangs (the walkway's
/// ceiling over its floor, the arches' soffits) and thin parts (the railing).
fn arcade() -> (Mesh, SceneView) {
    let mut b = MeshBuilder::default();
    b.floor(0.0, 20.0);
    let (back, front, height, span, pillars) = (-6.0, -3.0, 3.2, 2.4, 6);
    let x_start = -0.5 * span * f64::from(pillars - 1);
    // The back wall, with a deep door in every second bay.
    b.cuboid(
        DVec3::new(x_start - 1.5, 0.0, back - 0.4),
        DVec3::new(-x_start + 1.5, height + 0.4, back),
    );
    // The walkway floor, raised 0.45 on a plinth, and the roof slab over it.
    b.cuboid(
        DVec3::new(x_start - 1.5, 0.0, back),
        DVec3::new(-x_start + 1.5, 0.45, front + 0.5),
    );
    b.cuboid(
        DVec3::new(x_start - 1.5, height, back),
        DVec3::new(-x_start + 1.5, height + 0.4, front + 0.4),
    );
    // Square pillars with arches between them: each arch a ring of 9 voussoirs.
    let (pillar, spring) = (0.45, height - 0.5 * (span - 0.45) - 0.1);
    for i in 0..pillars {
        let x = x_start + span * f64::from(i);
        b.cuboid(
            DVec3::new(x - 0.5 * pillar, 0.45, front - 0.5 * pillar),
            DVec3::new(x + 0.5 * pillar, height, front + 0.5 * pillar),
        );
        if i + 1 < pillars {
            let (centre, r) = (x + 0.5 * span, 0.5 * (span - pillar));
            let stones = 9;
            for s in 0..stones {
                let a0 = std::f64::consts::PI * f64::from(s) / f64::from(stones);
                let a1 = std::f64::consts::PI * f64::from(s + 1) / f64::from(stones);
                let at = |a: f64, radius: f64| {
                    DVec3::new(centre - radius * a.cos(), spring + radius * a.sin(), 0.0)
                };
                let corner = |i: usize| {
                    let a = if i & 1 != 0 { a1 } else { a0 };
                    let radius = if i & 2 != 0 { r + 0.3 } else { r };
                    let z = if i & 4 != 0 {
                        front + 0.5 * pillar
                    } else {
                        front - 0.5 * pillar
                    };
                    at(a, radius) + DVec3::Z * z
                };
                b.hexahedron(std::array::from_fn(corner));
            }
            // The spandrel above the arch, up to the roof slab.
            b.cuboid(
                DVec3::new(centre - r - 0.3, spring + r + 0.3, front - 0.5 * pillar),
                DVec3::new(centre + r + 0.3, height, front + 0.5 * pillar),
            );
        }
    }
    // Broad steps up to the walkway and a railing along the roof's front edge.
    for s in 0..2 {
        let s = f64::from(s);
        b.cuboid(
            DVec3::new(x_start - 1.5, 0.0, front + 0.5 + 0.35 * s),
            DVec3::new(
                -x_start + 1.5,
                0.45 - 0.15 * (s + 1.0),
                front + 0.5 + 0.35 * (s + 1.0),
            ),
        );
    }
    railing(
        &mut b,
        DVec3::new(x_start - 1.4, height + 0.4, front + 0.3),
        DVec3::new(-x_start + 1.4, height + 0.4, front + 0.3),
        1.0,
        0.2,
        0.04,
    );
    (
        b.finish(),
        view([2.6, 1.5, 0.6], [-2.0, 1.9, -5.0], 200.0, 0.6),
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
