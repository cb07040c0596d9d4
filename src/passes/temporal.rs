//! Temporal accumulation: each frame's AO averaged with the reprojected history of earlier
//! frames, up to a number of frames per pixel, with a disocclusion test on depth
//! (`glsl/accumulate.glsl` has the rules). It runs as a pass of its own
//! (`glsl/temporal.comp`, in place on the kernel's AO: before the separable blur, at half
//! resolution, or without a blur) or inside the one-pass denoise (`glsl/denoise.comp` built
//! with `VKAO_TEMPORAL`, from the kernel's noisy AO into the AO image), where it costs no
//! dispatch of its own.
//!
//! One history per method: two storage buffers of a vec4 a pixel (accumulated k_A, its
//! count, the pixel's linear depth, and for gtao the mean weight; a background pixel
//! writes only its depth, 0, which no surface matches) that the frames use in turn, one
//! read and the other written, with a kernel bound each way. Its uses
//! ([`Pass::uses`]): linear depth read as [`Access::ComputeStorageRead`]; in place,
//! the AO image read and written as [`Access::ComputeStorageReadWrite`]; in the denoise, the
//! noisy AO (for gtao the weight image instead) read and the AO image overwritten as
//! [`Access::ComputeStorageWrite`]; the previous history read and the next overwritten
//! (buffers: the layout is no matter); in place for gtao, the weight image read too.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::{FilterOptions, Pass};
use crate::error::{Error, Result};
use crate::passes::controls::ControlValues;
use crate::passes::denoise::denoise_groups;
use crate::shader_constants::{SPEC_CONTROLS, SPEC_ORTHOGRAPHIC, SPEC_SHARED_SPAN, TEMPORAL_GROUP};
use crate::shaders;
use crate::view::Frustum;
use crate::vk::pipeline::{group_count, Binding, Bound, ComputeKernel};
use crate::vk::recorder::Use;
use crate::vk::{Access, BarrierTracker, Buffer, Context, ResourceId, TexelView};

/// Bytes of history a pixel: a vec4 (k_A, count, depth, weight). An 8-byte packing (k_A
/// as a 16-bit unorm with the weight as a half float, the count in the depth's low
/// mantissa bits) was measured no faster on lavapipe: +15% and +21% of the kernel against
/// +17% twice, in alternating runs (docs/optimisation-log.md, "What the move into the
/// denoise changed in cost").
pub const HISTORY_TEXEL_BYTES: u64 = 16;

/// The history's texels as the kernels read them: read through a uniform texel buffer
/// (`texelFetch`, which CPU devices gather a vector of lanes at a time; a storage buffer's
/// reads at per-lane addresses cost lavapipe a loop over the lanes, three quarters of the
/// pass), written as a storage buffer (one store a pixel).
const HISTORY_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;

/// Push constants of both kernels (`glsl/accumulate.glsl`'s std430 push block; the pass in
/// place reads the accumulation's part only).
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct TemporalConstants {
    /// From this frame's view space to the previous frame's: the three rows of its affine
    /// part ([`crate::view::CameraMotion::affine_rows`]).
    pub previous_from_current: [[f32; 4]; 3],
    /// Image size.
    pub extent: [u32; 2],
    /// This frame's projection terms without its jitter ([`crate::view::CameraMotion`]).
    pub frustum: Frustum,
    /// The previous frame's, without its jitter.
    pub previous_frustum: Frustum,
    /// With motion vectors: what turns a texel's xy into pixels.
    pub motion_scale: [f32; 2],
    /// The most frames a pixel averages.
    pub max_frames: f32,
    /// 0 to ignore the history (first frame, reset).
    pub history_valid: u32,
    /// The denoise's: the AO radius (world units).
    pub world_radius: f32,
    /// The denoise's: the depth term's sharpness.
    pub sharpness: f32,
    /// The artistic controls, applied by the denoise built with them.
    pub controls: ControlValues,
}

/// Where the accumulation runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Accumulation {
    /// A pass of its own, in place on the kernel's AO.
    InPlace,
    /// Inside the one-pass denoise, from the kernel's noisy AO into `output`, built with
    /// `options` as the one-pass denoise is.
    InDenoise {
        /// The AO image the denoise writes.
        output: vk::ImageView,
        /// How the denoise is built.
        options: FilterOptions,
    },
}

/// The views an accumulation is bound to.
#[derive(Debug, Clone, Copy)]
pub struct TemporalViews {
    /// Linear depth (R32F).
    pub linear_depth: vk::ImageView,
    /// The kernel's AO: accumulated in place, or the denoise's input.
    pub ao: vk::ImageView,
    /// gtao's k_A with its weight, to weight frames by (and, in the denoise, taps).
    pub weight: Option<vk::ImageView>,
    /// The host's motion vectors (a sampled view), to reproject through instead of the
    /// camera's motion.
    pub motion_vectors: Option<vk::ImageView>,
}

