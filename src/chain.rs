//! The AO chain: everything after a depth buffer exists, shared by the headless renderer
//! (the headless `Frame`) and the engine API ([`crate::engine::EngineAo`]).
//!
//! It owns the optional linearisation pass, one kernel per method, the blur and their
//! intermediate images; it records them from a depth resource and the per-frame constants,
//! and lists the passes it records ([`AoChain::passes`]), from which its owners size their
//! timers. Each method's result is handed to the owner as soon as it is ready (a readback,
//! a copy into the host's image), because the methods share the intermediates.
//!
//! Only what the configuration uses is created: no linearisation for linear depth input, no
//! blur images or pipelines while the blur radius is 0, no half-size images or passes at
//! full resolution, no controls pass while the artistic controls leave k_A as it is (and
//! none where the blur's vertical pass or the upsample runs last: it applies them).
//! Settings can change between frames ([`AoChain::set_settings`]): what new settings need
//! is built then, once, and kept.
//!
//! Device memory: 4 bytes a pixel for linear depth (none for linear input), 2 for the raw
//! AO ([`AO_FORMAT`]), which the blur's vertical pass (or at half resolution the upsample)
//! writes back into, 2 for the blur's temporary once a blur has been asked for, and 4 for
//! gtao's weight image ([`WEIGHT_FORMAT`]) once gtao has been; at half
//! resolution the same again for each half pixel (a quarter as many) once asked for; each
//! method reuses them in turn.

use std::sync::Arc;

use ash::vk;
use glam::Mat3;

use crate::error::{Error, Result};
use crate::pass_id::PassId;
use crate::pass_id::PassRecorder;
use crate::passes::ao_kernel::{
    AoConstants, AoKernel, KernelCode, KernelImages, KernelViews, BENT_NORMAL_FORMAT,
};
use crate::passes::blur::{BilateralBlur, BlurAxis, BlurParams, BlurResources};
use crate::passes::controls::{ControlConstants, ControlValues, ControlsPass};
use crate::passes::denoise::{DenoiseImages, DenoisePass};
use crate::passes::downsample::DownsamplePass;
use crate::passes::linear_depth::{LinearDepthPass, LINEAR_DEPTH_FORMAT};
use crate::passes::temporal::{
    Accumulation, TemporalConstants, TemporalImages, TemporalPass, TemporalViews, DEPTH_TOLERANCE,
};
use crate::passes::upsample::{UpsampleImages, UpsamplePass};
use crate::settings::denoise::Denoise;
use crate::settings::method::Method;
use crate::settings::noise::FrameNoise;
use crate::settings::normals::{NormalEncoding, NormalSource};
use crate::settings::resolution::{half_extent, Resolution};
use crate::settings::tile::DepthTile;
use crate::settings::AoSettings;
use crate::view::depth_error::DepthError;
use crate::view::{CameraMotion, DepthMapping};
use crate::vk::{Access, Context, Image, ImageDesc, ResourceId};

/// The format of every AO image (the kernels' result and the blur's temporary; the
/// shaders' `AO_IMAGE_FORMAT` in `glsl/ao_format.glsl`): R16F, values rounded to nearest.
pub const AO_FORMAT: vk::Format = vk::Format::R16_SFLOAT;

/// The format of gtao's weight image: k_A and its weight as two half floats in one texel
/// (`glsl/ao_format.glsl`'s `weighted_texel`), so that the denoise reads both in one load.
pub const WEIGHT_FORMAT: vk::Format = vk::Format::R32_SFLOAT;

/// Where the chain reads depth from.
#[derive(Debug, Clone, Copy)]
pub enum DepthSource {
    /// A view of the depth aspect of a depth image, as a rasteriser stored it: the chain
    /// linearises it first, reading it as a sampled image.
    Stored(vk::ImageView),
    /// An R32F storage image already holding linear view depth (0 for background), read
    /// directly by the kernels and the blur.
    Linear(vk::ImageView),
}

/// What a chain is created for.
#[derive(Debug, Clone, Copy)]
pub struct ChainDesc<'a> {
    /// The methods (recorded in the order of `settings.methods`, each screen-space; none:
    /// the chain only linearises depth), radius, counts, blur and depth tile.
    pub settings: &'a AoSettings,
    /// The size of the depth image, which every pass runs at.
    pub extent: vk::Extent2D,
    /// The depth image.
    pub depth: DepthSource,
    /// A normal image the size of the depth image, for settings with
    /// [`NormalSource::Given`] (sampled; the owner tracks it in [`ChainInputs`]).
    pub normals: Option<NormalImage>,
    /// Motion vectors the size of the depth image (sampled), through which temporal
    /// accumulation reprojects instead of the camera's motion.
    pub motion_vectors: Option<vk::ImageView>,
}

/// A normal image the chain's kernels can read.
#[derive(Debug, Clone, Copy)]
pub struct NormalImage {
    /// A 2D colour view.
    pub view: vk::ImageView,
    /// How its texels hold normals.
    pub encoding: NormalEncoding,
}

/// The owner's images the chain reads in one frame, by tracker id.
#[derive(Debug, Clone, Copy)]
pub struct ChainInputs {
    /// The depth image the chain was created with.
    pub depth: ResourceId,
    /// The normal image of [`ChainDesc::normals`], if there is one.
    pub normals: Option<ResourceId>,
    /// The motion vectors of [`ChainDesc::motion_vectors`], if there are some.
    pub motion_vectors: Option<ResourceId>,
}

/// What changes from frame to frame.
#[derive(Debug, Clone, Copy)]
pub struct ChainFrame {
    /// How the camera moved since the previous frame (for temporal accumulation).
    pub motion: CameraMotion,
    /// How stored depth maps to linear depth (unused for linear input).
    pub mapping: DepthMapping,
    /// `(x scale, y scale)` of the projection, as the kernels use them.
    pub proj_scale: [f32; 2],
    /// The frame's sample-pattern offsets ([`FrameNoise::of_frame`]).
    pub noise: FrameNoise,
    /// The largest error of the frame's linear depth (from the depth format and `mapping`).
    pub depth_error: DepthError,
    /// From the normal image's space to view space (the identity for view-space normals).
    pub normal_to_view: Mat3,
}

