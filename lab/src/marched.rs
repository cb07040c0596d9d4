//! The march (method `marched`): a second estimator of k_A from the same input the
//! screen-space kernels get, the frame's depth buffer, computed on the CPU.
//!
//! Per pixel: the point reconstructed from its linear depth, the prepass's geometric normal
//! there, and the reference's rays (the same shifted Hammersley set, seed and spp, built
//! around the normal in world space as [`crate::reference`] builds them). Each ray is marched
//! in view space in [`MARCH_STEPS`] equal steps over R, each step at the middle of its
//! interval. A step is occluded where it lies behind the depth buffer, along its view ray, by
//! less than the slab (`thickness x R`, gtao's slab; any distance behind for an infinite
//! one); a step that leaves the
//! rendered image (guard band included), falls on background or in front of the camera is
//! open. k_A is the fraction of rays with no occluded step, the bent normal the mean of their
//! directions.
//!
//! Where the depth buffer shows every occluder, this converges on the reference; where it does
//! not (a hidden back, a thin part one pixel wide), what it gets is what any estimator could
//! get from that input with one constant thickness: the yardstick the screen-space kernels
//! are held to.
//!
//! Which depth a step is compared with: the nearest pixel's, and the screen-space bilinear
//! blend of the four around it in `1 / L` (exact on any plane, since `1 / L` is affine in
//! screen space there). A step is behind only if it is behind both: the blend keeps a ray
//! that skims its own surface between pixel centres open, the nearest pixel keeps edges
//! sharp (a blend across a silhouette is no surface).

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use glam::{DMat4, DVec3};
use rayon::prelude::*;

use crate::image_cache::{self as cache, CacheKind, EntryRef};
use crate::progress::Progress;
use crate::reference::{sampling, ReferenceSettings};
use vkao::error::{Error, Result};
use vkao::headless::{Frame, Mesh};
use vkao::settings::normals::NormalSource;
use vkao::settings::{AoSettings, FrameSettings};
use vkao::vk::checksum::Fnv;
use vkao::vk::Context;

/// Steps along each ray.
pub const MARCH_STEPS: u32 = 32;

/// A relative margin for "behind": f32 linear depth and the prepass's D32 values round at
/// about 1e-6 of the depth; a step must be behind by more to count.
const BEHIND_MARGIN: f64 = 1e-5;

/// The march's cache files.
const CACHE: CacheKind = CacheKind {
    prefix: "marched",
    magic: b"vkaomch2",
};

/// How to march.
#[derive(Debug, Clone, PartialEq)]
pub struct MarchSettings {
    /// Rays per pixel (the reference's spp, for the same rays).
    pub spp: u32,
    /// Seed of the per-pixel sample shifts (the reference's).
    pub seed: u64,
    /// Where results are cached; `None` computes every time.
    pub cache_dir: Option<PathBuf>,
    /// Show a progress bar on stderr (only drawn on a terminal).
    pub progress: bool,
}

/// What the march reads: one frame's depth buffer and normals.
#[derive(Debug, Clone, Copy)]
pub struct MarchInput<'a> {
    /// The frame's size, guard band, camera and projection.
    pub frame: &'a FrameSettings,
    /// Linear depth of the whole rendered image, guard band included, row 0 at the top;
    /// 0 (or anything not positive and finite) where no geometry is seen.
    pub rendered_depth: &'a [f32],
    /// The prepass's geometric normal per view pixel, in view space (zero for background).
    pub normals: &'a [[f32; 3]],
}

impl MarchSettings {
    /// The march of the reference's rays (its spp, seed and cache).
    pub fn of_reference(reference: &ReferenceSettings) -> MarchSettings {
        MarchSettings {
            spp: reference.spp,
            seed: reference.seed,
            cache_dir: reference.cache_dir.clone(),
            progress: reference.progress,
        }
    }
}

