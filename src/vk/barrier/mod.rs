//! Barriers from declared accesses, batched into one `vkCmdPipelineBarrier2` per pass
//! boundary, and a tracker that refuses an access it was not told about.
//!
//! Each pass states, for every resource it touches, one [`Access`]. Before the pass, the frame
//! calls [`BarrierTracker::transition`] for each, then [`BarrierTracker::record`] once; the pass
//! then calls [`BarrierTracker::use_as`] as it records, which fails with
//! [`Error::Hazard`] when the resource was not made ready for exactly that access since its last
//! write. The validation layer misses some of these hazards (two dispatches writing one storage
//! image, a wrong depth-to-compute barrier under dynamic rendering), so this check runs in
//! every build: it costs a few comparisons per pass.

pub mod legacy_sync;

use ash::vk;

use super::Context;
use crate::error::{Error, Result};

/// How a pass touches a resource.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    /// No access yet; the contents are undefined.
    Nothing,
    /// Written (and tested) as the depth attachment of a rendering pass.
    DepthAttachmentWrite,
    /// Written as a colour attachment of a rendering pass.
    ColorAttachmentWrite,
    /// Read as a sampled image by a compute shader.
    ComputeSampledRead,
    /// Read as a storage image or buffer by a compute shader.
    ComputeStorageRead,
    /// Written as a storage image or buffer by a compute shader.
    ComputeStorageWrite,
    /// Read and written as a storage image by a compute shader (a read-modify-write).
    ComputeStorageReadWrite,
    /// Read by vertex input (vertex or index buffer).
    VertexInputRead,
    /// Source of a copy.
    TransferRead,
    /// Destination of a copy or clear.
    TransferWrite,
    /// Read by the host after the GPU work completed.
    HostRead,
    /// Whatever a host engine says it did last (or will do next) with its own image.
    External(AccessInfo),
    /// Whatever earlier frames, recorded into command buffers submitted before this one to
    /// the same queue and possibly still running, did with one of vkao's intermediates
    /// (compute and transfer reads and writes); its contents are not kept. The first use
    /// in a frame waits for them, so that one object serves several frames in flight.
    EarlierFrames,
}

/// The sync2 terms of an access.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AccessInfo {
    /// Pipeline stages that perform the access.
    pub stage: vk::PipelineStageFlags2,
    /// Memory access types of the access.
    pub access: vk::AccessFlags2,
    /// Image layout during the access (ignored for buffers).
    pub layout: vk::ImageLayout,
    /// Whether the access writes: a write must be made available before the next access.
    pub writes: bool,
}

/// The access flags that write.
const WRITE_ACCESS: vk::AccessFlags2 = vk::AccessFlags2::from_raw(
    vk::AccessFlags2::SHADER_WRITE.as_raw()
        | vk::AccessFlags2::SHADER_STORAGE_WRITE.as_raw()
        | vk::AccessFlags2::COLOR_ATTACHMENT_WRITE.as_raw()
        | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw()
        | vk::AccessFlags2::TRANSFER_WRITE.as_raw()
        | vk::AccessFlags2::HOST_WRITE.as_raw()
        | vk::AccessFlags2::MEMORY_WRITE.as_raw(),
);

impl Access {
    /// A host engine's access: `writes` follows from the access flags.
    pub fn external(
        stage: vk::PipelineStageFlags2,
        access: vk::AccessFlags2,
        layout: vk::ImageLayout,
    ) -> Access {
        Access::External(AccessInfo {
            stage,
            access,
            layout,
            writes: access.intersects(WRITE_ACCESS),
        })
    }

    /// Whether a barrier whose source is this access orders `other` before what follows it:
    /// its stages hold `other`'s, and its access flags `other`'s writes (what the tests of
    /// [`Access::EarlierFrames`] check).
    #[cfg(test)]
    fn covers(self, other: Access) -> bool {
        let (mine, theirs) = (self.info(), other.info());
        mine.stage.contains(theirs.stage) && mine.access.contains(theirs.access & WRITE_ACCESS)
    }

