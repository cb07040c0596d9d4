//! The depth prepass: the scene's triangles rasterised into a D32 depth image with dynamic
//! rendering. Standard Z clears to 1 and keeps the smaller depth; reversed Z clears to 0 and
//! keeps the greater. Nothing is culled: AO needs both sides of open geometry.
//!
//! Reads the vertex and index buffers (host-written before submission); its one tracked use
//! ([`DepthPrepass::uses`]) overwrites the depth image as [`Access::DepthAttachmentWrite`].

use std::sync::Arc;

use ash::vk;
use glam::{DVec3, Mat4};

use crate::error::{Error, Result};
use crate::scene::{Mesh, Projection};
use crate::vk::pipeline::ShaderModule;
use crate::vk::recorder::{check, Use};
use crate::vk::{shaders, Access, BarrierTracker, Buffer, Context, Image, ImageDesc, ResourceId};

/// The depth format of the prepass.
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// A depth image the prepass can render into and compute passes can sample, with any
/// `extra_usage` on top.
pub fn create_depth_image(
    ctx: &Arc<Context>,
    extent: vk::Extent2D,
    extra_usage: vk::ImageUsageFlags,
) -> Result<Image> {
    let desc = ImageDesc {
        extent,
        format: DEPTH_FORMAT,
        usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
            | vk::ImageUsageFlags::SAMPLED
            | extra_usage,
        aspect: vk::ImageAspectFlags::DEPTH,
    };
    Image::new(ctx, "depth", desc)
}

/// Push constants of `glsl/prepass.vert`.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PrepassConstants {
    /// View-projection matrix applied to the eye-relative positions, column-major.
    pub view_projection: [[f32; 4]; 4],
}

/// The prepass pipeline and the scene's geometry, uploaded relative to the eye.
pub struct DepthPrepass {
    ctx: Arc<Context>,
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
    vertices: Buffer,
    indices: Buffer,
    index_count: u32,
    clear_depth: f32,
}

impl DepthPrepass {
    /// Uploads `mesh` relative to `eye` and builds the pipeline for `projection`'s depth
    /// convention.
    pub fn new(
        ctx: &Arc<Context>,
        mesh: &Mesh,
        eye: DVec3,
        projection: &Projection,
    ) -> Result<DepthPrepass> {
        let positions = mesh.positions_relative_to(eye);
        let indices: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
        let vertices = Buffer::with_data(
            ctx,
            "prepass vertices",
            &positions,
            vk::BufferUsageFlags::VERTEX_BUFFER,
        )?;
        let index_buffer = Buffer::with_data(
            ctx,
            "prepass indices",
            &indices,
            vk::BufferUsageFlags::INDEX_BUFFER,
        )?;
        let mut prepass = DepthPrepass {
            ctx: ctx.clone(),
            layout: vk::PipelineLayout::null(),
            pipeline: vk::Pipeline::null(),
            vertices,
            indices: index_buffer,
            index_count: indices.len() as u32,
            clear_depth: projection.depth_mapping().background,
        };
        let ranges = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::VERTEX)
            .size(std::mem::size_of::<PrepassConstants>() as u32)];
        let layout_info = vk::PipelineLayoutCreateInfo::default().push_constant_ranges(&ranges);
        // SAFETY: valid create info; the handle is stored for Drop at once.
        prepass.layout = unsafe { ctx.device.create_pipeline_layout(&layout_info, None) }
            .map_err(Error::vk("vkCreatePipelineLayout"))?;
        prepass.pipeline = create_pipeline(ctx, prepass.layout, projection.depth_test_greater())?;
        Ok(prepass)
    }

    /// How the prepass uses the depth image.
    pub fn uses(depth: ResourceId) -> [Use; 1] {
        [Use::overwrite(depth, Access::DepthAttachmentWrite)]
    }

    /// Records the prepass into `depth` after checking [`Self::uses`] against the tracker.
    ///
    /// # Safety
    /// `cmd` is recording on this device outside any rendering; `depth_image` is the image
    /// `depth` tracks, with the extent to render.
    pub unsafe fn record(
        &self,
        cmd: vk::CommandBuffer,
        tracker: &mut BarrierTracker,
        depth: ResourceId,
        depth_image: &Image,
        view_projection: Mat4,
    ) -> Result<()> {
        check(tracker, &Self::uses(depth))?;
        let extent = depth_image.desc.extent;
        let attachment = vk::RenderingAttachmentInfo::default()
            .image_view(depth_image.view)
            .image_layout(Access::DepthAttachmentWrite.info().layout)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue {
                    depth: self.clear_depth,
                    stencil: 0,
                },
            });
        let area = vk::Rect2D {
            offset: vk::Offset2D::default(),
            extent,
        };
        let rendering = vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .depth_attachment(&attachment);
        let viewport = vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: extent.width as f32,
            height: extent.height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        let constants = PrepassConstants {
            view_projection: view_projection.to_cols_array_2d(),
        };
        let device = &self.ctx.device;
        // SAFETY: per the function's contract; buffers and pipeline are alive and the depth
        // image is in DEPTH_ATTACHMENT_OPTIMAL with its barrier recorded (checked above).
        unsafe {
            device.cmd_begin_rendering(cmd, &rendering);
            device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline);
            device.cmd_set_viewport(cmd, 0, &[viewport]);
            device.cmd_set_scissor(cmd, 0, &[area]);
            device.cmd_push_constants(
                cmd,
                self.layout,
                vk::ShaderStageFlags::VERTEX,
                0,
                bytemuck::bytes_of(&constants),
            );
            device.cmd_bind_vertex_buffers(cmd, 0, &[self.vertices.raw], &[0]);
            device.cmd_bind_index_buffer(cmd, self.indices.raw, 0, vk::IndexType::UINT32);
            device.cmd_draw_indexed(cmd, self.index_count, 1, 0, 0, 0);
            device.cmd_end_rendering(cmd);
        }
        Ok(())
    }
}

