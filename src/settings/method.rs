//! The AO methods, each described in one place ([`MethodSpec`]): its name, its kernels,
//! which of the settings' counts it reads, whether its radius is clamped in pixels, whether
//! it writes the weight image and can take half slices, its limit count, its plot colour
//! and its C value. Everything else asks the description instead of matching on the
//! method, so a new method is a variant, its place in [`Method::ALL`], its arm of
//! [`Method::spec`] and its shader (docs/methods.md, "Adding a method"). The ray-traced
//! reference is no method of the library: the lab, which casts it, has its own list of
//! what a run computes.

use std::fmt;

use serde::{Serialize, Serializer};

use crate::settings::preset::{HorizonSteps, Preset, Quality};
use crate::shaders;

/// A screen-space ambient-occlusion method: a GPU kernel over the depth buffer.
///
/// It serializes as its name ([`MethodSpec::name`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Method {
    /// Crytek SSAO: samples in a sphere, no normals.
    Ssao,
    /// Normal-oriented hemisphere SSAO.
    Hemi,
    /// Horizon-based AO (Bavoil and Sainz).
    Hbao,
    /// Ground-truth-based horizon AO (Jimenez et al.).
    Gtao,
}

/// Which of the settings' sample counts a method takes
/// ([`crate::settings::AoSettings::count`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CountSlot {
    /// `samples`: points per pixel.
    Samples,
    /// `hbao`: directions x steps.
    Hbao,
    /// `gtao`: slices x steps per side.
    Gtao,
}

impl CountSlot {
    /// The count this slot takes from `quality`.
    pub fn of(self, quality: &Quality) -> SampleCount {
        match self {
            CountSlot::Samples => SampleCount::Samples(quality.samples),
            CountSlot::Hbao => SampleCount::Horizons(quality.hbao),
            CountSlot::Gtao => SampleCount::Horizons(quality.gtao),
        }
    }
}

/// How much sampling a method does per pixel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(untagged)]
pub enum SampleCount {
    /// Points per pixel.
    Samples(u32),
    /// Directions (slices) x steps per direction (per side).
    Horizons(HorizonSteps),
}

impl fmt::Display for SampleCount {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SampleCount::Samples(n) => write!(f, "{n} samples"),
            SampleCount::Horizons(h) => write!(f, "{} x {}", h.directions, h.steps),
        }
    }
}

/// Everything the program needs to know about one method.
#[derive(Debug, Clone, Copy)]
pub struct MethodSpec {
    /// The lowercase name the CLI, files and reports use.
    pub name: &'static str,
    /// SPIR-V of the kernel, reconstructing normals from depth (if it uses them).
    pub shader: &'static [u8],
    /// SPIR-V of the kernel reading its normals from a normal image; `None` for a method
    /// that uses no normal (ssao).
    pub normals_shader: Option<&'static [u8]>,
    /// SPIR-V of the kernels that also write bent normals, reconstructing normals and reading
    /// them from an image; `None` for a method that has no bent normal (ssao, whose samples
    /// fill a sphere).
    pub bent_normal_shaders: Option<[&'static [u8]; 2]>,
    /// Which count of the settings the kernel reads.
    pub count: CountSlot,
    /// Whether the radius in pixels is clamped to `max_radius_px` (the horizon methods,
    /// whose step count is spread over the projected radius).
    pub clamps_radius_px: bool,
    /// Whether the kernel also writes each pixel's k_A with its weight into the weight image
    /// (its shader defines `KERNEL_WEIGHT`), which the accumulation and the one-pass denoise
    /// then weight k_A by: gtao, whose k_A is a ratio of sums over slices
    /// (`glsl/gtao.comp`).
    pub writes_weight: bool,
    /// Whether, under temporal accumulation, its slices may be halves, each sampled on one
    /// side with the steps of both (its shader reads `SPEC_HALF_SLICES`): gtao. When they
    /// are is [`crate::settings::AoSettings::half_slices`].
    pub half_slices: bool,
    /// A count far beyond any preset at which the bench measures what the method converges
    /// to (the screen-space limit), if it does.
    pub limit: Option<SampleCount>,
    /// The method's slab behind each depth sample is [`crate::settings::AoSettings::thickness`]
    /// times this (times R): the setting describes the scene's occluders, and each horizon
    /// model reads a slab its own way. gtao takes the part of each slab inside the R-sphere,
    /// so its slab is the occluder's own depth (1); hbao weighs each sample by
    /// 1 - r^2 / R^2 and counts a sample only while its front lies within R, so the same
    /// occluders need a slab twice as deep (2). Both factors are the best over the bench's
    /// real-content set (docs/methods.md, "Thickness").
    pub slab_scale: f64,
    /// Its colour in plots (sRGB).
    pub plot_rgb: [u8; 3],
    /// Its `VkaoMethod` value in the C API (`include/vkao.h`, whose enumerators a test of
    /// `capi/` checks against these); `None` for a method the C API does not offer.
    pub c_value: Option<u32>,
}

impl Method {
    /// Every method, in report order.
    pub const ALL: [Method; 4] = [Method::Ssao, Method::Hemi, Method::Hbao, Method::Gtao];

