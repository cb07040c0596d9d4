//! The numerical-stability matrix (`vkao stress` and tests/stress.rs): stiff and extreme
//! cases every kernel must survive, each checked against its expected answer.
//!
//! Every row also checks what holds for every case: no NaN or infinity, every value in
//! [0, 1], background exactly 1.

use std::sync::Arc;

use glam::DVec3;
use serde::Serialize;

use crate::method::LabMethod;
use crate::reference::{render_reference, ReferenceSettings};
use crate::report::run::RunHeader;
use vkao::error::Result;
use vkao::headless::{square, Mesh, Scene};
use vkao::headless::{Frame, FrameResult};
use vkao::settings::method::Method;
use vkao::settings::preset::{HorizonSteps, Quality};
use vkao::settings::resolution::Resolution;
use vkao::settings::AoSettings;
use vkao::settings::{FrameSettings, MAX_SAMPLES};
use vkao::view::{Camera, Far, Projection};
use vkao::vk::Context;

/// `stress.json` of `vkao stress`.
#[derive(Debug, Clone, Serialize)]
pub struct StressReport {
    /// Version, commit and device.
    #[serde(flatten)]
    pub header: RunHeader,
    /// Rows that passed.
    pub passed: usize,
    /// Rows that failed.
    pub failed: usize,
    /// Every row.
    pub rows: Vec<StressRow>,
}

impl StressReport {
    /// The report of `rows` measured on `device`.
    pub fn new(device: &vkao::vk::DeviceInfo, rows: Vec<StressRow>) -> StressReport {
        let failed = rows.iter().filter(|r| !r.pass).count();
        StressReport {
            header: RunHeader::new(device),
            passed: rows.len() - failed,
            failed,
            rows,
        }
    }
}

/// One row of the matrix.
#[derive(Debug, Clone, Serialize)]
pub struct StressRow {
    /// The case, e.g. `scale 1e3` or `single triangle`.
    pub case: String,
    /// The method's name, or `reference`.
    pub method: String,
    /// Smallest finite AO value of the image.
    pub min: f64,
    /// Largest finite AO value of the image.
    pub max: f64,
    /// Mean of the finite AO values.
    pub mean: f64,
    /// How many values are NaN or infinite.
    pub non_finite: usize,
    /// The case's own figure: a mean absolute difference, or a shortfall below a bound.
    pub worst: f64,
    /// What `worst` must stay under (or `None` for a row that only reports, such as a
    /// convention's documented precision loss).
    pub limit: Option<f64>,
    /// Whether the always-true rules hold and `worst` is within `limit`.
    pub pass: bool,
}

const W: u32 = 48;
const H: u32 = 32;

fn base_ao(radius: f64) -> AoSettings {
    AoSettings {
        methods: Method::ALL.to_vec(),
        radius,
        ..AoSettings::default()
    }
}

fn reference_settings() -> ReferenceSettings {
    ReferenceSettings::uncached(32, 1)
}

/// The statistics every row reports, and whether the always-true rules hold.
fn summary(values: &[f32], depth: Option<&[f32]>) -> (f64, f64, f64, usize, bool) {
    let non_finite = values.iter().filter(|v| !v.is_finite()).count();
    let finite: Vec<f64> = values
        .iter()
        .filter(|v| v.is_finite())
        .map(|&v| f64::from(v))
        .collect();
    let min = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let max = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mean = finite.iter().sum::<f64>() / finite.len().max(1) as f64;
    let background_ok =
        depth.is_none_or(|d| values.iter().zip(d).all(|(k, d)| *d > 0.0 || *k == 1.0));
    let ok = non_finite == 0 && min >= 0.0 && max <= 1.0 && background_ok;
    (min, max, mean, non_finite, ok)
}

fn row(
    case: &str,
    method: &str,
    values: &[f32],
    depth: Option<&[f32]>,
    worst: f64,
    limit: Option<f64>,
) -> StressRow {
    let (min, max, mean, non_finite, ok) = summary(values, depth);
    StressRow {
        case: case.to_string(),
        method: method.to_string(),
        min,
        max,
        mean,
        non_finite,
        worst,
        limit,
        pass: ok && limit.is_none_or(|l| worst <= l),
    }
}

