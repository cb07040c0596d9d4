//! The documents the commands write (`report.json`, `bench.json`, `timing.json`,
//! `stress.json`), one struct each, all starting with the same run header.

use serde::{Serialize, Serializer};

use crate::cpu::Cpu;
use crate::method::LabMethod;
use crate::report::coverage::Coverage;
use crate::report::metrics::ErrorReport;
use crate::timing::variant::KernelVariant;
use vkao::headless::Scene;
use vkao::pass_id::PassStats;
use vkao::settings::method::Method;
use vkao::settings::{AoSettings, FrameSettings};
use vkao::view::{Camera, Far, Projection};
use vkao::vk::DeviceInfo;

/// The commit the binary was built from, where the build could tell.
pub const COMMIT: Option<&str> = option_env!("VKAO_COMMIT");

/// What every document starts with.
#[derive(Debug, Clone, Serialize)]
pub struct RunHeader {
    /// The crate's version.
    pub vkao_version: &'static str,
    /// The commit built from, if known.
    pub commit: Option<&'static str>,
    /// The device measured.
    pub device: DeviceSummary,
    /// The CPU the run ran on (lavapipe's device string is the same on very different
    /// ones).
    pub cpu: Cpu,
}

impl RunHeader {
    /// The header of a run on `device`.
    pub fn new(device: &DeviceInfo) -> RunHeader {
        RunHeader {
            vkao_version: env!("CARGO_PKG_VERSION"),
            commit: COMMIT,
            device: DeviceSummary {
                name: device.name.clone(),
                driver: device.driver.clone(),
            },
            cpu: Cpu::this_machine(),
        }
    }
}

/// The device, as the driver names it.
#[derive(Debug, Clone, Serialize)]
pub struct DeviceSummary {
    /// The device's name.
    pub name: String,
    /// The driver's name and version.
    pub driver: String,
}

/// The scene of a run.
#[derive(Debug, Clone, Serialize)]
pub struct SceneSummary {
    /// What `--scene` said.
    pub name: String,
    /// Vertex count.
    pub vertices: usize,
    /// Triangle count.
    pub triangles: usize,
}

impl SceneSummary {
    /// The summary of `scene`.
    pub fn of(scene: &Scene) -> SceneSummary {
        SceneSummary {
            name: scene.name.clone(),
            vertices: scene.mesh.positions.len(),
            triangles: scene.mesh.triangles.len(),
        }
    }
}

/// The camera, with the field of view.
#[derive(Debug, Clone, Serialize)]
pub struct CameraSummary {
    /// Eye position.
    pub eye: glam::DVec3,
    /// Look-at target.
    pub target: glam::DVec3,
    /// Up direction.
    pub up: glam::DVec3,
    /// Full vertical field of view, degrees.
    pub fov_y_degrees: f64,
}

/// The projection and its depth convention.
#[derive(Debug, Clone, Serialize)]
pub struct ProjectionSummary {
    /// Near plane distance.
    pub near: f64,
    /// Far plane (a number, or `"inf"`).
    pub far: Far,
    /// `standard-z` or `reversed-z`.
    pub depth_convention: &'static str,
    /// `finite` or `infinite`.
    pub far_plane: &'static str,
    /// The depth format of the prepass.
    pub depth_format: &'static str,
    /// The stored depth range.
    pub depth_range: [f64; 2],
    /// Where the view axis lands in NDC (`--off-centre`; 0, 0 for a centred view).
    pub off_centre: [f64; 2],
}

/// Image size in pixels, without the guard band.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Resolution {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
}

/// Scene, camera, projection and size of a run that renders one view.
#[derive(Debug, Clone, Serialize)]
pub struct ViewSummary {
    /// The scene.
    pub scene: SceneSummary,
    /// The camera.
    pub camera: CameraSummary,
    /// The projection.
    pub projection: ProjectionSummary,
    /// The image size.
    pub resolution: Resolution,
    /// Pixels rendered around the view on each side.
    pub guard_band: u32,
}

