//! vkao inside a wgpu application (feature `wgpu`, wgpu 30 on its Vulkan backend, whose hal
//! uses the same ash as vkao).
//!
//! wgpu keeps its own record of each texture's state and owns its command buffers, so vkao
//! works beside it rather than inside it:
//!
//! 1. [`request_device`] checks that the adapter is Vulkan 1.3 with compute and timestamps
//!    and creates the device. wgpu enables neither `synchronization2` nor `maintenance4`;
//!    vkao needs neither ([`crate::vk::HostOptions`]).
//! 2. [`context`] wraps wgpu's instance, device and queue family in a vkao [`Context`]
//!    ([`context_with`] with the application's pipeline cache or memory hook);
//!    [`host_image`] describes a wgpu texture and view as a [`HostImage`].
//! 3. [`WgpuAo::record`] records the frame into a command buffer of its own and submits it to
//!    wgpu's queue, after everything submitted to that queue before and before everything
//!    after (one queue executes submissions in order, and vkao's barriers wait for the
//!    accesses the states name).
//! 4. The states: wgpu believes each texture is in the layout of its last use in wgpu, and
//!    its next barrier starts from there, so vkao must find each texture and leave it in
//!    exactly that state: [`state_after`] gives it for a use (`depth_state` the depth's last
//!    use, `output_state` and `output_final` both the output's last use in wgpu).
//!
//! wgpu clears a texture it believes uninitialised before its first use, so the output must
//! have been written by wgpu once (a `queue.write_texture`, a clear, a pass) before vkao
//! writes it, or wgpu will clear vkao's AO away. `examples/wgpu_headless.rs` shows the whole
//! flow; `tests/wgpu.rs` runs it on lavapipe with validation on.

use std::sync::Arc;

use ash::vk;
use wgpu::hal::api::Vulkan;

use crate::engine::{EngineAo, FrameInput, HostImage, HostState};
use crate::error::{Error, Result};
use crate::vk::{Context, HostOptions};

/// A texture use in wgpu, for the state wgpu leaves it in ([`state_after`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WgpuUse {
    /// A depth attachment a render pass wrote.
    DepthAttachment,
    /// Sampled in a shader.
    Sampled,
    /// A storage texture.
    Storage,
    /// The source of a copy.
    CopySrc,
    /// The destination of a copy or a `queue.write_texture`.
    CopyDst,
}

/// The state wgpu-hal keeps a texture of `format` in after `last_use` (its
/// `derive_image_layout`), as vkao's [`HostState`].
pub fn state_after(last_use: WgpuUse, format: wgpu::TextureFormat) -> HostState {
    use vk::AccessFlags2 as A;
    use vk::PipelineStageFlags2 as S;
    let depth = format.is_depth_stencil_format();
    let (layout, stage, access) = match last_use {
        WgpuUse::DepthAttachment => (
            vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
            S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS,
            A::DEPTH_STENCIL_ATTACHMENT_READ | A::DEPTH_STENCIL_ATTACHMENT_WRITE,
        ),
        WgpuUse::Sampled if depth => (
            vk::ImageLayout::DEPTH_STENCIL_READ_ONLY_OPTIMAL,
            S::ALL_COMMANDS,
            A::SHADER_SAMPLED_READ,
        ),
        WgpuUse::Sampled => (
            vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            S::ALL_COMMANDS,
            A::SHADER_SAMPLED_READ,
        ),
        WgpuUse::Storage => (
            vk::ImageLayout::GENERAL,
            S::ALL_COMMANDS,
            A::SHADER_STORAGE_READ | A::SHADER_STORAGE_WRITE,
        ),
        WgpuUse::CopySrc => (
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            S::ALL_TRANSFER,
            A::TRANSFER_READ,
        ),
        WgpuUse::CopyDst => (
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            S::ALL_TRANSFER,
            A::TRANSFER_WRITE,
        ),
    };
    HostState {
        layout,
        stage,
        access,
    }
}

