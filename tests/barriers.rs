//! The barrier tracker on a real device: a pass recorded without the barrier it needs is
//! refused before anything reaches the GPU, and the correctly ordered frame validates clean.

mod common;

use ash::vk;
use common::*;
use vkao::headless::prepass::create_depth_image;
use vkao::passes::linear_depth::{
    LinearDepthImages, LinearDepthParams, LinearDepthPass, LINEAR_DEPTH_FORMAT,
};
use vkao::passes::Pass;
use vkao::view::{Far, Projection};
use vkao::vk::{Access, BarrierTracker, Image, ImageDesc, Submitter};
use vkao::Error;

fn images(ctx: &std::sync::Arc<vkao::vk::Context>) -> (Image, Image) {
    let extent = vk::Extent2D {
        width: 16,
        height: 8,
    };
    let depth = create_depth_image(ctx, extent, vk::ImageUsageFlags::TRANSFER_DST).unwrap();
    let linear = Image::new(
        ctx,
        "linear",
        ImageDesc {
            extent,
            format: LINEAR_DEPTH_FORMAT,
            usage: vk::ImageUsageFlags::STORAGE,
            aspect: vk::ImageAspectFlags::COLOR,
        },
    )
    .unwrap();
    (depth, linear)
}

#[test]
fn a_missing_depth_to_compute_barrier_is_refused_and_the_right_one_is_clean() {
    let ctx = context();
    let (depth_image, linear_image) = images(&ctx);
    let pass = LinearDepthPass::new(&ctx, depth_image.view, linear_image.view).unwrap();
    let mapping = Projection {
        fov_y_degrees: 60.0,
        near: 0.1,
        far: Far::Infinite,
        reverse_z: true,
    }
    .depth_mapping();
    let extent = depth_image.desc.extent;
    let params = LinearDepthParams { extent, mapping };
    let mut submitter = Submitter::new(&ctx).unwrap();

    // The depth was last written as an attachment and nobody declared the compute read.
    let mut tracker = BarrierTracker::new();
    let depth = depth_image.track(&mut tracker, "depth", Access::DepthAttachmentWrite);
    let linear = linear_image.track(&mut tracker, "linear", Access::Nothing);
    tracker.discard(linear, Access::ComputeStorageWrite);
    let refused = submitter.run(|cmd| {
        // SAFETY: the images are alive and were made for this pass.
        unsafe {
            tracker.record(ctx.device(), cmd);
            pass.record(
                cmd,
                &mut tracker,
                &LinearDepthImages { depth, linear },
                &params,
            )
        }
    });
    match refused {
        Err(Error::Hazard { resource, detail }) => {
            assert_eq!(resource, "depth");
            assert!(detail.contains("DepthAttachmentWrite"), "{detail}");
        }
        other => panic!("expected a hazard, got {other:?}"),
    }

    // Declared properly, the same pass records and runs without a validation message.
    let mut tracker = BarrierTracker::new();
    let depth = depth_image.track(&mut tracker, "depth", Access::Nothing);
    let linear = linear_image.track(&mut tracker, "linear", Access::Nothing);
    submitter
        .run(|cmd| {
            // SAFETY: as above.
            unsafe {
                // Give the depth defined contents with a clear, as the prepass would.
                tracker.discard(depth, Access::TransferWrite);
                tracker.record(ctx.device(), cmd);
                tracker.use_as(depth, Access::TransferWrite)?;
                ctx.device().cmd_clear_depth_stencil_image(
                    cmd,
                    depth_image.raw,
                    Access::TransferWrite.info().layout,
                    &vk::ClearDepthStencilValue {
                        depth: 0.5,
                        stencil: 0,
                    },
                    &[vkao::vk::memory::subresource_range(
                        vk::ImageAspectFlags::DEPTH,
                    )],
                );
                tracker.transition(depth, Access::ComputeSampledRead);
                tracker.discard(linear, Access::ComputeStorageWrite);
                tracker.record(ctx.device(), cmd);
                pass.record(
                    cmd,
                    &mut tracker,
                    &LinearDepthImages { depth, linear },
                    &params,
                )?;
                // Writing the output again without a barrier is the hazard the layer misses.
                let again = pass.record(
                    cmd,
                    &mut tracker,
                    &LinearDepthImages { depth, linear },
                    &params,
                );
                assert!(matches!(again, Err(Error::Hazard { .. })), "{again:?}");
            }
            Ok(())
        })
        .unwrap();
    drop(pass);
    assert_no_validation_messages(&ctx);
}

