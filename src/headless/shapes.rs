//! Procedural shapes for the built-in scenes: quads, boxes, spheres and cylinders.

use std::f64::consts::TAU;

use glam::DVec3;

use super::mesh::Mesh;

/// Appends shapes to a mesh. Winding is not significant: the prepass does not cull.
#[derive(Default)]
pub struct MeshBuilder {
    mesh: Mesh,
}

impl MeshBuilder {
    pub fn finish(self) -> Mesh {
        self.mesh
    }

    fn vertex(&mut self, p: DVec3) -> u32 {
        self.mesh.positions.push(p);
        (self.mesh.positions.len() - 1) as u32
    }

    /// A planar quad through four corners in order around its edge.
    pub fn quad(&mut self, corners: [DVec3; 4]) -> &mut Self {
        let [a, b, c, d] = corners.map(|p| self.vertex(p));
        self.mesh.triangles.push([a, b, c]);
        self.mesh.triangles.push([a, c, d]);
        self
    }

    /// A horizontal square at height `y` spanning `-half..half` in x and z.
    pub fn floor(&mut self, y: f64, half: f64) -> &mut Self {
        self.quad([
            DVec3::new(-half, y, -half),
            DVec3::new(half, y, -half),
            DVec3::new(half, y, half),
            DVec3::new(-half, y, half),
        ])
    }

    /// An axis-aligned box with all six faces.
    pub fn cuboid(&mut self, min: DVec3, max: DVec3) -> &mut Self {
        self.hexahedron(std::array::from_fn(|i| {
            DVec3::new(
                if i & 1 != 0 { max.x } else { min.x },
                if i & 2 != 0 { max.y } else { min.y },
                if i & 4 != 0 { max.z } else { min.z },
            )
        }))
    }

    /// A six-faced solid whose corner `i` takes the box's "max" side in x, y and z where
    /// bits 0, 1 and 2 of `i` are set (a box, or one sheared or tilted: a sloping roof slab).
    pub fn hexahedron(&mut self, corners: [DVec3; 8]) -> &mut Self {
        let c = |x: usize, y: usize, z: usize| corners[x | y << 1 | z << 2];
        self.quad([c(0, 0, 0), c(1, 0, 0), c(1, 1, 0), c(0, 1, 0)])
            .quad([c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1)])
            .quad([c(0, 0, 0), c(0, 1, 0), c(0, 1, 1), c(0, 0, 1)])
            .quad([c(1, 0, 0), c(1, 1, 0), c(1, 1, 1), c(1, 0, 1)])
            .quad([c(0, 0, 0), c(1, 0, 0), c(1, 0, 1), c(0, 0, 1)])
            .quad([c(0, 1, 0), c(1, 1, 0), c(1, 1, 1), c(0, 1, 1)])
    }

    /// A UV sphere with `segments` around and `segments / 2` rings.
    pub fn sphere(&mut self, center: DVec3, radius: f64, segments: u32) -> &mut Self {
        let rings = (segments / 2).max(2);
        let point = |ring: u32, seg: u32| {
            let theta = std::f64::consts::PI * f64::from(ring) / f64::from(rings);
            let phi = TAU * f64::from(seg) / f64::from(segments);
            center
                + radius
                    * DVec3::new(
                        theta.sin() * phi.cos(),
                        theta.cos(),
                        theta.sin() * phi.sin(),
                    )
        };
        for ring in 0..rings {
            for seg in 0..segments {
                self.quad([
                    point(ring, seg),
                    point(ring + 1, seg),
                    point(ring + 1, seg + 1),
                    point(ring, seg + 1),
                ]);
            }
        }
        self
    }

    /// A vertical cylinder standing on `base`, with a top cap.
    pub fn cylinder(&mut self, base: DVec3, radius: f64, height: f64, segments: u32) -> &mut Self {
        let rim = |seg: u32, y: f64| {
            let phi = TAU * f64::from(seg) / f64::from(segments);
            base + DVec3::new(radius * phi.cos(), y, radius * phi.sin())
        };
        let top = self.vertex(base + DVec3::new(0.0, height, 0.0));
        for seg in 0..segments {
            self.quad([
                rim(seg, 0.0),
                rim(seg + 1, 0.0),
                rim(seg + 1, height),
                rim(seg, height),
            ]);
            let a = self.vertex(rim(seg, height));
            let b = self.vertex(rim(seg + 1, height));
            self.mesh.triangles.push([top, a, b]);
        }
        self
    }
}

/// A square of half-size `half` centred at `center`, spanned by the unit vectors `u`
/// and `v`: two triangles.
pub fn square(center: DVec3, u: DVec3, v: DVec3, half: f64) -> Mesh {
    let mut b = MeshBuilder::default();
    b.quad([
        center - u * half - v * half,
        center + u * half - v * half,
        center + u * half + v * half,
        center - u * half + v * half,
    ]);
    b.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_are_valid_and_closed_where_they_should_be() {
        let mut b = MeshBuilder::default();
        b.cuboid(DVec3::ZERO, DVec3::ONE);
        b.sphere(DVec3::splat(3.0), 1.0, 16);
        b.cylinder(DVec3::new(-3.0, 0.0, 0.0), 0.5, 2.0, 12);
        let mesh = b.finish();
        assert!(mesh.validate("shapes").is_ok());
        assert_eq!(mesh.triangles.len(), 12 + 16 * 8 * 2 + 12 * 3);
        let bounds = mesh.bounds().unwrap();
        assert!((bounds.min - DVec3::new(-3.5, 0.0, -0.5)).length() < 1e-9);
        assert!((bounds.max - DVec3::splat(4.0)).length() < 1e-9);
    }
}
