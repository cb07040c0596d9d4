//! The chain described once: for a set of settings, the steps the chain records, in order,
//! and the images they need. Recording ([`super::AoChain::record`]), building the passes
//! (the chain's stage), the list of timed passes, the timer's capacity and
//! the memory estimate all read the same [`Plan`]. Its types are public so that an engine
//! can see what runs (`AoChain::plan`), and non-exhaustive: they grow with the chain.

use ash::vk;

use crate::pass_id::PassId;
use crate::passes::FilterOptions;
use crate::settings::denoise::Denoise;
use crate::settings::method::Method;
use crate::settings::normals::{NormalEncoding, NormalSource};
use crate::settings::resolution::{half_extent, Resolution};
use crate::settings::tile::DepthTile;
use crate::settings::AoSettings;
use crate::shader_constants::DENOISE_REACH;

/// The pass that applies the artistic controls, the last of each method's: none while they
/// leave k_A as it is, so that the default pipelines are those of a vkao without them.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControlsAt {
    /// The controls leave k_A as it is.
    Nowhere,
    /// The upsample to full resolution applies them.
    Upsample,
    /// The denoise's last pass: the blur's vertical one, or the one-pass denoise.
    Denoise,
    /// A pass of their own.
    OwnPass,
}

impl ControlsAt {
    fn of(settings: &AoSettings) -> ControlsAt {
        if settings.controls.leaves_k_a() {
            ControlsAt::Nowhere
        } else if settings.resolution == Resolution::Half {
            ControlsAt::Upsample
        } else if settings.blur_radius > 0 {
            ControlsAt::Denoise
        } else {
            ControlsAt::OwnPass
        }
    }
}

/// What a kernel was built for, besides its method: the key of its pipeline.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KernelKey {
    /// The method.
    pub method: Method,
    /// How it reads depth.
    pub tile: DepthTile,
    /// The normal image's encoding, for a kernel that reads one.
    pub normals: Option<NormalEncoding>,
    /// Whether it writes bent normals.
    pub bent_normals: bool,
    /// Whether it is specialised for an orthographic projection.
    pub orthographic: bool,
    /// The resolution it runs at.
    pub resolution: Resolution,
    /// It writes the blur's temporary, not the AO image: the input of a one-pass denoise
    /// (or of the accumulation in it) that reads the noisy AO. A weighted method's (gtao's)
    /// reads its weight image instead, so its kernel writes the AO image, which that denoise
    /// then overwrites.
    pub noisy: bool,
    /// gtao's half slices ([`AoSettings::half_slices`]).
    pub half_slices: bool,
}

/// How one method's AO is denoised, when the accumulation does not do it.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DenoiseStep {
    /// The separable blur: from the AO image through the temporary back into it.
    Separable,
    /// The one pass, from the temporary (the kernels' output) into the AO image;
    /// `weighted`: it weights taps by the weight image (gtao's).
    Single {
        /// Whether it reads the weight image.
        weighted: bool,
    },
}

/// One step of a method's part of the chain.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step {
    /// The method's kernel.
    Kernel(KernelKey),
    /// Temporal accumulation: a pass of its own on the kernel's AO (`in_denoise` none), or
    /// inside the one-pass denoise, built with those options.
    Accumulate {
        /// The one-pass denoise's options, when the accumulation runs inside it.
        in_denoise: Option<FilterOptions>,
    },
    /// The denoise.
    Denoise(DenoiseStep),
    /// The separable blur of the bent normals (whenever the AO is blurred).
    BentBlur,
    /// The depth-aware upsample of the half-resolution AO.
    Upsample,
    /// The controls' own pass.
    Controls,
}

impl Step {
    /// The timed passes the step records for `method`.
    pub fn passes(self, method: Method) -> Vec<PassId> {
        match self {
            Step::Kernel(_) => vec![PassId::Kernel(method)],
            Step::Accumulate { in_denoise: None } => vec![PassId::Temporal(method)],
            Step::Accumulate {
                in_denoise: Some(_),
            } => vec![PassId::TemporalDenoise(method)],
            Step::Denoise(DenoiseStep::Separable) => {
                vec![PassId::BlurHorizontal(method), PassId::BlurVertical(method)]
            }
            Step::Denoise(DenoiseStep::Single { .. }) => vec![PassId::Denoise(method)],
            Step::BentBlur => vec![
                PassId::BentBlurHorizontal(method),
                PassId::BentBlurVertical(method),
            ],
            Step::Upsample => vec![PassId::Upsample(method)],
            Step::Controls => vec![PassId::Controls(method)],
        }
    }
}

