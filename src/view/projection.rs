//! Perspective projection and the depth conventions (standard or reversed Z, finite or
//! infinite far plane), with the depth linearisation every kernel uses.
//!
//! Every convention stores `d = c0 + c1 / L` for a point at linear view depth `L` (distance
//! along the view direction). The matrix is built from `c0` and `c1`, and the linearisation
//! `L = c1 / (d - c0)` uses the same constants rounded to f32 exactly as the GPU sees them.
//!
//! Vulkan's clip space has +Y pointing down the framebuffer, so the projection negates Y:
//! view-space up lands in row 0, and every image comes out upright.

use glam::{DMat4, DVec4};
use serde::Serialize;

use crate::error::{number, Error, Result};

/// The far plane: a finite distance or infinity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Far {
    /// A far plane at this linear view depth, in world units.
    Finite(f64),
    /// No far plane (serialized as `"inf"`).
    #[serde(serialize_with = "serialize_infinite")]
    Infinite,
}

fn serialize_infinite<S: serde::Serializer>(s: S) -> std::result::Result<S::Ok, S::Error> {
    s.serialize_str("inf")
}

/// A perspective projection per the conventions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Projection {
    /// Full vertical field of view in degrees.
    pub fov_y_degrees: f64,
    /// Near plane distance in world units.
    pub near: f64,
    /// The far plane.
    pub far: Far,
    /// Store 1 at the near plane and 0 at the far plane.
    pub reverse_z: bool,
}

/// How a stored depth value maps back to linear view depth: `d = c0 + c1 / L` for a
/// perspective projection, `d = c0 + c1 L` for an orthographic one. The values are the f32
/// constants of the projection matrix the GPU uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthMapping {
    /// The constant term: stored depth as `L` goes to infinity (perspective), or at `L = 0`
    /// (orthographic).
    pub c0: f32,
    /// The `1 / L` term in world units (perspective), or the `L` term per world unit
    /// (orthographic).
    pub c1: f32,
    /// The clear value: depth of a pixel that shows no geometry.
    pub background: f32,
    /// Whether the projection is orthographic (parallel view rays).
    pub orthographic: bool,
}

impl Projection {
    /// Rejects a projection that cannot produce an image.
    pub fn validate(&self) -> Result<()> {
        let fov = self.fov_y_degrees;
        if !(fov.is_finite() && fov > 0.0 && fov < 180.0) {
            return Err(Error::setting(
                "fov_y_degrees",
                "between 0 and 180 degrees",
                number(fov),
            ));
        }
        if !(self.near.is_finite() && self.near > 0.0) {
            return Err(Error::setting(
                "near",
                "positive and finite",
                number(self.near),
            ));
        }
        if let Far::Finite(far) = self.far {
            if !(far.is_finite() && far > self.near) {
                return Err(Error::setting(
                    "far",
                    format!("greater than near ({})", number(self.near)),
                    number(far),
                ));
            }
            // Below this ratio c0 rounds to the same f32 as at the near plane: no depth left.
            if (far - self.near) / far < 1e-6 {
                return Err(Error::setting(
                    "far",
                    format!(
                        "far enough from near ({}) to store any depth",
                        number(self.near)
                    ),
                    number(far),
                ));
            }
        }
        Ok(())
    }

    /// The depth constants `(c0, c1)` in f64 and the clear value.
    fn constants(&self) -> (f64, f64, f64) {
        let n = self.near;
        match (self.far, self.reverse_z) {
            (Far::Finite(f), false) => (f / (f - n), -f * n / (f - n), 1.0),
            (Far::Infinite, false) => (1.0, -n, 1.0),
            (Far::Finite(f), true) => (-n / (f - n), f * n / (f - n), 0.0),
            (Far::Infinite, true) => (0.0, n, 0.0),
        }
    }

    /// The mapping between stored depth and linear depth, with the constants as f32.
    pub fn depth_mapping(&self) -> DepthMapping {
        let (c0, c1, background) = self.constants();
        DepthMapping {
            c0: c0 as f32,
            c1: c1 as f32,
            background: background as f32,
            orthographic: false,
        }
    }

    /// The projection matrix for an image of the given aspect (width / height), Y flipped
    /// for Vulkan. Its depth row is exactly the f32 constants of [`Self::depth_mapping`].
    pub fn matrix(&self, aspect: f64) -> DMat4 {
        let focal = 1.0 / (self.fov_y_degrees.to_radians() * 0.5).tan();
        let mapping = self.depth_mapping();
        DMat4::from_cols(
            DVec4::new(focal / aspect, 0.0, 0.0, 0.0),
            DVec4::new(0.0, -focal, 0.0, 0.0),
            DVec4::new(0.0, 0.0, -f64::from(mapping.c0), -1.0),
            DVec4::new(0.0, 0.0, f64::from(mapping.c1), 0.0),
        )
    }

