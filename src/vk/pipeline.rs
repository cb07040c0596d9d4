//! Shader modules, compute kernels (pipeline, layout and descriptor set in one), and the
//! descriptor helpers they share.

use std::io::Cursor;
use std::sync::Arc;

use ash::vk;

use super::context::Context;
use super::shared_pipeline::{PipelineKey, SharedPipeline};
use super::spirv::push_constant_bytes;
use crate::error::{Error, Result};

/// A shader module, destroyed once the pipeline that uses it exists.
pub struct ShaderModule {
    ctx: Arc<Context>,
    /// The Vulkan handle.
    pub raw: vk::ShaderModule,
    /// The module's SPIR-V words.
    pub words: Vec<u32>,
}

impl ShaderModule {
    /// A module from SPIR-V bytes (a whole number of 32-bit words).
    pub fn new(ctx: &Arc<Context>, spirv: &[u8]) -> Result<ShaderModule> {
        let words = ash::util::read_spv(&mut Cursor::new(spirv))
            .map_err(|e| Error::Invariant(format!("embedded SPIR-V is malformed: {e}")))?;
        let info = vk::ShaderModuleCreateInfo::default().code(&words);
        // SAFETY: the words are SPIR-V that shaderc produced for Vulkan 1.3.
        let raw = unsafe { ctx.device.create_shader_module(&info, None) }
            .map_err(Error::vk("vkCreateShaderModule"))?;
        Ok(ShaderModule {
            ctx: ctx.clone(),
            raw,
            words,
        })
    }
}

impl Drop for ShaderModule {
    fn drop(&mut self) {
        // SAFETY: pipelines do not reference a module after their creation.
        unsafe { self.ctx.device.destroy_shader_module(self.raw, None) };
    }
}

/// One descriptor a kernel binds, by binding number.
#[derive(Debug, Clone, Copy)]
pub enum Binding {
    /// A combined image sampler read with `texelFetch` (the sampler is never filtered).
    SampledImage,
    /// A storage image, read or written with `imageLoad` / `imageStore`.
    StorageImage,
    /// A storage buffer (std430), read or written as an array.
    StorageBuffer,
    /// A uniform texel buffer, read with `texelFetch` from a `samplerBuffer`.
    TexelBuffer,
}

impl Binding {
    fn descriptor_type(self) -> vk::DescriptorType {
        match self {
            Binding::SampledImage => vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            Binding::StorageImage => vk::DescriptorType::STORAGE_IMAGE,
            Binding::StorageBuffer => vk::DescriptorType::STORAGE_BUFFER,
            Binding::TexelBuffer => vk::DescriptorType::UNIFORM_TEXEL_BUFFER,
        }
    }
}

/// What one binding points at.
#[derive(Debug, Clone, Copy)]
pub enum Bound {
    /// An image view (for the image bindings).
    Image(vk::ImageView),
    /// A whole buffer (for [`Binding::StorageBuffer`]).
    Buffer(vk::Buffer),
    /// A buffer view (for [`Binding::TexelBuffer`]).
    TexelBuffer(vk::BufferView),
}

/// Specialization constants of one shader stage: `(constant_id, 32-bit value)` each (a bool
/// as 0 or 1, a float as its bits).
pub struct Specialization {
    entries: Vec<vk::SpecializationMapEntry>,
    data: Vec<u8>,
}

impl Specialization {
    /// The map and data of `constants`.
    pub fn new(constants: &[(u32, u32)]) -> Specialization {
        let entries = constants
            .iter()
            .enumerate()
            .map(|(i, &(id, _))| vk::SpecializationMapEntry {
                constant_id: id,
                offset: i as u32 * 4,
                size: 4,
            })
            .collect();
        let data = constants
            .iter()
            .flat_map(|&(_, v)| v.to_ne_bytes())
            .collect();
        Specialization { entries, data }
    }