/// The depth buffer and normals of one view, as the prepass renders them: what
/// [`MarchInput`] borrows.
#[derive(Debug, Clone)]
pub struct MarchFrame {
    /// The frame's size, guard band, camera and projection.
    pub frame: FrameSettings,
    /// Linear depth, guard band included.
    pub rendered_depth: Vec<f32>,
    /// The prepass's geometric normals, view pixels.
    pub normals: Vec<[f32; 3]>,
}

impl MarchFrame {
    /// Renders `mesh` as `frame` says, with the prepass's geometric normals and no AO
    /// method: the same depth buffer every kernel of that view reads.
    pub fn render(ctx: &Arc<Context>, mesh: &Mesh, frame: FrameSettings) -> Result<MarchFrame> {
        let depth_only = AoSettings {
            methods: Vec::new(),
            normals: NormalSource::Given,
            ..AoSettings::default()
        };
        let result = Frame::new(ctx, mesh, frame, depth_only)?.render()?;
        let normals = result
            .normals
            .ok_or_else(|| Error::Invariant("a frame with given normals gave none back".into()))?;
        // Read back as f16: made unit again in f32 (what the cache checks).
        let normals = normals
            .into_iter()
            .map(|n| glam::Vec3::from(n).normalize_or_zero().to_array())
            .collect();
        Ok(MarchFrame {
            frame,
            rendered_depth: result.rendered_depth,
            normals,
        })
    }

    /// The linear depth of the view, without the guard band.
    pub fn view_depth(&self) -> Vec<f32> {
        self.frame.crop_to_view(&self.rendered_depth)
    }

    /// What the march reads of it.
    pub fn input(&self) -> MarchInput<'_> {
        MarchInput {
            frame: &self.frame,
            rendered_depth: &self.rendered_depth,
            normals: &self.normals,
        }
    }
}

/// A computed (or cached) march.
#[derive(Debug, Clone)]
pub struct MarchedImage {
    /// k_A per view pixel; 1 where no geometry is seen.
    pub k: Vec<f32>,
    /// The bent normal per view pixel, unit, in view space; the normal where no ray is
    /// open, zero where no geometry is seen.
    pub bent: Vec<[f32; 3]>,
    /// Wall-clock seconds of the computation; 0 when read from the cache.
    pub seconds: f64,
    /// Whether the image was read from the cache.
    pub from_cache: bool,
}

/// Marches every view pixel of `input` with radius `radius`, once for each slab of
/// `thicknesses` (fractions of R; `None` infinite), in one pass: a ray is blocked under a
/// slab wherever the least depth any of its steps lies behind the buffer is under it. Each
/// image is read from the cache when it is there (all of them, or all are computed).
pub fn march(
    input: &MarchInput,
    radius: f64,
    thicknesses: &[Option<f64>],
    settings: &MarchSettings,
) -> Result<Vec<MarchedImage>> {
    let frame = input.frame;
    let rendered = frame.render_extent();
    let pixels = frame.width as usize * frame.height as usize;
    let rendered_pixels = rendered.width as usize * rendered.height as usize;
    if input.rendered_depth.len() != rendered_pixels || input.normals.len() != pixels {
        return Err(Error::Invariant(format!(
            "the march got {} depths and {} normals for a {}x{} view rendered at {}x{}",
            input.rendered_depth.len(),
            input.normals.len(),
            frame.width,
            frame.height,
            rendered.width,
            rendered.height
        )));
    }
    if !(radius.is_finite() && radius > 0.0) {
        return Err(Error::invalid(
            "radius",
            format!("--radius must be positive and finite, got {radius}"),
        ));
    }
    let keys: Vec<u64> = thicknesses
        .iter()
        .map(|&t| cache_key(input, radius, t, settings))
        .collect();
    let cached: Option<Vec<MarchedImage>> = keys
        .iter()
        .map(|&key| {
            let entry = cache::load(settings.cache_dir.as_deref()?, CACHE, key, pixels)?;
            Some(MarchedImage {
                k: entry.k,
                bent: entry.bent,
                seconds: 0.0,
                from_cache: true,
            })
        })
        .collect();
    if let Some(images) = cached {
        return Ok(images);
    }
    let started = Instant::now();
    let slabs: Vec<f64> = thicknesses
        .iter()
        .map(|t| t.map_or(f64::INFINITY, |t| t * radius))
        .collect();
    let images = march_pixels(input, radius, &slabs, settings);
    let seconds = started.elapsed().as_secs_f64();
    Ok(images
        .into_iter()
        .zip(keys)
        .map(|((k, bent), key)| {
            if let Some(dir) = settings.cache_dir.as_deref() {
                let entry = EntryRef {
                    k: &k,
                    bent: &bent,
                    normal: input.normals,
                };
                // A cache that cannot be written only costs time on the next run.
                let _ = cache::store(dir, CACHE, key, entry);
            }
            MarchedImage {
                k,
                bent,
                seconds,
                from_cache: false,
            }
        })
        .collect())
}