/// Creates a device on `adapter` for vkao and the application: checks that the adapter is
/// Vulkan, then requests the device with `descriptor` (no feature needs adding for vkao).
pub fn request_device(
    adapter: &wgpu::Adapter,
    descriptor: &wgpu::DeviceDescriptor,
) -> Result<(wgpu::Device, wgpu::Queue)> {
    let info = adapter.get_info();
    if info.backend != wgpu::Backend::Vulkan {
        return Err(Error::invalid(
            "wgpu adapter",
            format!(
                "{} is on {:?}; vkao needs the Vulkan backend",
                info.name, info.backend
            ),
        ));
    }
    pollster::block_on(adapter.request_device(descriptor)).map_err(|e| {
        Error::invalid(
            "wgpu adapter",
            format!("wgpu could not create the device: {e}"),
        )
    })
}

/// A vkao context on wgpu's Vulkan device (Vulkan 1.3 with compute and timestamps on wgpu's
/// queue family are checked; no synchronization2), with the default [`HostOptions`].
///
/// # Safety
/// `device` lives on the Vulkan backend and outlives the context and everything made from
/// it (vkao never destroys wgpu's objects).
pub unsafe fn context(device: &wgpu::Device) -> Result<Arc<Context>> {
    // SAFETY: the same contract.
    unsafe { context_with(device, HostOptions::default()) }
}

/// [`context`] with the application's options: a pipeline cache of its own to create
/// vkao's pipelines through (made on wgpu's device, [`raw_device`]), a memory hook that
/// takes vkao's memory from the application's allocator, debug labels, block sizes.
/// `synchronization2` is off whatever `options` says: wgpu does not enable the feature.
///
/// # Safety
/// As for [`context`]; and `options`' pipeline cache and hook as [`HostOptions`] says.
pub unsafe fn context_with(device: &wgpu::Device, options: HostOptions) -> Result<Arc<Context>> {
    // SAFETY: per the function's contract; the handles are only read.
    let hal = unsafe { device.as_hal::<Vulkan>() }.ok_or_else(not_vulkan)?;
    let instance = hal.shared_instance().raw_instance();
    let options = HostOptions {
        synchronization2: false,
        ..options
    };
    // SAFETY: wgpu created the device from that physical device and instance, both alive
    // while `device` is (the function's contract).
    unsafe {
        Context::from_host(
            instance,
            hal.raw_device(),
            hal.raw_physical_device(),
            hal.queue_family_index(),
            &options,
        )
    }
}

/// wgpu's Vulkan instance, physical device and device, for what an application makes on
/// them for vkao ([`context_with`]'s pipeline cache, a memory hook's allocations).
///
/// # Safety
/// `device` lives on the Vulkan backend; the handles are valid while it lives.
pub unsafe fn raw_device(
    device: &wgpu::Device,
) -> Result<(ash::Instance, vk::PhysicalDevice, ash::Device)> {
    // SAFETY: per the function's contract; the handles are only cloned.
    let hal = unsafe { device.as_hal::<Vulkan>() }.ok_or_else(not_vulkan)?;
    Ok((
        hal.shared_instance().raw_instance().clone(),
        hal.raw_physical_device(),
        hal.raw_device().clone(),
    ))
}

fn not_vulkan() -> Error {
    Error::invalid(
        "wgpu object",
        "it is not on wgpu's Vulkan backend".to_string(),
    )
}

/// The Vulkan format of a wgpu format vkao takes (depth, linear depth, outputs, normals).
fn vk_format(format: wgpu::TextureFormat) -> Option<vk::Format> {
    use wgpu::TextureFormat as T;
    Some(match format {
        T::Depth16Unorm => vk::Format::D16_UNORM,
        T::Depth32Float => vk::Format::D32_SFLOAT,
        T::R8Unorm => vk::Format::R8_UNORM,
        T::R16Float => vk::Format::R16_SFLOAT,
        T::R32Float => vk::Format::R32_SFLOAT,
        T::Rgba16Float => vk::Format::R16G16B16A16_SFLOAT,
        T::Rgba32Float => vk::Format::R32G32B32A32_SFLOAT,
        T::Rgb10a2Unorm => vk::Format::A2B10G10R10_UNORM_PACK32,
        T::Rg16Snorm => vk::Format::R16G16_SNORM,
        T::Rg16Unorm => vk::Format::R16G16_UNORM,
        _ => return None,
    })
}

