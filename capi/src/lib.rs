//! The C API of vkao (`include/vkao.h`): the engine API behind `extern "C"` functions, with
//! `#[repr(C)]` mirrors of the header's structures. Every function checks its pointers,
//! converts vkao's errors into a [`VkaoResult`] and a thread-local message
//! ([`vkao_last_error`]), and catches any panic, so that nothing unwinds into C.

#![warn(unsafe_op_in_unsafe_fn)]
#![warn(clippy::undocumented_unsafe_blocks)]
#![warn(clippy::missing_safety_doc)]
#![warn(missing_docs)]

use std::cell::RefCell;
use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Arc;

use ash::vk;
use glam::{Mat3, Mat4};
use vkao::engine::{
    EngineAo, EngineConfig, FrameInput, HostImage, HostState, MotionVectorsFrame, NormalsFrame,
    NormalsInput, OutputWrite, MAX_FRAMES_IN_FLIGHT,
};
use vkao::settings::controls::{Controls, Fade};
use vkao::settings::denoise::Denoise;
use vkao::settings::normals::{NormalEncoding, NormalSource};
use vkao::settings::preset::HorizonSteps;
use vkao::settings::resolution::Resolution;
use vkao::settings::tile::{DepthReads, DepthTile};
use vkao::settings::AoSettings;
use vkao::view::ClipDepth;
use vkao::vk::{Context, HostOptions};
use vkao::{Error, Method};

/// `VkaoResult`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VkaoResult {
    /// `VKAO_SUCCESS`.
    Success = 0,
    /// `VKAO_ERROR_INVALID_ARGUMENT`.
    InvalidArgument = 1,
    /// `VKAO_ERROR_UNSUPPORTED`.
    Unsupported = 2,
    /// `VKAO_ERROR_VULKAN`.
    Vulkan = 3,
    /// `VKAO_NOT_READY`.
    NotReady = 4,
    /// `VKAO_ERROR_INTERNAL`.
    Internal = 5,
}

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_last_error(message: &str) {
    // A message with an interior NUL is cut there rather than lost.
    let text = message.split('\0').next().unwrap_or_default();
    let c = CString::new(text).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = c);
}

/// The library's names in messages -> the C structures' fields, so that a C host reads the
/// names it sets (`gtao_slices`, not `gtao.directions`).
const C_NAMES: &[(&str, &str)] = &[
    ("`gtao.directions`", "`gtao_slices`"),
    ("`gtao.steps`", "`gtao_steps`"),
    ("`hbao.directions`", "`hbao_directions`"),
    ("`hbao.steps`", "`hbao_steps`"),
    ("`controls.power`", "`power`"),
    ("`controls.intensity`", "`intensity`"),
    ("`controls.fade`", "`fade_near`/`fade_far`"),
    ("`controls.blur_sharpness`", "`blur_sharpness`"),
    // The structures first, each once; then their fields.
    ("FrameInput::", "VkaoFrameInput::"),
    ("EngineConfig::", "VkaoAoDesc::"),
    (
        "VkaoFrameInput::normals.state",
        "VkaoFrameInput::normals_state",
    ),
    (
        "VkaoFrameInput::normals.to_view",
        "VkaoFrameInput::normals_to_view",
    ),
    (
        "VkaoFrameInput::motion_vectors.state",
        "VkaoFrameInput::motion_vectors_state",
    ),
    (
        "VkaoFrameInput::motion_vectors.scale",
        "VkaoFrameInput::motion_scale",
    ),
    ("settings.bent_normals", "VkaoSettings::bent_normals"),
    (
        "settings.methods is empty",
        "VkaoSettings::method_count is 0",
    ),
];

/// `message` with the library's names written as the C API's.
fn in_c_names(message: &str) -> String {
    C_NAMES
        .iter()
        .fold(message.to_string(), |text, (rust, c)| text.replace(rust, c))
}

/// The result of a vkao error, with its message recorded (in the C API's names).
fn failure(error: &Error) -> VkaoResult {
    set_last_error(&in_c_names(&error.to_string()));
    match error {
        Error::MissingFeature { .. } | Error::NoDevice(_) | Error::NoDriver(_) => {
            VkaoResult::Unsupported
        }
        Error::Vulkan { .. } | Error::Allocation { .. } => VkaoResult::Vulkan,
        Error::Invariant(_) | Error::Hazard { .. } => VkaoResult::Internal,
        _ => VkaoResult::InvalidArgument,
    }
}

/// An invalid argument, with its message recorded.
fn invalid(message: &str) -> VkaoResult {
    set_last_error(message);
    VkaoResult::InvalidArgument
}

/// Runs `body`, turning a panic into [`VkaoResult::Internal`] (nothing unwinds into C).
fn guarded(body: impl FnOnce() -> VkaoResult) -> VkaoResult {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(result) => result,
        Err(panic) => {
            let message = panic
                .downcast_ref::<&str>()
                .map(|s| (*s).to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            set_last_error(&format!("internal error in vkao: {message}"));
            VkaoResult::Internal
        }
    }
}

/// `vkao_last_error`: the last failed call's message on this thread.
#[no_mangle]
pub extern "C" fn vkao_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// `VkaoHostOptions`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct VkaoHostOptions {
    /// Non-zero: synchronization2 is enabled.
    pub synchronization2: u32,
    /// Device-local block size, 0 for the default.
    pub device_block_bytes: u64,
    /// Non-zero: the instance has VK_EXT_debug_utils enabled (passes labelled, objects
    /// named).
    pub debug_utils: u32,
    /// The host's pipeline cache for vkao's pipelines, or VK_NULL_HANDLE.
    pub pipeline_cache: vk::PipelineCache,
    /// The host's memory for vkao's device-local resources: both NULL for vkao's own
    /// allocator.
    pub allocate: Option<VkaoAllocateFn>,
    /// Takes back what `allocate` gave.
    pub free: Option<VkaoFreeFn>,
    /// Handed to both.
    pub memory_user: *mut c_void,
}

/// `VkaoMemory`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct VkaoMemory {
    /// The memory object.
    pub memory: vk::DeviceMemory,
    /// Where the resource starts.
    pub offset: vk::DeviceSize,
    /// Its bytes from `offset`.
    pub size: vk::DeviceSize,
    /// The memory type `memory` came from.
    pub memory_type_index: u32,
}

