//! Host side of the shared-memory depth tile (`glsl/depth_tile.glsl`): the specialization
//! constants that size it, and the dispatch that covers an image with its workgroups.

use ash::vk;

/// Workgroup side and apron of the depth tile, or the direct-fetch variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct DepthTile {
    /// Workgroup side in pixels (the group is square).
    pub group: u32,
    /// Pixels loaded around the group on each side.
    pub apron: u32,
    /// false: every sample is fetched from the image (for speed comparisons).
    pub enabled: bool,
}

impl Default for DepthTile {
    /// 8x8 groups (a little faster than 16x16 on lavapipe) with an 8-pixel apron: a
    /// 24x24 tile, 2.3 KiB of shared memory, which holds every normal-reconstruction read
    /// and the samples of small projected radii.
    fn default() -> Self {
        DepthTile {
            group: 8,
            apron: 8,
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

    /// Specialization constants 0, 1, 2 of the tile header.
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
        assert_eq!(tile.shared_bytes(), 24 * 24 * 4);
        assert!(tile.shared_bytes() <= 32 * 1024);
        assert_eq!(tile.specialization(), [8, 8, 1]);
        assert_eq!(tile.direct().specialization(), [8, 0, 0]);
    }
}