/// One method's steps, in recording order; its result is handed over after the last.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq)]
pub struct MethodPlan {
    /// The method.
    pub method: Method,
    /// Its steps.
    pub steps: Vec<Step>,
}

impl MethodPlan {
    /// The key of the method's kernel.
    pub fn kernel(&self) -> Option<KernelKey> {
        self.steps.iter().find_map(|step| match step {
            Step::Kernel(key) => Some(*key),
            _ => None,
        })
    }

    /// Whether its kernel writes the blur's temporary ([`KernelKey::noisy`]), which its
    /// accumulation then reads too.
    pub fn is_noisy(&self) -> bool {
        self.kernel().is_some_and(|k| k.noisy)
    }

    /// The pixels whose kernel results the method's later steps read, which its kernel
    /// runs over: `view` (inside images of `full` size) alone when nothing filters it, the
    /// view and the one-pass denoise's reach around it, the whole level (of `level` size)
    /// where accumulation (its history reprojects from anywhere), the separable blur (whole
    /// rows and columns), the bent normals' blur or the upsample (half resolution) reads it.
    pub fn kernel_region(
        &self,
        view: vk::Rect2D,
        full: vk::Extent2D,
        level: vk::Extent2D,
    ) -> vk::Rect2D {
        if level != full {
            return whole(level);
        }
        let mut reach = 0;
        for step in &self.steps {
            match step {
                Step::Kernel(_) | Step::Controls => {}
                Step::Denoise(DenoiseStep::Single { .. }) => reach = DENOISE_REACH,
                Step::Accumulate { .. }
                | Step::Denoise(DenoiseStep::Separable)
                | Step::BentBlur
                | Step::Upsample => return whole(level),
            }
        }
        grown(view, reach, level)
    }
}

/// The whole of an image of `extent`.
pub(crate) fn whole(extent: vk::Extent2D) -> vk::Rect2D {
    vk::Rect2D {
        offset: vk::Offset2D::default(),
        extent,
    }
}

/// `rect` grown by `by` pixels on each side, within an image of `extent`.
fn grown(rect: vk::Rect2D, by: u32, extent: vk::Extent2D) -> vk::Rect2D {
    let by = by as i32;
    let (x0, y0) = ((rect.offset.x - by).max(0), (rect.offset.y - by).max(0));
    let x1 = (rect.offset.x + rect.extent.width as i32 + by).min(extent.width as i32);
    let y1 = (rect.offset.y + rect.extent.height as i32 + by).min(extent.height as i32);
    vk::Rect2D {
        offset: vk::Offset2D { x: x0, y: y0 },
        extent: vk::Extent2D {
            width: (x1 - x0) as u32,
            height: (y1 - y0) as u32,
        },
    }
}

/// What the chain's owner gives it besides settings, as the plan needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanInputs {
    /// The depth is stored, not linear: the chain linearises it first.
    pub linearizes: bool,
    /// The encoding of the owner's normal image, if it has one.
    pub normals: Option<NormalEncoding>,
    /// The projection is orthographic.
    pub orthographic: bool,
    /// The device is a CPU one ([`crate::vk::DeviceInfo::is_cpu`]): the settings' depth reads
    /// resolve to direct fetch there ([`DepthTile::for_device`]).
    pub cpu_device: bool,
    /// The views the chain serves (the layers of a multiview frame, recorded in turn
    /// through the same intermediates; each with a history of its own).
    pub views: u32,
}