/// `VkaoAllocateFn`: memory for one resource, VK_SUCCESS or the reason none.
pub type VkaoAllocateFn = unsafe extern "C" fn(
    user: *mut c_void,
    name: *const c_char,
    requirements: *const vk::MemoryRequirements,
    out: *mut VkaoMemory,
) -> vk::Result;

/// `VkaoFreeFn`.
pub type VkaoFreeFn = unsafe extern "C" fn(user: *mut c_void, memory: *const VkaoMemory);

/// The host's C callbacks as a [`vkao::vk::DeviceMemoryHook`].
struct CMemoryHook {
    allocate: VkaoAllocateFn,
    free: VkaoFreeFn,
    user: *mut c_void,
}

// SAFETY: the header requires the callbacks, with their user pointer, to be callable from
// any thread that uses the context; vkao never calls them two at once (the context's hook
// lock).
unsafe impl Send for CMemoryHook {}
// SAFETY: as above.
unsafe impl Sync for CMemoryHook {}

impl vkao::vk::DeviceMemoryHook for CMemoryHook {
    fn allocate(
        &self,
        name: &str,
        requirements: vk::MemoryRequirements,
    ) -> std::result::Result<vkao::vk::HookedMemory, String> {
        let name = CString::new(name).unwrap_or_default();
        let mut out = VkaoMemory::default();
        // SAFETY: the host's callback (the header's contract), given valid pointers to
        // locals that outlive the call.
        let result = unsafe { (self.allocate)(self.user, name.as_ptr(), &requirements, &mut out) };
        match result {
            vk::Result::SUCCESS => Ok(vkao::vk::HookedMemory {
                memory: out.memory,
                offset: out.offset,
                size: out.size,
                memory_type_index: out.memory_type_index,
            }),
            other => Err(format!("the host's allocate callback returned {other:?}")),
        }
    }

    fn free(&self, memory: vkao::vk::HookedMemory) {
        let memory = VkaoMemory {
            memory: memory.memory,
            offset: memory.offset,
            size: memory.size,
            memory_type_index: memory.memory_type_index,
        };
        // SAFETY: the host's callback, given a pointer to a local.
        unsafe { (self.free)(self.user, &memory) };
    }
}

/// The hook of `options`' callbacks: none when both are NULL; an error when one is.
fn memory_hook(
    options: &VkaoHostOptions,
) -> std::result::Result<Option<vkao::vk::MemoryHook>, &'static str> {
    match (options.allocate, options.free) {
        (None, None) => Ok(None),
        (Some(allocate), Some(free)) => Ok(Some(vkao::vk::MemoryHook(Arc::new(CMemoryHook {
            allocate,
            free,
            user: options.memory_user,
        })))),
        _ => Err("options->allocate and options->free are both given or both NULL"),
    }
}

/// `VkaoContext`: vkao's context and the host's instance it was loaded from.
pub struct VkaoContext {
    ctx: Arc<Context>,
}

/// `vkao_context_create`.
///
/// # Safety
/// As the header says: the handles are the host's live ones, `device` created from
/// `physical_device` on `instance` with Vulkan 1.3, alive until the context is destroyed.
#[no_mangle]
pub unsafe extern "C" fn vkao_context_create(
    get_instance_proc_addr: Option<vk::PFN_vkGetInstanceProcAddr>,
    instance: vk::Instance,
    physical_device: vk::PhysicalDevice,
    device: vk::Device,
    queue_family: u32,
    options: *const VkaoHostOptions,
    out: *mut *mut VkaoContext,
) -> VkaoResult {
    guarded(|| {
        let Some(get_instance_proc_addr) = get_instance_proc_addr else {
            return invalid("get_instance_proc_addr is NULL");
        };
        if out.is_null() {
            return invalid("out is NULL");
        }
        if instance == vk::Instance::null()
            || device == vk::Device::null()
            || physical_device == vk::PhysicalDevice::null()
        {
            return invalid("instance, physical_device or device is VK_NULL_HANDLE");
        }
        let mut host = HostOptions::default();
        // SAFETY: a non-null `options` points at a VkaoHostOptions (the header's contract).
        if let Some(options) = unsafe { options.as_ref() } {
            host.synchronization2 = options.synchronization2 != 0;
            host.debug_utils = options.debug_utils != 0;
            host.pipeline_cache = options.pipeline_cache;
            match memory_hook(options) {
                Ok(hook) => host.memory_hook = hook,
                Err(message) => return invalid(message),
            }
            if options.device_block_bytes != 0 {
                host.device_block_bytes = options.device_block_bytes;
            }
        }
        // SAFETY: the loader's function and the host's live handles (the contract); the
        // tables are loaded through the host's own loader.
        let result = unsafe {
            let static_fn = ash::StaticFn {
                get_instance_proc_addr,
            };
            let instance = ash::Instance::load(&static_fn, instance);
            let device = ash::Device::load(instance.fp_v1_0(), device);
            Context::from_host(&instance, &device, physical_device, queue_family, &host)
        };
        match result {
            Ok(ctx) => {
                // SAFETY: `out` was checked for NULL.
                unsafe { *out = Box::into_raw(Box::new(VkaoContext { ctx })) };
                VkaoResult::Success
            }
            Err(e) => failure(&e),
        }
    })
}

/// `vkao_context_destroy`.
///
/// # Safety
/// `context` is NULL or came from [`vkao_context_create`], and no VkaoAo made on it is
/// alive.
#[no_mangle]
pub unsafe extern "C" fn vkao_context_destroy(context: *mut VkaoContext) {
    if !context.is_null() {
        // SAFETY: per the function's contract, a pointer Box::into_raw made.
        let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(context) })));
    }
}

/// `VKAO_MAX_METHODS`: the most methods one `VkaoSettings` holds.
pub const MAX_METHODS: usize = 4;