    /// The info a stage create info points at (borrowing `self`).
    pub fn info(&self) -> vk::SpecializationInfo<'_> {
        vk::SpecializationInfo::default()
            .map_entries(&self.entries)
            .data(&self.data)
    }
}

/// A compute pipeline with its own descriptor set (one set, updated when inputs change) and
/// push constants of type `P`.
pub struct ComputeKernel {
    /// The pipeline and its layouts, shared with every kernel of the context built from the
    /// same code, bindings and constants. Declared before `ctx`, so dropped before it: the
    /// last kernel may hold the last `Arc<Context>`, and a pipeline must go before its
    /// device.
    shared: Arc<SharedPipeline>,
    ctx: Arc<Context>,
    pool: vk::DescriptorPool,
    set: vk::DescriptorSet,
    sampler: vk::Sampler,
    bindings: Vec<Binding>,
    push_constant_size: u32,
}

impl ComputeKernel {
    /// Creates the kernel from SPIR-V. `bindings[i]` is binding `i` of set 0;
    /// `specialization` holds `(constant id, 32-bit value)` pairs (the ids of
    /// [`crate::shader_constants`]).
    pub fn new(
        ctx: &Arc<Context>,
        spirv: &[u8],
        bindings: &[Binding],
        push_constant_size: u32,
        specialization: &[(u32, u32)],
    ) -> Result<ComputeKernel> {
        let device = &ctx.device;
        let types: Vec<vk::DescriptorType> = bindings.iter().map(|b| b.descriptor_type()).collect();
        let key = PipelineKey::new(spirv, types, push_constant_size, specialization);
        let shared = ctx.pipelines.get_or_build(key, || {
            build_pipeline(ctx, spirv, bindings, push_constant_size, specialization)
        })?;
        let mut kernel = ComputeKernel {
            shared,
            ctx: ctx.clone(),
            pool: vk::DescriptorPool::null(),
            set: vk::DescriptorSet::null(),
            sampler: vk::Sampler::null(),
            bindings: bindings.to_vec(),
            push_constant_size,
        };
        let mut sizes: Vec<vk::DescriptorPoolSize> = Vec::new();
        for b in bindings {
            sizes.push(vk::DescriptorPoolSize {
                ty: b.descriptor_type(),
                descriptor_count: 1,
            });
        }
        let pool_info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(1)
            .pool_sizes(&sizes);
        // Every block below: valid create infos on a live device; every handle created is
        // stored in `kernel` at once, so Drop destroys it on any error.
        // SAFETY: as just said.
        kernel.pool = unsafe { device.create_descriptor_pool(&pool_info, None) }
            .map_err(Error::vk("vkCreateDescriptorPool"))?;
        let set_layouts = [kernel.shared.set_layout];
        let alloc_info = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(kernel.pool)
            .set_layouts(&set_layouts);
        // SAFETY: as above.
        kernel.set = unsafe { device.allocate_descriptor_sets(&alloc_info) }
            .map_err(Error::vk("vkAllocateDescriptorSets"))?[0];
        if bindings.iter().any(|b| matches!(b, Binding::SampledImage)) {
            // Depth is point-sampled: filtering across a silhouette would invent geometry.
            let sampler_info = vk::SamplerCreateInfo::default()
                .mag_filter(vk::Filter::NEAREST)
                .min_filter(vk::Filter::NEAREST)
                .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
                .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
                .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
                .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE);
            // SAFETY: as above.
            kernel.sampler = unsafe { device.create_sampler(&sampler_info, None) }
                .map_err(Error::vk("vkCreateSampler"))?;
        }
        Ok(kernel)
    }

    /// The layout sampled images are read in: the barrier tracker's for
    /// [`Access::ComputeSampledRead`](super::Access::ComputeSampledRead) on this device.
    fn sampled_layout(&self) -> vk::ImageLayout {
        super::Access::ComputeSampledRead.layout_on(self.ctx.synchronization2())
    }

    /// Points binding `i` at `views[i]` (in the layout its [`Binding`] implies).
    ///
    /// # Safety
    /// The kernel's descriptor set is not in use by pending GPU work, and the views are alive
    /// for as long as work using them is recorded.
    pub unsafe fn bind_images(&self, views: &[vk::ImageView]) {
        let bound: Vec<Bound> = views.iter().map(|&v| Bound::Image(v)).collect();
        // SAFETY: per the function's contract.
        unsafe { self.bind(&bound) };
    }

    /// Points binding `i` at `resources[i]` (an image in the layout its [`Binding`] implies,
    /// a whole buffer, or a buffer's texel view).
    ///
    /// # Safety
    /// As [`Self::bind_images`]; each resource is of its binding's kind.
    pub unsafe fn bind(&self, resources: &[Bound]) {
        let image_info = |binding: &Binding, view| {
            let (layout, sampler) = match binding {
                Binding::SampledImage => (self.sampled_layout(), self.sampler),
                _ => (vk::ImageLayout::GENERAL, vk::Sampler::null()),
            };
            [vk::DescriptorImageInfo {
                sampler,
                image_view: view,
                image_layout: layout,
            }]
        };
        // The descriptor of each resource, kept alive until the update below reads it.
        enum Info {
            Image([vk::DescriptorImageInfo; 1]),
            Buffer([vk::DescriptorBufferInfo; 1]),
            TexelBuffer([vk::BufferView; 1]),
        }
        let infos: Vec<Info> = self
            .bindings
            .iter()
            .zip(resources)
            .map(|(binding, resource)| match *resource {
                Bound::Image(view) => Info::Image(image_info(binding, view)),
                Bound::Buffer(buffer) => Info::Buffer([vk::DescriptorBufferInfo {
                    buffer,
                    offset: 0,
                    range: vk::WHOLE_SIZE,
                }]),
                Bound::TexelBuffer(view) => Info::TexelBuffer([view]),
            })
            .collect();
        let writes: Vec<_> = self
            .bindings
            .iter()
            .zip(&infos)
            .enumerate()
            .map(|(i, (binding, info))| {
                let write = vk::WriteDescriptorSet::default()
                    .dst_set(self.set)
                    .dst_binding(i as u32)
                    .descriptor_type(binding.descriptor_type());
                match info {
                    Info::Image(image) => write.image_info(image),
                    Info::Buffer(buffer) => write.buffer_info(buffer),
                    Info::TexelBuffer(view) => write.texel_buffer_view(view),
                }
            })
            .collect();
        // SAFETY: per the function's contract.
        unsafe { self.ctx.device.update_descriptor_sets(&writes, &[]) };
    }

    /// Binds the kernel, pushes `constants` and dispatches `groups` workgroups.
    ///
    /// # Safety
    /// `cmd` is recording on this device; the bound images are in the layouts of
    /// [`Self::bind_images`] with barriers recorded; `P` matches the shader's push block.
    pub unsafe fn dispatch<P: bytemuck::Pod>(
        &self,
        cmd: vk::CommandBuffer,
        constants: &P,
        groups: [u32; 3],
    ) -> Result<()> {
        let device = &self.ctx.device;
        if std::mem::size_of::<P>() as u32 != self.push_constant_size {
            return Err(Error::Invariant(format!(
                "{} bytes of push constants for a kernel created with {}",
                std::mem::size_of::<P>(),
                self.push_constant_size
            )));
        }
        // SAFETY: per the function's contract.
        unsafe {
            device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.shared.pipeline);
            device.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::COMPUTE,
                self.shared.layout,
                0,
                &[self.set],
                &[],
            );
            device.cmd_push_constants(
                cmd,
                self.shared.layout,
                vk::ShaderStageFlags::COMPUTE,
                0,
                bytemuck::bytes_of(constants),
            );
            device.cmd_dispatch(cmd, groups[0], groups[1], groups[2]);
        }
        Ok(())
    }
}

