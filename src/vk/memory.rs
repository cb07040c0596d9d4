//! Buffers and images backed by gpu-allocator (or an engine's memory hook), freed when
//! dropped.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;

use super::barrier::{Access, BarrierTracker, ResourceId};
use super::context::Context;
use super::memory_hook::HookedMemory;
use crate::error::{Error, Result};

/// Where a resource's memory came from.
#[derive(Debug)]
enum Backing {
    /// vkao's allocator.
    Allocator(Allocation),
    /// The engine's hook ([`super::memory_hook`]).
    Hooked(HookedMemory),
}

impl Backing {
    fn memory(&self) -> vk::DeviceMemory {
        match self {
            // SAFETY: the allocation is alive (it is freed only with its Backing).
            Backing::Allocator(a) => unsafe { a.memory() },
            Backing::Hooked(m) => m.memory,
        }
    }

    fn offset(&self) -> vk::DeviceSize {
        match self {
            Backing::Allocator(a) => a.offset(),
            Backing::Hooked(m) => m.offset,
        }
    }
}

/// Memory for one resource: the engine's hook for device-local memory when the context has
/// one (checked: a memory object, aligned, large enough), else vkao's allocator.
fn allocate(
    ctx: &Context,
    name: &str,
    requirements: vk::MemoryRequirements,
    location: MemoryLocation,
    linear: bool,
) -> Result<Backing> {
    if let (MemoryLocation::GpuOnly, Some(hook)) = (location, &ctx.memory_hook) {
        let refused = |message: String| Error::Allocation {
            what: name.into(),
            message,
        };
        // Buffers and images may share a block: each piece on pages of its own.
        let granularity = ctx.info().buffer_image_granularity.max(1);
        let alignment = requirements.alignment.max(granularity);
        let asked = vk::MemoryRequirements {
            alignment,
            size: requirements.size.div_ceil(granularity) * granularity,
            ..requirements
        };
        let _one_at_a_time = ctx
            .hook_lock
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        let memory = hook.0.allocate(name, asked).map_err(refused)?;
        let fits = memory.memory != vk::DeviceMemory::null()
            && memory.offset % alignment == 0
            && memory.size >= asked.size
            && memory.memory_type_index < 32
            && requirements.memory_type_bits & (1 << memory.memory_type_index) != 0
            && ctx.is_device_local_type(memory.memory_type_index);
        if !fits {
            hook.0.free(memory);
            return Err(refused(format!(
                "the memory hook gave {memory:?} for {} bytes aligned to {alignment} in \
                 types {:#b}: not a memory object, not aligned, too small, or not a \
                 device-local type the resource may use",
                asked.size, requirements.memory_type_bits
            )));
        }
        return Ok(Backing::Hooked(memory));
    }
    allocate_own(ctx, name, requirements, location, linear).map(Backing::Allocator)
}

fn allocate_own(
    ctx: &Context,
    name: &str,
    requirements: vk::MemoryRequirements,
    location: MemoryLocation,
    linear: bool,
) -> Result<Allocation> {
    let mut allocator = ctx.allocator.lock().map_err(|_| Error::Allocation {
        what: name.into(),
        message: "allocator lock poisoned".into(),
    })?;
    allocator
        .allocate(&AllocationCreateDesc {
            name,
            requirements,
            location,
            linear,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        })
        .map_err(|e| Error::Allocation {
            what: name.into(),
            message: e.to_string(),
        })
}

fn free(ctx: &Context, backing: Backing) {
    match backing {
        Backing::Allocator(allocation) => {
            if let Ok(mut allocator) = ctx.allocator.lock() {
                // A failed free leaks device memory that the device's destruction reclaims.
                let _ = allocator.free(allocation);
            }
        }
        Backing::Hooked(memory) => {
            if let Some(hook) = &ctx.memory_hook {
                let _one_at_a_time = ctx
                    .hook_lock
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner);
                hook.0.free(memory);
            }
        }
    }
}

/// A buffer with its own allocation.
pub struct Buffer {
    ctx: Arc<Context>,
    /// The Vulkan handle.
    pub raw: vk::Buffer,
    /// Size in bytes as asked for (the Vulkan buffer is at least 1 byte).
    pub size: vk::DeviceSize,
    allocation: Option<Backing>,
}

