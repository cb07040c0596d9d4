//! vkao inside a host engine: the test creates its own instance, device, queue, command
//! pool, images and memory with plain ash (no vkao helper), fills its depth image with its
//! own commands, records vkao between two passes of its own in one command buffer, submits
//! to its own queue and checks the output against vkao's own frame path on the same depth.
//! Validation (with synchronization validation) is on and must stay silent, destruction and
//! leak checks included.

use std::ffi::{c_void, CStr};
use std::sync::{Arc, Mutex};

use ash::vk;
use vkao::engine::{
    EngineAo, EngineConfig, FrameInput, HostImage, HostState, NormalsFrame, NormalsInput,
    OutputWrite,
};
use vkao::headless::Frame;
use vkao::headless::Scene;
use vkao::settings::normals::{octahedral_encode, NormalEncoding, NormalSource};
use vkao::settings::AoSettings;
use vkao::settings::FrameSettings;
use vkao::view::{Far, Projection};
use vkao::vk::{Context, ContextOptions, HostOptions};
use vkao::{Method, PassId};

/// The messages of one engine's instance (each test has its own, as the tests run in
/// parallel).
type MessageLog = Arc<Mutex<Vec<String>>>;

unsafe extern "system" fn on_message(
    _severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes valid callback data for the duration of the call; `user` is
    // the engine's log, which outlives its instance.
    let (text, log) = unsafe {
        (
            CStr::from_ptr((*data).p_message)
                .to_string_lossy()
                .into_owned(),
            &*(user as *const Mutex<Vec<String>>),
        )
    };
    log.lock().unwrap().push(text);
    vk::FALSE
}

/// The depth's state after the engine's upload: on entry to vkao and on exit.
const UPLOADED: HostState = HostState {
    layout: vk::ImageLayout::TRANSFER_DST_OPTIMAL,
    stage: vk::PipelineStageFlags2::COPY,
    access: vk::AccessFlags2::TRANSFER_WRITE,
};

/// The options every context of these tests uses, so that vkao's own frame and the engine
/// run on the device vkao would choose.
fn vkao_options() -> ContextOptions {
    ContextOptions {
        device_filter: std::env::var("VKAO_DEVICE").ok(),
        validate: false,
        echo_validation: false,
    }
}

/// The engine's own Vulkan objects.
struct Engine {
    log: MessageLog,
    _entry: ash::Entry,
    instance: ash::Instance,
    debug: (ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT),
    physical: vk::PhysicalDevice,
    device: ash::Device,
    family: u32,
    queue: vk::Queue,
    pool: vk::CommandPool,
    /// Whether the device has synchronization2 (and maintenance4) enabled. The engine's own
    /// commands are Vulkan 1.0 either way.
    synchronization2: bool,
}

impl Engine {
    /// An engine on the device vkao's own contexts choose (by name), with synchronization2
    /// and maintenance4 enabled.
    fn new() -> Engine {
        Self::with_features(true)
    }

    /// As [`Engine::new`], enabling synchronization2 and maintenance4 only if asked.
    fn with_features(synchronization2: bool) -> Engine {
        let device_name = Context::new(&vkao_options()).unwrap().info().name.clone();
        let log = MessageLog::default();
        // SAFETY (whole test): plain Vulkan calls with valid create infos; every object is
        // destroyed in Drop after the device is idle; the log outlives the instance.
        unsafe {
            let entry = ash::Entry::load().expect("a Vulkan loader");
            let app = vk::ApplicationInfo::default().api_version(vk::API_VERSION_1_3);
            let layers = [c"VK_LAYER_KHRONOS_validation".as_ptr()];
            let extensions = [ash::ext::debug_utils::NAME.as_ptr()];
            let enables = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
            let mut features =
                vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
            // One for instance creation and destruction, one for the messenger itself (whose
            // create info must have no pNext, which push_next below would give it).
            let messenger_info = || {
                vk::DebugUtilsMessengerCreateInfoEXT::default()
                    .message_severity(
                        vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                            | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
                    )
                    .message_type(
                        vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                            | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                            | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
                    )
                    .pfn_user_callback(Some(on_message))
                    .user_data(Arc::as_ptr(&log) as *mut c_void)
            };
            let mut messenger = messenger_info();
            let info = vk::InstanceCreateInfo::default()
                .application_info(&app)
                .enabled_layer_names(&layers)
                .enabled_extension_names(&extensions)
                .push_next(&mut features)
                .push_next(&mut messenger);
            let instance = entry
                .create_instance(&info, None)
                .expect("an instance with validation");
            let loader = ash::ext::debug_utils::Instance::new(&entry, &instance);
            let debug = (
                loader.clone(),
                loader
                    .create_debug_utils_messenger(&messenger_info(), None)
                    .unwrap(),
            );
            let physical = instance
                .enumerate_physical_devices()
                .unwrap()
                .into_iter()
                .find(|&p| {
                    let properties = instance.get_physical_device_properties(p);
                    CStr::from_ptr(properties.device_name.as_ptr()).to_string_lossy()
                        == device_name.as_str()
                })
                .expect("the device vkao chooses");
            let family = instance
                .get_physical_device_queue_family_properties(physical)
                .iter()
                .position(|f| {
                    f.queue_flags
                        .contains(vk::QueueFlags::GRAPHICS | vk::QueueFlags::COMPUTE)
                })
                .unwrap() as u32;
            let priorities = [1.0];
            let queues = [vk::DeviceQueueCreateInfo::default()
                .queue_family_index(family)
                .queue_priorities(&priorities)];
            let mut features13 = vk::PhysicalDeviceVulkan13Features::default()
                .synchronization2(synchronization2)
                .maintenance4(synchronization2);
            let mut device_info = vk::DeviceCreateInfo::default().queue_create_infos(&queues);
            if synchronization2 {
                device_info = device_info.push_next(&mut features13);
            }
            let device = instance
                .create_device(physical, &device_info, None)
                .unwrap();
            let queue = device.get_device_queue(family, 0);
            let pool = device
                .create_command_pool(
                    &vk::CommandPoolCreateInfo::default().queue_family_index(family),
                    None,
                )
                .unwrap();
            Engine {
                log,
                _entry: entry,
                instance,
                debug,
                physical,
                device,
                family,
                queue,
                pool,
                synchronization2,
            }
        }
    }

    fn memory(
        &self,
        requirements: vk::MemoryRequirements,
        flags: vk::MemoryPropertyFlags,
    ) -> vk::DeviceMemory {
        // SAFETY: as in new().
        unsafe {
            let props = self
                .instance
                .get_physical_device_memory_properties(self.physical);
            let index = (0..props.memory_type_count)
                .find(|&i| {
                    requirements.memory_type_bits & (1 << i) != 0
                        && props.memory_types[i as usize]
                            .property_flags
                            .contains(flags)
                })
                .unwrap();
            let info = vk::MemoryAllocateInfo::default()
                .allocation_size(requirements.size)
                .memory_type_index(index);
            self.device.allocate_memory(&info, None).unwrap()
        }
    }

    fn image(
        &self,
        format: vk::Format,
        extent: vk::Extent2D,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
    ) -> (vk::Image, vk::ImageView, vk::DeviceMemory) {
        self.image_layers(format, extent, usage, aspect, 1)
    }

    /// An image of `layers` array layers, with a view of them all (2D for one layer, 2D
    /// array for more).
    fn image_layers(
        &self,
        format: vk::Format,
        extent: vk::Extent2D,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
        layers: u32,
    ) -> (vk::Image, vk::ImageView, vk::DeviceMemory) {
        // SAFETY: as in new().
        unsafe {
            let info = vk::ImageCreateInfo::default()
                .image_type(vk::ImageType::TYPE_2D)
                .format(format)
                .extent(vk::Extent3D {
                    width: extent.width,
                    height: extent.height,
                    depth: 1,
                })
                .mip_levels(1)
                .array_layers(layers)
                .samples(vk::SampleCountFlags::TYPE_1)
                .usage(usage);
            let image = self.device.create_image(&info, None).unwrap();
            let memory = self.memory(
                self.device.get_image_memory_requirements(image),
                vk::MemoryPropertyFlags::DEVICE_LOCAL,
            );
            self.device.bind_image_memory(image, memory, 0).unwrap();
            let range = vk::ImageSubresourceRange {
                aspect_mask: aspect,
                base_mip_level: 0,
                level_count: 1,
                base_array_layer: 0,
                layer_count: layers,
            };
            let view_type = match layers {
                1 => vk::ImageViewType::TYPE_2D,
                _ => vk::ImageViewType::TYPE_2D_ARRAY,
            };
            let view_info = vk::ImageViewCreateInfo::default()
                .image(image)
                .view_type(view_type)
                .format(format)
                .subresource_range(range);
            (
                image,
                self.device.create_image_view(&view_info, None).unwrap(),
                memory,
            )
        }
    }

    fn buffer(&self, size: u64, usage: vk::BufferUsageFlags) -> (vk::Buffer, vk::DeviceMemory) {
        // SAFETY: as in new().
        unsafe {
            let buffer = self
                .device
                .create_buffer(
                    &vk::BufferCreateInfo::default().size(size).usage(usage),
                    None,
                )
                .unwrap();
            let flags =
                vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT;
            let memory = self.memory(self.device.get_buffer_memory_requirements(buffer), flags);
            self.device.bind_buffer_memory(buffer, memory, 0).unwrap();
            (buffer, memory)
        }
    }

    /// A primary command buffer from the engine's pool, recording.
    fn begin(&self) -> vk::CommandBuffer {
        // SAFETY: as in new().
        unsafe {
            let info = vk::CommandBufferAllocateInfo::default()
                .command_pool(self.pool)
                .command_buffer_count(1);
            let cmd = self.device.allocate_command_buffers(&info).unwrap()[0];
            self.device
                .begin_command_buffer(cmd, &vk::CommandBufferBeginInfo::default())
                .unwrap();
            cmd
        }
    }

    /// Makes copies into buffers visible to the host, ends, submits and waits.
    fn finish(&self, cmd: vk::CommandBuffer) {
        self.submit(cmd, vk::Fence::null());
        // SAFETY: as in new(); `cmd` came from begin() and has finished.
        unsafe {
            self.device.queue_wait_idle(self.queue).unwrap();
            self.device.free_command_buffers(self.pool, &[cmd]);
        }
    }

    /// Makes copies into buffers visible to the host, ends and submits, signalling `fence`
    /// (which may be null).
    fn submit(&self, cmd: vk::CommandBuffer, fence: vk::Fence) {
        // SAFETY: as in new(); `cmd` came from begin().
        unsafe {
            let to_host = [vk::MemoryBarrier::default()
                .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
                .dst_access_mask(vk::AccessFlags::HOST_READ)];
            self.device.cmd_pipeline_barrier(
                cmd,
                vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::HOST,
                vk::DependencyFlags::empty(),
                &to_host,
                &[],
                &[],
            );
            self.device.end_command_buffer(cmd).unwrap();
            let buffers = [cmd];
            let submit = vk::SubmitInfo::default().command_buffers(&buffers);
            self.device
                .queue_submit(self.queue, &[submit], fence)
                .unwrap();
        }
    }

    /// A host-visible buffer holding `bytes`.
    fn upload(&self, bytes: &[u8]) -> (vk::Buffer, vk::DeviceMemory) {
        let (buffer, memory) = self.buffer(bytes.len() as u64, vk::BufferUsageFlags::TRANSFER_SRC);
        self.write(memory, bytes);
        (buffer, memory)
    }

    /// Writes `bytes` at the start of a host-visible buffer's memory, which no GPU work in
    /// flight uses.
    fn write(&self, memory: vk::DeviceMemory, bytes: &[u8]) {
        // SAFETY: as in new(); the mapping covers `bytes`.
        unsafe {
            let ptr = self
                .device
                .map_memory(memory, 0, bytes.len() as u64, vk::MemoryMapFlags::empty())
                .unwrap();
            std::ptr::copy_nonoverlapping(bytes.as_ptr(), ptr.cast::<u8>(), bytes.len());
            self.device.unmap_memory(memory);
        }
    }

    /// The first `count` f32 values of a host-visible buffer's memory.
    fn read(&self, memory: vk::DeviceMemory, count: usize) -> Vec<f32> {
        // SAFETY: as in new(); the GPU work writing the memory has completed.
        unsafe {
            let ptr = self
                .device
                .map_memory(memory, 0, (count * 4) as u64, vk::MemoryMapFlags::empty())
                .unwrap();
            let values = std::slice::from_raw_parts(ptr.cast::<f32>(), count).to_vec();
            self.device.unmap_memory(memory);
            values
        }
    }

    /// Records the engine's "depth pass": `upload` copied into `depth`, left in
    /// TRANSFER_DST_OPTIMAL after a COPY-stage write.
    fn record_depth_upload(
        &self,
        cmd: vk::CommandBuffer,
        upload: vk::Buffer,
        depth: vk::Image,
        extent: vk::Extent2D,
        aspect: vk::ImageAspectFlags,
    ) {
        self.record_depth_upload_layers(cmd, upload, depth, (extent, 1), aspect);
    }

    /// The same into `layers` array layers, one after the other in `upload`.
    fn record_depth_upload_layers(
        &self,
        cmd: vk::CommandBuffer,
        upload: vk::Buffer,
        depth: vk::Image,
        (extent, layers): (vk::Extent2D, u32),
        aspect: vk::ImageAspectFlags,
    ) {
        // SAFETY: as in new(); `cmd` is recording.
        unsafe {
            let range = vk::ImageSubresourceRange {
                aspect_mask: aspect,
                base_mip_level: 0,
                level_count: 1,
                base_array_layer: 0,
                layer_count: layers,
            };
            // The frame before read it (vkao, or the engine's copy of vkao's output).
            let to_dst = [vk::ImageMemoryBarrier::default()
                .dst_access_mask(vk::AccessFlags::TRANSFER_WRITE)
                .old_layout(vk::ImageLayout::UNDEFINED)
                .new_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
                .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                .image(depth)
                .subresource_range(range)];
            self.device.cmd_pipeline_barrier(
                cmd,
                vk::PipelineStageFlags::ALL_COMMANDS,
                vk::PipelineStageFlags::TRANSFER,
                vk::DependencyFlags::empty(),
                &[],
                &[],
                &to_dst,
            );
            // A copy names one aspect: depth only, even of a depth-stencil image.
            let copy_aspect = if aspect == vk::ImageAspectFlags::COLOR {
                aspect
            } else {
                vk::ImageAspectFlags::DEPTH
            };
            let mut copy = region(extent, copy_aspect);
            copy.image_subresource.layer_count = layers;
            self.device.cmd_copy_buffer_to_image(
                cmd,
                upload,
                depth,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[copy],
            );
        }
    }

    /// Records the engine's copies of `layer` of colour images that vkao left in
    /// TRANSFER_SRC_OPTIMAL into `buffer`, one after the other from `offset` bytes (an
    /// R32F image of `extent` each).
    fn record_readback(
        &self,
        cmd: vk::CommandBuffer,
        images: &[vk::Image],
        (extent, layer): (vk::Extent2D, u32),
        (buffer, offset): (vk::Buffer, u64),
    ) {
        let bytes = u64::from(extent.width * extent.height) * 4;
        for (i, &image) in images.iter().enumerate() {
            let at = offset + i as u64 * bytes;
            let mut copy = region(extent, vk::ImageAspectFlags::COLOR).buffer_offset(at);
            copy.image_subresource.base_array_layer = layer;
            // SAFETY: as in new(); `cmd` is recording and the image is in that layout.
            unsafe {
                self.device.cmd_copy_image_to_buffer(
                    cmd,
                    image,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    buffer,
                    &[copy],
                )
            };
        }
    }

    /// Destroys buffers and images made by buffer() and image().
    fn destroy(
        &self,
        buffers: &[(vk::Buffer, vk::DeviceMemory)],
        images: &[(vk::Image, vk::ImageView, vk::DeviceMemory)],
    ) {
        // SAFETY: as in new(); the GPU is done with them.
        unsafe {
            for &(buffer, memory) in buffers {
                self.device.destroy_buffer(buffer, None);
                self.device.free_memory(memory, None);
            }
            for &(image, view, memory) in images {
                self.device.destroy_image_view(view, None);
                self.device.destroy_image(image, None);
                self.device.free_memory(memory, None);
            }
        }
    }

    /// A context on the engine's device. Its instance has VK_EXT_debug_utils (for the
    /// messenger), so vkao labels every pass and names its images and buffers in every
    /// engine test, under the layer's checks of those calls.
    fn vkao_context(&self) -> Arc<Context> {
        self.vkao_context_with(HostOptions::default())
    }

    /// [`Self::vkao_context`] with the engine's other `options` (its memory for vkao's
    /// resources, its pipeline cache).
    fn vkao_context_with(&self, options: HostOptions) -> Arc<Context> {
        let options = HostOptions {
            synchronization2: self.synchronization2,
            debug_utils: true,
            ..options
        };
        // SAFETY: the engine's device is Vulkan 1.3, with synchronization2 if `options` says
        // so, and outlives every context the tests make; the tests drop their images only
        // after the GPU finished with them.
        unsafe {
            Context::from_host(
                &self.instance,
                &self.device,
                self.physical,
                self.family,
                &options,
            )
        }
        .unwrap()
    }

    /// A D32 depth image and a staging buffer holding a plane at stored depth 0.5, which
    /// the engine's "depth pass" uploads every frame.
    fn plane_depth(
        &self,
        extent: vk::Extent2D,
    ) -> (
        (vk::Image, vk::ImageView, vk::DeviceMemory),
        (vk::Buffer, vk::DeviceMemory),
    ) {
        let depth = self.image(
            vk::Format::D32_SFLOAT,
            extent,
            PLANE_DEPTH_USAGE,
            vk::ImageAspectFlags::DEPTH,
        );
        let plane: Vec<u8> = (0..extent.width * extent.height)
            .flat_map(|_| 0.5f32.to_ne_bytes())
            .collect();
        (depth, self.upload(&plane))
    }