/// Everything that determines a march: its input's bytes, the view's geometry, R, the rays
/// and the slab.
fn cache_key(
    input: &MarchInput,
    radius: f64,
    thickness: Option<f64>,
    settings: &MarchSettings,
) -> u64 {
    let mut h = Fnv::default();
    h.bytes(CACHE.magic);
    let frame = input.frame;
    for v in [frame.width, frame.height, frame.guard_band, MARCH_STEPS] {
        h.bytes(&v.to_le_bytes());
    }
    for v in input.rendered_depth {
        h.bytes(&v.to_le_bytes());
    }
    for v in input.normals.iter().flatten() {
        h.bytes(&v.to_le_bytes());
    }
    let matrices = [frame.render_matrix(), frame.camera.view_rotation()];
    matrices
        .iter()
        .flat_map(DMat4::to_cols_array)
        .for_each(|v| h.f64(v));
    h.f64(radius);
    h.f64(thickness.unwrap_or(f64::INFINITY));
    h.bytes(&settings.spp.to_le_bytes());
    h.bytes(&settings.seed.to_le_bytes());
    h.0
}

/// The depth buffer as the march reads it.
struct DepthBuffer<'a> {
    depth: &'a [f32],
    width: usize,
    height: usize,
    /// The render projection's x and y scales (view x, y over depth to NDC).
    scale: (f64, f64),
    /// Where its view axis lands in NDC ([`vkao::view::Frustum::offset`]).
    offset: (f64, f64),
}

