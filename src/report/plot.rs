//! The bench's pictures: error against GPU time (`pareto.png`) and the labelled comparison
//! strip (`compare.png`), drawn with plotters.

use std::path::Path;

use plotters::prelude::*;

use super::font::{ensure_font, FAMILY};
use crate::bench::BenchRow;
use crate::error::{Error, Result};
use crate::method::Method;
use crate::output::write_atomic;

fn plot_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn method_color(method: Method) -> RGBColor {
    match method {
        Method::Ssao => RGBColor(214, 39, 40),
        Method::Hemi => RGBColor(255, 127, 14),
        Method::Hbao => RGBColor(44, 160, 44),
        Method::Gtao => RGBColor(31, 119, 180),
        Method::Reference => BLACK,
    }
}

fn encode_png(path: &Path, rgb: Vec<u8>, width: u32, height: u32) -> Result<()> {
    let image = image::RgbImage::from_raw(width, height, rgb)
        .ok_or_else(|| plot_error(path, "image buffer size mismatch"))?;
    let mut bytes = std::io::Cursor::new(Vec::new());
    image
        .write_to(&mut bytes, image::ImageFormat::Png)
        .map_err(|e| plot_error(path, e))?;
    write_atomic(path, bytes.get_ref())
}

/// Interior RMSE against GPU time (log axis), one line per method and blur setting (solid
/// with filled dots: blur on; thin with hollow dots: blur off).
pub fn pareto(path: &Path, rows: &[BenchRow], title: &str) -> Result<()> {
    ensure_font()?;
    let (width, height) = (1000u32, 640u32);
    let mut rgb = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        let times = rows.iter().map(|r| r.ao_ms.max(1e-3));
        let (lo, hi) = times.fold((f64::INFINITY, 0.0f64), |(lo, hi), t| {
            (lo.min(t), hi.max(t))
        });
        let max_error = rows
            .iter()
            .map(|r| r.error.interior.rmse)
            .fold(0.0, f64::max);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, (FAMILY, 24))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d(
                (lo * 0.8..hi * 1.25).log_scale(),
                0.0..max_error * 1.1 + 1e-6,
            )
            .map_err(|e| plot_error(path, e))?;
        chart
            .configure_mesh()
            .x_desc("GPU time of the AO passes, ms (log scale)")
            .y_desc("RMSE against the ray-traced reference")
            .label_style((FAMILY, 16))
            .axis_desc_style((FAMILY, 18))
            .draw()
            .map_err(|e| plot_error(path, e))?;
        for method in Method::SCREEN_SPACE {
            for blur in [true, false] {
                let mut points: Vec<(f64, f64)> = rows
                    .iter()
                    .filter(|r| r.config.method == method && r.config.blur == blur)
                    .map(|r| (r.ao_ms.max(1e-3), r.error.interior.rmse))
                    .collect();
                if points.is_empty() {
                    continue;
                }
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                let color = method_color(method);
                let style = if blur {
                    color.stroke_width(3)
                } else {
                    color.mix(0.6).stroke_width(1)
                };
                let label = format!(
                    "{} (blur {})",
                    method.name(),
                    if blur { "on" } else { "off" }
                );
                chart
                    .draw_series(LineSeries::new(points.clone(), style))
                    .map_err(|e| plot_error(path, e))?
                    .label(label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
                chart
                    .draw_series(points.iter().map(|&p| {
                        if blur {
                            Circle::new(p, 4, color.filled())
                        } else {
                            Circle::new(p, 4, color.stroke_width(1))
                        }
                    }))
                    .map_err(|e| plot_error(path, e))?;
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font((FAMILY, 15))
            .draw()
            .map_err(|e| plot_error(path, e))?;
        root.present().map_err(|e| plot_error(path, e))?;
    }
    encode_png(path, rgb, width, height)
}

/// Headlight shading from linear depth: |n . v| with n from depth differences, so that the
/// strip's "no AO" panel shows the shapes; background is sky grey.
pub fn shading(depth: &[f32], width: usize, height: usize) -> Vec<f32> {
    let at = |x: usize, y: usize| f64::from(depth[y * width + x]);
    (0..width * height)
        .map(|i| {
            let (x, y) = (i % width, i / width);
            let d = at(x, y);
            if d <= 0.0 {
                return -1.0;
            }
            // Slopes relative to depth: scale-invariant, and one pixel is about 1/height rad.
            let step = |a: Option<f64>, b: Option<f64>| match (a, b) {
                (Some(a), Some(b)) if a > 0.0 && b > 0.0 => (b - a) / 2.0,
                (Some(a), _) if a > 0.0 => d - a,
                (_, Some(b)) if b > 0.0 => b - d,
                _ => 0.0,
            };
            let dx = step(
                (x > 0).then(|| at(x - 1, y)),
                (x + 1 < width).then(|| at(x + 1, y)),
            );
            let dy = step(
                (y > 0).then(|| at(x, y - 1)),
                (y + 1 < height).then(|| at(x, y + 1)),
            );
            let pixel = d / height as f64;
            let n = glam::DVec3::new(-dx / pixel, dy / pixel, 1.0).normalize();
            (0.25 + 0.75 * n.z.abs()) as f32
        })
        .collect()
}

/// A labelled strip of panels: each panel is `shade * k_A` (k_A absent: shading alone).
pub fn compare_strip(
    path: &Path,
    depth: &[f32],
    (width, height): (u32, u32),
    panels: &[(String, Option<&[f32]>)],
) -> Result<()> {
    ensure_font()?;
    let label_h = 36u32;
    let gap = 4u32;
    let total_w = panels.len() as u32 * (width + gap) - gap;
    let total_h = height + label_h;
    let shade = shading(depth, width as usize, height as usize);
    let mut rgb = vec![255u8; (total_w * total_h * 3) as usize];
    for (p, (_, ao)) in panels.iter().enumerate() {
        let x0 = p as u32 * (width + gap);
        for y in 0..height {
            for x in 0..width {
                let i = (y * width + x) as usize;
                let v = if shade[i] < 0.0 {
                    [200u8, 214, 230]
                } else {
                    let k = ao.map_or(1.0, |a| a[i].clamp(0.0, 1.0));
                    let g = (shade[i] * k * 255.0).round() as u8;
                    [g, g, g]
                };
                let o = (((y + label_h) * total_w + x0 + x) * 3) as usize;
                rgb[o..o + 3].copy_from_slice(&v);
            }
        }
    }
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (total_w, total_h)).into_drawing_area();
        for (p, (label, _)) in panels.iter().enumerate() {
            let x0 = (p as u32 * (width + gap)) as i32;
            root.draw(&Text::new(
                label.clone(),
                (x0 + 8, 8),
                (FAMILY, 20).into_font().color(&BLACK),
            ))
            .map_err(|e| plot_error(path, e))?;
        }
        root.present().map_err(|e| plot_error(path, e))?;
    }
    encode_png(path, rgb, total_w, total_h)
}

