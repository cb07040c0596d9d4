//! The AO methods, each described in one place: its name, its kernel, how its cost is
//! counted, which of the settings' counts it reads, whether its radius is clamped in pixels,
//! and its plot colour. Everything else asks the description instead of matching on the
//! method, so a new method touches its shader and [`Method::spec`].

use std::fmt;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::settings::preset::{HorizonSteps, Preset, Quality};
use crate::shaders;

/// An ambient-occlusion method of the conventions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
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
    /// Ray-traced ground truth.
    Reference,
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
    /// The reference's rays, set apart from the screen-space settings.
    Rays,
}

impl CountSlot {
    /// The count this slot takes from `quality`.
    pub fn of(self, quality: &Quality) -> SampleCount {
        match self {
            CountSlot::Samples | CountSlot::Rays => SampleCount::Samples(quality.samples),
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
    /// SPIR-V of the screen-space kernel; `None` for the CPU-side reference.
    pub shader: Option<&'static [u8]>,
    /// SPIR-V of the kernel reading its normals from a normal image; `None` for a method
    /// that uses no normal (ssao) and for the reference.
    pub normals_shader: Option<&'static [u8]>,
    /// SPIR-V of the kernels that also write bent normals, reconstructing normals and reading
    /// them from an image; `None` for a method that has no bent normal (ssao, whose samples
    /// fill a sphere) and for the reference.
    pub bent_normal_shaders: Option<[&'static [u8]; 2]>,
    /// Which count of the settings the kernel reads.
    pub count: CountSlot,
    /// Whether the radius in pixels is clamped to `max_radius_px` (the horizon methods,
    /// whose step count is spread over the projected radius).
    pub clamps_radius_px: bool,
    /// A count far beyond any preset at which the bench measures what the method converges
    /// to (the screen-space limit), if it does.
    pub limit: Option<SampleCount>,
    /// Its colour in plots (sRGB).
    pub plot_rgb: [u8; 3],
}

impl Method {
    /// Every method, in report order.
    pub const ALL: [Method; 5] = [
        Method::Ssao,
        Method::Hemi,
        Method::Hbao,
        Method::Gtao,
        Method::Reference,
    ];

    /// The screen-space methods, computed on the GPU.
    pub const SCREEN_SPACE: [Method; 4] = [Method::Ssao, Method::Hemi, Method::Hbao, Method::Gtao];

    /// The method's description.
    pub const fn spec(self) -> MethodSpec {
        const fn kernel(
            name: &'static str,
            (shader, normals_shader): (&'static [u8], Option<&'static [u8]>),
            bent_normal_shaders: Option<[&'static [u8]; 2]>,
            count: CountSlot,
            plot_rgb: [u8; 3],
        ) -> MethodSpec {
            let horizons = matches!(count, CountSlot::Hbao | CountSlot::Gtao);
            MethodSpec {
                name,
                shader: Some(shader),
                normals_shader,
                bent_normal_shaders,
                count,
                clamps_radius_px: horizons,
                limit: None,
                plot_rgb,
            }
        }
        match self {
            Method::Ssao => kernel(
                "ssao",
                (shaders::SSAO_COMP, None),
                None,
                CountSlot::Samples,
                [214, 39, 40],
            ),
            Method::Hemi => kernel(
                "hemi",
                (shaders::HEMI_COMP, Some(shaders::HEMI_COMP_NORMALS)),
                Some([
                    shaders::HEMI_COMP_BENT_NORMALS,
                    shaders::HEMI_COMP_NORMALS_BENT_NORMALS,
                ]),
                CountSlot::Samples,
                [255, 127, 14],
            ),
            Method::Hbao => kernel(
                "hbao",
                (shaders::HBAO_COMP, Some(shaders::HBAO_COMP_NORMALS)),
                Some([
                    shaders::HBAO_COMP_BENT_NORMALS,
                    shaders::HBAO_COMP_NORMALS_BENT_NORMALS,
                ]),
                CountSlot::Hbao,
                [44, 160, 44],
            ),
            Method::Gtao => MethodSpec {
                limit: Some(SampleCount::Horizons(HorizonSteps::new(32, 32))),
                ..kernel(
                    "gtao",
                    (shaders::GTAO_COMP, Some(shaders::GTAO_COMP_NORMALS)),
                    Some([
                        shaders::GTAO_COMP_BENT_NORMALS,
                        shaders::GTAO_COMP_NORMALS_BENT_NORMALS,
                    ]),
                    CountSlot::Gtao,
                    [31, 119, 180],
                )
            },
            Method::Reference => MethodSpec {
                name: "reference",
                shader: None,
                normals_shader: None,
                bent_normal_shaders: None,
                count: CountSlot::Rays,
                clamps_radius_px: false,
                limit: None,
                plot_rgb: [0, 0, 0],
            },
        }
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
    /// and the one-pass denoise weight its k_A by: gtao, whose k_A is a ratio of sums over
    /// slices (`glsl/gtao.comp`).
    pub fn writes_weight(self) -> bool {
        self == Method::Gtao
    }

    /// Whether this is a GPU kernel (everything but the ray-traced reference).
    pub fn is_screen_space(self) -> bool {
        self.spec().shader.is_some()
    }

    /// The kernel's SPIR-V; an error for the reference, which has none.
    pub fn shader(self) -> Result<&'static [u8]> {
        self.spec().shader.ok_or_else(|| {
            Error::invalid(
                "method",
                format!(
                    "`{}` is ray-traced on the CPU, not a screen-space kernel",
                    self.name()
                ),
            )
        })
    }

    /// The count `preset` sets for this method.
    pub fn preset_count(self, preset: Preset) -> SampleCount {
        self.spec().count.of(&preset.quality())
    }

    /// Parses `none`, `all` (every method, the reference included) or a comma-separated list
    /// of names, without duplicates.
    pub fn parse_list(list: &str) -> Result<Vec<Method>> {
        let list = list.trim();
        if list == "none" {
            return Ok(Vec::new());
        }
        if list == "all" {
            return Ok(Method::ALL.to_vec());
        }
        if list.is_empty() {
            return Err(Error::invalid(
                "method",
                "--method is empty (give ssao, hemi, hbao, gtao, reference, all or none)",
            ));
        }
        let mut methods = Vec::new();
        for name in list.split(',').map(str::trim) {
            let alone = match name {
                "none" => Some("`none` (depth only)"),
                "all" => Some("`all` (every method)"),
                _ => None,
            };
            if let Some(what) = alone {
                return Err(Error::invalid(
                    "method",
                    format!("{what} stands alone in --method; it cannot be combined with other names, got `{list}`"),
                ));
            }
            if name.is_empty() {
                return Err(Error::invalid(
                    "method",
                    format!("--method has an empty name in `{list}`"),
                ));
            }
            let Some(method) = Method::ALL.into_iter().find(|m| m.name() == name) else {
                let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
                return Err(Error::invalid(
                    "method",
                    format!(
                        "unknown method `{name}` in --method (choose from {}, all, none)",
                        names.join(", ")
                    ),
                ));
            };
            if !methods.contains(&method) {
                methods.push(method);
            }
        }
        Ok(methods)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_parse() {
        assert!(Method::parse_list("none").unwrap().is_empty());
        assert_eq!(Method::parse_list("all").unwrap(), Method::ALL);
        assert_eq!(
            Method::parse_list("hemi, ssao,hemi").unwrap(),
            [Method::Hemi, Method::Ssao]
        );
        let err = Method::parse_list("ssao,fancy").unwrap_err().to_string();
        assert!(err.contains("`fancy`"), "{err}");
        assert_eq!(
            Method::parse_list("none,ssao").unwrap_err().to_string(),
            "invalid method: `none` (depth only) stands alone in --method; it cannot be \
             combined with other names, got `none,ssao`"
        );
        let err = Method::parse_list("gtao,all").unwrap_err().to_string();
        assert!(err.contains("`all` (every method) stands alone"), "{err}");
        let err = Method::parse_list("gtao,,ssao").unwrap_err().to_string();
        assert!(err.contains("empty name in `gtao,,ssao`"), "{err}");
        assert!(!Method::Reference.is_screen_space());
        assert!(Method::Reference.shader().is_err());
    }

    #[test]
    fn descriptions_agree_with_the_method_lists() {
        let screen: Vec<Method> = Method::ALL
            .into_iter()
            .filter(|m| m.is_screen_space())
            .collect();
        assert_eq!(screen, Method::SCREEN_SPACE);
        let clamped: Vec<&str> = Method::ALL
            .into_iter()
            .filter(|m| m.spec().clamps_radius_px)
            .map(Method::name)
            .collect();
        assert_eq!(clamped, ["hbao", "gtao"]);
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