fn mean_abs_diff(a: &[f32], b: &[f32]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| f64::from((x - y).abs()))
        .sum::<f64>()
        / a.len().max(1) as f64
}

fn render(
    ctx: &Arc<Context>,
    mesh: &Mesh,
    frame: FrameSettings,
    ao: AoSettings,
) -> Result<FrameResult> {
    Frame::new(ctx, mesh, frame, ao)?.render()
}

fn transformed(mesh: &Mesh, scale: f64, offset: DVec3) -> Mesh {
    Mesh {
        positions: mesh.positions.iter().map(|&p| p * scale + offset).collect(),
        triangles: mesh.triangles.clone(),
    }
}

/// Rows comparing each method (and the reference) with a baseline image.
fn against(
    case: &str,
    base: &FrameResult,
    other: &FrameResult,
    limit: f64,
    rows: &mut Vec<StressRow>,
) {
    for ((method, a), (_, b)) in base.ao.iter().zip(&other.ao) {
        rows.push(row(
            case,
            method.name(),
            b,
            Some(&other.linear_depth),
            mean_abs_diff(a, b),
            Some(limit),
        ));
    }
}

/// Scale invariance and translation, for the kernels and the reference.
fn transforms(ctx: &Arc<Context>, rows: &mut Vec<StressRow>) -> Result<()> {
    let scene = Scene::builtin("boxes")?;
    let view = scene.default_view;
    let frame = |scale: f64, offset: DVec3| {
        FrameSettings::new(
            W,
            H,
            Camera::new(
                view.camera.eye * scale + offset,
                view.camera.target * scale + offset,
                view.camera.up,
            ),
            Projection {
                near: view.projection.near * scale,
                far: Far::Infinite,
                reverse_z: true,
                ..view.projection
            },
        )
    };
    let base_frame = frame(1.0, DVec3::ZERO);
    let base = render(ctx, &scene.mesh, base_frame, base_ao(view.radius))?;
    let base_ref = render_reference(&scene.mesh, &base_frame, view.radius, &reference_settings())?;
    let cases = [
        (1e-4, DVec3::ZERO, 2e-3),
        (1e-2, DVec3::ZERO, 2e-3),
        (1e2, DVec3::ZERO, 2e-3),
        (1e4, DVec3::ZERO, 2e-3),
        (1.0, DVec3::new(1e5, -1e5, 1e5), 1e-2),
    ];
    for (scale, offset, limit) in cases {
        let name = if offset == DVec3::ZERO {
            format!("scale {scale:e}")
        } else {
            "translated 1e5".to_string()
        };
        let mesh = transformed(&scene.mesh, scale, offset);
        let f = frame(scale, offset);
        let other = render(ctx, &mesh, f, base_ao(view.radius * scale))?;
        against(&name, &base, &other, limit, rows);
        let r = render_reference(&mesh, &f, view.radius * scale, &reference_settings())?;
        rows.push(row(
            &name,
            LabMethod::Reference.name(),
            &r.k,
            None,
            mean_abs_diff(&base_ref.k, &r.k),
            Some(limit),
        ));
    }
    Ok(())
}

