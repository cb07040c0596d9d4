//! The thin Vulkan layer: nothing in here knows about ambient occlusion.

pub mod barrier;
pub mod checksum;
pub mod context;
pub mod memory;
pub mod memory_hook;
pub mod pipeline;
pub mod recorder;
pub mod shared_pipeline;
pub mod spirv;
pub mod submit;
pub mod timer;
pub mod validation;

pub use barrier::{Access, BarrierTracker, ResourceId};
pub use context::{Context, ContextOptions, DeviceInfo, HostOptions};
pub use memory::{Buffer, Image, ImageDesc, TexelView};
pub use memory_hook::{DeviceMemoryHook, HookedMemory, MemoryHook};
pub use recorder::{Recorder, Use};
pub use submit::Submitter;
pub use timer::{stats, summarize, PassStats, PassTime, TimeStats, Timer};
pub use validation::ValidationLog;
