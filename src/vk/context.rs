//! The Vulkan instance, the chosen device and its one queue, and the memory allocator.
//!
//! vkao's own device has Vulkan 1.3 with `synchronization2` and `dynamicRendering` enabled,
//! plus timestamps on a queue family that does graphics and compute; any conformant driver
//! has these (lavapipe does). On a host's device vkao needs only Vulkan 1.3, compute and
//! timestamps on the host's queue family: no extra feature (its SPIR-V is 1.5, which declares
//! workgroup sizes without `maintenance4`, and without `synchronization2` it records Vulkan
//! 1.0 barriers, [`HostOptions::synchronization2`]).

use std::ffi::CStr;
use std::mem::ManuallyDrop;
use std::sync::{Arc, Mutex};

use super::memory_hook::MemoryHook;
use super::shared_pipeline::Pipelines;

use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};

use super::validation::{messenger_info, ValidationLog, VALIDATION_LAYER};
use crate::error::{Error, Result};

/// How to create a [`Context`].
#[derive(Debug, Clone, Default)]
pub struct ContextOptions {
    /// Pick the first device whose name contains this (case-insensitive).
    pub device_filter: Option<String>,
    /// Enable the Khronos validation layer with synchronization validation.
    pub validate: bool,
    /// Print each validation message to stderr as it arrives.
    pub echo_validation: bool,
}

/// What a host says about its device when it hands it to vkao ([`Context::from_host`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HostOptions {
    /// The host enabled the `synchronization2` feature: vkao records sync2 barriers and
    /// timestamps. Without it (the default, which works on every device) vkao records
    /// Vulkan 1.0 ones, and reads sampled depth in GENERAL layout.
    pub synchronization2: bool,
    /// The size of the device-local memory blocks vkao's allocator takes from the device
    /// (an image larger than a block gets an allocation of its own).
    pub device_block_bytes: u64,
    /// The size of its host-visible blocks (vkao's engine path allocates none).
    pub host_block_bytes: u64,
    /// The host's instance has `VK_EXT_debug_utils` enabled: vkao then labels each pass it
    /// records (`vkao gtao`, `vkao gtao.denoise`, ...) and names the objects it creates
    /// (`vkao linear depth`, ...), so that RenderDoc, Nsight and the validation layer's
    /// messages show them. Off by default: the extension's functions exist only where the
    /// instance enabled it.
    pub debug_utils: bool,
    /// A pipeline cache of the host's to create vkao's pipelines through (null: none). The
    /// host owns it: it may fill it from disk before and store its data after (vkao's
    /// pipelines land in it), and destroys it after the context. Shared by the context's
    /// objects, so it must not be created EXTERNALLY_SYNCHRONIZED.
    pub pipeline_cache: vk::PipelineCache,
    /// Where vkao's device-local images and buffers take their memory from: the engine's
    /// own allocator or block ([`super::memory_hook`]); `None`, vkao's allocator with
    /// blocks of `device_block_bytes`.
    pub memory_hook: Option<MemoryHook>,
}

impl Default for HostOptions {
    fn default() -> Self {
        HostOptions {
            synchronization2: false,
            // vkao's images take 10-12 bytes a pixel: 21-25 MB at 1920 x 1080.
            device_block_bytes: 32 << 20,
            host_block_bytes: 4 << 20,
            debug_utils: false,
            pipeline_cache: vk::PipelineCache::null(),
            memory_hook: None,
        }
    }
}

impl ContextOptions {
    /// Options from the environment: `VKAO_DEVICE=SUBSTRING` and `VKAO_VALIDATE=1`.
    pub fn from_env() -> Self {
        let device_filter = std::env::var("VKAO_DEVICE").ok().filter(|s| !s.is_empty());
        let validate = std::env::var("VKAO_VALIDATE").is_ok_and(|v| v == "1");
        ContextOptions {
            device_filter,
            validate,
            echo_validation: validate,
        }
    }
}