/// `VkaoSettings`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct VkaoSettings {
    /// Methods used, 1 to [`MAX_METHODS`].
    pub method_count: u32,
    /// `VkaoMethod` values.
    pub methods: [u32; MAX_METHODS],
    /// Occlusion radius.
    pub radius: f32,
    /// ssao/hemi samples.
    pub samples: u32,
    /// hbao directions.
    pub hbao_directions: u32,
    /// hbao steps.
    pub hbao_steps: u32,
    /// gtao slices.
    pub gtao_slices: u32,
    /// gtao steps per side.
    pub gtao_steps: u32,
    /// Pixel clamp of the radius.
    pub max_radius_px: f32,
    /// Thickness as a fraction of R; 0 infinite.
    pub thickness: f32,
    /// Tangent bias, degrees.
    pub bias_degrees: f32,
    /// Blur radius.
    pub blur_radius: u32,
    /// `VkaoNormalSource`.
    pub normals: u32,
    /// Temporal accumulation's frames, 0 off.
    pub temporal_frames: u32,
    /// `VkaoResolution`.
    pub resolution: u32,
    /// The power of k_A (1 off).
    pub power: f32,
    /// The intensity (1 off).
    pub intensity: f32,
    /// Where the fade starts (both 0: no fade).
    pub fade_near: f32,
    /// Where AO has faded to 1.
    pub fade_far: f32,
    /// The blur's depth sharpness (1 the default).
    pub blur_sharpness: f32,
    /// Non-zero: hemi, hbao and gtao also compute bent normals (into
    /// `VkaoAoDesc::bent_normals`).
    pub bent_normals: u32,
    /// `VkaoDenoise`.
    pub denoise: u32,
    /// `VkaoDepthReads`.
    pub depth_reads: u32,
}

/// The `VkaoDepthReads` value of `reads`.
fn depth_reads_value(reads: DepthReads) -> u32 {
    match reads {
        DepthReads::ForDevice => 0,
        DepthReads::Shared => 1,
        DepthReads::Direct => 2,
    }
}

/// The method of a `VkaoMethod` value: the one whose description has it
/// ([`vkao::settings::method::MethodSpec::c_value`]).
fn method_of(value: u32) -> Option<Method> {
    Method::ALL
        .into_iter()
        .find(|m| m.spec().c_value == Some(value))
}

/// The `VkaoMethod` value of `method`, if the C API offers it.
fn method_value(method: Method) -> Result<u32, String> {
    method
        .spec()
        .c_value
        .ok_or_else(|| format!("`{}` has no VkaoMethod", method.name()))
}

impl VkaoSettings {
    fn from_settings(ao: &AoSettings) -> Result<VkaoSettings, String> {
        if ao.methods.len() > MAX_METHODS {
            return Err(format!(
                "{} methods do not fit VKAO_MAX_METHODS ({MAX_METHODS})",
                ao.methods.len()
            ));
        }
        let mut methods = [0; MAX_METHODS];
        for (slot, &m) in methods.iter_mut().zip(&ao.methods) {
            *slot = method_value(m)?;
        }
        Ok(VkaoSettings {
            method_count: ao.methods.len() as u32,
            methods,
            radius: ao.radius as f32,
            samples: ao.samples,
            hbao_directions: ao.hbao.directions,
            hbao_steps: ao.hbao.steps,
            gtao_slices: ao.gtao.directions,
            gtao_steps: ao.gtao.steps,
            max_radius_px: ao.max_radius_px as f32,
            thickness: ao.thickness.unwrap_or(0.0) as f32,
            bias_degrees: ao.bias_degrees as f32,
            blur_radius: ao.blur_radius,
            normals: u32::from(ao.normals == NormalSource::Given),
            temporal_frames: ao.temporal_frames,
            resolution: u32::from(ao.resolution == Resolution::Half),
            power: ao.controls.power as f32,
            intensity: ao.controls.intensity as f32,
            fade_near: ao.controls.fade.map_or(0.0, |f| f.near as f32),
            fade_far: ao.controls.fade.map_or(0.0, |f| f.far as f32),
            blur_sharpness: ao.controls.blur_sharpness as f32,
            bent_normals: u32::from(ao.bent_normals),
            denoise: u32::from(ao.denoise == Denoise::Separable),
            depth_reads: depth_reads_value(ao.tile.reads),
        })
    }

    /// vkao's settings, checked by vkao where they are created or changed.
    fn to_settings(self) -> Result<AoSettings, String> {
        if !(1..=MAX_METHODS as u32).contains(&self.method_count) {
            return Err(format!(
                "method_count must be between 1 and {MAX_METHODS}, got {}",
                self.method_count
            ));
        }
        let methods = self.methods[..self.method_count as usize]
            .iter()
            .map(|&m| method_of(m).ok_or_else(|| format!("{m} is not a VkaoMethod")))
            .collect::<Result<Vec<_>, _>>()?;
        let normals = match self.normals {
            0 => NormalSource::Depth,
            1 => NormalSource::Given,
            other => return Err(format!("{other} is not a VkaoNormalSource")),
        };
        let resolution = match self.resolution {
            0 => Resolution::Full,
            1 => Resolution::Half,
            other => return Err(format!("{other} is not a VkaoResolution")),
        };
        let denoise = match self.denoise {
            0 => Denoise::Single,
            1 => Denoise::Separable,
            other => return Err(format!("{other} is not a VkaoDenoise")),
        };
        let reads = match self.depth_reads {
            0 => DepthReads::ForDevice,
            1 => DepthReads::Shared,
            2 => DepthReads::Direct,
            other => return Err(format!("{other} is not a VkaoDepthReads")),
        };
        let fade = (self.fade_near, self.fade_far) != (0.0, 0.0);
        let controls = Controls {
            power: f64::from(self.power),
            intensity: f64::from(self.intensity),
            fade: fade.then_some(Fade {
                near: f64::from(self.fade_near),
                far: f64::from(self.fade_far),
            }),
            blur_sharpness: f64::from(self.blur_sharpness),
        };
        Ok(AoSettings {
            methods,
            radius: f64::from(self.radius),
            samples: self.samples,
            hbao: HorizonSteps::new(self.hbao_directions, self.hbao_steps),
            gtao: HorizonSteps::new(self.gtao_slices, self.gtao_steps),
            max_radius_px: f64::from(self.max_radius_px),
            thickness: (self.thickness != 0.0).then_some(f64::from(self.thickness)),
            bias_degrees: f64::from(self.bias_degrees),
            blur_radius: self.blur_radius,
            normals,
            temporal_frames: self.temporal_frames,
            resolution,
            controls,
            bent_normals: self.bent_normals != 0,
            denoise,
            tile: DepthTile {
                reads,
                ..DepthTile::default()
            },
        })
    }
}

/// `vkao_settings_default`.
///
/// # Safety
/// `out` is NULL or points at writable memory for a VkaoSettings.
#[no_mangle]
pub unsafe extern "C" fn vkao_settings_default(out: *mut VkaoSettings) -> VkaoResult {
    guarded(|| {
        if out.is_null() {
            return invalid("out is NULL");
        }
        let defaults = AoSettings {
            methods: vec![Method::Gtao],
            ..AoSettings::default()
        };
        match VkaoSettings::from_settings(&defaults) {
            Ok(settings) => {
                // SAFETY: checked for NULL; the contract says it is writable.
                unsafe { out.write(settings) };
                VkaoResult::Success
            }
            Err(message) => {
                set_last_error(&format!("internal error in vkao: {message}"));
                VkaoResult::Internal
            }
        }
    })
}

