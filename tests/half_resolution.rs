//! Half-resolution AO (`AoSettings::resolution`): linear depth downsampled to the nearest
//! geometry of each 2 x 2 block, every method's kernel, accumulation and blur at half size,
//! and a depth-aware upsample. An open plane and background stay exactly 1 after the
//! upsample; on a step seen from above (two planes, the closed form known), AO crosses the
//! step in neither direction; the accumulation runs at half size too; everything with
//! validation on.

mod common;

use common::*;
use glam::DVec3;
use vkao::headless::Frame;
use vkao::settings::denoise::Denoise;
use vkao::settings::preset::Preset;
use vkao::settings::resolution::Resolution;
use vkao::settings::AoSettings;
use vkao::view::Camera;
use vkao::{Method, PassId};

/// Whether pixel `i` of a `width` x `height` image is more than `margin` pixels from any
/// background pixel (by rows and columns).
fn inside(depth: &[f32], width: u32, height: u32, i: usize, margin: i64) -> bool {
    let (x, y) = ((i as u32 % width) as i64, (i as u32 / width) as i64);
    (-margin..=margin).all(|dy| {
        (-margin..=margin).all(|dx| {
            let (nx, ny) = (x + dx, y + dy);
            let on = nx >= 0 && ny >= 0 && nx < i64::from(width) && ny < i64::from(height);
            !on || depth[(ny * i64::from(width) + nx) as usize] > 0.0
        })
    })
}

#[test]
fn an_open_plane_and_background_stay_exactly_one_at_half_resolution() {
    // A slightly turned square, filling the view (camera at 3) or leaving background
    // around it (camera at 6), at odd and even sizes (the half images round up; the last
    // half column and row then cover one full pixel).
    let mesh = square(DVec3::ZERO, DVec3::X, DVec3::Y, 2.0);
    for (distance, (width, height)) in [(1.5, (45, 31)), (6.0, (45, 31)), (6.0, (64, 40))] {
        let camera = Camera::new(DVec3::new(0.2, -0.1, distance), DVec3::ZERO, DVec3::Y);
        let s = settings(width, height, camera, projection(60.0, 0.1, None, true));
        for blur_radius in [0, 4] {
            let ao = AoSettings {
                methods: Method::ALL.to_vec(),
                radius: 0.5,
                blur_radius,
                resolution: Resolution::Half,
                ..AoSettings::default()
            };
            let result = render(&mesh, s, ao);
            let depth = &result.linear_depth;
            let seen = depth.iter().filter(|&&d| d > 0.0).count();
            assert_eq!(seen == depth.len(), distance < 2.0);
            for (method, values) in &result.ao {
                let case =
                    format!("{method:?} at {distance}, {width}x{height}, blur {blur_radius}");
                for (i, &k) in values.iter().enumerate() {
                    // Exactly 1 on background and on the plane two pixels (one half pixel)
                    // from its silhouette; next to it, where the nearest of a 2 x 2 block
                    // is another corner than on the rest of the plane (a step of the
                    // plane's slope), within 0.005 (measured: hbao 0.996).
                    if depth[i] <= 0.0 || inside(depth, width, height, i, 2) {
                        assert_eq!(k, 1.0, "{case}: pixel {i}");
                    } else {
                        assert!(k > 0.995, "{case}: pixel {i}: {k}");
                    }
                }
            }
        }
    }
}