    /// Whether a nearer fragment has the greater depth (reversed Z).
    pub fn depth_test_greater(&self) -> bool {
        self.reverse_z
    }
}

impl DepthMapping {
    /// The mapping and the `(x, y)` scales of a host's projection matrix (column-major,
    /// right-handed, Vulkan depth range): perspective (clip w = -z, `d = -m[2][2] +
    /// m[3][2] / L`) or orthographic (clip w = 1, `d = m[3][2] - m[2][2] L`). Standard or
    /// reversed Z and a finite or infinite far plane are all detected from the matrix
    /// (reversed when depth falls with distance). A Y flip in the matrix is allowed (AO is
    /// the same in a mirrored view), and so are off-centre terms (a TAA jitter, an
    /// asymmetric frustum: [`Frustum::offset`]). A matrix with any other term (a skew, a
    /// rotation) is refused rather than its terms ignored.
    pub fn from_matrix(m: glam::Mat4) -> Result<(DepthMapping, Frustum)> {
        let bad = |why: &str| {
            Err(Error::invalid(
                "projection",
                format!("not a usable projection matrix: {why}"),
            ))
        };
        let orthographic = match (m.z_axis.w, m.w_axis.w) {
            (-1.0, 0.0) => false,
            (0.0, 1.0) => true,
            _ => {
                return bad(
                    "clip w must be -z (perspective: column 2 row 3 = -1, column 3 row 3 = 0) \
                     or 1 (orthographic: 0 and 1)",
                )
            }
        };
        // The off-centre terms are column 2 rows 0 and 1 in perspective (x/w gains -m[2][0]
        // for w = -z) and column 3 rows 0 and 1 in orthographic; the others would skew or
        // rotate the view.
        let offset = if orthographic {
            [m.w_axis.x, m.w_axis.y]
        } else {
            [-m.z_axis.x, -m.z_axis.y]
        };
        let others = [
            m.x_axis.y, m.x_axis.z, m.x_axis.w, m.y_axis.x, m.y_axis.z, m.y_axis.w,
        ];
        // Perspective: a translation in x or y; orthographic: x or y growing with depth.
        let sheared = if orthographic { m.z_axis } else { m.w_axis };
        let translation = sheared.x.abs() + sheared.y.abs();
        if others.iter().any(|&v| v != 0.0) || translation != 0.0 {
            return bad("it has terms outside the diagonal and the depth row (a skew or rotation)");
        }
        let (c0, c1) = if orthographic {
            (m.w_axis.z, -m.z_axis.z)
        } else {
            (-m.z_axis.z, m.w_axis.z)
        };
        let (sx, sy) = (m.x_axis.x.abs(), m.y_axis.y.abs());
        // Denormal terms make every stored depth denormal or lost: refused like zero.
        let normal_or_zero = |c: f32| c == 0.0 || c.is_normal();
        if !(c1.is_normal() && normal_or_zero(c0)) {
            return bad("its depth terms are zero, denormal or not finite");
        }
        if !(sx.is_finite() && sy.is_finite() && sx > 0.0 && sy > 0.0) {
            return bad("its x and y scales must be finite and non-zero");
        }
        if !offset.iter().all(|o| o.is_finite()) {
            return bad("its off-centre terms must be finite");
        }
        // Depth falls with distance (reversed Z) when c1 > 0 in perspective and c1 < 0 in
        // orthographic; the far end clears.
        let reversed = (c1 > 0.0) != orthographic;
        let background = if reversed { 0.0 } else { 1.0 };
        let mapping = DepthMapping {
            c0,
            c1,
            background,
            orthographic,
        };
        let frustum = Frustum {
            scale: [sx, sy],
            offset,
        };
        Ok((mapping, frustum))
    }

    /// Linear view depth of a stored depth value in f64; 0 for background, and 0 for any value
    /// that does not linearise to a positive finite depth.
    pub fn linearize(&self, d: f32) -> f64 {
        if d == self.background {
            return 0.0;
        }
        let denom = f64::from(d) - f64::from(self.c0);
        let depth = if self.orthographic {
            denom / f64::from(self.c1)
        } else {
            f64::from(self.c1) / denom
        };
        if depth.is_finite() && depth > 0.0 {
            depth
        } else {
            0.0
        }
    }