/// What vkao knows about the device it runs on.
#[derive(Debug, Clone)]
pub struct DeviceInfo {
    /// The device's name, as the driver reports it.
    pub name: String,
    /// The driver's name and version info.
    pub driver: String,
    /// Discrete, integrated, virtual or CPU.
    pub device_type: vk::PhysicalDeviceType,
    /// The Vulkan version the device supports, packed as `vk::make_api_version` does.
    pub api_version: u32,
    /// Nanoseconds per timestamp tick.
    pub timestamp_period_ns: f64,
    /// Valid bits of timestamps on the queue family.
    pub timestamp_valid_bits: u32,
    /// The largest width or height of a 2D image, in pixels.
    pub max_image_dimension_2d: u32,
    /// Shared memory one compute workgroup may use, in bytes.
    pub max_compute_shared_memory: u32,
    /// Threads one compute workgroup may have.
    pub max_compute_invocations: u32,
    /// The largest x and y sizes of a compute workgroup.
    pub max_workgroup_size: [u32; 2],
    /// The most texels a texel buffer may hold.
    pub max_texel_buffer_elements: u32,
    /// The granularity at which a buffer and an optimally tiled image may not share memory
    /// (`bufferImageGranularity`).
    pub buffer_image_granularity: u64,
}

impl DeviceInfo {
    /// A CPU implementation (lavapipe, SwiftShader): shared memory is ordinary memory there.
    pub fn is_cpu(&self) -> bool {
        self.device_type == vk::PhysicalDeviceType::CPU
    }
}

/// What a context created itself, and so destroys.
struct Owned {
    _entry: ash::Entry,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
}

/// A Vulkan device vkao works on: its own headless one ([`Context::new`]) or a host
/// engine's ([`Context::from_host`]). Everything vkao creates holds an `Arc<Context>`, so the
/// device outlives every resource made from it.
///
/// `Send` and `Sync`: objects on one context may be created, recorded and dropped on
/// different threads at once. Its allocator and its own queue are locked inside; on a
/// host's device vkao never touches a queue.
pub struct Context {
    /// `None` for a host's device: nothing of the host's is ever destroyed.
    owned: Option<Owned>,
    pub(crate) instance: ash::Instance,
    // Behind an Arc so that its address, handed to the layer as user data, stays fixed, and
    // so that a caller can read it after the context is gone.
    validation: Option<Arc<ValidationLog>>,
    pub(crate) physical_device: vk::PhysicalDevice,
    pub(crate) device: ash::Device,
    /// vkao's own queue; `None` on a host's device, whose queues vkao never touches.
    pub(crate) queue: Option<vk::Queue>,
    /// Held around every use of `queue`, which Vulkan asks callers to synchronise: frames
    /// on one context may submit from several threads.
    pub(crate) queue_lock: Mutex<()>,
    pub(crate) queue_family: u32,
    pub(crate) allocator: ManuallyDrop<Mutex<Allocator>>,
    info: DeviceInfo,
    /// Whether the device has `synchronization2` enabled.
    synchronization2: bool,
    /// `VK_EXT_debug_utils`'s device functions, where the instance enabled it.
    debug_utils: Option<ash::ext::debug_utils::Device>,
    /// The pipelines every object on this context shares.
    pub(crate) pipelines: Pipelines,
    /// The engine's memory for device-local resources, when it gave a hook.
    pub(crate) memory_hook: Option<MemoryHook>,
    /// Held around every call of the hook: never two at once on one context.
    pub(crate) hook_lock: Mutex<()>,
}