impl ViewSummary {
    /// The summary of `scene` seen as `settings` says.
    pub fn new(scene: &Scene, settings: &FrameSettings) -> ViewSummary {
        let Camera { eye, target, up } = settings.camera;
        let Projection {
            fov_y_degrees,
            near,
            far,
            reverse_z,
        } = settings.projection;
        ViewSummary {
            scene: SceneSummary::of(scene),
            camera: CameraSummary {
                eye,
                target,
                up,
                fov_y_degrees,
            },
            projection: ProjectionSummary {
                near,
                far,
                depth_convention: if reverse_z {
                    "reversed-z"
                } else {
                    "standard-z"
                },
                far_plane: match far {
                    Far::Finite(_) => "finite",
                    Far::Infinite => "infinite",
                },
                depth_format: "D32_SFLOAT",
                depth_range: [0.0, 1.0],
                off_centre: settings.off_centre,
            },
            resolution: Resolution {
                width: settings.width,
                height: settings.height,
            },
            guard_band: settings.guard_band,
        }
    }
}

/// The reference's run.
#[derive(Debug, Clone, Serialize)]
pub struct ReferenceSummary {
    /// Rays per pixel.
    pub spp: u32,
    /// Seed of the sample pattern.
    pub seed: u64,
    /// Wall-clock seconds of the ray casting (0 from the cache).
    pub seconds: f64,
    /// Rays cast.
    pub rays: u64,
    /// Rays per second.
    pub rays_per_second: f64,
    /// Whether the image came from the cache.
    pub from_cache: bool,
}

/// Validation-layer messages counted over the run.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ValidationSummary {
    /// Warnings delivered.
    pub warnings: usize,
    /// Errors delivered.
    pub errors: usize,
}

/// The AO settings a run used, with the kernel variant that ran in the kernel slot: the
/// engine's settings as they serialize, plus `variant` and `tile.skip_empty` (the
/// measurement knobs, which live apart from the engine's types).
#[derive(Debug, Clone)]
pub struct RunSettings {
    /// The AO settings.
    pub ao: AoSettings,
    /// What ran in the kernel slot.
    pub variant: KernelVariant,
}

impl RunSettings {
    /// `ao` with the method's own kernel, as `render` and `bench` run it.
    pub fn of(ao: &AoSettings) -> RunSettings {
        RunSettings {
            ao: ao.clone(),
            variant: KernelVariant::default(),
        }
    }
}

impl Serialize for RunSettings {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::Error as _;
        let mut value = serde_json::to_value(&self.ao).map_err(S::Error::custom)?;
        if let Some(tile) = value.get_mut("tile").and_then(|t| t.as_object_mut()) {
            tile.insert("skip_empty".into(), self.variant.skip_empty.into());
        }
        if let Some(map) = value.as_object_mut() {
            let variant = serde_json::to_value(self.variant).map_err(S::Error::custom)?;
            map.insert("variant".into(), variant);
            // The radius the blur ran at (half of blur_radius under accumulation).
            map.insert("blur_radius_run".into(), self.ao.blur_radius_run().into());
            // The denoise that ran (the separable blur at half resolution), if any.
            let denoise_run = self.ao.denoise_run().map(|d| d.name());
            map.insert("denoise_run".into(), denoise_run.into());
            // The run's methods whose slices are halves with these settings (under
            // accumulation).
            let half_slices: Vec<&str> = (self.ao.methods.iter().copied())
                .filter(|&m| self.ao.half_slices(m))
                .map(Method::name)
                .collect();
            map.insert("half_slices".into(), half_slices.into());
        }
        value.serialize(serializer)
    }
}

/// Per-method values (the library's methods and the lab's own), written as a JSON object
/// keyed by method name, in order.
#[derive(Debug, Clone)]
pub struct ByMethod<T>(pub Vec<(LabMethod, T)>);

