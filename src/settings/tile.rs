//! Whether the kernels read depth through a shared-memory tile, and its workgroup side and
//! apron (the passes turn it into specialization constants: `passes::tile`).

use crate::error::{Error, Result};
use crate::vk::DeviceInfo;

/// Workgroup side and apron of the depth tile, or the direct-fetch variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct DepthTile {
    /// Workgroup side in pixels (the group is square).
    pub group: u32,
    /// Pixels loaded around the group on each side.
    pub apron: u32,
    /// false: every sample is fetched from the image, and the blur reads its taps from the
    /// images instead of a shared span (faster on CPU devices; the same results).
    pub enabled: bool,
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
            enabled: true,
        }
    }
}

impl DepthTile {
    /// The same configuration reading every sample from the image.
    pub fn direct(self) -> Self {
        DepthTile {
            enabled: false,
            apron: 0,
            ..self
        }
    }

    /// The same configuration with the depth reads that are faster on `device`: direct
    /// fetch on a CPU device (lavapipe), where shared memory is ordinary memory and the tile
    /// only adds work; unchanged elsewhere. The images are identical.
    pub fn for_device(self, device: &DeviceInfo) -> Self {
        if device.device_type == ash::vk::PhysicalDeviceType::CPU {
            self.direct()
        } else {
            self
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
        let side = u64::from(self.group) + 2 * u64::from(self.apron);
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
