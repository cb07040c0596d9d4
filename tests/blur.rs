//! The bilateral blur and the one-pass denoise on synthetic input: a depth step with noisy
//! AO on one side and constant AO on the other. The constant side must not change, the noise
//! must fall, AO must not cross the step, and the result must not depend on the scene's
//! scale; both agree with their formulas computed here in f64.

mod common;

use std::sync::Arc;

use ash::vk;
use common::*;
use gpu_allocator::MemoryLocation;
use vkao::chain::{AO_FORMAT, WEIGHT_FORMAT};
use vkao::headless::{read_halves, record_readback};
use vkao::passes::blur::{BilateralBlur, BlurParams, BlurResources, BlurViews, FilterRun};
use vkao::passes::controls::ControlValues;
use vkao::passes::denoise::{DenoiseImages, DenoisePass};
use vkao::passes::temporal::{
    Accumulation, TemporalConstants, TemporalImages, TemporalParams, TemporalPass, TemporalViews,
};
use vkao::passes::{FilterOptions, Pass};
use vkao::settings::controls::Controls;
use vkao::view::Frustum;
use vkao::vk::recorder::declare;
use vkao::vk::{Access, BarrierTracker, Buffer, Context, Image, ImageDesc, Submitter};

const WIDTH: u32 = 48;
const HEIGHT: u32 = 20;

/// The projection scales the accumulation reprojects with (any: the camera stands still).
const PROJ_SCALE: [f32; 2] = [1.0, 1.5];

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

/// Which filter runs.
#[derive(Debug, Clone, Copy)]
enum Filter {
    /// The separable blur of this radius.
    Separable(u32),
    /// The one-pass denoise.
    Single,
    /// The one-pass denoise that accumulates (a still camera): a first frame, and a second
    /// one of other AO accumulated onto it when [`filter_variant`] is given one.
    Accumulating,
}

/// Uploads depth and AO, blurs with `radius` pixels for an AO radius of `world_radius`,
/// and reads the result back; both variants (shared span and direct reads) must give
/// exactly the same values.
fn blur(depth: &[f32], ao: &[f32], radius: u32, world_radius: f32) -> Vec<f32> {
    filter(depth, ao, Filter::Separable(radius), world_radius)
}

/// [`blur`] with either filter.
fn filter(depth: &[f32], ao: &[f32], filter: Filter, world_radius: f32) -> Vec<f32> {
    let extent = vk::Extent2D {
        width: WIDTH,
        height: HEIGHT,
    };
    filter_sized(extent, depth, ao, filter, (world_radius, 1.0))
}

/// [`filter`] of an image of any size, with the AO radius and the depth term's sharpness.
fn filter_sized(
    extent: vk::Extent2D,
    depth: &[f32],
    ao: &[f32],
    filter: Filter,
    constants: (f32, f32),
) -> Vec<f32> {
    filter_inputs(extent, depth, &[(ao, None)], filter, constants)
}

/// The one-pass denoise weighting each pixel's AO by `weights` (gtao's).
fn denoise_weighted(
    extent: vk::Extent2D,
    depth: &[f32],
    (ao, weights): (&[f32], &[f32]),
    constants: (f32, f32),
) -> Vec<f32> {
    filter_inputs(
        extent,
        depth,
        &[(ao, Some(weights))],
        Filter::Single,
        constants,
    )
}

/// The accumulating one-pass denoise of the frames' AO (each with its weights for a
/// weighted pass, gtao's), one frame after the other on a still camera: the last frame's
/// result.
fn accumulating_denoise(
    extent: vk::Extent2D,
    depth: &[f32],
    frames: &[(&[f32], Option<&[f32]>)],
) -> Vec<f32> {
    filter_inputs(extent, depth, frames, Filter::Accumulating, (1.0, 1.0))
}

/// Both variants of `filter` of each frame's AO (with weights, a weighted one-pass denoise;
/// every filter but the accumulating one takes the first frame alone), which must agree bit
/// for bit.
fn filter_inputs(
    extent: vk::Extent2D,
    depth: &[f32],
    frames: &[(&[f32], Option<&[f32]>)],
    filter: Filter,
    constants: (f32, f32),
) -> Vec<f32> {
    let shared = filter_variant(extent, depth, frames, filter, constants, true);
    let direct = filter_variant(extent, depth, frames, filter, constants, false);
    assert!(
        shared
            .iter()
            .zip(&direct)
            .all(|(a, b)| a.to_bits() == b.to_bits()),
        "the shared and direct variants differ ({filter:?})"
    );
    shared
}

