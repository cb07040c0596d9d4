//! What a frame renders: the view (size, camera, projection, guard band) and the AO
//! configuration (methods, radius, quality, thickness, blur, depth tile), each checked before
//! anything is created. Plain data and their checks: the passes turn them into constants.

pub mod controls;
pub mod denoise;
pub mod method;
pub mod noise;
pub mod normals;
pub mod preset;
pub mod resolution;
pub mod tile;

pub use crate::view::FrameSettings;

use crate::error::{Error, Result};
use crate::settings::controls::Controls;
use crate::settings::denoise::{validate_blur_radius, Denoise, DEFAULT_BLUR_RADIUS};
use crate::settings::method::{Method, SampleCount};
use crate::settings::normals::NormalSource;
use crate::settings::preset::{HorizonSteps, Preset, Quality};
use crate::settings::resolution::Resolution;
use crate::settings::tile::DepthTile;
use crate::view::precision::{MAX_RADIUS, MIN_RADIUS};

/// The most samples per pixel `ssao` and `hemi` take.
pub const MAX_SAMPLES: u32 = 1024;
/// The most directions (slices for gtao) `hbao` and `gtao` take.
pub const MAX_DIRECTIONS: u32 = 64;
/// The most steps per direction (per side for gtao) `hbao` and `gtao` take.
pub const MAX_STEPS: u32 = 64;

/// The most frames temporal accumulation averages over.
pub const MAX_TEMPORAL_FRAMES: u32 = 256;

/// Which AO methods to compute and how.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AoSettings {
    /// The methods to compute; empty computes no AO.
    pub methods: Vec<Method>,
    /// Occlusion radius in world units.
    pub radius: f64,
    /// Samples per pixel of `ssao` and `hemi`.
    pub samples: u32,
    /// Directions x steps of `hbao`.
    pub hbao: HorizonSteps,
    /// Slices x steps per side of `gtao`.
    pub gtao: HorizonSteps,
    /// The most pixels R may project to in `hbao` and `gtao` at a point's depth (bounds
    /// their cost up close). Off the view axis gtao's slices reach that times 1 / sqrt(1 -
    /// (v . d)^2), as the R-sphere's projection does (at most 4 times).
    pub max_radius_px: f64,
    /// Occluder thickness behind each depth sample, as a fraction of R; `None` is infinitely
    /// thick (the classic heightfield). Each horizon method scales it to its own model
    /// ([`crate::settings::method::MethodSpec::slab_scale`]). The default, 0.5, is the best
    /// over a set of real modelled scenes (furnished rooms, a house, an arcade).
    pub thickness: Option<f64>,
    /// Tangent bias angle of hbao and gtao, degrees: samples less than this above the tangent
    /// plane do not occlude.
    pub bias_degrees: f64,
    /// Bilateral blur radius in pixels, for a frame on its own; 0 means no blur passes at
    /// all. With temporal accumulation the blur runs at half of it
    /// ([`Self::blur_radius_run`]).
    pub blur_radius: u32,
    /// How the AO is denoised while the blur radius is not 0: the separable blur of that
    /// radius, or one pass of 5 x 5 taps ([`crate::settings::denoise`]), which under temporal
    /// accumulation also accumulates; at half resolution always the separable blur
    /// ([`Self::denoise_run`]).
    pub denoise: Denoise,
    /// How the kernels read depth: shared-memory tile size, or direct fetches.
    pub tile: DepthTile,
    /// Where hemi, hbao and gtao take normals from: reconstructed from depth, or a normal
    /// image (the engine's, or in vkao's own frame its prepass's geometric normals).
    pub normals: NormalSource,
    /// Temporal accumulation: the most frames each pixel averages over (reprojected through
    /// the camera's motion, restarted where the surface was not seen); 0 turns the pass off.
    pub temporal_frames: u32,
    /// The artistic controls (power, intensity, fade, blur sharpness): the default leaves
    /// k_A physical; any other value departs from the reference ([`crate::settings::controls`]).
    pub controls: Controls,
    /// Where the kernels run: at the depth image's size, or at half its width and height
    /// with a depth-aware upsample after the blur ([`crate::settings::resolution`]).
    pub resolution: Resolution,
    /// Whether hemi, hbao and gtao also write each pixel's bent normal (the cosine-weighted
    /// mean of the directions their samples found open, view space); ssao has none.
    pub bent_normals: bool,
}

impl Default for AoSettings {
    fn default() -> Self {
        AoSettings::from_preset(Preset::Medium)
    }
}