    fn messages(&self) -> Vec<String> {
        self.log.lock().unwrap().clone()
    }
}

impl Drop for Engine {
    fn drop(&mut self) {
        // SAFETY: the tests wait for their work before dropping the engine.
        unsafe {
            self.device.device_wait_idle().unwrap();
            self.device.destroy_command_pool(self.pool, None);
            self.device.destroy_device(None);
            self.debug
                .0
                .destroy_debug_utils_messenger(self.debug.1, None);
            self.instance.destroy_instance(None);
        }
    }
}

/// A host image of the engine's (image, view, memory), as created.
fn host(
    image: (vk::Image, vk::ImageView, vk::DeviceMemory),
    format: vk::Format,
    extent: vk::Extent2D,
    usage: vk::ImageUsageFlags,
) -> HostImage {
    HostImage {
        image: image.0,
        view: image.1,
        format,
        extent,
        usage,
    }
}

/// The usage of the depth images `plane_depth` makes.
const PLANE_DEPTH_USAGE: vk::ImageUsageFlags = vk::ImageUsageFlags::from_raw(
    vk::ImageUsageFlags::TRANSFER_DST.as_raw() | vk::ImageUsageFlags::SAMPLED.as_raw(),
);

/// Outputs the test reads back after vkao blits into them.
const BLIT_OUTPUT_USAGE: vk::ImageUsageFlags = vk::ImageUsageFlags::from_raw(
    vk::ImageUsageFlags::TRANSFER_DST.as_raw()
        | vk::ImageUsageFlags::TRANSFER_SRC.as_raw()
        | vk::ImageUsageFlags::SAMPLED.as_raw(),
);

/// The output's state on entry when the host has not touched it this frame.
const UNTOUCHED: HostState = HostState {
    layout: vk::ImageLayout::UNDEFINED,
    stage: vk::PipelineStageFlags2::NONE,
    access: vk::AccessFlags2::NONE,
};

/// The output's state when the engine's next pass copies it out.
const COPIED_OUT: HostState = HostState {
    layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
    stage: vk::PipelineStageFlags2::COPY,
    access: vk::AccessFlags2::TRANSFER_READ,
};

/// A frame's input: the depth as uploaded, the output untouched on entry and copied out
/// afterwards.
fn frame_input(projection: glam::Mat4, frame_index: u32) -> FrameInput {
    FrameInput {
        projection,
        clip_depth: vkao::view::ClipDepth::ZeroToOne,
        jitter: [0.0; 2],
        extent: None,
        frame_index,
        depth_state: UPLOADED,
        output_state: UNTOUCHED,
        output_final: COPIED_OUT,
        previous_from_current: glam::Mat4::IDENTITY,
        motion_vectors: None,
        normals: None,
    }
}

/// An engine configuration writing by blit.
fn blit_config(settings: AoSettings, view: Option<vk::Rect2D>) -> EngineConfig {
    EngineConfig {
        view,
        ..plain_config(settings, OutputWrite::Blit, 1)
    }
}

/// `settings` written `output`, for `views` views of the whole depth image, one frame in
/// flight, with no optional image.
fn plain_config(settings: AoSettings, output: OutputWrite, views: u32) -> EngineConfig {
    EngineConfig {
        view: None,
        settings,
        output,
        normals: None,
        motion_vectors: None,
        bent_normals: None,
        frames_in_flight: 1,
        views,
    }
}

fn region(extent: vk::Extent2D, aspect: vk::ImageAspectFlags) -> vk::BufferImageCopy {
    vk::BufferImageCopy::default()
        .image_subresource(vk::ImageSubresourceLayers {
            aspect_mask: aspect,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: 1,
        })
        .image_extent(vk::Extent3D {
            width: extent.width,
            height: extent.height,
            depth: 1,
        })
}

/// The stored depth of the boxes scene (reversed Z, infinite far) from vkao's own prepass,
/// and what each format's quantisation makes of it, as f32 and as the bytes to upload.
fn quantised(format: vk::Format, stored: &[f32]) -> (Vec<f32>, Vec<u8>) {
    match format {
        vk::Format::D16_UNORM => {
            let q: Vec<u16> = stored
                .iter()
                .map(|d| (d.clamp(0.0, 1.0) * 65535.0).round() as u16)
                .collect();
            (
                q.iter().map(|&v| f32::from(v) / 65535.0).collect(),
                q.iter().flat_map(|v| v.to_ne_bytes()).collect(),
            )
        }
        vk::Format::D24_UNORM_S8_UINT => {
            let max = f64::from((1u32 << 24) - 1);
            let q: Vec<u32> = stored
                .iter()
                .map(|d| (f64::from(d.clamp(0.0, 1.0)) * max).round() as u32)
                .collect();
            (
                q.iter().map(|&v| (f64::from(v) / max) as f32).collect(),
                q.iter().flat_map(|v| v.to_ne_bytes()).collect(),
            )
        }
        _ => (
            stored.to_vec(),
            stored.iter().flat_map(|v| v.to_ne_bytes()).collect(),
        ),
    }
}

#[test]
fn an_engine_records_vkao_between_its_own_passes_for_every_depth_format() {
    records_every_depth_format_as_vkaos_own_frame(Engine::new());
}

#[test]
fn a_device_with_neither_synchronization2_nor_maintenance4_gets_the_same_ao() {
    records_every_depth_format_as_vkaos_own_frame(Engine::with_features(false));
}

/// The boxes' depth in every format, uploaded by `engine` and recorded into its command
/// buffer, gives vkao's own frame.
fn records_every_depth_format_as_vkaos_own_frame(engine: Engine) {
    let (scene, projection) = reversed_infinite_boxes();
    let view = scene.default_view;
    let settings = FrameSettings::new(40, 24, view.camera, projection);
    let extent = settings.extent();
    let ao = AoSettings {
        radius: view.radius,
        ..AoSettings::default()
    };
    let mapping = projection.depth_mapping();
    // vkao's own frame gives the scene's depth, which the engine then "renders" (uploads).
    let own = Context::new(&vkao_options()).unwrap();
    let gtao = AoSettings {
        methods: vec![Method::Gtao],
        ..ao.clone()
    };
    let mut frame = Frame::new(&own, &scene.mesh, settings, gtao.clone()).unwrap();
    let own_render = frame.render().unwrap();
    let linear = own_render.linear_depth;
    let own_ao = own_render.ao[0].1.clone();
    let stored: Vec<f32> = linear.iter().map(|&l| mapping.stored(l)).collect();
    let pixels = (extent.width * extent.height) as usize;
    for format in [
        vk::Format::D16_UNORM,
        vk::Format::D24_UNORM_S8_UINT,
        vk::Format::D32_SFLOAT,
        vk::Format::R32_SFLOAT,
    ] {
        // R32_SFLOAT: the engine already holds linear depth (vkao's own, so the AO must be
        // vkao's own frame's to the bit); it is read as a storage image.
        let linear_input = format == vk::Format::R32_SFLOAT;
        let (bytes, expected) = if linear_input {
            let bytes = linear.iter().flat_map(|v| v.to_ne_bytes()).collect();
            (bytes, own_ao.clone())
        } else {
            let (values, bytes) = quantised(format, &stored);
            (
                bytes,
                frame.render_from_depth(&values).unwrap().ao[0].1.clone(),
            )
        };
        // The image's aspects (for the upload's barrier), its view's, and its usage.
        let aspect = match format {
            vk::Format::R32_SFLOAT => vk::ImageAspectFlags::COLOR,
            vk::Format::D24_UNORM_S8_UINT => {
                vk::ImageAspectFlags::DEPTH | vk::ImageAspectFlags::STENCIL
            }
            _ => vk::ImageAspectFlags::DEPTH,
        };
        let (view_aspect, usage) = if linear_input {
            (vk::ImageAspectFlags::COLOR, vk::ImageUsageFlags::STORAGE)
        } else {
            (
                vk::ImageAspectFlags::DEPTH,
                vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
            )
        };
        let usage = usage | vk::ImageUsageFlags::TRANSFER_DST;
        let depth = engine.image(format, extent, usage, view_aspect);
        let output = engine.image(
            vk::Format::R32_SFLOAT,
            extent,
            BLIT_OUTPUT_USAGE,
            vk::ImageAspectFlags::COLOR,
        );
        let upload = engine.upload(&bytes);
        let readback = engine.buffer(pixels as u64 * 4, vk::BufferUsageFlags::TRANSFER_DST);
        let ctx = engine.vkao_context();
        let config = blit_config(gtao.clone(), None);
        // SAFETY: the images are the engine's, alive until after the EngineAo is dropped.
        let mut ao_pass = unsafe {
            EngineAo::new(
                &ctx,
                config,
                host(depth, format, extent, usage),
                &[host(
                    output,
                    vk::Format::R32_SFLOAT,
                    extent,
                    BLIT_OUTPUT_USAGE,
                )],
            )
        }
        .unwrap();
        let cmd = engine.begin();
        engine.record_depth_upload(cmd, upload.0, depth.0, extent, aspect);
        // vkao, between the engine's two passes.
        let input = frame_input(settings.render_matrix().as_mat4(), 0);
        // SAFETY: `cmd` is recording outside a render pass; the images are in the stated states.
        unsafe {
            ao_pass.record(cmd, &input).unwrap();
        }
        // The engine's next pass reads the output.
        engine.record_readback(cmd, &[output.0], (extent, 0), (readback.0, 0));
        engine.finish(cmd);
        // SAFETY: finish() waited for the frame.
        unsafe { ao_pass.frame_finished().unwrap() };
        let timings = ao_pass.last_timings().expect("the frame completed");
        assert_eq!(timings.frame, 0);
        let passes: Vec<PassId> = timings.passes.iter().map(|t| t.pass).collect();
        assert_eq!(passes, ao_pass.passes());
        let got = engine.read(readback.1, pixels);
        // D32 and linear R32 are bit-identical; D16 and D24 are sampled through the device's
        // UNORM conversion, whose last bit may differ from the CPU's division: through gtao's
        // weights that can move a result by one half-float step (2^-11 below 1).
        let worst = got
            .iter()
            .zip(&expected)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        let tolerance = if matches!(format, vk::Format::D32_SFLOAT | vk::Format::R32_SFLOAT) {
            0.0
        } else {
            1.0 / 2048.0
        };
        assert!(
            worst <= tolerance,
            "{format:?}: differs from vkao's own frame by {worst}"
        );
        assert!(
            got.iter().any(|&k| k < 0.9),
            "{format:?}: the boxes occlude"
        );
        drop(ao_pass);
        drop(ctx);
        engine.destroy(&[upload, readback], &[depth, output]);
        assert!(
            engine.messages().is_empty(),
            "{format:?}: {:#?}",
            engine.messages()
        );
    }
    let log = engine.log.clone();
    drop(engine);
    assert!(
        log.lock().unwrap().is_empty(),
        "at destruction: {:#?}",
        log.lock().unwrap()
    );
}

/// Resident set size of this process in bytes.
fn resident_bytes() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap();
    let pages: u64 = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * 4096
}

#[test]
fn contexts_come_and_go_and_a_thousand_frames_leak_nothing() {
    let engine = Engine::new();
    let extent = vk::Extent2D {
        width: 32,
        height: 24,
    };
    let format = vk::Format::D32_SFLOAT;
    let (depth, upload) = engine.plane_depth(extent);
    let out_usage = vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::SAMPLED;
    let output = engine.image(
        vk::Format::R8_UNORM,
        extent,
        out_usage,
        vk::ImageAspectFlags::COLOR,
    );
    let settings = AoSettings {
        methods: vec![Method::Hbao],
        ..AoSettings::default()
    };
    let projection = Projection {
        fov_y_degrees: 60.0,
        near: 0.1,
        far: Far::Infinite,
        reverse_z: true,
    };
    let sampled = HostState {
        layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        stage: vk::PipelineStageFlags2::FRAGMENT_SHADER,
        access: vk::AccessFlags2::SHADER_SAMPLED_READ,
    };
    let input = FrameInput {
        projection: projection.matrix(4.0 / 3.0).as_mat4(),
        clip_depth: vkao::view::ClipDepth::ZeroToOne,
        jitter: [0.0; 2],
        extent: None,
        frame_index: 0,
        depth_state: UPLOADED,
        // The lighting pass of the frame before sampled it.
        output_state: sampled,
        output_final: sampled,
        previous_from_current: glam::Mat4::IDENTITY,
        motion_vectors: None,
        normals: None,
    };
    let frame = |ao: &mut EngineAo| {
        let cmd = engine.begin();
        engine.record_depth_upload(cmd, upload.0, depth.0, extent, vk::ImageAspectFlags::DEPTH);
        // SAFETY: `cmd` is recording; the previous frame has finished (finish() waits).
        unsafe { ao.record(cmd, &input).unwrap() };
        engine.finish(cmd);
    };
    let make = || {
        let ctx = engine.vkao_context();
        // SAFETY: the images are the engine's, alive until after the EngineAo is dropped.
        unsafe {
            EngineAo::new(
                &ctx,
                blit_config(settings.clone(), None),
                host(depth, format, extent, PLANE_DEPTH_USAGE),
                &[host(output, vk::Format::R8_UNORM, extent, out_usage)],
            )
        }
        .unwrap()
    };
    for _ in 0..100 {
        let mut ao = make();
        frame(&mut ao);
    }
    let mut ao = make();
    for _ in 0..100 {
        frame(&mut ao);
    }
    let before = resident_bytes();
    for _ in 0..1000 {
        frame(&mut ao);
    }
    let growth = resident_bytes().saturating_sub(before);
    assert!(
        growth < 8 << 20,
        "resident memory grew by {growth} bytes over 1000 frames"
    );
    // The last frame's times are read when the next is recorded: 1100 frames, 0 to 1099.
    assert_eq!(ao.last_timings().map(|t| t.frame), Some(1098));
    drop(ao);
    engine.destroy(&[upload], &[depth, output]);
    assert!(engine.messages().is_empty(), "{:#?}", engine.messages());
    let log = engine.log.clone();
    drop(engine);
    // vkDestroyDevice reports every object still alive on the device.
    assert!(log.lock().unwrap().is_empty(), "{:#?}", log.lock().unwrap());
}

#[test]
fn a_guard_band_view_is_the_exact_crop_of_the_whole_image() {
    let engine = Engine::new();
    let extent = vk::Extent2D {
        width: 40,
        height: 28,
    };
    // An odd height: the one-pass denoise takes two rows an invocation, and the view's
    // last row is a pair's first.
    let view = vk::Rect2D {
        offset: vk::Offset2D { x: 5, y: 3 },
        extent: vk::Extent2D {
            width: 30,
            height: 21,
        },
    };
    let format = vk::Format::D32_SFLOAT;
    let depth = engine.image(
        format,
        extent,
        PLANE_DEPTH_USAGE,
        vk::ImageAspectFlags::DEPTH,
    );
    let out_usage = BLIT_OUTPUT_USAGE;
    let full = engine.image(
        vk::Format::R32_SFLOAT,
        extent,
        out_usage,
        vk::ImageAspectFlags::COLOR,
    );
    let crop = engine.image(
        vk::Format::R32_SFLOAT,
        view.extent,
        out_usage,
        vk::ImageAspectFlags::COLOR,
    );
    // A floor seen from above and in front: depth rising towards the top of the image.
    let projection = Projection {
        fov_y_degrees: 60.0,
        near: 0.1,
        far: Far::Infinite,
        reverse_z: true,
    };
    let mapping = projection.depth_mapping();
    let stored: Vec<f32> = (0..extent.width * extent.height)
        .map(|i| {
            let (x, y) = (i % extent.width, i / extent.width);
            let l = 2.0 + 0.2 * f64::from(extent.height - y) + 0.05 * f64::from(x % 7);
            mapping.depth_of(l) as f32
        })
        .collect();
    let bytes: Vec<u8> = stored.iter().flat_map(|v| v.to_ne_bytes()).collect();
    let upload = engine.upload(&bytes);
    let full_pixels = (extent.width * extent.height) as usize;
    let crop_pixels = (view.extent.width * view.extent.height) as usize;
    let readback = engine.buffer(
        (full_pixels + crop_pixels) as u64 * 4,
        vk::BufferUsageFlags::TRANSFER_DST,
    );
    let ctx = engine.vkao_context();
    let settings = AoSettings {
        radius: 1.0,
        methods: vec![Method::Hbao],
        ..AoSettings::default()
    };
    let make = |output: HostImage, view: Option<vk::Rect2D>| {
        let config = blit_config(settings.clone(), view);
        let depth = host(depth, format, extent, PLANE_DEPTH_USAGE);
        // SAFETY: the images are the engine's, alive until after the EngineAo is dropped.
        unsafe { EngineAo::new(&ctx, config, depth, &[output]) }.unwrap()
    };
    let mut whole = make(host(full, vk::Format::R32_SFLOAT, extent, out_usage), None);
    let crop_image = host(crop, vk::Format::R32_SFLOAT, view.extent, out_usage);
    let mut cropped = make(crop_image, Some(view));
    let cmd = engine.begin();
    engine.record_depth_upload(cmd, upload.0, depth.0, extent, vk::ImageAspectFlags::DEPTH);
    let aspect = f64::from(extent.width) / f64::from(extent.height);
    let input = frame_input(projection.matrix(aspect).as_mat4(), 0);
    // SAFETY: `cmd` is recording; the images are in the stated states.
    unsafe {
        whole.record(cmd, &input).unwrap();
        cropped.record(cmd, &input).unwrap();
        let device = &engine.device;
        device.cmd_copy_image_to_buffer(
            cmd,
            full.0,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            readback.0,
            &[region(extent, vk::ImageAspectFlags::COLOR)],
        );
        let second =
            region(view.extent, vk::ImageAspectFlags::COLOR).buffer_offset(full_pixels as u64 * 4);
        device.cmd_copy_image_to_buffer(
            cmd,
            crop.0,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            readback.0,
            &[second],
        );
    }
    engine.finish(cmd);
    let values = engine.read(readback.1, full_pixels + crop_pixels);
    let (whole_values, crop_values) = values.split_at(full_pixels);
    for y in 0..view.extent.height {
        for x in 0..view.extent.width {
            let a = whole_values[((y + 3) * extent.width + x + 5) as usize];
            let b = crop_values[(y * view.extent.width + x) as usize];
            assert_eq!(a, b, "pixel ({x}, {y}) of the view");
        }
    }
    assert!(crop_values.iter().all(|k| (0.0..=1.0).contains(k)));
    drop(whole);
    drop(cropped);
    drop(ctx);
    engine.destroy(&[upload, readback], &[depth, full, crop]);
    assert!(engine.messages().is_empty(), "{:#?}", engine.messages());
}

