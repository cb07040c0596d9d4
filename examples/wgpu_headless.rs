//! vkao inside a headless wgpu application: wgpu renders the depth of vkao's built-in boxes
//! scene in a render pass of its own, vkao records gtao from that depth texture into a wgpu
//! storage texture on wgpu's queue, and wgpu copies the AO out. Validation (with
//! synchronization validation) is on; its messages are printed and counted.
//!
//!     cargo run --release --features wgpu --example wgpu_headless
//!
//! `tests/wgpu.rs` runs [`run`] and compares its AO with vkao's own frame of the same depth,
//! for one frame and for several accumulated ones.

use std::ffi::{c_void, CStr};
use std::sync::{Arc, Mutex};

use ash::vk;

use vkao::engine::{EngineAo, EngineConfig, FrameInput, OutputWrite};
use vkao::headless::Scene;
use vkao::settings::AoSettings;
use vkao::settings::FrameSettings;
use vkao::vk::HostOptions;
use vkao::wgpu_interop::{self, state_after, WgpuAo, WgpuUse};
use vkao::Method;

/// What one run gives back.
pub struct HeadlessRun {
    /// The view rendered.
    pub settings: FrameSettings,
    /// The occlusion radius.
    pub radius: f64,
    /// wgpu's depth buffer, read back (stored values, row 0 at the top).
    pub depth: Vec<f32>,
    /// vkao's gtao from it, read back through wgpu (the last frame's).
    pub ao: Vec<f32>,
    /// The validation layer's warnings and errors over the whole run.
    pub validation: Vec<String>,
    /// The passes vkao timed, with their GPU times.
    pub passes: Vec<(String, f64)>,
    /// What `EngineAo::memory_needed` said before the object was created, and what vkao's
    /// allocations held once it was.
    pub memory: (u64, u64),
    /// How many images the memory query listed.
    pub memory_images: usize,
    /// The pipelines vkao had created after `prepare`, and after the frames.
    pub pipelines: (u64, u64),
}

/// The validation layer's warnings and errors, from a messenger of the example's own.
type MessageLog = Mutex<Vec<String>>;

unsafe extern "system" fn on_message(
    _severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes valid callback data for the duration of the call; `user` is
    // the run's log, which outlives the instance.
    let (text, log) = unsafe {
        (
            CStr::from_ptr((*data).p_message)
                .to_string_lossy()
                .into_owned(),
            &*(user as *const MessageLog),
        )
    };
    log.lock().unwrap().push(text);
    vk::FALSE
}

/// The application's own Vulkan instance, with the validation layer, synchronization
/// validation and a messenger, handed to wgpu ([`wgpu::Instance::from_hal`]). wgpu's own
/// validation flag would do the same, but its debug flag (which the messenger needs) also
/// marks every shader's SPIR-V as made from WGSL, source language 10, which Debian 12's
/// validation layer does not know and reports as invalid SPIR-V.
struct AppInstance {
    entry: ash::Entry,
    raw: ash::Instance,
    debug: (ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT),
    extensions: Vec<&'static CStr>,
}

