//! Temporal accumulation (`glsl/temporal.comp`): each frame's AO averaged with the
//! reprojected history of earlier frames, up to a number of frames per pixel, with a
//! disocclusion test on depth; see the shader for the rules.
//!
//! One history per method: two storage buffers of a vec4 a pixel (accumulated k_A, its
//! count, the pixel's linear depth) that the frames use in turn, one read and the other
//! written, with a kernel bound each way. Its uses ([`TemporalPass::uses`]): linear depth read as
//! [`Access::ComputeStorageRead`], the AO image read and written as
//! [`Access::ComputeStorageReadWrite`], the previous history read and the next overwritten
//! (buffers: the layout is no matter); for a weighted pass (gtao's), the weight image read
//! as [`Access::ComputeStorageRead`] too.

use std::sync::Arc;

use ash::vk;
use glam::Mat4;
use gpu_allocator::MemoryLocation;

use crate::error::Result;
use crate::shader_constants::TEMPORAL_GROUP;
use crate::vk::pipeline::Bound;
use crate::vk::pipeline::{group_count, Binding, ComputeKernel};
use crate::vk::recorder::{check, Use};
use crate::vk::{shaders, Access, BarrierTracker, Buffer, Context, ResourceId};

/// The bindings every pass has; the weight image and the motion vectors follow, each only
/// where the pass has them.
const BINDINGS: [Binding; 4] = [
    Binding::StorageImage,
    Binding::StorageImage,
    Binding::StorageBuffer,
    Binding::StorageBuffer,
];

/// Bytes of history a pixel: a vec4.
const HISTORY_TEXEL_BYTES: u64 = 16;

/// The default relative depth tolerance of the disocclusion test: a reprojected point within
/// 2% of the depth the history holds is the same surface.
pub const DEPTH_TOLERANCE: f32 = 0.02;

/// Push constants of `glsl/temporal.comp` (std430 push block).
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct TemporalConstants {
    /// From this frame's view space to the previous frame's, column-major.
    pub previous_from_current: [[f32; 4]; 4],
    /// Image size.
    pub extent: [u32; 2],
    /// This frame's projection scales.
    pub proj_scale: [f32; 2],
    /// The previous frame's projection scales.
    pub previous_proj_scale: [f32; 2],
    /// With motion vectors: what turns a texel's xy into pixels.
    pub motion_scale: [f32; 2],
    /// The most frames a pixel averages.
    pub max_frames: f32,
    /// 0 to ignore the history (first frame, reset).
    pub history_valid: u32,
    /// Relative depth tolerance of the disocclusion test.
    pub depth_tolerance: f32,
}

/// What one frame's accumulation needs to know about the camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraMotion {
    /// From this frame's view space to the previous frame's (the identity for a still
    /// camera).
    pub previous_from_current: Mat4,
    /// The previous frame's projection scales (this frame's, if the projection is the same).
    pub previous_proj_scale: [f32; 2],
    /// For a pass reading motion vectors instead: what turns a texel's xy into pixels.
    pub motion_scale: [f32; 2],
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
    history: [Buffer; 2],
    /// Whether each history buffer has been written.
    written: [bool; 2],
    orthographic: bool,
}