/// One method's result, ready for any access the owner declares next (a copy out).
#[derive(Clone, Copy)]
pub struct ChainResult<'a> {
    /// The method.
    pub method: Method,
    /// Its tracker id in this frame.
    pub id: ResourceId,
    /// The image holding k_A ([`AO_FORMAT`]; valid until the next method's kernel;
    /// TRANSFER_SRC and STORAGE usage).
    pub image: &'a Image,
    /// Its bent normals, when the settings ask for them and the method has them: their id
    /// in this frame and their image ([`BENT_NORMAL_FORMAT`], valid until the next method's
    /// kernel; TRANSFER_SRC and STORAGE usage).
    pub bent_normals: Option<(ResourceId, &'a Image)>,
}

/// Stored depth to linear depth: the pass and the image it writes.
struct Linearization {
    // The pass holds a descriptor pointing at the image: declared first, dropped first.
    pass: LinearDepthPass,
    image: Image,
}

/// A kernel built for one method, depth tile and normal input; kept for as long as the
/// chain, so that settings can go back to it without a new pipeline, and a frame still in
/// flight never loses a pipeline it uses.
struct CachedKernel {
    key: KernelKey,
    kernel: AoKernel,
}

/// What a kernel was built for, besides its method.
#[derive(Debug, Clone, Copy, PartialEq)]
struct KernelKey {
    method: Method,
    tile: DepthTile,
    normals: Option<NormalEncoding>,
    bent_normals: bool,
    orthographic: bool,
    resolution: Resolution,
    /// Writes the blur's temporary (the one-pass denoise's input), not the AO image.
    noisy: bool,
    /// gtao's half slices ([`AoSettings::half_slices`]).
    half_slices: bool,
}

/// What a kernel slot needs from settings: which normals it is asked to read, and whether
/// it is asked to write bent normals.
type KernelCodeFn<'a> = &'a dyn Fn(Method, Option<NormalEncoding>, bool) -> Result<KernelCode>;

/// The denoise pipelines of one kind and `shared_span` value at one resolution, with or
/// without the artistic controls in their last pass, kept as [`CachedKernel`]s are.
struct CachedBlur {
    denoise: Denoise,
    /// A one-pass denoise weighting taps by the weight image (gtao's).
    weighted: bool,
    shared_span: bool,
    resolution: Resolution,
    controls: bool,
    passes: DenoisePasses,
}

/// The passes of one kind of denoise.
enum DenoisePasses {
    /// The separable blur: from the AO image through the temporary back into it.
    Separable(BilateralBlur),
    /// The one pass: from the temporary (the kernels' output) into the AO image.
    Single(DenoisePass),
}

/// The pass that applies the artistic controls, the last of each method's: none while they
/// leave k_A as it is, so that the default pipelines are those of a vkao without them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ControlsAt {
    Nowhere,
    Upsample,
    /// The denoise's last pass: the blur's vertical one, or the one-pass denoise.
    Denoise,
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

/// A method's temporal accumulation for one projection kind at one resolution.
struct CachedTemporal {
    method: Method,
    resolution: Resolution,
    pass: TemporalPass,
}

impl CachedTemporal {
    /// Whether this is the accumulation of `method` under a projection kind at a resolution,
    /// in place or inside the denoise with `in_denoise`'s options
    /// ([`accumulates_in_denoise`]).
    fn is(
        &self,
        method: Method,
        orthographic: bool,
        (resolution, in_denoise): (Resolution, Option<(bool, bool)>),
    ) -> bool {
        self.method == method
            && self.resolution == resolution
            && self.pass.in_denoise() == in_denoise
            && self.pass.orthographic() == orthographic
    }
}

/// Whether `settings` accumulate inside the one-pass denoise (with a blur, under
/// accumulation, when the one-pass denoise runs), and if so the denoise's
/// `(shared_tile, controls)`.
fn accumulates_in_denoise(settings: &AoSettings) -> Option<(bool, bool)> {
    let fused = settings.temporal_frames > 0 && settings.denoises_in_one_pass();
    fused.then(|| {
        let controls = ControlsAt::of(settings) == ControlsAt::Denoise;
        (settings.tile.enabled, controls)
    })
}

/// What half-resolution AO adds: linear depth and AO at half size, the blur's temporary at
/// that size, and the passes between the two resolutions.
struct HalfStage {
    // The passes hold descriptors pointing at the images: declared first, dropped first.
    downsample: DownsamplePass,
    upsample: UpsamplePass,
    /// The upsample applying the artistic controls, made with the first settings that need
    /// it.
    controlled_upsample: Option<UpsamplePass>,
    depth: Image,
    raw: Image,
    /// Created with the first blurred half-resolution settings.
    blur_temporary: Option<Image>,
    /// Created with the first half-resolution settings with gtao.
    weight: Option<Image>,
}

/// The images the kernels, accumulation and blur of one resolution read and write: linear
/// depth, the AO (also the blur's result) and the blur's temporary, with their sizes.
#[derive(Clone, Copy)]
struct LevelViews {
    depth: vk::ImageView,
    raw: vk::ImageView,
    extent: vk::Extent2D,
}

/// An image of one resolution made when settings first need it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum LevelImage {
    /// The blur's temporary (the kernels' output under the one-pass denoise).
    BlurTemporary,
    /// gtao's weights ([`Method::writes_weight`]).
    Weight,
}