    /// The layout the access needs on a device with (`synchronization2`) or without
    /// synchronization2 ([`legacy_sync::layout`]).
    pub fn layout_on(self, synchronization2: bool) -> vk::ImageLayout {
        let layout = self.info().layout;
        if synchronization2 {
            layout
        } else {
            legacy_sync::layout(layout)
        }
    }

    /// The sync2 terms of the access.
    pub fn info(self) -> AccessInfo {
        if let Access::External(info) = self {
            return info;
        }
        use vk::AccessFlags2 as A;
        use vk::ImageLayout as L;
        use vk::PipelineStageFlags2 as S;
        let (stage, access, layout, writes) = match self {
            Access::Nothing => (S::NONE, A::NONE, L::UNDEFINED, false),
            Access::DepthAttachmentWrite => (
                S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS,
                A::DEPTH_STENCIL_ATTACHMENT_READ | A::DEPTH_STENCIL_ATTACHMENT_WRITE,
                L::DEPTH_ATTACHMENT_OPTIMAL,
                true,
            ),
            Access::ColorAttachmentWrite => (
                S::COLOR_ATTACHMENT_OUTPUT,
                A::COLOR_ATTACHMENT_WRITE,
                L::COLOR_ATTACHMENT_OPTIMAL,
                true,
            ),
            Access::ComputeSampledRead => (
                S::COMPUTE_SHADER,
                A::SHADER_SAMPLED_READ,
                L::READ_ONLY_OPTIMAL,
                false,
            ),
            Access::ComputeStorageRead => {
                (S::COMPUTE_SHADER, A::SHADER_STORAGE_READ, L::GENERAL, false)
            }
            Access::ComputeStorageWrite => {
                (S::COMPUTE_SHADER, A::SHADER_STORAGE_WRITE, L::GENERAL, true)
            }
            Access::ComputeStorageReadWrite => (
                S::COMPUTE_SHADER,
                A::SHADER_STORAGE_READ | A::SHADER_STORAGE_WRITE,
                L::GENERAL,
                true,
            ),
            Access::VertexInputRead => (
                S::VERTEX_INPUT,
                A::VERTEX_ATTRIBUTE_READ | A::INDEX_READ,
                L::UNDEFINED,
                false,
            ),
            // ALL_TRANSFER, not COPY: clears are transfer writes of the CLEAR stage.
            Access::TransferRead => (
                S::ALL_TRANSFER,
                A::TRANSFER_READ,
                L::TRANSFER_SRC_OPTIMAL,
                false,
            ),
            Access::TransferWrite => (
                S::ALL_TRANSFER,
                A::TRANSFER_WRITE,
                L::TRANSFER_DST_OPTIMAL,
                true,
            ),
            Access::HostRead => (S::HOST, A::HOST_READ, L::GENERAL, false),
            // Write access only: a write-after-read needs the stages alone.
            Access::EarlierFrames => (
                S::COMPUTE_SHADER | S::ALL_TRANSFER,
                A::SHADER_STORAGE_WRITE | A::TRANSFER_WRITE,
                L::UNDEFINED,
                true,
            ),
            Access::External(info) => (info.stage, info.access, info.layout, info.writes),
        };
        AccessInfo {
            stage,
            access,
            layout,
            writes,
        }
    }
}

/// A resource the tracker manages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ResourceId(usize);

#[derive(Debug, Clone, Copy)]
enum Handle {
    /// An image's aspects of one array layer.
    Image(vk::Image, vk::ImageAspectFlags, u32),
    Buffer(vk::Buffer),
}

#[derive(Debug)]
struct Tracked {
    name: String,
    handle: Handle,
    /// What the resource was last made ready for.
    ready_for: Access,
    /// Accesses made since then; a write, or any access after a write, needs a new barrier.
    used: Option<Access>,
    /// A barrier is queued and not yet recorded: (source access, keep contents).
    pending: Option<(Access, bool)>,
}

/// The barriers of one pass boundary, ready to record.
#[derive(Debug, Default, Clone)]
pub struct BarrierBatch {
    /// Image barriers (layout transitions included).
    pub images: Vec<vk::ImageMemoryBarrier2<'static>>,
    /// Buffer barriers.
    pub buffers: Vec<vk::BufferMemoryBarrier2<'static>>,
}

