//! The bilateral blur on synthetic input: a depth step with noisy AO on one side and
//! constant AO on the other. The constant side must not change, the noise must fall, AO must
//! not cross the step, and the result must not depend on the scene's scale.

mod common;

use std::sync::Arc;

use ash::vk;
use common::*;
use gpu_allocator::MemoryLocation;
use vkao::controls::Controls;
use vkao::frame::{read_halves, record_readback, AO_FORMAT};
use vkao::passes::blur::{BilateralBlur, BlurAxis, BlurParams, BlurResources};
use vkao::passes::controls::ControlValues;
use vkao::vk::recorder::declare;
use vkao::vk::{Access, BarrierTracker, Buffer, Context, Image, ImageDesc, Submitter};

const WIDTH: u32 = 48;
const HEIGHT: u32 = 20;

fn image(
    ctx: &Arc<Context>,
    (name, format): (&str, vk::Format),
    extent: vk::Extent2D,
    usage: vk::ImageUsageFlags,
) -> Image {
    let desc = ImageDesc {
        extent,
        format,
        usage,
        aspect: vk::ImageAspectFlags::COLOR,
    };
    Image::new(ctx, name, desc).unwrap()
}

/// Uploads depth and AO, blurs with `radius` pixels for an AO radius of `world_radius`,
/// and reads the result back; both variants (shared span and direct reads) must give
/// exactly the same values.
fn blur(depth: &[f32], ao: &[f32], radius: u32, world_radius: f32) -> Vec<f32> {
    let extent = vk::Extent2D {
        width: WIDTH,
        height: HEIGHT,
    };
    blur_sized(extent, depth, ao, radius, (world_radius, 1.0))
}

/// [`blur`] of an image of any size, with the AO radius and the depth term's sharpness.
fn blur_sized(
    extent: vk::Extent2D,
    depth: &[f32],
    ao: &[f32],
    radius: u32,
    constants: (f32, f32),
) -> Vec<f32> {
    let shared = blur_variant(extent, depth, ao, radius, constants, true);
    let direct = blur_variant(extent, depth, ao, radius, constants, false);
    assert!(
        shared
            .iter()
            .zip(&direct)
            .all(|(a, b)| a.to_bits() == b.to_bits()),
        "the shared-span and direct blurs differ (radius {radius})"
    );
    shared
}

fn blur_variant(
    extent: vk::Extent2D,
    depth: &[f32],
    ao: &[f32],
    radius: u32,
    constants: (f32, f32),
    shared_span: bool,
) -> Vec<f32> {
    let ctx = context();
    let upload = vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_DST;
    let depth_image = image(&ctx, ("depth", vk::Format::R32_SFLOAT), extent, upload);
    let input = image(&ctx, ("ao", AO_FORMAT), extent, upload);
    let temporary = image(
        &ctx,
        ("temporary", AO_FORMAT),
        extent,
        vk::ImageUsageFlags::STORAGE,
    );
    let output = image(
        &ctx,
        ("output", AO_FORMAT),
        extent,
        vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC,
    );
    let staging_depth = Buffer::with_data(
        &ctx,
        "depth upload",
        depth,
        vk::BufferUsageFlags::TRANSFER_SRC,
    )
    .unwrap();
    // The AO images are half floats.
    let halves: Vec<u16> = ao
        .iter()
        .map(|&k| half::f16::from_f32(k).to_bits())
        .collect();
    let staging_ao = Buffer::with_data(
        &ctx,
        "ao upload",
        &halves,
        vk::BufferUsageFlags::TRANSFER_SRC,
    )
    .unwrap();
    let readback = Buffer::new(
        &ctx,
        "readback",
        u64::from(extent.width * extent.height) * 2,
        vk::BufferUsageFlags::TRANSFER_DST,
        MemoryLocation::GpuToCpu,
    )
    .unwrap();
    let blur = BilateralBlur::new(
        &ctx,
        (shared_span, false),
        depth_image.view,
        input.view,
        temporary.view,
        output.view,
    )
    .unwrap();
    let extent = depth_image.desc.extent;
    let mut tracker = BarrierTracker::new();
    let ids = BlurResources {
        linear_depth: depth_image.track(&mut tracker, "depth", Access::Nothing),
        input: input.track(&mut tracker, "ao", Access::Nothing),
        temporary: temporary.track(&mut tracker, "temporary", Access::Nothing),
        output: output.track(&mut tracker, "output", Access::Nothing),
        normals: None,
    };
    let device = ctx.device().clone();
    let mut submitter = Submitter::new(&ctx).unwrap();
    submitter
        .run(|cmd| {
            // SAFETY: every handle is alive until run() has waited for the GPU.
            unsafe {
                tracker.discard(ids.linear_depth, Access::TransferWrite);
                tracker.discard(ids.input, Access::TransferWrite);
                tracker.record(&device, cmd);
                for (id, image, staging) in [
                    (ids.linear_depth, &depth_image, &staging_depth),
                    (ids.input, &input, &staging_ao),
                ] {
                    tracker.use_as(id, Access::TransferWrite)?;
                    device.cmd_copy_buffer_to_image(
                        cmd,
                        staging.raw,
                        image.raw,
                        Access::TransferWrite.info().layout,
                        &[image.copy_region(image.rect())],
                    );
                }
                for axis in [BlurAxis::Horizontal, BlurAxis::Vertical] {
                    declare(&mut tracker, &BilateralBlur::uses(axis, &ids));
                    tracker.record(&device, cmd);
                    let params = BlurParams {
                        radius,
                        world_radius: constants.0,
                        sharpness: constants.1,
                        controls: ControlValues::of(&Controls::default()),
                    };
                    blur.record(cmd, &mut tracker, (axis, &ids), extent, &params)?;
                }
                record_readback(
                    &device,
                    cmd,
                    &mut tracker,
                    (ids.output, &output),
                    &readback,
                    output.rect(),
                )?;
            }
            Ok(())
        })
        .unwrap();
    let values = read_halves(&readback).unwrap();
    drop(blur);
    assert_no_validation_messages(&ctx);
    values
}