impl Context {
    /// Creates the instance and the device.
    pub fn new(options: &ContextOptions) -> Result<Arc<Context>> {
        // SAFETY: loading the system's Vulkan loader runs its initialisation code, which is
        // the documented way to use it; no other thread is racing on loader state here.
        let entry =
            unsafe { ash::Entry::load() }.map_err(|e| Error::NoVulkanLoader(e.to_string()))?;
        let validation = options
            .validate
            .then(|| Arc::new(ValidationLog::new(options.echo_validation)));
        if validation.is_some() && !has_validation_layer(&entry)? {
            return Err(Error::NoValidationLayer);
        }
        let instance = create_instance(&entry, validation.as_deref())?;
        let debug = match validation.as_deref() {
            Some(log) => {
                let loader = ash::ext::debug_utils::Instance::new(&entry, &instance);
                // SAFETY: the instance was created with VK_EXT_debug_utils; `log` lives in an
                // Arc the context holds until after the messenger is destroyed.
                let messenger =
                    unsafe { loader.create_debug_utils_messenger(&messenger_info(log), None) };
                match messenger {
                    Ok(m) => Some((loader, m)),
                    Err(e) => {
                        // SAFETY: nothing was created from the instance yet.
                        unsafe { instance.destroy_instance(None) };
                        return Err(Error::vk("vkCreateDebugUtilsMessengerEXT")(e));
                    }
                }
            }
            None => None,
        };
        let partial = PartialContext {
            instance: Some(instance),
            debug,
        };
        let instance_ref = partial.instance.as_ref().expect("set above");
        let (physical_device, queue_family, info) =
            pick_device(instance_ref, options.device_filter.as_deref())?;
        let device = create_device(instance_ref, physical_device, queue_family, &info)?;
        // SAFETY: the queue family and index 0 were requested at device creation.
        let queue = unsafe { device.get_device_queue(queue_family, 0) };
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance_ref.clone(),
            device: device.clone(),
            physical_device,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        });
        let allocator = match allocator {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: nothing was created from the device yet.
                unsafe { device.destroy_device(None) };
                return Err(Error::Allocation {
                    what: "the allocator".into(),
                    message: e.to_string(),
                });
            }
        };
        let (instance, debug) = partial.release();
        // The instance has the extension exactly when it has a messenger (validation on).
        let debug_utils = debug
            .as_ref()
            .map(|_| ash::ext::debug_utils::Device::new(&instance, &device));
        Ok(Arc::new(Context {
            owned: Some(Owned {
                _entry: entry,
                debug,
            }),
            instance,
            validation,
            physical_device,
            device,
            queue: Some(queue),
            queue_lock: Mutex::new(()),
            queue_family,
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            info,
            synchronization2: true,
            debug_utils,
            pipelines: Pipelines::new(vk::PipelineCache::null()),
            memory_hook: None,
            hook_lock: Mutex::new(()),
        }))
    }

    /// A context on a host engine's device. vkao allocates its own memory and objects on it,
    /// records into command buffers the host gives it, and never creates, submits to or
    /// waits on the host's queues, nor destroys anything the host owns.
    ///
    /// `queue_family` is the family of the command buffers vkao will record into; it must
    /// support compute and timestamps (checked).
    ///
    /// # Safety
    /// `instance`, `device` and `physical_device` are the host's live handles, the device was
    /// created from that physical device with Vulkan 1.3 (and with `synchronization2`
    /// enabled if `options` says so), and they outlive the context and everything made from
    /// it.
    pub unsafe fn from_host(
        instance: &ash::Instance,
        device: &ash::Device,
        physical_device: vk::PhysicalDevice,
        queue_family: u32,
        options: &HostOptions,
    ) -> Result<Arc<Context>> {
        let info = device_info(instance, physical_device, queue_family)?;
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: device.clone(),
            physical_device,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: gpu_allocator::AllocationSizes::new(
                options.device_block_bytes,
                options.host_block_bytes,
            ),
        })
        .map_err(|e| Error::Allocation {
            what: "the allocator".into(),
            message: e.to_string(),
        })?;
        Ok(Arc::new(Context {
            owned: None,
            instance: instance.clone(),
            validation: None,
            physical_device,
            device: device.clone(),
            queue: None,
            queue_lock: Mutex::new(()),
            queue_family,
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            info,
            synchronization2: options.synchronization2,
            debug_utils: options
                .debug_utils
                .then(|| ash::ext::debug_utils::Device::new(instance, device)),
            pipelines: Pipelines::new(options.pipeline_cache),
            memory_hook: options.memory_hook.clone(),
            hook_lock: Mutex::new(()),
        }))
    }

    /// Names `object` for debuggers (`vkao NAME`), where `VK_EXT_debug_utils` is on; a
    /// name that cannot be set is no failure.
    pub(crate) fn name_object<H: vk::Handle>(&self, object: H, name: &str) {
        let Some(debug) = &self.debug_utils else {
            return;
        };
        let Ok(name) = std::ffi::CString::new(format!("vkao {name}")) else {
            return;
        };
        let info = vk::DebugUtilsObjectNameInfoEXT::default()
            .object_handle(object)
            .object_name(&name);
        // SAFETY: `object` is a live handle of this device and `info` outlives the call.
        let _ = unsafe { debug.set_debug_utils_object_name(&info) };
    }

    /// Opens a command-buffer label `vkao NAME`, where `VK_EXT_debug_utils` is on; each
    /// must be closed by [`Self::end_label`] in the same command buffer.
    ///
    /// # Safety
    /// `cmd` is recording on this device.
    pub(crate) unsafe fn begin_label(&self, cmd: vk::CommandBuffer, name: &str) {
        let Some(debug) = &self.debug_utils else {
            return;
        };
        let name = std::ffi::CString::new(format!("vkao {name}")).unwrap_or_default();
        let label = vk::DebugUtilsLabelEXT::default().label_name(&name);
        // SAFETY: per the function's contract; `label` outlives the call.
        unsafe { debug.cmd_begin_debug_utils_label(cmd, &label) };
    }

    /// Closes the label [`Self::begin_label`] opened.
    ///
    /// # Safety
    /// `cmd` is recording on this device, with a label of vkao's open.
    pub(crate) unsafe fn end_label(&self, cmd: vk::CommandBuffer) {
        if let Some(debug) = &self.debug_utils {
            // SAFETY: per the function's contract.
            unsafe { debug.cmd_end_debug_utils_label(cmd) };
        }
    }

    /// Whether vkao records sync2 barriers and timestamps on this device (always on its own
    /// device; as [`HostOptions::synchronization2`] says on a host's).
    pub fn synchronization2(&self) -> bool {
        self.synchronization2
    }

    /// The device, for recording.
    pub fn device(&self) -> &ash::Device {
        &self.device
    }

    /// Facts about the device.
    pub fn info(&self) -> &DeviceInfo {
        &self.info
    }

    /// The physical device behind [`Self::device`].
    pub fn physical_device(&self) -> vk::PhysicalDevice {
        self.physical_device
    }

    /// The queue family of the command buffers vkao records into.
    pub fn queue_family(&self) -> u32 {
        self.queue_family
    }

    /// Whether memory type `index` is device-local on this device.
    pub(crate) fn is_device_local_type(&self, index: u32) -> bool {
        // SAFETY: a query of the live physical device the context was made for.
        let properties = unsafe {
            self.instance
                .get_physical_device_memory_properties(self.physical_device)
        };
        index < properties.memory_type_count
            && properties.memory_types[index as usize]
                .property_flags
                .contains(vk::MemoryPropertyFlags::DEVICE_LOCAL)
    }

    /// How many compute pipelines vkao has created on this context: each is created once
    /// and shared by every object on it, so after [`crate::engine::EngineAo::prepare`] this
    /// stays put while frames are recorded and settings change.
    pub fn pipelines_created(&self) -> u64 {
        self.pipelines.created()
    }

    /// The device bytes vkao's allocations on this context hold now (its images and
    /// buffers, as the allocator counts them; the memory blocks it took from the device
    /// for them are [`HostOptions::device_block_bytes`] each, or one an image if larger).
    pub fn allocated_bytes(&self) -> u64 {
        self.allocator
            .lock()
            .map_or(0, |a| a.generate_report().total_allocated_bytes)
    }

    /// vkao's own queue: `None` on a host's device. vkao submits to it under a lock of its
    /// own; a caller that submits to it too must not do so while a headless frame of this
    /// context may be submitting on another thread.
    pub fn queue(&self) -> Option<vk::Queue> {
        self.queue
    }

    /// The validation log, when validation is on.
    pub fn validation(&self) -> Option<&Arc<ValidationLog>> {
        self.validation.as_ref()
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        // SAFETY: every resource holds an Arc<Context>, so none is alive now. The allocator's
        // memory is freed in every case; the device and instance only when vkao created them
        // (after waiting for the device to be idle), children first.
        unsafe {
            self.pipelines.clear();
            ManuallyDrop::drop(&mut self.allocator);
            if let Some(mut owned) = self.owned.take() {
                let _ = self.device.device_wait_idle();
                self.device.destroy_device(None);
                if let Some((loader, messenger)) = owned.debug.take() {
                    loader.destroy_debug_utils_messenger(messenger, None);
                }
                self.instance.destroy_instance(None);
            }
        }
    }
}