impl DepthBuffer<'_> {
    fn at(&self, x: usize, y: usize) -> Option<f64> {
        let d = f64::from(self.depth[y * self.width + x]);
        (d.is_finite() && d > 0.0).then_some(d)
    }

    /// The view-space point seen at the centre of pixel `(x, y)` of the rendered image.
    fn point(&self, x: usize, y: usize) -> Option<DVec3> {
        let depth = self.at(x, y)?;
        let ndc_x = 2.0 * (x as f64 + 0.5) / self.width as f64 - 1.0 - self.offset.0;
        let ndc_y = 2.0 * (y as f64 + 0.5) / self.height as f64 - 1.0 - self.offset.1;
        Some(DVec3::new(
            ndc_x * depth / self.scale.0,
            -ndc_y * depth / self.scale.1,
            -depth,
        ))
    }

    /// Whether the view-space point `p` lies behind the buffer by less than `slab`.
    #[cfg(test)]
    fn occludes(&self, p: DVec3, slab: f64) -> bool {
        self.depth_behind(p).is_some_and(|behind| behind < slab)
    }

    /// How far the view-space point `p` lies behind the buffer along its view ray (from the
    /// nearest pixel's surface, as the kernels' slabs run along the view ray), where it lies
    /// behind both the nearest pixel and the blend; `None` where it does not, or leaves the
    /// image, or falls on background or behind the camera.
    fn depth_behind(&self, p: DVec3) -> Option<f64> {
        let depth = -p.z;
        if depth <= 0.0 {
            return None;
        }
        // Continuous pixel coordinates: pixel (i, j)'s centre is at (i, j).
        let u = (p.x * self.scale.0 / depth + self.offset.0 + 1.0) * 0.5 * self.width as f64 - 0.5;
        let v =
            (-p.y * self.scale.1 / depth + self.offset.1 + 1.0) * 0.5 * self.height as f64 - 0.5;
        let (w, h) = (self.width as f64, self.height as f64);
        if !(u >= -0.5 && u < w - 0.5 && v >= -0.5 && v < h - 0.5) {
            return None;
        }
        let nearest = (u.round().max(0.0) as usize, v.round().max(0.0) as usize);
        let front = self.at(nearest.0, nearest.1)?;
        let behind = |surface: f64| depth > surface * (1.0 + BEHIND_MARGIN);
        if !behind(front) {
            return None;
        }
        // The blend of the four pixels around the step, where all four show geometry.
        let (x0, y0) = (u.floor().max(0.0), v.floor().max(0.0));
        let (fx, fy) = ((u - x0).clamp(0.0, 1.0), (v - y0).clamp(0.0, 1.0));
        let (x0, y0) = (x0 as usize, y0 as usize);
        let (x1, y1) = ((x0 + 1).min(self.width - 1), (y0 + 1).min(self.height - 1));
        let corners = [
            self.at(x0, y0),
            self.at(x1, y0),
            self.at(x0, y1),
            self.at(x1, y1),
        ];
        let blend_behind = match corners {
            [Some(a), Some(b), Some(c), Some(d)] => {
                let top = (1.0 - fx) / a + fx / b;
                let bottom = (1.0 - fx) / c + fx / d;
                behind(1.0 / ((1.0 - fy) * top + fy * bottom))
            }
            _ => true,
        };
        // Points of one view ray scale with their depth: the surface at `front` is the point
        // p front / depth.
        blend_behind.then_some(p.length() * (1.0 - front / depth))
    }
}