    /// The stored depth of a point at linear depth `l`, computed in f64.
    pub fn depth_of(&self, l: f64) -> f64 {
        if self.orthographic {
            f64::from(self.c0) + f64::from(self.c1) * l
        } else {
            f64::from(self.c0) + f64::from(self.c1) / l
        }
    }

    /// What a depth buffer stores for a pixel of linear depth `linear` as vkao's linear
    /// depth images hold it: [`Self::depth_of`] in f32, or the background value for 0 (no
    /// geometry).
    pub fn stored(&self, linear: f32) -> f32 {
        if linear > 0.0 {
            self.depth_of(f64::from(linear)) as f32
        } else {
            self.background
        }
    }
}

/// How a projection maps view space to NDC in x and y, as every kernel reconstructs and
/// projects points: `ndc = (sx x, -sy y) / L + offset` in perspective (`L = -z`, the linear
/// depth) and `(sx x, -sy y) + offset` in orthographic, with `scale = (sx, sy)`. Vulkan's
/// NDC y points down (row 0 is the top).
///
/// `offset` is where the view axis lands in NDC: (0, 0) for a centred frustum; a TAA jitter
/// of `(jx, jy)` pixels on a `w` x `h` image is `(2 jx / w, 2 jy / h)`; an asymmetric
/// (off-centre) frustum, such as one eye's in VR, has larger ones. The layout is the push
/// constants' (two `vec2`s, `struct Frustum` in `glsl/view.glsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Frustum {
    /// `(sx, sy)`: positive x and y scales.
    pub scale: [f32; 2],
    /// The NDC position of the view axis.
    pub offset: [f32; 2],
}

impl Frustum {
    /// A centred frustum with these scales.
    pub fn centred(scale: [f32; 2]) -> Frustum {
        Frustum {
            scale,
            offset: [0.0; 2],
        }
    }

    /// This frustum without a TAA jitter of `pixels` on an image of `size` pixels: its
    /// axis `pixels` back ([`check_jitter`] bounds them).
    pub fn unjittered(self, pixels: [f32; 2], size: [u32; 2]) -> Frustum {
        Frustum {
            offset: [0, 1].map(|i| self.offset[i] - 2.0 * pixels[i] / size[i] as f32),
            ..self
        }
    }
}

/// The largest TAA jitter vkao takes, in pixels on each axis: a jitter moves samples
/// within their pixel (commonly within half of one); more is a unit or sign mistake.
pub const MAX_JITTER_PIXELS: f32 = 1.0;

/// Refuses a jitter (`what`, for the message) that is not finite or beyond
/// [`MAX_JITTER_PIXELS`].
pub fn check_jitter(what: &'static str, pixels: [f32; 2]) -> Result<()> {
    if pixels
        .iter()
        .all(|p| p.is_finite() && p.abs() <= MAX_JITTER_PIXELS)
    {
        return Ok(());
    }
    Err(Error::invalid(
        what,
        format!(
            "a TAA jitter is finite and at most {MAX_JITTER_PIXELS} pixel on each axis, got \
             {pixels:?}"
        ),
    ))
}

/// The clip-space depth range a projection matrix maps to: Vulkan's 0 to 1 (the default),
/// or OpenGL's -1 to 1, which a Vulkan host keeps with `VK_EXT_depth_clip_control`
/// (`negativeOneToOne`). A GL-style matrix is a valid Vulkan one with another near plane,
/// so it cannot be told from the matrix: the host says which it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ClipDepth {
    /// z/w from 0 to 1 is stored as it is.
    #[default]
    ZeroToOne,
    /// z/w from -1 to 1 is stored as (z/w + 1) / 2.
    MinusOneToOne,
}

