//! The AO kernels: `ssao` (Crytek sphere), `hemi` (normal-oriented hemisphere), `hbao`
//! (horizon-based) and `gtao` (ground-truth-based horizons). All four share one host side:
//! the same bindings and push constants, each reading linear depth through the shared depth
//! tile; they differ only in their shader
//! ([`crate::settings::method::MethodSpec::shader`]).
//!
//! Its uses ([`Pass::uses`]): linear depth read as [`Access::ComputeStorageRead`]
//! (`imageLoad`: on CPU devices an image load costs about half a sampled fetch, which handles
//! mip levels per lane); the AO image ([`crate::chain::AO_FORMAT`], k_A) overwritten as
//! [`Access::ComputeStorageWrite`]; with given normals, the normal image read as
//! [`Access::ComputeSampledRead`] (any colour format, [`NormalEncoding`]); for a kernel that
//! writes bent normals, their image and that of the normals they bend from
//! ([`BENT_NORMAL_FORMAT`]) overwritten as [`Access::ComputeStorageWrite`]; for gtao
//! ([`Method::writes_weight`]) the weight image ([`crate::chain::WEIGHT_FORMAT`]: k_A with
//! its weight) overwritten too.

use std::borrow::Cow;
use std::sync::Arc;

use ash::vk;

use crate::settings::tile::DepthTile;
use glam::Mat3;

use super::Pass;
use crate::error::{Error, Result};
use crate::passes::ao_bindings::{kernel_bindings, KernelBinding};
use crate::settings::method::{Method, SampleCount};
use crate::settings::noise::FrameNoise;
use crate::settings::normals::NormalEncoding;
use crate::settings::AoSettings;
use crate::shader_constants::{
    SPEC_HALF_SLICES, SPEC_NORMAL_ENCODING, SPEC_ORTHOGRAPHIC, SPEC_PROBE_CLASS, SPEC_SKIP_EMPTY,
    SPEC_TILE_APRON, SPEC_TILE_GROUP, SPEC_USE_TILE,
};
use crate::view::depth_error::DepthError;
use crate::view::{FrameSettings, Frustum};
use crate::vk::pipeline::ComputeKernel;
use crate::vk::recorder::Use;
use crate::vk::{Access, Context, ResourceId};

/// The format of the bent-normal image the kernels write (`glsl/bent_normals.glsl`): a unit
/// view-space vector in xyz, w unused.
pub const BENT_NORMAL_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;

/// Push constants of `glsl/ao_inputs.glsl` (std430 push block).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct AoConstants {
    /// Rendered image width and height in pixels.
    pub extent: [u32; 2],
    /// The projection's x and y terms.
    pub frustum: Frustum,
    /// Occlusion radius in world units.
    pub radius: f32,
    /// Samples per pixel (`ssao` and `hemi`).
    pub samples: u32,
    /// Directions, or slices for `gtao` (`hbao` and `gtao`).
    pub directions: u32,
    /// Steps per direction, per side for `gtao` (`hbao` and `gtao`).
    pub steps: u32,
    /// The most pixels the radius may project to (`hbao` and `gtao`).
    pub max_radius_px: f32,
    /// World units behind each depth sample; 0 means infinitely thick.
    pub thickness: f32,
    /// Sine of the tangent bias angle (`hbao` and `gtao`).
    pub sin_bias: f32,
    /// The frame's rotation offset ([`crate::settings::noise::FrameNoise::rotation`]).
    pub rotation_noise: f32,
    /// The frame's jitter offset ([`crate::settings::noise::FrameNoise::jitter`]).
    pub jitter_noise: f32,
    /// [`crate::view::depth_error::DepthError::sq`] of the frame's depth.
    pub depth_error_sq: f32,
    /// [`crate::view::depth_error::DepthError::lin`] of the frame's depth.
    pub depth_error_lin: f32,
    /// [`crate::view::depth_error::DepthError::constant`] of the frame's depth.
    pub depth_error_const: f32,
    /// The top-left pixel of the dispatch: set from [`KernelParams::region`].
    pub origin: [i32; 2],
}