/// Depth 10 left of the step (x < 24), 14 right of it, times `scale` (with R = `scale`, the
/// scene is the same at every scale); AO noisy on the left
/// (a fixed pseudo-random pattern around 0.5), constant 0.8 on the right.
fn step_scene(scale: f32) -> (Vec<f32>, Vec<f32>) {
    let mut state = 12345u32;
    let mut noise = || {
        state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (state >> 8) as f32 / (1u32 << 24) as f32
    };
    let mut depth = Vec::new();
    let mut ao = Vec::new();
    for _y in 0..HEIGHT {
        for x in 0..WIDTH {
            let left = x < WIDTH / 2;
            depth.push(if left { 10.0 } else { 14.0 } * scale);
            ao.push(if left { 0.2 + 0.6 * noise() } else { 0.8 });
        }
    }
    (depth, ao)
}

fn deviation(values: &[f32], pick: impl Fn(u32) -> bool) -> (f64, f64) {
    let chosen: Vec<f64> = (0..WIDTH * HEIGHT)
        .filter(|&i| pick(i % WIDTH))
        .map(|i| f64::from(values[i as usize]))
        .collect();
    let mean = chosen.iter().sum::<f64>() / chosen.len() as f64;
    let var = chosen.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / chosen.len() as f64;
    (mean, var.sqrt())
}

#[test]
fn the_blur_smooths_noise_keeps_constants_and_never_crosses_a_depth_step() {
    let (depth, ao) = step_scene(1.0);
    let blurred = blur(&depth, &ao, 4, 1.0);
    for y in 0..HEIGHT {
        for x in WIDTH / 2..WIDTH {
            let k = blurred[(y * WIDTH + x) as usize];
            assert!(
                (k - 0.8).abs() < 1e-3,
                "constant side changed at ({x}, {y}): {k}"
            );
        }
    }
    let (_, before) = deviation(&ao, |x| x < WIDTH / 2);
    let (mean, after) = deviation(&blurred, |x| x < WIDTH / 2);
    assert!(after < before / 2.0, "noise {before} -> {after}");
    assert!((mean - 0.5).abs() < 0.05, "mean of the noisy side {mean}");
    assert!(blurred
        .iter()
        .all(|k| k.is_finite() && (0.0..=1.0).contains(k)));
}

#[test]
fn the_blur_is_the_same_at_every_scene_scale() {
    let (depth, ao) = step_scene(1.0);
    let reference = blur(&depth, &ao, 4, 1.0);
    for scale in [1e-3, 1e3] {
        let (scaled_depth, _) = step_scene(scale);
        let scaled = blur(&scaled_depth, &ao, 4, scale);
        let worst = reference
            .iter()
            .zip(&scaled)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        assert!(worst < 1e-5, "scale {scale}: differs by {worst}");
    }
}

#[test]
fn background_stays_exactly_one_and_gives_nothing_to_its_neighbours() {
    let (mut depth, mut ao) = step_scene(1.0);
    // Columns 20..28 are background (depth 0) with garbage AO that must not leak.
    for y in 0..HEIGHT {
        for x in 20..28 {
            depth[(y * WIDTH + x) as usize] = 0.0;
            ao[(y * WIDTH + x) as usize] = 0.0;
        }
    }
    let blurred = blur(&depth, &ao, 6, 1.0);
    for y in 0..HEIGHT {
        for x in 20..28 {
            assert_eq!(blurred[(y * WIDTH + x) as usize], 1.0);
        }
        for x in 28..WIDTH {
            let k = blurred[(y * WIDTH + x) as usize];
            assert!((k - 0.8).abs() < 1e-3, "({x}, {y}): {k}");
        }
    }
}