impl AoSettings {
    /// No methods, R = 1, and the preset's sample counts, with the other defaults.
    pub fn from_preset(preset: Preset) -> Self {
        let Quality {
            samples,
            hbao,
            gtao,
        } = preset.quality();
        AoSettings {
            methods: Vec::new(),
            radius: 1.0,
            samples,
            hbao,
            gtao,
            max_radius_px: 128.0,
            thickness: Some(0.5),
            bias_degrees: 0.0,
            blur_radius: DEFAULT_BLUR_RADIUS,
            denoise: Denoise::default(),
            tile: DepthTile::default(),
            normals: NormalSource::Depth,
            temporal_frames: 0,
            controls: Controls::default(),
            resolution: Resolution::Full,
            bent_normals: false,
        }
    }

    /// Checks every value against its range (radius, counts, max radius, thickness, bias,
    /// blur radius, controls); the depth tile is checked against the device elsewhere. An error names
    /// the field ([`Error::Setting`]).
    pub fn validate(&self) -> Result<()> {
        if !(self.radius.is_finite() && self.radius > 0.0) {
            return Err(Error::setting("radius", "positive and finite", self.radius));
        }
        // Bounds that need no scene: what f32 can square in the kernels.
        let radius = self.radius;
        if radius > MAX_RADIUS {
            return Err(Error::invalid(
                "radius",
                format!(
                    "`radius` {radius:e} is beyond what 32-bit floats can square in the kernels; use at most {MAX_RADIUS:e} (any R beyond the scene's size gives the same image)"
                ),
            ));
        }
        if radius < MIN_RADIUS {
            return Err(Error::invalid(
                "radius",
                format!(
                    "`radius` {radius:e} is below what 32-bit floats can square in the kernels; use at least {MIN_RADIUS:e} (with a scene scaled towards 1)"
                ),
            ));
        }
        if !(1..=MAX_SAMPLES).contains(&self.samples) {
            return Err(Error::setting(
                "samples",
                format!("between 1 and {MAX_SAMPLES}"),
                self.samples,
            ));
        }
        for ((directions, steps_name), steps) in [
            (("hbao.directions", "hbao.steps"), self.hbao),
            (("gtao.directions", "gtao.steps"), self.gtao),
        ] {
            if !(1..=MAX_DIRECTIONS).contains(&steps.directions) {
                return Err(Error::setting(
                    directions,
                    format!("between 1 and {MAX_DIRECTIONS}"),
                    steps.directions,
                ));
            }
            if !(1..=MAX_STEPS).contains(&steps.steps) {
                return Err(Error::setting(
                    steps_name,
                    format!("between 1 and {MAX_STEPS}"),
                    steps.steps,
                ));
            }
        }
        if !(self.max_radius_px.is_finite() && self.max_radius_px >= 1.0) {
            return Err(Error::setting(
                "max_radius_px",
                "at least 1",
                self.max_radius_px,
            ));
        }
        if let Some(t) = self.thickness {
            // The kernels take it in f32: one that rounds to 0 there would read as no slab.
            if !(t.is_finite() && t > 0.0 && (t as f32).is_normal()) {
                return Err(Error::setting(
                    "thickness",
                    "positive (at least 1.2e-38, a normal 32-bit float), or infinite (`inf`)",
                    t,
                ));
            }
        }
        if !(self.bias_degrees.is_finite() && (0.0..=60.0).contains(&self.bias_degrees)) {
            return Err(Error::setting(
                "bias_degrees",
                "between 0 and 60 degrees",
                self.bias_degrees,
            ));
        }
        if self.temporal_frames > MAX_TEMPORAL_FRAMES {
            return Err(Error::setting(
                "temporal_frames",
                format!("between 0 and {MAX_TEMPORAL_FRAMES} (0: no accumulation)"),
                self.temporal_frames,
            ));
        }
        self.controls.validate()?;
        // Bent normals are not upsampled.
        if self.bent_normals && self.resolution == Resolution::Half {
            return Err(Error::setting(
                "resolution",
                "`full` with bent normals",
                "half",
            ));
        }
        validate_blur_radius(self.blur_radius)
    }

    /// The radius the blur runs at: [`Self::blur_radius`], or half of it (rounded up) with
    /// temporal accumulation, which takes over the rest of the smoothing. Measured along
    /// camera paths against the reference (docs/optimisation-log.md), accumulation under the full
    /// blur smooths twice and loses contact shadows; under half of it, it is the more
    /// accurate on every path measured.
    pub fn blur_radius_run(&self) -> u32 {
        if self.temporal_frames > 0 {
            self.blur_radius.div_ceil(2)
        } else {
            self.blur_radius
        }
    }

    /// The denoise that runs: none while the blur radius is 0; the separable blur at half
    /// resolution (at half its radius there: the 5 x 5 pass at half size spans 10 x 10 full
    /// pixels and washes out contact shadows, measured in docs/bench/denoise.md); otherwise
    /// [`Self::denoise`]. Under temporal accumulation the one-pass denoise is also the
    /// accumulation's pass (a pixel with history under its 3 x 3 box), and the
    /// separable blur runs after the accumulation's own pass at half its radius
    /// ([`Self::blur_radius_run`]).
    pub fn denoise_run(&self) -> Option<Denoise> {
        match (self.blur_radius, self.resolution) {
            (0, _) => None,
            (_, Resolution::Half) => Some(Denoise::Separable),
            (_, Resolution::Full) => Some(self.denoise),
        }
    }