/// Depth conventions and near/far ratios against reversed-Z with an infinite far plane.
fn conventions(ctx: &Arc<Context>, rows: &mut Vec<StressRow>) -> Result<()> {
    let scene = Scene::builtin("boxes")?;
    let view = scene.default_view;
    let frame = |near: f64, far: Far, reverse_z: bool| {
        FrameSettings::new(
            W,
            H,
            view.camera,
            Projection {
                near,
                far,
                reverse_z,
                ..view.projection
            },
        )
    };
    let base = render(
        ctx,
        &scene.mesh,
        frame(0.05, Far::Infinite, true),
        base_ao(view.radius),
    )?;
    // (near, far, reversed, expected to hold): standard Z with a tiny near plane loses
    // the depth precision the kernels need (documented in the README), so it only reports.
    let cases = [
        (0.05, Far::Finite(100.0), false, true),
        (0.05, Far::Finite(100.0), true, true),
        (0.05, Far::Infinite, false, true),
        (1e-5, Far::Finite(1e4), true, true),
        (1e-5, Far::Infinite, true, true),
        (1e-5, Far::Finite(1e4), false, false),
        (1e-5, Far::Infinite, false, false),
    ];
    for (near, far, reverse_z, holds) in cases {
        let other = render(
            ctx,
            &scene.mesh,
            frame(near, far, reverse_z),
            base_ao(view.radius),
        )?;
        let far_text = match far {
            Far::Finite(f) => format!("{f:e}"),
            Far::Infinite => "inf".into(),
        };
        let name = format!(
            "{} near {near:e} far {far_text}",
            if reverse_z { "reversed" } else { "standard" }
        );
        for ((method, a), (_, b)) in base.ao.iter().zip(&other.ao) {
            let limit = holds.then_some(2e-3);
            rows.push(row(
                &name,
                method.name(),
                b,
                Some(&other.linear_depth),
                mean_abs_diff(a, b),
                limit,
            ));
        }
    }
    Ok(())
}

/// A large plane seen from just above it, and R below a pixel and beyond the scene.
fn angles_and_radii(ctx: &Arc<Context>, rows: &mut Vec<StressRow>) -> Result<()> {
    let plane = square(DVec3::ZERO, DVec3::X, DVec3::Z, 1000.0);
    for elevation in [0.5f64, 2.0, 5.0] {
        let e = elevation.to_radians();
        let camera = Camera::new(
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0 - e.tan(), -1.0),
            DVec3::Y,
        );
        let projection = Projection {
            fov_y_degrees: 40.0,
            near: 0.01,
            far: Far::Infinite,
            reverse_z: true,
        };
        let result = render(
            ctx,
            &plane,
            FrameSettings::new(W, H, camera, projection),
            base_ao(0.5),
        )?;
        for (method, values) in &result.ao {
            let seen = values
                .iter()
                .zip(&result.linear_depth)
                .filter(|(_, d)| **d > 0.0);
            let lowest = seen.map(|(k, _)| f64::from(*k)).fold(1.0, f64::min);
            rows.push(row(
                &format!("grazing {elevation} deg"),
                method.name(),
                values,
                Some(&result.linear_depth),
                0.97 - lowest,
                Some(0.0),
            ));
        }
    }
    let scene = Scene::builtin("courtyard")?;
    let view = scene.default_view;
    let frame = FrameSettings::new(W, H, view.camera, view.projection);
    let tiny = render(ctx, &scene.mesh, frame, base_ao(1e-6))?;
    for (method, values) in &tiny.ao {
        let off = values.iter().filter(|&&k| k != 1.0).count() as f64;
        rows.push(row(
            "radius under a pixel",
            method.name(),
            values,
            Some(&tiny.linear_depth),
            off,
            Some(0.0),
        ));
    }
    let huge = render(ctx, &scene.mesh, frame, base_ao(1e6))?;
    for (method, values) in &huge.ao {
        rows.push(row(
            "radius 1e6",
            method.name(),
            values,
            Some(&huge.linear_depth),
            0.0,
            Some(0.0),
        ));
    }
    Ok(())
}