/// The intermediate images a plan reads and writes, besides the owner's.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PlanImages {
    /// Linear depth of its own (stored depth given): R32F at full resolution.
    pub linear_depth: bool,
    /// The AO image every result is in ([`super::AO_FORMAT`], full resolution).
    pub ao: bool,
    /// Half-resolution linear depth (R32F) and AO.
    pub half: bool,
    /// The blur's temporary at the kernels' resolution.
    pub blur_temporary: bool,
    /// gtao's weight image ([`super::WEIGHT_FORMAT`]) at the kernels' resolution.
    pub weight: bool,
    /// The bent-normal image and the normals they bend from (full resolution).
    pub bent_normals: bool,
    /// The bent normals' blur temporary.
    pub bent_blur_temporary: bool,
    /// Histories (a method's in a view): two buffers each, at the kernels' resolution.
    pub histories: u32,
}

/// The steps the chain records for one set of settings and inputs, and what they need.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The linearisation runs first.
    pub linearizes: bool,
    /// The kernels and accumulation are specialised for an orthographic projection.
    pub orthographic: bool,
    /// The resolution the kernels, the accumulation and the denoise run at.
    pub resolution: Resolution,
    /// Each method's steps, in the order of the settings' methods.
    pub methods: Vec<MethodPlan>,
    /// Where the artistic controls are applied.
    pub controls_at: ControlsAt,
    /// How the denoise (and bent normals' blur) are built.
    pub filter: FilterOptions,
    /// The blur's radius as it runs: at the kernels' resolution, under accumulation.
    pub blur_radius: u32,
    /// The intermediates.
    pub images: PlanImages,
    /// The views recorded in turn ([`PlanInputs::views`]).
    pub views: u32,
}

impl Plan {
    /// The plan of `settings` (already checked) with `inputs`.
    pub fn new(settings: &AoSettings, inputs: PlanInputs) -> Plan {
        let resolution = settings.resolution;
        let controls_at = ControlsAt::of(settings);
        let tile = settings.tile.for_device(inputs.cpu_device);
        let filter = FilterOptions {
            shared_span: tile.is_shared(),
            controls: controls_at == ControlsAt::Denoise,
        };
        let blurred = settings.blur_radius > 0;
        let one_pass = settings.denoises_in_one_pass();
        let accumulates = settings.temporal_frames > 0;
        let in_denoise = (accumulates && one_pass).then_some(filter);
        let normals = match settings.normals {
            NormalSource::Given => inputs.normals,
            NormalSource::Depth => None,
        };
        let half = resolution == Resolution::Half;
        let methods: Vec<MethodPlan> = settings
            .methods
            .iter()
            .map(|&method| {
                let kernel = KernelKey {
                    method,
                    tile,
                    normals,
                    bent_normals: settings.bent_normals && method.has_bent_normals(),
                    orthographic: inputs.orthographic,
                    resolution,
                    noisy: one_pass && !method.writes_weight(),
                    half_slices: settings.half_slices(method),
                };
                let mut steps = vec![Step::Kernel(kernel)];
                if accumulates {
                    steps.push(Step::Accumulate { in_denoise });
                }
                match settings.denoise_run() {
                    _ if in_denoise.is_some() => {}
                    None => {}
                    Some(Denoise::Separable) => steps.push(Step::Denoise(DenoiseStep::Separable)),
                    Some(Denoise::Single) => steps.push(Step::Denoise(DenoiseStep::Single {
                        weighted: method.writes_weight(),
                    })),
                }
                // Bent normals always take the separable blur, whichever denoises the AO.
                if blurred && kernel.bent_normals {
                    steps.push(Step::BentBlur);
                }
                if half {
                    steps.push(Step::Upsample);
                }
                if controls_at == ControlsAt::OwnPass {
                    steps.push(Step::Controls);
                }
                MethodPlan { method, steps }
            })
            .collect();
        let any = !methods.is_empty();
        let bent_normals = methods
            .iter()
            .any(|m| m.kernel().is_some_and(|k| k.bent_normals));
        let images = PlanImages {
            linear_depth: inputs.linearizes,
            ao: any,
            half: any && half,
            // The separable blur's intermediate, or what a noisy kernel writes.
            blur_temporary: any
                && blurred
                && (!one_pass || methods.iter().any(MethodPlan::is_noisy)),
            weight: settings.methods.iter().any(|m| m.writes_weight()),
            bent_normals,
            bent_blur_temporary: bent_normals && blurred,
            histories: if accumulates {
                methods.len() as u32 * inputs.views
            } else {
                0
            },
        };
        let run_radius = settings.blur_radius_run();
        Plan {
            linearizes: inputs.linearizes,
            orthographic: inputs.orthographic,
            resolution,
            methods,
            controls_at,
            filter,
            // The blur radius counts full-resolution pixels: at half resolution the blur
            // covers the same part of the screen with half the taps (measured: twice the
            // taps blur detail away, docs/optimisation-log.md).
            blur_radius: if half {
                run_radius.div_ceil(2)
            } else {
                run_radius
            },
            images,
            views: inputs.views,
        }
    }

