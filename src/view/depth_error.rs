//! How far a linear depth read from a depth buffer may be from the true one, from the
//! buffer's format and the projection: what the kernels' occlusion tests must not mistake
//! for geometry (`glsl/depth_error.glsl`).
//!
//! A stored value `d = c0 + c1 / L` rounded by `delta` moves `L` by `L^2 delta / |c1|`. The
//! rounding is half a step of a UNORM format (2^-17 of the range for D16, 2^-25 for D24),
//! plus f32's own rounding of the stored value, at most `2^-24 |d|` with
//! `|d| <= |c0| + |c1| / L`: the terms `L^2 2^-24 |c0| / |c1|` and `L 2^-24`. The
//! linearisation `c1 / (d - c0)` adds one more relative rounding (the subtraction of two
//! nearby values is exact): `L 2^-24`. Linear R32F input carries f32 rounding alone.

use ash::vk;

use crate::view::DepthMapping;

/// f32's relative rounding (half a unit in the last place).
const F32_ROUNDING: f64 = 1.0 / (1u64 << 24) as f64;

/// The largest error of a linear depth `L` read from a depth buffer:
/// `L (L sq + lin) + constant`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DepthError {
    /// The term in `L^2`, per world unit.
    pub sq: f32,
    /// The term in `L`, relative.
    pub lin: f32,
    /// The constant term, in world units (orthographic projections, whose stored depth is
    /// affine in `L`: a rounding moves `L` by the same amount at every depth).
    pub constant: f32,
}

impl DepthError {
    /// The error of depth stored in `format` (a depth format, or R32_SFLOAT holding stored
    /// values) under `mapping`.
    pub fn stored(format: vk::Format, mapping: &DepthMapping) -> DepthError {
        let half_step = match format {
            vk::Format::D16_UNORM => 0.5 / 65535.0,
            vk::Format::X8_D24_UNORM_PACK32 | vk::Format::D24_UNORM_S8_UINT => 0.5 / 16_777_215.0,
            // Floats: their rounding is the relative term.
            _ => 0.0,
        };
        let (c0, c1) = (f64::from(mapping.c0).abs(), f64::from(mapping.c1).abs());
        let stored_error = ((half_step + F32_ROUNDING * c0) / c1) as f32;
        let lin = (2.0 * F32_ROUNDING) as f32;
        if mapping.orthographic {
            // d = c0 + c1 L: a rounding delta moves L by delta / |c1| everywhere.
            return DepthError {
                sq: 0.0,
                lin,
                constant: stored_error,
            };
        }
        DepthError {
            sq: stored_error,
            lin,
            constant: 0.0,
        }
    }

    /// The error of linear depth in R32F: f32 rounding alone (the host's, and vkao's own
    /// arithmetic on it).
    pub fn linear() -> DepthError {
        DepthError {
            sq: 0.0,
            lin: (2.0 * F32_ROUNDING) as f32,
            constant: 0.0,
        }
    }

    /// The largest error of linear depth `l`.
    pub fn at(&self, l: f64) -> f64 {
        l * (l * f64::from(self.sq) + f64::from(self.lin)) + f64::from(self.constant)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::view::{Far, Projection};

    fn mapping(reverse_z: bool, far: Far) -> DepthMapping {
        Projection {
            fov_y_degrees: 60.0,
            near: 0.1,
            far,
            reverse_z,
        }
        .depth_mapping()
    }

    /// The error of linear depth `l` stored in a UNORM format of `steps` steps and
    /// linearised in f32, as the device does.
    fn measured_unorm_error(m: &DepthMapping, steps: f64, l: f64) -> f64 {
        let stored = ((m.depth_of(l) * steps).round() / steps) as f32;
        f64::from(m.c1 / (stored - m.c0)) - l
    }

    #[test]
    fn the_bound_covers_unorm_rounding_and_is_tight_to_a_factor_of_five() {
        let m = mapping(false, Far::Finite(50.0));
        for (format, steps) in [
            (vk::Format::D16_UNORM, 65535.0),
            (vk::Format::D24_UNORM_S8_UINT, 16_777_215.0),
        ] {
            let bound = DepthError::stored(format, &m);
            let mut worst_ratio: f64 = 0.0;
            for i in 0..2000 {
                let l = 0.2 + f64::from(i) * 0.0247;
                let ratio = measured_unorm_error(&m, steps, l).abs() / bound.at(l);
                assert!(ratio <= 1.0, "{format:?} at {l}: {ratio}");
                worst_ratio = worst_ratio.max(ratio);
            }
            assert!(
                worst_ratio > 0.2,
                "{format:?}: the bound is loose ({worst_ratio})"
            );
        }
    }

    #[test]
    fn float_depth_errors_are_millionths_and_d16_errors_are_not() {
        let standard = mapping(false, Far::Finite(50.0));
        let reversed = mapping(true, Far::Infinite);
        let d32 = DepthError::stored(vk::Format::D32_SFLOAT, &standard);
        let d16 = DepthError::stored(vk::Format::D16_UNORM, &standard);
        // At 8 units, as the open wall of the engine report.
        assert!(d32.at(8.0) < 1e-4, "{}", d32.at(8.0));
        assert!(d16.at(8.0) > 4e-3, "{}", d16.at(8.0));
        let reversed_error = DepthError::stored(vk::Format::D32_SFLOAT, &reversed).at(1000.0);
        assert!(reversed_error < 2e-4, "{reversed_error}");
        assert_eq!(DepthError::linear().at(2.0), 4.0 * F32_ROUNDING);
    }
}