fn create_pipeline(
    ctx: &Arc<Context>,
    layout: vk::PipelineLayout,
    greater: bool,
) -> Result<vk::Pipeline> {
    let vertex = ShaderModule::new(ctx, shaders::PREPASS_VERT)?;
    let push_bytes = std::mem::size_of::<PrepassConstants>() as u32;
    if crate::vk::spirv::push_constant_bytes(&vertex.words) != Some(push_bytes) {
        return Err(Error::Invariant(format!(
            "the prepass's push constants are {push_bytes} bytes on the host, not what its SPIR-V declares"
        )));
    }
    let stages = [vk::PipelineShaderStageCreateInfo::default()
        .stage(vk::ShaderStageFlags::VERTEX)
        .module(vertex.raw)
        .name(c"main")];
    let bindings = [vk::VertexInputBindingDescription {
        binding: 0,
        stride: 12,
        input_rate: vk::VertexInputRate::VERTEX,
    }];
    let attributes = [vk::VertexInputAttributeDescription {
        location: 0,
        binding: 0,
        format: vk::Format::R32G32B32_SFLOAT,
        offset: 0,
    }];
    let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
        .vertex_binding_descriptions(&bindings)
        .vertex_attribute_descriptions(&attributes);
    let assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
        .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    let viewport = vk::PipelineViewportStateCreateInfo::default()
        .viewport_count(1)
        .scissor_count(1);
    let raster = vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .cull_mode(vk::CullModeFlags::NONE)
        .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
        .line_width(1.0);
    let multisample = vk::PipelineMultisampleStateCreateInfo::default()
        .rasterization_samples(vk::SampleCountFlags::TYPE_1);
    let compare = if greater {
        vk::CompareOp::GREATER
    } else {
        vk::CompareOp::LESS
    };
    let depth = vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(true)
        .depth_write_enable(true)
        .depth_compare_op(compare);
    let blend = vk::PipelineColorBlendStateCreateInfo::default();
    let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let mut rendering =
        vk::PipelineRenderingCreateInfo::default().depth_attachment_format(DEPTH_FORMAT);
    let info = vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&assembly)
        .viewport_state(&viewport)
        .rasterization_state(&raster)
        .multisample_state(&multisample)
        .depth_stencil_state(&depth)
        .color_blend_state(&blend)
        .dynamic_state(&dynamic)
        .layout(layout)
        .push_next(&mut rendering);
    // SAFETY: every state pointer refers to locals alive for the call; dynamic rendering is
    // enabled on the device.
    unsafe {
        ctx.device
            .create_graphics_pipelines(vk::PipelineCache::null(), &[info], None)
    }
    .map(|p| p[0])
    .map_err(|(_, e)| Error::vk("vkCreateGraphicsPipelines")(e))
}

impl Drop for DepthPrepass {
    fn drop(&mut self) {
        // SAFETY: no pending work uses the pipeline; null handles are ignored.
        unsafe {
            self.ctx.device.destroy_pipeline(self.pipeline, None);
            self.ctx.device.destroy_pipeline_layout(self.layout, None);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn push_constants_match_the_shader_block() {
        assert_eq!(std::mem::size_of::<PrepassConstants>(), 64);
    }
}