/// `VkaoImage`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct VkaoImage {
    /// The image.
    pub image: vk::Image,
    /// Its view.
    pub view: vk::ImageView,
    /// Its format.
    pub format: vk::Format,
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Its usage.
    pub usage: vk::ImageUsageFlags,
}

impl VkaoImage {
    fn host(&self) -> HostImage {
        HostImage {
            image: self.image,
            view: self.view,
            format: self.format,
            extent: vk::Extent2D {
                width: self.width,
                height: self.height,
            },
            usage: self.usage,
        }
    }
}

/// `VkaoState`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct VkaoState {
    /// Layout.
    pub layout: vk::ImageLayout,
    /// Stages (sync2 bits).
    pub stage: vk::PipelineStageFlags2,
    /// Accesses (sync2 bits).
    pub access: vk::AccessFlags2,
}

impl VkaoState {
    fn host(self) -> HostState {
        HostState {
            layout: self.layout,
            stage: self.stage,
            access: self.access,
        }
    }
}

/// `VkaoAoDesc`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct VkaoAoDesc {
    /// Settings.
    pub settings: VkaoSettings,
    /// `VkaoOutputWrite`.
    pub output_write: u32,
    /// Non-zero: `view` is used.
    pub has_view: u32,
    /// The outputs' rectangle.
    pub view: vk::Rect2D,
    /// The depth image.
    pub depth: VkaoImage,
    /// `settings.method_count` outputs.
    pub outputs: *const VkaoImage,
    /// Optional normals.
    pub normals: *const VkaoImage,
    /// `VkaoNormalEncoding`.
    pub normal_encoding: u32,
    /// Optional motion vectors.
    pub motion_vectors: *const VkaoImage,
    /// Optional bent-normal image.
    pub bent_normals: *const VkaoImage,
    /// Frames in flight: 0 or 1 for one, up to `MAX_FRAMES_IN_FLIGHT`.
    pub frames_in_flight: u32,
    /// Views a frame: 0 or 1 for one, up to `MAX_VIEWS` (`EngineConfig::views`).
    pub views: u32,
}

/// `VkaoAo`.
pub struct VkaoAo {
    ao: EngineAo,
}

fn normal_encoding(value: u32) -> Option<NormalEncoding> {
    Some(match value {
        0 => NormalEncoding::Xyz,
        1 => NormalEncoding::XyzUnorm,
        2 => NormalEncoding::Octahedral,
        3 => NormalEncoding::OctahedralUnorm,
        _ => return None,
    })
}

/// `vkao_ao_create`.
///
/// # Safety
/// `context` came from [`vkao_context_create`]; `desc` points at a VkaoAoDesc whose
/// `outputs` holds `settings.method_count` images and whose images are the host's live
/// objects, described as created, alive until the VkaoAo is destroyed.
#[no_mangle]
pub unsafe extern "C" fn vkao_ao_create(
    context: *mut VkaoContext,
    desc: *const VkaoAoDesc,
    out: *mut *mut VkaoAo,
) -> VkaoResult {
    guarded(|| {
        // SAFETY: non-null pointers from the caller, per the contract.
        let (Some(context), Some(desc)) = (unsafe { context.as_ref() }, unsafe { desc.as_ref() })
        else {
            return invalid("context or desc is NULL");
        };
        if out.is_null() {
            return invalid("out is NULL");
        }
        // SAFETY: `desc`'s pointers per the contract.
        let (config, outputs) = match unsafe { engine_config(desc) } {
            Ok(described) => described,
            Err(result) => return result,
        };
        // SAFETY: the host's live images, described as created (the contract).
        match unsafe { EngineAo::new(&context.ctx, config, desc.depth.host(), &outputs) } {
            Ok(ao) => {
                // SAFETY: `out` was checked for NULL.
                unsafe { *out = Box::into_raw(Box::new(VkaoAo { ao })) };
                VkaoResult::Success
            }
            Err(e) => failure(&e),
        }
    })
}

/// The engine configuration and output images a `VkaoAoDesc` describes, or the failure
/// (already recorded) of a value that is none.
///
/// # Safety
/// `desc`'s pointers are NULL or point where the header says.
unsafe fn engine_config(
    desc: &VkaoAoDesc,
) -> std::result::Result<(EngineConfig, Vec<HostImage>), VkaoResult> {
    if desc.outputs.is_null() {
        return Err(invalid("desc->outputs is NULL"));
    }
    let settings = match desc.settings.to_settings() {
        Ok(s) => s,
        Err(message) => return Err(invalid(&message)),
    };
    let output = match desc.output_write {
        0 => OutputWrite::Store,
        1 => OutputWrite::Multiply,
        2 => OutputWrite::Blit,
        other => return Err(invalid(&format!("{other} is not a VkaoOutputWrite"))),
    };
    // SAFETY: `outputs` holds method_count images (the contract; count checked above).
    let outputs: Vec<HostImage> =
        unsafe { std::slice::from_raw_parts(desc.outputs, settings.methods.len()) }
            .iter()
            .map(VkaoImage::host)
            .collect();
    // SAFETY: a non-null `normals` points at a VkaoImage (the contract).
    let normals = match unsafe { desc.normals.as_ref() } {
        None => None,
        Some(image) => match normal_encoding(desc.normal_encoding) {
            Some(encoding) => Some(NormalsInput {
                image: image.host(),
                encoding,
            }),
            None => {
                let message = format!("{} is not a VkaoNormalEncoding", desc.normal_encoding);
                return Err(invalid(&message));
            }
        },
    };
    // SAFETY: a non-null `motion_vectors` points at a VkaoImage (the contract).
    let motion_vectors = unsafe { desc.motion_vectors.as_ref() }.map(VkaoImage::host);
    // SAFETY: a non-null `bent_normals` points at a VkaoImage (the contract).
    let bent_normals = unsafe { desc.bent_normals.as_ref() }.map(VkaoImage::host);
    let config = EngineConfig {
        view: (desc.has_view != 0).then_some(desc.view),
        settings,
        output,
        normals,
        motion_vectors,
        bent_normals,
        // A zero-initialised description records one frame at a time.
        frames_in_flight: match desc.frames_in_flight {
            0 => 1,
            n if n <= MAX_FRAMES_IN_FLIGHT => n,
            n => {
                let message = format!(
                    "frames_in_flight must be 1 to VKAO_MAX_FRAMES_IN_FLIGHT \
                     ({MAX_FRAMES_IN_FLIGHT}), got {n}"
                );
                return Err(invalid(&message));
            }
        },
        views: desc.views.max(1),
    };
    Ok((config, outputs))
}