    /// The timed passes, in recording order: the linearisation, the downsample, then each
    /// method's steps. `after_method` are the owner's passes after each method's result
    /// (its copy into the host's image).
    pub fn passes(&self, after_method: impl Fn(Method) -> Vec<PassId>) -> Vec<PassId> {
        let mut passes = Vec::new();
        if self.linearizes {
            passes.push(PassId::LinearDepth);
        }
        if self.images.half {
            passes.push(PassId::Downsample);
        }
        for plan in &self.methods {
            passes.extend(plan.steps.iter().flat_map(|s| s.passes(plan.method)));
            passes.extend(after_method(plan.method));
        }
        passes
    }

    /// The most timed passes any plan of `methods` methods records: the linearisation and
    /// the downsample, and per method the longest run of steps (a kernel, an accumulation of
    /// its own, the separable blur, the bent normals' blur, the upsample and the controls),
    /// with `after_method` passes of the owner's after each.
    pub fn most_passes(methods: usize, after_method: u32) -> u32 {
        let longest_method = 1 + 1 + 2 + 2 + 1 + 1;
        2 + (longest_method + after_method) * methods as u32
    }

    /// The device bytes of the plan's intermediates for a depth image of `extent` (the
    /// owner's images not included), the one statement of vkao's memory: linear depth of
    /// its own (stored depth given) 4 bytes a pixel (R32F); the AO every result is in 2
    /// (R16F); the denoise's temporary 2 (R16F, with a blur radius above 0, for the separable
    /// blur or a one-pass denoise that reads the noisy AO: not gtao's alone); gtao's weight
    /// image 4 (RG16F: k_A and its weight); at half resolution, half-size
    /// linear depth and AO (6 a half pixel), the temporary and the weights at half size; bent
    /// normals 16 (their RGBA16F image and the normals they bend from), and 8 for their
    /// blur's temporary; under temporal accumulation two history buffers a method and view
    /// of `history_texel_bytes` a texel at the kernels' resolution. A chain keeps what earlier
    /// settings made, so after a change of settings it holds the union of their plans.
    pub fn device_bytes(&self, extent: vk::Extent2D, history_texel_bytes: u64) -> u64 {
        self.device_images(extent, history_texel_bytes)
            .iter()
            .map(|i| i.bytes)
            .sum()
    }

    /// [`Self::device_bytes`] image by image, each with what it is.
    pub fn device_images(&self, extent: vk::Extent2D, history_texel_bytes: u64) -> Vec<ImageBytes> {
        let pixels = |e: vk::Extent2D| u64::from(e.width) * u64::from(e.height);
        let full = pixels(extent);
        let level = match self.resolution {
            Resolution::Full => full,
            Resolution::Half => pixels(half_extent(extent)),
        };
        let images = &self.images;
        // 4 bytes a texel of R32F, 2 of the AO's R16F, 8 of bent normals' RGBA16F.
        let histories = u64::from(images.histories) * 2 * history_texel_bytes * level;
        [
            (images.linear_depth, "linear depth", 4 * full),
            (images.ao, "ao", 2 * full),
            (images.half, "half-resolution linear depth", 4 * level),
            (images.half, "half-resolution ao", 2 * level),
            (images.blur_temporary, "blur temporary", 2 * level),
            (images.weight, "weights", 4 * level),
            (images.bent_normals, "bent normals", 8 * full),
            (images.bent_normals, "bent normals' base", 8 * full),
            (
                images.bent_blur_temporary,
                "bent normals' blur temporary",
                8 * full,
            ),
            (images.histories > 0, "temporal histories", histories),
        ]
        .into_iter()
        .filter(|&(made, _, _)| made)
        .map(|(_, name, bytes)| ImageBytes { name, bytes })
        .collect()
    }
}

