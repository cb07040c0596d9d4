//! The resolution the AO kernels run at: the depth image's, or half its width and height
//! (as CACAO's cheaper qualities do). At half resolution the chain first downsamples linear
//! depth (`glsl/downsample.comp`), runs the kernel, the accumulation and the blur on the
//! half-size images, and then upsamples each method's result to full resolution with a
//! depth-aware filter that does not cross depth steps (`glsl/upsample.comp`); the artistic
//! controls and the owner's copy work on the full-resolution result as before.

use ash::vk;
use serde::Serialize;

/// Where the AO kernels run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Resolution {
    /// At the depth image's size.
    #[default]
    Full,
    /// At half its width and height (rounded up).
    Half,
}

impl Resolution {
    /// The size the kernels run at for a depth image of `extent`.
    pub fn kernel_extent(self, extent: vk::Extent2D) -> vk::Extent2D {
        match self {
            Resolution::Full => extent,
            Resolution::Half => half_extent(extent),
        }
    }

    /// The name the command line and reports use: `full` or `half`.
    pub fn name(self) -> &'static str {
        match self {
            Resolution::Full => "full",
            Resolution::Half => "half",
        }
    }
}

/// Half of `extent` in each dimension, rounded up (so that every pixel has a half pixel).
pub fn half_extent(extent: vk::Extent2D) -> vk::Extent2D {
    vk::Extent2D {
        width: extent.width.div_ceil(2),
        height: extent.height.div_ceil(2),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_rounds_up_and_full_keeps_the_size() {
        let odd = vk::Extent2D {
            width: 33,
            height: 18,
        };
        assert_eq!(
            Resolution::Half.kernel_extent(odd),
            vk::Extent2D {
                width: 17,
                height: 9
            }
        );
        assert_eq!(Resolution::Full.kernel_extent(odd), odd);
        assert_eq!(Resolution::default(), Resolution::Full);
    }
}