    /// Whether the AO is denoised by the one-pass denoise (into which the kernels then
    /// write through the blur's temporary).
    pub fn denoises_in_one_pass(&self) -> bool {
        self.denoise_run() == Some(Denoise::Single)
    }

    /// Whether `method`'s slices are halves, each sampled on one side with the steps of both
    /// (gtao under temporal accumulation): the frames turn the slices over a whole turn, so
    /// their halves cover both sides, and a frame's samples lie twice as close along their
    /// side. Averaging over frames removes noise but not what falls between a slice's steps
    /// in every frame; against the reference accumulated gtao medium comes within 0.0022 of
    /// one frame of 32 x 32 (or below it) on every bench scene, for the same samples a
    /// frame (docs/optimisation-log.md). A frame on its own keeps whole slices: its directions must
    /// cover both sides at once; so do bent normals, which are not accumulated. Only a
    /// method whose description says so takes them ([`crate::settings::method::MethodSpec::half_slices`]).
    pub fn half_slices(&self, method: Method) -> bool {
        method.spec().half_slices && self.temporal_frames > 0 && !self.bent_normals
    }

    /// The sample counts of every slot (what a [`Preset`] sets).
    pub fn quality(&self) -> Quality {
        Quality {
            samples: self.samples,
            hbao: self.hbao,
            gtao: self.gtao,
        }
    }

    /// Sets the sample counts of every slot to `quality`'s.
    pub fn set_quality(&mut self, quality: Quality) {
        let Quality {
            samples,
            hbao,
            gtao,
        } = quality;
        (self.samples, self.hbao, self.gtao) = (samples, hbao, gtao);
    }

    /// These settings with the sample counts of `quality`.
    pub fn with_quality(mut self, quality: Quality) -> AoSettings {
        self.set_quality(quality);
        self
    }

    /// The sampling `method` does with these settings.
    pub fn count(&self, method: Method) -> SampleCount {
        method.spec().count.of(&self.quality())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_ao_settings_are_rejected() {
        let ok = AoSettings::default();
        assert!(ok.validate().is_ok());
        let bad = [
            AoSettings {
                radius: -1.0,
                ..ok.clone()
            },
            AoSettings {
                samples: 0,
                ..ok.clone()
            },
            AoSettings {
                hbao: HorizonSteps::new(0, 4),
                ..ok.clone()
            },
            AoSettings {
                gtao: HorizonSteps::new(4, 65),
                ..ok.clone()
            },
            AoSettings {
                max_radius_px: 0.5,
                ..ok.clone()
            },
            AoSettings {
                thickness: Some(0.0),
                ..ok.clone()
            },
            AoSettings {
                bias_degrees: 90.0,
                ..ok.clone()
            },
            AoSettings {
                blur_radius: 99,
                ..ok.clone()
            },
            // Bent normals are computed at full resolution only.
            AoSettings {
                bent_normals: true,
                resolution: Resolution::Half,
                ..ok.clone()
            },
        ];
        for settings in bad {
            assert!(settings.validate().is_err(), "{settings:?}");
        }
        // What f32 can square in the kernels, checked with no scene at hand (an engine's).
        let huge = AoSettings {
            radius: 1e19,
            ..ok.clone()
        };
        let text = huge.validate().unwrap_err().to_string();
        assert!(text.contains("`radius` 1e19 is beyond"), "{text}");
        assert!(AoSettings {
            radius: 1e18,
            ..ok.clone()
        }
        .validate()
        .is_ok());
        // Below 1e-18, R squared leaves f32's normal range and the kernels read black.
        // A thickness that rounds to 0 in f32 would read as no slab at all.
        let thin = AoSettings {
            thickness: Some(1e-300),
            ..ok.clone()
        };
        assert!(thin.validate().is_err());
        for tiny in [1e-19, 1e-40, 5e-324] {
            let text = AoSettings {
                radius: tiny,
                ..ok.clone()
            }
            .validate()
            .unwrap_err()
            .to_string();
            assert!(
                text.contains("is below what 32-bit floats can square"),
                "{text}"
            );
        }
        assert!(AoSettings {
            radius: 1e-18,
            ..ok
        }
        .validate()
        .is_ok());
    }

    #[test]
    fn quality_round_trips_through_the_settings() {
        let high = Preset::High.quality();
        let ao = AoSettings::default().with_quality(high);
        assert_eq!(ao, AoSettings::from_preset(Preset::High));
        assert_eq!(ao.quality(), high);
        assert_ne!(AoSettings::default().quality(), high);
    }
}