/// One view from 1e-3 to 1e4 units: each region must match that object rendered alone.
fn stiff_frame(ctx: &Arc<Context>, rows: &mut Vec<StressRow>) -> Result<()> {
    let camera = Camera::new(DVec3::ZERO, DVec3::NEG_Z, DVec3::Y);
    let projection = Projection {
        fov_y_degrees: 60.0,
        near: 1e-4,
        far: Far::Infinite,
        reverse_z: true,
    };
    // A pebble at the lens (lower left), a wall with a ledge at 10 (right), a mountain
    // range at 1e4 (top), each with a floor-like crease so there is AO to compare.
    let corner = |center: DVec3, size: f64| {
        let mut m = square(center, DVec3::X, DVec3::Y, size);
        m.append(&square(
            center + DVec3::new(0.0, -size, size),
            DVec3::X,
            DVec3::Z,
            size,
        ));
        m
    };
    let objects = [
        (
            "pebble at 2e-3",
            corner(DVec3::new(-1.2e-3, -0.8e-3, -2e-3), 4e-4),
        ),
        ("wall at 10", corner(DVec3::new(4.0, -1.0, -10.0), 2.0)),
        ("mountain at 1e4", corner(DVec3::new(0.0, 3.5e3, -1e4), 2e3)),
    ];
    let mut all = Mesh::default();
    objects.iter().for_each(|(_, m)| all.append(m));
    let frame = FrameSettings::new(96, 64, camera, projection);
    // R = 1: thousands of pixels at the pebble (clamped), a fraction of one at the mountain
    // (skipped), a few dozen at the wall.
    let full = render(ctx, &all, frame, base_ao(1.0))?;
    for (name, mesh) in &objects {
        let alone = render(ctx, mesh, frame, base_ao(1.0))?;
        let region: Vec<usize> = (0..full.linear_depth.len())
            .filter(|&i| {
                alone.linear_depth[i] > 0.0
                    && (full.linear_depth[i] - alone.linear_depth[i]).abs()
                        <= 1e-6 * alone.linear_depth[i]
            })
            .collect();
        for ((method, a), (_, b)) in full.ao.iter().zip(&alone.ao) {
            let diff = region
                .iter()
                .map(|&i| f64::from((a[i] - b[i]).abs()))
                .sum::<f64>()
                / region.len().max(1) as f64;
            rows.push(row(
                &format!("stiff: {name}"),
                method.name(),
                a,
                Some(&full.linear_depth),
                diff,
                Some(2e-3),
            ));
        }
    }
    Ok(())
}

/// Zero-area and sliver triangles, coincident surfaces, one triangle, a million triangles,
/// the camera inside a closed box.
fn degenerate(ctx: &Arc<Context>, rows: &mut Vec<StressRow>) -> Result<()> {
    let scene = Scene::builtin("boxes")?;
    let view = scene.default_view;
    let frame = FrameSettings::new(W, H, view.camera, view.projection);
    let base = render(ctx, &scene.mesh, frame, base_ao(view.radius))?;
    let mut junk = scene.mesh.clone();
    let n = junk.positions.len() as u32;
    junk.positions.extend([
        DVec3::new(0.0, 0.5, 0.0),
        DVec3::new(1.0, 0.5, 0.0),
        DVec3::new(2.0, 0.5, 0.0),
        DVec3::new(0.0, 0.5, 1e-9),
    ]);
    // Zero-area (collinear, repeated vertex) and a sliver 1e-9 wide.
    junk.triangles
        .extend([[n, n + 1, n + 2], [n, n, n + 1], [n, n + 2, n + 3]]);
    let with_junk = render(ctx, &junk, frame, base_ao(view.radius))?;
    against(
        "zero-area and sliver triangles",
        &base,
        &with_junk,
        2e-3,
        rows,
    );
    let mut doubled = scene.mesh.clone();
    doubled.append(&scene.mesh);
    let fighting = render(ctx, &doubled, frame, base_ao(view.radius))?;
    against("coincident surfaces", &base, &fighting, 2e-3, rows);

    let one = Mesh {
        positions: vec![
            DVec3::new(-1.0, -1.0, -3.0),
            DVec3::new(1.0, -1.0, -3.0),
            DVec3::new(0.0, 1.0, -3.0),
        ],
        triangles: vec![[0, 1, 2]],
    };
    let camera = Camera::new(DVec3::ZERO, DVec3::NEG_Z, DVec3::Y);
    let projection = Projection {
        fov_y_degrees: 60.0,
        near: 0.01,
        far: Far::Infinite,
        reverse_z: true,
    };
    let single = render(
        ctx,
        &one,
        FrameSettings::new(W, H, camera, projection),
        base_ao(0.5),
    )?;
    for (method, values) in &single.ao {
        let lowest = values.iter().map(|&k| f64::from(k)).fold(1.0, f64::min);
        rows.push(row(
            "single triangle",
            method.name(),
            values,
            Some(&single.linear_depth),
            0.97 - lowest,
            Some(0.0),
        ));
    }
    // A floor of 1000 x 500 x 2 triangles.
    let (nx, nz) = (1000u32, 500u32);
    let mut fine = Mesh::default();
    for j in 0..=nz {
        for i in 0..=nx {
            fine.positions.push(DVec3::new(
                f64::from(i) / f64::from(nx) * 20.0 - 10.0,
                0.0,
                f64::from(j) / f64::from(nz) * 20.0 - 10.0,
            ));
        }
    }
    for j in 0..nz {
        for i in 0..nx {
            let a = j * (nx + 1) + i;
            fine.triangles.push([a, a + 1, a + nx + 2]);
            fine.triangles.push([a, a + nx + 2, a + nx + 1]);
        }
    }
    let look = Camera::new(DVec3::new(0.0, 2.0, 5.0), DVec3::ZERO, DVec3::Y);
    let million = render(
        ctx,
        &fine,
        FrameSettings::new(W, H, look, projection),
        base_ao(0.5),
    )?;
    for (method, values) in &million.ao {
        let lowest = values.iter().map(|&k| f64::from(k)).fold(1.0, f64::min);
        rows.push(row(
            "a million tiny triangles",
            method.name(),
            values,
            Some(&million.linear_depth),
            0.97 - lowest,
            Some(0.0),
        ));
    }
    let room = {
        let mut m = Mesh::default();
        let s = 2.0;
        for (c, u, v) in [
            (DVec3::new(0.0, -s, 0.0), DVec3::X, DVec3::Z),
            (DVec3::new(0.0, s, 0.0), DVec3::X, DVec3::Z),
            (DVec3::new(-s, 0.0, 0.0), DVec3::Y, DVec3::Z),
            (DVec3::new(s, 0.0, 0.0), DVec3::Y, DVec3::Z),
            (DVec3::new(0.0, 0.0, -s), DVec3::X, DVec3::Y),
            (DVec3::new(0.0, 0.0, s), DVec3::X, DVec3::Y),
        ] {
            m.append(&square(c, u, v, s));
        }
        m
    };
    let inside = render(
        ctx,
        &room,
        FrameSettings::new(
            W,
            H,
            Camera::new(DVec3::ZERO, DVec3::new(0.3, -0.2, -1.0), DVec3::Y),
            projection,
        ),
        base_ao(1.0),
    )?;
    for (method, values) in &inside.ao {
        // Every pixel sees a wall; the creases darken, the wall centres stay open.
        let covered = inside.linear_depth.iter().all(|&d| d > 0.0) as u8;
        rows.push(row(
            "camera inside a closed box",
            method.name(),
            values,
            Some(&inside.linear_depth),
            f64::from(1 - covered),
            Some(0.0),
        ));
    }
    Ok(())
}