    /// The method's description.
    pub const fn spec(self) -> MethodSpec {
        /// What every kernel's description starts from.
        const KERNEL: MethodSpec = MethodSpec {
            name: "",
            shader: &[],
            normals_shader: None,
            bent_normal_shaders: None,
            count: CountSlot::Samples,
            clamps_radius_px: false,
            writes_weight: false,
            half_slices: false,
            limit: None,
            slab_scale: 1.0,
            plot_rgb: [0, 0, 0],
            c_value: None,
        };
        let mut spec = match self {
            Method::Ssao => MethodSpec {
                name: "ssao",
                shader: shaders::SSAO_COMP,
                count: CountSlot::Samples,
                plot_rgb: [214, 39, 40],
                c_value: Some(0),
                ..KERNEL
            },
            Method::Hemi => MethodSpec {
                name: "hemi",
                shader: shaders::HEMI_COMP,
                normals_shader: Some(shaders::HEMI_COMP_NORMALS),
                bent_normal_shaders: Some([
                    shaders::HEMI_COMP_BENT_NORMALS,
                    shaders::HEMI_COMP_NORMALS_BENT_NORMALS,
                ]),
                count: CountSlot::Samples,
                plot_rgb: [255, 127, 14],
                c_value: Some(1),
                ..KERNEL
            },
            Method::Hbao => MethodSpec {
                name: "hbao",
                shader: shaders::HBAO_COMP,
                normals_shader: Some(shaders::HBAO_COMP_NORMALS),
                bent_normal_shaders: Some([
                    shaders::HBAO_COMP_BENT_NORMALS,
                    shaders::HBAO_COMP_NORMALS_BENT_NORMALS,
                ]),
                count: CountSlot::Hbao,
                slab_scale: 2.0,
                plot_rgb: [44, 160, 44],
                c_value: Some(2),
                ..KERNEL
            },
            Method::Gtao => MethodSpec {
                name: "gtao",
                shader: shaders::GTAO_COMP,
                normals_shader: Some(shaders::GTAO_COMP_NORMALS),
                bent_normal_shaders: Some([
                    shaders::GTAO_COMP_BENT_NORMALS,
                    shaders::GTAO_COMP_NORMALS_BENT_NORMALS,
                ]),
                count: CountSlot::Gtao,
                writes_weight: true,
                half_slices: true,
                limit: Some(SampleCount::Horizons(HorizonSteps::new(32, 32))),
                plot_rgb: [31, 119, 180],
                c_value: Some(3),
                ..KERNEL
            },
        };
        // The horizon methods spread their steps over the projected radius.
        spec.clamps_radius_px = matches!(spec.count, CountSlot::Hbao | CountSlot::Gtao);
        spec
    }

    /// The lowercase name, as the CLI, files and reports use it.
    pub fn name(self) -> &'static str {
        self.spec().name
    }

    /// Whether the method's kernel computes bent normals (hemi, hbao and gtao).
    pub fn has_bent_normals(self) -> bool {
        self.spec().bent_normal_shaders.is_some()
    }

    /// Whether the method's kernel also writes each pixel's weight, which the accumulation
    /// and the one-pass denoise weight its k_A by ([`MethodSpec::writes_weight`]).
    pub fn writes_weight(self) -> bool {
        self.spec().writes_weight
    }

    /// The count `preset` sets for this method.
    pub fn preset_count(self, preset: Preset) -> SampleCount {
        self.spec().count.of(&preset.quality())
    }

    /// The method of a [`Self::name`], if there is one.
    pub fn named(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }
}

impl Serialize for Method {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_c_values_are_unique_and_find_their_method() {
        for method in Method::ALL {
            assert_eq!(Method::named(method.name()), Some(method));
            let same_value = |m: &Method| m.spec().c_value == method.spec().c_value;
            let shared = Method::ALL.iter().filter(|m| same_value(m)).count();
            assert!(method.spec().c_value.is_none() || shared == 1, "{method:?}");
        }
        assert_eq!(Method::named("reference"), None);
        assert_eq!(Method::named("GTAO"), None);
    }

    #[test]
    fn descriptions_agree_with_the_method_lists() {
        let clamped: Vec<&str> = Method::ALL
            .into_iter()
            .filter(|m| m.spec().clamps_radius_px)
            .map(Method::name)
            .collect();
        assert_eq!(clamped, ["hbao", "gtao"]);
        let weighted: Vec<&str> = Method::ALL
            .into_iter()
            .filter(|m| m.writes_weight())
            .map(Method::name)
            .collect();
        assert_eq!(weighted, ["gtao"]);
        let halved: Vec<&str> = Method::ALL
            .into_iter()
            .filter(|m| m.spec().half_slices)
            .map(Method::name)
            .collect();
        assert_eq!(halved, ["gtao"]);
        assert_eq!(
            Method::Gtao.preset_count(Preset::Medium).to_string(),
            "1 x 8"
        );
        assert_eq!(
            Method::Hemi.preset_count(Preset::Low).to_string(),
            "8 samples"
        );
    }
}