impl AoConstants {
    /// The push constants of `method`'s kernel with `settings` for a rendered `frame` (frame
    /// index 0, D32 depth).
    pub fn for_frame(settings: &AoSettings, method: Method, frame: &FrameSettings) -> AoConstants {
        let mapping = frame.projection.depth_mapping();
        Self::new(
            settings,
            method,
            frame.render_extent(),
            frame.frustum(),
            FrameNoise::default(),
            DepthError::stored(vk::Format::D32_SFLOAT, &mapping),
        )
    }

    /// The push constants of `method`'s kernel with `settings` for an image of `extent` under a projection
    /// `frustum`, in a frame with `noise`, reading depth with
    /// `depth_error`.
    pub fn new(
        settings: &AoSettings,
        method: Method,
        extent: vk::Extent2D,
        frustum: Frustum,
        noise: FrameNoise,
        depth_error: DepthError,
    ) -> AoConstants {
        let steps = match settings.count(method) {
            SampleCount::Horizons(steps) => steps,
            // Unread by the kernels that sample points.
            SampleCount::Samples(_) => settings.hbao,
        };
        // A half slice takes both sides' steps on its one side.
        let steps_run = match settings.half_slices(method) {
            true => 2 * steps.steps,
            false => steps.steps,
        };
        AoConstants {
            extent: [extent.width, extent.height],
            frustum,
            radius: settings.radius as f32,
            samples: settings.samples,
            directions: steps.directions,
            steps: steps_run,
            max_radius_px: settings.max_radius_px as f32,
            thickness: settings.thickness.map_or(0.0, |t| {
                (t * method.spec().slab_scale * settings.radius) as f32
            }),
            sin_bias: settings.bias_degrees.to_radians().sin() as f32,
            rotation_noise: noise.rotation,
            jitter_noise: noise.jitter,
            depth_error_sq: depth_error.sq,
            depth_error_lin: depth_error.lin,
            depth_error_const: depth_error.constant,
            origin: [0; 2],
        }
    }
}

/// The push constants of a kernel that reads its normals from an image
/// (`VKAO_NORMALS` in `glsl/ao_inputs.glsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct AoNormalConstants {
    /// Everything the other kernels take (80 bytes: the vec4 array that follows is 16-byte
    /// aligned in std430).
    pub base: AoConstants,
    /// The columns of the matrix from the normal image's space to view space (w unused).
    pub normal_to_view: [[f32; 4]; 3],
}

/// What runs in a method's kernel slot: its SPIR-V and the specialization constants after
/// the tile's. A method's own kernel unless the lab's measurement code swaps in another
/// ([`crate::instrument`]).
#[doc(hidden)]
#[derive(Debug, Clone)]
pub struct KernelCode {
    /// The shader.
    pub spirv: Cow<'static, [u8]>,
    /// How the kernel's normal image encodes normals; `None`: it reconstructs them.
    pub normals: Option<NormalEncoding>,
    /// Whether the kernel writes bent normals (a `VKAO_BENT_NORMALS` shader).
    pub bent_normals: bool,
    /// Background pixels return 1 at once (specialization constant 3); false only to
    /// measure what that saves.
    pub skip_empty: bool,
    /// Specialization constant 4, read only by the arithmetic probe.
    pub probe_class: u32,
}

impl KernelCode {
    /// The method's own kernel, reconstructing normals from depth.
    pub fn of(method: Method) -> Result<KernelCode> {
        Self::for_method(method, None, false)
    }

