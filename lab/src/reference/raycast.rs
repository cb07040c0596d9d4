//! Ray casting against the scene's triangles with Embree 3 (through the `embree` crate).
//!
//! Geometry goes to Embree relative to an origin (the eye), subtracted in f64 and then
//! rounded to f32, so that precision follows the distance from the camera, as on the GPU.

use cgmath::{Vector3, Vector4};
use embree::{Device, Geometry, IntersectContext, Ray, RayHit, Scene, TriangleMesh};
use glam::DVec3;

use vkao::headless::Mesh;

/// The nearest hit of a ray: its distance and the geometric normal there (not normalised).
#[derive(Debug, Clone, Copy)]
pub struct Hit {
    pub t: f64,
    pub normal: DVec3,
}

/// Builds an Embree scene of `mesh` relative to `origin` and hands a caster to `work`.
/// (Embree's scene borrows its device, so both live only inside this call.)
pub fn with_caster<R>(mesh: &Mesh, origin: DVec3, work: impl FnOnce(&Caster) -> R) -> R {
    let device = Device::new();
    let positions = mesh.positions_relative_to(origin);
    let mut triangles = TriangleMesh::unanimated(&device, mesh.triangles.len(), positions.len());
    {
        let mut vertices = triangles.vertex_buffer.map();
        for (i, p) in positions.iter().enumerate() {
            vertices[i] = Vector4::new(p[0], p[1], p[2], 0.0);
        }
        let mut indices = triangles.index_buffer.map();
        for (i, t) in mesh.triangles.iter().enumerate() {
            indices[i] = Vector3::new(t[0], t[1], t[2]);
        }
    }
    let mut geometry = Geometry::Triangle(triangles);
    geometry.commit();
    let mut scene = Scene::new(&device);
    scene.attach_geometry(geometry);
    let committed = scene.commit();
    work(&Caster { scene: &committed })
}

/// Ray queries on a committed scene; shareable between threads.
pub struct Caster<'a> {
    scene: &'a embree::CommittedScene<'a>,
}

fn vector(v: DVec3) -> Vector3<f32> {
    let v = v.as_vec3();
    Vector3::new(v.x, v.y, v.z)
}

impl Caster<'_> {
    /// The nearest hit along `origin + t * direction`, t > 0 (origin relative to the scene's).
    pub fn first_hit(&self, origin: DVec3, direction: DVec3) -> Option<Hit> {
        let mut ctx = IntersectContext::coherent();
        let mut ray = RayHit::new(Ray::new(vector(origin), vector(direction)));
        self.scene.intersect(&mut ctx, &mut ray);
        if !ray.hit.hit() {
            return None;
        }
        let normal = DVec3::new(
            ray.hit.Ng_x.into(),
            ray.hit.Ng_y.into(),
            ray.hit.Ng_z.into(),
        );
        Some(Hit {
            t: ray.ray.tfar.into(),
            normal,
        })
    }

    /// Whether anything lies along `origin + t * direction` for 0 < t <= `length`
    /// (`direction` of unit length).
    pub fn occluded(
        &self,
        ctx: &mut IntersectContext,
        origin: DVec3,
        direction: DVec3,
        length: f64,
    ) -> bool {
        let mut ray = Ray::segment(vector(origin), vector(direction), 0.0, length as f32);
        self.scene.occluded(ctx, &mut ray);
        // Embree marks an occluded ray by setting tfar to -inf.
        ray.tfar < 0.0
    }
}