/// The methods' kernels, the blur, and the images they share: the raw AO (also the blur's
/// result: the vertical pass writes back into it, and the upsample at half resolution) and
/// the blur's temporary.
struct AoStage {
    // Passes hold descriptors pointing at the images: declared first, dropped first.
    kernels: Vec<CachedKernel>,
    blurs: Vec<CachedBlur>,
    /// Created with the first blurred full-resolution settings.
    blur_temporary: Option<Image>,
    /// Created with the first full-resolution settings with gtao.
    weight: Option<Image>,
    /// Each method's temporal history, for each projection kind and resolution it was
    /// needed for.
    temporal: Vec<CachedTemporal>,
    /// Created with the first settings that need the controls in a pass of their own.
    controls: Option<ControlsPass>,
    /// Created with the first half-resolution settings.
    half: Option<HalfStage>,
    raw: Image,
    /// Created with the first settings that ask for bent normals.
    bent: Option<BentStage>,
    linear_view: vk::ImageView,
    normals: Option<NormalImage>,
    motion_vectors: Option<vk::ImageView>,
}

/// What bent normals add (at full resolution only): the image the kernels write them into,
/// and for blurred settings the blur of vectors and its temporary.
struct BentStage {
    // The blurs hold descriptors pointing at the images: declared first, dropped first.
    /// By `shared_span`.
    blurs: Vec<(bool, BilateralBlur)>,
    /// The bent normals of the method just recorded ([`BENT_NORMAL_FORMAT`]).
    image: Image,
    /// The normals they bend from, which the blur averages the bend from.
    base: Image,
    temporary: Option<Image>,
}

/// The passes and intermediates of AO for one depth image.
pub struct AoChain {
    ctx: Arc<Context>,
    // The AO passes read the linear depth image: declared first, dropped first.
    /// Absent without methods.
    ao: Option<AoStage>,
    /// Absent for linear depth input.
    linearization: Option<Linearization>,
    /// What the kernels read: the linearisation's image, or the linear input.
    linear_view: vk::ImageView,
    normals: Option<NormalImage>,
    motion_vectors: Option<vk::ImageView>,
    settings: AoSettings,
    /// The projection the kernels are prepared for ([`Self::set_projection`]).
    orthographic: bool,
    /// Which of each method's two history images the next frame reads.
    history_parity: usize,
    /// Whether the histories hold the previous frame's accumulation (false at first, after
    /// a reset, a change of settings or of projection).
    history_valid: bool,
    extent: vk::Extent2D,
}

/// A colour image of `format` the compute passes read and write as a storage image (plus
/// `usage`).
fn storage_image(
    ctx: &Arc<Context>,
    name: &str,
    (extent, format): (vk::Extent2D, vk::Format),
    usage: vk::ImageUsageFlags,
) -> Result<Image> {
    let desc = ImageDesc {
        extent,
        format,
        usage: vk::ImageUsageFlags::STORAGE | usage,
        aspect: vk::ImageAspectFlags::COLOR,
    };
    Image::new(ctx, name, desc)
}

impl AoStage {
    /// The shared images, reading linear depth from `linear_view` (and normals from
    /// `normals`); kernels and blur come with [`Self::prepare`].
    fn new(
        ctx: &Arc<Context>,
        extent: vk::Extent2D,
        linear_view: vk::ImageView,
        (normals, motion_vectors): (Option<NormalImage>, Option<vk::ImageView>),
    ) -> Result<Self> {
        // The owner copies each result out of it.
        let raw = storage_image(
            ctx,
            "ao",
            (extent, AO_FORMAT),
            vk::ImageUsageFlags::TRANSFER_SRC,
        )?;
        Ok(AoStage {
            kernels: Vec::new(),
            blurs: Vec::new(),
            temporal: Vec::new(),
            controls: None,
            half: None,
            blur_temporary: None,
            weight: None,
            raw,
            bent: None,
            linear_view,
            normals,
            motion_vectors,
        })
    }

    /// The normal encoding `settings` asks the kernels to read, if any.
    fn normals_for(&self, settings: &AoSettings) -> Option<NormalEncoding> {
        match settings.normals {
            NormalSource::Given => self.normals.map(|n| n.encoding),
            NormalSource::Depth => None,
        }
    }

    /// The key of `method`'s kernel under `settings` and a projection.
    fn key(&self, method: Method, settings: &AoSettings, orthographic: bool) -> KernelKey {
        KernelKey {
            method,
            tile: settings.tile,
            normals: self.normals_for(settings),
            bent_normals: settings.bent_normals && method.has_bent_normals(),
            orthographic,
            resolution: settings.resolution,
            noisy: settings.denoises_in_one_pass(),
            half_slices: settings.half_slices(method),
        }
    }

    /// The images of `resolution` (its half-resolution images once they exist), for a
    /// depth image of `extent`.
    fn level(&self, resolution: Resolution, extent: vk::Extent2D) -> Result<LevelViews> {
        match (resolution, &self.half) {
            (Resolution::Full, _) => Ok(LevelViews {
                depth: self.linear_view,
                raw: self.raw.view,
                extent,
            }),
            (Resolution::Half, Some(half)) => Ok(LevelViews {
                depth: half.depth.view,
                raw: half.raw.view,
                extent: half_extent(extent),
            }),
            (Resolution::Half, None) => Err(Error::Invariant(
                "half-resolution images were not created".into(),
            )),
        }
    }

    /// Creates the half-resolution images and passes for a depth image of `extent`.
    fn half_stage(&self, ctx: &Arc<Context>, extent: vk::Extent2D) -> Result<HalfStage> {
        let size = half_extent(extent);
        let none = vk::ImageUsageFlags::empty();
        let depth = storage_image(ctx, "half linear depth", (size, LINEAR_DEPTH_FORMAT), none)?;
        let raw = storage_image(
            ctx,
            "half ao",
            (size, AO_FORMAT),
            vk::ImageUsageFlags::empty(),
        )?;
        let downsample = DownsamplePass::new(ctx, self.linear_view, depth.view)?;
        let views = [self.linear_view, depth.view, raw.view, self.raw.view];
        let upsample = UpsamplePass::new(ctx, views, false)?;
        Ok(HalfStage {
            downsample,
            upsample,
            controlled_upsample: None,
            depth,
            raw,
            blur_temporary: None,
            weight: None,
        })
    }