impl ClipDepth {
    /// The Vulkan-range matrix that stores the same depth as `m` does under this range:
    /// for -1 to 1, its depth row becomes half itself plus half the w row.
    pub fn to_zero_to_one(self, m: glam::Mat4) -> glam::Mat4 {
        match self {
            ClipDepth::ZeroToOne => m,
            ClipDepth::MinusOneToOne => {
                let mut cols = m.to_cols_array_2d();
                for col in &mut cols {
                    col[2] = 0.5 * col[2] + 0.5 * col[3];
                }
                glam::Mat4::from_cols_array_2d(&cols)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_linear_depth_is_stored_as_the_projection_stores_it_and_zero_as_background() {
        let m = Projection {
            fov_y_degrees: 60.0,
            near: 0.1,
            far: Far::Finite(10.0),
            reverse_z: true,
        }
        .depth_mapping();
        assert_eq!(m.stored(0.0), m.background);
        assert_eq!(m.stored(2.5), m.depth_of(2.5) as f32);
        assert!(m.stored(2.5) > 0.0 && m.stored(2.5) < 1.0);
    }
    use glam::DVec3;

    fn projection(far: Far, reverse_z: bool) -> Projection {
        Projection {
            fov_y_degrees: 60.0,
            near: 0.1,
            far,
            reverse_z,
        }
    }

    const CONVENTIONS: [(Far, bool); 4] = [
        (Far::Finite(100.0), false),
        (Far::Finite(100.0), true),
        (Far::Infinite, false),
        (Far::Infinite, true),
    ];

    #[test]
    fn near_and_far_planes_map_to_the_depth_range_ends() {
        for (far, reverse_z) in CONVENTIONS {
            let m = projection(far, reverse_z).depth_mapping();
            let (near_d, far_d) = if reverse_z { (1.0, 0.0) } else { (0.0, 1.0) };
            assert!(
                (m.depth_of(0.1) - near_d).abs() < 1e-6,
                "{far:?} {reverse_z}"
            );
            let at_far = match far {
                Far::Finite(f) => m.depth_of(f),
                Far::Infinite => m.depth_of(1e30),
            };
            assert!((at_far - far_d).abs() < 1e-6, "{far:?} {reverse_z}");
            assert_eq!(m.background, far_d as f32);
        }
    }

    #[test]
    fn matrix_depth_agrees_with_the_mapping_and_linearize_inverts_it() {
        for (far, reverse_z) in CONVENTIONS {
            let p = projection(far, reverse_z);
            let m = p.depth_mapping();
            for l in [0.2, 1.0, 7.5, 42.0] {
                let clip = p.matrix(1.5) * DVec4::new(0.3, -0.2, -l, 1.0);
                assert!((clip.w - l).abs() < 1e-12);
                let d = clip.z / clip.w;
                assert!((d - m.depth_of(l)).abs() < 1e-12);
                let back = m.linearize(d as f32);
                assert!(
                    (back - l).abs() / l < 2e-5,
                    "{far:?} {reverse_z} {l} {back}"
                );
            }
            assert_eq!(m.linearize(m.background), 0.0);
        }
    }

    #[test]
    fn up_in_view_space_is_up_in_the_image() {
        let p = projection(Far::Infinite, true);
        let clip = p.matrix(1.0) * DVec4::new(0.0, 1.0, -5.0, 1.0);
        // Vulkan: NDC y = -1 is row 0, the top of the image.
        assert!(clip.y / clip.w < 0.0);
        let right = p.matrix(1.0) * (DVec3::X.extend(0.0) + DVec4::new(0.0, 0.0, -5.0, 1.0));
        assert!(right.x / right.w > 0.0);
    }

    #[test]
    fn reversed_infinite_keeps_relative_precision_far_away() {
        let m = projection(Far::Infinite, true).depth_mapping();
        for l in [1.0, 1e3, 1e6] {
            let d = m.depth_of(l) as f32;
            assert!((m.linearize(d) - l).abs() / l < 1e-6);
        }
    }

    #[test]
    fn invalid_projections_are_rejected() {
        let mut p = projection(Far::Finite(100.0), false);
        assert!(p.validate().is_ok());
        p.near = 0.0;
        assert!(p.validate().is_err());
        p.near = 200.0;
        assert!(p.validate().is_err());
        p.near = 0.1;
        p.fov_y_degrees = 180.0;
        assert!(p.validate().is_err());
        p.fov_y_degrees = f64::NAN;
        assert!(p.validate().is_err());
    }

    #[test]
    fn a_gl_range_matrix_stores_what_its_vulkan_twin_does() {
        let (near, far) = (0.1f32, 50.0f32);
        let gl = glam::Mat4::perspective_rh_gl(1.0, 1.5, near, far);
        let vulkan = glam::Mat4::perspective_rh(1.0, 1.5, near, far);
        let converted = ClipDepth::MinusOneToOne.to_zero_to_one(gl);
        assert!(converted.abs_diff_eq(vulkan, 1e-6), "{converted} {vulkan}");
        assert_eq!(ClipDepth::ZeroToOne.to_zero_to_one(gl), gl);
        // Read as a Vulkan matrix, the GL one gives another near plane.
        let (as_is, _) = DepthMapping::from_matrix(gl).unwrap();
        let (right, _) = DepthMapping::from_matrix(converted).unwrap();
        assert!((right.linearize(right.depth_of(2.0) as f32) - 2.0).abs() < 1e-4);
        assert!((as_is.linearize(right.depth_of(2.0) as f32) - 2.0).abs() > 0.1);
        // Orthographic: the GL matrix's depth row becomes Vulkan's too.
        let gl = glam::Mat4::orthographic_rh_gl(-2.0, 2.0, -1.0, 1.0, near, far);
        let vulkan = glam::Mat4::orthographic_rh(-2.0, 2.0, -1.0, 1.0, near, far);
        let converted = ClipDepth::MinusOneToOne.to_zero_to_one(gl);
        assert!(converted.abs_diff_eq(vulkan, 1e-6), "{converted} {vulkan}");
    }

    #[test]
    fn host_matrices_give_back_the_mapping() {
        for (far, reverse_z) in CONVENTIONS {
            let p = projection(far, reverse_z);
            let (m, frustum) = DepthMapping::from_matrix(p.matrix(1.5).as_mat4()).unwrap();
            assert_eq!(m, p.depth_mapping());
            let focal = 1.0 / (30.0f64).to_radians().tan();
            assert!((f64::from(frustum.scale[1]) - focal).abs() < 1e-6);
            assert_eq!(frustum.offset, [0.0; 2]);
        }
        let mut neither = glam::Mat4::IDENTITY;
        neither.z_axis.w = 0.5;
        assert!(DepthMapping::from_matrix(neither).is_err());
        // glam's orthographic matrix (Vulkan depth range): standard Z from near to far.
        let ortho = glam::Mat4::orthographic_rh(-1.0, 1.0, -1.0, 1.0, 0.1, 10.0);
        let (m, frustum) = DepthMapping::from_matrix(ortho).unwrap();
        assert!(m.orthographic && m.background == 1.0 && frustum == Frustum::centred([1.0; 2]));
        assert!(m.depth_of(0.1).abs() < 1e-6 && (m.depth_of(10.0) - 1.0).abs() < 1e-6);
        assert!((m.linearize(0.5) - 5.05).abs() < 1e-5);
        // A jittered or off-centre matrix gives the NDC position of its view axis: a point
        // on the axis lands there.
        let mut jittered = projection(Far::Infinite, true).matrix(1.5).as_mat4();
        jittered.z_axis.x = 0.25 / 320.0;
        jittered.z_axis.y = -0.5;
        let (_, frustum) = DepthMapping::from_matrix(jittered).unwrap();
        let clip = jittered * glam::vec4(0.0, 0.0, -3.0, 1.0);
        assert_eq!(frustum.offset, [clip.x / clip.w, clip.y / clip.w]);
        let shifted = glam::Mat4::orthographic_rh(-1.0, 3.0, -2.0, 1.0, 0.1, 10.0);
        let (_, frustum) = DepthMapping::from_matrix(shifted).unwrap();
        let clip = shifted * glam::vec4(0.0, 0.0, -3.0, 1.0);
        assert_eq!(frustum.offset, [clip.x, clip.y]);
        assert!(frustum.offset[0] < 0.0 && frustum.offset[1] > 0.0);
        let mut infinite = jittered;
        infinite.z_axis.x = f32::INFINITY;
        assert!(DepthMapping::from_matrix(infinite).is_err());
        let mut skewed = ortho;
        skewed.x_axis.y = 0.1;
        assert!(DepthMapping::from_matrix(skewed).is_err());
        // An orthographic matrix jittered in the perspective column is a shear: refused,
        // not its term dropped.
        let mut sheared = ortho;
        sheared.z_axis.x = 0.01;
        let error = DepthMapping::from_matrix(sheared).unwrap_err().to_string();
        assert!(error.contains("skew"), "{error}");
        // A near plane whose depth term is denormal in f32 (1e-38 in reversed Z): refused.
        let mut denormal = projection(Far::Infinite, true).matrix(1.5).as_mat4();
        denormal.w_axis.z = 1e-39;
        let error = DepthMapping::from_matrix(denormal).unwrap_err().to_string();
        assert!(error.contains("denormal"), "{error}");
        denormal.w_axis.z = 1e-30;
        assert!(DepthMapping::from_matrix(denormal).is_ok());
    }

    #[test]
    fn garbage_depth_linearizes_to_background_not_nan() {
        let m = projection(Far::Finite(100.0), false).depth_mapping();
        assert_eq!(m.linearize(f32::NAN), 0.0);
        assert_eq!(m.linearize(m.c0), 0.0);
        // Beyond the far plane (d > 1 in standard Z) lies behind the camera: no depth.
        assert_eq!(m.linearize(1.5), 0.0);
    }
}