fn filter_variant(
    extent: vk::Extent2D,
    depth: &[f32],
    frames: &[(&[f32], Option<&[f32]>)],
    filter: Filter,
    constants: (f32, f32),
    shared_span: bool,
) -> Vec<f32> {
    let weights = frames[0].1;
    let ctx = context();
    let upload = vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_DST;
    let depth_image = image(&ctx, ("depth", vk::Format::R32_SFLOAT), extent, upload);
    let input = image(&ctx, ("ao", AO_FORMAT), extent, upload);
    let temporary = image(&ctx, ("temporary", AO_FORMAT), extent, upload);
    // A weighted denoise's k_A and weights: two half floats a texel.
    let weighted = image(&ctx, ("weighted", WEIGHT_FORMAT), extent, upload);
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
    let halves = |values: &[f32]| -> Vec<u16> {
        values
            .iter()
            .map(|&k| half::f16::from_f32(k).to_bits())
            .collect()
    };
    let staging = |name, values: &[f32]| {
        let usage = vk::BufferUsageFlags::TRANSFER_SRC;
        Buffer::with_data(&ctx, name, &halves(values), usage).unwrap()
    };
    // Each frame's AO, and its k_A with weights for a weighted pass.
    let frame_staging: Vec<(Buffer, Option<Buffer>)> = frames
        .iter()
        .map(|&(ao, weights)| {
            let weighted = weights.map(|w| {
                let texels: Vec<u32> = halves(ao)
                    .iter()
                    .zip(halves(w))
                    .map(|(&k, w)| u32::from(k) | (u32::from(w) << 16))
                    .collect();
                let usage = vk::BufferUsageFlags::TRANSFER_SRC;
                Buffer::with_data(&ctx, "weighted upload", &texels, usage).unwrap()
            });
            (staging("ao upload", ao), weighted)
        })
        .collect();
    let readback = Buffer::new(
        &ctx,
        "readback",
        u64::from(extent.width * extent.height) * 2,
        vk::BufferUsageFlags::TRANSFER_DST,
        MemoryLocation::GpuToCpu,
    )
    .unwrap();
    let options = FilterOptions {
        shared_span,
        controls: false,
    };
    let blur_views = BlurViews {
        input: input.view,
        temporary: temporary.view,
        output: output.view,
    };
    let blur = BilateralBlur::new(&ctx, options, depth_image.view, blur_views).unwrap();
    let views = [depth_image.view, input.view, output.view];
    let weight_view = weights.map(|_| weighted.view);
    let denoise = DenoisePass::new(&ctx, options, views, weight_view).unwrap();
    let temporal_views = TemporalViews {
        linear_depth: depth_image.view,
        ao: input.view,
        weight: weight_view,
        motion_vectors: None,
    };
    let in_denoise = Accumulation::InDenoise {
        output: output.view,
        options,
    };
    let accumulating = TemporalPass::new(&ctx, extent, temporal_views, false, in_denoise).unwrap();
    let extent = depth_image.desc.extent;
    let mut tracker = BarrierTracker::new();
    let ids = BlurResources {
        linear_depth: depth_image.track(&mut tracker, "depth", Access::Nothing),
        input: input.track(&mut tracker, "ao", Access::Nothing),
        temporary: temporary.track(&mut tracker, "temporary", Access::Nothing),
        output: output.track(&mut tracker, "output", Access::Nothing),
        normals: None,
    };
    let weighted_id = weighted.track(&mut tracker, "weighted", Access::Nothing);
    let device = ctx.device().clone();
    let mut submitter = Submitter::new(&ctx).unwrap();
    submitter
        .run(|cmd| {
            // SAFETY: every handle is alive until run() has waited for the GPU.
            unsafe {
                // Uploads depth (first) and a frame's AO and weights.
                let upload = |tracker: &mut BarrierTracker, frame: usize| -> vkao::Result<()> {
                    let (ao, weights) = &frame_staging[frame];
                    let mut uploads = vec![(ids.input, &input, ao)];
                    if frame == 0 {
                        uploads.push((ids.linear_depth, &depth_image, &staging_depth));
                    }
                    uploads.extend(weights.as_ref().map(|s| (weighted_id, &weighted, s)));
                    for &(id, _, _) in &uploads {
                        tracker.discard(id, Access::TransferWrite);
                    }
                    tracker.record(&device, cmd);
                    for (id, image, staging) in uploads {
                        tracker.use_as(id, Access::TransferWrite)?;
                        device.cmd_copy_buffer_to_image(
                            cmd,
                            staging.raw,
                            image.raw,
                            Access::TransferWrite.info().layout,
                            &[image.copy_region(image.rect())],
                        );
                    }
                    Ok(())
                };
                upload(&mut tracker, 0)?;
                let params = |radius| BlurParams {
                    radius,
                    world_radius: constants.0,
                    sharpness: constants.1,
                    controls: ControlValues::of(&Controls::default()),
                };
                match filter {
                    Filter::Separable(radius) => {
                        for pass in [&blur.horizontal, &blur.vertical] {
                            declare(&mut tracker, &pass.uses(&ids));
                            tracker.record(&device, cmd);
                            let params = params(radius);
                            let used = vk::Rect2D {
                                offset: vk::Offset2D::default(),
                                extent,
                            };
                            let run = FilterRun {
                                extent,
                                params,
                                used,
                            };
                            pass.record(cmd, &mut tracker, &ids, &run)?;
                        }
                    }
                    Filter::Single => {
                        let images = DenoiseImages {
                            linear_depth: ids.linear_depth,
                            input: ids.input,
                            output: ids.output,
                            weight: weights.map(|_| weighted_id),
                        };
                        declare(&mut tracker, &denoise.uses(&images));
                        tracker.record(&device, cmd);
                        let run = FilterRun {
                            extent,
                            params: params(0),
                            used: vk::Rect2D {
                                offset: vk::Offset2D::default(),
                                extent,
                            },
                        };
                        denoise.record(cmd, &mut tracker, &images, &run)?;
                    }
                    Filter::Accumulating => {
                        // The two history buffers, tracked once: each frame reads the one
                        // the frame before wrote.
                        let history = accumulating.track(&mut tracker, 0);
                        for frame in 0..frames.len() {
                            if frame > 0 {
                                upload(&mut tracker, frame)?;
                            }
                            let parity = frame % 2;
                            let (history_in, history_out) = match parity {
                                0 => history,
                                _ => (history.1, history.0),
                            };
                            let images = TemporalImages {
                                linear_depth: ids.linear_depth,
                                ao: ids.input,
                                denoised: Some(ids.output),
                                history_in,
                                history_out,
                                motion_vectors: None,
                                weight: weights.map(|_| weighted_id),
                            };
                            let params = params(0);
                            // A still camera.
                            let constants = TemporalConstants {
                                previous_from_current: [
                                    [1.0, 0.0, 0.0, 0.0],
                                    [0.0, 1.0, 0.0, 0.0],
                                    [0.0, 0.0, 1.0, 0.0],
                                ],
                                extent: [extent.width, extent.height],
                                frustum: Frustum::centred(PROJ_SCALE),
                                previous_frustum: Frustum::centred(PROJ_SCALE),
                                motion_scale: [0.0; 2],
                                max_frames: 16.0,
                                history_valid: u32::from(frame > 0),
                                world_radius: params.world_radius,
                                sharpness: params.sharpness,
                                controls: params.controls,
                            };
                            declare(&mut tracker, &accumulating.uses(&images));
                            tracker.record(&device, cmd);
                            let params = TemporalParams { parity, constants };
                            accumulating.record(cmd, &mut tracker, &images, &params)?;
                        }
                    }
                }
                record_readback(
                    &device,
                    cmd,
                    &mut tracker,
                    ids.output,
                    &output,
                    &readback,
                    output.rect(),
                )?;
            }
            Ok(())
        })
        .unwrap();
    let values = read_halves(&readback).unwrap();
    drop((blur, denoise, accumulating));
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
fn the_denoise_smooths_noise_keeps_constants_and_never_crosses_a_depth_step() {
    let (depth, ao) = step_scene(1.0);
    let denoised = filter(&depth, &ao, Filter::Single, 1.0);
    for y in 0..HEIGHT {
        for x in WIDTH / 2..WIDTH {
            let k = denoised[(y * WIDTH + x) as usize];
            assert!(
                (k - 0.8).abs() < 1e-3,
                "constant side changed at ({x}, {y}): {k}"
            );
        }
    }
    let (_, before) = deviation(&ao, |x| x < WIDTH / 2);
    let (mean, after) = deviation(&denoised, |x| x < WIDTH / 2);
    assert!(after < before / 2.0, "noise {before} -> {after}");
    assert!((mean - 0.5).abs() < 0.05, "mean of the noisy side {mean}");
}

#[test]
fn an_open_plane_stays_exactly_one_under_both_filters() {
    // A plane tilted in x and in y, at a slope the blur's tolerance (2% of the depth) would
    // cut if the filters compared raw depths instead of the centre's plane.
    let depth: Vec<f32> = (0..WIDTH * HEIGHT)
        .map(|i| 10.0 + 0.15 * (i % WIDTH) as f32 + 0.1 * (i / WIDTH) as f32)
        .collect();
    let ao = vec![1.0; depth.len()];
    for f in [Filter::Single, Filter::Separable(4)] {
        let values = filter(&depth, &ao, f, 1.0);
        assert!(values.iter().all(|&k| k == 1.0), "{f:?}: {values:?}");
    }
}

/// The tent (1/2, 1, 1, 1, 1/2): the one-pass denoise's taps along an axis.
fn tent(o: i64) -> f64 {
    if o.abs() == 2 {
        0.5
    } else {
        1.0
    }
}

/// The 3 x 3 box: the accumulating one-pass denoise's taps along an axis, where the
/// history holds the pixel.
fn box3(o: i64) -> f64 {
    if o.abs() <= 1 {
        1.0
    } else {
        0.0
    }
}

/// The one-pass denoise of `glsl/denoise.comp`, in f64: each pixel's mean over its 5 x 5
/// neighbours under `taps` along each axis ([`tent`], or accumulating [`box3`], 0 beyond 1) times the depth term
/// against the centre's plane (and the pixels' weights, if given), and the mean of those
/// weights under the taps alone (1 without; 0 for background, whose value is 1).
fn denoise_terms(
    depth: &[f64],
    (ao, pixel_weights): (&[f64], Option<&[f64]>),
    (width, height): (i64, i64),
    (world_radius, taps): (f64, fn(i64) -> f64),
) -> Vec<(f64, f64)> {
    let at = |v: &[f64], x: i64, y: i64| {
        if (0..width).contains(&x) && (0..height).contains(&y) {
            v[(y * width + x) as usize]
        } else {
            0.0
        }
    };
    // The smaller step to a neighbour on geometry; none: 0.
    let slope = |c: f64, ahead: f64, behind: f64| {
        let df = if ahead > 0.0 {
            ahead - c
        } else {
            f64::INFINITY
        };
        let db = if behind > 0.0 {
            c - behind
        } else {
            f64::INFINITY
        };
        match (df.is_finite(), db.is_finite()) {
            (false, false) => 0.0,
            _ if df.abs() <= db.abs() => df,
            _ => db,
        }
    };
    let mut out = Vec::new();
    for y in 0..height {
        for x in 0..width {
            let c = at(depth, x, y);
            if c <= 0.0 {
                out.push((1.0, 0.0));
                continue;
            }
            let sx = slope(c, at(depth, x + 1, y), at(depth, x - 1, y));
            let sy = slope(c, at(depth, x, y + 1), at(depth, x, y - 1));
            let tolerance = (0.02 * c).min(0.1 * world_radius);
            let (mut sum, mut weights, mut spatial) = (0.0, 0.0, 0.0);
            for dy in -2..=2 {
                for dx in -2..=2 {
                    let d = at(depth, x + dx, y + dy);
                    let plane = c + sx * dx as f64 + sy * dy as f64;
                    let w = if d > 0.0 {
                        taps(dx) * taps(dy) * (1.0 - (d - plane).abs() / tolerance).max(0.0)
                    } else {
                        0.0
                    };
                    spatial += w;
                    // A weighted denoise also weighs each pixel's weight.
                    let w = w * pixel_weights.map_or(1.0, |v| at(v, x + dx, y + dy));
                    sum += w * at(ao, x + dx, y + dy);
                    weights += w;
                }
            }
            out.push(((sum / weights).clamp(0.0, 1.0), weights / spatial));
        }
    }
    out
}

/// 29 x 21 (the last groups partial): a floor rising in y, a box on it 0.06 nearer (partial
/// depth weights across its rim: the tolerance is R / 10 = 0.1), a post 20% nearer (a step
/// no weight crosses), a background notch, noisy AO and noisy weights (0.05 to 2).
struct FormulaScene {
    extent: vk::Extent2D,
    depth: Vec<f32>,
    ao: Vec<f32>,
    weights: Vec<f32>,
}

impl FormulaScene {
    fn new() -> FormulaScene {
        let (width, height) = (29u32, 21u32);
        let mut state = 4242u32;
        let mut noise = || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (state >> 8) as f32 / (1u32 << 24) as f32
        };
        let (mut depth, mut ao, mut weights) = (Vec::new(), Vec::new(), Vec::new());
        for y in 0..height {
            for x in 0..width {
                let floor = 12.0 - 0.08 * y as f32;
                let d = if (3..6).contains(&x) && y < 7 {
                    0.0
                } else if (10..20).contains(&x) && (6..15).contains(&y) {
                    floor - 0.06
                } else if (24..26).contains(&x) {
                    floor * 0.8
                } else {
                    floor
                };
                depth.push(d);
                ao.push(noise());
                weights.push(0.05 + 1.95 * noise());
            }
        }
        FormulaScene {
            extent: vk::Extent2D { width, height },
            depth,
            ao,
            weights,
        }
    }

    /// The formula of the denoise of `ao`, with `weights` if given, from what the GPU saw:
    /// depth as f32, AO and weights as half floats.
    fn formula(&self, ao: &[f32], weights: Option<&[f32]>) -> Vec<f64> {
        let terms = self.terms(ao, weights, tent);
        terms.into_iter().map(|(k, _)| k).collect()
    }

    /// [`denoise_terms`] of `ao` under `taps`, from what the GPU saw.
    fn terms(&self, ao: &[f32], weights: Option<&[f32]>, taps: fn(i64) -> f64) -> Vec<(f64, f64)> {
        let halves = |v: &[f32]| -> Vec<f64> {
            v.iter()
                .map(|&k| f64::from(half::f16::from_f32(k)))
                .collect()
        };
        let depth: Vec<f64> = self.depth.iter().map(|&d| f64::from(d)).collect();
        let weights = weights.map(halves);
        let size = (i64::from(self.extent.width), i64::from(self.extent.height));
        denoise_terms(&depth, (&halves(ao), weights.as_deref()), size, (1.0, taps))
    }

    /// Every pixel of `got` is `want` to a half float's precision (2^-11 relative), and
    /// background exactly 1.
    fn assert_matches(&self, got: &[f32], want: &[f64]) {
        let width = self.extent.width;
        for (i, (&g, &w)) in got.iter().zip(want).enumerate() {
            let (x, y) = (i as u32 % width, i as u32 / width);
            assert!(
                (f64::from(g) - w).abs() < 1e-3,
                "({x}, {y}): {g}, the formula gives {w}"
            );
            if self.depth[i] == 0.0 {
                assert_eq!(g, 1.0, "background at ({x}, {y})");
            }
        }
    }
}

