//! The depth prepass: the scene's triangles rasterised into a D32 depth image with dynamic
//! rendering. Standard Z clears to 1 and keeps the smaller depth; reversed Z clears to 0 and
//! keeps the greater. Nothing is culled: AO needs both sides of open geometry. Its fragment
//! shader also writes each pixel's linear view depth ([`LINEAR_DEPTH_FORMAT`], 0 on
//! background), the linearisation's value of the stored depth bit for bit, so that vkao's
//! own frame hands the AO chain linear depth and records no linearisation pass (measured
//! cheaper, docs/optimisation-log.md, "Linear depth from the prepass"). Optionally it also
//! writes each pixel's geometric normal (view space, [`NORMAL_FORMAT`]), for kernels given
//! true normals instead of normals from depth.
//!
//! Reads the vertex and index buffers (host-written before submission); its tracked uses
//! ([`DepthPrepass::uses`]) overwrite the depth image as [`Access::DepthAttachmentWrite`]
//! and the linear depth and normal images as [`Access::ColorAttachmentWrite`].

use std::sync::Arc;

use ash::vk;
use glam::{DVec3, Mat4};

use crate::error::{Error, Result};
use crate::headless::Mesh;
use crate::passes::linear_depth::LINEAR_DEPTH_FORMAT;
use crate::shader_constants::{
    SPEC_PREPASS_BACKGROUND, SPEC_PREPASS_C0, SPEC_PREPASS_C1, SPEC_PREPASS_ORTHOGRAPHIC,
};
use crate::shaders;
use crate::view::{DepthMapping, Projection};
use crate::vk::pipeline::{ShaderModule, Specialization};
use crate::vk::recorder::{check, Use};
use crate::vk::{Access, BarrierTracker, Buffer, Context, Image, ImageDesc, ResourceId};

/// The depth format of the prepass.
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// The format of the prepass's normals: xyz in view space ([`crate::settings::normals::NormalEncoding::Xyz`]).
pub const NORMAL_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;

/// An image the prepass can write normals into and the kernels can sample, with any
/// `extra_usage` on top.
pub fn create_normal_image(
    ctx: &Arc<Context>,
    extent: vk::Extent2D,
    extra_usage: vk::ImageUsageFlags,
) -> Result<Image> {
    let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | extra_usage;
    sampled_attachment(ctx, "normals", extent, NORMAL_FORMAT, usage)
}

/// An image the prepass can write linear depth into and compute passes read as a storage
/// image, with any `extra_usage` on top.
pub fn create_linear_depth_image(
    ctx: &Arc<Context>,
    extent: vk::Extent2D,
    extra_usage: vk::ImageUsageFlags,
) -> Result<Image> {
    let desc = ImageDesc {
        extent,
        format: LINEAR_DEPTH_FORMAT,
        usage: vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::STORAGE | extra_usage,
        aspect: vk::ImageAspectFlags::COLOR,
    };
    Image::new(ctx, "linear depth", desc)
}

/// A depth image the prepass can render into and compute passes can sample, with any
/// `extra_usage` on top.
pub fn create_depth_image(
    ctx: &Arc<Context>,
    extent: vk::Extent2D,
    extra_usage: vk::ImageUsageFlags,
) -> Result<Image> {
    let usage = vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | extra_usage;
    sampled_attachment(ctx, "depth", extent, DEPTH_FORMAT, usage)
}

/// An attachment of `format` (with `usage`: its attachment usage and any other) that compute
/// passes also sample.
fn sampled_attachment(
    ctx: &Arc<Context>,
    name: &str,
    extent: vk::Extent2D,
    format: vk::Format,
    usage: vk::ImageUsageFlags,
) -> Result<Image> {
    let aspect = if format == DEPTH_FORMAT {
        vk::ImageAspectFlags::DEPTH
    } else {
        vk::ImageAspectFlags::COLOR
    };
    let desc = ImageDesc {
        extent,
        format,
        usage: usage | vk::ImageUsageFlags::SAMPLED,
        aspect,
    };
    Image::new(ctx, name, desc)
}

/// Push constants of `glsl/prepass.vert`.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PrepassConstants {
    /// View-projection matrix applied to the eye-relative positions, column-major.
    pub view_projection: [[f32; 4]; 4],
}

