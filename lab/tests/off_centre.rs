//! Off-centre projections (asymmetric frusta, TAA jitter): a view whose axis lands away from
//! its centre is the matching part of a wider centred view, for every method and for the
//! reference, and a jittered frame stays as accurate against its own reference.

#[path = "../../tests/common/mod.rs"]
mod common;

use common::*;
use vkao::headless::Scene;
use vkao::settings::{AoSettings, FrameSettings};
use vkao::view::Projection;
use vkao::Method;
use vkao_lab::reference::{render_reference, ReferenceSettings};
use vkao_lab::report::metrics::compare;

const WIDE: (u32, u32) = (128, 72);

/// The boxes' default view at `WIDE`, and the same camera seeing only the lower-right
/// quarter of it: half the size, half the field's tangent, its axis at the top-left corner.
fn wide_and_quarter() -> (Scene, FrameSettings, FrameSettings) {
    let (scene, wide) = boxes_view(WIDE.0, WIDE.1);
    let view = scene.default_view;
    let half_tan = (view.projection.fov_y_degrees.to_radians() * 0.5).tan() * 0.5;
    let quarter = FrameSettings {
        width: WIDE.0 / 2,
        height: WIDE.1 / 2,
        projection: Projection {
            fov_y_degrees: 2.0 * half_tan.atan().to_degrees(),
            ..view.projection
        },
        off_centre: [-1.0, -1.0],
        ..wide
    };
    (scene, wide, quarter)
}

/// The lower-right quarter of a `WIDE` image.
fn lower_right<T: Copy>(wide: &[T]) -> Vec<T> {
    let (w, h) = (WIDE.0 as usize, WIDE.1 as usize);
    wide.chunks_exact(w)
        .skip(h / 2)
        .flat_map(|row| &row[w / 2..])
        .copied()
        .collect()
}

#[test]
fn an_off_centre_view_is_the_part_of_a_centred_one_it_shows() {
    let (scene, wide, quarter) = wide_and_quarter();
    let ao = AoSettings {
        methods: Method::ALL.to_vec(),
        radius: scene.default_view.radius,
        ..AoSettings::default()
    };
    let (whole, part) = (
        render(&scene.mesh, wide, ao.clone()),
        render(&scene.mesh, quarter, ao),
    );
    let depth = lower_right(&whole.linear_depth);
    let depth_error = depth
        .iter()
        .zip(&part.linear_depth)
        .map(|(a, b)| ((a - b) / a.max(1e-6)).abs())
        .fold(0.0f32, f32::max);
    // Rasterised through another matrix: D32's last bits differ (1.5e-5 here).
    assert!(
        depth_error < 1e-4,
        "relative depth difference {depth_error}"
    );
    for ((method, a), (_, b)) in whole.ao.iter().zip(&part.ao) {
        let a = lower_right(a);
        let differences: Vec<f32> = a.iter().zip(b).map(|(x, y)| (x - y).abs()).collect();
        let largest = differences.iter().copied().fold(0.0f32, f32::max);
        let mean = differences.iter().sum::<f32>() / differences.len() as f32;
        println!("{method:?}: largest difference {largest:.5}, mean {mean:.6}");
        // The same pixels see the same depths through another matrix: what differs is the
        // last bits of each reconstructed point (here at most 0.0024, 1e-5 on average).
        assert!(mean < 5e-5, "{method:?}: mean difference {mean}");
        assert!(largest < 0.005, "{method:?}: largest difference {largest}");
    }
}

#[test]
fn the_reference_and_gtao_agree_on_an_off_centre_view() {
    let (scene, wide, quarter) = wide_and_quarter();
    let radius = scene.default_view.radius;
    let reference = ReferenceSettings::uncached(256, 1);
    let whole = render_reference(&scene.mesh, &wide, radius, &reference).unwrap();
    let part = render_reference(&scene.mesh, &quarter, radius, &reference).unwrap();
    let result = render(
        &scene.mesh,
        quarter,
        AoSettings {
            methods: vec![Method::Gtao],
            radius,
            ..AoSettings::default()
        },
    );
    let (w, h) = (quarter.width as usize, quarter.height as usize);
    // The two references trace other rays through the same pixels: they agree within
    // their noise (0.002 RMSE each at 256 rays).
    let crop = lower_right(&whole.k);
    let between = compare(&part.k, &crop, &result.linear_depth, w, h);
    let noise = between.interior.rmse.unwrap();
    let gtao = compare(&result.ao[0].1, &part.k, &result.linear_depth, w, h);
    assert!(gtao.interior.pixels > w * h / 4);
    let error = gtao.interior.rmse.unwrap();
    println!("references {noise:.4} apart; gtao {error:.4} from the off-centre one");
    assert!(noise < 0.01, "the references differ by {noise}");
    // The centred view's target on the boxes (lab/tests/accuracy.rs).
    assert!(error < 0.035, "gtao RMSE {error}");
}

#[test]
fn accumulation_through_a_taa_jitter_stays_as_accurate_as_without() {
    let (width, height) = (160, 90);
    let (scene, frame) = boxes_view(width, height);
    let view = scene.default_view;
    let ao = AoSettings {
        methods: vec![Method::Gtao],
        radius: view.radius,
        temporal_frames: 16,
        ..AoSettings::default()
    };
    let reference = ReferenceSettings::uncached(256, 1);
    let truth = render_reference(&scene.mesh, &frame, view.radius, &reference).unwrap();
    // A TAA's jitter: the R2 sequence over a pixel.
    let jitter = |i: u32| {
        let r2 = |a: f64| (0.5 + a * f64::from(i)).fract() - 0.5;
        [r2(0.754_877_7), r2(0.569_840_3)]
    };
    let settled = |jittered: bool| {
        let ctx = context();
        let mut run = vkao::headless::Frame::new(&ctx, &scene.mesh, frame, ao.clone()).unwrap();
        let mut last = None;
        for i in 0..32 {
            if jittered {
                run.set_jitter(jitter(i)).unwrap();
            }
            run.set_frame_index(i);
            last = Some(run.render().unwrap());
        }
        drop(run);
        assert_no_validation_messages(&ctx);
        let last = last.unwrap();
        let (w, h) = (width as usize, height as usize);
        compare(&last.ao[0].1, &truth.k, &last.linear_depth, w, h)
            .interior
            .rmse
            .unwrap()
    };
    let (still, jittered) = (settled(false), settled(true));
    println!("settled gtao RMSE: {still:.4} still, {jittered:.4} jittered");
    // The history, kept on the unjittered grid, averages each pixel's jittered samples
    // (0.0182 against 0.0183 still; 0.0195 when the history followed the jitter, resampled
    // bilinearly every frame).
    assert!(jittered < still + 0.0005, "{jittered} against {still}");
}