/// `vkao_ao_memory_needed`.
///
/// # Safety
/// `context` and `desc` are NULL or valid; `desc`'s pointers as for `vkao_ao_create`.
#[no_mangle]
pub unsafe extern "C" fn vkao_ao_memory_needed(
    context: *const VkaoContext,
    desc: *const VkaoAoDesc,
    device_bytes: *mut u64,
) -> VkaoResult {
    guarded(|| {
        if device_bytes.is_null() {
            return invalid("device_bytes is NULL");
        }
        // SAFETY: per the function's contract.
        let needs = match unsafe { memory_needs(context, desc) } {
            Ok(needs) => needs,
            Err(result) => return result,
        };
        // SAFETY: checked for NULL above.
        unsafe { *device_bytes = needs.device_bytes };
        VkaoResult::Success
    })
}

/// What `vkao_ao_create(context, desc)` will allocate, or the refusal of a NULL pointer or
/// a bad description.
///
/// # Safety
/// As for [`vkao_ao_memory_needed`].
unsafe fn memory_needs(
    context: *const VkaoContext,
    desc: *const VkaoAoDesc,
) -> std::result::Result<vkao::engine::MemoryNeeds, VkaoResult> {
    // SAFETY: non-null pointers from the caller, per the contract.
    let (Some(context), Some(desc)) = (unsafe { context.as_ref() }, unsafe { desc.as_ref() })
    else {
        return Err(invalid("context or desc is NULL"));
    };
    // SAFETY: `desc`'s pointers per the contract.
    let (config, _) = unsafe { engine_config(desc) }?;
    Ok(EngineAo::memory_needed(
        &context.ctx,
        &config,
        &desc.depth.host(),
    ))
}

/// `VkaoImageBytes`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct VkaoImageBytes {
    /// NUL-terminated image name.
    pub name: [c_char; 32],
    /// Its device bytes.
    pub bytes: u64,
}

/// `vkao_ao_memory_images`.
///
/// # Safety
/// As for [`vkao_ao_memory_needed`]; `images` holds `capacity` writable entries (NULL when
/// `capacity` is 0) and `count` is writable.
#[no_mangle]
pub unsafe extern "C" fn vkao_ao_memory_images(
    context: *const VkaoContext,
    desc: *const VkaoAoDesc,
    images: *mut VkaoImageBytes,
    capacity: u32,
    count: *mut u32,
) -> VkaoResult {
    guarded(|| {
        if count.is_null() || (images.is_null() && capacity > 0) {
            return invalid("count or images is NULL");
        }
        // SAFETY: per the function's contract.
        let needs = match unsafe { memory_needs(context, desc) } {
            Ok(needs) => needs,
            Err(result) => return result,
        };
        // SAFETY: checked for NULL above.
        unsafe { count.write(needs.images.len() as u32) };
        for (i, image) in needs.images.iter().take(capacity as usize).enumerate() {
            let entry = VkaoImageBytes {
                name: c_name(image.name),
                bytes: image.bytes,
            };
            // SAFETY: i < capacity entries, writable per the contract.
            unsafe { images.add(i).write(entry) };
        }
        VkaoResult::Success
    })
}

/// `vkao_ao_set_settings`.
///
/// # Safety
/// `ao` came from [`vkao_ao_create`]; `settings` points at a VkaoSettings.
#[no_mangle]
pub unsafe extern "C" fn vkao_ao_set_settings(
    ao: *mut VkaoAo,
    settings: *const VkaoSettings,
) -> VkaoResult {
    guarded(|| {
        // SAFETY: non-null pointers from the caller, per the contract.
        let (Some(ao), Some(settings)) = (unsafe { ao.as_mut() }, unsafe { settings.as_ref() })
        else {
            return invalid("ao or settings is NULL");
        };
        match settings.to_settings() {
            Ok(settings) => match ao.ao.set_settings(settings) {
                Ok(()) => VkaoResult::Success,
                Err(e) => failure(&e),
            },
            Err(message) => invalid(&message),
        }
    })
}

/// `vkao_ao_prepare`.
///
/// # Safety
/// `ao` is NULL or a live VkaoAo; `settings` is NULL or points at `count` VkaoSettings.
#[no_mangle]
pub unsafe extern "C" fn vkao_ao_prepare(
    ao: *mut VkaoAo,
    settings: *const VkaoSettings,
    count: u32,
) -> VkaoResult {
    guarded(|| {
        // SAFETY: a non-null pointer from the caller, per the contract.
        let Some(ao) = (unsafe { ao.as_mut() }) else {
            return invalid("ao is NULL");
        };
        if settings.is_null() && count > 0 {
            return invalid("settings is NULL");
        }
        let given = match count {
            0 => &[][..],
            // SAFETY: `settings` points at `count` values, per the contract.
            n => unsafe { std::slice::from_raw_parts(settings, n as usize) },
        };
        let converted: std::result::Result<Vec<_>, String> =
            given.iter().map(|s| s.to_settings()).collect();
        match converted {
            Ok(list) => match ao.ao.prepare(&list) {
                Ok(()) => VkaoResult::Success,
                Err(e) => failure(&e),
            },
            Err(message) => invalid(&message),
        }
    })
}

/// `vkao_context_pipelines_created`.
///
/// # Safety
/// `context` is NULL or a live VkaoContext.
#[no_mangle]
pub unsafe extern "C" fn vkao_context_pipelines_created(context: *const VkaoContext) -> u64 {
    // SAFETY: a non-null pointer from the caller, per the contract.
    unsafe { context.as_ref() }.map_or(0, |c| c.ctx.pipelines_created())
}