    /// Builds what `settings` needs under a projection (orthographic or not) and the stage
    /// does not have yet: each method's kernel for the settings' tile and normals (its code
    /// from `code`), and the blur when it is on.
    fn prepare(
        &mut self,
        ctx: &Arc<Context>,
        settings: &AoSettings,
        (extent, orthographic): (vk::Extent2D, bool),
        code: KernelCodeFn,
    ) -> Result<()> {
        let resolution = settings.resolution;
        if resolution == Resolution::Half && self.half.is_none() {
            self.half = Some(self.half_stage(ctx, extent)?);
        }
        let level = self.level(resolution, extent)?;
        let temporary = match settings.blur_radius {
            0 => None,
            _ => {
                Some(self.level_image(ctx, LevelImage::BlurTemporary, resolution, level.extent)?)
            }
        };
        let weight = match settings.methods.iter().any(|m| m.writes_weight()) {
            true => Some(self.level_image(ctx, LevelImage::Weight, resolution, level.extent)?),
            false => None,
        };
        // What the kernels and the accumulation write: the AO image, or for the one-pass
        // denoise its input.
        let noisy = settings.denoises_in_one_pass();
        let kernel_output = match (noisy, temporary) {
            (true, Some(temporary)) => temporary,
            _ => level.raw,
        };
        for &method in &settings.methods {
            let key = self.key(method, settings, orthographic);
            if key.bent_normals && self.bent.is_none() {
                // The owner copies each result out of it.
                let usage = vk::ImageUsageFlags::TRANSFER_SRC;
                self.bent = Some(BentStage {
                    blurs: Vec::new(),
                    image: storage_image(ctx, "bent normals", (extent, BENT_NORMAL_FORMAT), usage)?,
                    base: storage_image(
                        ctx,
                        "bent normal base",
                        (extent, BENT_NORMAL_FORMAT),
                        Default::default(),
                    )?,
                    temporary: None,
                });
            }
            if self.kernel(key).is_none() {
                let views = KernelViews {
                    linear_depth: level.depth,
                    output: kernel_output,
                    normals: self.normals.map(|n| n.view),
                    bent_normals: self.bent.as_ref().map(|b| [b.image.view, b.base.view]),
                    weight,
                };
                let code = code(method, key.normals, key.bent_normals)?;
                if code.bent_normals != key.bent_normals {
                    return Err(Error::invalid(
                        "bent_normals",
                        "the measurement kernels write no bent normals: run them without",
                    ));
                }
                let shape = (orthographic, key.half_slices);
                let kernel = AoKernel::with_code(ctx, method, &code, key.tile, views, shape)?;
                self.kernels.push(CachedKernel { key, kernel });
            }
        }
        let in_denoise = accumulates_in_denoise(settings);
        if settings.temporal_frames > 0 {
            for &method in &settings.methods {
                if self
                    .temporal_for(method, orthographic, (resolution, in_denoise))
                    .is_none()
                {
                    let views = TemporalViews {
                        linear_depth: level.depth,
                        ao: kernel_output,
                        weight: weight.filter(|_| method.writes_weight()),
                        motion_vectors: self.motion_vectors,
                    };
                    let accumulation = match in_denoise {
                        None => Accumulation::InPlace,
                        Some((shared_tile, controls)) => Accumulation::InDenoise {
                            output: level.raw,
                            shared_tile,
                            controls,
                        },
                    };
                    let pass =
                        TemporalPass::new(ctx, level.extent, views, orthographic, accumulation)?;
                    self.temporal.push(CachedTemporal {
                        method,
                        resolution,
                        pass,
                    });
                }
            }
        }
        let controls_at = ControlsAt::of(settings);
        if controls_at == ControlsAt::OwnPass && self.controls.is_none() {
            self.controls = Some(ControlsPass::new(ctx, self.linear_view, self.raw.view)?);
        }
        if let (ControlsAt::Upsample, Some(half)) = (controls_at, &mut self.half) {
            if half.controlled_upsample.is_none() {
                let views = [
                    self.linear_view,
                    half.depth.view,
                    half.raw.view,
                    self.raw.view,
                ];
                half.controlled_upsample = Some(UpsamplePass::new(ctx, views, true)?);
            }
        }
        let Some(temporary) = temporary else {
            return Ok(());
        };
        if let (true, Some(bent)) = (settings.bent_normals, &mut self.bent) {
            let temporary = match &mut bent.temporary {
                Some(image) => image.view,
                empty => {
                    let usage = vk::ImageUsageFlags::empty();
                    let image = storage_image(
                        ctx,
                        "bent normal blur temporary",
                        (extent, BENT_NORMAL_FORMAT),
                        usage,
                    )?;
                    empty.insert(image).view
                }
            };
            let shared_span = settings.tile.enabled;
            if !bent.blurs.iter().any(|(s, _)| *s == shared_span) {
                let view = bent.image.view;
                let blur = BilateralBlur::for_bent_normals(
                    ctx,
                    shared_span,
                    self.linear_view,
                    (view, temporary, view),
                    bent.base.view,
                )?;
                bent.blurs.push((shared_span, blur));
            }
        }
        if in_denoise.is_some() {
            // The accumulating denoise is the accumulation's pass, made above.
            return Ok(());
        }
        let shared_span = settings.tile.enabled;
        let controls = controls_at == ControlsAt::Denoise;
        let denoise = settings.denoise_run().unwrap_or_default();
        for &method in &settings.methods {
            let weighted = denoise_weighted(denoise, method);
            if self
                .blur((denoise, shared_span), (resolution, weighted), controls)
                .is_some()
            {
                continue;
            }
            let passes = match denoise {
                Denoise::Separable => DenoisePasses::Separable(BilateralBlur::new(
                    ctx,
                    (shared_span, controls),
                    level.depth,
                    level.raw,
                    temporary,
                    level.raw,
                )?),
                Denoise::Single => DenoisePasses::Single(DenoisePass::new(
                    ctx,
                    (shared_span, controls),
                    [level.depth, temporary, level.raw],
                    weight.filter(|_| weighted),
                )?),
            };
            self.blurs.push(CachedBlur {
                denoise,
                weighted,
                shared_span,
                resolution,
                controls,
                passes,
            });
        }
        Ok(())
    }

