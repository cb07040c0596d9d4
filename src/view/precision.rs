//! What 32-bit floats can hold of a view: the checks that refuse, or warn about, a
//! configuration whose depth or lengths f32 cannot represent well enough for AO.
//!
//! Everything here is computed in f64 on the host from the view and the scene's bounding box,
//! before any work. Three figures, each conservative (the farthest geometry is taken as the
//! bounding box's farthest corner, capped by a finite far plane):
//!
//! - **Depth step**: the relative step `dL / L` between neighbouring 32-bit depth values at
//!   the farthest geometry. Reversed Z keeps it at f32's 2^-24 everywhere; standard Z stores
//!   `d = 1 - n / L` (about), whose steps below 1 are 2^-24 apart, so `dL / L = 2^-24 L / n`.
//! - **Pixel step**: that depth step against the width one pixel covers at the same depth
//!   (`L * fov / height`): above about 0.1, an open plane seen through a narrow field of view
//!   turns into a staircase that the horizon methods read as occluders.
//! - **Lengths**: the kernels square and multiply lengths (R, sample offsets, cross products
//!   of neighbouring positions), so the farthest geometry and R must stay well inside f32's
//!   range.
//!
//! The limits were measured with `vkao stress` (its "precision" rows): everything below a
//! warning limit stays within the matrix's 2e-3 of the exact view.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::figures::{compact, fixed};
use crate::view::{Bounds, Far, FrameSettings};

/// Depth step above which a view is only approximately right: a warning.
pub const WARN_DEPTH_STEP: f64 = 1e-3;
/// Depth step from which geometry is lost to the far plane and depth is off by a quarter or
/// more: refused.
pub const MAX_DEPTH_STEP: f64 = 0.25;
/// Pixel step above which open planes start to darken in `hbao` and `gtao` (by about 1% at
/// their worst pixel): a warning.
pub const WARN_PIXEL_STEP: f64 = 0.1;
/// Pixel step from which one depth step spans four pixels' width (open planes darken by 10%
/// and more at their worst pixels): refused.
pub const MAX_PIXEL_STEP: f64 = 4.0;
/// The farthest geometry, in world units, that the kernels' squared lengths can hold (the
/// images change from about 1e11).
pub const MAX_DISTANCE: f64 = 2e10;
/// The nearest "farthest geometry" (the whole scene's depth), in world units: below it the
/// kernels' squared and multiplied lengths leave f32's normal range (the images change from
/// about 1e-9 on lavapipe; a device that flushes denormals to zero may do worse).
pub const MIN_DISTANCE: f64 = 1e-8;
/// The largest R, in world units (R squared overflows f32 beyond about 1.8e19; any R
/// beyond the scene's size gives the same image).
pub const MAX_RADIUS: f64 = 1e18;
/// The smallest R, in world units: R squared stays in f32's normal range (below about
/// 1.1e-19 it is denormal or zero, and every kernel reads total occlusion).
pub const MIN_RADIUS: f64 = 1e-18;

/// f32's relative precision: the step between neighbouring values in [0.5, 1).
const F32_STEP: f64 = 1.0 / (1u64 << 24) as f64;

/// The precision figures of a view (see the module's notes).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Precision {
    /// Distance from the eye to the farthest geometry (the bounding box's farthest corner,
    /// capped by a finite far plane), world units.
    pub farthest: f64,
    /// Relative step of stored depth at that distance.
    pub depth_step: f64,
    /// That step against the width of one pixel at that distance.
    pub pixel_step: f64,
}

impl Precision {
    /// The figures of `frame` looking at geometry within `bounds`.
    pub fn of(frame: &FrameSettings, bounds: &Bounds) -> Precision {
        let eye = frame.camera.eye;
        let farthest_corner = (0..8)
            .map(|i| {
                let pick = |bit: usize, lo: f64, hi: f64| if i & bit == 0 { lo } else { hi };
                glam::DVec3::new(
                    pick(1, bounds.min.x, bounds.max.x),
                    pick(2, bounds.min.y, bounds.max.y),
                    pick(4, bounds.min.z, bounds.max.z),
                )
            })
            .map(|corner| (corner - eye).length())
            .fold(0.0, f64::max);
        let projection = frame.projection;
        let farthest = match projection.far {
            Far::Finite(far) => farthest_corner.min(far),
            Far::Infinite => farthest_corner,
        };
        let depth_step = if projection.reverse_z {
            F32_STEP
        } else {
            (F32_STEP * farthest / projection.near).max(F32_STEP)
        };
        let pixel_angle = projection.fov_y_degrees.to_radians() / f64::from(frame.height.max(1));
        Precision {
            farthest,
            depth_step,
            pixel_step: depth_step / pixel_angle,
        }
    }
}