/// Image sizes and sample counts at their extremes; the sizes at full and at half
/// resolution (where odd sizes leave half images of one pixel in a dimension).
fn sizes_and_counts(ctx: &Arc<Context>, rows: &mut Vec<StressRow>) -> Result<()> {
    let scene = Scene::builtin("boxes")?;
    let view = scene.default_view;
    let max = ctx.info().max_image_dimension_2d;
    let sizes = [(1, 1), (1, 4096), (4096, 1), (7, 3), (67, 41), (max, 1)];
    for ((w, h), resolution) in sizes
        .into_iter()
        .flat_map(|size| [(size, Resolution::Full), (size, Resolution::Half)])
    {
        let frame = FrameSettings::new(w, h, view.camera, view.projection);
        let ao = AoSettings {
            resolution,
            ..base_ao(view.radius)
        };
        let result = render(ctx, &scene.mesh, frame, ao)?;
        let case = match resolution {
            Resolution::Full => format!("size {w}x{h}"),
            Resolution::Half => format!("size {w}x{h} half"),
        };
        for (method, values) in &result.ao {
            let wrong_size = (values.len() != (w * h) as usize) as u8;
            rows.push(row(
                &case,
                method.name(),
                values,
                Some(&result.linear_depth),
                f64::from(wrong_size),
                Some(0.0),
            ));
        }
    }
    let frame = FrameSettings::new(24, 16, view.camera, view.projection);
    for (label, samples, steps) in [
        ("fewest samples", 1, HorizonSteps::new(1, 1)),
        ("most samples", MAX_SAMPLES, HorizonSteps::new(64, 64)),
    ] {
        let ao = base_ao(view.radius).with_quality(Quality::uniform(samples, steps));
        let result = render(ctx, &scene.mesh, frame, ao)?;
        for (method, values) in &result.ao {
            rows.push(row(
                label,
                method.name(),
                values,
                Some(&result.linear_depth),
                0.0,
                Some(0.0),
            ));
        }
    }
    Ok(())
}