    /// The view of `which` at `resolution` (`extent`), created the first time.
    fn level_image(
        &mut self,
        ctx: &Arc<Context>,
        which: LevelImage,
        resolution: Resolution,
        extent: vk::Extent2D,
    ) -> Result<vk::ImageView> {
        let slot = match (resolution, &mut self.half, which) {
            (Resolution::Half, Some(half), LevelImage::BlurTemporary) => &mut half.blur_temporary,
            (Resolution::Half, Some(half), LevelImage::Weight) => &mut half.weight,
            (_, _, LevelImage::BlurTemporary) => &mut self.blur_temporary,
            (_, _, LevelImage::Weight) => &mut self.weight,
        };
        Ok(match slot {
            Some(image) => image.view,
            empty => {
                let (name, format) = match which {
                    LevelImage::BlurTemporary => ("ao blur temporary", AO_FORMAT),
                    LevelImage::Weight => ("ao weight", WEIGHT_FORMAT),
                };
                let usage = vk::ImageUsageFlags::empty();
                let image = storage_image(ctx, name, (extent, format), usage)?;
                empty.insert(image).view
            }
        })
    }

    /// The weight image of `resolution`, if settings with gtao have made it.
    fn weight_image(&self, resolution: Resolution) -> Option<&Image> {
        match (resolution, &self.half) {
            (Resolution::Half, Some(half)) => half.weight.as_ref(),
            _ => self.weight.as_ref(),
        }
    }

    fn kernel(&self, key: KernelKey) -> Option<&AoKernel> {
        self.kernels
            .iter()
            .find(|k| k.key == key)
            .map(|k| &k.kernel)
    }

    fn temporal_for(
        &self,
        method: Method,
        orthographic: bool,
        level: (Resolution, Option<(bool, bool)>),
    ) -> Option<&TemporalPass> {
        self.temporal
            .iter()
            .find(|t| t.is(method, orthographic, level))
            .map(|t| &t.pass)
    }

    fn blur(
        &self,
        (denoise, shared_span): (Denoise, bool),
        (resolution, weighted): (Resolution, bool),
        controls: bool,
    ) -> Option<&DenoisePasses> {
        self.blurs
            .iter()
            .find(|b| {
                b.denoise == denoise
                    && b.weighted == weighted
                    && b.shared_span == shared_span
                    && b.resolution == resolution
                    && b.controls == controls
            })
            .map(|b| &b.passes)
    }
}

/// Whether `method`'s denoise of kind `denoise` weights its taps: the one-pass denoise of
/// a method that writes weights (the separable blur never does).
fn denoise_weighted(denoise: Denoise, method: Method) -> bool {
    denoise == Denoise::Single && method.writes_weight()
}

/// Records both passes of `blur` on its images `ids`, timed as `[horizontal, vertical]`.
///
/// # Safety
/// `rec` records on the blur's device outside a render pass; the ids track the images the
/// blur was made for, of `extent`, alive until the work has finished.
unsafe fn record_blur(
    rec: &mut PassRecorder,
    (blur, ids): (&BilateralBlur, &BlurResources),
    [horizontal, vertical]: [PassId; 2],
    extent: vk::Extent2D,
    params: &BlurParams,
) -> Result<()> {
    for (axis, pass) in [
        (BlurAxis::Horizontal, horizontal),
        (BlurAxis::Vertical, vertical),
    ] {
        let uses = BilateralBlur::uses(axis, ids);
        // SAFETY: per the function's contract.
        unsafe {
            rec.pass(pass, &uses, |cmd, tracker| {
                blur.record(cmd, tracker, (axis, ids), extent, params)
            })?;
        }
    }
    Ok(())
}

/// Checks settings before anything is built for them, for a chain with or without a normal
/// image and motion vectors.
fn validate(
    ctx: &Context,
    settings: &AoSettings,
    (has_normals, has_motion_vectors): (bool, bool),
) -> Result<()> {
    settings.validate()?;
    // The kernels read given normals, and the accumulation motion vectors, at their own
    // pixels: at half resolution those would be the wrong ones.
    if settings.resolution == Resolution::Half {
        if settings.normals == NormalSource::Given {
            return Err(Error::setting(
                "resolution",
                "`full` with given normals (half-resolution kernels reconstruct them from depth)",
                "half",
            ));
        }
        if settings.temporal_frames > 0 && has_motion_vectors {
            return Err(Error::setting(
                "resolution",
                "`full` with temporal accumulation through motion vectors",
                "half",
            ));
        }
    }
    if settings.normals == NormalSource::Given && !has_normals {
        return Err(Error::setting(
            "normals",
            "`depth` when no normal image is given",
            "given",
        ));
    }
    if !settings.methods.is_empty() {
        settings.tile.validate(ctx.info())?;
    }
    Ok(())
}

impl AoChain {
    /// Creates the passes and images `desc` needs, after checking the settings.
    pub fn new(ctx: &Arc<Context>, desc: ChainDesc) -> Result<AoChain> {
        Self::with_code(ctx, desc, KernelCode::for_method)
    }