#[test]
fn timings_are_never_read_before_their_frame_has_run_and_say_which_frame_they_are() {
    let engine = Engine::new();
    let extent = vk::Extent2D {
        width: 16,
        height: 12,
    };
    let format = vk::Format::D32_SFLOAT;
    let (depth, upload) = engine.plane_depth(extent);
    let output_usage = vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::SAMPLED;
    let output = engine.image(
        vk::Format::R16_SFLOAT,
        extent,
        output_usage,
        vk::ImageAspectFlags::COLOR,
    );
    let ctx = engine.vkao_context();
    let config = EngineConfig {
        view: None,
        settings: AoSettings {
            methods: vec![Method::Gtao],
            ..AoSettings::default()
        },
        output: OutputWrite::Store,
        normals: None,
        motion_vectors: None,
        bent_normals: None,
        frames_in_flight: 1,
        views: 1,
    };
    // SAFETY: the images are the engine's, alive until after the EngineAo is dropped.
    let mut ao = unsafe {
        EngineAo::new(
            &ctx,
            config,
            host(depth, format, extent, PLANE_DEPTH_USAGE),
            &[host(output, vk::Format::R16_SFLOAT, extent, output_usage)],
        )
    }
    .unwrap();
    let input = FrameInput {
        projection: Projection {
            fov_y_degrees: 60.0,
            near: 0.1,
            far: Far::Finite(50.0),
            reverse_z: false,
        }
        .matrix(4.0 / 3.0)
        .as_mat4(),
        clip_depth: vkao::view::ClipDepth::ZeroToOne,
        jitter: [0.0; 2],
        extent: None,
        frame_index: 0,
        depth_state: UPLOADED,
        output_state: UNTOUCHED,
        output_final: HostState {
            layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            stage: vk::PipelineStageFlags2::FRAGMENT_SHADER,
            access: vk::AccessFlags2::SHADER_SAMPLED_READ,
        },
        normals: None,
        previous_from_current: glam::Mat4::IDENTITY,
        motion_vectors: None,
    };
    for frame in 0..3u64 {
        let cmd = engine.begin();
        engine.record_depth_upload(cmd, upload.0, depth.0, extent, vk::ImageAspectFlags::DEPTH);
        // SAFETY: `cmd` is recording; the previous frame has finished (finish() waits).
        unsafe { ao.record(cmd, &input).unwrap() };
        // Recorded, not yet run: the times are the previous frame's (none before the first),
        // and nothing reads the query pool, whose reset has not executed.
        assert_eq!(
            ao.last_timings().map(|t| t.frame),
            frame.checked_sub(1),
            "frame {frame}"
        );
        engine.finish(cmd);
    }
    // SAFETY: finish() waited for the last frame.
    unsafe { ao.frame_finished().unwrap() };
    let last = ao.last_timings().expect("the last frame finished");
    assert_eq!(last.frame, 2);
    assert_eq!(last.passes.len(), ao.passes().len());
    drop(ao);
    drop(ctx);
    engine.destroy(&[upload], &[depth, output]);
    assert!(engine.messages().is_empty(), "{:#?}", engine.messages());
}

/// The boxes scene's stored depth (D32, reversed Z, infinite far) as vkao's own prepass
/// renders it at 40 x 24, its view, and its radius.
/// The boxes, and their default view's projection with reversed Z and no far plane.
fn reversed_infinite_boxes() -> (Scene, Projection) {
    let scene = Scene::builtin("boxes").unwrap();
    let projection = Projection {
        far: Far::Infinite,
        reverse_z: true,
        ..scene.default_view.projection
    };
    (scene, projection)
}

/// The boxes' stored depth at 40 x 24 (reversed, infinite), its view axis at `off_centre`.
fn boxes_depth(off_centre: [f64; 2]) -> (Vec<f32>, FrameSettings, f64) {
    let (scene, projection) = reversed_infinite_boxes();
    let view = scene.default_view;
    let settings = FrameSettings {
        off_centre,
        ..FrameSettings::new(40, 24, view.camera, projection)
    };
    let own = Context::new(&vkao_options()).unwrap();
    let mut frame = Frame::new(&own, &scene.mesh, settings, AoSettings::default()).unwrap();
    let linear = frame.render().unwrap().linear_depth;
    let mapping = projection.depth_mapping();
    let stored = linear.iter().map(|&l| mapping.stored(l)).collect();
    (stored, settings, view.radius)
}

/// An engine holding the boxes' D32 depth, with R32F outputs it reads back.
struct BoxesHost {
    engine: Engine,
    settings: FrameSettings,
    radius: f64,
    depth: (vk::Image, vk::ImageView, vk::DeviceMemory),
    upload: (vk::Buffer, vk::DeviceMemory),
    outputs: Vec<(vk::Image, vk::ImageView, vk::DeviceMemory)>,
    readback: (vk::Buffer, vk::DeviceMemory),
}

/// Output usage for every write mode: STORAGE and TRANSFER_DST, and TRANSFER_SRC to read it.
const ANY_OUTPUT_USAGE: vk::ImageUsageFlags = vk::ImageUsageFlags::from_raw(
    BLIT_OUTPUT_USAGE.as_raw() | vk::ImageUsageFlags::STORAGE.as_raw(),
);

impl BoxesHost {
    fn new(outputs: usize) -> BoxesHost {
        Self::off_centre(outputs, [0.0; 2])
    }

    /// The host of a view whose axis lands at `off_centre` (a TAA jitter, say).
    fn off_centre(outputs: usize, off_centre: [f64; 2]) -> BoxesHost {
        let engine = Engine::new();
        let (stored, settings, radius) = boxes_depth(off_centre);
        let extent = settings.extent();
        let depth = engine.image(
            vk::Format::D32_SFLOAT,
            extent,
            PLANE_DEPTH_USAGE,
            vk::ImageAspectFlags::DEPTH,
        );
        let bytes: Vec<u8> = stored.iter().flat_map(|v| v.to_ne_bytes()).collect();
        let upload = engine.upload(&bytes);
        let outputs = (0..outputs)
            .map(|_| {
                engine.image(
                    vk::Format::R32_SFLOAT,
                    extent,
                    ANY_OUTPUT_USAGE,
                    vk::ImageAspectFlags::COLOR,
                )
            })
            .collect::<Vec<_>>();
        let pixels = u64::from(extent.width * extent.height);
        let readback = engine.buffer(
            pixels * 4 * outputs.len() as u64,
            vk::BufferUsageFlags::TRANSFER_DST,
        );
        BoxesHost {
            engine,
            settings,
            radius,
            depth,
            upload,
            outputs,
            readback,
        }
    }

    fn settings(&self, methods: &[Method]) -> AoSettings {
        AoSettings {
            methods: methods.to_vec(),
            radius: self.radius,
            ..AoSettings::default()
        }
    }

    /// An EngineAo on the depth and the first `settings.methods.len()` outputs.
    fn ao(&self, ctx: &Arc<Context>, settings: AoSettings, write: OutputWrite) -> EngineAo {
        self.ao_with(ctx, settings, write, None)
    }

    /// The same, with a bent-normal image.
    fn ao_with(
        &self,
        ctx: &Arc<Context>,
        settings: AoSettings,
        write: OutputWrite,
        bent_normals: Option<HostImage>,
    ) -> EngineAo {
        let config = EngineConfig {
            bent_normals,
            ..plain_config(settings, write, 1)
        };
        self.ao_of(ctx, config)
    }

    /// An object of `config` on the boxes' depth and outputs.
    fn ao_of(&self, ctx: &Arc<Context>, config: EngineConfig) -> EngineAo {
        let extent = self.settings.extent();
        let outputs: Vec<HostImage> = self.outputs[..config.settings.methods.len()]
            .iter()
            .map(|&o| host(o, vk::Format::R32_SFLOAT, extent, ANY_OUTPUT_USAGE))
            .collect();
        let depth = host(
            self.depth,
            vk::Format::D32_SFLOAT,
            extent,
            PLANE_DEPTH_USAGE,
        );
        // SAFETY: the images are the host's, alive until after the EngineAo is dropped.
        unsafe { EngineAo::new(ctx, config, depth, &outputs) }.unwrap()
    }

    /// One frame of `ao` (frame `index`): the depth upload, vkao, and a copy of each of its
    /// outputs, read back.
    fn frame(&self, ao: &mut EngineAo, index: u32) -> Vec<Vec<f32>> {
        let input = frame_input(self.settings.render_matrix().as_mat4(), index);
        self.frame_with(ao, &input)
    }

    /// [`Self::frame`] with `input` (another projection, say).
    fn frame_with(&self, ao: &mut EngineAo, input: &FrameInput) -> Vec<Vec<f32>> {
        let engine = &self.engine;
        let extent = self.settings.extent();
        let cmd = engine.begin();
        let aspect = vk::ImageAspectFlags::DEPTH;
        engine.record_depth_upload(cmd, self.upload.0, self.depth.0, extent, aspect);
        let pixels = (extent.width * extent.height) as usize;
        let count = ao.methods().len();
        // SAFETY: `cmd` is recording; the previous frame has finished (finish() waits).
        unsafe {
            ao.record(cmd, input).unwrap();
        }
        let images: Vec<vk::Image> = self.outputs[..count].iter().map(|o| o.0).collect();
        engine.record_readback(cmd, &images, (extent, 0), (self.readback.0, 0));
        engine.finish(cmd);
        let values = engine.read(self.readback.1, pixels * count);
        values.chunks(pixels).map(<[f32]>::to_vec).collect()
    }

    /// Destroys the host's objects and checks that validation said nothing.
    fn finish(self) {
        let mut images = vec![self.depth];
        images.extend(&self.outputs);
        self.engine.destroy(&[self.upload, self.readback], &images);
        assert!(
            self.engine.messages().is_empty(),
            "{:#?}",
            self.engine.messages()
        );
    }
}

#[test]
fn settings_changed_on_a_live_object_give_what_a_fresh_object_gives() {
    let boxes = BoxesHost::new(1);
    let ctx = boxes.engine.vkao_context();
    let first = boxes.settings(&[Method::Gtao]);
    let mut live = boxes.ao(&ctx, first.clone(), OutputWrite::Store);
    let before = boxes.frame(&mut live, 0);
    let changes = [
        AoSettings {
            radius: boxes.radius * 0.5,
            thickness: None,
            blur_radius: 0,
            ..first.clone()
        },
        AoSettings {
            methods: vec![Method::Hbao],
            gtao: vkao::settings::preset::HorizonSteps::new(3, 6),
            hbao: vkao::settings::preset::HorizonSteps::new(6, 3),
            bias_degrees: 10.0,
            blur_radius: 7,
            ..first.clone()
        },
        AoSettings {
            methods: vec![Method::Hemi],
            samples: 24,
            tile: first.tile.shared(),
            ..first.clone()
        },
        // The separable blur instead of the one-pass denoise: the kernel then writes the
        // AO image, not the temporary (another kernel pipeline, bound to it).
        AoSettings {
            denoise: vkao::settings::denoise::Denoise::Separable,
            ..first.clone()
        },
        // Half resolution: the kernel, accumulation and blur at half size, then the
        // upsample (half-size images made on the first such change).
        AoSettings {
            resolution: vkao::settings::resolution::Resolution::Half,
            temporal_frames: 3,
            ..first.clone()
        },
        // The same asking for the separable blur, which half resolution runs anyway.
        AoSettings {
            resolution: vkao::settings::resolution::Resolution::Half,
            temporal_frames: 3,
            denoise: vkao::settings::denoise::Denoise::Separable,
            ..first.clone()
        },
        // The artistic controls are live settings too (a pass of their own).
        AoSettings {
            controls: vkao::settings::controls::Controls {
                power: 2.0,
                intensity: 0.7,
                fade: Some(vkao::settings::controls::Fade {
                    near: 1.0,
                    far: 30.0,
                }),
                blur_sharpness: 3.0,
            },
            ..first.clone()
        },
    ];
    for changed in changes {
        live.set_settings(changed.clone()).unwrap();
        assert_eq!(live.settings(), &changed);
        let mut fresh = boxes.ao(&ctx, changed.clone(), OutputWrite::Store);
        assert_eq!(live.passes(), fresh.passes(), "{changed:?}");
        let expected = boxes.frame(&mut fresh, 0);
        assert_eq!(boxes.frame(&mut live, 0), expected, "{changed:?}");
        assert_ne!(expected, before, "{changed:?} changes the image");
    }
    // Back to the first settings: the kept pipelines give the first image again.
    live.set_settings(first.clone()).unwrap();
    assert_eq!(boxes.frame(&mut live, 0), before);
    // A change that would need another output is refused, and leaves the object as it was.
    let two = boxes.settings(&[Method::Gtao, Method::Hbao]);
    assert!(live.set_settings(two).is_err());
    let bad = AoSettings {
        radius: -1.0,
        ..first.clone()
    };
    assert!(live.set_settings(bad).is_err());
    assert_eq!(live.settings(), &first);
    drop(live);
    drop(ctx);
    boxes.finish();
}

#[test]
fn bent_normals_reach_the_hosts_image_as_vkaos_own_frame_gives_them() {
    let boxes = BoxesHost::new(2);
    let ctx = boxes.engine.vkao_context();
    let engine = &boxes.engine;
    let extent = boxes.settings.extent();
    let format = vk::Format::R32G32B32A32_SFLOAT;
    // Copied into as the blit's outputs are, sampled by the host's lighting, read back here.
    let usage = BLIT_OUTPUT_USAGE;
    let image = engine.image(format, extent, usage, vk::ImageAspectFlags::COLOR);
    let pixels = (extent.width * extent.height) as usize;
    let readback = engine.buffer(16 * pixels as u64, vk::BufferUsageFlags::TRANSFER_DST);
    // ssao has no bent normal: hbao's, the first method that has them, go to the image.
    let settings = AoSettings {
        bent_normals: true,
        ..boxes.settings(&[Method::Ssao, Method::Hbao])
    };
    let bent_host = host(image, format, extent, usage);
    let mut ao = boxes.ao_with(&ctx, settings.clone(), OutputWrite::Blit, Some(bent_host));
    let passes = ao.passes();
    let at = |p: PassId| passes.iter().position(|&q| q == p).unwrap();
    assert!(at(PassId::BentBlurVertical(Method::Hbao)) < at(PassId::BentNormalOutput));
    assert_eq!(passes.last(), Some(&PassId::BentNormalOutput), "{passes:?}");
    let cmd = engine.begin();
    let aspect = vk::ImageAspectFlags::DEPTH;
    engine.record_depth_upload(cmd, boxes.upload.0, boxes.depth.0, extent, aspect);
    let input = frame_input(boxes.settings.render_matrix().as_mat4(), 0);
    // SAFETY: `cmd` is recording; nothing else is in flight.
    unsafe {
        ao.record(cmd, &input).unwrap();
    }
    engine.record_readback(cmd, &[image.0], (extent, 0), (readback.0, 0));
    engine.finish(cmd);
    let texels = engine.read(readback.1, 4 * pixels);
    let from_host: Vec<[f32; 3]> = texels.chunks(4).map(|t| [t[0], t[1], t[2]]).collect();
    // vkao's own frame of the same stored depth.
    let own = Context::new(&vkao_options()).unwrap();
    let scene = Scene::builtin("boxes").unwrap();
    let mut frame = Frame::new(&own, &scene.mesh, boxes.settings, settings.clone()).unwrap();
    let (stored, _, _) = boxes_depth([0.0; 2]);
    let result = frame.render_from_depth(&stored).unwrap();
    assert_eq!(result.bent_normals.len(), 1);
    assert_eq!(result.bent_normals[0].0, Method::Hbao);
    assert_eq!(from_host, result.bent_normals[0].1);
    assert!(
        from_host.iter().any(|b| b[1] > 0.1 && b[1] < 0.99),
        "the boxes bend some"
    );
    // Asking for bent normals with nowhere to put them is refused, live or new.
    let plain = boxes.settings(&[Method::Gtao, Method::Hbao]);
    let mut without = boxes.ao(&ctx, plain.clone(), OutputWrite::Blit);
    let asked = AoSettings {
        bent_normals: true,
        ..plain
    };
    let refused = without.set_settings(asked).unwrap_err().to_string();
    assert!(refused.contains("bent"), "{refused}");
    // A state an image's usage cannot be in is refused before anything is recorded: the
    // bent normals handed back for a copy without TRANSFER_SRC, or for sampling without
    // SAMPLED (the first outside engine's 1536 validation errors), the outputs handed back
    // as colour attachments without COLOR_ATTACHMENT.
    let no_transfer_src = host(
        image,
        format,
        extent,
        vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::SAMPLED,
    );
    let mut uncopyable = boxes.ao_with(
        &ctx,
        settings.clone(),
        OutputWrite::Blit,
        Some(no_transfer_src),
    );
    let not_sampled = host(
        image,
        format,
        extent,
        vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::TRANSFER_SRC,
    );
    let mut unsampled = boxes.ao_with(&ctx, settings, OutputWrite::Blit, Some(not_sampled));
    let to_be_sampled = FrameInput {
        output_final: HostState {
            layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            stage: vk::PipelineStageFlags2::FRAGMENT_SHADER,
            access: vk::AccessFlags2::SHADER_SAMPLED_READ,
        },
        ..input
    };
    let to_be_drawn_on = FrameInput {
        output_final: HostState {
            layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            stage: vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
            access: vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
        },
        ..input
    };
    let cmd = engine.begin();
    // SAFETY: `cmd` is recording; a refused frame records nothing.
    let (refused_bent, refused_unsampled, refused_output) = unsafe {
        (
            uncopyable.record(cmd, &input).unwrap_err().to_string(),
            unsampled
                .record(cmd, &to_be_sampled)
                .unwrap_err()
                .to_string(),
            without
                .record(cmd, &to_be_drawn_on)
                .unwrap_err()
                .to_string(),
        )
    };
    engine.finish(cmd);
    assert!(
        refused_bent.contains(
            "FrameInput::output_final puts the bent-normal image in TRANSFER_SRC_OPTIMAL, \
             which needs TRANSFER_SRC usage"
        ),
        "{refused_bent}"
    );
    assert!(
        refused_unsampled.contains(
            "FrameInput::output_final puts the bent-normal image in SHADER_READ_ONLY_OPTIMAL, \
             which needs SAMPLED | INPUT_ATTACHMENT usage"
        ),
        "{refused_unsampled}"
    );
    assert!(
        refused_output.contains(
            "FrameInput::output_final puts the output image in COLOR_ATTACHMENT_OPTIMAL, \
             which needs COLOR_ATTACHMENT usage"
        ),
        "{refused_output}"
    );
    drop((ao, uncopyable, unsampled, without, frame, own));
    engine.destroy(&[readback], &[image]);
    drop(ctx);
    boxes.finish();
}