/// A length for a message: plain in the usual range, scientific outside it.
fn length(v: f64) -> String {
    if (1e-3..1e6).contains(&v.abs()) {
        let text = format!("{v:.3}");
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.3e}")
    }
}

/// A relative step for a message, as "N% of" (the distance); past 100 times, as a multiple
/// in scientific notation, "N times" (a near plane of 1e-300 gives steps of 1.2e294 times
/// the distance, not 300 digits).
fn fraction_of(step: f64) -> String {
    let p = step * 100.0;
    if step >= 100.0 {
        format!("{step:.1e} times")
    } else if p >= 10.0 {
        format!("{p:.0}% of")
    } else {
        format!("{p:.2}% of")
    }
}

/// Refuses a view that 32-bit floats cannot render (naming the setting and what to use
/// instead), and returns a warning for each documented limitation it runs into.
///
/// `frame` sees geometry within `bounds` (R's own bound, which needs no scene, is
/// [`crate::settings::AoSettings::validate`]'s). The messages name the settings by
/// their library names in backticks (`` `near` ``, `` `fov_y_degrees` ``,
/// `` `reverse_z` ``, `` `eye` ``, `` `target` ``: [`Projection`](crate::view::Projection)'s
/// and [`Camera`](crate::view::Camera)'s fields), which a front end may map to its own
/// option names ([`Error::Setting`] holds the convention).
pub fn check(frame: &FrameSettings, bounds: &Bounds) -> Result<Vec<String>> {
    let p = Precision::of(frame, bounds);
    let projection = frame.projection;
    let near = projection.near;
    if p.farthest > MAX_DISTANCE || (p.farthest > 0.0 && p.farthest < MIN_DISTANCE) {
        return Err(Error::invalid(
            "scene scale",
            format!(
                "the scene reaches {} units from the eye, outside the {MIN_DISTANCE:e} to {MAX_DISTANCE:e} that the kernels' 32-bit lengths hold; scale the scene (and `radius`, `near`, `eye`, `target`) towards 1",
                length(p.farthest)
            ),
        ));
    }
    let standard = !projection.reverse_z;
    // The near plane at which standard Z would keep the warning limit.
    let good_near = F32_STEP * p.farthest / WARN_DEPTH_STEP;
    if p.depth_step >= MAX_DEPTH_STEP {
        return Err(Error::invalid(
            "near plane",
            format!(
                "standard Z with `near` {near:e} stores depth in steps of {} the distance at {} units (the farthest geometry) and loses geometry beyond {} units; use `reverse_z`, or a `near` of {good_near:.1e} or more",
                fraction_of(p.depth_step),
                length(p.farthest),
                length(near * (1u64 << 25) as f64)
            ),
        ));
    }
    if p.pixel_step >= MAX_PIXEL_STEP {
        let instead = if standard {
            "use `reverse_z` or a larger `near`, or a wider `fov_y_degrees`".to_string()
        } else {
            "use a wider `fov_y_degrees` or a smaller image".to_string()
        };
        return Err(Error::invalid(
            "field of view",
            format!(
                "`fov_y_degrees` {} over {} pixels makes one 32-bit depth step {} pixels wide at {} units: open surfaces would turn into steps; {instead}",
                compact(projection.fov_y_degrees),
                frame.height,
                fixed(p.pixel_step, 2),
                length(p.farthest)
            ),
        ));
    }
    let mut warnings = Vec::new();
    if p.depth_step > WARN_DEPTH_STEP {
        warnings.push(format!(
            "standard Z with `near` {near:e} stores depth in steps of {} the distance at {} units (the farthest geometry); the AO may be off by about as much (see docs/robustness.md); `reverse_z`, or a `near` of {good_near:.1e} or more, avoids it",
            fraction_of(p.depth_step),
            length(p.farthest)
        ));
    }
    if p.pixel_step > WARN_PIXEL_STEP {
        warnings.push(format!(
            "`fov_y_degrees` {} over {} pixels makes one 32-bit depth step {} pixels wide at {} units; hbao and gtao may darken open surfaces{}",
            compact(projection.fov_y_degrees),
            frame.height,
            fixed(p.pixel_step, 2),
            length(p.farthest),
            if standard {
                " (`reverse_z` makes the step far smaller)"
            } else {
                ""
            }
        ));
    }
    Ok(warnings)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::view::{Camera, Projection};
    use glam::DVec3;

    #[test]
    fn steps_and_lengths_print_short_at_any_size() {
        assert_eq!(fraction_of(0.00123), "0.12% of");
        assert_eq!(fraction_of(0.5), "50% of");
        assert_eq!(fraction_of(12.0), "1200% of");
        assert_eq!(fraction_of(1.2237e294), "1.2e294 times");
        assert_eq!(length(20.53), "20.53");
        assert_eq!(length(3.355e-293), "3.355e-293");
    }

    fn frame(near: f64, fov: f64, reverse_z: bool) -> FrameSettings {
        FrameSettings::new(
            96,
            64,
            Camera::new(DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO, DVec3::Y),
            Projection {
                fov_y_degrees: fov,
                near,
                far: Far::Infinite,
                reverse_z,
            },
        )
    }

    /// A unit cube at the origin: its farthest corner is sqrt(1 + 1 + 121) from the eye.
    fn cube() -> Bounds {
        Bounds {
            min: DVec3::splat(-1.0),
            max: DVec3::splat(1.0),
        }
    }

    #[test]
    fn figures_follow_the_convention() {
        let farthest = (1.0f64 + 1.0 + 121.0).sqrt();
        let p = Precision::of(&frame(0.01, 60.0, false), &cube());
        assert!((p.farthest - farthest).abs() < 1e-12);
        assert!((p.depth_step - F32_STEP * farthest / 0.01).abs() < 1e-15);
        let pixel = 60f64.to_radians() / 64.0;
        assert!((p.pixel_step - p.depth_step / pixel).abs() < 1e-12);
        assert_eq!(
            Precision::of(&frame(1e-9, 60.0, true), &cube()).depth_step,
            F32_STEP
        );
    }

    #[test]
    fn each_limit_refuses_or_warns_naming_its_setting() {
        let ok = check(&frame(0.05, 60.0, false), &cube()).unwrap();
        assert!(ok.is_empty(), "{ok:?}");
        let mut messages = Vec::new();
        let text = check(&frame(1e-7, 60.0, false), &cube())
            .unwrap_err()
            .to_string();
        assert!(
            text.contains("`near` 1e-7") && text.contains("use `reverse_z`"),
            "{text}"
        );
        messages.push(text);
        assert!(check(&frame(1e-7, 60.0, true), &cube()).unwrap().is_empty());
        let warned = check(&frame(1e-4, 60.0, false), &cube()).unwrap();
        assert!(
            warned.iter().any(|w| w.contains("`near` 1e-4")),
            "{warned:?}"
        );
        messages.extend(warned);
        let narrow = check(&frame(0.05, 0.1, false), &cube()).unwrap();
        assert!(
            narrow.iter().any(|w| w.contains("`fov_y_degrees` 0.1")),
            "{narrow:?}"
        );
        messages.extend(narrow);
        let text = check(&frame(0.05, 0.002, false), &cube())
            .unwrap_err()
            .to_string();
        assert!(text.contains("`fov_y_degrees` 0.002"), "{text}");
        messages.push(text);
        let huge = Bounds {
            min: DVec3::splat(-1e11),
            max: DVec3::splat(1e11),
        };
        let text = check(&frame(0.05, 60.0, true), &huge)
            .unwrap_err()
            .to_string();
        assert!(text.contains("scale the scene"), "{text}");
        messages.push(text);
        // Library terms throughout, never a command line's flags.
        assert_eq!(messages.len(), 6, "{messages:?}");
        for message in messages {
            assert!(!message.contains("--"), "{message}");
        }
    }
}