    /// As [`Self::new`], with `code` choosing what runs in each method's kernel slot.
    pub(crate) fn with_code(
        ctx: &Arc<Context>,
        desc: ChainDesc,
        code: impl Fn(Method, Option<NormalEncoding>, bool) -> Result<KernelCode>,
    ) -> Result<AoChain> {
        let settings = desc.settings;
        validate(
            ctx,
            settings,
            (desc.normals.is_some(), desc.motion_vectors.is_some()),
        )?;
        let extent = desc.extent;
        let linearization = match desc.depth {
            DepthSource::Stored(depth) => {
                let usage = vk::ImageUsageFlags::empty();
                let image =
                    storage_image(ctx, "linear depth", (extent, LINEAR_DEPTH_FORMAT), usage)?;
                let pass = LinearDepthPass::new(ctx, depth, image.view)?;
                Some(Linearization { pass, image })
            }
            DepthSource::Linear(_) => None,
        };
        let linear_view = match (&linearization, desc.depth) {
            (Some(l), _) => l.image.view,
            (None, DepthSource::Linear(view) | DepthSource::Stored(view)) => view,
        };
        let mut chain = AoChain {
            ctx: ctx.clone(),
            ao: None,
            linearization,
            linear_view,
            normals: desc.normals,
            motion_vectors: desc.motion_vectors,
            settings: settings.clone(),
            orthographic: false,
            history_parity: 0,
            history_valid: false,
            extent,
        };
        chain.prepare(settings, false, &code)?;
        Ok(chain)
    }

    /// Builds what `settings` need under a projection that the chain does not have yet.
    fn prepare(
        &mut self,
        settings: &AoSettings,
        orthographic: bool,
        code: KernelCodeFn,
    ) -> Result<()> {
        if settings.methods.is_empty() {
            return Ok(());
        }
        let ao = match &mut self.ao {
            Some(ao) => ao,
            empty => empty.insert(AoStage::new(
                &self.ctx,
                self.extent,
                self.linear_view,
                (self.normals, self.motion_vectors),
            )?),
        };
        ao.prepare(&self.ctx, settings, (self.extent, orthographic), code)
    }

    /// Prepares the kernels for an orthographic projection or a perspective one (the
    /// kernels are specialised for either), for the frames recorded from now on: the first
    /// change to a projection builds its kernels for the current settings (a pipeline
    /// creation while recording), later ones build nothing.
    pub fn set_projection(&mut self, orthographic: bool) -> Result<()> {
        if orthographic != self.orthographic {
            let settings = self.settings.clone();
            self.prepare(&settings, orthographic, &KernelCode::for_method)?;
            self.orthographic = orthographic;
            self.history_valid = false;
        }
        Ok(())
    }

    /// Changes the settings (methods included) for the frames recorded from now on. The
    /// images stay; a kernel or blur the new settings need is built once and kept, so that
    /// going back to earlier settings builds nothing, and nothing a frame still in flight
    /// uses is destroyed. Methods get their own kernels (not the measurement code of
    /// `AoChain::with_code`, which the timing tools use).
    pub fn set_settings(&mut self, settings: &AoSettings) -> Result<()> {
        let inputs = (self.normals.is_some(), self.motion_vectors.is_some());
        validate(&self.ctx, settings, inputs)?;
        self.prepare(settings, self.orthographic, &KernelCode::for_method)?;
        self.settings = settings.clone();
        self.history_valid = false;
        Ok(())
    }

    /// Forgets the temporal history: the next frame accumulates from itself alone (after a
    /// camera cut; changes of settings, projection or size reset it themselves).
    pub fn reset_history(&mut self) {
        self.history_valid = false;
    }

    /// The settings in use.
    pub fn settings(&self) -> &AoSettings {
        &self.settings
    }