    /// The method's own kernel, reading normals of `encoding` from an image if the method
    /// uses normals at all (ssao does not: its kernel is the plain one), and writing bent
    /// normals if asked and the method has them (ssao does not).
    pub fn for_method(
        method: Method,
        encoding: Option<NormalEncoding>,
        bent_normals: bool,
    ) -> Result<KernelCode> {
        let spec = method.spec();
        let plain = spec.shader;
        let normals = encoding.filter(|_| spec.normals_shader.is_some());
        let spirv = match (normals, spec.normals_shader, spec.bent_normal_shaders) {
            (None, _, Some([own, _])) if bent_normals => own,
            (Some(_), _, Some([_, given])) if bent_normals => given,
            (Some(_), Some(given), _) => given,
            _ => plain,
        };
        Ok(KernelCode {
            spirv: Cow::Borrowed(spirv),
            normals,
            bent_normals: bent_normals && spec.bent_normal_shaders.is_some(),
            skip_empty: true,
            probe_class: 0,
        })
    }
}

/// One AO kernel, bound to its input and output images.
pub struct AoKernel {
    method: Method,
    tile: DepthTile,
    /// The normal image's encoding, for a kernel that reads one.
    normals: Option<NormalEncoding>,
    bent_normals: bool,
    kernel: ComputeKernel,
}

/// The views a kernel is bound to.
#[derive(Debug, Clone, Copy)]
pub struct KernelViews {
    /// Linear depth (R32F storage).
    pub linear_depth: vk::ImageView,
    /// The AO output ([`crate::chain::AO_FORMAT`] storage).
    pub output: vk::ImageView,
    /// The normal image (sampled), for a kernel that reads one.
    pub normals: Option<vk::ImageView>,
    /// The bent-normal image and the image of the normals they bend from (both
    /// [`BENT_NORMAL_FORMAT`] storage), for a kernel that writes bent normals.
    pub bent_normals: Option<[vk::ImageView; 2]>,
    /// The weight image ([`crate::chain::WEIGHT_FORMAT`] storage), for a method that
    /// writes weights ([`Method::writes_weight`]).
    pub weight: Option<vk::ImageView>,
}

/// The tracker ids of a kernel's images in one frame.
#[derive(Debug, Clone, Copy)]
pub struct KernelImages {
    /// Linear depth.
    pub linear_depth: ResourceId,
    /// The AO output.
    pub output: ResourceId,
    /// The normal image, for a kernel that reads one.
    pub normals: Option<ResourceId>,
    /// The bent-normal image and the normals' image, for a kernel that writes them.
    pub bent_normals: Option<[ResourceId; 2]>,
    /// The weight image, for a method that writes weights.
    pub weight: Option<ResourceId>,
}

