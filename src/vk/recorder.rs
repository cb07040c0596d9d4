//! Recording passes: each pass declares once how it uses each resource (a list of [`Use`]s);
//! the recorder turns that list into the barriers before the pass, and the pass checks the
//! same list against the tracker as it records.

use ash::vk;

use super::barrier::{Access, BarrierTracker, ResourceId};
use super::timer::Timer;
use crate::error::Result;

/// Whether a pass needs a resource's contents.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contents {
    /// The pass reads what is there (or writes part of it).
    Keep,
    /// The pass overwrites all of it: the old contents are discarded.
    Discard,
}

/// How one pass uses one resource.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Use {
    /// The resource.
    pub id: ResourceId,
    /// The access.
    pub access: Access,
    /// Whether its contents are kept.
    pub contents: Contents,
}

impl Use {
    /// A read (or partial write) of `id` as `access`.
    pub fn keep(id: ResourceId, access: Access) -> Use {
        Use {
            id,
            access,
            contents: Contents::Keep,
        }
    }

    /// A write of all of `id` as `access`.
    pub fn overwrite(id: ResourceId, access: Access) -> Use {
        Use {
            id,
            access,
            contents: Contents::Discard,
        }
    }
}

/// Queues the barriers that make every resource ready for its use.
pub fn declare(tracker: &mut BarrierTracker, uses: &[Use]) {
    for u in uses {
        match u.contents {
            Contents::Keep => tracker.transition(u.id, u.access),
            Contents::Discard => tracker.discard(u.id, u.access),
        }
    }
}

/// Checks that every resource is ready for its use ([`crate::Error::Hazard`] if not): what
/// a pass calls before it records its commands.
pub fn check(tracker: &mut BarrierTracker, uses: &[Use]) -> Result<()> {
    uses.iter().try_for_each(|u| tracker.use_as(u.id, u.access))
}

/// What recording a frame needs at hand: the command buffer, the barrier tracker and the
/// pass timer, whose scopes are labelled `L`.
pub struct Recorder<'a, L> {
    /// The device `cmd` belongs to.
    pub device: &'a ash::Device,
    /// The command buffer being recorded.
    pub cmd: vk::CommandBuffer,
    /// The state of every resource of the frame.
    pub tracker: &'a mut BarrierTracker,
    /// The frame's timestamp scopes.
    pub timer: &'a mut Timer<L>,
}

impl<L: Copy + std::fmt::Display> Recorder<'_, L> {
    /// One timed pass: its scope opens, the barriers its `uses` need are recorded, then
    /// `record` records it (checking the same `uses`), then the scope closes.
    ///
    /// # Safety
    /// `cmd` is recording on `device`, outside a render pass; every resource in `uses` is
    /// alive until the recorded work has finished.
    pub unsafe fn pass(
        &mut self,
        pass: L,
        uses: &[Use],
        record: impl FnOnce(vk::CommandBuffer, &mut BarrierTracker) -> Result<()>,
    ) -> Result<()> {
        declare(self.tracker, uses);
        // The scope opens before the barriers, so that it measures barrier plus pass (see
        // the timer's module docs for why that matters on lavapipe).
        // SAFETY: per the function's contract.
        let scope = unsafe { self.timer.begin(self.cmd, pass)? };
        // SAFETY: per the function's contract.
        unsafe { self.tracker.record(self.device, self.cmd) };
        let recorded = record(self.cmd, self.tracker);
        // Closed on failure too: the scope's debug label must not stay open in the host's
        // command buffer (its next label end would pop vkao's).
        // SAFETY: per the function's contract; the scope was opened in this frame.
        unsafe { self.timer.end(self.cmd, scope) };
        recorded
    }

    /// Records the barriers that leave each resource ready for a later access (the host's
    /// next use of its images, or the host reading a buffer).
    ///
    /// # Safety
    /// As for [`Self::pass`].
    pub unsafe fn hand_over(&mut self, uses: &[Use]) {
        declare(self.tracker, uses);
        // SAFETY: per the function's contract.
        unsafe { self.tracker.record(self.device, self.cmd) };
    }
}
