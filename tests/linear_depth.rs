//! The prepass writes linear depth itself (vkao's own frame records no linearisation pass):
//! it must be, bit for bit, what the linearisation pass makes of the D32 depth the same
//! prepass stores, under every depth convention, on open and cluttered scenes.

mod common;

use ash::vk;
use common::*;
use gpu_allocator::MemoryLocation;
use vkao::headless::prepass::{
    create_depth_image, create_linear_depth_image, DepthPrepass, PrepassTargets,
};
use vkao::headless::Scene;
use vkao::headless::{read_floats, record_readback};
use vkao::passes::linear_depth::{
    LinearDepthImages, LinearDepthParams, LinearDepthPass, LINEAR_DEPTH_FORMAT,
};
use vkao::passes::Pass;
use vkao::settings::FrameSettings;
use vkao::view::{Far, Projection};
use vkao::vk::recorder::declare;
use vkao::vk::{Access, BarrierTracker, Buffer, Image, ImageDesc, Submitter};

/// The prepass's linear depth and the linearisation pass's of its stored depth, each read
/// back whole.
fn both_linear_depths(scene: &Scene, projection: Projection) -> (Vec<f32>, Vec<f32>) {
    let ctx = context();
    let view = scene.default_view;
    let settings = FrameSettings::new(96, 54, view.camera, projection);
    let extent = settings.render_extent();
    let depth = create_depth_image(&ctx, extent, vk::ImageUsageFlags::empty()).unwrap();
    let from_prepass =
        create_linear_depth_image(&ctx, extent, vk::ImageUsageFlags::TRANSFER_SRC).unwrap();
    let desc = ImageDesc {
        extent,
        format: LINEAR_DEPTH_FORMAT,
        usage: vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC,
        aspect: vk::ImageAspectFlags::COLOR,
    };
    let from_pass = Image::new(&ctx, "linearised", desc).unwrap();
    let prepass =
        DepthPrepass::new(&ctx, &scene.mesh, view.camera.eye, &projection, false).unwrap();
    let linearization = LinearDepthPass::new(&ctx, depth.view, from_pass.view).unwrap();
    let bytes = u64::from(extent.width * extent.height) * 4;
    let readback = |name| {
        let usage = vk::BufferUsageFlags::TRANSFER_DST;
        Buffer::new(&ctx, name, bytes, usage, MemoryLocation::GpuToCpu).unwrap()
    };
    let (prepass_readback, pass_readback) = (readback("prepass"), readback("pass"));
    let view_proj = (settings.render_matrix() * view.camera.view_rotation()).as_mat4();
    let mapping = projection.depth_mapping();
    let device = ctx.device().clone();
    let mut tracker = BarrierTracker::new();
    let ids = (
        depth.track(&mut tracker, "depth", Access::Nothing),
        from_prepass.track(&mut tracker, "prepass linear", Access::Nothing),
        from_pass.track(&mut tracker, "pass linear", Access::Nothing),
    );
    Submitter::new(&ctx)
        .unwrap()
        .run(|cmd| {
            let targets = PrepassTargets {
                depth: (ids.0, &depth),
                linear: (ids.1, &from_prepass),
                normals: None,
            };
            // SAFETY: every handle is alive until run() has waited for the GPU; `cmd` is
            // recording outside a render pass.
            unsafe {
                declare(&mut tracker, &DepthPrepass::uses(&targets));
                tracker.record(&device, cmd);
                let rotation = view.camera.view_rotation().as_mat4();
                prepass.record(cmd, &mut tracker, &targets, view_proj, rotation)?;
                let images = LinearDepthImages {
                    depth: ids.0,
                    linear: ids.2,
                };
                declare(&mut tracker, &linearization.uses(&images));
                tracker.record(&device, cmd);
                let params = LinearDepthParams { extent, mapping };
                linearization.record(cmd, &mut tracker, &images, &params)?;
                let rect = from_pass.rect();
                for (id, image, buffer) in [
                    (ids.1, &from_prepass, &prepass_readback),
                    (ids.2, &from_pass, &pass_readback),
                ] {
                    record_readback(&device, cmd, &mut tracker, id, image, buffer, rect)?;
                }
            }
            Ok(())
        })
        .unwrap();
    let values = (
        read_floats(&prepass_readback).unwrap(),
        read_floats(&pass_readback).unwrap(),
    );
    drop((prepass, linearization));
    assert_no_validation_messages(&ctx);
    values
}

#[test]
fn the_prepass_linear_depth_is_the_linearised_stored_depth_bit_for_bit() {
    for name in ["courtyard", "boxes", "plane"] {
        let scene = Scene::builtin(name).unwrap();
        let base = scene.default_view.projection;
        for (far, reverse_z) in [
            (base.far, false),
            (base.far, true),
            (Far::Infinite, false),
            (Far::Infinite, true),
        ] {
            let projection = Projection {
                far,
                reverse_z,
                ..base
            };
            let (prepass, pass) = both_linear_depths(&scene, projection);
            let case = format!("{name}, far {far:?}, reversed Z {reverse_z}");
            let covered = pass.iter().filter(|&&l| l > 0.0).count();
            assert!(
                covered > pass.len() / 4,
                "{case}: {covered} pixels on geometry"
            );
            assert!(prepass.iter().all(|l| l.is_finite() && *l >= 0.0), "{case}");
            let differing = prepass
                .iter()
                .zip(&pass)
                .filter(|(a, b)| a.to_bits() != b.to_bits())
                .count();
            assert_eq!(differing, 0, "{case}: {differing} pixels differ");
        }
    }
}
