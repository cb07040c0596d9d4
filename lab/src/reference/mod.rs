//! The ray-traced ground truth (method `reference`): k_A exactly as the conventions define
//! it, by ray casting the scene geometry on the CPU with Embree.
//!
//! Per pixel: the surface point and geometric normal (turned towards the camera) seen
//! through the pixel centre, found by casting the camera's ray (not read from the depth
//! buffer); then `spp` cosine-weighted rays limited to R from a point offset along the
//! normal by 1e-5 of the point's distance from the eye (coordinates are eye-relative, so the
//! offset scales with the magnitudes that set f32's precision, at any scene scale); k_A is
//! the fraction that escape, and the bent normal the mean of their directions (the rays are
//! cosine-distributed, so this is the cosine-weighted mean open direction), in view space.
//! Rows run in parallel on every core; results are cached on disk.

mod raycast;
pub(crate) mod sampling;

use crate::image_cache::{self as cache, CacheKind};
use crate::progress::Progress;
use std::path::PathBuf;
use std::time::Instant;
use vkao::vk::checksum::Fnv;

use embree::IntersectContext;
use glam::{DMat4, DVec3};
use rayon::prelude::*;

use vkao::error::{Error, Result};
use vkao::headless::Mesh;
use vkao::settings::FrameSettings;

/// How to compute the reference.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceSettings {
    /// Rays per pixel.
    pub spp: u32,
    /// Seed of the per-pixel sample shifts: the same seed gives the same image.
    pub seed: u64,
    /// Where results are cached; `None` computes every time.
    pub cache_dir: Option<PathBuf>,
    /// Show a progress bar on stderr (only drawn on a terminal).
    pub progress: bool,
}

impl Default for ReferenceSettings {
    fn default() -> Self {
        ReferenceSettings {
            spp: 256,
            seed: 1,
            cache_dir: cache::default_dir(),
            progress: true,
        }
    }
}

impl ReferenceSettings {
    /// `spp` rays a pixel from `seed`, computed every time (no cache) without a progress
    /// bar: what tests and benches that compare references take.
    pub fn uncached(spp: u32, seed: u64) -> Self {
        ReferenceSettings {
            spp,
            seed,
            cache_dir: None,
            progress: false,
        }
    }
}

/// The most rays per pixel.
pub const MAX_SPP: u32 = 1 << 20;

/// A computed (or cached) reference image.
#[derive(Debug, Clone)]
pub struct ReferenceImage {
    /// k_A per pixel, row 0 at the top; 1 where no geometry is seen.
    pub k: Vec<f32>,
    /// The bent normal per pixel, a unit vector in view space (x right, y up, z towards the
    /// viewer); the surface normal where no ray escaped, zero where no geometry is seen.
    pub bent: Vec<[f32; 3]>,
    /// The surface's geometric normal per pixel (turned towards the camera), in view space;
    /// zero where no geometry is seen: the bent normal's starting point.
    pub normal: Vec<[f32; 3]>,
    /// Rays cast (primary and occlusion rays); 0 when read from the cache.
    pub rays: u64,
    /// Wall-clock time of the computation in seconds; 0 when read from the cache.
    pub seconds: f64,
    /// Whether the image was read from the cache.
    pub from_cache: bool,
}

impl ReferenceImage {
    /// Rays per second of the computation (0 when cached).
    pub fn rays_per_second(&self) -> f64 {
        if self.seconds > 0.0 {
            self.rays as f64 / self.seconds
        } else {
            0.0
        }
    }
}

/// The unit world-space directions through every pixel centre, for the view of `frame`
/// (without its guard band), row by row.
fn pixel_directions(frame: &FrameSettings) -> Vec<DVec3> {
    let m = frame.view_matrix();
    let (sx, sy) = (m.x_axis.x, -m.y_axis.y);
    let [ox, oy] = frame.off_centre;
    let to_world: DMat4 = frame.camera.view_rotation().inverse();
    let (w, h) = (frame.width, frame.height);
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let ndc_x = 2.0 * (f64::from(x) + 0.5) / f64::from(w) - 1.0;
            let ndc_y = 2.0 * (f64::from(y) + 0.5) / f64::from(h) - 1.0;
            let view = DVec3::new((ndc_x - ox) / sx, -(ndc_y - oy) / sy, -1.0);
            to_world.transform_vector3(view).normalize()
        })
        .collect()
}