/// Destroys the instance (and messenger) if device setup fails half way.
struct PartialContext {
    instance: Option<ash::Instance>,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
}

impl PartialContext {
    fn release(
        mut self,
    ) -> (
        ash::Instance,
        Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    ) {
        let instance = self.instance.take().expect("released once");
        (instance, self.debug.take())
    }
}

impl Drop for PartialContext {
    fn drop(&mut self) {
        // SAFETY: only reached on an error path, before any device object exists.
        unsafe {
            if let Some((loader, messenger)) = self.debug.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            if let Some(instance) = self.instance.take() {
                instance.destroy_instance(None);
            }
        }
    }
}

fn has_validation_layer(entry: &ash::Entry) -> Result<bool> {
    // SAFETY: a plain query of the loader.
    let layers = unsafe { entry.enumerate_instance_layer_properties() }
        .map_err(Error::vk("vkEnumerateInstanceLayerProperties"))?;
    Ok(layers
        .iter()
        .any(|l| l.layer_name_as_c_str().is_ok_and(|n| n == VALIDATION_LAYER)))
}

fn create_instance(
    entry: &ash::Entry,
    validation: Option<&ValidationLog>,
) -> Result<ash::Instance> {
    let app = vk::ApplicationInfo::default()
        .application_name(c"vkao")
        .engine_name(c"vkao")
        .api_version(vk::API_VERSION_1_3);
    let layers = [VALIDATION_LAYER.as_ptr()];
    let extensions = [ash::ext::debug_utils::NAME.as_ptr()];
    let features = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
    let mut validation_features =
        vk::ValidationFeaturesEXT::default().enabled_validation_features(&features);
    let mut create_info = vk::InstanceCreateInfo::default().application_info(&app);
    // Also catches messages from instance creation and destruction.
    let mut messenger = validation.map(messenger_info);
    if let Some(messenger) = messenger.as_mut() {
        create_info = create_info
            .enabled_layer_names(&layers)
            .enabled_extension_names(&extensions)
            .push_next(&mut validation_features)
            .push_next(messenger);
    }
    // SAFETY: every pointer in create_info refers to locals that outlive the call.
    unsafe { entry.create_instance(&create_info, None) }.map_err(|e| match e {
        vk::Result::ERROR_INCOMPATIBLE_DRIVER => Error::NoDevice(None),
        // No instance is large; the loader says this of a manifest it cannot parse.
        vk::Result::ERROR_OUT_OF_HOST_MEMORY | vk::Result::ERROR_INITIALIZATION_FAILED => {
            Error::NoDriver(e)
        }
        other => Error::vk("vkCreateInstance")(other),
    })
}