impl AppInstance {
    fn new(log: &Arc<MessageLog>) -> Result<AppInstance, Box<dyn std::error::Error>> {
        // SAFETY (whole function): the loader is the system's; every create info points at
        // locals alive for the call; the log outlives the instance (it is in an Arc the run
        // holds until after destroy()).
        unsafe {
            let entry = ash::Entry::load()?;
            let flags = wgpu::InstanceFlags::empty();
            let mut extensions = wgpu::hal::vulkan::Instance::desired_extensions(
                &entry,
                vk::API_VERSION_1_3,
                flags,
            )?;
            extensions.push(ash::ext::debug_utils::NAME);
            let names: Vec<_> = extensions.iter().map(|e| e.as_ptr()).collect();
            let layers = [c"VK_LAYER_KHRONOS_validation".as_ptr()];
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
                    .user_data(Arc::as_ptr(log) as *mut c_void)
            };
            let mut messenger = messenger_info();
            let app = vk::ApplicationInfo::default().api_version(vk::API_VERSION_1_3);
            let info = vk::InstanceCreateInfo::default()
                .application_info(&app)
                .enabled_layer_names(&layers)
                .enabled_extension_names(&names)
                .push_next(&mut features)
                .push_next(&mut messenger);
            let raw = entry.create_instance(&info, None)?;
            let loader = ash::ext::debug_utils::Instance::new(&entry, &raw);
            let handle = loader.create_debug_utils_messenger(&messenger_info(), None)?;
            Ok(AppInstance {
                entry,
                raw,
                debug: (loader, handle),
                extensions,
            })
        }
    }

    /// A wgpu instance on it; the application keeps ownership of the Vulkan instance.
    fn wgpu(&self) -> Result<wgpu::Instance, Box<dyn std::error::Error>> {
        // SAFETY: the instance was created from `entry` with Vulkan 1.3 and every extension
        // wgpu desires for these flags; it outlives the wgpu instance (destroy() runs after
        // every wgpu object is dropped), which the empty drop callback leaves alone.
        let hal = unsafe {
            wgpu::hal::vulkan::Instance::from_raw(
                self.entry.clone(),
                self.raw.clone(),
                vk::API_VERSION_1_3,
                0,
                None,
                self.extensions.clone(),
                wgpu::InstanceFlags::empty(),
                Default::default(),
                false,
                Some(Box::new(|| {})),
            )?
        };
        // SAFETY: a hal instance of the Vulkan backend.
        Ok(unsafe { wgpu::Instance::from_hal::<wgpu::hal::api::Vulkan>(hal) })
    }

    fn destroy(self) {
        // SAFETY: every object made from the instance is gone; the messenger goes first.
        unsafe {
            self.debug
                .0
                .destroy_debug_utils_messenger(self.debug.1, None);
            self.raw.destroy_instance(None);
        }
    }
}

// GLSL rather than WGSL: naga marks SPIR-V made from WGSL with source language 10, which
// the validation layer of Debian 12 does not know yet and reports as invalid SPIR-V.
const SHADER: &str = r#"#version 450
layout(set = 0, binding = 0) uniform Camera { mat4 view_projection; } camera;
layout(location = 0) in vec3 position;
void main() {
    gl_Position = camera.view_projection * vec4(position, 1.0);
}
"#;