/// The set layout, pipeline layout and pipeline of a kernel (see [`ComputeKernel::new`]),
/// created through the context's pipeline cache.
fn build_pipeline(
    ctx: &Arc<Context>,
    spirv: &[u8],
    bindings: &[Binding],
    push_constant_size: u32,
    specialization: &[(u32, u32)],
) -> Result<SharedPipeline> {
    let device = &ctx.device;
    // Every handle created is stored in `shared` at once, so its Drop destroys it on any
    // error.
    let mut shared = SharedPipeline::new(device);
    let layout_bindings: Vec<_> = bindings
        .iter()
        .enumerate()
        .map(|(i, b)| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(i as u32)
                .descriptor_type(b.descriptor_type())
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::COMPUTE)
        })
        .collect();
    let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&layout_bindings);
    // SAFETY: a valid create info on a live device (as every block below).
    shared.set_layout = unsafe { device.create_descriptor_set_layout(&info, None) }
        .map_err(Error::vk("vkCreateDescriptorSetLayout"))?;
    let ranges = [vk::PushConstantRange::default()
        .stage_flags(vk::ShaderStageFlags::COMPUTE)
        .size(push_constant_size)];
    let set_layouts = [shared.set_layout];
    let layout_info = vk::PipelineLayoutCreateInfo::default()
        .set_layouts(&set_layouts)
        .push_constant_ranges(if push_constant_size > 0 { &ranges } else { &[] });
    // SAFETY: as above.
    shared.layout = unsafe { device.create_pipeline_layout(&layout_info, None) }
        .map_err(Error::vk("vkCreatePipelineLayout"))?;
    let module = ShaderModule::new(ctx, spirv)?;
    if let Some(declared) = push_constant_bytes(&module.words) {
        if declared != push_constant_size {
            return Err(Error::Invariant(format!(
                "the kernel's push constants are {push_constant_size} bytes on the host, {declared} in its SPIR-V"
            )));
        }
    }
    let specialization = Specialization::new(specialization);
    let specialization_info = specialization.info();
    let stage = vk::PipelineShaderStageCreateInfo::default()
        .stage(vk::ShaderStageFlags::COMPUTE)
        .module(module.raw)
        .name(c"main")
        .specialization_info(&specialization_info);
    let pipeline_info = vk::ComputePipelineCreateInfo::default()
        .stage(stage)
        .layout(shared.layout);
    let cache = ctx.pipelines.cache();
    // SAFETY: as above; the cache is the host's live one, or null.
    shared.pipeline = unsafe { device.create_compute_pipelines(cache, &[pipeline_info], None) }
        .map_err(|(_, e)| Error::vk("vkCreateComputePipelines")(e))?[0];
    Ok(shared)
}

impl Drop for ComputeKernel {
    fn drop(&mut self) {
        let device = &self.ctx.device;
        // SAFETY: no pending work uses the kernel; null handles are ignored by Vulkan.
        unsafe {
            device.destroy_sampler(self.sampler, None);
            device.destroy_descriptor_pool(self.pool, None);
        }
    }
}

/// Workgroups needed to cover `extent` with groups of `size` x `size` threads.
pub fn group_count(extent: vk::Extent2D, size: u32) -> [u32; 3] {
    [extent.width.div_ceil(size), extent.height.div_ceil(size), 1]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn group_count_covers_sizes_that_are_not_multiples() {
        let e = |width, height| vk::Extent2D { width, height };
        assert_eq!(group_count(e(1, 1), 8), [1, 1, 1]);
        assert_eq!(group_count(e(7, 3), 8), [1, 1, 1]);
        assert_eq!(group_count(e(17, 16), 8), [3, 2, 1]);
        assert_eq!(group_count(e(4096, 1), 8), [512, 1, 1]);
    }
}