impl Buffer {
    /// Creates a buffer. `location` picks device-local or host-visible memory.
    pub fn new(
        ctx: &Arc<Context>,
        name: &str,
        size: vk::DeviceSize,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Buffer> {
        let info = vk::BufferCreateInfo::default()
            .size(size.max(1))
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: valid create info on a live device.
        let raw = unsafe { ctx.device.create_buffer(&info, None) }
            .map_err(Error::vk("vkCreateBuffer"))?;
        // SAFETY: `raw` was just created on this device.
        let requirements = unsafe { ctx.device.get_buffer_memory_requirements(raw) };
        let mut buffer = Buffer {
            ctx: ctx.clone(),
            raw,
            size,
            allocation: None,
        };
        let allocation = allocate(ctx, name, requirements, location, true)?;
        let (memory, offset) = (allocation.memory(), allocation.offset());
        // Held before binding, so that Drop frees it if the bind fails.
        buffer.allocation = Some(allocation);
        // SAFETY: the allocation satisfies the buffer's requirements and is not bound elsewhere.
        unsafe { ctx.device.bind_buffer_memory(raw, memory, offset) }
            .map_err(Error::vk("vkBindBufferMemory"))?;
        ctx.name_object(raw, name);
        Ok(buffer)
    }

    /// A host-visible buffer filled with `data`.
    pub fn with_data<T: bytemuck::Pod>(
        ctx: &Arc<Context>,
        name: &str,
        data: &[T],
        usage: vk::BufferUsageFlags,
    ) -> Result<Buffer> {
        let size = std::mem::size_of_val(data) as vk::DeviceSize;
        let mut buffer = Buffer::new(ctx, name, size, usage, MemoryLocation::CpuToGpu)?;
        let mapped = buffer.mapped_mut()?;
        let bytes: &[u8] = bytemuck::cast_slice(data);
        mapped[..bytes.len()].copy_from_slice(bytes);
        Ok(buffer)
    }

    /// The mapped bytes of a host-visible buffer (read after the GPU work completed).
    pub fn mapped(&self) -> Result<&[u8]> {
        self.allocation
            .as_ref()
            .and_then(|a| match a {
                Backing::Allocator(a) => a.mapped_slice(),
                Backing::Hooked(_) => None,
            })
            .map(|s| &s[..self.size as usize])
            .ok_or_else(|| Error::Invariant("buffer is not host-visible".into()))
    }

    fn mapped_mut(&mut self) -> Result<&mut [u8]> {
        let size = self.size as usize;
        self.allocation
            .as_mut()
            .and_then(|a| match a {
                Backing::Allocator(a) => a.mapped_slice_mut(),
                Backing::Hooked(_) => None,
            })
            .map(|s| &mut s[..size])
            .ok_or_else(|| Error::Invariant("buffer is not host-visible".into()))
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // SAFETY: the owner guarantees the GPU no longer uses the buffer (work is waited on
        // before resources are dropped); the handle was created on this device.
        unsafe { self.ctx.device.destroy_buffer(self.raw, None) };
        if let Some(allocation) = self.allocation.take() {
            free(&self.ctx, allocation);
        }
    }
}

/// A view of a whole [`Buffer`] as texels of one format, for a uniform texel buffer.
pub struct TexelView {
    ctx: Arc<Context>,
    /// The Vulkan handle.
    pub raw: vk::BufferView,
}

impl TexelView {
    /// A view of all of `buffer` (made with `UNIFORM_TEXEL_BUFFER` usage) as `format`
    /// texels.
    pub fn new(ctx: &Arc<Context>, buffer: &Buffer, format: vk::Format) -> Result<TexelView> {
        let info = vk::BufferViewCreateInfo::default()
            .buffer(buffer.raw)
            .format(format)
            .offset(0)
            .range(vk::WHOLE_SIZE);
        // SAFETY: a valid create info for a live buffer of this device.
        let raw = unsafe { ctx.device.create_buffer_view(&info, None) }
            .map_err(Error::vk("vkCreateBufferView"))?;
        Ok(TexelView {
            ctx: ctx.clone(),
            raw,
        })
    }
}

impl Drop for TexelView {
    fn drop(&mut self) {
        // SAFETY: the owner guarantees the GPU no longer uses the view; it was created on
        // this device.
        unsafe { self.ctx.device.destroy_buffer_view(self.raw, None) };
    }
}

/// What an image is for.
#[derive(Debug, Clone, Copy)]
pub struct ImageDesc {
    /// Size in pixels.
    pub extent: vk::Extent2D,
    /// Texel format of the image and its view.
    pub format: vk::Format,
    /// How passes use it (attachment, storage, sampled, transfer).
    pub usage: vk::ImageUsageFlags,
    /// Color or depth aspect, for the view, barriers and copies.
    pub aspect: vk::ImageAspectFlags,
}

/// A 2D image with one mip level, its view, and its own allocation.
pub struct Image {
    ctx: Arc<Context>,
    /// The Vulkan handle.
    pub raw: vk::Image,
    /// A 2D view of the whole image.
    pub view: vk::ImageView,
    /// What it was created as.
    pub desc: ImageDesc,
    allocation: Option<Backing>,
}

impl Image {
    /// Creates an optimally tiled image in device-local memory, and its view. `name` labels
    /// the allocation.
    pub fn new(ctx: &Arc<Context>, name: &str, desc: ImageDesc) -> Result<Image> {
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(desc.format)
            .extent(vk::Extent3D {
                width: desc.extent.width,
                height: desc.extent.height,
                depth: 1,
            })
            .mip_levels(1)
            .array_layers(1)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: valid create info on a live device.
        let raw =
            unsafe { ctx.device.create_image(&info, None) }.map_err(Error::vk("vkCreateImage"))?;
        let mut image = Image {
            ctx: ctx.clone(),
            raw,
            view: vk::ImageView::null(),
            desc,
            allocation: None,
        };
        // SAFETY: `raw` was just created on this device.
        let requirements = unsafe { ctx.device.get_image_memory_requirements(raw) };
        let allocation = allocate(ctx, name, requirements, MemoryLocation::GpuOnly, false)?;
        let (memory, offset) = (allocation.memory(), allocation.offset());
        // Held before binding, so that Drop frees it if the bind fails.
        image.allocation = Some(allocation);
        // SAFETY: the allocation satisfies the image's requirements and is not bound elsewhere.
        unsafe { ctx.device.bind_image_memory(raw, memory, offset) }
            .map_err(Error::vk("vkBindImageMemory"))?;
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(desc.format)
            .subresource_range(subresource_range(desc.aspect));
        // SAFETY: the image is bound to memory and the view matches its format and aspect.
        image.view = unsafe { ctx.device.create_image_view(&view_info, None) }
            .map_err(Error::vk("vkCreateImageView"))?;
        ctx.name_object(raw, name);
        ctx.name_object(image.view, name);
        Ok(image)
    }
}

impl Image {
    /// Starts tracking this image, whose last access was `current`.
    pub fn track(&self, tracker: &mut BarrierTracker, name: &str, current: Access) -> ResourceId {
        tracker.track_image(name, self.raw, self.desc.aspect, current)
    }