/// `VkaoFrameInput`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct VkaoFrameInput {
    /// Column-major projection.
    pub projection: [f32; 16],
    /// Frame index.
    pub frame_index: u32,
    /// Depth state.
    pub depth_state: VkaoState,
    /// Outputs' state on entry.
    pub output_state: VkaoState,
    /// Outputs' state on exit.
    pub output_final: VkaoState,
    /// Optional normals state.
    pub normals_state: *const VkaoState,
    /// Column-major 3 x 3.
    pub normals_to_view: [f32; 9],
    /// Column-major 4 x 4: this frame's view space to the previous frame's (finite and
    /// affine).
    pub previous_from_current: [f32; 16],
    /// Optional motion vectors' state.
    pub motion_vectors_state: *const VkaoState,
    /// Motion vectors' texel-to-pixel scale.
    pub motion_scale: [f32; 2],
    /// `VkaoClipDepth`: 0 for 0 to 1, 1 for -1 to 1.
    pub clip_depth: u32,
    /// The TAA jitter inside `projection`, in pixels (`FrameInput::jitter`).
    pub jitter: [f32; 2],
    /// Dynamic resolution (`FrameInput::extent`): {0, 0} for the whole image.
    pub extent: vk::Extent2D,
}

/// `vkao_frame_input_default`.
///
/// # Safety
/// `out` is NULL or points at a writable `VkaoFrameInput`.
#[no_mangle]
pub unsafe extern "C" fn vkao_frame_input_default(out: *mut VkaoFrameInput) -> VkaoResult {
    guarded(|| {
        if out.is_null() {
            return invalid("out is NULL");
        }
        let state = VkaoState {
            layout: vk::ImageLayout::UNDEFINED,
            stage: vk::PipelineStageFlags2::NONE,
            access: vk::AccessFlags2::NONE,
        };
        let input = VkaoFrameInput {
            projection: glam::Mat4::IDENTITY.to_cols_array(),
            frame_index: 0,
            depth_state: state,
            output_state: state,
            output_final: state,
            normals_state: std::ptr::null(),
            normals_to_view: Mat3::IDENTITY.to_cols_array(),
            previous_from_current: glam::Mat4::IDENTITY.to_cols_array(),
            motion_vectors_state: std::ptr::null(),
            motion_scale: [0.0; 2],
            clip_depth: 0,
            jitter: [0.0; 2],
            extent: vk::Extent2D::default(),
        };
        // SAFETY: checked for NULL; writable per the contract.
        unsafe { out.write(input) };
        VkaoResult::Success
    })
}

/// `vkao_ao_record`.
///
/// # Safety
/// As the header says: `ao` came from [`vkao_ao_create`], `cmd` is recording on the
/// context's device outside a render pass, the images are in the stated states, and the
/// previous frame recorded with `ao` has finished.
#[no_mangle]
pub unsafe extern "C" fn vkao_ao_record(
    ao: *mut VkaoAo,
    cmd: vk::CommandBuffer,
    input: *const VkaoFrameInput,
) -> VkaoResult {
    // SAFETY: the same contract, for one view.
    unsafe { vkao_ao_record_views(ao, cmd, input, 1) }
}

/// `vkao_ao_record_views`.
///
/// # Safety
/// As for [`vkao_ao_record`], with `inputs` pointing at `count` frame inputs.
#[no_mangle]
pub unsafe extern "C" fn vkao_ao_record_views(
    ao: *mut VkaoAo,
    cmd: vk::CommandBuffer,
    inputs: *const VkaoFrameInput,
    count: u32,
) -> VkaoResult {
    guarded(|| {
        // SAFETY: a non-null pointer from the caller, per the contract.
        let Some(ao) = (unsafe { ao.as_mut() }) else {
            return invalid("ao is NULL");
        };
        if inputs.is_null() || count == 0 {
            return invalid("inputs is NULL or count is 0");
        }
        if cmd == vk::CommandBuffer::null() {
            return invalid("cmd is VK_NULL_HANDLE");
        }
        // SAFETY: `inputs` points at `count` frame inputs (the contract).
        let inputs = unsafe { std::slice::from_raw_parts(inputs, count as usize) };
        // SAFETY: each input's pointers as the header says.
        let frames: Vec<FrameInput> =
            match inputs.iter().map(|i| unsafe { frame_input(i) }).collect() {
                Ok(frames) => frames,
                Err(result) => return result,
            };
        // SAFETY: per the function's contract.
        match unsafe { ao.ao.record_views(cmd, &frames) } {
            Ok(()) => VkaoResult::Success,
            Err(e) => failure(&e),
        }
    })
}

/// The Rust frame input of a C one.
///
/// # Safety
/// `input`'s non-null state pointers point at `VkaoState`s.
unsafe fn frame_input(input: &VkaoFrameInput) -> Result<FrameInput, VkaoResult> {
    // SAFETY: a non-null `normals_state` points at a VkaoState (the contract).
    let normals = unsafe { input.normals_state.as_ref() }.map(|state| NormalsFrame {
        state: state.host(),
        to_view: Mat3::from_cols_array(&input.normals_to_view),
    });
    let clip_depth = match input.clip_depth {
        0 => ClipDepth::ZeroToOne,
        1 => ClipDepth::MinusOneToOne,
        other => return Err(invalid(&format!("{other} is not a VkaoClipDepth"))),
    };
    Ok(FrameInput {
        projection: Mat4::from_cols_array(&input.projection),
        clip_depth,
        jitter: input.jitter,
        extent: match input.extent {
            vk::Extent2D {
                width: 0,
                height: 0,
            } => None,
            extent => Some(extent),
        },
        frame_index: input.frame_index,
        depth_state: input.depth_state.host(),
        output_state: input.output_state.host(),
        output_final: input.output_final.host(),
        normals,
        previous_from_current: Mat4::from_cols_array(&input.previous_from_current),
        // SAFETY: a non-null pointer to a VkaoState (the contract).
        motion_vectors: unsafe { input.motion_vectors_state.as_ref() }.map(|state| {
            MotionVectorsFrame {
                state: state.host(),
                scale: input.motion_scale,
            }
        }),
    })
}

/// `vkao_ao_reset_history`.
///
/// # Safety
/// `ao` came from [`vkao_ao_create`].
#[no_mangle]
pub unsafe extern "C" fn vkao_ao_reset_history(ao: *mut VkaoAo) -> VkaoResult {
    guarded(|| {
        // SAFETY: a non-null pointer from the caller, per the contract.
        let Some(ao) = (unsafe { ao.as_mut() }) else {
            return invalid("ao is NULL");
        };
        ao.ao.reset_history();
        VkaoResult::Success
    })
}