#[test]
fn both_variants_agree_across_workgroups_at_every_radius() {
    // 150 x 70: three 64-pixel groups per row (the last partial) and two per column, so
    // spans start inside the image and cross group borders; depth steps every 37 pixels,
    // a background column and row, and noisy AO.
    let extent = vk::Extent2D {
        width: 150,
        height: 70,
    };
    let mut state = 777u32;
    let mut depth = Vec::new();
    let mut ao = Vec::new();
    for y in 0..extent.height {
        for x in 0..extent.width {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let background = (70..73).contains(&x) || y == 33;
            depth.push(if background {
                0.0
            } else {
                10.0 + (x / 37) as f32 + 0.01 * y as f32
            });
            ao.push((state >> 8) as f32 / (1u32 << 24) as f32);
        }
    }
    for radius in [1, 4, 32] {
        // blur_sized asserts that the shared span and direct reads agree bit for bit.
        let blurred = blur_sized(extent, &depth, &ao, radius, (1.0, 1.0));
        let mut changed = 0;
        for (i, &k) in blurred.iter().enumerate() {
            if depth[i] == 0.0 {
                assert_eq!(k, 1.0, "background must stay exactly 1 (radius {radius})");
            } else {
                assert!((0.0..=1.0).contains(&k), "radius {radius}: {k}");
                changed += usize::from(k != ao[i]);
            }
        }
        assert!(
            changed > blurred.len() / 2,
            "radius {radius}: the blur did nothing"
        );
    }
}

/// The horizontal pass of `glsl/blur.comp` on one row, in f64: the depth-aware Gaussian
/// with the depth term's tolerance divided by `sharpness`.
fn blur_row(depth: &[f64], ao: &[f64], radius: i64, world_radius: f64, sharpness: f64) -> Vec<f64> {
    let n = depth.len() as i64;
    let at = |v: &[f64], i: i64| {
        if (0..n).contains(&i) {
            v[i as usize]
        } else {
            0.0
        }
    };
    let sigma = (0.5 * radius as f64).max(0.5);
    (0..n)
        .map(|x| {
            let c = at(depth, x);
            // A step to background (or off the image) is no slope.
            let step = |d: f64, v: f64| if d > 0.0 { v } else { f64::INFINITY };
            let df = step(at(depth, x + 1), at(depth, x + 1) - c);
            let db = step(at(depth, x - 1), c - at(depth, x - 1));
            let slope = match (df.is_finite(), db.is_finite()) {
                (false, false) => 0.0,
                _ if df.abs() <= db.abs() => df,
                _ => db,
            };
            let tolerance = (0.02 * c).min(0.1 * world_radius);
            let (mut sum, mut weights) = (0.0, 0.0);
            for o in -radius..=radius {
                let d = at(depth, x + o);
                let deviation = (d - (c + slope * o as f64)).abs();
                let g = (-((o * o) as f64) / (2.0 * sigma * sigma)).exp();
                let w = if d > 0.0 {
                    g * (1.0 - deviation * sharpness / tolerance).max(0.0)
                } else {
                    0.0
                };
                sum += w * at(ao, (x + o).clamp(0, n - 1));
                weights += w;
            }
            sum / weights
        })
        .collect()
}

#[test]
fn the_sharpness_scales_the_depth_term_as_its_formula_says() {
    // Every fourth column stands 0.1 proud of depth 10 (1% of the depth: half the default
    // tolerance of 2%), so its depth weight is partial; AO differs there too and is the same
    // down each column, so the vertical pass keeps the horizontal one's row.
    let ao_of = |x: u32| if x % 4 == 2 { 0.9 } else { 0.3 };
    let depth_of = |x: u32| if x % 4 == 2 { 10.1 } else { 10.0 };
    let (mut depth, mut ao) = (Vec::new(), Vec::new());
    for _y in 0..HEIGHT {
        for x in 0..WIDTH {
            depth.push(depth_of(x) as f32);
            ao.push(ao_of(x) as f32);
        }
    }
    let row_depth: Vec<f64> = (0..WIDTH).map(|x| f64::from(depth_of(x) as f32)).collect();
    let row_ao: Vec<f64> = (0..WIDTH).map(ao_of).collect();
    let extent = vk::Extent2D {
        width: WIDTH,
        height: HEIGHT,
    };
    let mut results = Vec::new();
    for sharpness in [0.0f32, 0.5, 1.0, 1.5, 4.0] {
        let blurred = blur_sized(extent, &depth, &ao, 3, (1.0, sharpness));
        let expected = blur_row(&row_depth, &row_ao, 3, 1.0, f64::from(sharpness));
        for y in 0..HEIGHT {
            for x in 0..WIDTH {
                let got = f64::from(blurred[(y * WIDTH + x) as usize]);
                let want = expected[x as usize];
                assert!(
                    (got - want).abs() < 2e-3,
                    "sharpness {sharpness} at ({x}, {y}): {got}, the formula gives {want}"
                );
            }
        }
        results.push(blurred[(HEIGHT / 2 * WIDTH + WIDTH / 2) as usize]);
    }
    // Sharper takes less from the proud columns: the pixel between them darkens down to
    // its own columns' 0.3 from sharpness 2 on (weight 1 - 0.5 s).
    assert!(results.windows(2).all(|w| w[1] <= w[0]), "{results:?}");
    assert!(results[0] - results[4] > 0.05, "{results:?}");
    assert!((results[4] - 0.3).abs() < 1e-3, "{results:?}");
}