/// The Vulkan usage wgpu-hal creates a texture of `usage` and `format` with.
fn vk_usage(usage: wgpu::TextureUsages, format: wgpu::TextureFormat) -> vk::ImageUsageFlags {
    use wgpu::TextureUsages as U;
    let mut flags = vk::ImageUsageFlags::empty();
    for (wgpu_usage, vulkan) in [
        (U::COPY_SRC, vk::ImageUsageFlags::TRANSFER_SRC),
        (U::COPY_DST, vk::ImageUsageFlags::TRANSFER_DST),
        (U::TEXTURE_BINDING, vk::ImageUsageFlags::SAMPLED),
        (U::STORAGE_BINDING, vk::ImageUsageFlags::STORAGE),
    ] {
        if usage.contains(wgpu_usage) {
            flags |= vulkan;
        }
    }
    if usage.contains(U::RENDER_ATTACHMENT) {
        flags |= if format.is_depth_stencil_format() {
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
        } else {
            vk::ImageUsageFlags::COLOR_ATTACHMENT
        };
    }
    flags
}

/// `texture` and `view` as a vkao [`HostImage`]: a 2D texture of one level and layer, the
/// view of the depth aspect alone for a depth texture.
///
/// # Safety
/// `view` is a view of `texture`, both on the Vulkan backend and alive while vkao uses
/// them.
pub unsafe fn host_image(texture: &wgpu::Texture, view: &wgpu::TextureView) -> Result<HostImage> {
    let format = texture.format();
    let vk_format = vk_format(format).ok_or_else(|| {
        Error::invalid(
            "wgpu texture",
            format!("vkao does not take {format:?} textures"),
        )
    })?;
    let size = texture.size();
    // One hal guard at a time: wgpu-core refuses to hold two of its locks at once.
    // SAFETY: per the function's contract; the handles are only read.
    let image = unsafe {
        texture
            .as_hal::<Vulkan>()
            .ok_or_else(not_vulkan)?
            .raw_handle()
    };
    // SAFETY: as above.
    let raw_view = unsafe { view.as_hal::<Vulkan>().ok_or_else(not_vulkan)?.raw_handle() };
    Ok(HostImage {
        image,
        view: raw_view,
        format: vk_format,
        extent: vk::Extent2D {
            width: size.width,
            height: size.height,
        },
        usage: vk_usage(texture.usage(), format),
    })
}

/// An [`EngineAo`] and, for each frame it may have in flight
/// ([`EngineConfig::frames_in_flight`](crate::engine::EngineConfig::frames_in_flight)), a
/// command pool, buffer and fence of its own that it records wgpu frames into.
pub struct WgpuAo {
    ao: EngineAo,
    ctx: Arc<Context>,
    /// Frame f records into `slots[f % len]`.
    slots: Vec<Slot>,
    /// Frames submitted so far.
    submitted: u64,
}

/// One frame in flight's command pool, command buffer and fence.
struct Slot {
    pool: vk::CommandPool,
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
}

impl Slot {
    /// A pool with one command buffer and a signalled fence on `ctx`'s queue family.
    fn new(ctx: &Context) -> Result<Slot> {
        let device = ctx.device();
        let pool_info = vk::CommandPoolCreateInfo::default().queue_family_index(ctx.queue_family());
        // SAFETY: valid create infos on a live device; each handle is destroyed in
        // WgpuAo's Drop, and on an error here the ones made so far are destroyed before
        // returning.
        unsafe {
            let pool = device
                .create_command_pool(&pool_info, None)
                .map_err(Error::vk("vkCreateCommandPool"))?;
            let allocate = vk::CommandBufferAllocateInfo::default()
                .command_pool(pool)
                .command_buffer_count(1);
            let created = device.allocate_command_buffers(&allocate).and_then(|cmds| {
                let signalled =
                    vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED);
                device
                    .create_fence(&signalled, None)
                    .map(|fence| (cmds[0], fence))
            });
            match created {
                Ok((cmd, fence)) => Ok(Slot { pool, cmd, fence }),
                Err(e) => {
                    device.destroy_command_pool(pool, None);
                    Err(Error::vk("vkAllocateCommandBuffers")(e))
                }
            }
        }
    }

    /// Waits for the frame last submitted from this slot.
    fn wait(&self, device: &ash::Device) -> Result<()> {
        // SAFETY: the fence is this slot's own, signalled at creation or by a submission.
        unsafe { device.wait_for_fences(&[self.fence], true, u64::MAX) }
            .map_err(Error::vk("vkWaitForFences"))
    }

    /// Destroys the slot's objects, after its last submission has finished.
    ///
    /// # Safety
    /// Once, with nothing submitted from it pending.
    unsafe fn destroy(&self, device: &ash::Device) {
        // SAFETY: per the function's contract.
        unsafe {
            device.destroy_fence(self.fence, None);
            device.destroy_command_pool(self.pool, None);
        }
    }
}