/// Computes (or reads from the cache) the reference of one view.
pub fn render_reference(
    mesh: &Mesh,
    frame: &FrameSettings,
    radius: f64,
    settings: &ReferenceSettings,
) -> Result<ReferenceImage> {
    if settings.spp == 0 || settings.spp > MAX_SPP {
        return Err(Error::invalid(
            "spp",
            format!(
                "--spp must be between 1 and {MAX_SPP}, got {}",
                settings.spp
            ),
        ));
    }
    if !(radius.is_finite() && radius > 0.0) {
        return Err(Error::invalid(
            "radius",
            format!("--radius must be positive and finite, got {radius}"),
        ));
    }
    for (name, value) in [("width", frame.width), ("height", frame.height)] {
        if value == 0 {
            return Err(Error::setting(name, "at least 1", value));
        }
    }
    let key = cache_key(mesh, frame, radius, settings);
    let pixels = frame.width as usize * frame.height as usize;
    if let Some(cache::Entry { k, bent, normal }) = settings
        .cache_dir
        .as_deref()
        .and_then(|dir| cache::load(dir, CACHE, key, pixels))
    {
        return Ok(ReferenceImage {
            k,
            bent,
            normal,
            rays: 0,
            seconds: 0.0,
            from_cache: true,
        });
    }
    let started = Instant::now();
    let (cache::Entry { k, bent, normal }, rays) = trace(mesh, frame, radius, settings);
    let image = ReferenceImage {
        k,
        bent,
        normal,
        rays,
        seconds: started.elapsed().as_secs_f64(),
        from_cache: false,
    };
    if let Some(dir) = settings.cache_dir.as_deref() {
        // A cache that cannot be written only costs time on the next run.
        let entry = cache::EntryRef {
            k: &image.k,
            bent: &image.bent,
            normal: &image.normal,
        };
        let _ = cache::store(dir, CACHE, key, entry);
    }
    Ok(image)
}

/// The reference's cache files.
const CACHE: CacheKind = CacheKind {
    prefix: "ref",
    magic: b"vkaoref4",
};

/// The reference's cache key: the scene's content, the camera and projection, the size, R,
/// spp and seed.
fn cache_key(mesh: &Mesh, frame: &FrameSettings, radius: f64, settings: &ReferenceSettings) -> u64 {
    let mut h = Fnv::default();
    h.bytes(CACHE.magic);
    for p in &mesh.positions {
        p.to_array().iter().for_each(|&c| h.f64(c));
    }
    for t in &mesh.triangles {
        t.iter().for_each(|i| h.bytes(&i.to_le_bytes()));
    }
    let camera = frame.camera;
    for v in [camera.eye, camera.target, camera.up] {
        v.to_array().iter().for_each(|&c| h.f64(c));
    }
    h.f64(frame.projection.fov_y_degrees);
    // Only an off-centre view hashes its offset: a centred one keeps the key it had before
    // views could be off-centre.
    if frame.off_centre != [0.0; 2] {
        frame.off_centre.iter().for_each(|&o| h.f64(o));
    }
    h.bytes(&frame.width.to_le_bytes());
    h.bytes(&frame.height.to_le_bytes());
    h.f64(radius);
    h.bytes(&settings.spp.to_le_bytes());
    h.bytes(&settings.seed.to_le_bytes());
    h.0
}

/// k_A, the bent normal and the normal of every pixel, and the rays cast.
fn trace(
    mesh: &Mesh,
    frame: &FrameSettings,
    radius: f64,
    settings: &ReferenceSettings,
) -> (cache::Entry, u64) {
    let to_view = frame.camera.view_rotation();
    let directions = pixel_directions(frame);
    let width = frame.width as usize;
    let bar = if settings.progress {
        Progress::new("reference", u64::from(frame.height), "rows")
    } else {
        Progress::hidden()
    };
    let spp = settings.spp;
    type Row = (Vec<(f32, [f32; 3], [f32; 3])>, u64);
    let rows: Vec<Row> = raycast::with_caster(mesh, frame.camera.eye, |caster| {
        directions
            .par_chunks(width)
            .enumerate()
            .map(|(y, row)| {
                let mut ctx = IntersectContext::incoherent();
                let mut rays = 0u64;
                let values = row
                    .iter()
                    .enumerate()
                    .map(|(x, &dir)| {
                        rays += 1;
                        let Some(hit) = caster.first_hit(DVec3::ZERO, dir) else {
                            return (1.0, [0.0; 3], [0.0; 3]);
                        };
                        let p = dir * hit.t;
                        let mut n = hit.normal.normalize_or_zero();
                        if n == DVec3::ZERO {
                            return (1.0, [0.0; 3], [0.0; 3]);
                        }
                        if n.dot(dir) > 0.0 {
                            n = -n;
                        }
                        let offset = 1e-5 * p.abs().max_element();
                        let origin = p + n * offset;
                        let shift = sampling::pixel_shift(settings.seed, (y * width + x) as u64);
                        let (mut open, mut sum) = (0u32, DVec3::ZERO);
                        for i in 0..spp {
                            let w =
                                sampling::cosine_direction(n, sampling::hammersley(i, spp, shift));
                            if !caster.occluded(&mut ctx, origin, w, radius) {
                                open += 1;
                                sum += w;
                            }
                        }
                        rays += u64::from(spp);
                        let in_view = |v: DVec3| to_view.transform_vector3(v).as_vec3().to_array();
                        // No open ray: the normal itself, as the kernels give.
                        let bent = in_view(sum.try_normalize().unwrap_or(n));
                        ((f64::from(open) / f64::from(spp)) as f32, bent, in_view(n))
                    })
                    .collect();
                bar.inc();
                (values, rays)
            })
            .collect()
    });
    bar.finish();
    let rays = rows.iter().map(|r| r.1).sum();
    let mut entry = cache::Entry::default();
    for (k, bent, normal) in rows.into_iter().flat_map(|r| r.0) {
        entry.k.push(k);
        entry.bent.push(bent);
        entry.normal.push(normal);
    }
    (entry, rays)
}