/// A depth buffer handed in with NaN, infinities and values outside [0, 1] in it: those
/// pixels are background (exactly 1), everything else finite and in [0, 1]; at full and
/// at half resolution.
fn non_finite_depth(ctx: &Arc<Context>, rows: &mut Vec<StressRow>) -> Result<()> {
    for resolution in [Resolution::Full, Resolution::Half] {
        non_finite_depth_at(ctx, resolution, rows)?;
    }
    Ok(())
}

fn non_finite_depth_at(
    ctx: &Arc<Context>,
    resolution: Resolution,
    rows: &mut Vec<StressRow>,
) -> Result<()> {
    let scene = Scene::builtin("boxes")?;
    let view = scene.default_view;
    let projection = Projection {
        far: Far::Infinite,
        reverse_z: true,
        ..view.projection
    };
    let frame = FrameSettings::new(W, H, view.camera, projection);
    let ao = AoSettings {
        resolution,
        ..base_ao(view.radius)
    };
    let mut renderer = Frame::new(ctx, &scene.mesh, frame, ao)?;
    let rendered = renderer.render()?;
    let mapping = projection.depth_mapping();
    // The rendered depth, stored again, with every fifth pixel replaced by garbage.
    let garbage = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1.5, -0.5];
    let depth: Vec<f32> = rendered
        .linear_depth
        .iter()
        .enumerate()
        .map(|(i, &l)| {
            if i % 5 == 0 {
                garbage[(i / 5) % garbage.len()]
            } else {
                mapping.stored(l)
            }
        })
        .collect();
    let result = renderer.render_from_depth(&depth)?;
    for (method, values) in &result.ao {
        let wrong = (0..values.len())
            .filter(|i| i % 5 == 0 && values[*i] != 1.0)
            .count();
        let case = match resolution {
            Resolution::Full => "non-finite depth input",
            Resolution::Half => "non-finite depth input, half",
        };
        rows.push(row(
            case,
            method.name(),
            values,
            Some(&result.linear_depth),
            wrong as f64,
            Some(0.0),
        ));
    }
    Ok(())
}

/// What [`vkao::view::precision::check`] and the settings' own check of R say of a view:
/// `ok` (silent), `warns` or `refused`.
fn verdict(frame: &FrameSettings, mesh: &Mesh, radius: f64) -> &'static str {
    let Some(bounds) = mesh.bounds() else {
        return "ok";
    };
    let radius_ok = AoSettings {
        radius,
        ..AoSettings::default()
    }
    .validate();
    match radius_ok.and_then(|()| vkao::view::precision::check(frame, &bounds)) {
        Ok(warnings) if warnings.is_empty() => "ok",
        Ok(_) => "warns",
        Err(_) => "refused",
    }
}