/// One image (or, for the temporal histories, one set of buffers) of a plan, and its bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ImageBytes {
    /// What it is (`linear depth`, `ao`, `weights`, ...).
    pub name: &'static str,
    /// Its device bytes.
    pub bytes: u64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::controls::Controls;

    fn inputs() -> PlanInputs {
        PlanInputs {
            linearizes: true,
            normals: None,
            orthographic: false,
            cpu_device: true,
            views: 1,
        }
    }

    fn settings(methods: &[Method]) -> AoSettings {
        AoSettings {
            methods: methods.to_vec(),
            ..AoSettings::default()
        }
    }

    #[test]
    fn the_default_plan_is_the_kernel_and_the_one_pass_denoise() {
        let plan = Plan::new(&settings(&[Method::Gtao]), inputs());
        let passes = plan.passes(|_| Vec::new());
        let gtao = Method::Gtao;
        assert_eq!(
            passes,
            [
                PassId::LinearDepth,
                PassId::Kernel(gtao),
                PassId::Denoise(gtao)
            ]
        );
        // gtao's one-pass denoise reads its weight image: its kernel writes the AO image,
        // and there is no blur temporary.
        assert!(!plan.methods[0].is_noisy());
        assert!(!plan.images.blur_temporary && plan.images.weight);
        assert_eq!(plan.controls_at, ControlsAt::Nowhere);
    }

    #[test]
    fn only_a_denoise_that_reads_the_noisy_ao_makes_the_blur_temporary() {
        // ssao's one-pass denoise reads what its kernel wrote into the temporary; beside it
        // gtao's kernel still writes the AO image.
        let plan = Plan::new(&settings(&[Method::Ssao, Method::Gtao]), inputs());
        let noisy: Vec<bool> = plan.methods.iter().map(MethodPlan::is_noisy).collect();
        assert_eq!(noisy, [true, false]);
        assert!(plan.images.blur_temporary);
        // The separable blur runs through the temporary, and its kernels write the AO image.
        let separable = AoSettings {
            denoise: Denoise::Separable,
            ..settings(&[Method::Gtao])
        };
        let plan = Plan::new(&separable, inputs());
        assert!(plan.images.blur_temporary && !plan.methods[0].is_noisy());
        // Accumulation inside the one-pass denoise reads the same as the denoise.
        let accumulated = AoSettings {
            temporal_frames: 8,
            ..settings(&[Method::Gtao])
        };
        assert!(!Plan::new(&accumulated, inputs()).images.blur_temporary);
        let accumulated = AoSettings {
            temporal_frames: 8,
            ..settings(&[Method::Hbao])
        };
        let plan = Plan::new(&accumulated, inputs());
        assert!(plan.images.blur_temporary && plan.methods[0].is_noisy());
    }

    #[test]
    fn the_depth_reads_are_resolved_for_the_device_in_the_kernels_and_the_blur() {
        use crate::settings::tile::DepthReads;
        let ao = settings(&[Method::Gtao]);
        assert_eq!(ao.tile.reads, DepthReads::ForDevice);
        for (cpu_device, reads) in [(true, DepthReads::Direct), (false, DepthReads::Shared)] {
            let plan = Plan::new(
                &ao,
                PlanInputs {
                    cpu_device,
                    ..inputs()
                },
            );
            let kernel = plan.methods[0].kernel().unwrap();
            assert_eq!(kernel.tile.reads, reads);
            assert_eq!(plan.filter.shared_span, reads == DepthReads::Shared);
        }
        // A choice in the settings is kept on either device.
        let direct = AoSettings {
            tile: ao.tile.direct(),
            ..ao.clone()
        };
        let plan = Plan::new(
            &direct,
            PlanInputs {
                cpu_device: false,
                ..inputs()
            },
        );
        assert_eq!(
            plan.methods[0].kernel().unwrap().tile.reads,
            DepthReads::Direct
        );
        assert!(!plan.filter.shared_span);
    }

    #[test]
    fn accumulation_runs_inside_the_one_pass_denoise_and_before_the_separable_blur() {
        let mut ao = settings(&[Method::Hbao]);
        ao.temporal_frames = 8;
        let hbao = Method::Hbao;
        let fused = Plan::new(&ao, inputs()).passes(|_| Vec::new());
        assert_eq!(
            fused[1..],
            [PassId::Kernel(hbao), PassId::TemporalDenoise(hbao)]
        );
        ao.denoise = Denoise::Separable;
        let apart = Plan::new(&ao, inputs()).passes(|_| Vec::new());
        let blur = [PassId::BlurHorizontal(hbao), PassId::BlurVertical(hbao)];
        assert_eq!(apart[1..3], [PassId::Kernel(hbao), PassId::Temporal(hbao)]);
        assert_eq!(apart[3..], blur);
    }

    #[test]
    fn half_resolution_downsamples_once_and_upsamples_each_method_with_the_controls() {
        let mut ao = settings(&[Method::Ssao, Method::Gtao]);
        ao.resolution = Resolution::Half;
        ao.controls = Controls {
            power: 2.0,
            ..Controls::default()
        };
        let plan = Plan::new(&ao, inputs());
        assert_eq!(plan.controls_at, ControlsAt::Upsample);
        let passes = plan.passes(|_| vec![PassId::Output]);
        assert_eq!(
            passes.iter().filter(|p| **p == PassId::Downsample).count(),
            1
        );
        for method in [Method::Ssao, Method::Gtao] {
            let at = passes.iter().position(|p| *p == PassId::Upsample(method));
            let next = at.and_then(|i| passes.get(i + 1));
            assert_eq!(next, Some(&PassId::Output), "{method:?}: {passes:?}");
        }
        // Half resolution takes the separable blur at half its radius.
        assert_eq!(plan.blur_radius, ao.blur_radius.div_ceil(2));
    }

    #[test]
    fn no_plan_records_more_passes_than_the_timer_holds() {
        let mut worst = 0;
        for resolution in [Resolution::Full, Resolution::Half] {
            for temporal_frames in [0, 8] {
                for denoise in [Denoise::Single, Denoise::Separable] {
                    for (blur_radius, power) in [(0, 1.0), (4, 1.0), (0, 2.0), (4, 2.0)] {
                        let ao = AoSettings {
                            methods: vec![Method::Hemi, Method::Gtao],
                            resolution,
                            temporal_frames,
                            denoise,
                            blur_radius,
                            bent_normals: resolution == Resolution::Full,
                            controls: Controls {
                                power,
                                ..Controls::default()
                            },
                            ..AoSettings::default()
                        };
                        let count = Plan::new(&ao, inputs()).passes(|_| Vec::new()).len();
                        worst = worst.max(count as u32);
                    }
                }
            }
        }
        assert!(worst <= Plan::most_passes(2, 0), "{worst}");
    }

    #[test]
    fn the_memory_of_the_intermediates_follows_the_images_the_plan_uses() {
        let extent = vk::Extent2D {
            width: 100,
            height: 50,
        };
        let full = 100 * 50;
        // gtao with its one-pass denoise: linear depth (4), the AO (2), the weights (4); no
        // temporary, which its weighted denoise does not read.
        let plan = Plan::new(&settings(&[Method::Gtao]), inputs());
        assert_eq!(plan.device_bytes(extent, 16), (4 + 2 + 4) * full);
        // With ssao beside it, whose denoise reads the temporary (2).
        let plan = Plan::new(&settings(&[Method::Ssao, Method::Gtao]), inputs());
        assert_eq!(plan.device_bytes(extent, 16), (4 + 2 + 2 + 4) * full);
        // ssao without blur from linear depth: the AO alone.
        let mut ao = settings(&[Method::Ssao]);
        ao.blur_radius = 0;
        let linear = PlanInputs {
            linearizes: false,
            ..inputs()
        };
        assert_eq!(Plan::new(&ao, linear).device_bytes(extent, 16), 2 * full);
    }
}
