//! One file per pass. Each is a [`Pass`]: it states what it reads and writes (as
//! barrier-tracker accesses) and records its dispatch into a command buffer it is given.

pub mod ao_bindings;
pub mod ao_kernel;
pub mod blur;
pub mod controls;
pub mod denoise;
pub mod downsample;
pub mod linear_depth;
pub mod output;
pub mod temporal;
pub mod tile;
pub mod upsample;

use ash::vk;

use crate::error::Result;
use crate::pass_id::{PassId, PassRecorder};
use crate::vk::recorder::{check, Use};
use crate::vk::BarrierTracker;

/// How a depth-aware filter (the separable blur, the one-pass denoise, the accumulating
/// denoise) is built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FilterOptions {
    /// Each workgroup loads its pixels and their reach into shared memory first (for GPUs);
    /// otherwise every tap reads the images (faster on CPU devices; the same result).
    pub shared_span: bool,
    /// Its last pass applies the artistic controls to its result.
    pub controls: bool,
}

/// A compute pass: the images one recording reads and writes, what else it takes (its
/// constants and size), and its dispatch. The chain declares each pass where it records it
/// (`kernel.run(rec, PassId::Kernel(method), &images, &params)`), and the barriers before it
/// come from [`Pass::uses`], so a pass cannot touch an image it did not declare.
pub trait Pass {
    /// The tracker ids of the images one recording uses.
    type Images;
    /// What one recording takes besides its images: push constants and sizes.
    type Params;

    /// How the pass uses each of `images`.
    fn uses(&self, images: &Self::Images) -> Vec<Use>;

    /// Records the dispatch alone (the barriers are recorded and checked before it).
    ///
    /// # Safety
    /// `cmd` is recording on the pass's device, outside a render pass; `images` track the
    /// images the pass was created with, of the size `params` state, alive until the work
    /// has finished.
    unsafe fn dispatch(
        &self,
        cmd: vk::CommandBuffer,
        images: &Self::Images,
        params: &Self::Params,
    ) -> Result<()>;

    /// Records the dispatch after checking [`Pass::uses`] against the tracker
    /// ([`crate::Error::Hazard`] if an image was not made ready for its use).
    ///
    /// # Safety
    /// As for [`Pass::dispatch`].
    unsafe fn record(
        &self,
        cmd: vk::CommandBuffer,
        tracker: &mut BarrierTracker,
        images: &Self::Images,
        params: &Self::Params,
    ) -> Result<()> {
        check(tracker, &self.uses(images))?;
        // SAFETY: per the function's contract.
        unsafe { self.dispatch(cmd, images, params) }
    }

    /// The pass timed as `id`: its barriers, then its checked dispatch.
    ///
    /// # Safety
    /// As for [`Pass::dispatch`], with `rec` recording on the pass's device.
    unsafe fn run(
        &self,
        rec: &mut PassRecorder,
        id: PassId,
        images: &Self::Images,
        params: &Self::Params,
    ) -> Result<()> {
        let uses = self.uses(images);
        // SAFETY: per the function's contract.
        unsafe {
            rec.pass(id, &uses, |cmd, tracker| {
                check(tracker, &uses)?;
                self.dispatch(cmd, images, params)
            })
        }
    }
}