/// `vkao_ao_frame_finished`.
///
/// # Safety
/// `ao` came from [`vkao_ao_create`]; its last frame has finished on the GPU.
#[no_mangle]
pub unsafe extern "C" fn vkao_ao_frame_finished(ao: *mut VkaoAo) -> VkaoResult {
    guarded(|| {
        // SAFETY: a non-null pointer from the caller, per the contract.
        let Some(ao) = (unsafe { ao.as_mut() }) else {
            return invalid("ao is NULL");
        };
        // SAFETY: per the function's contract.
        match unsafe { ao.ao.frame_finished() } {
            Ok(()) => VkaoResult::Success,
            Err(e) => failure(&e),
        }
    })
}

/// `name` as a header structure's NUL-terminated name field (its first 31 bytes).
fn c_name(name: &str) -> [c_char; 32] {
    let mut field = [0 as c_char; 32];
    for (slot, byte) in field.iter_mut().zip(name.bytes().take(31)) {
        *slot = byte as c_char;
    }
    field
}

/// `VkaoPassTime`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct VkaoPassTime {
    /// NUL-terminated pass name.
    pub name: [c_char; 32],
    /// GPU milliseconds.
    pub ms: f64,
}

/// `vkao_ao_last_timings`.
///
/// # Safety
/// `ao` came from [`vkao_ao_create`]; `frame` and `count` point at writable values;
/// `passes` holds `capacity` writable entries (may be NULL when `capacity` is 0).
#[no_mangle]
pub unsafe extern "C" fn vkao_ao_last_timings(
    ao: *const VkaoAo,
    frame: *mut u64,
    passes: *mut VkaoPassTime,
    capacity: u32,
    count: *mut u32,
) -> VkaoResult {
    guarded(|| {
        // SAFETY: a non-null pointer from the caller, per the contract.
        let Some(ao) = (unsafe { ao.as_ref() }) else {
            return invalid("ao is NULL");
        };
        if frame.is_null() || count.is_null() || (passes.is_null() && capacity > 0) {
            return invalid("frame, count or passes is NULL");
        }
        // Not a failure: the last error stays what it was.
        let Some(timings) = ao.ao.last_timings() else {
            return VkaoResult::NotReady;
        };
        // SAFETY: checked for NULL; writable per the contract.
        unsafe {
            frame.write(timings.frame);
            count.write(timings.passes.len() as u32);
        }
        for (i, pass) in timings.passes.iter().take(capacity as usize).enumerate() {
            let name = c_name(&pass.pass.to_string());
            // SAFETY: i < capacity entries, writable per the contract.
            unsafe { passes.add(i).write(VkaoPassTime { name, ms: pass.ms }) };
        }
        VkaoResult::Success
    })
}

/// `vkao_ao_destroy`.
///
/// # Safety
/// `ao` is NULL or came from [`vkao_ao_create`], and the GPU has finished its frames.
#[no_mangle]
pub unsafe extern "C" fn vkao_ao_destroy(ao: *mut VkaoAo) {
    if !ao.is_null() {
        // SAFETY: per the function's contract, a pointer Box::into_raw made.
        let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(ao) })));
    }
}

