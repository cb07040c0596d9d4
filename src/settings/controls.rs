//! The artistic controls the peers offer (HBAO+'s power, CACAO's intensity, a fade with
//! distance, the blur's sharpness), all off by default.
//!
//! **Any value other than the default departs from the reference**: vkao's k_A is the
//! physical cosine-weighted visibility within R that the ray-traced reference computes, and
//! these controls reshape it for looks. `vkao bench` reports, per configuration, the power
//! that brings the output closest to the reference (`power_fit`), so that a hand-tuned power
//! can be read for what it is: a correction of the method's bias on that scene.
//!
//! With `k` the AO after the kernel, the accumulation and the blur, and `L` the pixel's
//! linear view depth, the output is ([`Controls::apply`], `glsl/controls.comp`)
//!
//! ```text
//!     a = clamp(1 - intensity * (1 - k^power), 0, 1)
//!     t = clamp((L - fade.near) / (fade.far - fade.near), 0, 1)     (0 without a fade)
//!     out = a + (1 - a) * t
//! ```
//!
//! so that 1 stays exactly 1 (open surfaces and background are untouched) and AO fades out
//! to 1 between the two distances. The blur's sharpness scales its depth term instead: a
//! neighbour's weight falls to zero at `1 / blur_sharpness` times the default depth
//! deviation (0: depth is ignored, background still excluded). Power, intensity and fade
//! are applied by each method's last pass (the blur's vertical pass, the half-resolution
//! upsample, or a pass of their own where neither runs), in a pipeline variant built only
//! when one of them is not its default: the default frame builds the pipelines and records
//! the passes it did before the controls existed, and gives the same images bit for bit.

use crate::error::{Error, Result};

/// The range of [`Controls::power`].
pub const POWER_RANGE: (f64, f64) = (0.0625, 16.0);
/// The largest [`Controls::intensity`].
pub const MAX_INTENSITY: f64 = 8.0;
/// The largest [`Controls::blur_sharpness`].
pub const MAX_BLUR_SHARPNESS: f64 = 64.0;

/// AO fading out to 1 between two linear view depths (world units).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Fade {
    /// Where the fade starts: AO is untouched up to here.
    pub near: f64,
    /// Where it ends: AO is 1 from here on.
    pub far: f64,
}

/// The artistic controls ([module docs](self)); the default leaves k_A physical.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Controls {
    /// The exponent of k_A (1: off).
    pub power: f64,
    /// How much of the occlusion is kept, `1 - intensity * (1 - k)` (1: off; 0 removes AO).
    pub intensity: f64,
    /// Fade to 1 with distance (`None`: off).
    pub fade: Option<Fade>,
    /// The blur's depth sharpness (1: the default depth term).
    pub blur_sharpness: f64,
}

impl Default for Controls {
    fn default() -> Self {
        Controls {
            power: 1.0,
            intensity: 1.0,
            fade: None,
            blur_sharpness: 1.0,
        }
    }
}

impl Controls {
    /// Whether power, intensity and fade leave k_A as it is (so no pass applies them).
    pub fn leaves_k_a(&self) -> bool {
        self.power == 1.0 && self.intensity == 1.0 && self.fade.is_none()
    }

    /// The output for AO `k` at linear depth `depth` (the shader's formula, in f64).
    pub fn apply(&self, k: f64, depth: f64) -> f64 {
        let a = (1.0 - self.intensity * (1.0 - k.powf(self.power))).clamp(0.0, 1.0);
        let t = self.fade.map_or(0.0, |f| {
            ((depth - f.near) / (f.far - f.near)).clamp(0.0, 1.0)
        });
        a + (1.0 - a) * t
    }

    /// Checks every control against its range; an error names the setting.
    pub fn validate(&self) -> Result<()> {
        let (low, high) = POWER_RANGE;
        if !(self.power.is_finite() && (low..=high).contains(&self.power)) {
            return Err(Error::setting(
                "controls.power",
                format!("between {low} and {high} (1: off)"),
                self.power,
            ));
        }
        if !(self.intensity.is_finite() && (0.0..=MAX_INTENSITY).contains(&self.intensity)) {
            return Err(Error::setting(
                "controls.intensity",
                format!("between 0 and {MAX_INTENSITY} (1: off)"),
                self.intensity,
            ));
        }
        if let Some(Fade { near, far }) = self.fade {
            if !(near.is_finite() && far.is_finite() && near >= 0.0 && far > near) {
                return Err(Error::setting(
                    "controls.fade",
                    "two finite distances 0 <= near < far",
                    format!("{near},{far}"),
                ));
            }
        }
        let sharpness = self.blur_sharpness;
        if !(sharpness.is_finite() && (0.0..=MAX_BLUR_SHARPNESS).contains(&sharpness)) {
            return Err(Error::setting(
                "controls.blur_sharpness",
                format!("between 0 and {MAX_BLUR_SHARPNESS} (1: the default)"),
                sharpness,
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_is_the_identity_and_one_stays_one() {
        let off = Controls::default();
        assert!(off.leaves_k_a() && off.validate().is_ok());
        assert_eq!(off.apply(0.37, 5.0), 0.37);
        let all = Controls {
            power: 2.0,
            intensity: 0.5,
            fade: Some(Fade {
                near: 1.0,
                far: 3.0,
            }),
            blur_sharpness: 4.0,
        };
        assert!(!all.leaves_k_a());
        assert_eq!(all.apply(1.0, 0.5), 1.0);
        // 0.6^2 = 0.36; 1 - 0.5 * 0.64 = 0.68; halfway through the fade: 0.84.
        assert!((all.apply(0.6, 2.0) - 0.84).abs() < 1e-12);
        assert_eq!(all.apply(0.6, 3.5), 1.0);
        assert!((all.apply(0.6, 0.5) - 0.68).abs() < 1e-12);
        // Intensity above 1 clamps at 0.
        let strong = Controls {
            intensity: 4.0,
            ..off
        };
        assert_eq!(strong.apply(0.5, 1.0), 0.0);
        // Only the blur's sharpness changed: no pass needed.
        assert!(Controls {
            blur_sharpness: 0.0,
            ..off
        }
        .leaves_k_a());
    }

    #[test]
    fn out_of_range_controls_are_refused() {
        let off = Controls::default();
        let fade = |near, far| Some(Fade { near, far });
        for bad in [
            Controls { power: 0.0, ..off },
            Controls {
                power: f64::NAN,
                ..off
            },
            Controls {
                intensity: -0.1,
                ..off
            },
            Controls {
                fade: fade(2.0, 2.0),
                ..off
            },
            Controls {
                fade: fade(-1.0, 2.0),
                ..off
            },
            Controls {
                fade: fade(1.0, f64::INFINITY),
                ..off
            },
            Controls {
                blur_sharpness: 65.0,
                ..off
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
    }
}