impl<T: Serialize> Serialize for ByMethod<T> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_map(self.0.iter().map(|(m, v)| (m.name(), v)))
    }
}

/// `report.json` of `vkao render`.
#[derive(Debug, Clone, Serialize)]
pub struct RenderReport {
    /// Version, commit and device.
    #[serde(flatten)]
    pub header: RunHeader,
    /// Scene, camera, projection, size and guard band.
    #[serde(flatten)]
    pub view: ViewSummary,
    /// Occlusion radius in world units.
    pub radius: f64,
    /// The methods asked for (the reference included when it was).
    pub methods: Vec<LabMethod>,
    /// The preset the sample counts started from.
    pub preset: String,
    /// The AO settings of the screen-space methods.
    pub settings: RunSettings,
    /// Frames rendered (the pass times are their medians).
    pub frames: u32,
    /// Median, minimum and maximum GPU time of every pass.
    pub passes: Vec<PassStats>,
    /// What the kernels left out, by their own rules.
    pub left_out: Coverage,
    /// Sum of the passes' medians.
    pub gpu_total_ms: f64,
    /// The reference's run, when there was one.
    pub reference: Option<ReferenceSummary>,
    /// Each method's error against the reference (empty without one).
    pub errors: ByMethod<ErrorReport>,
    /// With bent normals and the reference: the angle between each method's bent normals
    /// and the reference's ([`crate::report::metrics::compare_bent_normals`]).
    pub bent_normal_errors: ByMethod<crate::report::metrics::AngleStats>,
    /// The same for the surface normal itself taken as the bent normal: what a bent normal
    /// must beat to be worth its cost.
    pub bent_normal_baseline: Option<crate::report::metrics::AngleStats>,
    /// Validation messages, when validation was on.
    pub validation: Option<ValidationSummary>,
    /// The frame's memory estimate and what the device reports, checked before the run.
    pub memory: MemorySummary,
    /// The frames along `--path`, when one was given.
    pub path: Option<PathReport>,
    /// What 32-bit floats could only approximately hold of this view
    /// ([`vkao::view::precision::check`]); empty when nothing. (The report's last field,
    /// `outputs`, the files written with their sizes and checksums, is added by
    /// [`crate::output::OutputSet::finish`].)
    pub warnings: Vec<String>,
}

/// The frames of a render along a camera path.
#[derive(Debug, Clone, Serialize)]
pub struct PathReport {
    /// The path as given (`orbit:DEGREES`, `dolly:DISTANCE`, `file:PATH`).
    pub path: String,
    /// Every frame, in order.
    pub frames: Vec<PathFrame>,
}

/// One frame along a camera path.
#[derive(Debug, Clone, Serialize)]
pub struct PathFrame {
    /// Its index (also its sample pattern's, with accumulation on).
    pub index: u32,
    /// The camera's eye.
    pub eye: [f64; 3],
    /// The camera's target.
    pub target: [f64; 3],
    /// The sum of its passes' GPU times.
    pub gpu_ms: f64,
    /// Each method's error against this frame's reference (empty without one).
    pub errors: ByMethod<ErrorReport>,
}

impl ReferenceSummary {
    /// The summary of a reference image cast with `settings`.
    pub fn of(
        settings: &crate::reference::ReferenceSettings,
        image: &crate::reference::ReferenceImage,
    ) -> ReferenceSummary {
        ReferenceSummary {
            spp: settings.spp,
            seed: settings.seed,
            seconds: image.seconds,
            rays: image.rays,
            rays_per_second: image.rays_per_second(),
            from_cache: image.from_cache,
        }
    }
}

/// The memory a run's frame was estimated to need ([`vkao::headless::footprint::Footprint`]) and what
/// the device reported ([`vkao::headless::footprint::DeviceMemory`]), in bytes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MemorySummary {
    /// The estimate.
    pub estimate: vkao::headless::footprint::Footprint,
    /// The device's heaps.
    pub device: vkao::headless::footprint::DeviceMemory,
}