/// One method's history and the accumulation kernels bound to it.
pub struct TemporalPass {
    // The kernels hold descriptors of the images: declared first, dropped first.
    /// `kernels[p]` reads `history[p]` and writes `history[1 - p]`.
    kernels: [ComputeKernel; 2],
    /// Whether it reprojects through motion vectors instead of the camera.
    motion_vectors: bool,
    /// Whether it weights frames by the weight image (gtao's).
    weighted: bool,
    /// Whether it runs inside the denoise, and if so with which options.
    in_denoise: Option<FilterOptions>,
    /// The history buffers' texel views, through which the kernels read them (declared
    /// before the buffers: dropped first).
    _history_views: [TexelView; 2],
    history: [Buffer; 2],
    /// Whether each history buffer has been written.
    written: [bool; 2],
}

/// The tracker ids of one frame's accumulation.
#[derive(Debug, Clone, Copy)]
pub struct TemporalImages {
    /// Linear depth.
    pub linear_depth: ResourceId,
    /// The kernel's AO: accumulated in place, or the denoise's input.
    pub ao: ResourceId,
    /// In the denoise: the AO image written.
    pub denoised: Option<ResourceId>,
    /// The history read this frame.
    pub history_in: ResourceId,
    /// The history written this frame.
    pub history_out: ResourceId,
    /// The host's motion vectors, for a pass that reads them.
    pub motion_vectors: Option<ResourceId>,
    /// The weight image, for a weighted pass.
    pub weight: Option<ResourceId>,
}

impl TemporalPass {
    /// The history buffers for `extent` and the kernels bound to `views`, for an orthographic
    /// projection if `orthographic`, running `accumulation` (in place or inside the
    /// denoise), reprojecting through the motion vectors when the views have them, else
    /// through the camera's motion, and weighting frames by the weight image when given.
    pub fn new(
        ctx: &Arc<Context>,
        extent: vk::Extent2D,
        views: TemporalViews,
        orthographic: bool,
        accumulation: Accumulation,
    ) -> Result<TemporalPass> {
        let pixels = u64::from(extent.width) * u64::from(extent.height);
        let max_texels = ctx.info().max_texel_buffer_elements;
        if pixels > u64::from(max_texels) {
            return Err(Error::invalid(
                "temporal_frames",
                format!(
                    "temporal accumulation at {} x {} reads a history of {pixels} texels; \
                     this device's texel buffers hold at most {max_texels}",
                    extent.width, extent.height
                ),
            ));
        }
        let history_buffer = |name| {
            Buffer::new(
                ctx,
                name,
                pixels * HISTORY_TEXEL_BYTES,
                vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::UNIFORM_TEXEL_BUFFER,
                MemoryLocation::GpuOnly,
            )
        };
        let history = [
            history_buffer("ao history 0")?,
            history_buffer("ao history 1")?,
        ];
        let history_view = |i: usize| TexelView::new(ctx, &history[i], HISTORY_FORMAT);
        let history_views = [history_view(0)?, history_view(1)?];
        let (vectors, weighted) = (views.motion_vectors.is_some(), views.weight.is_some());
        let in_denoise = match accumulation {
            Accumulation::InPlace => None,
            Accumulation::InDenoise { options, .. } => Some(options),
        };
        let spirv = match (in_denoise.is_some(), vectors, weighted) {
            (false, false, false) => shaders::TEMPORAL_COMP,
            (false, true, false) => shaders::TEMPORAL_COMP_MOTION_VECTORS,
            (false, false, true) => shaders::TEMPORAL_COMP_WEIGHTED,
            (false, true, true) => shaders::TEMPORAL_COMP_MOTION_VECTORS_WEIGHTED,
            (true, false, false) => shaders::DENOISE_COMP_TEMPORAL,
            (true, true, false) => shaders::DENOISE_COMP_TEMPORAL_MOTION_VECTORS,
            (true, false, true) => shaders::DENOISE_COMP_TEMPORAL_WEIGHTED,
            (true, true, true) => shaders::DENOISE_COMP_TEMPORAL_MOTION_VECTORS_WEIGHTED,
        };
        // Both shaders bind the images, then the weight image, the history (read, written)
        // and the motion vectors.
        let mut images = vec![views.linear_depth, views.ao];
        if let Accumulation::InDenoise { output, .. } = accumulation {
            images.push(output);
        }
        images.extend(views.weight);
        let mut bindings = vec![Binding::StorageImage; images.len()];
        bindings.extend([Binding::TexelBuffer, Binding::StorageBuffer]);
        bindings.extend(views.motion_vectors.map(|_| Binding::SampledImage));
        let mut specialization = vec![(SPEC_ORTHOGRAPHIC, u32::from(orthographic))];
        if let Some(options) = in_denoise {
            specialization.push((SPEC_SHARED_SPAN, u32::from(options.shared_span)));
            specialization.push((SPEC_CONTROLS, u32::from(options.controls)));
        }
        let kernel = |from: usize| -> Result<ComputeKernel> {
            let kernel = ComputeKernel::new(
                ctx,
                spirv,
                &bindings,
                std::mem::size_of::<TemporalConstants>() as u32,
                &specialization,
            )?;
            let mut bound: Vec<Bound> = images.iter().map(|&v| Bound::Image(v)).collect();
            bound.push(Bound::TexelBuffer(history_views[from].raw));
            bound.push(Bound::Buffer(history[1 - from].raw));
            bound.extend(views.motion_vectors.map(Bound::Image));
            // SAFETY: the set is new and unused; the history buffers live as long as the
            // pass, which its owner drops before the images.
            unsafe { kernel.bind(&bound) };
            Ok(kernel)
        };
        Ok(TemporalPass {
            kernels: [kernel(0)?, kernel(1)?],
            motion_vectors: vectors,
            weighted,
            in_denoise,
            _history_views: history_views,
            history,
            written: [false; 2],
        })
    }

