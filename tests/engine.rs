//! vkao inside a host engine: the test creates its own instance, device, queue, command
//! pool, images and memory with plain ash (no vkao helper), fills its depth image with its
//! own commands, records vkao between two passes of its own in one command buffer, submits
//! to its own queue and checks the output against vkao's own frame path on the same depth.
//! Validation (with synchronization validation) is on and must stay silent, destruction and
//! leak checks included.

use std::ffi::{c_void, CStr};
use std::sync::{Arc, Mutex};

use ash::vk;
use vkao::engine::{EngineAo, EngineConfig, FrameInput, HostImage, HostState};
use vkao::frame::{AoSettings, Frame};
use vkao::scene::{Far, Projection, Scene};
use vkao::settings::FrameSettings;
use vkao::vk::{Context, ContextOptions};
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
}

impl Engine {
    /// An engine on the device vkao's own contexts choose (by name).
    fn new() -> Engine {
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
            let mut messenger = vk::DebugUtilsMessengerCreateInfoEXT::default()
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
                .user_data(Arc::as_ptr(&log) as *mut c_void);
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
                    .create_debug_utils_messenger(&messenger, None)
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
                .synchronization2(true)
                .maintenance4(true);
            let device_info = vk::DeviceCreateInfo::default()
                .queue_create_infos(&queues)
                .push_next(&mut features13);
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
                .array_layers(1)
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
                layer_count: 1,
            };
            let view_info = vk::ImageViewCreateInfo::default()
                .image(image)
                .view_type(vk::ImageViewType::TYPE_2D)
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
        // SAFETY: as in new(); `cmd` came from begin().
        unsafe {
            let to_host = [vk::MemoryBarrier2::default()
                .src_stage_mask(vk::PipelineStageFlags2::COPY)
                .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
                .dst_stage_mask(vk::PipelineStageFlags2::HOST)
                .dst_access_mask(vk::AccessFlags2::HOST_READ)];
            self.device.cmd_pipeline_barrier2(
                cmd,
                &vk::DependencyInfo::default().memory_barriers(&to_host),
            );
            self.device.end_command_buffer(cmd).unwrap();
            let buffers = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
            let submit = vk::SubmitInfo2::default().command_buffer_infos(&buffers);
            self.device
                .queue_submit2(self.queue, &[submit], vk::Fence::null())
                .unwrap();
            self.device.queue_wait_idle(self.queue).unwrap();
            self.device.free_command_buffers(self.pool, &[cmd]);
        }
    }

    /// A host-visible buffer holding `bytes`.
    fn upload(&self, bytes: &[u8]) -> (vk::Buffer, vk::DeviceMemory) {
        let (buffer, memory) = self.buffer(bytes.len() as u64, vk::BufferUsageFlags::TRANSFER_SRC);
        // SAFETY: as in new(); the mapping covers `bytes`.
        unsafe {
            let ptr = self
                .device
                .map_memory(memory, 0, bytes.len() as u64, vk::MemoryMapFlags::empty())
                .unwrap();
            std::ptr::copy_nonoverlapping(bytes.as_ptr(), ptr.cast::<u8>(), bytes.len());
            self.device.unmap_memory(memory);
        }
        (buffer, memory)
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
        // SAFETY: as in new(); `cmd` is recording.
        unsafe {
            let range = vk::ImageSubresourceRange {
                aspect_mask: aspect,
                base_mip_level: 0,
                level_count: 1,
                base_array_layer: 0,
                layer_count: 1,
            };
            let to_dst = [vk::ImageMemoryBarrier2::default()
                .dst_stage_mask(vk::PipelineStageFlags2::COPY)
                .dst_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
                .old_layout(vk::ImageLayout::UNDEFINED)
                .new_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
                .image(depth)
                .subresource_range(range)];
            self.device.cmd_pipeline_barrier2(
                cmd,
                &vk::DependencyInfo::default().image_memory_barriers(&to_dst),
            );
            // A copy names one aspect: depth only, even of a depth-stencil image.
            let copy_aspect = if aspect == vk::ImageAspectFlags::COLOR {
                aspect
            } else {
                vk::ImageAspectFlags::DEPTH
            };
            let copy = region(extent, copy_aspect);
            self.device.cmd_copy_buffer_to_image(
                cmd,
                upload,
                depth,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[copy],
            );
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

    /// A vkao context on this engine's device.
    fn vkao_context(&self) -> Arc<Context> {
        // SAFETY: the engine's device was made with synchronization2 and maintenance4 and
        // outlives every context the tests make; the tests drop their images only after
        // the GPU finished with them.
        unsafe { Context::from_host(&self.instance, &self.device, self.physical, self.family) }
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
            vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::SAMPLED,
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

/// A host image of the engine's (image, view, memory).
fn host(
    image: (vk::Image, vk::ImageView, vk::DeviceMemory),
    format: vk::Format,
    extent: vk::Extent2D,
) -> HostImage {
    HostImage {
        image: image.0,
        view: image.1,
        format,
        extent,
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
    let scene = Scene::load("builtin:boxes").unwrap();
    let view = scene.default_view;
    let projection = Projection {
        far: Far::Infinite,
        reverse_z: true,
        ..view.projection
    };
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
    let mut frame = Frame::new(&own, &scene.mesh, settings, gtao).unwrap();
    let own_render = frame.render().unwrap();
    let linear = own_render.linear_depth;
    let own_ao = own_render.ao[0].1.clone();
    let stored: Vec<f32> = linear
        .iter()
        .map(|&l| {
            if l > 0.0 {
                mapping.depth_of(f64::from(l)) as f32
            } else {
                mapping.background
            }
        })
        .collect();
    let pixels = (extent.width * extent.height) as usize;
    let engine = Engine::new();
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
        let out_usage = vk::ImageUsageFlags::TRANSFER_DST
            | vk::ImageUsageFlags::TRANSFER_SRC
            | vk::ImageUsageFlags::SAMPLED;
        let output = engine.image(
            vk::Format::R32_SFLOAT,
            extent,
            out_usage,
            vk::ImageAspectFlags::COLOR,
        );
        let upload = engine.upload(&bytes);
        let readback = engine.buffer(pixels as u64 * 4, vk::BufferUsageFlags::TRANSFER_DST);
        let ctx = engine.vkao_context();
        let config = EngineConfig {
            method: Method::Gtao,
            view: None,
            settings: ao.clone(),
        };
        let mut ao_pass = EngineAo::new(
            &ctx,
            config,
            host(depth, format, extent),
            host(output, vk::Format::R32_SFLOAT, extent),
        )
        .unwrap();
        let cmd = engine.begin();
        engine.record_depth_upload(cmd, upload.0, depth.0, extent, aspect);
        // vkao, between the engine's two passes.
        let input = FrameInput {
            projection: settings.render_matrix().as_mat4(),
            depth_state: UPLOADED,
            output_final: HostState {
                layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                stage: vk::PipelineStageFlags2::COPY,
                access: vk::AccessFlags2::TRANSFER_READ,
            },
        };
        // SAFETY: `cmd` is recording outside a render pass; the images are in the stated states.
        unsafe {
            ao_pass.record(cmd, &input).unwrap();
            // The engine's next pass reads the output.
            let copy = region(extent, vk::ImageAspectFlags::COLOR);
            engine.device.cmd_copy_image_to_buffer(
                cmd,
                output.0,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                readback.0,
                &[copy],
            );
        }
        engine.finish(cmd);
        // SAFETY: finish() waited for the frame.
        unsafe { ao_pass.frame_finished().unwrap() };
        let timings = ao_pass.last_timings().expect("the frame completed");
        assert_eq!(timings.frame, 0);
        let passes: Vec<PassId> = timings.passes.iter().map(|t| t.pass).collect();
        assert_eq!(passes, ao_pass.passes());
        let got = engine.read(readback.1, pixels);
        // D32 and linear R32 are bit-identical; D16 and D24 are sampled through the device's
        // UNORM conversion, whose last bit may differ from the CPU's division.
        let worst = got
            .iter()
            .zip(&expected)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        let tolerance = if matches!(format, vk::Format::D32_SFLOAT | vk::Format::R32_SFLOAT) {
            0.0
        } else {
            1e-5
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
    let settings = AoSettings::default();
    let projection = Projection {
        fov_y_degrees: 60.0,
        near: 0.1,
        far: Far::Infinite,
        reverse_z: true,
    };
    let input = FrameInput {
        projection: projection.matrix(4.0 / 3.0).as_mat4(),
        depth_state: UPLOADED,
        output_final: HostState {
            layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            stage: vk::PipelineStageFlags2::FRAGMENT_SHADER,
            access: vk::AccessFlags2::SHADER_SAMPLED_READ,
        },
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
        let config = EngineConfig {
            method: Method::Hbao,
            view: None,
            settings: settings.clone(),
        };
        EngineAo::new(
            &ctx,
            config,
            host(depth, format, extent),
            host(output, vk::Format::R8_UNORM, extent),
        )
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
    let view = vk::Rect2D {
        offset: vk::Offset2D { x: 5, y: 3 },
        extent: vk::Extent2D {
            width: 30,
            height: 20,
        },
    };
    let format = vk::Format::D32_SFLOAT;
    let depth = engine.image(
        format,
        extent,
        vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::SAMPLED,
        vk::ImageAspectFlags::DEPTH,
    );
    let out_usage = vk::ImageUsageFlags::TRANSFER_DST
        | vk::ImageUsageFlags::TRANSFER_SRC
        | vk::ImageUsageFlags::SAMPLED;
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
        ..AoSettings::default()
    };
    let make = |output: HostImage, view: Option<vk::Rect2D>| {
        let config = EngineConfig {
            method: Method::Hbao,
            view,
            settings: settings.clone(),
        };
        EngineAo::new(&ctx, config, host(depth, format, extent), output).unwrap()
    };
    let mut whole = make(host(full, vk::Format::R32_SFLOAT, extent), None);
    let mut cropped = make(host(crop, vk::Format::R32_SFLOAT, view.extent), Some(view));
    let cmd = engine.begin();
    engine.record_depth_upload(cmd, upload.0, depth.0, extent, vk::ImageAspectFlags::DEPTH);
    let written = UPLOADED;
    let readable = HostState {
        layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        stage: vk::PipelineStageFlags2::COPY,
        access: vk::AccessFlags2::TRANSFER_READ,
    };
    let aspect = f64::from(extent.width) / f64::from(extent.height);
    let input = FrameInput {
        projection: projection.matrix(aspect).as_mat4(),
        depth_state: written,
        output_final: readable,
    };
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
    let output = engine.image(
        vk::Format::R16_SFLOAT,
        extent,
        vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::SAMPLED,
        vk::ImageAspectFlags::COLOR,
    );
    let ctx = engine.vkao_context();
    let config = EngineConfig {
        method: Method::Gtao,
        view: None,
        settings: AoSettings::default(),
    };
    let mut ao = EngineAo::new(
        &ctx,
        config,
        host(depth, format, extent),
        host(output, vk::Format::R16_SFLOAT, extent),
    )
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
        depth_state: UPLOADED,
        output_final: UPLOADED,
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