/// The tracker ids of one frame's accumulation.
#[derive(Debug, Clone, Copy)]
pub struct TemporalImages {
    /// Linear depth.
    pub linear_depth: ResourceId,
    /// The AO image, accumulated in place.
    pub ao: ResourceId,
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
    /// The history buffers for `extent` and the kernels for `(linear depth, AO, weight)`
    /// views, for an orthographic projection if `orthographic`, reprojecting through
    /// `motion_vectors` (a sampled view) when given, else through the camera's motion, and
    /// weighting frames by the weight image when given.
    pub fn new(
        ctx: &Arc<Context>,
        extent: vk::Extent2D,
        (linear_depth, ao, weight): (vk::ImageView, vk::ImageView, Option<vk::ImageView>),
        orthographic: bool,
        motion_vectors: Option<vk::ImageView>,
    ) -> Result<TemporalPass> {
        let bytes = u64::from(extent.width) * u64::from(extent.height) * HISTORY_TEXEL_BYTES;
        let history_buffer = |name| {
            Buffer::new(
                ctx,
                name,
                bytes,
                vk::BufferUsageFlags::STORAGE_BUFFER,
                MemoryLocation::GpuOnly,
            )
        };
        let history = [
            history_buffer("ao history 0")?,
            history_buffer("ao history 1")?,
        ];
        let spirv = match (motion_vectors.is_some(), weight.is_some()) {
            (false, false) => shaders::TEMPORAL_COMP,
            (true, false) => shaders::TEMPORAL_COMP_MOTION_VECTORS,
            (false, true) => shaders::TEMPORAL_COMP_WEIGHTED,
            (true, true) => shaders::TEMPORAL_COMP_MOTION_VECTORS_WEIGHTED,
        };
        let mut bindings = BINDINGS.to_vec();
        bindings.extend(weight.map(|_| Binding::StorageImage));
        bindings.extend(motion_vectors.map(|_| Binding::SampledImage));
        let kernel = |from: usize| -> Result<ComputeKernel> {
            let kernel = ComputeKernel::new(
                ctx,
                spirv,
                &bindings,
                std::mem::size_of::<TemporalConstants>() as u32,
                &[(
                    crate::shader_constants::SPEC_ORTHOGRAPHIC,
                    u32::from(orthographic),
                )],
            )?;
            let mut bound = vec![
                Bound::Image(linear_depth),
                Bound::Image(ao),
                Bound::Buffer(history[from].raw),
                Bound::Buffer(history[1 - from].raw),
            ];
            bound.extend(weight.map(Bound::Image));
            bound.extend(motion_vectors.map(Bound::Image));
            // SAFETY: the set is new and unused; the history buffers live as long as the
            // pass, which its owner drops before the images.
            unsafe { kernel.bind(&bound) };
            Ok(kernel)
        };
        Ok(TemporalPass {
            kernels: [kernel(0)?, kernel(1)?],
            motion_vectors: motion_vectors.is_some(),
            weighted: weight.is_some(),
            history,
            written: [false; 2],
            orthographic,
        })
    }

    /// Whether the kernels are specialised for an orthographic projection.
    pub fn orthographic(&self) -> bool {
        self.orthographic
    }

    /// Tracks the frame's two history buffers: `parity` is the one read this frame.
    pub fn track(&self, tracker: &mut BarrierTracker, parity: usize) -> (ResourceId, ResourceId) {
        // A buffer written by an earlier frame's accumulation (in an earlier command buffer:
        // the owner's contract has it finished, and its barrier here waits for it in
        // submission order) was last a storage write; one never written has no access.
        let last = |i: usize| {
            if self.written[i] {
                Access::ComputeStorageWrite
            } else {
                Access::Nothing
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

    /// Whether the pass reprojects through motion vectors.
    pub fn reads_motion_vectors(&self) -> bool {
        self.motion_vectors
    }

    /// How one frame's accumulation uses its images.
    pub fn uses(images: &TemporalImages) -> Vec<Use> {
        let mut uses = vec![
            Use::keep(images.linear_depth, Access::ComputeStorageRead),
            Use::keep(images.ao, Access::ComputeStorageReadWrite),
            Use::keep(images.history_in, Access::ComputeStorageRead),
            Use::overwrite(images.history_out, Access::ComputeStorageWrite),
        ];
        if let Some(vectors) = images.motion_vectors {
            uses.push(Use::keep(vectors, Access::ComputeSampledRead));
        }
        if let Some(weight) = images.weight {
            uses.push(Use::keep(weight, Access::ComputeStorageRead));
        }
        uses
    }

    /// Records the accumulation reading history `parity` after checking [`Self::uses`].
    ///
    /// # Safety
    /// `cmd` is recording on this device; the ids track this pass's images and the views it
    /// was bound to, of `constants.extent`.
    pub unsafe fn record(
        &self,
        cmd: vk::CommandBuffer,
        tracker: &mut BarrierTracker,
        images: &TemporalImages,
        parity: usize,
        constants: &TemporalConstants,
    ) -> Result<()> {
        if self.motion_vectors != images.motion_vectors.is_some()
            || self.weighted != images.weight.is_some()
        {
            return Err(crate::error::Error::Invariant(
                "the accumulation's motion vectors or weights do not match its kernel".into(),
            ));
        }
        check(tracker, &Self::uses(images))?;
        let extent = vk::Extent2D {
            width: constants.extent[0],
            height: constants.extent[1],
        };
        // SAFETY: per the function's contract; the accesses were checked above.
        unsafe {
            self.kernels[parity].dispatch(cmd, constants, group_count(extent, TEMPORAL_GROUP))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn push_constants_are_the_shader_block() {
        assert_eq!(std::mem::size_of::<TemporalConstants>(), 108);
        assert_eq!(std::mem::offset_of!(TemporalConstants, extent), 64);
        assert_eq!(std::mem::offset_of!(TemporalConstants, motion_scale), 88);
        assert_eq!(
            std::mem::offset_of!(TemporalConstants, depth_tolerance),
            104
        );
    }
}
