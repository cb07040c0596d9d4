//! Where the kernels' surface normals come from: reconstructed from depth, or given as an
//! image (an engine's G-buffer normals, or the geometric normals vkao's own prepass writes),
//! and how such an image encodes them (`glsl/normal_input.glsl` decodes).

use ash::vk;
use serde::Serialize;

use crate::error::{Error, Result};

/// Where hemi, hbao and gtao take the normal of a pixel from (ssao uses none).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum NormalSource {
    /// Reconstructed from the depth of each pixel's neighbours.
    #[default]
    Depth,
    /// Read from a normal image: the engine's ([`crate::engine::EngineConfig::normals`]),
    /// or in vkao's own frame the geometric normals its prepass writes.
    Given,
}

/// How a normal image's texels hold a normal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum NormalEncoding {
    /// xyz as stored: R16G16B16A16_SFLOAT, R32G32B32A32_SFLOAT, R16G16B16A16_SNORM or
    /// R8G8B8A8_SNORM.
    Xyz,
    /// xyz * 2 - 1: A2B10G10R10_UNORM_PACK32 (RGB10A2) or R8G8B8A8_UNORM.
    XyzUnorm,
    /// Octahedral in [-1, 1]^2: R16G16_SNORM, R16G16_SFLOAT or R8G8_SNORM.
    Octahedral,
    /// Octahedral stored as (e + 1) / 2: R16G16_UNORM or R8G8_UNORM.
    OctahedralUnorm,
}

impl NormalEncoding {
    /// The value of the kernels' specialization constant.
    pub fn specialization(self) -> u32 {
        match self {
            NormalEncoding::Xyz => 0,
            NormalEncoding::XyzUnorm => 1,
            NormalEncoding::Octahedral => 2,
            NormalEncoding::OctahedralUnorm => 3,
        }
    }

    /// The formats a normal image of this encoding may have.
    pub fn formats(self) -> &'static [vk::Format] {
        use vk::Format as F;
        match self {
            NormalEncoding::Xyz => &[
                F::R16G16B16A16_SFLOAT,
                F::R32G32B32A32_SFLOAT,
                F::R16G16B16A16_SNORM,
                F::R8G8B8A8_SNORM,
            ],
            NormalEncoding::XyzUnorm => &[F::A2B10G10R10_UNORM_PACK32, F::R8G8B8A8_UNORM],
            NormalEncoding::Octahedral => &[F::R16G16_SNORM, F::R16G16_SFLOAT, F::R8G8_SNORM],
            NormalEncoding::OctahedralUnorm => &[F::R16G16_UNORM, F::R8G8_UNORM],
        }
    }

    /// Checks that `format` holds this encoding.
    pub fn check_format(self, format: vk::Format) -> Result<()> {
        if self.formats().contains(&format) {
            return Ok(());
        }
        Err(Error::invalid(
            "normal image",
            format!(
                "{format:?} does not hold {self:?} normals (one of {:?})",
                self.formats()
            ),
        ))
    }
}

/// The octahedral encoding of a unit vector, in [-1, 1]^2 (Cigolle et al. 2014): what
/// [`NormalEncoding::Octahedral`] images hold; for hosts and tests that write one.
pub fn octahedral_encode(n: [f32; 3]) -> [f32; 2] {
    let l1 = n[0].abs() + n[1].abs() + n[2].abs();
    let (x, y) = (n[0] / l1, n[1] / l1);
    if n[2] >= 0.0 {
        return [x, y];
    }
    let sign = |v: f32| if v >= 0.0 { 1.0 } else { -1.0 };
    [(1.0 - y.abs()) * sign(x), (1.0 - x.abs()) * sign(y)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_encoding_names_its_formats_and_refuses_others() {
        for encoding in [
            NormalEncoding::Xyz,
            NormalEncoding::XyzUnorm,
            NormalEncoding::Octahedral,
            NormalEncoding::OctahedralUnorm,
        ] {
            for &format in encoding.formats() {
                assert!(encoding.check_format(format).is_ok());
            }
            assert!(encoding.check_format(vk::Format::R32_SFLOAT).is_err());
        }
        assert!(NormalEncoding::Xyz
            .check_format(vk::Format::R16G16_SNORM)
            .is_err());
    }

    #[test]
    fn octahedral_encoding_covers_both_hemispheres() {
        assert_eq!(octahedral_encode([0.0, 0.0, 1.0]), [0.0, 0.0]);
        assert_eq!(octahedral_encode([1.0, 0.0, 0.0]), [1.0, 0.0]);
        // The lower hemisphere folds out to the corners.
        assert_eq!(octahedral_encode([0.0, 0.0, -1.0]), [1.0, 1.0]);
        let e = octahedral_encode([0.6, -0.0, -0.8]);
        assert!((e[0] - 1.0).abs() < 1e-6 && (e[1] - (1.0 - 0.6 / 1.4)).abs() < 1e-6);
    }
}
