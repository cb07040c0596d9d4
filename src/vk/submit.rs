//! Recording and submitting one batch of work and waiting for it: what the CLI and the tests
//! do as owners of the queue. An engine integrating vkao submits its own command buffers.

use std::sync::Arc;

use ash::vk;

use super::context::Context;
use crate::error::{Error, Result};

/// A command pool with one primary command buffer and a fence.
pub struct Submitter {
    ctx: Arc<Context>,
    queue: vk::Queue,
    pool: vk::CommandPool,
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
}

impl Submitter {
    /// Fails on a host's device: vkao never submits to a host's queue.
    pub fn new(ctx: &Arc<Context>) -> Result<Submitter> {
        let Some(queue) = ctx.queue else {
            return Err(Error::invalid(
                "submitter",
                "this context is on a host's device; vkao never submits to the host's queues",
            ));
        };
        let device = &ctx.device;
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(ctx.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: valid create infos on a live device; handles are kept in `submitter` for Drop.
        let pool = unsafe { device.create_command_pool(&pool_info, None) }
            .map_err(Error::vk("vkCreateCommandPool"))?;
        let mut submitter = Submitter {
            ctx: ctx.clone(),
            queue,
            pool,
            cmd: vk::CommandBuffer::null(),
            fence: vk::Fence::null(),
        };
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: as above.
        submitter.cmd = unsafe { device.allocate_command_buffers(&alloc) }
            .map_err(Error::vk("vkAllocateCommandBuffers"))?[0];
        // SAFETY: as above.
        submitter.fence = unsafe { device.create_fence(&vk::FenceCreateInfo::default(), None) }
            .map_err(Error::vk("vkCreateFence"))?;
        Ok(submitter)
    }

    /// Records with `record`, submits, and waits until the GPU has finished.
    pub fn run(&mut self, record: impl FnOnce(vk::CommandBuffer) -> Result<()>) -> Result<()> {
        let device = &self.ctx.device;
        let begin = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the previous run waited on the fence, so the buffer is not in use.
        unsafe { device.reset_command_buffer(self.cmd, vk::CommandBufferResetFlags::empty()) }
            .map_err(Error::vk("vkResetCommandBuffer"))?;
        // SAFETY: as above.
        unsafe { device.begin_command_buffer(self.cmd, &begin) }
            .map_err(Error::vk("vkBeginCommandBuffer"))?;
        let recorded = record(self.cmd);
        // SAFETY: the buffer is recording; it is ended even when recording failed.
        let ended = unsafe { device.end_command_buffer(self.cmd) };
        recorded?;
        ended.map_err(Error::vk("vkEndCommandBuffer"))?;
        let buffers = [vk::CommandBufferSubmitInfo::default().command_buffer(self.cmd)];
        let submit = vk::SubmitInfo2::default().command_buffer_infos(&buffers);
        let queue = self
            .ctx
            .queue_lock
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        // SAFETY: the buffer is executable, the fence unsignalled; the queue's lock keeps
        // every other thread's submission out meanwhile.
        let submitted = unsafe { device.queue_submit2(self.queue, &[submit], self.fence) };
        drop(queue);
        submitted.map_err(Error::vk("vkQueueSubmit2"))?;
        // SAFETY: the fence belongs to this device and was just submitted.
        unsafe {
            device
                .wait_for_fences(&[self.fence], true, u64::MAX)
                .map_err(Error::vk("vkWaitForFences"))?;
            device
                .reset_fences(&[self.fence])
                .map_err(Error::vk("vkResetFences"))
        }
    }
}

impl Drop for Submitter {
    fn drop(&mut self) {
        // SAFETY: run() always waits for its work, so nothing is pending.
        unsafe {
            self.ctx.device.destroy_fence(self.fence, None);
            self.ctx.device.destroy_command_pool(self.pool, None);
        }
    }
}
