//! The artistic controls on rendered images: each of power, intensity and fade (and all
//! together) gives, pixel for pixel, its formula applied to the image rendered without it,
//! wherever it is applied (the blur's vertical pass, the half-resolution upsample, or a
//! pass of its own without either); the defaults, given explicitly, give the same images
//! bit for bit and record no extra pass; the blur's sharpness changes the blurred image
//! alone. (The sharpness against its formula, on synthetic input, is in `tests/blur.rs`.)

mod common;

use common::*;
use vkao::headless::FrameResult;
use vkao::headless::Scene;
use vkao::settings::controls::{Controls, Fade};
use vkao::settings::resolution::Resolution;
use vkao::settings::AoSettings;
use vkao::settings::FrameSettings;
use vkao::{Method, PassId};

/// The courtyard at 96 x 54 with every method, with `controls`, a blur radius, a resolution
/// and temporal accumulation (a first frame).
fn courtyard_with(
    controls: Controls,
    blur_radius: u32,
    (resolution, temporal_frames): (Resolution, u32),
) -> FrameResult {
    let scene = Scene::builtin("courtyard").unwrap();
    let view = scene.default_view;
    let frame = FrameSettings {
        guard_band: 8,
        ..FrameSettings::new(96, 54, view.camera, view.projection)
    };
    let ao = AoSettings {
        methods: Method::ALL.to_vec(),
        radius: view.radius,
        controls,
        blur_radius,
        resolution,
        temporal_frames,
        ..AoSettings::default()
    };
    render(&scene.mesh, frame, ao)
}

/// [`courtyard_with`] the default blur at full resolution.
fn courtyard(controls: Controls) -> FrameResult {
    courtyard_with(controls, 4, (Resolution::Full, 0))
}

fn names(result: &FrameResult) -> Vec<PassId> {
    result.pass_times.iter().map(|p| p.pass).collect()
}

#[test]
fn each_control_is_its_formula_applied_to_the_plain_image_wherever_it_is_applied() {
    let off = Controls::default();
    // (blur radius, resolution and accumulation, whether the controls have a pass of their
    // own): applied by the one-pass denoise, by their own pass, by the upsample, by the
    // accumulating denoise (after the accumulation).
    let places = [
        (4, (Resolution::Full, 0), false),
        (0, (Resolution::Full, 0), true),
        (4, (Resolution::Half, 0), false),
        (4, (Resolution::Full, 16), false),
    ];
    for (blur_radius, resolution, own_pass) in places {
        let plain = courtyard_with(off, blur_radius, resolution);
        let depth = &plain.linear_depth;
        let mut seen: Vec<f32> = depth.iter().copied().filter(|&d| d > 0.0).collect();
        seen.sort_by(f32::total_cmp);
        // A fade across the middle half of the depths in view, so that every part shows.
        let fade = Fade {
            near: f64::from(seen[seen.len() / 4]),
            far: f64::from(seen[3 * seen.len() / 4]),
        };
        let cases = [
            Controls { power: 2.2, ..off },
            Controls { power: 0.5, ..off },
            Controls {
                intensity: 0.6,
                ..off
            },
            // Above 1: clamps at 0 where the occlusion is strong.
            Controls {
                intensity: 3.0,
                ..off
            },
            Controls {
                fade: Some(fade),
                ..off
            },
            Controls {
                power: 1.5,
                intensity: 0.8,
                fade: Some(fade),
                ..off
            },
        ];
        for controls in cases {
            let controlled = courtyard_with(controls, blur_radius, resolution);
            let place = format!("blur {blur_radius}, {resolution:?}: {controls:?}");
            for ((method, before), (_, after)) in plain.ao.iter().zip(&controlled.ao) {
                let mut changed = 0;
                for (i, (&k, &out)) in before.iter().zip(after).enumerate() {
                    if depth[i] <= 0.0 {
                        assert_eq!(out, 1.0, "{method:?} {place}: background pixel {i}");
                        continue;
                    }
                    let (k, d) = (f64::from(k), f64::from(depth[i]));
                    let want = controls.apply(k, d);
                    // The result is stored as a half float: within half a unit of [0.5, 1).
                    // A blur or upsample applies the formula before the half-float rounding
                    // of its input that `k` went through: within that half unit times the
                    // formula's slope more.
                    let slope_to = |x: f64| {
                        let x = x.clamp(0.0, 1.0);
                        if x == k {
                            0.0
                        } else {
                            ((controls.apply(x, d) - want) / (x - k)).abs()
                        }
                    };
                    let slope = slope_to(k - 2.5e-4).max(slope_to(k + 2.5e-4));
                    let tolerance = if own_pass {
                        3e-4
                    } else {
                        3e-4 + 2.5e-4 * slope
                    };
                    assert!(
                        (f64::from(out) - want).abs() < tolerance,
                        "{method:?} {place} pixel {i}: {k} -> {out}, the formula gives {want}"
                    );
                    changed += usize::from(f64::from(out) != k);
                }
                // Every control moves the occluded pixels (those in the fade's range: the
                // middle half of the depths, and beyond).
                let occluded = before.iter().filter(|&&k| k < 0.99).count();
                assert!(
                    occluded > 0 && changed * 3 > occluded,
                    "{method:?} {place}: {changed} of {occluded} occluded pixels changed"
                );
            }
            let own = names(&controlled)
                .into_iter()
                .filter(|p| matches!(p, PassId::Controls(_)))
                .count();
            assert_eq!(own, if own_pass { Method::ALL.len() } else { 0 }, "{place}");
            // Elsewhere they change no pass list: the last pass applies them.
            if !own_pass {
                assert_eq!(names(&controlled), names(&plain), "{place}");
            }
        }
    }
}

#[test]
fn the_defaults_given_explicitly_change_nothing() {
    let plain = courtyard(Controls::default());
    let explicit = courtyard(Controls {
        power: 1.0,
        intensity: 1.0,
        fade: None,
        blur_sharpness: 1.0,
    });
    assert_eq!(names(&plain), names(&explicit));
    assert!(!names(&plain)
        .iter()
        .any(|p| matches!(p, PassId::Controls(_))));
    for ((_, a), (_, b)) in plain.ao.iter().zip(&explicit.ao) {
        assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()));
    }
}

#[test]
fn the_blur_sharpness_changes_the_blur_alone() {
    let plain = courtyard(Controls::default());
    let loose = courtyard(Controls {
        blur_sharpness: 0.0,
        ..Controls::default()
    });
    // No pass of its own: the blur's depth term takes it.
    assert_eq!(names(&plain), names(&loose));
    for ((method, a), (_, b)) in plain.ao.iter().zip(&loose.ao) {
        let differ = a.iter().zip(b).filter(|(x, y)| x != y).count();
        assert!(differ > a.len() / 20, "{method:?}: {differ} pixels changed");
        for (i, &d) in plain.linear_depth.iter().enumerate() {
            if d <= 0.0 {
                assert_eq!(b[i], 1.0, "background stays 1");
            }
        }
    }
}