#[test]
fn after_prepare_no_frame_or_settings_change_creates_a_pipeline() {
    let boxes = BoxesHost::new(2);
    let ctx = boxes.engine.vkao_context();
    let base = boxes.settings(&[Method::Gtao, Method::Hbao]);
    let variants = [
        base.clone(),
        AoSettings {
            resolution: vkao::settings::resolution::Resolution::Half,
            ..base.clone()
        },
        AoSettings {
            temporal_frames: 8,
            ..base.clone()
        },
        AoSettings {
            denoise: vkao::settings::denoise::Denoise::Separable,
            ..base.clone()
        },
        boxes.settings(&[Method::Ssao, Method::Hemi]),
    ];
    let mut ao = boxes.ao(&ctx, base.clone(), OutputWrite::Blit);
    let before = ctx.pipelines_created();
    ao.prepare(&variants).unwrap();
    let prepared = ctx.pipelines_created();
    assert!(prepared > before, "prepare built the variants' pipelines");
    // Every variant, in a perspective and an orthographic frame: nothing more is built.
    let ortho = frame_input(
        glam::Mat4::orthographic_rh(-2.0, 2.0, -1.5, 1.5, 0.1, 20.0),
        0,
    );
    let perspective = frame_input(boxes.settings.render_matrix().as_mat4(), 1);
    let mut record_ms = Vec::new();
    for settings in &variants {
        ao.set_settings(settings.clone()).unwrap();
        for input in [&perspective, &ortho] {
            let cmd = boxes.engine.begin();
            let (extent, aspect) = (boxes.settings.extent(), vk::ImageAspectFlags::DEPTH);
            boxes
                .engine
                .record_depth_upload(cmd, boxes.upload.0, boxes.depth.0, extent, aspect);
            let started = std::time::Instant::now();
            // SAFETY: `cmd` is recording; the previous frame has finished (finish() waits).
            unsafe { ao.record(cmd, input).unwrap() };
            record_ms.push(started.elapsed().as_secs_f64() * 1e3);
            boxes.engine.finish(cmd);
        }
    }
    assert_eq!(ctx.pipelines_created(), prepared);
    // A second object with the prepared settings shares the pipelines.
    let second = boxes.ao(&ctx, variants[4].clone(), OutputWrite::Blit);
    assert_eq!(ctx.pipelines_created(), prepared);
    // Without prepare, a change of projection builds (the counter counts what it should).
    let other_ctx = boxes.engine.vkao_context();
    let mut unprepared = boxes.ao(&other_ctx, base, OutputWrite::Blit);
    let created = other_ctx.pipelines_created();
    boxes.frame_with(&mut unprepared, &ortho);
    assert!(other_ctx.pipelines_created() > created);
    // On lavapipe a pipeline creation is an LLVM compile of 26-131 ms; a record is not.
    eprintln!("record's CPU time after prepare: {record_ms:.2?} ms");
    drop((ao, second, unprepared, ctx, other_ctx));
    boxes.finish();
}

#[test]
fn prepare_covers_bent_normals_turned_on_and_off_live() {
    // The context is given a pipeline cache of the host's, so every pipeline is created
    // through it under the layer's checks of the handle; what lands in it cannot be seen
    // here (lavapipe's cache data is its 32-byte header whatever was built through it).
    let boxes = BoxesHost::new(2);
    let engine = &boxes.engine;
    // SAFETY: a plain pipeline cache of the engine's device, destroyed after the context.
    let cache = unsafe {
        engine
            .device
            .create_pipeline_cache(&vk::PipelineCacheCreateInfo::default(), None)
    }
    .unwrap();
    let ctx = engine.vkao_context_with(HostOptions {
        pipeline_cache: cache,
        ..HostOptions::default()
    });
    let extent = boxes.settings.extent();
    let format = vk::Format::R32G32B32A32_SFLOAT;
    // Copied into as the blit's outputs are, sampled by the host's lighting; the frames
    // leave it for a copy out, as the outputs.
    let usage = BLIT_OUTPUT_USAGE;
    let bent_image = engine.image(format, extent, usage, vk::ImageAspectFlags::COLOR);
    let bent_host = host(bent_image, format, extent, usage);
    let base = boxes.settings(&[Method::Gtao, Method::Hbao]);
    // Bent normals turned on and off live (the 101 ms record of the first outside
    // engine), with the separable blur, with accumulation, and half resolution (which has
    // none).
    let variants = [
        base.clone(),
        AoSettings {
            bent_normals: true,
            ..base.clone()
        },
        AoSettings {
            bent_normals: true,
            denoise: vkao::settings::denoise::Denoise::Separable,
            ..base.clone()
        },
        AoSettings {
            resolution: vkao::settings::resolution::Resolution::Half,
            ..base.clone()
        },
        AoSettings {
            bent_normals: true,
            temporal_frames: 8,
            ..base.clone()
        },
    ];
    let mut ao = boxes.ao_with(&ctx, base, OutputWrite::Blit, Some(bent_host));
    ao.prepare(&variants).unwrap();
    let prepared = ctx.pipelines_created();
    let ortho = frame_input(
        glam::Mat4::orthographic_rh(-2.0, 2.0, -1.5, 1.5, 0.1, 20.0),
        0,
    );
    let perspective = frame_input(boxes.settings.render_matrix().as_mat4(), 1);
    for settings in variants.iter().rev() {
        ao.set_settings(settings.clone()).unwrap();
        for input in [&perspective, &ortho] {
            boxes.frame_with(&mut ao, input);
        }
    }
    assert_eq!(ctx.pipelines_created(), prepared);
    drop((ao, ctx));
    // SAFETY: the context that created pipelines through it is gone.
    unsafe { engine.device.destroy_pipeline_cache(cache, None) };
    engine.destroy(&[], &[bent_image]);
    boxes.finish();
}

#[test]
fn the_memory_query_before_creation_is_what_the_object_allocates() {
    let boxes = BoxesHost::new(2);
    let base = boxes.settings(&[Method::Gtao, Method::Hbao]);
    let variants = [
        base.clone(),
        AoSettings {
            resolution: vkao::settings::resolution::Resolution::Half,
            ..base.clone()
        },
        AoSettings {
            temporal_frames: 8,
            ..base.clone()
        },
        AoSettings {
            blur_radius: 0,
            ..boxes.settings(&[Method::Ssao])
        },
    ];
    let extent = boxes.settings.extent();
    let depth = host(
        boxes.depth,
        vk::Format::D32_SFLOAT,
        extent,
        PLANE_DEPTH_USAGE,
    );
    // With one frame in flight and three: the frames share the intermediates and history.
    for (settings, frames_in_flight) in variants.into_iter().flat_map(|s| [(s.clone(), 1), (s, 3)])
    {
        let ctx = boxes.engine.vkao_context();
        let config = EngineConfig {
            frames_in_flight,
            ..blit_config(settings.clone(), None)
        };
        let needs = EngineAo::memory_needed(&ctx, &config, &depth);
        assert_eq!(
            needs.device_bytes,
            needs.images.iter().map(|i| i.bytes).sum::<u64>()
        );
        assert_eq!(ctx.allocated_bytes(), 0);
        let ao = boxes.ao_of(&ctx, config);
        let allocated = ctx.allocated_bytes();
        // The driver rounds each image up to its alignment: by less than 4 KiB each (at
        // this small size that is 2-4 KB in all, against 6-73 KB needed).
        let slack = 4096 * needs.images.len() as u64;
        assert!(
            allocated >= needs.device_bytes && allocated <= needs.device_bytes + slack,
            "{settings:?}: {needs:?} against {allocated} allocated"
        );
        drop((ao, ctx));
    }
    boxes.finish();
}

#[test]
fn a_gl_range_projection_is_read_as_the_host_says() {
    // The boxes' depth as a device stores it under VK_EXT_depth_clip_control's -1 to 1:
    // the same stored values, from the GL-style twin of the Vulkan matrix (its depth row
    // twice the Vulkan one's less the w row).
    let boxes = BoxesHost::new(1);
    let ctx = boxes.engine.vkao_context();
    let mut ao = boxes.ao(&ctx, boxes.settings(&[Method::Gtao]), OutputWrite::Blit);
    let vulkan = boxes.settings.render_matrix().as_mat4();
    let mut cols = vulkan.to_cols_array_2d();
    for col in &mut cols {
        col[2] = 2.0 * col[2] - col[3];
    }
    let gl = glam::Mat4::from_cols_array_2d(&cols);
    let expected = boxes.frame(&mut ao, 0);
    let said = FrameInput {
        projection: gl,
        clip_depth: vkao::view::ClipDepth::MinusOneToOne,
        ..frame_input(vulkan, 0)
    };
    // The twin's conversion back is exact here: the same AO, bit for bit.
    assert_eq!(boxes.frame_with(&mut ao, &said), expected);
    // Taken as a Vulkan matrix, the same one reads another near plane: other AO.
    let unsaid = FrameInput {
        projection: gl,
        ..frame_input(vulkan, 0)
    };
    let misread = boxes.frame_with(&mut ao, &unsaid);
    let differing = misread[0]
        .iter()
        .zip(&expected[0])
        .filter(|(a, b)| (*a - *b).abs() > 0.01)
        .count();
    // (330 of the 960 pixels, measured.)
    assert!(4 * differing > expected[0].len(), "{differing}");
    drop((ao, ctx));
    boxes.finish();
}

#[test]
fn a_jittered_or_off_centre_projection_gives_vkaos_own_frame_of_it() {
    // A jitter of a quarter pixel right and a third up, and an asymmetric frustum.
    for off_centre in [[0.5 / 40.0, -0.667 / 24.0], [0.4, 0.25]] {
        let boxes = BoxesHost::off_centre(4, off_centre);
        let ctx = boxes.engine.vkao_context();
        let settings = boxes.settings(&Method::ALL);
        let mut ao = boxes.ao(&ctx, settings.clone(), OutputWrite::Store);
        let got = boxes.frame(&mut ao, 0);
        let scene = Scene::builtin("boxes").unwrap();
        let own = Context::new(&vkao_options()).unwrap();
        let mut frame = Frame::new(&own, &scene.mesh, boxes.settings, settings).unwrap();
        let expected: Vec<Vec<f32>> = frame
            .render()
            .unwrap()
            .ao
            .into_iter()
            .map(|(_, v)| v)
            .collect();
        assert_eq!(got, expected, "{off_centre:?}");
        drop((ao, ctx, frame));
        boxes.finish();
    }
}

#[test]
fn accumulation_through_a_jitter_sequence_gives_vkaos_own_frames() {
    // A still camera whose projection is jittered every frame: each frame's history is
    // reprojected from the previous frame's jittered pixel grid into this one's.
    let jitter = |i: u32| {
        let r2 = |a: f64| (0.5 + a * f64::from(i)).fract() - 0.5;
        [r2(0.754_877_7), r2(0.569_840_3)]
    };
    let boxes = BoxesHost::new(1);
    let ctx = boxes.engine.vkao_context();
    let settings = AoSettings {
        temporal_frames: 8,
        ..boxes.settings(&[Method::Gtao])
    };
    let mut ao = boxes.ao(&ctx, settings.clone(), OutputWrite::Store);
    let scene = Scene::builtin("boxes").unwrap();
    let own = Context::new(&vkao_options()).unwrap();
    let mut frame = Frame::new(&own, &scene.mesh, boxes.settings, settings).unwrap();
    let mapping = boxes.settings.projection.depth_mapping();
    for i in 0..6 {
        frame.set_jitter(jitter(i)).unwrap();
        frame.set_frame_index(i);
        let own_frame = frame.render().unwrap();
        // The host's depth is the jittered frame's.
        let stored: Vec<u8> = own_frame
            .linear_depth
            .iter()
            .flat_map(|&l| mapping.stored(l).to_ne_bytes())
            .collect();
        boxes.engine.write(boxes.upload.1, &stored);
        let matrix = boxes.settings.jittered(jitter(i)).render_matrix().as_mat4();
        let input = FrameInput {
            jitter: jitter(i).map(|p| p as f32),
            ..frame_input(matrix, i)
        };
        assert_eq!(
            boxes.frame_with(&mut ao, &input)[0],
            own_frame.ao[0].1,
            "frame {i}"
        );
    }
    drop((ao, ctx, frame));
    boxes.finish();
}

#[test]
fn dynamic_resolution_runs_over_the_frames_part_of_fixed_images_without_recreating_anything() {
    // 48 x 32 images; each frame's boxes fill their top-left corner at 40 x 24, 32 x 20 or
    // 40 x 24 again, the rest of the depth a near wall that would darken what read it.
    let full = vk::Extent2D {
        width: 48,
        height: 32,
    };
    let sizes = [(40, 24), (40, 24), (32, 20), (40, 24)];
    let engine = Engine::new();
    let depth = engine.image(
        vk::Format::D32_SFLOAT,
        full,
        PLANE_DEPTH_USAGE,
        vk::ImageAspectFlags::DEPTH,
    );
    let pixels = (full.width * full.height) as usize;
    let upload = engine.upload(&vec![0; pixels * 4]);
    let outputs: Vec<_> = (0..2)
        .map(|_| {
            engine.image(
                vk::Format::R32_SFLOAT,
                full,
                ANY_OUTPUT_USAGE,
                vk::ImageAspectFlags::COLOR,
            )
        })
        .collect();
    let readback = engine.buffer(pixels as u64 * 8, vk::BufferUsageFlags::TRANSFER_DST);
    let ctx = engine.vkao_context();
    let (scene, projection) = reversed_infinite_boxes();
    let view = scene.default_view;
    let mapping = projection.depth_mapping();
    let own = Context::new(&vkao_options()).unwrap();
    let variants = [
        AoSettings {
            methods: vec![Method::Gtao, Method::Ssao],
            radius: view.radius,
            temporal_frames: 4,
            ..AoSettings::default()
        },
        AoSettings {
            methods: vec![Method::Hbao, Method::Gtao],
            radius: view.radius,
            resolution: vkao::settings::resolution::Resolution::Half,
            ..AoSettings::default()
        },
    ];
    for settings in variants {
        let config = plain_config(settings.clone(), OutputWrite::Store, 1);
        let hosts: Vec<HostImage> = outputs
            .iter()
            .map(|&o| host(o, vk::Format::R32_SFLOAT, full, ANY_OUTPUT_USAGE))
            .collect();
        let depth_image = host(depth, vk::Format::D32_SFLOAT, full, PLANE_DEPTH_USAGE);
        // SAFETY: the images are the host's, alive until after the EngineAo is dropped.
        let mut ao = unsafe { EngineAo::new(&ctx, config, depth_image, &hosts) }.unwrap();
        ao.prepare(std::slice::from_ref(&settings)).unwrap();
        let prepared = ctx.pipelines_created();
        let mut previous_size = None;
        let mut own_frame = None;
        for (index, &(w, h)) in sizes.iter().enumerate() {
            let index = index as u32;
            let frame_settings = FrameSettings::new(w, h, view.camera, projection);
            // vkao's own frames of this size: a new object after a change of size, whose
            // first frame has no history, as the engine's must not after one.
            if previous_size != Some((w, h)) {
                own_frame =
                    Some(Frame::new(&own, &scene.mesh, frame_settings, settings.clone()).unwrap());
            }
            previous_size = Some((w, h));
            let own_frame = own_frame.as_mut().unwrap();
            own_frame.set_frame_index(index);
            let expected = own_frame.render().unwrap();
            let mut stored = vec![mapping.stored(0.3); pixels];
            for (i, &l) in expected.linear_depth.iter().enumerate() {
                let (x, y) = (i % w as usize, i / w as usize);
                stored[y * full.width as usize + x] = mapping.stored(l);
            }
            let bytes: Vec<u8> = stored.iter().flat_map(|v| v.to_ne_bytes()).collect();
            engine.write(upload.1, &bytes);
            let extent = vk::Extent2D {
                width: w,
                height: h,
            };
            let input = FrameInput {
                extent: Some(extent),
                ..frame_input(frame_settings.render_matrix().as_mat4(), index)
            };
            let cmd = engine.begin();
            engine.record_depth_upload(cmd, upload.0, depth.0, full, vk::ImageAspectFlags::DEPTH);
            // SAFETY: `cmd` is recording; the previous frame has finished (finish() waits).
            unsafe {
                ao.record(cmd, &input).unwrap();
            }
            let images: Vec<vk::Image> = outputs.iter().map(|o| o.0).collect();
            engine.record_readback(cmd, &images, (full, 0), (readback.0, 0));
            engine.finish(cmd);
            let values = engine.read(readback.1, pixels * 2);
            for (method, (got, (_, want))) in values.chunks(pixels).zip(&expected.ao).enumerate() {
                let part: Vec<f32> = got
                    .chunks(full.width as usize)
                    .take(h as usize)
                    .flat_map(|row| &row[..w as usize])
                    .copied()
                    .collect();
                let differing = part.iter().zip(want).filter(|(a, b)| a != b).count();
                assert_eq!(differing, 0, "frame {index} at {w}x{h}, output {method}");
            }
        }
        assert_eq!(
            ctx.pipelines_created(),
            prepared,
            "nothing built for a size"
        );
        // Beyond the images, or with nothing in it: refused before anything is recorded.
        for (width, height) in [(49, 32), (0, 20)] {
            let input = FrameInput {
                extent: Some(vk::Extent2D { width, height }),
                ..frame_input(glam::Mat4::IDENTITY, 0)
            };
            let cmd = engine.begin();
            // SAFETY: as above.
            let message = unsafe { ao.record(cmd, &input) }.unwrap_err().to_string();
            engine.finish(cmd);
            assert!(
                message.contains("is not a part of the 48x32 images"),
                "{message}"
            );
        }
    }
    drop(ctx);
    engine.destroy(&[upload, readback], &[&[depth][..], &outputs].concat());
    assert!(engine.messages().is_empty(), "{:#?}", engine.messages());
}