#[test]
fn the_denoise_is_its_formula_at_steps_slopes_borders_and_background() {
    let scene = FormulaScene::new();
    let got = filter_sized(
        scene.extent,
        &scene.depth,
        &scene.ao,
        Filter::Single,
        (1.0, 1.0),
    );
    scene.assert_matches(&got, &scene.formula(&scene.ao, None));
}

#[test]
fn the_weighted_denoise_is_its_formula_and_keeps_an_open_plane_exactly_one() {
    let scene = FormulaScene::new();
    let inputs = (scene.ao.as_slice(), scene.weights.as_slice());
    let got = denoise_weighted(scene.extent, &scene.depth, inputs, (1.0, 1.0));
    scene.assert_matches(&got, &scene.formula(&scene.ao, Some(&scene.weights)));
    // The weights change the result (they are not all alike)...
    let plain = filter_sized(
        scene.extent,
        &scene.depth,
        &scene.ao,
        Filter::Single,
        (1.0, 1.0),
    );
    let moved = got.iter().zip(&plain).filter(|(a, b)| a != b).count();
    assert!(moved > got.len() / 2, "{moved} pixels moved");
    // ...weights of 1 change nothing, bit for bit...
    let ones = vec![1.0; scene.ao.len()];
    let inputs = (scene.ao.as_slice(), ones.as_slice());
    let unit = denoise_weighted(scene.extent, &scene.depth, inputs, (1.0, 1.0));
    assert!(unit
        .iter()
        .zip(&plain)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
    // ...and AO of 1 stays exactly 1 under any weights.
    let open = vec![1.0; scene.ao.len()];
    let inputs = (open.as_slice(), scene.weights.as_slice());
    let got = denoise_weighted(scene.extent, &scene.depth, inputs, (1.0, 1.0));
    assert!(got.iter().all(|&k| k == 1.0), "{got:?}");
}

#[test]
fn the_accumulating_denoise_is_its_formula_and_averages_a_still_cameras_frames() {
    let scene = FormulaScene::new();
    // A second frame of other AO and weights.
    let later: Vec<f32> = scene.ao.iter().map(|k| (k * 7.3 + 0.2).fract()).collect();
    let later_weights: Vec<f32> = scene.weights.iter().map(|w| 2.05 - w).collect();
    for weighted in [false, true] {
        let pick = |w: &[f32]| weighted.then_some(w.to_vec());
        let (w_first, w_later) = (pick(&scene.weights), pick(&later_weights));
        let frames = [
            (scene.ao.as_slice(), w_first.as_deref()),
            (later.as_slice(), w_later.as_deref()),
        ];
        // A first frame is the frame alone's denoise (the tent), bit for bit...
        let first = scene.terms(&scene.ao, w_first.as_deref(), tent);
        let alone = filter_inputs(
            scene.extent,
            &scene.depth,
            &frames[..1],
            Filter::Single,
            (1.0, 1.0),
        );
        let got = accumulating_denoise(scene.extent, &scene.depth, &frames[..1]);
        assert!(got
            .iter()
            .zip(&alone)
            .all(|(a, b)| a.to_bits() == b.to_bits()));
        // ...and the second, of a pixel seen twice, adds its own mean under the 3 x 3 box:
        // the two frames' mean, with weights the mean of their numerators (k_A times the
        // taps' mean weight) over that of their weights.
        let second = scene.terms(&later, w_later.as_deref(), box3);
        let both: Vec<f64> = first
            .iter()
            .zip(&second)
            .map(|(&(a, wa), &(b, wb))| match weighted {
                false => (a + b) / 2.0,
                true if wa + wb > 0.0 => (a * wa + b * wb) / (wa + wb),
                true => 1.0,
            })
            .collect();
        let got = accumulating_denoise(scene.extent, &scene.depth, &frames);
        scene.assert_matches(&got, &both);
    }
    // Frames of AO 1 stay exactly 1.
    let open = vec![1.0; scene.ao.len()];
    let frames = [(open.as_slice(), Some(scene.weights.as_slice())); 3];
    let got = accumulating_denoise(scene.extent, &scene.depth, &frames);
    assert!(got.iter().all(|&k| k == 1.0), "{got:?}");
}

#[test]
fn the_blur_is_the_same_at_every_scene_scale() {
    let (depth, ao) = step_scene(1.0);
    for f in [Filter::Separable(4), Filter::Single] {
        same_at_every_scale(&depth, &ao, f);
    }
}

fn same_at_every_scale(depth: &[f32], ao: &[f32], f: Filter) {
    let reference = filter(depth, ao, f, 1.0);
    for scale in [1e-3, 1e3] {
        let (scaled_depth, _) = step_scene(scale);
        let scaled = filter(&scaled_depth, ao, f, scale);
        let worst = reference
            .iter()
            .zip(&scaled)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        assert!(worst < 1e-5, "{f:?} at scale {scale}: differs by {worst}");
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
    for f in [Filter::Separable(6), Filter::Single] {
        let blurred = filter(&depth, &ao, f, 1.0);
        for y in 0..HEIGHT {
            for x in 20..28 {
                assert_eq!(blurred[(y * WIDTH + x) as usize], 1.0, "{f:?}");
            }
            for x in 28..WIDTH {
                let k = blurred[(y * WIDTH + x) as usize];
                assert!((k - 0.8).abs() < 1e-3, "{f:?} at ({x}, {y}): {k}");
            }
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
    let filters = [1, 4, 32].map(Filter::Separable);
    for f in filters.into_iter().chain([Filter::Single]) {
        // filter_sized asserts that the shared span (tile) and direct reads agree bit for
        // bit.
        let blurred = filter_sized(extent, &depth, &ao, f, (1.0, 1.0));
        let mut changed = 0;
        for (i, &k) in blurred.iter().enumerate() {
            if depth[i] == 0.0 {
                assert_eq!(k, 1.0, "background must stay exactly 1 ({f:?})");
            } else {
                assert!((0.0..=1.0).contains(&k), "{f:?}: {k}");
                changed += usize::from(k != ao[i]);
            }
        }
        assert!(changed > blurred.len() / 2, "{f:?}: the filter did nothing");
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
        let blurred = filter_sized(extent, &depth, &ao, Filter::Separable(3), (1.0, sharpness));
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