/// The limits of [`vkao::view::precision`] measured: each view around a limit against its exact
/// image. A view the check lets through silently must be within 2e-3 (mean absolute
/// difference); one it warns about or refuses only reports its error, which is the
/// limitation the warning or the refusal describes.
fn precision_limits(ctx: &Arc<Context>, rows: &mut Vec<StressRow>) -> Result<()> {
    let limit_for = |verdict: &str| (verdict == "ok").then_some(2e-3);
    let mut push =
        |case: String, verdict: &str, base: &[(Method, Vec<f32>)], other: &FrameResult| {
            for ((method, a), (_, b)) in base.iter().zip(&other.ao) {
                rows.push(row(
                    &format!("precision: {case} [{verdict}]"),
                    method.name(),
                    b,
                    Some(&other.linear_depth),
                    mean_abs_diff(a, b),
                    limit_for(verdict),
                ));
            }
        };
    // Standard Z's near plane, against reversed Z with an infinite far plane.
    let scene = Scene::builtin("boxes")?;
    let view = scene.default_view;
    let with = |projection: Projection| FrameSettings::new(W, H, view.camera, projection);
    let exact = with(Projection {
        far: Far::Infinite,
        reverse_z: true,
        ..view.projection
    });
    let base = render(ctx, &scene.mesh, exact, base_ao(view.radius))?;
    for near in [1e-2, 1e-3, 1e-4, 1e-6, 1e-7] {
        let frame = with(Projection {
            near,
            far: Far::Infinite,
            reverse_z: false,
            ..view.projection
        });
        let other = render(ctx, &scene.mesh, frame, base_ao(view.radius))?;
        let verdict = verdict(&frame, &scene.mesh, view.radius);
        push(format!("standard near {near:e}"), verdict, &base.ao, &other);
    }
    // Narrow fields of view of an open plane, whose exact k_A is 1 everywhere.
    let plane = square(DVec3::ZERO, DVec3::X, DVec3::Z, 20.0);
    let camera = Camera::new(DVec3::new(0.0, 2.0, 6.0), DVec3::ZERO, DVec3::Y);
    for fov in [2.0, 0.5, 0.1, 0.02, 0.005] {
        for reverse_z in [false, true] {
            let frame = FrameSettings::new(
                W,
                H,
                camera,
                Projection {
                    fov_y_degrees: fov,
                    near: 0.05,
                    far: if reverse_z {
                        Far::Infinite
                    } else {
                        Far::Finite(100.0)
                    },
                    reverse_z,
                },
            );
            // R a fixed number of pixels across, as at 60 degrees with R = 0.5.
            let radius = 0.5 * fov / 60.0;
            let other = render(ctx, &plane, frame, base_ao(radius))?;
            let ones: Vec<(Method, Vec<f32>)> = other
                .ao
                .iter()
                .map(|(m, v)| (*m, vec![1.0; v.len()]))
                .collect();
            let convention = if reverse_z { "reversed" } else { "standard" };
            let verdict = verdict(&frame, &plane, radius);
            push(
                format!("{convention} fov {fov} deg"),
                verdict,
                &ones,
                &other,
            );
        }
    }
    // Scene scales towards f32's range, against the scene at scale 1.
    for scale in [1e-10, 1e-9, 1e9, 3e9, 1e10, 1e11] {
        let mesh = transformed(&scene.mesh, scale, DVec3::ZERO);
        let frame = FrameSettings::new(
            W,
            H,
            Camera::new(
                view.camera.eye * scale,
                view.camera.target * scale,
                view.camera.up,
            ),
            Projection {
                near: view.projection.near * scale,
                far: Far::Infinite,
                reverse_z: true,
                ..view.projection
            },
        );
        let other = render(ctx, &mesh, frame, base_ao(view.radius * scale))?;
        let verdict = verdict(&frame, &mesh, view.radius * scale);
        push(format!("scale {scale:e}"), verdict, &base.ao, &other);
    }
    // R far beyond the scene (the same image as R = 1e6) up to what f32 can square; beyond
    // it (1e19, 1e20) the library refuses the settings themselves (AoSettings::validate,
    // tested with the settings), so there is no image to measure.
    let huge = render(ctx, &scene.mesh, exact, base_ao(1e6))?;
    for radius in [1e17, 1e18] {
        let other = render(ctx, &scene.mesh, exact, base_ao(radius))?;
        let verdict = verdict(&exact, &scene.mesh, radius);
        push(format!("radius {radius:e}"), verdict, &huge.ao, &other);
    }
    Ok(())
}

/// Runs the whole matrix.
pub fn run_matrix(ctx: &Arc<Context>) -> Result<Vec<StressRow>> {
    let mut rows = Vec::new();
    transforms(ctx, &mut rows)?;
    conventions(ctx, &mut rows)?;
    angles_and_radii(ctx, &mut rows)?;
    stiff_frame(ctx, &mut rows)?;
    degenerate(ctx, &mut rows)?;
    sizes_and_counts(ctx, &mut rows)?;
    non_finite_depth(ctx, &mut rows)?;
    precision_limits(ctx, &mut rows)?;
    Ok(rows)
}