/// The two eyes of a stereo view of the boxes at 40 x 24: 6 cm apart, each an asymmetric
/// frustum (its axis off the centre, as VR eyes' are), and each eye's stored depth.
fn stereo_boxes() -> ([FrameSettings; 2], [Vec<f32>; 2], f64) {
    let (scene, projection) = reversed_infinite_boxes();
    let view = scene.default_view;
    let right = view.camera.forward().cross(view.camera.up).normalize();
    let eyes = [-1.0, 1.0].map(|side: f64| {
        let shift = right * (0.03 * side);
        let camera = vkao::view::Camera::new(
            view.camera.eye + shift,
            view.camera.target + shift,
            view.camera.up,
        );
        FrameSettings {
            off_centre: [-0.1 * side, 0.02],
            ..FrameSettings::new(40, 24, camera, projection)
        }
    });
    let own = Context::new(&vkao_options()).unwrap();
    let mapping = projection.depth_mapping();
    let depth = eyes.map(|eye| {
        let mut frame = Frame::new(&own, &scene.mesh, eye, AoSettings::default()).unwrap();
        let linear = frame.render().unwrap().linear_depth;
        linear.iter().map(|&l| mapping.stored(l)).collect()
    });
    (eyes, depth, view.radius)
}

/// `frames` frames of `settings` written `write` into R32F outputs, for both eyes of
/// [`stereo_boxes`]: through one object of two views on two-layer images when `stereo`,
/// else through one object per eye on images of their own. Per frame, per eye, per method.
fn stereo_frames(
    settings: &AoSettings,
    write: OutputWrite,
    frames: u32,
    stereo: bool,
) -> Vec<[Vec<Vec<f32>>; 2]> {
    let (eyes, depth, _) = stereo_boxes();
    let extent = eyes[0].extent();
    let pixels = (extent.width * extent.height) as usize;
    let methods = settings.methods.len();
    let engine = Engine::new();
    let ctx = engine.vkao_context();
    // One image of two layers (stereo) or two of one, for the depth and each output.
    let (layers, images) = if stereo { (2, 1) } else { (1, 2) };
    let depth_images: Vec<_> = (0..images)
        .map(|_| {
            let aspect = vk::ImageAspectFlags::DEPTH;
            engine.image_layers(
                vk::Format::D32_SFLOAT,
                extent,
                PLANE_DEPTH_USAGE,
                aspect,
                layers,
            )
        })
        .collect();
    let outputs: Vec<Vec<_>> = (0..images)
        .map(|_| {
            (0..methods)
                .map(|_| {
                    let format = vk::Format::R32_SFLOAT;
                    let aspect = vk::ImageAspectFlags::COLOR;
                    engine.image_layers(format, extent, ANY_OUTPUT_USAGE, aspect, layers)
                })
                .collect()
        })
        .collect();
    // Each image's depth: both layers one after the other, or one eye's.
    let bytes: Vec<u8> = depth
        .iter()
        .flatten()
        .flat_map(|v| v.to_ne_bytes())
        .collect();
    let uploads: Vec<_> = bytes
        .chunks(bytes.len() / images)
        .map(|b| engine.upload(b))
        .collect();
    let readback = engine.buffer(
        (2 * pixels * methods * 4) as u64,
        vk::BufferUsageFlags::TRANSFER_DST,
    );
    let config = plain_config(settings.clone(), write, layers);
    let mut objects: Vec<EngineAo> = (0..images)
        .map(|i| {
            let depth = host(
                depth_images[i],
                vk::Format::D32_SFLOAT,
                extent,
                PLANE_DEPTH_USAGE,
            );
            let hosts: Vec<HostImage> = outputs[i]
                .iter()
                .map(|&o| host(o, vk::Format::R32_SFLOAT, extent, ANY_OUTPUT_USAGE))
                .collect();
            // SAFETY: the images are the host's, alive until after the objects are dropped.
            unsafe { EngineAo::new(&ctx, config.clone(), depth, &hosts) }.unwrap()
        })
        .collect();
    let mut results = Vec::new();
    for index in 0..frames {
        let inputs = eyes.map(|eye| frame_input(eye.render_matrix().as_mat4(), index));
        let cmd = engine.begin();
        let aspect = vk::ImageAspectFlags::DEPTH;
        for (image, upload) in depth_images.iter().zip(&uploads) {
            engine.record_depth_upload_layers(cmd, upload.0, image.0, (extent, layers), aspect);
        }
        // SAFETY: `cmd` is recording; the previous frame has finished (finish() waits).
        unsafe {
            if stereo {
                objects[0].record_views(cmd, &inputs).unwrap();
            } else {
                for (object, input) in objects.iter_mut().zip(&inputs) {
                    object.record(cmd, input).unwrap();
                }
            }
        }
        for eye in 0..2 {
            let (image, layer) = if stereo { (0, eye as u32) } else { (eye, 0) };
            let images: Vec<vk::Image> = outputs[image].iter().map(|o| o.0).collect();
            let at = (readback.0, (eye * methods * pixels * 4) as u64);
            engine.record_readback(cmd, &images, (extent, layer), at);
        }
        engine.finish(cmd);
        let values = engine.read(readback.1, 2 * pixels * methods);
        let per_eye = |eye: usize| {
            values[eye * methods * pixels..(eye + 1) * methods * pixels]
                .chunks(pixels)
                .map(<[f32]>::to_vec)
                .collect()
        };
        results.push([per_eye(0), per_eye(1)]);
    }
    drop(objects);
    drop(ctx);
    let images: Vec<_> = depth_images
        .into_iter()
        .chain(outputs.into_iter().flatten())
        .collect();
    let buffers: Vec<_> = uploads.into_iter().chain([readback]).collect();
    engine.destroy(&buffers, &images);
    assert!(engine.messages().is_empty(), "{:#?}", engine.messages());
    results
}

#[test]
fn one_object_records_both_eyes_of_a_stereo_frame_as_one_object_per_eye_does() {
    let (_, _, radius) = stereo_boxes();
    let base = AoSettings {
        methods: vec![Method::Gtao, Method::Hbao],
        radius,
        ..AoSettings::default()
    };
    let variants = [
        (base.clone(), OutputWrite::Store, 1),
        (
            AoSettings {
                temporal_frames: 4,
                ..base.clone()
            },
            OutputWrite::Blit,
            3,
        ),
        (
            AoSettings {
                resolution: vkao::settings::resolution::Resolution::Half,
                ..base.clone()
            },
            OutputWrite::Store,
            1,
        ),
    ];
    for (settings, write, frames) in variants {
        let stereo = stereo_frames(&settings, write, frames, true);
        let mono = stereo_frames(&settings, write, frames, false);
        for (frame, (s, m)) in stereo.iter().zip(&mono).enumerate() {
            for eye in 0..2 {
                assert_eq!(s[eye], m[eye], "{write:?}, frame {frame}, eye {eye}");
            }
            // The eyes see different things.
            assert_ne!(s[0], s[1]);
        }
    }
}

#[test]
fn the_views_of_a_stereo_object_share_its_intermediates_and_keep_a_history_each() {
    let (eyes, _, radius) = stereo_boxes();
    let depth = HostImage {
        image: vk::Image::null(),
        view: vk::ImageView::null(),
        format: vk::Format::D32_SFLOAT,
        extent: eyes[0].extent(),
        usage: PLANE_DEPTH_USAGE,
    };
    let ctx = Context::new(&vkao_options()).unwrap();
    let config = |views: u32, temporal_frames: u32| {
        let settings = AoSettings {
            methods: vec![Method::Gtao],
            radius,
            temporal_frames,
            ..AoSettings::default()
        };
        plain_config(settings, OutputWrite::Store, views)
    };
    let bytes = |views, temporal| EngineAo::memory_needed(&ctx, &config(views, temporal), &depth);
    assert_eq!(bytes(2, 0), bytes(1, 0));
    let (one, two) = (bytes(1, 8), bytes(2, 8));
    let history = |needs: &vkao::engine::MemoryNeeds| {
        needs
            .images
            .iter()
            .find(|i| i.name == "temporal histories")
            .unwrap()
            .bytes
    };
    assert_eq!(history(&two), 2 * history(&one));
    assert_eq!(two.device_bytes - one.device_bytes, history(&one));
    // Out of range, or with what the kernels would bind once a view: refused first.
    let linear = HostImage {
        format: vk::Format::R32_SFLOAT,
        ..depth
    };
    let refusals = [
        (config(0, 0), depth, "views must be 1 to 4, got 0"),
        (config(5, 0), depth, "views must be 1 to 4, got 5"),
        (
            config(2, 0),
            linear,
            "2 views take stored depth without linear depth input",
        ),
        (
            EngineConfig {
                motion_vectors: Some(depth),
                ..config(2, 8)
            },
            depth,
            "2 views take stored depth without motion vectors",
        ),
    ];
    for (config, depth, expected) in refusals {
        // SAFETY: refused before any handle is used.
        let refused = unsafe { EngineAo::new(&ctx, config, depth, &[depth]) };
        let message = refused.err().unwrap().to_string();
        assert!(message.contains(expected), "{message}");
    }
}

/// An engine's own memory for vkao: one block it allocated, handed out front to back
/// (aligned), with every piece counted until it comes back.
struct BlockHook {
    memory: vk::DeviceMemory,
    size: vk::DeviceSize,
    /// The block's memory type.
    type_index: u32,
    state: std::sync::Mutex<(vk::DeviceSize, Vec<vkao::vk::HookedMemory>)>,
}

impl vkao::vk::DeviceMemoryHook for BlockHook {
    fn allocate(
        &self,
        name: &str,
        requirements: vk::MemoryRequirements,
    ) -> Result<vkao::vk::HookedMemory, String> {
        if requirements.memory_type_bits & (1 << self.type_index) == 0 {
            return Err(format!("{name}: no memory type of the block fits"));
        }
        let mut state = self.state.lock().unwrap();
        let offset = state.0.div_ceil(requirements.alignment) * requirements.alignment;
        if offset + requirements.size > self.size {
            return Err(format!("{name}: the block is full"));
        }
        state.0 = offset + requirements.size;
        let piece = vkao::vk::HookedMemory {
            memory: self.memory,
            offset,
            size: requirements.size,
            memory_type_index: self.type_index,
        };
        state.1.push(piece);
        Ok(piece)
    }

    fn free(&self, memory: vkao::vk::HookedMemory) {
        let mut state = self.state.lock().unwrap();
        let at = state
            .1
            .iter()
            .position(|&p| p == memory)
            .expect("a piece it gave");
        state.1.remove(at);
    }
}

#[test]
fn an_engines_memory_hook_backs_every_device_resource() {
    let boxes = BoxesHost::new(2);
    let engine = &boxes.engine;
    // With accumulation: its history buffers share the block with the images.
    let settings = AoSettings {
        temporal_frames: 8,
        ..boxes.settings(&[Method::Gtao, Method::Hbao])
    };
    let expected = {
        let ctx = engine.vkao_context();
        let mut ao = boxes.ao(&ctx, settings.clone(), OutputWrite::Blit);
        boxes.frame(&mut ao, 0)
    };
    // One 8 MiB block of a device-local type that images and buffers both take here.
    let requirements = vk::MemoryRequirements {
        size: 8 << 20,
        alignment: 256,
        memory_type_bits: u32::MAX,
    };
    let memory = engine.memory(requirements, vk::MemoryPropertyFlags::DEVICE_LOCAL);
    // The type engine.memory() chose: the first device-local one.
    // SAFETY: a query of the engine's live physical device.
    let types = unsafe {
        engine
            .instance
            .get_physical_device_memory_properties(engine.physical)
    };
    let type_index = (0..types.memory_type_count)
        .find(|&i| {
            types.memory_types[i as usize]
                .property_flags
                .contains(vk::MemoryPropertyFlags::DEVICE_LOCAL)
        })
        .unwrap();
    let hook = Arc::new(BlockHook {
        memory,
        size: 8 << 20,
        type_index,
        state: std::sync::Mutex::new((0, Vec::new())),
    });
    let ctx = engine.vkao_context_with(HostOptions {
        memory_hook: Some(vkao::vk::MemoryHook(hook.clone())),
        ..HostOptions::default()
    });
    let config = blit_config(settings.clone(), None);
    let depth = host(
        boxes.depth,
        vk::Format::D32_SFLOAT,
        boxes.settings.extent(),
        PLANE_DEPTH_USAGE,
    );
    let needed = EngineAo::memory_needed(&ctx, &config, &depth);
    let mut ao = boxes.ao(&ctx, settings, OutputWrite::Blit);
    // Every device-local byte from the hook, none from vkao's allocator, and the same AO.
    // Every image of the query's list, and the two methods' two history buffers each
    // (one entry of the list), each piece aligned to the device's buffer-image
    // granularity.
    let pieces = hook.state.lock().unwrap().1.clone();
    assert_eq!(pieces.len(), needed.images.len() - 1 + 4, "{pieces:?}");
    assert!(pieces.iter().map(|p| p.size).sum::<u64>() >= needed.device_bytes);
    let granularity = ctx.info().buffer_image_granularity.max(1);
    assert!(pieces.iter().all(|p| p.offset % granularity == 0));
    assert_eq!(ctx.allocated_bytes(), 0);
    assert_eq!(boxes.frame(&mut ao, 0), expected);
    // Everything comes back when the object goes.
    drop(ao);
    assert!(hook.state.lock().unwrap().1.is_empty());
    drop(ctx);
    // A piece that breaks the rules (here misaligned) is refused, named, and given back.
    struct Misaligned(BlockHook);
    impl vkao::vk::DeviceMemoryHook for Misaligned {
        fn allocate(
            &self,
            name: &str,
            requirements: vk::MemoryRequirements,
        ) -> Result<vkao::vk::HookedMemory, String> {
            let piece = self.0.allocate(name, requirements)?;
            Ok(vkao::vk::HookedMemory {
                offset: piece.offset + 1,
                ..piece
            })
        }
        fn free(&self, memory: vkao::vk::HookedMemory) {
            self.0.free(vkao::vk::HookedMemory {
                offset: memory.offset - 1,
                ..memory
            });
        }
    }
    let bad = Arc::new(Misaligned(BlockHook {
        memory,
        size: 8 << 20,
        type_index,
        state: std::sync::Mutex::new((0, Vec::new())),
    }));
    let ctx = engine.vkao_context_with(HostOptions {
        memory_hook: Some(vkao::vk::MemoryHook(bad.clone())),
        ..HostOptions::default()
    });
    let outputs = [host(
        boxes.outputs[0],
        vk::Format::R32_SFLOAT,
        boxes.settings.extent(),
        ANY_OUTPUT_USAGE,
    )];
    let single = blit_config(boxes.settings(&[Method::Gtao]), None);
    // SAFETY: the host's live images; nothing is recorded.
    let refused = match unsafe { EngineAo::new(&ctx, single, depth, &outputs) } {
        Ok(_) => panic!("a misaligned piece was bound"),
        Err(e) => e.to_string(),
    };
    assert!(refused.contains("not aligned"), "{refused}");
    assert!(bad.0.state.lock().unwrap().1.is_empty());
    drop(ctx);
    // SAFETY: nothing of vkao's uses the block any more.
    unsafe { engine.device.free_memory(memory, None) };
    boxes.finish();
}