/// k_A and the bent normal of every view pixel under each slab of `slabs` (world units).
fn march_pixels(
    input: &MarchInput,
    radius: f64,
    slabs: &[f64],
    settings: &MarchSettings,
) -> Vec<(Vec<f32>, Vec<[f32; 3]>)> {
    let frame = input.frame;
    let rendered = frame.render_extent();
    let matrix = frame.render_matrix();
    let buffer = DepthBuffer {
        depth: input.rendered_depth,
        width: rendered.width as usize,
        height: rendered.height as usize,
        scale: (matrix.x_axis.x, -matrix.y_axis.y),
        offset: (-matrix.z_axis.x, -matrix.z_axis.y),
    };
    let to_view: DMat4 = frame.camera.view_rotation();
    let to_world = to_view.inverse();
    // A ray whose steps lie behind the buffer by less than every slab is blocked under all
    // of them: its other steps need not be looked at.
    let thinnest = slabs.iter().copied().fold(f64::INFINITY, f64::min);
    let (width, band) = (frame.width as usize, frame.guard_band as usize);
    let spp = settings.spp;
    let step = radius / f64::from(MARCH_STEPS);
    let bar = if settings.progress {
        Progress::new("marched", u64::from(frame.height), "rows")
    } else {
        Progress::hidden()
    };
    // Per pixel, for each slab: the open rays and the sum of their directions.
    type Pixel = Vec<(u32, DVec3)>;
    let rows: Vec<Vec<(DVec3, Pixel)>> = input
        .normals
        .par_chunks(width)
        .enumerate()
        .map(|(y, row)| {
            let values = row
                .iter()
                .enumerate()
                .map(|(x, normal)| {
                    let n = DVec3::from(normal.map(f64::from)).normalize_or_zero();
                    let mut open = vec![(0u32, DVec3::ZERO); slabs.len()];
                    let p = buffer.point(x + band, y + band);
                    let (Some(p), false) = (p, n == DVec3::ZERO) else {
                        return (DVec3::ZERO, open);
                    };
                    // The reference's rays: built around the world-space normal.
                    let n_world = to_world.transform_vector3(n);
                    let shift = sampling::pixel_shift(settings.seed, (y * width + x) as u64);
                    for i in 0..spp {
                        let (u, v) = sampling::hammersley(i, spp, shift);
                        let w_world = sampling::cosine_direction(n_world, (u, v));
                        let w = to_view.transform_vector3(w_world);
                        let mut least = f64::INFINITY;
                        for s in 0..MARCH_STEPS {
                            let t = (f64::from(s) + 0.5) * step;
                            if let Some(behind) = buffer.depth_behind(p + w * t) {
                                least = least.min(behind);
                                if least < thinnest {
                                    break;
                                }
                            }
                        }
                        for (slab, (count, sum)) in slabs.iter().zip(open.iter_mut()) {
                            if least >= *slab {
                                *count += 1;
                                *sum += w;
                            }
                        }
                    }
                    (n, open)
                })
                .collect();
            bar.inc();
            values
        })
        .collect();
    bar.finish();
    let pixels: Vec<(DVec3, Pixel)> = rows.into_iter().flatten().collect();
    (0..slabs.len())
        .map(|i| {
            pixels
                .iter()
                .map(|(n, open)| {
                    if *n == DVec3::ZERO {
                        return (1.0, [0.0; 3]);
                    }
                    let (count, sum) = open[i];
                    let bent = sum.try_normalize().unwrap_or(*n).as_vec3().to_array();
                    ((f64::from(count) / f64::from(spp)) as f32, bent)
                })
                .unzip()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use vkao::view::{Camera, Far, Projection};

    /// A buffer of `width` x `height` pixels holding `depth`, seen through a 90 degree
    /// square view (scales 1).
    fn buffer(width: usize, height: usize, depth: &[f32]) -> DepthBuffer<'_> {
        DepthBuffer {
            depth,
            width,
            height,
            scale: (1.0, 1.0),
            offset: (0.0, 0.0),
        }
    }

    /// The view-space point at continuous pixel `(u, v)` of a `size` x `size` buffer, at
    /// linear depth `depth`.
    fn at_pixel(size: usize, (u, v): (f64, f64), depth: f64) -> DVec3 {
        let n = size as f64;
        let ndc = ((u + 0.5) * 2.0 / n - 1.0, (v + 0.5) * 2.0 / n - 1.0);
        DVec3::new(ndc.0 * depth, -ndc.1 * depth, -depth)
    }

    #[test]
    fn a_step_is_occluded_only_inside_the_slab_behind_the_buffer() {
        let depth = vec![10.0f32; 64];
        let b = buffer(8, 8, &depth);
        let centre = (3.3, 4.6);
        // 0.5 behind: inside a slab of 1, outside one of 0.4; in front, never.
        assert!(b.occludes(at_pixel(8, centre, 10.5), 1.0));
        assert!(!b.occludes(at_pixel(8, centre, 10.5), 0.4));
        assert!(b.occludes(at_pixel(8, centre, 10.5), f64::INFINITY));
        assert!(!b.occludes(at_pixel(8, centre, 9.9), f64::INFINITY));
        // On the surface, within rounding: not behind it.
        assert!(!b.occludes(at_pixel(8, centre, 10.00001), f64::INFINITY));
        // Behind the camera.
        assert!(!b.occludes(DVec3::new(0.0, 0.0, 1.0), f64::INFINITY));
    }

    #[test]
    fn steps_off_the_image_or_over_background_are_open() {
        let mut depth = vec![10.0f32; 64];
        depth[8 * 2 + 5] = 0.0;
        let b = buffer(8, 8, &depth);
        for outside in [(-0.6, 3.0), (7.6, 3.0), (3.0, -0.6), (3.0, 7.6)] {
            assert!(!b.occludes(at_pixel(8, outside, 20.0), f64::INFINITY));
        }
        // Just inside the first and last pixels: behind the buffer.
        for inside in [(-0.4, 3.0), (7.4, 3.0), (3.0, -0.4), (3.0, 7.4)] {
            assert!(b.occludes(at_pixel(8, inside, 20.0), f64::INFINITY));
        }
        // Pixel (5, 2) shows no geometry: nothing is behind it.
        assert!(!b.occludes(at_pixel(8, (5.1, 1.9), 20.0), f64::INFINITY));
    }

    #[test]
    fn a_step_skimming_a_tilted_plane_between_pixel_centres_stays_open() {
        // A plane whose 1 / L is affine in pixel coordinates: 1 / L = 0.1 + 0.01 u.
        let inverse = |u: f64| 0.1 + 0.01 * u;
        let depth: Vec<f32> = (0..64)
            .map(|i| (1.0 / inverse((i % 8) as f64)) as f32)
            .collect();
        let b = buffer(8, 8, &depth);
        // Between the centres of pixels 3 and 4, 0.01% in front of the plane: the nearest
        // pixel (4) lies in front of it, so nearest alone would call it behind; the blend
        // does not.
        let u = 3.6;
        let surface = 1.0 / inverse(u);
        let in_front = at_pixel(8, (u, 3.0), surface * 0.9999);
        assert!(f64::from(depth[3 * 8 + 4]) < surface * 0.9999);
        assert!(!b.occludes(in_front, f64::INFINITY));
        // 1% behind it: occluded.
        assert!(b.occludes(at_pixel(8, (u, 3.0), surface * 1.01), f64::INFINITY));
    }

    /// A 64 x 36 view without guard band, 60 degrees high, looking down -z from the origin.
    fn frame() -> FrameSettings {
        let camera = Camera::new(DVec3::ZERO, DVec3::new(0.0, 0.0, -1.0), DVec3::Y);
        let projection = Projection {
            fov_y_degrees: 60.0,
            near: 0.1,
            far: Far::Infinite,
            reverse_z: false,
        };
        FrameSettings::new(64, 36, camera, projection)
    }

    #[test]
    fn a_wall_beside_a_nearer_step_is_open_beyond_r_and_thinner_slabs_occlude_less() {
        // A wall facing the camera at depth 10 on the left half, a block 1 nearer on the
        // right half; R = 1.5. Pixels of the far wall more than R from the block's edge
        // (and every pixel of the block, which nothing stands in front of) see no occluder.
        let frame = frame();
        let depth: Vec<f32> = (0..64 * 36)
            .map(|i| if i % 64 < 32 { 10.0 } else { 9.0 })
            .collect();
        let normals = vec![[0.0, 0.0, 1.0]; 64 * 36];
        let input = MarchInput {
            frame: &frame,
            rendered_depth: &depth,
            normals: &normals,
        };
        let settings = MarchSettings {
            spp: 64,
            seed: 3,
            cache_dir: None,
            progress: false,
        };
        let radius = 1.5;
        let slabs = [None, Some(0.1)];
        let images = march(&input, radius, &slabs, &settings).unwrap();
        let (thick, thin) = (&images[0], &images[1]);
        // One pass gives what separate marches give.
        let alone = march(&input, radius, &[Some(0.1)], &settings).unwrap();
        assert_eq!(alone[0].k, thin.k);
        // Pixel width at depth 10: 2 tan(30 deg) 10 / 36.
        let pixel = 2.0 * (30f64).to_radians().tan() * 10.0 / 36.0;
        for y in 0..36 {
            for x in 0..64 {
                let i = y * 64 + x;
                let from_edge = (32.0 - (x as f64 + 0.5)) * pixel;
                if x >= 32 || from_edge > radius {
                    assert_eq!(thick.k[i], 1.0, "({x}, {y})");
                    // Every ray open: their mean direction, near the normal.
                    assert!(thick.bent[i][2] > 0.99, "({x}, {y})");
                } else if from_edge < 0.5 {
                    assert!(thick.k[i] < 0.9, "({x}, {y}) {}", thick.k[i]);
                }
                assert!(thin.k[i] >= thick.k[i], "({x}, {y})");
            }
        }
        let row = 18 * 64;
        assert!(thin.k[row + 31] > thick.k[row + 31] + 0.05);
    }
}