impl BarrierBatch {
    /// Whether there is no barrier to record.
    pub fn is_empty(&self) -> bool {
        self.images.is_empty() && self.buffers.is_empty()
    }
}

/// Last-access state of every resource a frame uses, and the barriers between its passes.
#[derive(Debug, Default)]
pub struct BarrierTracker {
    resources: Vec<Tracked>,
    /// Records Vulkan 1.0 barriers ([`super::legacy_sync`]) instead of sync2's.
    legacy: bool,
    /// Every batch recorded since [`Self::keep_log`], for tests of what a frame records.
    log: Option<Vec<BarrierBatch>>,
}

impl BarrierTracker {
    /// A tracker of no resources, recording sync2 barriers.
    pub fn new() -> Self {
        Self::default()
    }

    /// A tracker of no resources for `ctx`'s device: sync2 barriers where the device has
    /// `synchronization2` enabled, Vulkan 1.0 barriers otherwise.
    pub fn for_context(ctx: &Context) -> Self {
        BarrierTracker {
            resources: Vec::new(),
            legacy: !ctx.synchronization2(),
            log: None,
        }
    }

    /// Keeps a copy of every batch recorded from now on ([`Self::logged`]): what a test
    /// checks of a frame's barriers where the validation layer cannot (between submissions).
    pub fn keep_log(&mut self) {
        self.log = Some(Vec::new());
    }

    /// The batches recorded since [`Self::keep_log`], in order (empty without it).
    pub fn logged(&self) -> &[BarrierBatch] {
        self.log.as_deref().unwrap_or_default()
    }

    /// Starts tracking an image (its first array layer) whose last access was `current`.
    pub fn track_image(
        &mut self,
        name: &str,
        image: vk::Image,
        aspect: vk::ImageAspectFlags,
        current: Access,
    ) -> ResourceId {
        self.track_image_layer(name, image, aspect, 0, current)
    }

    /// Starts tracking one array layer of an image (a resource of its own: its layout and
    /// accesses are the layer's) whose last access was `current`.
    pub fn track_image_layer(
        &mut self,
        name: &str,
        image: vk::Image,
        aspect: vk::ImageAspectFlags,
        layer: u32,
        current: Access,
    ) -> ResourceId {
        self.track(name, Handle::Image(image, aspect, layer), current)
    }

    /// Starts tracking a buffer whose last access was `current`.
    pub fn track_buffer(&mut self, name: &str, buffer: vk::Buffer, current: Access) -> ResourceId {
        self.track(name, Handle::Buffer(buffer), current)
    }

    fn track(&mut self, name: &str, handle: Handle, current: Access) -> ResourceId {
        self.resources.push(Tracked {
            name: name.to_string(),
            handle,
            ready_for: current,
            used: None,
            pending: None,
        });
        ResourceId(self.resources.len() - 1)
    }

    /// What the resource is ready for now.
    pub fn ready_for(&self, id: ResourceId) -> Access {
        self.resources[id.0].ready_for
    }

    /// Declares that the next pass accesses the resource as `next`, keeping its contents.
    /// Queues a barrier unless none is needed (a read after a read in the same layout).
    pub fn transition(&mut self, id: ResourceId, next: Access) {
        self.queue(id, next, true);
    }

    /// As [`Self::transition`], but the contents are not needed (the next pass overwrites
    /// them), so an image's old layout is `UNDEFINED`.
    pub fn discard(&mut self, id: ResourceId, next: Access) {
        self.queue(id, next, false);
    }

    fn queue(&mut self, id: ResourceId, next: Access, keep: bool) {
        let tracked = &mut self.resources[id.0];
        let unused_since_barrier = tracked.used.is_none();
        let same = tracked.ready_for == next;
        if same && (!next.info().writes || unused_since_barrier) && keep {
            return;
        }
        let source = match tracked.pending {
            Some((source, keep_before)) => (source, keep_before && keep),
            None => (tracked.ready_for, keep),
        };
        tracked.pending = Some(source);
        tracked.ready_for = next;
        tracked.used = None;
    }