    /// The methods, in the order [`Self::record`] hands their results over.
    pub fn methods(&self) -> impl Iterator<Item = Method> + '_ {
        self.settings.methods.iter().copied()
    }

    /// The timed passes [`Self::record`] records, in order.
    pub fn passes(&self) -> Vec<PassId> {
        let mut passes = Vec::new();
        if self.linearization.is_some() {
            passes.push(PassId::LinearDepth);
        }
        let half = self.settings.resolution == Resolution::Half;
        if half && !self.settings.methods.is_empty() {
            passes.push(PassId::Downsample);
        }
        let blurred = self.settings.blur_radius > 0;
        let accumulated = self.settings.temporal_frames > 0;
        let one_pass = self.settings.denoises_in_one_pass();
        let controlled = ControlsAt::of(&self.settings) == ControlsAt::OwnPass;
        for method in self.methods() {
            passes.push(PassId::Kernel(method));
            match (accumulated, one_pass) {
                (true, true) => passes.push(PassId::TemporalDenoise(method)),
                (false, true) => passes.push(PassId::Denoise(method)),
                (_, false) => {
                    if accumulated {
                        passes.push(PassId::Temporal(method));
                    }
                    if blurred {
                        passes.push(PassId::BlurHorizontal(method));
                        passes.push(PassId::BlurVertical(method));
                    }
                }
            }
            // Bent normals always take the separable blur, whichever denoises the AO.
            if blurred && self.settings.bent_normals && method.has_bent_normals() {
                passes.push(PassId::BentBlurHorizontal(method));
                passes.push(PassId::BentBlurVertical(method));
            }
            if half {
                passes.push(PassId::Upsample(method));
            }
            if controlled {
                passes.push(PassId::Controls(method));
            }
        }
        passes
    }

    /// The view of the image every result is in ([`ChainResult::image`]); `None` without
    /// methods.
    pub fn result_view(&self) -> Option<vk::ImageView> {
        self.ao.as_ref().map(|ao| ao.raw.view)
    }

    /// Records every pass: linearisation (if any), then each method's kernel and blur,
    /// calling `each_result` with each method's result before the next method reuses the
    /// intermediates. `inputs` track the images the chain was created with; returns the id
    /// of the linear depth the kernels read (the depth itself for linear input).
    ///
    /// # Safety
    /// `rec` records on the chain's device, outside a render pass; the depth image is alive
    /// until the recorded work has finished, and so is the chain.
    pub unsafe fn record(
        &mut self,
        rec: &mut PassRecorder,
        inputs: ChainInputs,
        frame: &ChainFrame,
        mut each_result: impl FnMut(&mut PassRecorder, ChainResult) -> Result<()>,
    ) -> Result<ResourceId> {
        let extent = self.extent;
        let depth = inputs.depth;
        let linear = match &self.linearization {
            Some(l) => {
                let linear = l.image.track(rec.tracker, "linear depth", Access::Nothing);
                let uses = LinearDepthPass::uses((depth, linear));
                // SAFETY: per the function's contract; the pass was made for these images.
                unsafe {
                    rec.pass(PassId::LinearDepth, &uses, |cmd, tracker| {
                        l.pass
                            .record(cmd, tracker, (depth, linear), extent, frame.mapping)
                    })?;
                }
                linear
            }
            None => depth,
        };
        let (Some(ao), false) = (&self.ao, self.settings.methods.is_empty()) else {
            return Ok(linear);
        };
        let settings = &self.settings;
        let missing = || Error::Invariant("a pass the settings need was not built".into());
        let raw = ao.raw.track(rec.tracker, "ao", Access::Nothing);
        if frame.mapping.orthographic != self.orthographic {
            return Err(Error::Invariant(
                "the frame's projection is not the one the kernels were prepared for".into(),
            ));
        }
        // What the kernels, the accumulation and the blur run on: the full-resolution
        // images, or at half resolution the downsampled depth and the half AO.
        let half = match (settings.resolution, &ao.half) {
            (Resolution::Full, _) => None,
            (Resolution::Half, Some(half)) => {
                let half_depth =
                    half.depth
                        .track(rec.tracker, "half linear depth", Access::Nothing);
                let half_raw = half.raw.track(rec.tracker, "half ao", Access::Nothing);
                let images = (linear, half_depth);
                // SAFETY: per the function's contract; the pass was made for these images.
                unsafe {
                    rec.pass(
                        PassId::Downsample,
                        &DownsamplePass::uses(images),
                        |cmd, tracker| half.downsample.record(cmd, tracker, images, extent),
                    )?;
                }
                Some((half, half_depth, half_raw))
            }
            (Resolution::Half, None) => return Err(missing()),
        };
        // The blur radius counts full-resolution pixels: at half resolution the blur covers
        // the same part of the screen with half the taps (measured: twice the taps blur
        // detail away, BENCHMARKS.md).
        // Under accumulation the blur runs at half its radius (AoSettings::blur_radius_run).
        let run_radius = settings.blur_radius_run();
        let (level_depth, level_raw, level_extent, blur_radius) = match half {
            Some((_, depth, raw)) => (depth, raw, half_extent(extent), run_radius.div_ceil(2)),
            None => (linear, raw, extent, run_radius),
        };
        let temporary = match &half {
            Some((half, _, _)) => half.blur_temporary.as_ref(),
            None => ao.blur_temporary.as_ref(),
        };
        let controls_at = ControlsAt::of(settings);
        let controls = ControlValues::of(&settings.controls);
        let denoise = settings.denoise_run().unwrap_or_default();
        let in_blur = controls_at == ControlsAt::Denoise;
        let kind = (denoise, settings.tile.enabled);
        // gtao's weights at this level.
        let weight = ao
            .weight_image(settings.resolution)
            .map(|image| image.track(rec.tracker, "ao weight", Access::Nothing));
        let blur = match (settings.blur_radius, temporary) {
            (0, _) => None,
            (_, Some(temporary)) => {
                let ids = BlurResources {
                    linear_depth: level_depth,
                    input: level_raw,
                    temporary: temporary.track(rec.tracker, "ao blur temporary", Access::Nothing),
                    output: level_raw,
                    normals: None,
                };
                Some(ids)
            }
            (_, None) => return Err(missing()),
        };
        // What the kernels and the accumulation write: the AO image, or for the one-pass
        // denoise its input, the temporary.
        let noisy = settings.denoises_in_one_pass();
        let in_denoise = accumulates_in_denoise(settings);
        let kernel_output = match (&blur, noisy) {
            (Some(ids), true) => ids.temporary,
            _ => level_raw,
        };
        // The bent normals' image and the normals' they bend from.
        let bent_normals = ao.bent.as_ref().map(|bent| {
            let id = bent
                .image
                .track(rec.tracker, "bent normals", Access::Nothing);
            let base = bent
                .base
                .track(rec.tracker, "bent normal base", Access::Nothing);
            ((id, base), &bent.image)
        });
        // The bent normals' blur, when the AO is blurred: its passes and images.
        let bent_blur = match (ao.bent.as_ref(), bent_normals, &blur) {
            (Some(bent), Some(((id, base), _)), Some(_)) => {
                let shared_span = settings.tile.enabled;
                let passes = bent
                    .blurs
                    .iter()
                    .find(|(s, _)| *s == shared_span)
                    .map(|(_, passes)| passes)
                    .ok_or_else(missing)?;
                let temporary = bent.temporary.as_ref().ok_or_else(missing)?;
                let ids = BlurResources {
                    linear_depth: linear,
                    input: id,
                    temporary: temporary.track(
                        rec.tracker,
                        "bent normal blur temporary",
                        Access::Nothing,
                    ),
                    output: id,
                    normals: Some(base),
                };
                Some((passes, ids))
            }
            _ => None,
        };
        for &method in &settings.methods {
            let key = ao.key(method, settings, self.orthographic);
            let kernel = ao.kernel(key).ok_or_else(missing)?;
            let bent_normals = bent_normals.filter(|_| key.bent_normals);
            let images = KernelImages {
                linear_depth: level_depth,
                output: kernel_output,
                normals: inputs.normals,
                bent_normals: bent_normals.map(|((id, base), _)| [id, base]),
                weight: weight.filter(|_| method.writes_weight()),
            };
            let mut constants = AoConstants::new(
                settings,
                method,
                level_extent,
                frame.proj_scale,
                frame.noise,
                frame.depth_error,
            );
            if half.is_some() {
                // The clamp bounds the same reach on screen as at full resolution.
                constants.max_radius_px *= 0.5;
            }
            let uses = kernel.uses(images);
            // SAFETY: per the function's contract; the kernel was made for these images.
            unsafe {
                rec.pass(PassId::Kernel(method), &uses, |cmd, tracker| {
                    kernel.record(cmd, tracker, images, &constants, frame.normal_to_view)
                })?;
            }
            let params = BlurParams {
                radius: blur_radius,
                world_radius: constants.radius,
                sharpness: settings.controls.blur_sharpness as f32,
                controls,
            };
            if settings.temporal_frames > 0 {
                let pass = ao
                    .temporal_for(method, self.orthographic, (settings.resolution, in_denoise))
                    .ok_or_else(missing)?;
                let parity = self.history_parity;
                let (history_in, history_out) = pass.track(rec.tracker, parity);
                let (denoised, id) = match (in_denoise, &blur) {
                    (None, _) => (None, PassId::Temporal(method)),
                    (Some(_), Some(ids)) => (Some(ids.output), PassId::TemporalDenoise(method)),
                    (Some(_), None) => return Err(missing()),
                };
                let images = TemporalImages {
                    linear_depth: level_depth,
                    ao: kernel_output,
                    denoised,
                    history_in,
                    history_out,
                    motion_vectors: inputs.motion_vectors,
                    weight: weight.filter(|_| method.writes_weight()),
                };
                let temporal = TemporalConstants {
                    previous_from_current: frame.motion.affine_rows(),
                    extent: [level_extent.width, level_extent.height],
                    proj_scale: frame.proj_scale,
                    previous_proj_scale: frame.motion.previous_proj_scale,
                    motion_scale: frame.motion.motion_scale,
                    max_frames: settings.temporal_frames as f32,
                    history_valid: u32::from(self.history_valid),
                    depth_tolerance: DEPTH_TOLERANCE,
                    world_radius: params.world_radius,
                    sharpness: params.sharpness,
                    controls: params.controls,
                };
                let uses = TemporalPass::uses(&images);
                // SAFETY: as above; the pass was made for these images.
                unsafe {
                    rec.pass(id, &uses, |cmd, tracker| {
                        pass.record(cmd, tracker, &images, parity, &temporal)
                    })?;
                }
            }
            if let (Some(ids), None) = (&blur, in_denoise) {
                let weighted = denoise_weighted(denoise, method);
                let passes = ao
                    .blur(kind, (settings.resolution, weighted), in_blur)
                    .ok_or_else(missing)?;
                match passes {
                    DenoisePasses::Separable(blur) => {
                        let ao_passes =
                            [PassId::BlurHorizontal(method), PassId::BlurVertical(method)];
                        // SAFETY: as above.
                        unsafe { record_blur(rec, (blur, ids), ao_passes, level_extent, &params)? };
                    }
                    DenoisePasses::Single(pass) => {
                        let images = DenoiseImages {
                            linear_depth: ids.linear_depth,
                            input: ids.temporary,
                            output: ids.output,
                            weight: weight.filter(|_| weighted),
                        };
                        // SAFETY: as above; the pass was made for these images.
                        unsafe {
                            rec.pass(
                                PassId::Denoise(method),
                                &DenoisePass::uses(&images),
                                |cmd, tracker| {
                                    pass.record(cmd, tracker, &images, level_extent, &params)
                                },
                            )?;
                        }
                    }
                }
            }
            // The bent normals, with the same weights (bent normals are full resolution only:
            // the level is the full one); they are blurred whenever the AO is.
            if let (true, Some(blur)) = (key.bent_normals, &bent_blur) {
                let bent_passes = [
                    PassId::BentBlurHorizontal(method),
                    PassId::BentBlurVertical(method),
                ];
                // SAFETY: as above.
                unsafe { record_blur(rec, (blur.0, &blur.1), bent_passes, extent, &params)? };
            }
            if let Some((half, half_depth, half_raw)) = half {
                let upsample = match controls_at {
                    ControlsAt::Upsample => half.controlled_upsample.as_ref(),
                    _ => Some(&half.upsample),
                }
                .ok_or_else(missing)?;
                let images = UpsampleImages {
                    full_depth: linear,
                    half_depth,
                    half_ao: half_raw,
                    full_ao: raw,
                };
                // SAFETY: as above; the pass was made for these images.
                unsafe {
                    rec.pass(
                        PassId::Upsample(method),
                        &UpsamplePass::uses(&images),
                        |cmd, tracker| {
                            let constants = (constants.radius, &controls);
                            upsample.record(cmd, tracker, &images, extent, constants)
                        },
                    )?;
                }
            }
            if controls_at == ControlsAt::OwnPass {
                let pass = ao.controls.as_ref().ok_or_else(missing)?;
                let images = (linear, raw);
                let controls = ControlConstants {
                    extent: [extent.width, extent.height],
                    values: controls,
                };
                // SAFETY: as above; the pass was made for these images.
                unsafe {
                    rec.pass(
                        PassId::Controls(method),
                        &ControlsPass::uses(images),
                        |cmd, tracker| pass.record(cmd, tracker, images, &controls),
                    )?;
                }
            }
            let result = ChainResult {
                method,
                id: raw,
                image: &ao.raw,
                bent_normals: bent_normals.map(|((id, _), image)| (id, image)),
            };
            each_result(rec, result)?;
        }
        if self.settings.temporal_frames > 0 {
            // The next frame reads what this one wrote.
            let written = 1 - self.history_parity;
            let (methods, orthographic) = (&self.settings.methods, self.orthographic);
            let level = (
                self.settings.resolution,
                accumulates_in_denoise(&self.settings),
            );
            if let Some(ao) = &mut self.ao {
                let recorded = ao
                    .temporal
                    .iter_mut()
                    .filter(|t| methods.iter().any(|&m| t.is(m, orthographic, level)));
                for t in recorded {
                    t.pass.mark_written(written);
                }
            }
            self.history_parity = written;
            self.history_valid = true;
        }
        Ok(linear)
    }
}
