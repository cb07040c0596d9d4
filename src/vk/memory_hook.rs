//! Device memory an engine hands vkao instead of vkao's own allocator: for engines that own
//! their memory (their allocator, or a block they set aside). With a hook in
//! [`super::HostOptions::memory_hook`], every device-local image and buffer vkao creates on
//! that context takes its memory from the hook, and gives it back there when destroyed;
//! vkao's allocator then holds nothing (`Context::allocated_bytes` stays 0). Host-visible
//! memory (the headless readbacks) still comes from vkao's allocator; the engine path
//! allocates none.

use std::fmt;
use std::sync::Arc;

use ash::vk;

/// A piece of device memory a hook gives vkao: bound at `offset` of `memory`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HookedMemory {
    /// The memory object (the engine's).
    pub memory: vk::DeviceMemory,
    /// Where the resource starts in it; a multiple of the requirements' alignment.
    pub offset: vk::DeviceSize,
    /// How many bytes from `offset` belong to the resource (at least the requirements').
    pub size: vk::DeviceSize,
    /// The memory type `memory` was allocated from: one of the requirements'
    /// `memory_type_bits`, device-local.
    pub memory_type_index: u32,
}

/// Where an engine's memory comes from. Called from whichever thread creates or drops a
/// vkao object on the context.
pub trait DeviceMemoryHook: Send + Sync {
    /// Memory for one resource named `name` (`linear depth`, `ao`, ...) with Vulkan's
    /// `requirements` (size, alignment, the memory types it may live in: the hook picks a
    /// device-local one among them). vkao has already raised the alignment and the size to
    /// the device's `bufferImageGranularity`, so that pieces handed out back to back never
    /// put a buffer and an image on one page. Called while vkao creates a resource: when
    /// an object is made, and when `set_settings`, `prepare` or a `record` that first meets
    /// a projection kind builds what it needs (never two calls at once on one context:
    /// vkao holds a lock around them). An `Err` is the reason none can be given.
    fn allocate(
        &self,
        name: &str,
        requirements: vk::MemoryRequirements,
    ) -> std::result::Result<HookedMemory, String>;

    /// Takes back what [`Self::allocate`] gave, once the GPU no longer uses the resource
    /// (vkao has destroyed it).
    fn free(&self, memory: HookedMemory);
}

/// A hook in [`super::HostOptions`]: two are equal when they are the same hook.
#[derive(Clone)]
pub struct MemoryHook(pub Arc<dyn DeviceMemoryHook>);

impl fmt::Debug for MemoryHook {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("MemoryHook(..)")
    }
}

impl PartialEq for MemoryHook {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl Eq for MemoryHook {}