    /// Takes the queued barriers of every resource as one batch.
    pub fn take_batch(&mut self) -> BarrierBatch {
        let mut batch = BarrierBatch::default();
        for tracked in &mut self.resources {
            let Some((source, keep)) = tracked.pending.take() else {
                continue;
            };
            let (src, dst) = (source.info(), tracked.ready_for.info());
            // Only writes need to be made available; a read before a write needs only
            // the execution dependency that the stage masks give.
            let src_access = if src.writes {
                src.access
            } else {
                vk::AccessFlags2::NONE
            };
            match tracked.handle {
                Handle::Image(image, aspect, layer) => batch.images.push(
                    vk::ImageMemoryBarrier2::default()
                        .src_stage_mask(src.stage)
                        .src_access_mask(src_access)
                        .dst_stage_mask(dst.stage)
                        .dst_access_mask(dst.access)
                        .old_layout(if keep {
                            src.layout
                        } else {
                            vk::ImageLayout::UNDEFINED
                        })
                        .new_layout(dst.layout)
                        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                        .image(image)
                        .subresource_range(vk::ImageSubresourceRange {
                            base_array_layer: layer,
                            ..super::memory::subresource_range(aspect)
                        }),
                ),
                Handle::Buffer(buffer) => batch.buffers.push(
                    vk::BufferMemoryBarrier2::default()
                        .src_stage_mask(src.stage)
                        .src_access_mask(src_access)
                        .dst_stage_mask(dst.stage)
                        .dst_access_mask(dst.access)
                        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                        .buffer(buffer)
                        .offset(0)
                        .size(vk::WHOLE_SIZE),
                ),
            }
        }
        batch
    }

    /// Records every queued barrier in one `vkCmdPipelineBarrier2` (or one Vulkan 1.0
    /// `vkCmdPipelineBarrier` on a device without synchronization2; none if nothing is
    /// queued).
    ///
    /// # Safety
    /// `cmd` is in the recording state on `device`, and every tracked handle is alive.
    pub unsafe fn record(&mut self, device: &ash::Device, cmd: vk::CommandBuffer) {
        let batch = self.take_batch();
        if batch.is_empty() {
            return;
        }
        if let Some(log) = &mut self.log {
            log.push(batch.clone());
        }
        if self.legacy {
            // SAFETY: per the function's contract.
            unsafe { legacy_sync::record(device, cmd, &batch) };
            return;
        }
        let dependency = vk::DependencyInfo::default()
            .image_memory_barriers(&batch.images)
            .buffer_memory_barriers(&batch.buffers);
        // SAFETY: per the function's contract; the batch outlives the call.
        unsafe { device.cmd_pipeline_barrier2(cmd, &dependency) };
    }