impl AoKernel {
    /// The kernel running `code` in `method`'s slot, bound to `views` (linear depth R32F,
    /// the AO [`crate::chain::AO_FORMAT`], and the images the code reads or writes besides),
    /// shaped by `shape`.
    pub(crate) fn new(
        ctx: &Arc<Context>,
        method: Method,
        code: &KernelCode,
        tile: DepthTile,
        views: KernelViews,
        shape: KernelShape,
    ) -> Result<AoKernel> {
        let [group, apron, use_tile] = tile.specialization();
        let mut push_size = std::mem::size_of::<AoConstants>();
        let mut specialization = vec![
            (SPEC_TILE_GROUP, group),
            (SPEC_TILE_APRON, apron),
            (SPEC_USE_TILE, use_tile),
            (SPEC_SKIP_EMPTY, u32::from(code.skip_empty)),
            (SPEC_PROBE_CLASS, code.probe_class),
            (SPEC_ORTHOGRAPHIC, u32::from(shape.orthographic)),
            (SPEC_HALF_SLICES, u32::from(shape.half_slices)),
        ];
        if let Some(encoding) = code.normals {
            push_size = std::mem::size_of::<AoNormalConstants>();
            specialization.push((SPEC_NORMAL_ENCODING, encoding.specialization()));
        }
        // Measurement kernels in a weighted method's slot leave its binding unused.
        let layout = kernel_bindings(
            code.normals.is_some(),
            code.bent_normals,
            method.writes_weight(),
        );
        let (mut bindings, mut bound) = (Vec::new(), Vec::new());
        for (number, binding) in layout {
            let view = match binding {
                KernelBinding::LinearDepth => Some(views.linear_depth),
                KernelBinding::Output => Some(views.output),
                KernelBinding::Normals => views.normals,
                KernelBinding::BentNormals => views.bent_normals.map(|[bent, _]| bent),
                KernelBinding::BentBase => views.bent_normals.map(|[_, base]| base),
                KernelBinding::Weight => views.weight,
            };
            let view = view.ok_or_else(|| {
                Error::Invariant(format!(
                    "{}'s kernel was given no {binding:?} image",
                    method.name()
                ))
            })?;
            // ComputeKernel numbers its bindings by position.
            if number as usize != bindings.len() {
                return Err(Error::Invariant(format!(
                    "{}'s kernel has binding {number} where binding {} belongs",
                    method.name(),
                    bindings.len()
                )));
            }
            bindings.push(binding.descriptor());
            bound.push(view);
        }
        let kernel = ComputeKernel::new(
            ctx,
            &code.spirv,
            &bindings,
            push_size as u32,
            &specialization,
        )?;
        // SAFETY: the set is new and unused; the chain that owns the images drops this pass
        // before them.
        unsafe { kernel.bind_images(&bound) };
        Ok(AoKernel {
            method,
            tile,
            normals: code.normals,
            bent_normals: code.bent_normals,
            kernel,
        })
    }

    /// Whether the kernel reads a normal image.
    pub fn reads_normals(&self) -> bool {
        self.normals.is_some()
    }
}

/// How a kernel is specialised besides its tile and code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct KernelShape {
    /// For an orthographic projection.
    pub orthographic: bool,
    /// gtao's half slices ([`crate::settings::AoSettings::half_slices`]).
    pub half_slices: bool,
}

/// What one kernel dispatch takes besides its images.
#[derive(Debug, Clone, Copy)]
pub struct KernelParams {
    /// The push constants (`extent` is the images' size; `origin` is set from `region`).
    pub constants: AoConstants,
    /// The pixels whose AO is read afterwards (the view, and what a denoise's taps reach
    /// around it; the whole image where anything reads it all): the kernel runs over them
    /// and its workgroups' remainder alone; the rest of its images is undefined after it.
    pub region: vk::Rect2D,
    /// From the normal image's space to view space, read by a kernel that reads normals.
    pub normal_to_view: Mat3,
}

impl Pass for AoKernel {
    type Images = KernelImages;
    type Params = KernelParams;

    /// The normal image only if it reads one, the bent-normal images only if it writes
    /// them, the weight image only for a method that writes weights.
    fn uses(&self, images: &KernelImages) -> Vec<Use> {
        let mut uses = vec![
            Use::keep(images.linear_depth, Access::ComputeStorageRead),
            Use::overwrite(images.output, Access::ComputeStorageWrite),
        ];
        if let (true, Some(normals)) = (self.reads_normals(), images.normals) {
            uses.push(Use::keep(normals, Access::ComputeSampledRead));
        }
        if let (true, Some(bent)) = (self.bent_normals, images.bent_normals) {
            uses.extend(bent.map(|id| Use::overwrite(id, Access::ComputeStorageWrite)));
        }
        if let (true, Some(weight)) = (self.method.writes_weight(), images.weight) {
            uses.push(Use::overwrite(weight, Access::ComputeStorageWrite));
        }
        uses
    }