fn device_rank(device_type: vk::PhysicalDeviceType) -> u32 {
    match device_type {
        vk::PhysicalDeviceType::DISCRETE_GPU => 0,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 3,
        _ => 4,
    }
}

/// The best device matching the filter (discrete first), its queue family and its facts.
fn pick_device(
    instance: &ash::Instance,
    filter: Option<&str>,
) -> Result<(vk::PhysicalDevice, u32, DeviceInfo)> {
    // SAFETY: plain queries on a live instance.
    let devices = unsafe { instance.enumerate_physical_devices() }
        .map_err(Error::vk("vkEnumeratePhysicalDevices"))?;
    let mut candidates = Vec::new();
    for physical in devices {
        // SAFETY: `physical` came from this instance.
        let properties = unsafe { instance.get_physical_device_properties(physical) };
        let name = c_chars(&properties.device_name);
        if let Some(filter) = filter {
            if !name.to_lowercase().contains(&filter.to_lowercase()) {
                continue;
            }
        }
        candidates.push((
            device_rank(properties.device_type),
            physical,
            properties,
            name,
        ));
    }
    candidates.sort_by_key(|c| c.0);
    let Some((_, physical, properties, name)) = candidates.into_iter().next() else {
        return Err(Error::NoDevice(filter.map(str::to_string)));
    };
    let missing = |feature: &'static str| Error::MissingFeature {
        device: name.clone(),
        feature,
    };
    if properties.api_version < vk::API_VERSION_1_3 {
        return Err(missing("Vulkan 1.3"));
    }
    let mut features13 = vk::PhysicalDeviceVulkan13Features::default();
    let mut features = vk::PhysicalDeviceFeatures2::default().push_next(&mut features13);
    // SAFETY: `physical` came from this instance, which is Vulkan 1.3.
    unsafe { instance.get_physical_device_features2(physical, &mut features) };
    for (enabled, feature) in [
        (features13.synchronization2, "synchronization2"),
        (features13.dynamic_rendering, "dynamicRendering"),
    ] {
        if enabled == vk::FALSE {
            return Err(missing(feature));
        }
    }
    // SAFETY: as above.
    let families = unsafe { instance.get_physical_device_queue_family_properties(physical) };
    let wanted = vk::QueueFlags::GRAPHICS | vk::QueueFlags::COMPUTE;
    let Some(family) = families.iter().position(|f| f.queue_flags.contains(wanted)) else {
        return Err(missing("a graphics and compute queue"));
    };
    let info = device_info(instance, physical, family as u32)?;
    Ok((physical, family as u32, info))
}

