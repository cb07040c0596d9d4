//! Host side of the shared-memory depth tile (`glsl/depth_tile.glsl`): the specialization
//! constants that size it, and the dispatch that covers an image with its workgroups. The
//! setting itself is [`DepthTile`].

use ash::vk;

use crate::settings::tile::DepthTile;

impl DepthTile {
    /// Specialization constants 0 to 2 of the tile header.
    pub fn specialization(&self) -> [u32; 3] {
        [self.group, self.loaded_apron(), u32::from(self.is_shared())]
    }

    /// Shared memory the tile takes, in bytes.
    pub fn shared_bytes(&self) -> u32 {
        let side = self.group + 2 * self.loaded_apron();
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
    use crate::settings::tile::DepthReads;
    use crate::vk::DeviceInfo;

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
            buffer_image_granularity: 1,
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
    fn cpu_devices_read_directly_and_gpus_through_the_tile_unless_the_settings_chose() {
        let tile = DepthTile::default();
        assert_eq!(tile.reads, DepthReads::ForDevice);
        assert_eq!(tile.for_device(true), tile.direct());
        assert_eq!(tile.for_device(false), tile.shared());
        for chosen in [tile.direct(), tile.shared()] {
            assert_eq!(chosen.for_device(true), chosen);
            assert_eq!(chosen.for_device(false), chosen);
        }
        assert!(test_device(ash::vk::PhysicalDeviceType::CPU).is_cpu());
        for gpu in [
            ash::vk::PhysicalDeviceType::DISCRETE_GPU,
            ash::vk::PhysicalDeviceType::INTEGRATED_GPU,
        ] {
            assert!(!test_device(gpu).is_cpu());
        }
    }

    #[test]
    fn direct_reads_load_no_apron_whatever_the_apron_says() {
        let direct = DepthTile::default().direct();
        assert_eq!((direct.apron, direct.loaded_apron()), (2, 0));
        assert_eq!(direct.shared_bytes(), 8 * 8 * 4);
        assert_eq!(DepthTile::default().shared().specialization(), [8, 2, 1]);
    }
}