#[test]
fn the_upsample_does_not_carry_ao_across_a_depth_step() {
    // The step of `tests/horizon.rs`: a floor and a block top 0.3 R nearer the camera.
    let mesh = step_scene(0.3);
    let camera = step_camera();
    // 0.05 world units per pixel: R spans 20 full pixels, 10 half pixels.
    let (width, height, fov) = (96, 64, 6.0);
    let s = settings(width, height, camera, projection(fov, 0.5, None, true));
    let frame = |resolution, method| {
        let ao = AoSettings {
            methods: vec![method],
            radius: 1.0,
            resolution,
            // Both resolutions with the separable blur (what half resolution runs), so that
            // the difference is the upsample's.
            denoise: Denoise::Separable,
            ..AoSettings::from_preset(Preset::High)
        };
        render(&mesh, s, ao).ao[0].1.clone()
    };
    let table: Vec<f64> = (0..=600)
        .map(|i| step_truth(f64::from(i) * 0.002, 0.3, 1.0))
        .collect();
    let points: Vec<DVec3> = (0..(width * height) as usize)
        .map(|i| surface_point(&mesh, &camera, fov, width, height, i).expect("covered"))
        .collect();
    for method in [Method::Gtao, Method::Hbao] {
        let (full, half) = (
            frame(Resolution::Full, method),
            frame(Resolution::Half, method),
        );
        // Rows of floor pixels by their distance from the step, in full pixels (0.05 R).
        let mut rows = vec![(0.0, 0.0, 0.0, 0usize); 24];
        let (mut top, mut open) = (0, 0);
        for (i, p) in points.iter().enumerate() {
            if p.y > 0.15 {
                // The block's top: open, exactly 1 at full resolution (but within a few
                // pixels of the step and of the image border, where it is nearly 1), and so
                // at half resolution; a floor value carried up across the step would darken
                // it.
                top += 1;
                if full[i] == 1.0 {
                    open += 1;
                    assert_eq!(half[i], 1.0, "{method:?} top pixel {i}: {}", half[i]);
                }
                let case = format!("{method:?} top pixel {i}: {} at full resolution", full[i]);
                assert!(half[i] > full[i] - 0.02, "{case}, {} at half", half[i]);
            } else if p.z < 1.2 {
                let row = &mut rows[(p.z / 0.05) as usize];
                row.0 += f64::from(half[i]);
                row.1 += f64::from(full[i]);
                row.2 += table[((p.z / 0.002) as usize).min(600)];
                row.3 += 1;
            }
        }
        // The floor's rows next to the step keep their contact shadow: a top value of 1
        // carried down would brighten them towards 1. Each row's mean at half resolution is
        // within 0.04 of full resolution's, and no brighter in the two rows at the step;
        // against the closed form, within 0.03 from the third row on (both resolutions
        // are 0.1 to 0.12 bright in the first: gtao's first sample past the edge).
        // Measured, gtao: 0.675, 0.695, 0.734 against full resolution's 0.690, 0.723,
        // 0.761 and the closed form's 0.566, 0.645, 0.713.
        for (r, (half, full, truth, n)) in rows.iter().enumerate() {
            let n = *n as f64;
            let (half, full, truth) = (half / n, full / n, truth / n);
            let case = format!(
                "{method:?} row {r}: half {half:.3}, full {full:.3}, closed form {truth:.3}"
            );
            assert!((half - full).abs() < 0.04, "{case}");
            assert!(r >= 2 || half < full + 0.01, "{case}");
            assert!(
                (half - truth).abs() < if r < 2 { 0.13 } else { 0.03 },
                "{case}"
            );
        }
        assert!(
            open > top / 2,
            "{method:?}: {open} of {top} top pixels open"
        );
    }
}

#[test]
fn the_accumulation_and_the_blur_run_at_half_resolution() {
    let scene = vkao::headless::Scene::builtin("boxes").unwrap();
    let view = scene.default_view;
    let s = vkao::settings::FrameSettings {
        guard_band: 8,
        ..settings(60, 34, view.camera, view.projection)
    };
    let ao = AoSettings {
        methods: vec![Method::Gtao, Method::Hemi],
        radius: view.radius,
        temporal_frames: 4,
        resolution: Resolution::Half,
        ..AoSettings::default()
    };
    let ctx = context();
    {
        let mut frame = Frame::new(&ctx, &scene.mesh, s, ao.clone()).unwrap();
        let mut last = None;
        for _ in 0..4 {
            last = Some(frame.render().unwrap());
        }
        let result = last.unwrap();
        let names: Vec<PassId> = result.pass_times.iter().map(|p| p.pass).collect();
        let m = Method::Gtao;
        let gtao = [
            PassId::Kernel(m),
            // Half resolution denoises with the separable blur, whatever `denoise` says.
            PassId::Temporal(m),
            PassId::BlurHorizontal(m),
            PassId::BlurVertical(m),
            PassId::Upsample(m),
        ];
        // The prepass writes linear depth itself: no linearisation pass.
        assert_eq!(&names[..2], [PassId::Prepass, PassId::Downsample]);
        assert_eq!(&names[2..7], gtao);
        for (method, values) in &result.ao {
            assert!(values.iter().all(|k| (0.0..=1.0).contains(k)), "{method:?}");
            assert!(
                values.iter().any(|&k| k < 0.8),
                "{method:?}: the boxes occlude"
            );
            for (k, d) in values.iter().zip(&result.linear_depth) {
                if *d <= 0.0 {
                    assert_eq!(*k, 1.0, "background");
                }
            }
        }
    }
    assert_no_validation_messages(&ctx);
}