/// Renders the boxes' depth with wgpu at `width` x `height`, then gtao with vkao.
/// Renders the depth once and records `frames` frames of gtao from it, each with the next
/// frame index; with more than one, temporal accumulation averages them (the camera is still,
/// so `previous_from_current` is the identity). Up to `in_flight` frames run at once. The
/// context takes the options `options` makes on wgpu's device (a pipeline cache, a memory
/// hook: `HostOptions::default()` for none).
pub fn run(
    width: u32,
    height: u32,
    frames: u32,
    in_flight: u32,
    options: impl FnOnce(&wgpu::Device) -> HostOptions,
) -> Result<HeadlessRun, Box<dyn std::error::Error>> {
    let log = Arc::new(MessageLog::default());
    let app_instance = AppInstance::new(&log)?;
    let instance = app_instance.wgpu()?;
    let adapter = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::VULKAN))
        .into_iter()
        .next()
        .ok_or("no Vulkan adapter")?;
    let (device, queue) =
        wgpu_interop::request_device(&adapter, &wgpu::DeviceDescriptor::default())?;

    let scene = Scene::builtin("boxes")?;
    let view = scene.default_view;
    let settings = FrameSettings::new(width, height, view.camera, view.projection);
    let size = wgpu::Extent3d {
        width,
        height,
        depth_or_array_layers: 1,
    };

    // The application's own depth pass.
    let positions = scene.mesh.positions_relative_to(view.camera.eye);
    let indices: Vec<u32> = scene.mesh.triangles.iter().flatten().copied().collect();
    let buffer = |contents: &[u8], usage| {
        let b = device.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: contents.len() as u64,
            usage: usage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        queue.write_buffer(&b, 0, contents);
        b
    };
    let vertices = buffer(bytemuck::cast_slice(&positions), wgpu::BufferUsages::VERTEX);
    let index_buffer = buffer(bytemuck::cast_slice(&indices), wgpu::BufferUsages::INDEX);
    let view_projection = (settings.render_matrix() * view.camera.view_rotation()).as_mat4();
    let camera = buffer(
        bytemuck::cast_slice(&view_projection.to_cols_array()),
        wgpu::BufferUsages::UNIFORM,
    );
    let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: None,
        source: wgpu::ShaderSource::Glsl {
            shader: SHADER.into(),
            stage: wgpu::naga::ShaderStage::Vertex,
            defines: &[],
        },
    });
    let depth_format = wgpu::TextureFormat::Depth32Float;
    let greater = view.projection.depth_test_greater();
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: None,
        layout: None,
        vertex: wgpu::VertexState {
            module: &shader,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: 12,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3],
            })],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format: depth_format,
            depth_write_enabled: Some(true),
            depth_compare: Some(if greater {
                wgpu::CompareFunction::Greater
            } else {
                wgpu::CompareFunction::Less
            }),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: None,
        multiview_mask: None,
        cache: None,
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: camera.as_entire_binding(),
        }],
    });
    let texture = |label, format, usage| {
        device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
    };
    let depth = texture(
        "depth",
        depth_format,
        wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC,
    );
    let depth_view = depth.create_view(&wgpu::TextureViewDescriptor {
        aspect: wgpu::TextureAspect::DepthOnly,
        ..Default::default()
    });
    // vkao's output: a storage texture wgpu initialises once (else it would clear vkao's AO
    // away before its first use).
    let ao_format = wgpu::TextureFormat::R32Float;
    let ao_texture = texture(
        "ao",
        ao_format,
        wgpu::TextureUsages::STORAGE_BINDING
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::COPY_DST,
    );
    let ao_view = ao_texture.create_view(&Default::default());
    let pixels = (width * height) as usize;
    let ones: Vec<f32> = vec![1.0; pixels];
    let layout = wgpu::TexelCopyBufferLayout {
        offset: 0,
        bytes_per_row: Some(width * 4),
        rows_per_image: Some(height),
    };
    queue.write_texture(
        ao_texture.as_image_copy(),
        bytemuck::cast_slice(&ones),
        layout,
        size,
    );

    // Rows of a copy out are aligned to 256 bytes.
    let row_bytes = (width * 4).div_ceil(256) * 256;
    let readback = |label| {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: u64::from(row_bytes * height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        })
    };
    let (depth_readback, ao_readback) = (readback("depth readback"), readback("ao readback"));
    let copy_out = |encoder: &mut wgpu::CommandEncoder, texture: &wgpu::Texture, buffer, aspect| {
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                aspect,
                ..texture.as_image_copy()
            },
            wgpu::TexelCopyBufferInfo {
                buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row_bytes),
                    rows_per_image: Some(height),
                },
            },
            size,
        );
    };

    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("depth"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(view.projection.depth_mapping().background),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.set_index_buffer(index_buffer.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..indices.len() as u32, 0, 0..1);
    }
    copy_out(
        &mut encoder,
        &depth,
        &depth_readback,
        wgpu::TextureAspect::DepthOnly,
    );
    queue.submit([encoder.finish()]);

    // vkao, on wgpu's queue, from the states wgpu left the textures in.
    // SAFETY: the device is on the Vulkan backend and outlives the context (dropped first
    // below); the views are views of their textures, alive until the end.
    let ctx = unsafe { wgpu_interop::context_with(&device, options(&device))? };
    let (depth_image, ao_image) = unsafe {
        (
            wgpu_interop::host_image(&depth, &depth_view)?,
            wgpu_interop::host_image(&ao_texture, &ao_view)?,
        )
    };
    let config = EngineConfig {
        view: None,
        settings: AoSettings {
            methods: vec![Method::Gtao],
            radius: view.radius,
            temporal_frames: if frames > 1 { frames } else { 0 },
            ..AoSettings::default()
        },
        output: OutputWrite::Store,
        normals: None,
        motion_vectors: None,
        bent_normals: None,
        frames_in_flight: in_flight,
        views: 1,
    };
    // What the object will allocate, asked before creating it.
    let needs = EngineAo::memory_needed(&ctx, &config, &depth_image);
    let (needed, memory_images) = (needs.device_bytes, needs.images.len());
    let prepared_settings = config.settings.clone();
    // SAFETY: the images are wgpu's, alive until after the EngineAo is dropped.
    let ao = unsafe { EngineAo::new(&ctx, config, depth_image, &[ao_image])? };
    let allocated = ctx.allocated_bytes();
    let mut ao = WgpuAo::new(&ctx, ao)?;
    // At load time: every pipeline these settings need, so that no frame compiles.
    ao.engine().prepare(&[prepared_settings])?;
    let prepared = ctx.pipelines_created();
    let written = state_after(WgpuUse::CopyDst, ao_format);
    let mut input = FrameInput {
        projection: settings.render_matrix().as_mat4(),
        // wgpu's clip space is Vulkan's: depth from 0 to 1.
        clip_depth: vkao::view::ClipDepth::ZeroToOne,
        jitter: [0.0; 2],
        extent: None,
        frame_index: 0,
        // wgpu's last use of the depth was the copy out.
        depth_state: state_after(WgpuUse::CopySrc, depth_format),
        // ...and of the output its write_texture: vkao leaves it as wgpu believes it is.
        output_state: written,
        output_final: written,
        previous_from_current: glam::Mat4::IDENTITY,
        motion_vectors: None,
        normals: None,
    };
    for index in 0..frames {
        input.frame_index = index;
        // SAFETY: nothing else submits to the queue meanwhile; the states are wgpu's (vkao
        // leaves the depth as it found it, and the output as `output_final` says).
        unsafe { ao.record(&queue, &input)? };
    }

    let mut encoder = device.create_command_encoder(&Default::default());
    copy_out(
        &mut encoder,
        &ao_texture,
        &ao_readback,
        wgpu::TextureAspect::All,
    );
    queue.submit([encoder.finish()]);
    let read = |buffer: &wgpu::Buffer| -> Result<Vec<f32>, Box<dyn std::error::Error>> {
        let slice = buffer.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        device.poll(wgpu::PollType::wait_indefinitely())?;
        let bytes = slice.get_mapped_range()?;
        let values = bytes
            .chunks(row_bytes as usize)
            .flat_map(|row| bytemuck::cast_slice::<u8, f32>(&row[..width as usize * 4]).to_vec())
            .collect();
        drop(bytes);
        buffer.unmap();
        Ok(values)
    };
    let (depth_values, ao_values) = (read(&depth_readback)?, read(&ao_readback)?);
    ao.wait()?;
    let pipelines = (prepared, ctx.pipelines_created());
    let passes = ao
        .engine()
        .last_timings()
        .map(|t| {
            t.passes
                .iter()
                .map(|p| (p.pass.to_string(), p.ms))
                .collect()
        })
        .unwrap_or_default();
    drop(ao);
    drop(ctx);
    drop((
        pipeline, bind_group, shader, depth_view, depth, ao_view, ao_texture,
    ));
    drop((vertices, index_buffer, camera, depth_readback, ao_readback));
    drop((queue, device, adapter, instance));
    app_instance.destroy();
    let validation = log.lock().unwrap().clone();
    Ok(HeadlessRun {
        settings,
        radius: view.radius,
        depth: depth_values,
        ao: ao_values,
        validation,
        passes,
        memory: (needed, allocated),
        memory_images,
        pipelines,
    })
}

#[allow(dead_code)] // The test includes this file for `run`.
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let result = run(320, 180, 1, 1, |_| HostOptions::default())?;
    let mean = result.ao.iter().map(|&k| f64::from(k)).sum::<f64>() / result.ao.len() as f64;
    println!(
        "gtao from wgpu's depth: mean k_A {mean:.4} over {} pixels",
        result.ao.len()
    );
    for (pass, ms) in &result.passes {
        println!("  {pass}: {ms:.3} ms");
    }
    let ((needed, allocated), (prepared, after)) = (result.memory, result.pipelines);
    println!("device memory: {needed} bytes asked before creation, {allocated} allocated");
    println!(
        "pipelines: {prepared} after prepare, {} more in the frames",
        after - prepared
    );
    println!("validation: {} messages", result.validation.len());
    for message in &result.validation {
        println!("  {message}");
    }
    if result.validation.is_empty() {
        Ok(())
    } else {
        Err("the validation layer reported messages".into())
    }
}