/// Records two frames of a chain of `method` accumulating over a linear depth image
/// (cleared to a plane's depth) and returns the second frame's image barriers whose old
/// layout is UNDEFINED: the first use of each of the chain's intermediates in that frame.
fn intermediates_first_barriers(
    method: vkao::Method,
    earlier_frames_running: bool,
) -> Vec<vk::ImageMemoryBarrier2<'static>> {
    use vkao::chain::{AoChain, ChainDesc, ChainFrame, ChainInputs, DepthSource};
    use vkao::pass_id::PassTimer;
    use vkao::settings::noise::FrameNoise;
    use vkao::settings::AoSettings;
    use vkao::view::depth_error::DepthError;
    use vkao::view::CameraMotion;

    let ctx = context();
    let extent = vk::Extent2D {
        width: 24,
        height: 16,
    };
    let depth_image = Image::new(
        &ctx,
        "linear depth",
        ImageDesc {
            extent,
            format: LINEAR_DEPTH_FORMAT,
            usage: vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_DST,
            aspect: vk::ImageAspectFlags::COLOR,
        },
    )
    .unwrap();
    let settings = AoSettings {
        methods: vec![method],
        temporal_frames: 16,
        ..AoSettings::default()
    };
    let mut chain = AoChain::new(
        &ctx,
        ChainDesc {
            settings: &settings,
            extent,
            depth: DepthSource::Linear(depth_image.view),
            normals: None,
            motion_vectors: None,
            view: vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            },
        },
    )
    .unwrap();
    let projection = Projection {
        fov_y_degrees: 60.0,
        near: 0.1,
        far: Far::Infinite,
        reverse_z: true,
    };
    let frustum = vkao::view::Frustum::centred([1.0, 1.5]);
    let frame = ChainFrame {
        motion: CameraMotion {
            previous_from_current: glam::Mat4::IDENTITY,
            frustum,
            previous_frustum: frustum,
            motion_scale: [0.0; 2],
        },
        mapping: projection.depth_mapping(),
        frustum,
        noise: FrameNoise::of_frame(0),
        depth_error: DepthError::linear(),
        normal_to_view: glam::Mat3::IDENTITY,
        extent,
        earlier_frames_running,
    };
    let mut timer = PassTimer::new(&ctx, 64).unwrap();
    let mut submitter = Submitter::new(&ctx).unwrap();
    let mut second = Vec::new();
    for f in 0..2 {
        let mut tracker = BarrierTracker::for_context(&ctx);
        tracker.keep_log();
        submitter
            .run(|cmd| {
                let device = ctx.device();
                let depth = depth_image.track(&mut tracker, "depth", Access::Nothing);
                // SAFETY: `cmd` is recording outside a render pass; every image and buffer
                // is alive until the submission, which run() waits for, has finished.
                unsafe {
                    timer.reset(cmd);
                    tracker.discard(depth, Access::TransferWrite);
                    tracker.record(device, cmd);
                    tracker.use_as(depth, Access::TransferWrite)?;
                    device.cmd_clear_color_image(
                        cmd,
                        depth_image.raw,
                        Access::TransferWrite.info().layout,
                        &vk::ClearColorValue {
                            float32: [5.0, 0.0, 0.0, 0.0],
                        },
                        &[vkao::vk::memory::subresource_range(
                            vk::ImageAspectFlags::COLOR,
                        )],
                    );
                    let mut rec = vkao::vk::Recorder {
                        device,
                        cmd,
                        tracker: &mut tracker,
                        timer: &mut timer,
                    };
                    let inputs = ChainInputs {
                        view: 0,
                        depth,
                        normals: None,
                        motion_vectors: None,
                    };
                    chain.record(&mut rec, inputs, &frame, |_, _| Ok(()))?;
                }
                Ok(())
            })
            .unwrap();
        if f == 1 {
            let mut seen = std::collections::HashSet::new();
            second = tracker
                .logged()
                .iter()
                .flat_map(|b| b.images.iter().copied())
                .filter(|b| b.old_layout == vk::ImageLayout::UNDEFINED)
                // Not the test's own depth image, cleared first in each frame.
                .filter(|b| b.image != depth_image.raw)
                // Each image's first: a later pass that overwrites what an earlier one of
                // the same frame wrote (gtao's denoise over its kernel's AO) discards it too.
                .filter(|b| seen.insert(b.image))
                .collect();
        }
    }
    drop(chain);
    assert_no_validation_messages(&ctx);
    second
}

#[test]
fn with_frames_in_flight_each_intermediates_first_barrier_waits_for_earlier_frames() {
    // With earlier frames possibly running, every intermediate's first barrier in a frame
    // waits for their compute and transfer work (the validation layer here does not see
    // hazards between submissions); with one frame in flight, for nothing.
    // gtao: the AO image and its weights; hbao: the AO image and the temporary its kernel
    // writes for the accumulating denoise (gtao's weighted one reads no temporary).
    for method in [vkao::Method::Gtao, vkao::Method::Hbao] {
        let running = intermediates_first_barriers(method, true);
        let alone = intermediates_first_barriers(method, false);
        assert!(running.len() >= 2, "{method:?}: {running:?}");
        assert_eq!(running.len(), alone.len());
        let earlier =
            vk::PipelineStageFlags2::COMPUTE_SHADER | vk::PipelineStageFlags2::ALL_TRANSFER;
        for b in &running {
            assert_eq!(b.src_stage_mask, earlier, "{method:?}: {b:?}");
            assert!(b
                .src_access_mask
                .contains(vk::AccessFlags2::SHADER_STORAGE_WRITE));
        }
        for b in &alone {
            assert_eq!(b.src_stage_mask, vk::PipelineStageFlags2::NONE, "{b:?}");
        }
    }
}