/// Push constants of `glsl/prepass.vert` with normals.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PrepassNormalConstants {
    /// As [`PrepassConstants::view_projection`].
    pub view_projection: [[f32; 4]; 4],
    /// World to view rotation applied to the eye-relative positions, column-major.
    pub view_rotation: [[f32; 4]; 4],
}

/// The prepass pipeline and the scene's geometry, uploaded relative to the eye.
pub struct DepthPrepass {
    ctx: Arc<Context>,
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
    vertices: Buffer,
    indices: Buffer,
    index_count: u32,
    mapping: DepthMapping,
    /// Whether it writes normals too.
    normals: bool,
}

/// The images one prepass writes, by tracker id and image.
#[derive(Clone, Copy)]
pub struct PrepassTargets<'a> {
    /// The depth image.
    pub depth: (ResourceId, &'a Image),
    /// The linear depth image ([`create_linear_depth_image`]).
    pub linear: (ResourceId, &'a Image),
    /// The normal image, for a prepass that writes normals.
    pub normals: Option<(ResourceId, &'a Image)>,
}

impl DepthPrepass {
    /// Uploads `mesh` relative to `eye` and builds the pipeline for `projection`'s depth
    /// convention, writing geometric normals too if `normals`.
    pub fn new(
        ctx: &Arc<Context>,
        mesh: &Mesh,
        eye: DVec3,
        projection: &Projection,
        normals: bool,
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
            mapping: projection.depth_mapping(),
            normals,
        };
        let ranges = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::VERTEX)
            .size(push_size(normals))];
        let layout_info = vk::PipelineLayoutCreateInfo::default().push_constant_ranges(&ranges);
        // SAFETY: valid create info; the handle is stored for Drop at once.
        prepass.layout = unsafe { ctx.device.create_pipeline_layout(&layout_info, None) }
            .map_err(Error::vk("vkCreatePipelineLayout"))?;
        prepass.pipeline = create_pipeline(ctx, prepass.layout, projection, normals)?;
        Ok(prepass)
    }

    /// Whether the prepass writes normals.
    pub fn writes_normals(&self) -> bool {
        self.normals
    }

    /// How the prepass uses its images.
    pub fn uses(targets: &PrepassTargets) -> Vec<Use> {
        let mut uses = vec![
            Use::overwrite(targets.depth.0, Access::DepthAttachmentWrite),
            Use::overwrite(targets.linear.0, Access::ColorAttachmentWrite),
        ];
        if let Some((normals, _)) = targets.normals {
            uses.push(Use::overwrite(normals, Access::ColorAttachmentWrite));
        }
        uses
    }

    /// Records the prepass into its targets after checking [`Self::uses`] against the
    /// tracker; `view_rotation` places the normals in view space.
    ///
    /// # Safety
    /// `cmd` is recording on this device outside any rendering; the targets' images are the
    /// ones their ids track, of one extent, with a normal image exactly when the prepass
    /// writes normals.
    pub unsafe fn record(
        &self,
        cmd: vk::CommandBuffer,
        tracker: &mut BarrierTracker,
        targets: &PrepassTargets,
        view_projection: Mat4,
        view_rotation: Mat4,
    ) -> Result<()> {
        if targets.normals.is_some() != self.normals {
            return Err(Error::Invariant(
                "the prepass's normal image does not match its pipeline".into(),
            ));
        }
        check(tracker, &Self::uses(targets))?;
        let depth_image = targets.depth.1;
        let extent = depth_image.desc.extent;
        let attachment = vk::RenderingAttachmentInfo::default()
            .image_view(depth_image.view)
            .image_layout(Access::DepthAttachmentWrite.info().layout)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue {
                    depth: self.mapping.background,
                    stencil: 0,
                },
            });
        let area = vk::Rect2D {
            offset: vk::Offset2D::default(),
            extent,
        };
        // Linear depth (background 0), then the normals (0 on background).
        let colour: Vec<vk::RenderingAttachmentInfo> = std::iter::once(targets.linear)
            .chain(targets.normals)
            .map(|(_, image)| {
                vk::RenderingAttachmentInfo::default()
                    .image_view(image.view)
                    .image_layout(Access::ColorAttachmentWrite.info().layout)
                    .load_op(vk::AttachmentLoadOp::CLEAR)
                    .store_op(vk::AttachmentStoreOp::STORE)
                    .clear_value(vk::ClearValue {
                        color: vk::ClearColorValue { float32: [0.0; 4] },
                    })
            })
            .collect();
        let rendering = vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .color_attachments(&colour)
            .depth_attachment(&attachment);
        let viewport = vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: extent.width as f32,
            height: extent.height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        let with_normals = PrepassNormalConstants {
            view_projection: view_projection.to_cols_array_2d(),
            view_rotation: view_rotation.to_cols_array_2d(),
        };
        let plain = PrepassConstants {
            view_projection: with_normals.view_projection,
        };
        let constants = if self.normals {
            bytemuck::bytes_of(&with_normals)
        } else {
            bytemuck::bytes_of(&plain)
        };
        let device = &self.ctx.device;
        // SAFETY: per the function's contract; buffers and pipeline are alive and the depth
        // image is in DEPTH_ATTACHMENT_OPTIMAL with its barrier recorded (checked above).
        unsafe {
            device.cmd_begin_rendering(cmd, &rendering);
            device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline);
            device.cmd_set_viewport(cmd, 0, &[viewport]);
            device.cmd_set_scissor(cmd, 0, &[area]);
            device.cmd_push_constants(cmd, self.layout, vk::ShaderStageFlags::VERTEX, 0, constants);
            device.cmd_bind_vertex_buffers(cmd, 0, &[self.vertices.raw], &[0]);
            device.cmd_bind_index_buffer(cmd, self.indices.raw, 0, vk::IndexType::UINT32);
            device.cmd_draw_indexed(cmd, self.index_count, 1, 0, 0, 0);
            device.cmd_end_rendering(cmd);
        }
        Ok(())
    }
}