/// `vkao_struct_size`: the size of each of the header's structures as built here.
///
/// # Safety
/// `name` is NULL or a NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn vkao_struct_size(name: *const c_char) -> usize {
    if name.is_null() {
        return 0;
    }
    // SAFETY: a NUL-terminated string, per the contract.
    let name = unsafe { CStr::from_ptr(name) };
    match name.to_bytes() {
        b"VkaoHostOptions" => size_of::<VkaoHostOptions>(),
        b"VkaoMemory" => size_of::<VkaoMemory>(),
        b"VkaoSettings" => size_of::<VkaoSettings>(),
        b"VkaoImage" => size_of::<VkaoImage>(),
        b"VkaoState" => size_of::<VkaoState>(),
        b"VkaoAoDesc" => size_of::<VkaoAoDesc>(),
        b"VkaoFrameInput" => size_of::<VkaoFrameInput>(),
        b"VkaoPassTime" => size_of::<VkaoPassTime>(),
        b"VkaoImageBytes" => size_of::<VkaoImageBytes>(),
        _ => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vkao::view::MAX_JITTER_PIXELS;

    #[test]
    fn the_c_memory_callbacks_are_the_hook() {
        unsafe extern "C" fn allocate(
            user: *mut c_void,
            name: *const c_char,
            requirements: *const vk::MemoryRequirements,
            out: *mut VkaoMemory,
        ) -> vk::Result {
            // SAFETY: the hook passes valid pointers; `user` is the test's counter.
            unsafe {
                *user.cast::<u32>() += 1;
                if CStr::from_ptr(name).to_bytes() == b"refused" {
                    return vk::Result::ERROR_OUT_OF_DEVICE_MEMORY;
                }
                *out = VkaoMemory {
                    memory: ash::vk::Handle::from_raw(7),
                    offset: 256,
                    size: (*requirements).size,
                    memory_type_index: 0,
                };
            }
            vk::Result::SUCCESS
        }
        unsafe extern "C" fn free(user: *mut c_void, memory: *const VkaoMemory) {
            // SAFETY: as above.
            unsafe {
                assert_eq!((*memory).offset, 256);
                *user.cast::<u32>() += 100;
            }
        }
        let mut calls = 0u32;
        let mut options = VkaoHostOptions {
            synchronization2: 0,
            device_block_bytes: 0,
            debug_utils: 0,
            pipeline_cache: vk::PipelineCache::null(),
            allocate: Some(allocate),
            free: Some(free),
            memory_user: (&mut calls as *mut u32).cast(),
        };
        let hook = memory_hook(&options).unwrap().unwrap();
        let requirements = vk::MemoryRequirements {
            size: 4096,
            alignment: 256,
            memory_type_bits: 1,
        };
        let piece = hook.0.allocate("ao", requirements).unwrap();
        assert_eq!((piece.offset, piece.size), (256, 4096));
        let refused = hook.0.allocate("refused", requirements).unwrap_err();
        assert!(refused.contains("ERROR_OUT_OF_DEVICE_MEMORY"), "{refused}");
        hook.0.free(piece);
        drop(hook);
        assert_eq!(calls, 2 + 100);
        options.free = None;
        assert!(memory_hook(&options).is_err());
        options.allocate = None;
        assert!(memory_hook(&options).unwrap().is_none());
    }

    #[test]
    fn messages_name_the_c_fields() {
        let bad = AoSettings {
            gtao: HorizonSteps::new(65, 8),
            ..AoSettings::default()
        };
        let error = bad.validate().unwrap_err();
        assert_eq!(failure(&error), VkaoResult::InvalidArgument);
        // SAFETY: vkao_last_error returns this thread's NUL-terminated message.
        let message = unsafe { std::ffi::CStr::from_ptr(vkao_last_error()) }
            .to_string_lossy()
            .into_owned();
        assert!(message.contains("`gtao_slices`"), "{message}");
        assert_eq!(
            in_c_names(
                "FrameInput::normals.to_view must be ...; settings.bent_normals with no \
                 EngineConfig::bent_normals image"
            ),
            "VkaoFrameInput::normals_to_view must be ...; VkaoSettings::bent_normals with no \
             VkaoAoDesc::bent_normals image"
        );
    }

    #[test]
    fn resolution_denoise_controls_and_bent_normals_cross_the_c_settings_both_ways() {
        let ao = AoSettings {
            methods: vec![Method::Hbao],
            resolution: Resolution::Half,
            bent_normals: true,
            denoise: Denoise::Separable,
            tile: DepthTile::default().direct(),
            controls: Controls {
                power: 2.0,
                intensity: 0.5,
                fade: Some(Fade {
                    near: 4.0,
                    far: 8.0,
                }),
                blur_sharpness: 3.0,
            },
            ..AoSettings::default()
        };
        assert_eq!(
            VkaoSettings::from_settings(&ao).unwrap().to_settings(),
            Ok(ao.clone())
        );
        let plain = AoSettings {
            methods: vec![Method::Gtao],
            ..AoSettings::default()
        };
        assert_eq!(
            VkaoSettings::from_settings(&plain).unwrap().to_settings(),
            Ok(plain.clone())
        );
        let bad = VkaoSettings {
            resolution: 2,
            ..VkaoSettings::from_settings(&plain).unwrap()
        };
        assert_eq!(bad.to_settings(), Err("2 is not a VkaoResolution".into()));
        let bad = VkaoSettings {
            denoise: 2,
            ..VkaoSettings::from_settings(&plain).unwrap()
        };
        assert_eq!(bad.to_settings(), Err("2 is not a VkaoDenoise".into()));
        let bad = VkaoSettings {
            depth_reads: 3,
            ..VkaoSettings::from_settings(&plain).unwrap()
        };
        assert_eq!(bad.to_settings(), Err("3 is not a VkaoDepthReads".into()));
        let mut bad = VkaoSettings::from_settings(&plain).unwrap();
        bad.methods[0] = 7;
        assert_eq!(bad.to_settings(), Err("7 is not a VkaoMethod".into()));
        let five = AoSettings {
            methods: vec![Method::Gtao; MAX_METHODS + 1],
            ..plain
        };
        assert!(VkaoSettings::from_settings(&five).is_err());
    }

    /// The enumerators of `typedef VKAO_ENUM(NAME) { ... } NAME;` in `header`: `(enumerator,
    /// value)`, comments left out.
    fn enumerators(header: &str, name: &str) -> Vec<(String, u32)> {
        let body = header
            .split(&format!("typedef VKAO_ENUM({name}) {{"))
            .nth(1)
            .and_then(|rest| rest.split(&format!("}} {name};")).next())
            .unwrap_or_else(|| panic!("vkao.h declares no enum {name}"));
        let mut code = String::new();
        let mut rest = body;
        while let Some(start) = rest.find("/*") {
            code.push_str(&rest[..start]);
            let end = rest[start..].find("*/").expect("comments close");
            rest = &rest[start + end + 2..];
        }
        code.push_str(rest);
        code.split(',')
            .filter(|e| !e.trim().is_empty())
            .map(|e| {
                let (name, value) = e.split_once('=').expect("every enumerator has its value");
                let value = value.trim().parse().expect("a decimal value");
                (name.trim().to_string(), value)
            })
            .collect()
    }

    #[test]
    fn the_headers_methods_are_the_method_tables() {
        let header = include_str!("../../include/vkao.h");
        let mut declared = enumerators(header, "VkaoMethod");
        let mut described: Vec<(String, u32)> = Method::ALL
            .into_iter()
            .filter_map(|m| {
                let name = m.name().to_uppercase().replace('-', "_");
                Some((format!("VKAO_METHOD_{name}"), m.spec().c_value?))
            })
            .collect();
        declared.sort();
        described.sort();
        assert_eq!(declared, described);
        assert!(!declared.is_empty());
        for (_, value) in &declared {
            let method = method_of(*value).unwrap();
            assert_eq!(method_value(method), Ok(*value));
        }
        assert_eq!(method_of(u32::MAX), None);
        assert!(
            header.contains(&format!("#define VKAO_MAX_METHODS {MAX_METHODS}\n")),
            "VKAO_MAX_METHODS is not {MAX_METHODS}"
        );
        assert!(
            header.contains(&format!(
                "#define VKAO_MAX_FRAMES_IN_FLIGHT {MAX_FRAMES_IN_FLIGHT}\n"
            )),
            "VKAO_MAX_FRAMES_IN_FLIGHT is not {MAX_FRAMES_IN_FLIGHT}"
        );
        assert!(
            header.contains(&format!(
                "#define VKAO_MAX_JITTER_PIXELS {MAX_JITTER_PIXELS:.1}f\n"
            )),
            "VKAO_MAX_JITTER_PIXELS is not {MAX_JITTER_PIXELS}"
        );
    }

    #[test]
    fn the_headers_depth_reads_are_the_librarys() {
        let header = include_str!("../../include/vkao.h");
        let declared = enumerators(header, "VkaoDepthReads");
        let expected = [
            ("VKAO_DEPTH_READS_FOR_DEVICE", DepthReads::ForDevice),
            ("VKAO_DEPTH_READS_SHARED", DepthReads::Shared),
            ("VKAO_DEPTH_READS_DIRECT", DepthReads::Direct),
        ];
        assert_eq!(declared.len(), expected.len());
        let gtao = AoSettings {
            methods: vec![Method::Gtao],
            ..AoSettings::default()
        };
        let base = VkaoSettings::from_settings(&gtao).unwrap();
        for ((name, value), (expected_name, reads)) in declared.into_iter().zip(expected) {
            assert_eq!(name, expected_name);
            assert_eq!(depth_reads_value(reads), value);
            let settings = VkaoSettings {
                depth_reads: value,
                ..base
            };
            assert_eq!(settings.to_settings().map(|s| s.tile.reads), Ok(reads));
        }
        // A value-initialised field (0) leaves the choice to the device.
        assert_eq!(base.depth_reads, 0);
    }
}