    unsafe fn dispatch(
        &self,
        cmd: vk::CommandBuffer,
        images: &KernelImages,
        params: &KernelParams,
    ) -> Result<()> {
        if self.reads_normals() && images.normals.is_none() {
            return Err(Error::Invariant(
                "a kernel reading normals was recorded without them".into(),
            ));
        }
        if self.bent_normals && images.bent_normals.is_none() {
            return Err(Error::Invariant(
                "a kernel writing bent normals was recorded without their image".into(),
            ));
        }
        if self.method.writes_weight() && images.weight.is_none() {
            return Err(Error::Invariant(
                "gtao's kernel was recorded without its weight image".into(),
            ));
        }
        let region = params.region;
        let constants = AoConstants {
            origin: [region.offset.x, region.offset.y],
            ..params.constants
        };
        let groups = self.tile.groups(region.extent);
        let normal_to_view = params.normal_to_view;
        // SAFETY: per the trait's contract; the push constants are the block the kernel's
        // SPIR-V declares (checked at creation).
        unsafe {
            if self.reads_normals() {
                let columns = normal_to_view.to_cols_array_2d();
                let with_normals = AoNormalConstants {
                    base: constants,
                    normal_to_view: columns.map(|[x, y, z]| [x, y, z, 0.0]),
                };
                self.kernel.dispatch(cmd, &with_normals, groups)
            } else {
                self.kernel.dispatch(cmd, &constants, groups)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::view::{Camera, Far, Projection};
    use glam::DVec3;
    use std::mem::offset_of;

    #[test]
    fn push_constant_layout_matches_the_std430_block() {
        assert_eq!(std::mem::size_of::<AoConstants>(), 80);
        assert_eq!(offset_of!(AoConstants, frustum), 8);
        assert_eq!(offset_of!(AoConstants, radius), 24);
        assert_eq!(offset_of!(AoConstants, samples), 28);
        assert_eq!(offset_of!(AoConstants, directions), 32);
        assert_eq!(offset_of!(AoConstants, steps), 36);
        assert_eq!(offset_of!(AoConstants, max_radius_px), 40);
        assert_eq!(offset_of!(AoConstants, thickness), 44);
        assert_eq!(offset_of!(AoConstants, sin_bias), 48);
        assert_eq!(offset_of!(AoConstants, rotation_noise), 52);
        assert_eq!(offset_of!(AoConstants, jitter_noise), 56);
        assert_eq!(offset_of!(AoConstants, depth_error_sq), 60);
        assert_eq!(offset_of!(AoConstants, depth_error_lin), 64);
        assert_eq!(offset_of!(AoConstants, depth_error_const), 68);
        assert_eq!(offset_of!(AoConstants, origin), 72);
        assert_eq!(offset_of!(AoNormalConstants, normal_to_view), 80);
        assert_eq!(std::mem::size_of::<AoNormalConstants>(), 128);
    }

    fn frame() -> FrameSettings {
        let camera = Camera::new(DVec3::ZERO, DVec3::NEG_Z, DVec3::Y);
        let projection = Projection {
            fov_y_degrees: 60.0,
            near: 0.1,
            far: Far::Infinite,
            reverse_z: true,
        };
        FrameSettings::new(64, 40, camera, projection)
    }

    #[test]
    fn thickness_is_scaled_by_the_radius_and_the_methods_slab_and_infinite_is_zero() {
        let mut ao = AoSettings {
            radius: 2.0,
            thickness: Some(0.5),
            ..AoSettings::default()
        };
        // R 2, a slab of 0.5 R: gtao's is 1, hbao's twice that.
        assert_eq!(
            AoConstants::for_frame(&ao, Method::Gtao, &frame()).thickness,
            1.0
        );
        assert_eq!(
            AoConstants::for_frame(&ao, Method::Hbao, &frame()).thickness,
            2.0
        );
        ao.thickness = None;
        assert_eq!(
            AoConstants::for_frame(&ao, Method::Hbao, &frame()).thickness,
            0.0
        );
        assert_eq!(
            AoConstants::for_frame(&ao, Method::Gtao, &frame()).directions,
            1
        );
        assert_eq!(
            AoConstants::for_frame(&ao, Method::Hbao, &frame()).directions,
            4
        );
    }
}
