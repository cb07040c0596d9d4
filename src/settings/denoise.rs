//! How the chain denoises each method's raw AO (when the blur radius is not 0): the
//! separable depth-aware blur, two passes of `2 r + 1` taps through an image between them
//! (`glsl/blur.comp`), or one pass of 5 x 5 taps whose tent weights cancel the kernels'
//! 4 x 4 noise pattern (`glsl/denoise.comp`), as the one denoise pass of XeGTAO and
//! FidelityFX CACAO. Both use the same depth weights and never cross a depth step; the
//! single pass keeps its 5 x 5 footprint whatever the radius (the radius only turns it on),
//! and the kernels then write into the blur's temporary, which it reads. Under temporal
//! accumulation the single pass also accumulates, in the same dispatch, and a pixel whose
//! history holds it takes only the 3 x 3 box (the frames average the pattern already); the
//! separable blur runs after an accumulation pass of its own, at half its radius. Half
//! resolution keeps the separable blur ([`crate::settings::AoSettings::denoise_run`]), and
//! bent normals always take it, in passes of their own.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::shader_constants::MAX_BLUR_RADIUS;

/// The default blur radius: the smallest that leaves no visible grain where one gtao slice
/// per pixel meets the edge of a contact shadow; a smaller one is as accurate against the
/// reference (docs/optimisation-log.md has the measurement).
pub const DEFAULT_BLUR_RADIUS: u32 = 4;

/// Checks a blur radius (0 means no blur, which the caller handles by not creating one).
pub fn validate_blur_radius(radius: u32) -> Result<()> {
    if radius > MAX_BLUR_RADIUS {
        return Err(Error::setting(
            "blur_radius",
            format!("between 0 and {MAX_BLUR_RADIUS} (0: no blur)"),
            radius,
        ));
    }
    Ok(())
}

/// Which denoise runs after each kernel (and the accumulation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Denoise {
    /// The separable blur of the blur radius: a horizontal and a vertical pass.
    Separable,
    /// One pass of 5 x 5 taps: the default, as accurate or more on the bench scenes at
    /// about half the separable blur's time (BENCHMARKS.md).
    #[default]
    Single,
}

impl Denoise {
    /// The name the command line and reports use: `separable` or `single`.
    pub fn name(self) -> &'static str {
        match self {
            Denoise::Separable => "separable",
            Denoise::Single => "single",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blur_radii_are_checked() {
        assert!(validate_blur_radius(0).is_ok());
        assert!(validate_blur_radius(MAX_BLUR_RADIUS).is_ok());
        assert!(validate_blur_radius(MAX_BLUR_RADIUS + 1).is_err());
    }
}
