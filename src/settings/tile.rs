//! Whether the kernels read depth through a shared-memory tile, and its workgroup side and
//! apron (the passes turn it into specialization constants: `passes::tile`).

use crate::error::{Error, Result};
use crate::vk::DeviceInfo;

/// How the kernels read depth (and the blur its taps). Both reads give the same images; they
/// differ in speed, by device.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DepthReads {
    /// Whichever is faster on the device the AO runs on: direct on a CPU device (lavapipe),
    /// the shared tile on a GPU. Resolved when the chain is planned
    /// ([`DepthTile::for_device`]).
    #[default]
    ForDevice,
    /// Through the shared-memory tile (and the blur through a shared span).
    Shared,
    /// Every sample fetched from the image, every blur tap too.
    Direct,
}

/// Workgroup side and apron of the depth tile, and whether the kernels read through it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct DepthTile {
    /// Workgroup side in pixels (the group is square).
    pub group: u32,
    /// Pixels loaded around the group on each side (none are loaded under direct reads).
    pub apron: u32,
    /// Through the tile or directly; by default, as suits the device.
    pub reads: DepthReads,
}

impl Default for DepthTile {
    /// 8x8 groups with a 2-pixel apron: a 12x12 tile (576 bytes) that holds every
    /// normal-reconstruction read (5 per pixel) and the nearest samples. A wider apron costs
    /// more than it saves; on CPU devices direct fetch wins, since their shared memory is no
    /// faster than an image load (and is read one lane at a time under a partial mask), so
    /// the tile is for GPUs (docs/optimisation-log.md).
    fn default() -> Self {
        DepthTile {
            group: 8,
            apron: 2,
            reads: DepthReads::ForDevice,
        }
    }
}

impl DepthTile {
    /// The same configuration reading every sample from the image.
    pub fn direct(self) -> Self {
        DepthTile {
            reads: DepthReads::Direct,
            ..self
        }
    }

    /// The same configuration reading through the shared tile.
    pub fn shared(self) -> Self {
        DepthTile {
            reads: DepthReads::Shared,
            ..self
        }
    }

    /// The same configuration with [`DepthReads::ForDevice`] resolved for a device (a CPU
    /// device when `cpu_device`): direct fetch on a CPU device (lavapipe), where shared
    /// memory is ordinary memory and the tile only adds work; the tile elsewhere. A choice
    /// already made stays. The images are identical either way.
    pub fn for_device(self, cpu_device: bool) -> Self {
        match self.reads {
            DepthReads::ForDevice if cpu_device => self.direct(),
            DepthReads::ForDevice => self.shared(),
            DepthReads::Shared | DepthReads::Direct => self,
        }
    }

    /// Whether the kernels read through the tile ([`DepthReads::ForDevice`] not yet
    /// resolved counts as the tile, the GPU choice).
    pub fn is_shared(&self) -> bool {
        self.reads != DepthReads::Direct
    }

    /// The pixels loaded around a group: the apron through the tile, none otherwise.
    pub fn loaded_apron(&self) -> u32 {
        if self.is_shared() {
            self.apron
        } else {
            0
        }
    }

    /// Checks that the workgroup and the tile fit the device.
    pub fn validate(&self, device: &DeviceInfo) -> Result<()> {
        let threads = u64::from(self.group) * u64::from(self.group);
        let [max_x, max_y] = device.max_workgroup_size;
        let max_side = max_x.min(max_y);
        if self.group == 0
            || self.group > max_side
            || threads > u64::from(device.max_compute_invocations)
        {
            return Err(Error::setting(
                "tile.group",
                format!(
                    "a side of 1 to {max_side} pixels with at most {} threads in all on this device",
                    device.max_compute_invocations
                ),
                format!("{} ({threads} threads)", self.group),
            ));
        }
        let side = u64::from(self.group) + 2 * u64::from(self.loaded_apron());
        let bytes = side * side * 4;
        if bytes > u64::from(device.max_compute_shared_memory) {
            return Err(Error::setting(
                "tile.apron",
                format!(
                    "small enough for the tile to fit this device's {} bytes of shared memory",
                    device.max_compute_shared_memory
                ),
                format!(
                    "{} (a {side}x{side} tile of {bytes} bytes with a group of {})",
                    self.apron, self.group
                ),
            ));
        }
        Ok(())
    }
}