    /// Tracks the frame's two history buffers: `parity` is the one read this frame.
    pub fn track(&self, tracker: &mut BarrierTracker, parity: usize) -> (ResourceId, ResourceId) {
        // A buffer written by an earlier frame's accumulation (in an earlier command buffer,
        // possibly still running: its barrier here waits for it in submission order) was last
        // a storage write; one never written may still have been read (the accumulation
        // reads its history whether or not it holds one), so a write waits for that read.
        let last = |i: usize| {
            if self.written[i] {
                Access::ComputeStorageWrite
            } else {
                Access::ComputeStorageRead
            }
        };
        let read = tracker.track_buffer("ao history", self.history[parity].raw, last(parity));
        let next = last(1 - parity);
        let write = tracker.track_buffer("ao history", self.history[1 - parity].raw, next);
        (read, write)
    }

    /// Records that history buffer `i` has been written (by a frame just recorded).
    pub fn mark_written(&mut self, i: usize) {
        self.written[i] = true;
    }
}

/// What one frame's accumulation takes besides its images.
#[derive(Debug, Clone, Copy)]
pub struct TemporalParams {
    /// The history read this frame (the other is written).
    pub parity: usize,
    /// The push constants.
    pub constants: TemporalConstants,
}

impl Pass for TemporalPass {
    type Images = TemporalImages;
    type Params = TemporalParams;

    /// In place, the AO read and written (and the weight image read); in the denoise, the
    /// noisy AO read (for a weighted pass the weight image instead, as the one-pass denoise
    /// does) and the AO image overwritten.
    fn uses(&self, images: &TemporalImages) -> Vec<Use> {
        let mut uses = vec![Use::keep(images.linear_depth, Access::ComputeStorageRead)];
        match images.denoised {
            None => {
                uses.push(Use::keep(images.ao, Access::ComputeStorageReadWrite));
                uses.extend(
                    images
                        .weight
                        .map(|weight| Use::keep(weight, Access::ComputeStorageRead)),
                );
            }
            Some(output) => {
                let values = images.weight.unwrap_or(images.ao);
                uses.push(Use::keep(values, Access::ComputeStorageRead));
                uses.push(Use::overwrite(output, Access::ComputeStorageWrite));
            }
        }
        uses.push(Use::keep(images.history_in, Access::ComputeSampledRead));
        uses.push(Use::overwrite(
            images.history_out,
            Access::ComputeStorageWrite,
        ));
        if let Some(vectors) = images.motion_vectors {
            uses.push(Use::keep(vectors, Access::ComputeSampledRead));
        }
        uses
    }

    unsafe fn dispatch(
        &self,
        cmd: vk::CommandBuffer,
        images: &TemporalImages,
        params: &TemporalParams,
    ) -> Result<()> {
        if self.motion_vectors != images.motion_vectors.is_some()
            || self.weighted != images.weight.is_some()
            || self.in_denoise.is_some() != images.denoised.is_some()
        {
            return Err(Error::Invariant(
                "the accumulation's images do not match its kernel".into(),
            ));
        }
        let constants = &params.constants;
        let extent = vk::Extent2D {
            width: constants.extent[0],
            height: constants.extent[1],
        };
        let groups = match self.in_denoise {
            None => group_count(extent, TEMPORAL_GROUP),
            Some(_) => denoise_groups(extent),
        };
        let kernel = &self.kernels[params.parity];
        // SAFETY: per the trait's contract.
        unsafe { kernel.dispatch(cmd, constants, groups) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn push_constants_are_the_shader_block() {
        // The most push-constant bytes every device has.
        assert_eq!(std::mem::size_of::<TemporalConstants>(), 128);
        assert_eq!(std::mem::offset_of!(TemporalConstants, extent), 48);
        assert_eq!(std::mem::offset_of!(TemporalConstants, frustum), 56);
        assert_eq!(
            std::mem::offset_of!(TemporalConstants, previous_frustum),
            72
        );
        assert_eq!(std::mem::offset_of!(TemporalConstants, motion_scale), 88);
        assert_eq!(std::mem::offset_of!(TemporalConstants, history_valid), 100);
        assert_eq!(std::mem::offset_of!(TemporalConstants, controls), 112);
    }
}