    /// A pass is about to access the resource as `access`. Fails unless the resource was
    /// made ready for exactly this access (barrier recorded) and no write happened since.
    pub fn use_as(&mut self, id: ResourceId, access: Access) -> Result<()> {
        let tracked = &mut self.resources[id.0];
        let hazard = |detail: String| Error::Hazard {
            resource: tracked.name.clone(),
            detail,
        };
        if tracked.pending.is_some() {
            return Err(hazard(format!(
                "used as {access:?} while its barrier is queued but not recorded"
            )));
        }
        if tracked.ready_for != access {
            return Err(hazard(format!(
                "used as {access:?} but it was last made ready for {:?}",
                tracked.ready_for
            )));
        }
        if let Some(previous) = tracked.used {
            if previous.info().writes || access.info().writes {
                return Err(hazard(format!(
                    "used as {access:?} after {previous:?} with no barrier between them"
                )));
            }
        }
        tracked.used = Some(access);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ash::vk::Handle as _;

    const ALL: [Access; 12] = [
        Access::Nothing,
        Access::EarlierFrames,
        Access::DepthAttachmentWrite,
        Access::ColorAttachmentWrite,
        Access::ComputeSampledRead,
        Access::ComputeStorageRead,
        Access::ComputeStorageWrite,
        Access::ComputeStorageReadWrite,
        Access::VertexInputRead,
        Access::TransferRead,
        Access::TransferWrite,
        Access::HostRead,
    ];

    fn image(tracker: &mut BarrierTracker, current: Access) -> ResourceId {
        tracker.track_image(
            "img",
            vk::Image::from_raw(7),
            vk::ImageAspectFlags::COLOR,
            current,
        )
    }

    #[test]
    fn the_write_flag_matches_the_access_bits() {
        let write_bits = vk::AccessFlags2::SHADER_STORAGE_WRITE
            | vk::AccessFlags2::TRANSFER_WRITE
            | vk::AccessFlags2::COLOR_ATTACHMENT_WRITE
            | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE;
        for access in ALL {
            let info = access.info();
            assert_eq!(
                info.writes,
                info.access.intersects(write_bits),
                "{access:?}"
            );
            assert_eq!(
                access == Access::Nothing,
                info.stage == vk::PipelineStageFlags2::NONE
            );
        }
    }

    #[test]
    fn an_intermediates_first_barrier_waits_for_what_earlier_frames_did_with_it() {
        // Every access a pass makes of one of vkao's intermediates, an earlier frame's last
        // among them: the next frame's first barrier must order each (with several frames
        // in flight they may still run); "nothing" orders none.
        let by_passes = [
            Access::ComputeSampledRead,
            Access::ComputeStorageRead,
            Access::ComputeStorageWrite,
            Access::ComputeStorageReadWrite,
            Access::TransferRead,
            Access::TransferWrite,
        ];
        for access in by_passes {
            assert!(Access::EarlierFrames.covers(access), "{access:?}");
            assert!(!Access::Nothing.covers(access), "{access:?}");
        }
        assert!(!Access::EarlierFrames.covers(Access::ColorAttachmentWrite));
        let mut t = BarrierTracker::new();
        let id = image(&mut t, Access::EarlierFrames);
        t.discard(id, Access::ComputeStorageWrite);
        let b = t.take_batch().images[0];
        assert_eq!(
            b.src_stage_mask,
            vk::PipelineStageFlags2::COMPUTE_SHADER | vk::PipelineStageFlags2::ALL_TRANSFER
        );
        assert_eq!(
            b.src_access_mask,
            vk::AccessFlags2::SHADER_STORAGE_WRITE | vk::AccessFlags2::TRANSFER_WRITE
        );
        // Its contents are not kept.
        assert_eq!(b.old_layout, vk::ImageLayout::UNDEFINED);
        // Even a read-after-nothing waits: the earlier frame may still write it.
        let mut t = BarrierTracker::new();
        let id = image(&mut t, Access::EarlierFrames);
        t.transition(id, Access::ComputeSampledRead);
        assert_eq!(t.take_batch().images.len(), 1);
    }

    #[test]
    fn a_hosts_own_state_is_the_source_of_the_first_barrier() {
        let host = Access::external(
            vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS,
            vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE,
            vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
        );
        assert!(host.info().writes);
        let mut t = BarrierTracker::new();
        let id = image(&mut t, host);
        t.transition(id, Access::ComputeSampledRead);
        let b = t.take_batch().images[0];
        assert_eq!(
            b.src_stage_mask,
            vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS
        );
        assert_eq!(
            b.src_access_mask,
            vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE
        );
        assert_eq!(b.old_layout, vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL);
        assert_eq!(b.new_layout, vk::ImageLayout::READ_ONLY_OPTIMAL);
    }

    #[test]
    fn a_write_then_a_sampled_read_gets_one_layout_changing_barrier() {
        let mut t = BarrierTracker::new();
        let id = image(&mut t, Access::Nothing);
        t.discard(id, Access::ComputeStorageWrite);
        let first = t.take_batch();
        assert_eq!(first.images.len(), 1);
        assert_eq!(first.images[0].old_layout, vk::ImageLayout::UNDEFINED);
        assert_eq!(first.images[0].new_layout, vk::ImageLayout::GENERAL);
        t.use_as(id, Access::ComputeStorageWrite).unwrap();

        t.transition(id, Access::ComputeSampledRead);
        let batch = t.take_batch();
        assert_eq!(batch.images.len(), 1);
        let b = batch.images[0];
        assert_eq!(b.src_stage_mask, vk::PipelineStageFlags2::COMPUTE_SHADER);
        assert_eq!(b.src_access_mask, vk::AccessFlags2::SHADER_STORAGE_WRITE);
        assert_eq!(b.dst_access_mask, vk::AccessFlags2::SHADER_SAMPLED_READ);
        assert_eq!(b.old_layout, vk::ImageLayout::GENERAL);
        assert_eq!(b.new_layout, vk::ImageLayout::READ_ONLY_OPTIMAL);
        t.use_as(id, Access::ComputeSampledRead).unwrap();
        // A second reader in the same layout needs no barrier.
        t.transition(id, Access::ComputeSampledRead);
        assert!(t.take_batch().is_empty());
        t.use_as(id, Access::ComputeSampledRead).unwrap();
    }

    #[test]
    fn a_missing_barrier_between_two_writing_dispatches_is_refused() {
        let mut t = BarrierTracker::new();
        let id = image(&mut t, Access::Nothing);
        t.discard(id, Access::ComputeStorageWrite);
        t.take_batch();
        t.use_as(id, Access::ComputeStorageWrite).unwrap();
        let err = t.use_as(id, Access::ComputeStorageWrite).unwrap_err();
        assert!(matches!(err, Error::Hazard { .. }), "{err}");
        // With the barrier declared, the second write is fine.
        t.transition(id, Access::ComputeStorageWrite);
        let batch = t.take_batch();
        assert_eq!(batch.images.len(), 1);
        assert_eq!(
            batch.images[0].src_access_mask,
            vk::AccessFlags2::SHADER_STORAGE_WRITE
        );
        t.use_as(id, Access::ComputeStorageWrite).unwrap();
    }

    #[test]
    fn reading_what_was_not_transitioned_is_refused() {
        let mut t = BarrierTracker::new();
        let depth = image(&mut t, Access::DepthAttachmentWrite);
        let err = t.use_as(depth, Access::ComputeSampledRead).unwrap_err();
        assert!(err.to_string().contains("DepthAttachmentWrite"), "{err}");
    }

    #[test]
    fn a_queued_but_unrecorded_barrier_is_refused() {
        let mut t = BarrierTracker::new();
        let id = image(&mut t, Access::TransferWrite);
        t.transition(id, Access::ComputeStorageRead);
        assert!(t.use_as(id, Access::ComputeStorageRead).is_err());
        t.take_batch();
        assert!(t.use_as(id, Access::ComputeStorageRead).is_ok());
    }

    #[test]
    fn a_write_after_a_read_needs_an_execution_barrier() {
        let mut t = BarrierTracker::new();
        let id = image(&mut t, Access::ComputeStorageRead);
        t.use_as(id, Access::ComputeStorageRead).unwrap();
        assert!(t.use_as(id, Access::ComputeStorageWrite).is_err());
        t.transition(id, Access::ComputeStorageWrite);
        let b = t.take_batch().images[0];
        assert_eq!(b.src_access_mask, vk::AccessFlags2::NONE);
        assert_eq!(b.src_stage_mask, vk::PipelineStageFlags2::COMPUTE_SHADER);
    }

    #[test]
    fn barriers_of_one_boundary_come_in_one_batch() {
        let mut t = BarrierTracker::new();
        let a = image(&mut t, Access::DepthAttachmentWrite);
        let b = image(&mut t, Access::Nothing);
        let c = t.track_buffer("buf", vk::Buffer::from_raw(9), Access::TransferWrite);
        t.transition(a, Access::ComputeSampledRead);
        t.discard(b, Access::ComputeStorageWrite);
        t.transition(c, Access::HostRead);
        let batch = t.take_batch();
        assert_eq!((batch.images.len(), batch.buffers.len()), (2, 1));
        assert_eq!(
            batch.buffers[0].dst_access_mask,
            vk::AccessFlags2::HOST_READ
        );
        // Two transitions before one record merge into one barrier from the first source.
        t.transition(a, Access::TransferRead);
        t.transition(a, Access::ComputeStorageRead);
        let merged = t.take_batch();
        assert_eq!(merged.images.len(), 1);
        assert_eq!(
            merged.images[0].old_layout,
            vk::ImageLayout::READ_ONLY_OPTIMAL
        );
        assert_eq!(merged.images[0].new_layout, vk::ImageLayout::GENERAL);
    }
}