/// The push constants' size of the prepass with or without normals.
fn push_size(normals: bool) -> u32 {
    if normals {
        std::mem::size_of::<PrepassNormalConstants>() as u32
    } else {
        std::mem::size_of::<PrepassConstants>() as u32
    }
}

fn create_pipeline(
    ctx: &Arc<Context>,
    layout: vk::PipelineLayout,
    projection: &Projection,
    normals: bool,
) -> Result<vk::Pipeline> {
    let (greater, mapping) = (projection.depth_test_greater(), projection.depth_mapping());
    let (vertex_spirv, fragment_spirv) = if normals {
        (shaders::PREPASS_VERT_NORMALS, shaders::PREPASS_FRAG_NORMALS)
    } else {
        (shaders::PREPASS_VERT, shaders::PREPASS_FRAG)
    };
    let vertex = ShaderModule::new(ctx, vertex_spirv)?;
    let fragment = ShaderModule::new(ctx, fragment_spirv)?;
    let push_bytes = push_size(normals);
    if crate::vk::spirv::push_constant_bytes(&vertex.words) != Some(push_bytes) {
        return Err(Error::Invariant(format!(
            "the prepass's push constants are {push_bytes} bytes on the host, not what its SPIR-V declares"
        )));
    }
    let specialization = Specialization::new(&[
        (SPEC_PREPASS_C0, mapping.c0.to_bits()),
        (SPEC_PREPASS_C1, mapping.c1.to_bits()),
        (SPEC_PREPASS_BACKGROUND, mapping.background.to_bits()),
        (SPEC_PREPASS_ORTHOGRAPHIC, u32::from(mapping.orthographic)),
    ]);
    let specialization_info = specialization.info();
    let stages = [
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::VERTEX)
            .module(vertex.raw)
            .name(c"main"),
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::FRAGMENT)
            .module(fragment.raw)
            .name(c"main")
            .specialization_info(&specialization_info),
    ];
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
    // Linear depth, then the normals.
    let colour_formats: Vec<_> = std::iter::once(LINEAR_DEPTH_FORMAT)
        .chain(normals.then_some(NORMAL_FORMAT))
        .collect();
    let blend_attachments: Vec<_> = colour_formats
        .iter()
        .map(|_| {
            vk::PipelineColorBlendAttachmentState::default()
                .color_write_mask(vk::ColorComponentFlags::RGBA)
        })
        .collect();
    let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
    let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let mut rendering = vk::PipelineRenderingCreateInfo::default()
        .color_attachment_formats(&colour_formats)
        .depth_attachment_format(DEPTH_FORMAT);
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
        assert_eq!(std::mem::size_of::<PrepassNormalConstants>(), 128);
    }
}