/// GPU time of each method's kernel and blur against the number of pixels (both axes
/// logarithmic), one line per method, for the default tile variant.
pub fn timing_plot(path: &Path, rows: &[crate::timing::TimingRow], title: &str) -> Result<()> {
    ensure_font()?;
    let (width, height) = (900u32, 600u32);
    let mut rgb = vec![255u8; (width * height * 3) as usize];
    let chosen: Vec<&crate::timing::TimingRow> =
        rows.iter().filter(|r| r.variant == "tile 8x8").collect();
    let pixels = |r: &crate::timing::TimingRow| f64::from(r.width) * f64::from(r.height);
    let ms = |r: &crate::timing::TimingRow| (r.kernel_ms.median + r.blur_ms.median).max(1e-3);
    let (p_lo, p_hi) = chosen.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), r| {
        (lo.min(pixels(r)), hi.max(pixels(r)))
    });
    let (t_lo, t_hi) = chosen.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), r| {
        (lo.min(ms(r)), hi.max(ms(r)))
    });
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        let mut chart = ChartBuilder::on(&root)
            .caption(title, (FAMILY, 22))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d(
                (p_lo * 0.8..p_hi * 1.25).log_scale(),
                (t_lo * 0.8..t_hi * 1.25).log_scale(),
            )
            .map_err(|e| plot_error(path, e))?;
        chart
            .configure_mesh()
            .x_desc("pixels (log scale)")
            .y_desc("GPU ms, kernel and blur (log scale)")
            .label_style((FAMILY, 15))
            .axis_desc_style((FAMILY, 17))
            .draw()
            .map_err(|e| plot_error(path, e))?;
        for method in Method::SCREEN_SPACE {
            let mut points: Vec<(f64, f64)> = chosen
                .iter()
                .filter(|r| r.method == method)
                .map(|r| (pixels(r), ms(r)))
                .collect();
            if points.is_empty() {
                continue;
            }
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            let color = method_color(method);
            chart
                .draw_series(LineSeries::new(points.clone(), color.stroke_width(3)))
                .map_err(|e| plot_error(path, e))?
                .label(method.name())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(3))
                });
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled())))
                .map_err(|e| plot_error(path, e))?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font((FAMILY, 15))
            .draw()
            .map_err(|e| plot_error(path, e))?;
        root.present().map_err(|e| plot_error(path, e))?;
    }
    encode_png(path, rgb, width, height)
}