impl WgpuAo {
    /// Wraps `ao` (made on a [`context`] of wgpu's device) with a command buffer and a fence
    /// of its own on wgpu's queue family for each frame it may have in flight.
    pub fn new(ctx: &Arc<Context>, ao: EngineAo) -> Result<WgpuAo> {
        let mut slots = Vec::new();
        for _ in 0..ao.frames_in_flight() {
            match Slot::new(ctx) {
                Ok(slot) => slots.push(slot),
                Err(e) => {
                    // SAFETY: the slots made so far were never submitted from.
                    slots
                        .iter()
                        .for_each(|s| unsafe { s.destroy(ctx.device()) });
                    return Err(e);
                }
            }
        }
        Ok(WgpuAo {
            ao,
            ctx: ctx.clone(),
            slots,
            submitted: 0,
        })
    }

    /// The engine object, for its settings and timings.
    pub fn engine(&mut self) -> &mut EngineAo {
        &mut self.ao
    }

    /// Records the frame (see [`EngineAo::record`]) into its slot's command buffer and
    /// submits it to wgpu's queue. Waits first for the frame submitted `frames_in_flight`
    /// frames before (with one in flight: the previous frame), so that the command buffer
    /// is free and the engine object's contract holds; never waits for the others.
    ///
    /// # Safety
    /// `queue` is the queue of the device the context was made on; nothing else submits to it
    /// during the call (call it where the application calls `queue.submit`); the textures
    /// given to the [`EngineAo`] are alive and in the states `input` states, as wgpu believes
    /// them ([`state_after`]).
    pub unsafe fn record(&mut self, queue: &wgpu::Queue, input: &FrameInput) -> Result<()> {
        let device = self.ctx.device().clone();
        let slot = &self.slots[(self.submitted % self.slots.len() as u64) as usize];
        slot.wait(&device)?;
        // SAFETY: the handles are the slot's own; after the wait its command buffer is not
        // pending.
        unsafe {
            device
                .reset_command_pool(slot.pool, vk::CommandPoolResetFlags::empty())
                .map_err(Error::vk("vkResetCommandPool"))?;
            let begin = vk::CommandBufferBeginInfo::default()
                .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            device
                .begin_command_buffer(slot.cmd, &begin)
                .map_err(Error::vk("vkBeginCommandBuffer"))?;
            // The frame `frames_in_flight` before has finished (the wait above), and frames
            // go to the one queue in order.
            self.ao.record(slot.cmd, input)?;
            device
                .end_command_buffer(slot.cmd)
                .map_err(Error::vk("vkEndCommandBuffer"))?;
            device
                .reset_fences(&[slot.fence])
                .map_err(Error::vk("vkResetFences"))?;
            let hal_queue = queue.as_hal::<Vulkan>().ok_or_else(not_vulkan)?;
            let raw_queue = hal_queue.as_raw();
            let buffers = [slot.cmd];
            let submit = vk::SubmitInfo::default().command_buffers(&buffers);
            device
                .queue_submit(raw_queue, &[submit], slot.fence)
                .map_err(Error::vk("vkQueueSubmit"))?;
        }
        self.submitted += 1;
        Ok(())
    }

    /// Waits for every frame submitted here, then reads the last one's times
    /// ([`EngineAo::last_timings`]).
    pub fn wait(&mut self) -> Result<()> {
        let device = self.ctx.device();
        for slot in &self.slots {
            slot.wait(device)?;
        }
        // SAFETY: every frame has finished: the waits above.
        unsafe { self.ao.frame_finished() }
    }
}

impl Drop for WgpuAo {
    fn drop(&mut self) {
        let device = self.ctx.device();
        for slot in &self.slots {
            // A failed wait (a lost device) leaves nothing to wait for.
            let _ = slot.wait(device);
            // SAFETY: the slot's last submission was waited for before its objects go.
            unsafe { slot.destroy(device) };
        }
    }
}
