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
