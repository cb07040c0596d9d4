//! Host side of the shared-memory depth tile (`glsl/depth_tile.glsl`): the specialization
//! constants that size it, and the dispatch that covers an image with its workgroups.

use ash::vk;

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

    /// Specialization constants 0 to 2 of the tile header.
    pub fn specialization(&self) -> [u32; 3] {
        [self.group, self.apron, u32::from(self.enabled)]
    }

    /// Shared memory the tile takes, in bytes.
    pub fn shared_bytes(&self) -> u32 {
        let side = self.group + 2 * self.apron;
        side * side * 4
    }

    /// Workgroups covering `extent`.
    pub fn groups(&self, extent: vk::Extent2D) -> [u32; 3] {
        crate::vk::pipeline::group_count(extent, self.group)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_tile_fits_lavapipes_shared_memory_and_direct_takes_none_of_it() {
        let tile = DepthTile::default();
        assert_eq!(tile.shared_bytes(), 12 * 12 * 4);
        assert!(tile.shared_bytes() <= 32 * 1024);
        assert_eq!(tile.specialization(), [8, 2, 1]);
        assert_eq!(tile.direct().specialization(), [8, 0, 0]);
    }

    fn test_device(device_type: ash::vk::PhysicalDeviceType) -> DeviceInfo {
        DeviceInfo {
            name: "test".to_string(),
            driver: "test".to_string(),
            device_type,
            api_version: 0,
            timestamp_period_ns: 1.0,
            timestamp_valid_bits: 64,
            max_image_dimension_2d: 16384,
            max_compute_shared_memory: 32768,
            max_compute_invocations: 1024,
            max_workgroup_size: [1024, 1024],
            max_texel_buffer_elements: 1 << 27,
        }
    }

    #[test]
    fn workgroups_are_checked_by_side_and_by_thread_count() {
        let device = |invocations, sides| DeviceInfo {
            max_compute_invocations: invocations,
            max_workgroup_size: sides,
            ..test_device(ash::vk::PhysicalDeviceType::DISCRETE_GPU)
        };
        let tile = |group| DepthTile {
            group,
            ..DepthTile::default()
        };
        // 8 x 8 = 64 threads fit a device whose sides are at most 16 (the old check took
        // the side limit for a thread count and refused it).
        assert!(tile(8).validate(&device(1024, [16, 16])).is_ok());
        assert!(tile(32).validate(&device(1024, [16, 16])).is_err());
        assert!(tile(32).validate(&device(512, [1024, 1024])).is_err());
        assert!(tile(32).validate(&device(1024, [1024, 1024])).is_ok());
        // Limits near u32::MAX are not squared.
        assert!(tile(8)
            .validate(&device(u32::MAX, [u32::MAX, u32::MAX]))
            .is_ok());
        assert!(tile(0).validate(&device(1024, [1024, 1024])).is_err());
    }

    #[test]
    fn cpu_devices_read_directly_and_gpus_through_the_tile() {
        let device = test_device;
        let tile = DepthTile::default();
        let cpu = device(ash::vk::PhysicalDeviceType::CPU);
        assert_eq!(tile.for_device(&cpu), tile.direct());
        for gpu in [
            ash::vk::PhysicalDeviceType::DISCRETE_GPU,
            ash::vk::PhysicalDeviceType::INTEGRATED_GPU,
        ] {
            assert_eq!(tile.for_device(&device(gpu)), tile);
        }
    }
}