    /// The whole image as a rectangle.
    pub fn rect(&self) -> vk::Rect2D {
        vk::Rect2D {
            offset: vk::Offset2D::default(),
            extent: self.desc.extent,
        }
    }

    /// A copy of a rectangle of the image to or from a tightly packed buffer.
    pub fn copy_region(&self, rect: vk::Rect2D) -> vk::BufferImageCopy {
        vk::BufferImageCopy::default()
            .image_subresource(vk::ImageSubresourceLayers {
                aspect_mask: self.desc.aspect,
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            })
            .image_offset(vk::Offset3D {
                x: rect.offset.x,
                y: rect.offset.y,
                z: 0,
            })
            .image_extent(vk::Extent3D {
                width: rect.extent.width,
                height: rect.extent.height,
                depth: 1,
            })
    }
}

/// The whole of a one-level, one-layer image.
pub fn subresource_range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: aspect,
        base_mip_level: 0,
        level_count: 1,
        base_array_layer: 0,
        layer_count: 1,
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        // SAFETY: as for Buffer: the GPU is done with the image; handles belong to this device.
        unsafe {
            if self.view != vk::ImageView::null() {
                self.ctx.device.destroy_image_view(self.view, None);
            }
            self.ctx.device.destroy_image(self.raw, None);
        }
        if let Some(allocation) = self.allocation.take() {
            free(&self.ctx, allocation);
        }
    }
}