#[test]
fn one_object_runs_several_methods_on_one_linearisation() {
    let boxes = BoxesHost::new(3);
    let ctx = boxes.engine.vkao_context();
    let methods = [Method::Gtao, Method::Hbao, Method::Ssao];
    let mut all = boxes.ao(&ctx, boxes.settings(&methods), OutputWrite::Blit);
    let passes = all.passes();
    let linearisations = passes.iter().filter(|&&p| p == PassId::LinearDepth).count();
    assert_eq!(linearisations, 1, "{passes:?}");
    assert_eq!(
        passes.iter().filter(|&&p| p == PassId::Output).count(),
        3,
        "{passes:?}"
    );
    let together = boxes.frame(&mut all, 0);
    for (i, method) in methods.into_iter().enumerate() {
        let mut alone = boxes.ao(&ctx, boxes.settings(&[method]), OutputWrite::Blit);
        let own = boxes.frame(&mut alone, 0);
        assert_eq!(together[i], own[0], "{method:?}");
    }
    assert_ne!(together[0], together[1]);
    drop(all);
    drop(ctx);
    boxes.finish();
}

#[test]
fn a_storage_image_output_holds_what_the_blit_writes_and_a_multiply_scales_the_value_there() {
    let boxes = BoxesHost::new(1);
    let ctx = boxes.engine.vkao_context();
    let settings = boxes.settings(&[Method::Gtao]);
    let blit = boxes.frame(&mut boxes.ao(&ctx, settings.clone(), OutputWrite::Blit), 0);
    let store = boxes.frame(&mut boxes.ao(&ctx, settings.clone(), OutputWrite::Store), 0);
    assert_eq!(blit, store);
    assert!(store[0].iter().any(|&k| k < 0.9), "the boxes occlude");
    drop(ctx);
    boxes.finish();

    // Multiply: an RGBA16F light buffer the host filled, with STORAGE usage and no
    // TRANSFER_DST requirement on vkao's side.
    let engine = Engine::new();
    let (stored, frame_settings, radius) = boxes_depth([0.0; 2]);
    let extent = frame_settings.extent();
    let pixels = (extent.width * extent.height) as usize;
    let depth = engine.image(
        vk::Format::D32_SFLOAT,
        extent,
        PLANE_DEPTH_USAGE,
        vk::ImageAspectFlags::DEPTH,
    );
    let depth_upload = engine.upload(
        &stored
            .iter()
            .flat_map(|v| v.to_ne_bytes())
            .collect::<Vec<_>>(),
    );
    let light_usage = vk::ImageUsageFlags::STORAGE
        | vk::ImageUsageFlags::TRANSFER_DST
        | vk::ImageUsageFlags::TRANSFER_SRC;
    let light = engine.image(
        vk::Format::R16G16B16A16_SFLOAT,
        extent,
        light_usage,
        vk::ImageAspectFlags::COLOR,
    );
    // (0.5, 0.25, 1, 0.75) in half floats: exact.
    let texel: [u16; 4] = [0x3800, 0x3400, 0x3c00, 0x3a00];
    let light_bytes: Vec<u8> = (0..pixels)
        .flat_map(|_| texel.iter().flat_map(|h| h.to_ne_bytes()))
        .collect();
    let light_upload = engine.upload(&light_bytes);
    let readback = engine.buffer(pixels as u64 * 8, vk::BufferUsageFlags::TRANSFER_DST);
    let ctx = engine.vkao_context();
    let config = EngineConfig {
        view: None,
        settings: AoSettings {
            methods: vec![Method::Gtao],
            radius,
            ..AoSettings::default()
        },
        output: OutputWrite::Multiply,
        normals: None,
        motion_vectors: None,
        bent_normals: None,
        frames_in_flight: 1,
        views: 1,
    };
    // SAFETY: the images are the engine's, alive until after the EngineAo is dropped.
    let mut ao = unsafe {
        EngineAo::new(
            &ctx,
            config,
            host(depth, vk::Format::D32_SFLOAT, extent, PLANE_DEPTH_USAGE),
            &[host(
                light,
                vk::Format::R16G16B16A16_SFLOAT,
                extent,
                light_usage,
            )],
        )
    }
    .unwrap();
    let cmd = engine.begin();
    let aspect = vk::ImageAspectFlags::DEPTH;
    engine.record_depth_upload(cmd, depth_upload.0, depth.0, extent, aspect);
    // The host's own pass fills the light buffer just before vkao: vkao must wait for it.
    engine.record_depth_upload(
        cmd,
        light_upload.0,
        light.0,
        extent,
        vk::ImageAspectFlags::COLOR,
    );
    let input = FrameInput {
        output_state: UPLOADED,
        ..frame_input(frame_settings.render_matrix().as_mat4(), 0)
    };
    // Multiplying into an output whose entry layout discards it is refused.
    let discarded = FrameInput {
        output_state: UNTOUCHED,
        ..input
    };
    // SAFETY: `cmd` is recording; a refused frame records nothing.
    let refused = unsafe { ao.record(cmd, &discarded) }
        .unwrap_err()
        .to_string();
    assert!(
        refused.contains("FrameInput::output_state (multiplied into) has layout UNDEFINED"),
        "{refused}"
    );
    // SAFETY: `cmd` is recording; the images are in the stated states.
    unsafe {
        ao.record(cmd, &input).unwrap();
    }
    engine.record_readback(cmd, &[light.0], (extent, 0), (readback.0, 0));
    engine.finish(cmd);
    // SAFETY: finish() waited; the buffer holds pixels * 4 half floats.
    let halves: Vec<u16> = unsafe {
        let bytes = engine.read(readback.1, pixels * 2);
        std::slice::from_raw_parts(bytes.as_ptr().cast::<u16>(), pixels * 4).to_vec()
    };
    let half = |h: u16| {
        // Normal half floats only (the values here are in (0, 1]), or zero.
        if h & 0x7fff == 0 {
            return 0.0;
        }
        let exponent = i32::from((h >> 10) & 0x1f) - 15;
        (1.0 + f32::from(h & 0x3ff) / 1024.0) * 2f32.powi(exponent)
    };
    for (i, &k) in store[0].iter().enumerate() {
        let got: Vec<f32> = halves[i * 4..i * 4 + 4].iter().map(|&h| half(h)).collect();
        let expected = [0.5 * k, 0.25 * k, k, 0.75];
        for c in 0..4 {
            // One conversion to half precision: within a unit in the last place (devices
            // may truncate rather than round; lavapipe does).
            let tolerance = expected[c].abs() / 1024.0 + 1e-7;
            assert!(
                (got[c] - expected[c]).abs() <= tolerance,
                "pixel {i} channel {c}: {} for {}",
                got[c],
                expected[c]
            );
        }
    }
    drop(ao);
    drop(ctx);
    engine.destroy(&[depth_upload, light_upload, readback], &[depth, light]);
    assert!(engine.messages().is_empty(), "{:#?}", engine.messages());
}

#[test]
fn the_frame_index_changes_the_pattern_and_index_zero_is_vkaos_own_frame() {
    let boxes = BoxesHost::new(1);
    let ctx = boxes.engine.vkao_context();
    let settings = AoSettings {
        blur_radius: 0,
        ..boxes.settings(&[Method::Gtao])
    };
    let mut ao = boxes.ao(&ctx, settings.clone(), OutputWrite::Store);
    let zero = boxes.frame(&mut ao, 0);
    // vkao's own frame of the same depth, which has no frame index (the fixed pattern).
    let scene = Scene::builtin("boxes").unwrap();
    let own = Context::new(&vkao_options()).unwrap();
    let mut frame = Frame::new(&own, &scene.mesh, boxes.settings, settings.clone()).unwrap();
    assert_eq!(zero[0], frame.render().unwrap().ao[0].1);
    let mut differing = 0;
    for index in 1..4 {
        let other = boxes.frame(&mut ao, index);
        assert_ne!(other, zero, "frame {index}");
        frame.set_frame_index(index);
        assert_eq!(other[0], frame.render().unwrap().ao[0].1, "frame {index}");
        differing += other[0]
            .iter()
            .zip(&zero[0])
            .filter(|(a, b)| a != b)
            .count();
    }
    assert!(differing > 0);
    drop(ao);
    drop(ctx);
    boxes.finish();
}

#[test]
fn bad_host_images_are_refused_before_anything_is_created() {
    let boxes = BoxesHost::new(1);
    let ctx = boxes.engine.vkao_context();
    let extent = boxes.settings.extent();
    let settings = boxes.settings(&[Method::Gtao]);
    let output = host(
        boxes.outputs[0],
        vk::Format::R32_SFLOAT,
        extent,
        ANY_OUTPUT_USAGE,
    );
    let depth = host(
        boxes.depth,
        vk::Format::D32_SFLOAT,
        extent,
        PLANE_DEPTH_USAGE,
    );
    let config = |write| plain_config(settings.clone(), write, 1);
    let refused = |config: EngineConfig, depth: HostImage, outputs: &[HostImage]| {
        // SAFETY: the handles are live; nothing is recorded with the object.
        match unsafe { EngineAo::new(&ctx, config, depth, outputs) } {
            Ok(_) => panic!("accepted"),
            Err(e) => e.to_string(),
        }
    };
    let no_sampled = HostImage {
        usage: vk::ImageUsageFlags::TRANSFER_DST,
        ..depth
    };
    let message = refused(config(OutputWrite::Store), no_sampled, &[output]);
    assert!(message.contains("SAMPLED"), "{message}");
    let no_storage = HostImage {
        usage: BLIT_OUTPUT_USAGE,
        ..output
    };
    let message = refused(config(OutputWrite::Store), depth, &[no_storage]);
    assert!(message.contains("STORAGE"), "{message}");
    let no_dst = HostImage {
        usage: vk::ImageUsageFlags::STORAGE,
        ..output
    };
    let message = refused(config(OutputWrite::Blit), depth, &[no_dst]);
    assert!(message.contains("TRANSFER_DST"), "{message}");
    let rgba = HostImage {
        format: vk::Format::R16G16B16A16_SFLOAT,
        ..output
    };
    let message = refused(config(OutputWrite::Store), depth, &[rgba]);
    assert!(message.contains("R16G16B16A16_SFLOAT"), "{message}");
    let message = refused(config(OutputWrite::Store), depth, &[output, output]);
    assert!(
        message.contains("2 output images for 1 methods"),
        "{message}"
    );
    // A handle left null is refused before anything records with it.
    let null_image = HostImage {
        image: vk::Image::null(),
        ..depth
    };
    let message = refused(config(OutputWrite::Store), null_image, &[output]);
    assert!(
        message.contains("the depth image or its view is VK_NULL_HANDLE"),
        "{message}"
    );
    let null_view = HostImage {
        view: vk::ImageView::null(),
        ..output
    };
    let message = refused(config(OutputWrite::Store), depth, &[null_view]);
    assert!(
        message.contains("the output image or its view is VK_NULL_HANDLE"),
        "{message}"
    );
    // Sizes no device has, and outputs that alias: refused before any Vulkan call.
    let vast = vk::Extent2D {
        width: 100_000,
        height: 100_000,
    };
    let huge = HostImage {
        extent: vast,
        ..depth
    };
    let huge_output = HostImage {
        extent: vast,
        ..output
    };
    let message = refused(config(OutputWrite::Store), huge, &[huge_output]);
    assert!(
        message.contains("the depth image is 100000x100000; each side must be 1 to "),
        "{message}"
    );
    let as_output = HostImage {
        format: vk::Format::R32_SFLOAT,
        usage: ANY_OUTPUT_USAGE,
        ..depth
    };
    let message = refused(config(OutputWrite::Store), depth, &[as_output]);
    assert!(
        message.contains("output 0 is the same image as the depth image"),
        "{message}"
    );
    let two = EngineConfig {
        settings: boxes.settings(&[Method::Gtao, Method::Hbao]),
        ..config(OutputWrite::Store)
    };
    let message = refused(two, depth, &[output, output]);
    assert!(
        message.contains("output 1 is the same image as output 0"),
        "{message}"
    );
    // Motion vectors that are not float or SNORM, bent normals no method computes.
    // Handles of their own (never used: refused before anything is created).
    let rgba8 = HostImage {
        image: vk::Handle::from_raw(0x1000),
        view: vk::Handle::from_raw(0x2000),
        format: vk::Format::R8G8B8A8_UNORM,
        usage: vk::ImageUsageFlags::SAMPLED,
        ..depth
    };
    let with_vectors = EngineConfig {
        settings: AoSettings {
            temporal_frames: 8,
            ..settings.clone()
        },
        motion_vectors: Some(rgba8),
        ..config(OutputWrite::Store)
    };
    let message = refused(with_vectors, depth, &[output]);
    assert!(
        message.contains("motion vectors of format R8G8B8A8_UNORM"),
        "{message}"
    );
    let bent_image = HostImage {
        image: vk::Handle::from_raw(0x3000),
        view: vk::Handle::from_raw(0x4000),
        format: vk::Format::R16G16B16A16_SFLOAT,
        usage: vk::ImageUsageFlags::TRANSFER_DST,
        ..output
    };
    let ssao_bent = EngineConfig {
        settings: AoSettings {
            bent_normals: true,
            ..boxes.settings(&[Method::Ssao])
        },
        bent_normals: Some(bent_image),
        ..config(OutputWrite::Store)
    };
    // Motion vectors that are an output (or any image in two roles).
    let vectors_as_output = EngineConfig {
        settings: AoSettings {
            temporal_frames: 8,
            ..settings.clone()
        },
        motion_vectors: Some(HostImage {
            format: vk::Format::R16G16_SFLOAT,
            usage: vk::ImageUsageFlags::SAMPLED,
            ..output
        }),
        ..config(OutputWrite::Store)
    };
    let message = refused(vectors_as_output, depth, &[output]);
    assert!(
        message.contains("the motion-vector image is the same image as output 0"),
        "{message}"
    );
    let message = refused(ssao_bent, depth, &[output]);
    assert!(
        message.contains("settings.bent_normals with no method that computes them"),
        "{message}"
    );
    drop(ctx);
    boxes.finish();
}

/// The stored depth of a plane through (0, 0, -distance) whose normal leans from the view
/// axis by `tilt_degrees` (about the x axis), seen through every pixel centre of a view of
/// `extent` under `projection`.
fn tilted_plane(
    projection: &Projection,
    extent: vk::Extent2D,
    distance: f64,
    tilt_degrees: f64,
) -> Vec<f32> {
    let (w, h) = (f64::from(extent.width), f64::from(extent.height));
    let m = projection.matrix(w / h);
    let (sx, sy) = (m.x_axis.x, -m.y_axis.y);
    let t = tilt_degrees.to_radians();
    let normal = glam::DVec3::new(0.0, t.sin(), t.cos());
    let mapping = projection.depth_mapping();
    (0..extent.width * extent.height)
        .map(|i| {
            let (x, y) = (f64::from(i % extent.width), f64::from(i / extent.width));
            let ndc = (2.0 * (x + 0.5) / w - 1.0, 2.0 * (y + 0.5) / h - 1.0);
            let ray = glam::DVec3::new(ndc.0 / sx, -ndc.1 / sy, -1.0);
            let l = normal.dot(glam::DVec3::new(0.0, 0.0, -distance)) / normal.dot(ray);
            mapping.depth_of(l) as f32
        })
        .collect()
}

/// A host normal image for [`engine_frame`]: its format, encoding, texels (uploaded as they
/// are) and the matrix to view space.
type NormalUpload<'a> = (vk::Format, NormalEncoding, &'a [u8], glam::Mat3);

/// One frame through a fresh EngineAo: `stored` depth (D16, D24S8 or D32, quantised as the
/// format stores it) uploaded by the engine, an optional normal image, the host's
/// projection `m`, `settings`; every output (R32F, written directly) read back.
fn engine_frame(
    engine: &Engine,
    (format, stored): (vk::Format, &[f32]),
    extent: vk::Extent2D,
    m: glam::Mat4,
    settings: AoSettings,
    normals: Option<NormalUpload>,
) -> Vec<Vec<f32>> {
    let pixels = (extent.width * extent.height) as usize;
    let count = settings.methods.len();
    let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
    let depth = engine.image(format, extent, usage, vk::ImageAspectFlags::DEPTH);
    let upload = engine.upload(&quantised(format, stored).1);
    let colour = vk::ImageAspectFlags::COLOR;
    let normal_images = normals.map(|(normal_format, encoding, texels, to_view)| {
        let image = engine.image(normal_format, extent, usage, colour);
        (
            image,
            engine.upload(texels),
            (normal_format, encoding, to_view),
        )
    });
    let output_usage = vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC;
    let outputs: Vec<_> = (0..count)
        .map(|_| engine.image(vk::Format::R32_SFLOAT, extent, output_usage, colour))
        .collect();
    let readback = engine.buffer(
        (pixels * 4 * count) as u64,
        vk::BufferUsageFlags::TRANSFER_DST,
    );
    let ctx = engine.vkao_context();
    let config = EngineConfig {
        view: None,
        settings,
        output: OutputWrite::Store,
        normals: normal_images.map(|(image, _, (format, encoding, _))| NormalsInput {
            image: host(image, format, extent, usage),
            encoding,
        }),
        motion_vectors: None,
        bent_normals: None,
        frames_in_flight: 1,
        views: 1,
    };
    let host_outputs: Vec<HostImage> = outputs
        .iter()
        .map(|&o| host(o, vk::Format::R32_SFLOAT, extent, output_usage))
        .collect();
    let depth_host = host(depth, format, extent, usage);
    // SAFETY: the images are the engine's, alive until after the EngineAo is dropped.
    let mut ao = unsafe { EngineAo::new(&ctx, config, depth_host, &host_outputs) }.unwrap();
    let cmd = engine.begin();
    let depth_aspect = if format == vk::Format::D24_UNORM_S8_UINT {
        vk::ImageAspectFlags::DEPTH | vk::ImageAspectFlags::STENCIL
    } else {
        vk::ImageAspectFlags::DEPTH
    };
    engine.record_depth_upload(cmd, upload.0, depth.0, extent, depth_aspect);
    if let Some((image, normal_upload, _)) = &normal_images {
        engine.record_depth_upload(cmd, normal_upload.0, image.0, extent, colour);
    }
    let input = FrameInput {
        normals: normal_images.map(|(_, _, (_, _, to_view))| NormalsFrame {
            state: UPLOADED,
            to_view,
        }),
        ..frame_input(m, 0)
    };
    // SAFETY: `cmd` is recording; the images are in the stated states.
    unsafe {
        ao.record(cmd, &input).unwrap();
    }
    let images: Vec<vk::Image> = outputs.iter().map(|o| o.0).collect();
    engine.record_readback(cmd, &images, (extent, 0), (readback.0, 0));
    engine.finish(cmd);
    let values = engine.read(readback.1, pixels * count);
    drop(ao);
    drop(ctx);
    let mut images = vec![depth];
    images.extend(&outputs);
    let mut buffers = vec![upload, readback];
    if let Some((image, normal_upload, _)) = normal_images {
        images.push(image);
        buffers.push(normal_upload);
    }
    engine.destroy(&buffers, &images);
    values.chunks(pixels).map(<[f32]>::to_vec).collect()
}