/// The facts vkao needs about a device and one of its queue families, checked: Vulkan 1.3,
/// compute and timestamps on the family.
fn device_info(
    instance: &ash::Instance,
    physical: vk::PhysicalDevice,
    family: u32,
) -> Result<DeviceInfo> {
    // SAFETY: plain queries on a live instance and one of its physical devices.
    let properties = unsafe { instance.get_physical_device_properties(physical) };
    let name = c_chars(&properties.device_name);
    let missing = |feature: &'static str| Error::MissingFeature {
        device: name.clone(),
        feature,
    };
    if properties.api_version < vk::API_VERSION_1_3 {
        return Err(missing("Vulkan 1.3"));
    }
    // SAFETY: as above.
    let families = unsafe { instance.get_physical_device_queue_family_properties(physical) };
    let Some(props) = families.get(family as usize) else {
        return Err(Error::invalid(
            "queue family",
            format!("queue family {family} does not exist"),
        ));
    };
    if !props.queue_flags.contains(vk::QueueFlags::COMPUTE) {
        return Err(missing("compute on the given queue family"));
    }
    let valid_bits = props.timestamp_valid_bits;
    if valid_bits == 0 || properties.limits.timestamp_compute_and_graphics == vk::FALSE {
        return Err(missing("timestampComputeAndGraphics"));
    }
    let mut driver = vk::PhysicalDeviceDriverProperties::default();
    let mut properties2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
    // SAFETY: as above.
    unsafe { instance.get_physical_device_properties2(physical, &mut properties2) };
    let driver_name = format!(
        "{} {}",
        c_chars(&driver.driver_name),
        c_chars(&driver.driver_info)
    );
    let info = DeviceInfo {
        name,
        driver: driver_name.trim().to_string(),
        device_type: properties.device_type,
        api_version: properties.api_version,
        timestamp_period_ns: f64::from(properties.limits.timestamp_period),
        timestamp_valid_bits: valid_bits,
        max_image_dimension_2d: properties.limits.max_image_dimension2_d,
        max_compute_shared_memory: properties.limits.max_compute_shared_memory_size,
        max_compute_invocations: properties.limits.max_compute_work_group_invocations,
        max_workgroup_size: [
            properties.limits.max_compute_work_group_size[0],
            properties.limits.max_compute_work_group_size[1],
        ],
        max_texel_buffer_elements: properties.limits.max_texel_buffer_elements,
        buffer_image_granularity: properties.limits.buffer_image_granularity,
    };
    Ok(info)
}

fn create_device(
    instance: &ash::Instance,
    physical: vk::PhysicalDevice,
    queue_family: u32,
    info: &DeviceInfo,
) -> Result<ash::Device> {
    let priorities = [1.0];
    let queues = [vk::DeviceQueueCreateInfo::default()
        .queue_family_index(queue_family)
        .queue_priorities(&priorities)];
    let mut features13 = vk::PhysicalDeviceVulkan13Features::default()
        .synchronization2(true)
        .dynamic_rendering(true);
    let create_info = vk::DeviceCreateInfo::default()
        .queue_create_infos(&queues)
        .push_next(&mut features13);
    // SAFETY: the features were checked in pick_device; pointers refer to live locals.
    unsafe { instance.create_device(physical, &create_info, None) }.map_err(|e| match e {
        vk::Result::ERROR_FEATURE_NOT_PRESENT => Error::MissingFeature {
            device: info.name.clone(),
            feature: "a Vulkan 1.3 core feature",
        },
        other => Error::vk("vkCreateDevice")(other),
    })
}

/// A fixed-size C string field as a Rust string.
fn c_chars(chars: &[std::ffi::c_char]) -> String {
    // SAFETY: c_char and u8 have the same size and alignment.
    let bytes = unsafe { std::slice::from_raw_parts(chars.as_ptr().cast::<u8>(), chars.len()) };
    CStr::from_bytes_until_nul(bytes)
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}