#[test]
fn open_planes_are_exactly_unoccluded_from_sixteen_and_twenty_four_bit_depth() {
    let engine = Engine::new();
    let extent = vk::Extent2D {
        width: 96,
        height: 64,
    };
    // The standard-Z projection of the report: near 0.1, far 50, where D16 is coarsest.
    let projection = Projection {
        fov_y_degrees: 60.0,
        near: 0.1,
        far: Far::Finite(50.0),
        reverse_z: false,
    };
    let m = projection
        .matrix(f64::from(extent.width) / f64::from(extent.height))
        .as_mat4();
    let methods = Method::ALL;
    let settings = AoSettings {
        methods: methods.to_vec(),
        radius: 1.0,
        blur_radius: 0,
        ..AoSettings::default()
    };
    let mut failures = Vec::new();
    for format in [
        vk::Format::D16_UNORM,
        vk::Format::D24_UNORM_S8_UINT,
        vk::Format::D32_SFLOAT,
    ] {
        for distance in [1.0, 3.0, 8.0, 20.0, 45.0] {
            for tilt in [0.0, 30.0, 60.0, 75.0] {
                let stored = tilted_plane(&projection, extent, distance, tilt);
                let depth = (format, stored.as_slice());
                let out = engine_frame(&engine, depth, extent, m, settings.clone(), None);
                for (method, ao_values) in methods.iter().zip(&out) {
                    let darkest = ao_values.iter().copied().fold(1.0f32, f32::min);
                    if darkest != 1.0 {
                        failures.push(format!(
                            "{format:?} {method:?} at {distance} tilted {tilt}: {darkest}"
                        ));
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    assert!(engine.messages().is_empty(), "{:#?}", engine.messages());
}

#[test]
fn given_normals_in_two_encodings_give_vkaos_own_frame_with_geometric_normals() {
    let methods = [Method::Hemi, Method::Hbao, Method::Gtao];
    let scene = Scene::builtin("boxes").unwrap();
    let (_, settings, radius) = boxes_depth([0.0; 2]);
    let own = Context::new(&vkao_options()).unwrap();
    let ao = |normals| AoSettings {
        methods: methods.to_vec(),
        radius,
        normals,
        ..AoSettings::default()
    };
    let mut frame = Frame::new(&own, &scene.mesh, settings, ao(NormalSource::Given)).unwrap();
    let given = frame.render().unwrap();
    let geometric = given.normals.clone().expect("the prepass wrote normals");
    let mut from_depth = Frame::new(&own, &scene.mesh, settings, ao(NormalSource::Depth)).unwrap();
    let reconstructed = from_depth.render().unwrap();
    assert!(reconstructed.normals.is_none());
    for (i, method) in methods.iter().enumerate() {
        assert_ne!(
            given.ao[i].1, reconstructed.ao[i].1,
            "{method:?}: true normals change the image"
        );
    }
    // The prepass's normals are unit vectors facing the camera wherever there is geometry.
    for (n, &l) in geometric.iter().zip(&given.linear_depth) {
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if l > 0.0 {
            assert!((len - 1.0).abs() < 2e-3, "{n:?}");
        }
    }

    // RGBA16F, view space: the very texels of vkao's own prepass, so the same image to the bit.
    let halves: Vec<u8> = geometric
        .iter()
        .flat_map(|n| [n[0], n[1], n[2], 0.0])
        .flat_map(|c| half::f16::from_f32(c).to_bits().to_ne_bytes())
        .collect();
    let engine = Engine::new();
    let (stored, _, _) = boxes_depth([0.0; 2]);
    let extent = settings.extent();
    let m = settings.render_matrix().as_mat4();
    let given_settings = ao(NormalSource::Given);
    let depth = (vk::Format::D32_SFLOAT, stored.as_slice());
    let rgba_normals = (
        vk::Format::R16G16B16A16_SFLOAT,
        NormalEncoding::Xyz,
        halves.as_slice(),
        glam::Mat3::IDENTITY,
    );
    let rgba = engine_frame(
        &engine,
        depth,
        extent,
        m,
        given_settings.clone(),
        Some(rgba_normals),
    );
    for (i, method) in methods.iter().enumerate() {
        assert_eq!(rgba[i], given.ao[i].1, "{method:?}");
    }

    // Octahedral RG16_SNORM in world space, with the view rotation as the matrix: the
    // encoding rounds each normal by about 1e-4, so the AO agrees to a small tolerance.
    let rotation = glam::DMat3::from_mat4(settings.camera.view_rotation());
    let to_world = rotation.transpose();
    let snorm = |v: f32| ((v.clamp(-1.0, 1.0) * 32767.0).round() as i16).to_ne_bytes();
    let octahedral: Vec<u8> = geometric
        .iter()
        .flat_map(|n| {
            let world =
                to_world * glam::DVec3::new(f64::from(n[0]), f64::from(n[1]), f64::from(n[2]));
            let e = octahedral_encode(world.as_vec3().to_array());
            [snorm(e[0]), snorm(e[1])]
        })
        .flatten()
        .collect();
    let oct_normals = (
        vk::Format::R16G16_SNORM,
        NormalEncoding::Octahedral,
        octahedral.as_slice(),
        rotation.as_mat3(),
    );
    let oct = engine_frame(&engine, depth, extent, m, given_settings, Some(oct_normals));
    for (i, method) in methods.iter().enumerate() {
        let diffs: Vec<f32> = oct[i]
            .iter()
            .zip(&given.ao[i].1)
            .map(|(a, b)| (a - b).abs())
            .collect();
        let worst = diffs.iter().copied().fold(0.0f32, f32::max);
        let mean = diffs.iter().sum::<f32>() / diffs.len() as f32;
        assert!(
            worst < 0.05 && mean < 2e-3,
            "{method:?}: worst {worst}, mean {mean}"
        );
        let off_by_depth = given.ao[i]
            .1
            .iter()
            .zip(&reconstructed.ao[i].1)
            .map(|(a, b)| (a - b).abs())
            .sum::<f32>()
            / diffs.len() as f32;
        assert!(
            mean < off_by_depth / 4.0,
            "{method:?}: {mean} vs {off_by_depth}"
        );
    }
}

/// A Vulkan orthographic projection of a view `height` world units high (the width from
/// the extent's aspect), standard Z from `near` to `far`, Y flipped as vkao's own.
fn orthographic(extent: vk::Extent2D, height: f32, (near, far): (f32, f32)) -> glam::Mat4 {
    let width = height * extent.width as f32 / extent.height as f32;
    glam::Mat4::from_cols(
        glam::Vec4::new(2.0 / width, 0.0, 0.0, 0.0),
        glam::Vec4::new(0.0, -2.0 / height, 0.0, 0.0),
        glam::Vec4::new(0.0, 0.0, -1.0 / (far - near), 0.0),
        glam::Vec4::new(0.0, 0.0, -near / (far - near), 1.0),
    )
}

/// The view ray through a pixel centre of a projection `m`, perspective or orthographic,
/// centred or not: (origin, direction) in view space, the direction scaled to advance one
/// unit of linear depth.
fn pixel_ray(m: glam::Mat4, extent: vk::Extent2D, i: u32) -> (glam::DVec3, glam::DVec3) {
    let (sx, sy) = (f64::from(m.x_axis.x), f64::from(-m.y_axis.y));
    let (px, py) = (f64::from(i % extent.width), f64::from(i / extent.width));
    let ndc_x = 2.0 * (px + 0.5) / f64::from(extent.width) - 1.0;
    let ndc_y = 2.0 * (py + 0.5) / f64::from(extent.height) - 1.0;
    if m.w_axis.w == 1.0 {
        // ndc = s x + the translation column's term.
        let (ox, oy) = (f64::from(m.w_axis.x), f64::from(m.w_axis.y));
        let origin = glam::DVec3::new((ndc_x - ox) / sx, -(ndc_y - oy) / sy, 0.0);
        (origin, glam::DVec3::NEG_Z)
    } else {
        // One unit of depth ahead (z = -1): ndc = s x - the z column's term.
        let (ox, oy) = (f64::from(m.z_axis.x), f64::from(m.z_axis.y));
        (
            glam::DVec3::ZERO,
            glam::DVec3::new((ndc_x + ox) / sx, -(ndc_y + oy) / sy, -1.0),
        )
    }
}

/// For a scene of planes `(point, normal)` (view space, each facing the camera) whose visible
/// surface is the nearest of them, under each pixel of a view through `m`: the view point
/// seen and the index of its plane.
fn planes_seen(
    m: glam::Mat4,
    extent: vk::Extent2D,
    planes: &[(glam::DVec3, glam::DVec3)],
) -> Vec<(glam::DVec3, usize)> {
    (0..extent.width * extent.height)
        .map(|i| {
            let (origin, dir) = pixel_ray(m, extent, i);
            let (l, k) = planes
                .iter()
                .enumerate()
                .map(|(k, (p, n))| (n.dot(*p - origin) / n.dot(dir), k))
                .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a });
            (origin + dir * l, k)
        })
        .collect()
}

/// k_A of a point on a plane of normal `own` next to the plane `(point, normal)` (a concave
/// crease: the other plane blocks the rays that reach it within `radius`), by cosine-weighted
/// stratified sampling.
fn crease_visibility(
    p: glam::DVec3,
    own: glam::DVec3,
    (point, normal): (glam::DVec3, glam::DVec3),
    radius: f64,
) -> f64 {
    let helper = if own.x.abs() < 0.9 {
        glam::DVec3::X
    } else {
        glam::DVec3::Y
    };
    let t = own.cross(helper).normalize();
    let b = own.cross(t);
    let n = 64;
    let mut open = 0;
    for i in 0..n {
        for j in 0..n {
            let (u, v) = (
                (f64::from(i) + 0.5) / f64::from(n),
                (f64::from(j) + 0.5) / f64::from(n),
            );
            let (r, phi) = (u.sqrt(), 2.0 * std::f64::consts::PI * v);
            let d = t * (r * phi.cos()) + b * (r * phi.sin()) + own * (1.0 - u).sqrt();
            let towards = normal.dot(d);
            let blocked = towards < 0.0 && -normal.dot(p - point) / towards <= radius;
            open += usize::from(!blocked);
        }
    }
    open as f64 / f64::from(n * n)
}

#[test]
fn orthographic_views_keep_open_planes_exactly_one_and_match_the_reference_in_a_crease() {
    let engine = Engine::new();
    let extent = vk::Extent2D {
        width: 64,
        height: 40,
    };
    let m = orthographic(extent, 8.0, (0.5, 60.0));
    let methods = Method::ALL.to_vec();
    let settings = AoSettings {
        methods: methods.clone(),
        radius: 1.0,
        blur_radius: 0,
        ..AoSettings::default()
    };
    let stored = |m: glam::Mat4, seen: &[(glam::DVec3, usize)]| -> Vec<f32> {
        let (mapping, _) = vkao::view::DepthMapping::from_matrix(m).unwrap();
        seen.iter()
            .map(|(p, _)| mapping.depth_of(-p.z) as f32)
            .collect()
    };
    assert!(
        vkao::view::DepthMapping::from_matrix(m)
            .unwrap()
            .0
            .orthographic
    );
    // Open planes, tilted 0 to 75 degrees, near and far, in D32 and D16: exactly 1.
    for format in [vk::Format::D32_SFLOAT, vk::Format::D16_UNORM] {
        for distance in [2.0, 20.0, 50.0] {
            for tilt in [0.0f64, 30.0, 60.0, 75.0] {
                let t = tilt.to_radians();
                let plane = (
                    glam::DVec3::new(0.0, 0.0, -distance),
                    glam::DVec3::new(0.0, t.sin(), t.cos()),
                );
                let depths = stored(m, &planes_seen(m, extent, &[plane]));
                let out = engine_frame(
                    &engine,
                    (format, &depths),
                    extent,
                    m,
                    settings.clone(),
                    None,
                );
                for (method, values) in methods.iter().zip(&out) {
                    let darkest = values.iter().copied().fold(1.0f32, f32::min);
                    assert_eq!(
                        darkest, 1.0,
                        "{format:?} {method:?} at {distance}, {tilt} deg"
                    );
                }
            }
        }
    }
    // A right-angled crease (a floor and a wall, both facing the camera at 40 degrees) 20
    // units away: hbao and gtao against the cosine-weighted visibility of the exact
    // geometry, and against their own error seen through a perspective projection of the
    // same pixel size there.
    let a = 40f64.to_radians();
    let crease = glam::DVec3::new(0.0, 0.0, -20.0);
    let floor = (crease, glam::DVec3::new(0.0, a.cos(), a.sin()));
    let wall = (crease, glam::DVec3::new(0.0, -a.sin(), a.cos()));
    let planes = [floor, wall];
    // Enough directions that one frame without blur is not the 4 x 4 pattern's noise.
    let horizons = AoSettings {
        methods: vec![Method::Hbao, Method::Gtao],
        hbao: vkao::settings::preset::HorizonSteps::new(16, 8),
        gtao: vkao::settings::preset::HorizonSteps::new(8, 8),
        ..settings
    };
    let perspective = Projection {
        fov_y_degrees: 2.0 * (4.0f64 / 20.0).atan().to_degrees(),
        near: 0.5,
        far: Far::Finite(60.0),
        reverse_z: false,
    }
    .matrix(f64::from(extent.width) / f64::from(extent.height))
    .as_mat4();
    // An off-centre orthographic view (its axis at NDC (0.35, -0.25), a sub-view of a
    // larger one): taken, and as accurate as the centred one. Its offset moves every view
    // point alike, which changes no occlusion: what it checks is that the reconstruction
    // stays consistent, where the crease lands elsewhere on the image.
    let mut off_centre = m;
    off_centre.w_axis.x = 0.35;
    off_centre.w_axis.y = -0.25;
    let mut errors = Vec::new();
    for projection in [m, perspective, off_centre] {
        let seen = planes_seen(projection, extent, &planes);
        let depths = stored(projection, &seen);
        let format = (vk::Format::D32_SFLOAT, depths.as_slice());
        let out = engine_frame(&engine, format, extent, projection, horizons.clone(), None);
        let reference: Vec<f64> = seen
            .iter()
            .map(|&(p, k)| crease_visibility(p, planes[k].1, planes[1 - k], 1.0))
            .collect();
        assert!(reference.iter().any(|&k| k < 0.8), "the crease occludes");
        for (method, values) in ["hbao", "gtao"].iter().zip(&out) {
            let squared: f64 = values
                .iter()
                .zip(&reference)
                .map(|(&got, &want)| (f64::from(got) - want).powi(2))
                .sum();
            let rmse = (squared / reference.len() as f64).sqrt();
            let darkest = values.iter().copied().fold(1.0f32, f32::min);
            println!("{method}: RMSE {rmse:.4} against the exact crease, darkest {darkest:.3}");
            assert!(darkest < 0.85, "{method}: the crease darkens ({darkest})");
            errors.push(rmse);
        }
    }
    // Orthographic within 0.05 RMSE, and no worse than perspective by more than a third;
    // off-centre within 0.01 of centred.
    for (i, method) in ["hbao", "gtao"].iter().enumerate() {
        let (ortho, persp, off) = (errors[i], errors[i + 2], errors[i + 4]);
        assert!(
            ortho < 0.05 && ortho < persp * 1.33,
            "{method}: {ortho} against {persp}"
        );
        assert!(
            (off - ortho).abs() < 0.01,
            "{method}: off-centre {off}, centred {ortho}"
        );
    }
    assert!(engine.messages().is_empty(), "{:#?}", engine.messages());
}

/// The stored depth under each pixel of `m` of an open floor: a square `2 half` wide around
/// the view-space point `centre`, in the plane of normal `normal` (facing the camera), with
/// sky (background) wherever a pixel's ray misses it.
fn floor_against_sky(
    m: glam::Mat4,
    extent: vk::Extent2D,
    (centre, normal): (glam::DVec3, glam::DVec3),
    half: f64,
) -> Vec<f32> {
    let (mapping, _) = vkao::view::DepthMapping::from_matrix(m).unwrap();
    let across = normal.cross(glam::DVec3::Z).normalize();
    let along = normal.cross(across);
    (0..extent.width * extent.height)
        .map(|i| {
            let (origin, dir) = pixel_ray(m, extent, i);
            let l = normal.dot(centre - origin) / normal.dot(dir);
            let offset = origin + dir * l - centre;
            let inside = offset.dot(across).abs() <= half && offset.dot(along).abs() <= half;
            match inside && l > 0.0 {
                true => mapping.depth_of(l) as f32,
                false => mapping.background,
            }
        })
        .collect()
}

#[test]
fn half_resolution_keeps_an_open_floor_against_the_sky_unoccluded_in_both_projections() {
    // A downsample that took the nearest geometry of a 2 x 2 block at a silhouette took
    // another corner than on the open floor beside it: the half-size floor had a kink along
    // the sky, which hbao and gtao saw as a horizon (0.027 and 0.008 below 1).
    let engine = Engine::new();
    let extent = vk::Extent2D {
        width: 96,
        height: 64,
    };
    let aspect = f64::from(extent.width) / f64::from(extent.height);
    let perspective = Projection {
        fov_y_degrees: 60.0,
        near: 0.1,
        far: Far::Finite(50.0),
        reverse_z: false,
    };
    let projections = [
        ("perspective", perspective.matrix(aspect).as_mat4()),
        ("orthographic", orthographic(extent, 8.0, (0.5, 60.0))),
    ];
    // Seen from above at 35 degrees and turned, so that its depth changes along both
    // image axes (which corner of a 2 x 2 block is nearest then depends on the edge), its
    // far and side edges inside the view.
    let a = 35f64.to_radians();
    let floor = (
        glam::DVec3::new(0.5, -0.8, -7.0),
        glam::DVec3::new(0.4, a.cos(), a.sin()).normalize(),
    );
    let methods = vec![Method::Ssao, Method::Hemi, Method::Hbao, Method::Gtao];
    let full = AoSettings {
        methods: methods.clone(),
        radius: 0.5,
        ..AoSettings::default()
    };
    let half = AoSettings {
        resolution: vkao::settings::resolution::Resolution::Half,
        ..full.clone()
    };
    let mut failures = Vec::new();
    for (name, m) in projections {
        let stored = floor_against_sky(m, extent, floor, 3.0);
        let (mapping, _) = vkao::view::DepthMapping::from_matrix(m).unwrap();
        let on_floor: Vec<bool> = stored.iter().map(|&d| d != mapping.background).collect();
        let floor_pixels = on_floor.iter().filter(|&&f| f).count();
        let sky_beside = (0..on_floor.len()).filter(|&i| {
            let (x, y) = (i as u32 % extent.width, i as u32 / extent.width);
            on_floor[i]
                && [(1, 0), (-1, 0), (0, 1), (0, -1)].iter().any(|(dx, dy)| {
                    let (nx, ny) = (x as i32 + dx, y as i32 + dy);
                    let within = nx >= 0 && ny >= 0 && nx < extent.width as i32;
                    within
                        && (ny as u32) < extent.height
                        && !on_floor[(ny as u32 * extent.width + nx as u32) as usize]
                })
        });
        assert!(sky_beside.count() > 60, "{name}: the floor meets the sky");
        let format = (vk::Format::D32_SFLOAT, stored.as_slice());
        let at_full = engine_frame(&engine, format, extent, m, full.clone(), None);
        let at_half = engine_frame(&engine, format, extent, m, half.clone(), None);
        for ((method, full_values), half_values) in methods.iter().zip(&at_full).zip(&at_half) {
            // Where full resolution leaves the floor exactly open (all of it but the odd
            // pixel at a corner of the silhouette, whose normal no neighbour gives).
            let open: Vec<usize> = (0..on_floor.len())
                .filter(|&i| on_floor[i] && full_values[i] == 1.0)
                .collect();
            assert!(open.len() * 100 >= floor_pixels * 99, "{name} {method:?}");
            let darkest = open.iter().map(|&i| half_values[i]).fold(1.0f32, f32::min);
            if darkest < 1.0 - 1e-3 {
                failures.push(format!("{name} {method:?}: {darkest}"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    assert!(engine.messages().is_empty(), "{:#?}", engine.messages());
}

/// The boxes' stored depth (D32) and linear depth seen by `camera` at `settings`' size.
fn boxes_depth_from(camera: vkao::view::Camera, settings: FrameSettings) -> (Vec<f32>, Vec<f32>) {
    let scene = Scene::builtin("boxes").unwrap();
    let own = Context::new(&vkao_options()).unwrap();
    let view = FrameSettings { camera, ..settings };
    let mut frame = Frame::new(&own, &scene.mesh, view, AoSettings::default()).unwrap();
    let linear = frame.render().unwrap().linear_depth;
    let mapping = settings.projection.depth_mapping();
    let stored = linear.iter().map(|&l| mapping.stored(l)).collect();
    (stored, linear)
}

/// gtao accumulating over 16 frames into one stored output, reprojecting through
/// `motion_vectors` when given.
fn accumulating_gtao(
    radius: f64,
    motion_vectors: Option<HostImage>,
    frames_in_flight: u32,
) -> EngineConfig {
    EngineConfig {
        view: None,
        settings: AoSettings {
            methods: vec![Method::Gtao],
            radius,
            temporal_frames: 16,
            ..AoSettings::default()
        },
        output: OutputWrite::Store,
        normals: None,
        motion_vectors,
        bent_normals: None,
        frames_in_flight,
        views: 1,
    }
}

#[test]
fn motion_vectors_reproject_as_the_camera_motion_does() {
    let engine = Engine::new();
    let (_, settings, radius) = boxes_depth([0.0; 2]);
    let extent = settings.extent();
    let pixels = (extent.width * extent.height) as usize;
    let first = settings.camera;
    let forward = (first.target - first.eye).normalize();
    let second = vkao::view::Camera::new(first.eye + forward * 0.05, first.target, first.up);
    let (stored_a, _) = boxes_depth_from(first, settings);
    let (stored_b, linear_b) = boxes_depth_from(second, settings);
    // The motion vectors of the second frame, from its depth and the two cameras: the offset
    // in pixels to where each pixel's point was in the first frame.
    let previous_from_current = (first.view() * second.view().inverse()).as_mat4();
    let scale = settings.frustum().scale;
    let (w, h) = (extent.width as f32, extent.height as f32);
    let vectors: Vec<u8> = (0..pixels)
        .flat_map(|i| {
            let (x, y) = (
                (i as u32 % extent.width) as f32,
                (i as u32 / extent.width) as f32,
            );
            let l = linear_b[i];
            let offset = if l > 0.0 {
                let ndc = glam::Vec2::new(2.0 * (x + 0.5) / w - 1.0, 2.0 * (y + 0.5) / h - 1.0);
                let view = glam::Vec3::new(ndc.x * l / scale[0], -ndc.y * l / scale[1], -l);
                let p = previous_from_current.transform_point3(view);
                let at = glam::Vec2::new(
                    (p.x * scale[0] / -p.z * 0.5 + 0.5) * w,
                    (-p.y * scale[1] / -p.z * 0.5 + 0.5) * h,
                );
                at - glam::Vec2::new(x + 0.5, y + 0.5)
            } else {
                glam::Vec2::ZERO
            };
            [offset.x, offset.y]
        })
        .flat_map(f32::to_ne_bytes)
        .collect();
    let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
    let colour = vk::ImageAspectFlags::COLOR;
    let depth = engine.image(
        vk::Format::D32_SFLOAT,
        extent,
        usage,
        vk::ImageAspectFlags::DEPTH,
    );
    let vector_image = engine.image(vk::Format::R32G32_SFLOAT, extent, usage, colour);
    let output_usage = vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC;
    let output = engine.image(vk::Format::R32_SFLOAT, extent, output_usage, colour);
    let uploads = [
        engine.upload(
            &stored_a
                .iter()
                .flat_map(|v| v.to_ne_bytes())
                .collect::<Vec<_>>(),
        ),
        engine.upload(
            &stored_b
                .iter()
                .flat_map(|v| v.to_ne_bytes())
                .collect::<Vec<_>>(),
        ),
        engine.upload(&vectors),
    ];
    let readback = engine.buffer(pixels as u64 * 4, vk::BufferUsageFlags::TRANSFER_DST);
    let ctx = engine.vkao_context();
    let m = settings.render_matrix().as_mat4();
    // Two frames of one EngineAo, the second reprojecting through the camera's motion or
    // through the motion vectors; the second frame's AO read back.
    let run = |with_vectors: bool| -> Vec<f32> {
        let vectors =
            with_vectors.then(|| host(vector_image, vk::Format::R32G32_SFLOAT, extent, usage));
        let config = accumulating_gtao(radius, vectors, 1);
        let depth_host = host(depth, vk::Format::D32_SFLOAT, extent, usage);
        let out = [host(output, vk::Format::R32_SFLOAT, extent, output_usage)];
        // SAFETY: the images are the engine's, alive until after the EngineAo is dropped.
        let mut ao = unsafe { EngineAo::new(&ctx, config, depth_host, &out) }.unwrap();
        for frame in 0..2u32 {
            let cmd = engine.begin();
            let upload = uploads[frame as usize].0;
            engine.record_depth_upload(cmd, upload, depth.0, extent, vk::ImageAspectFlags::DEPTH);
            engine.record_depth_upload(cmd, uploads[2].0, vector_image.0, extent, colour);
            let input = FrameInput {
                previous_from_current: if frame == 0 {
                    glam::Mat4::IDENTITY
                } else {
                    previous_from_current
                },
                motion_vectors: with_vectors.then_some(vkao::engine::MotionVectorsFrame {
                    state: UPLOADED,
                    scale: [1.0, 1.0],
                }),
                ..frame_input(m, frame)
            };
            if !with_vectors {
                // A projective "motion" is refused before anything is recorded.
                let projective = FrameInput {
                    previous_from_current: m,
                    ..input
                };
                // SAFETY: `cmd` is recording; nothing is recorded for a refused frame.
                let refused = unsafe { ao.record(cmd, &projective) }.unwrap_err();
                assert!(
                    refused
                        .to_string()
                        .contains("not a finite affine transform"),
                    "{refused}"
                );
            }
            // SAFETY: `cmd` is recording; the previous frame has finished (finish() waits).
            unsafe {
                ao.record(cmd, &input).unwrap();
            }
            engine.record_readback(cmd, &[output.0], (extent, 0), (readback.0, 0));
            engine.finish(cmd);
        }
        engine.read(readback.1, pixels)
    };
    let by_camera = run(false);
    let by_vectors = run(true);
    let mean = |a: &[f32], b: &[f32]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| f64::from((x - y).abs()))
            .sum::<f64>()
            / a.len() as f64
    };
    // The vectors take the depth as now where the camera gives it as then: the same history
    // is kept but for a few pixels at the tolerance's edge.
    let difference = mean(&by_camera, &by_vectors);
    assert!(difference < 2e-3, "{difference}");
    assert!(by_vectors.iter().any(|&k| k < 0.9));
    drop(ctx);
    let mut buffers = uploads.to_vec();
    buffers.push(readback);
    engine.destroy(&buffers, &[depth, vector_image, output]);
    assert!(engine.messages().is_empty(), "{:#?}", engine.messages());
}

/// The threading contract of engine.md: both may move to and be shared by other threads.
const _: () = {
    const fn send_and_sync<T: Send + Sync>() {}
    send_and_sync::<Context>();
    send_and_sync::<EngineAo>();
};

/// A moving camera's frames of the boxes through one accumulating EngineAo with
/// `in_flight` frames in flight: each frame's command buffer uploads its depth into the one
/// depth image, records vkao and copies the output into that frame's own readback buffer,
/// and is submitted with its slot's fence, waited for only when the slot comes round again.
/// Returns every frame's AO and the frame numbers `last_timings` gave after each record.
fn frames_in_flight_run(
    engine: &Engine,
    in_flight: u32,
    depths: &[Vec<f32>],
    motions: &[glam::Mat4],
    (settings, radius): (FrameSettings, f64),
) -> (Vec<Vec<f32>>, Vec<Option<u64>>) {
    let extent = settings.extent();
    let pixels = (extent.width * extent.height) as usize;
    let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
    let depth = engine.image(
        vk::Format::D32_SFLOAT,
        extent,
        usage,
        vk::ImageAspectFlags::DEPTH,
    );
    let output_usage = vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC;
    let colour = vk::ImageAspectFlags::COLOR;
    let output = engine.image(vk::Format::R32_SFLOAT, extent, output_usage, colour);
    let uploads: Vec<_> = depths
        .iter()
        .map(|d| engine.upload(&d.iter().flat_map(|v| v.to_ne_bytes()).collect::<Vec<_>>()))
        .collect();
    let readbacks: Vec<_> = depths
        .iter()
        .map(|_| engine.buffer(pixels as u64 * 4, vk::BufferUsageFlags::TRANSFER_DST))
        .collect();
    let ctx = engine.vkao_context();
    let config = accumulating_gtao(radius, None, in_flight);
    let depth_host = host(depth, vk::Format::D32_SFLOAT, extent, usage);
    let out = [host(output, vk::Format::R32_SFLOAT, extent, output_usage)];
    // SAFETY: the images are the engine's, alive until after the EngineAo is dropped.
    let mut ao = unsafe { EngineAo::new(&ctx, config, depth_host, &out) }.unwrap();
    let m = settings.render_matrix().as_mat4();
    let device = &engine.device;
    // SAFETY: the engine's device; each fence and command buffer is waited for before it
    // is reused or freed.
    let fences: Vec<vk::Fence> = (0..in_flight)
        .map(|_| unsafe { device.create_fence(&vk::FenceCreateInfo::default(), None) }.unwrap())
        .collect();
    let mut slots: Vec<Option<vk::CommandBuffer>> = vec![None; in_flight as usize];
    let mut known = Vec::new();
    for (f, motion) in motions.iter().enumerate() {
        let slot = f % in_flight as usize;
        // The frame recorded `in_flight` frames before has finished: its fence is waited
        // for, and only it (the others since may still run).
        if let Some(cmd) = slots[slot].take() {
            // SAFETY: the fence was submitted with `cmd`, which is then freed.
            unsafe {
                device
                    .wait_for_fences(&[fences[slot]], true, u64::MAX)
                    .unwrap();
                device.reset_fences(&[fences[slot]]).unwrap();
                device.free_command_buffers(engine.pool, &[cmd]);
            }
        }
        let cmd = engine.begin();
        engine.record_depth_upload(
            cmd,
            uploads[f].0,
            depth.0,
            extent,
            vk::ImageAspectFlags::DEPTH,
        );
        let input = FrameInput {
            previous_from_current: *motion,
            // Frame f - 1's copy out read the output: the write waits for it.
            output_state: COPIED_OUT,
            ..frame_input(m, f as u32)
        };
        // SAFETY: `cmd` is recording; the frame `in_flight` before has finished (its fence
        // was waited for above); frames are submitted in order to the one queue.
        unsafe {
            ao.record(cmd, &input).unwrap();
            device.cmd_copy_image_to_buffer(
                cmd,
                output.0,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                readbacks[f].0,
                &[region(extent, colour)],
            );
        }
        engine.submit(cmd, fences[slot]);
        slots[slot] = Some(cmd);
        known.push(ao.last_timings().map(|t| t.frame));
    }
    // SAFETY: every submitted frame is waited for before its objects go.
    unsafe {
        device.queue_wait_idle(engine.queue).unwrap();
        for (cmd, fence) in slots.iter().zip(&fences) {
            if let Some(cmd) = cmd {
                device.free_command_buffers(engine.pool, &[*cmd]);
            }
            device.destroy_fence(*fence, None);
        }
    }
    let values = readbacks.iter().map(|r| engine.read(r.1, pixels)).collect();
    drop(ao);
    drop(ctx);
    let buffers: Vec<_> = uploads.into_iter().chain(readbacks).collect();
    engine.destroy(&buffers, &[depth, output]);
    (values, known)
}

#[test]
fn one_object_accumulates_with_two_and_three_frames_in_flight_as_with_one() {
    let engine = Engine::new();
    let (_, settings, radius) = boxes_depth([0.0; 2]);
    let frames = 24;
    // A camera orbiting the boxes by half a degree a frame: every frame reprojects.
    let start = settings.camera;
    let cameras: Vec<vkao::view::Camera> = (0..frames)
        .map(|f| {
            let turn = glam::DQuat::from_rotation_y((0.5 * f as f64).to_radians());
            let eye = start.target + turn * (start.eye - start.target);
            vkao::view::Camera::new(eye, start.target, start.up)
        })
        .collect();
    let depths: Vec<Vec<f32>> = cameras
        .iter()
        .map(|&c| boxes_depth_from(c, settings).0)
        .collect();
    let motions: Vec<glam::Mat4> = (0..frames)
        .map(|f| match f {
            0 => glam::Mat4::IDENTITY,
            _ => (cameras[f - 1].view() * cameras[f].view().inverse()).as_mat4(),
        })
        .collect();
    let (one, known_one) = frames_in_flight_run(&engine, 1, &depths, &motions, (settings, radius));
    // One in flight: each record reads the previous frame's times.
    assert_eq!(known_one[0], None);
    assert!(
        (1..frames).all(|f| known_one[f] == Some(f as u64 - 1)),
        "{known_one:?}"
    );
    for in_flight in [2u32, 3] {
        let (values, known) =
            frames_in_flight_run(&engine, in_flight, &depths, &motions, (settings, radius));
        // The same frames in the same order on the GPU: every frame's AO is the same, bit
        // for bit, whatever overlapped (the history shared in order).
        for f in 0..frames {
            assert_eq!(values[f], one[f], "{in_flight} in flight, frame {f}");
        }
        // The times known after recording frame f are those of frame f - N.
        let n = in_flight as usize;
        assert!(known[..n].iter().all(Option::is_none), "{known:?}");
        assert!(
            (n..frames).all(|f| known[f] == Some((f - n) as u64)),
            "{in_flight} in flight: {known:?}"
        );
    }
    // The accumulation did accumulate: the last frame alone, through a fresh object (no
    // history), is not what 24 frames settled to.
    let last = frames - 1;
    let (alone, _) = frames_in_flight_run(
        &engine,
        1,
        &depths[last..],
        &[glam::Mat4::IDENTITY],
        (settings, radius),
    );
    let differ = alone[0]
        .iter()
        .zip(&one[last])
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        differ * 4 > alone[0].len(),
        "{differ} of {}",
        alone[0].len()
    );
    assert!(engine.messages().is_empty(), "{:#?}", engine.messages());
}
