//! The bench's pictures: error against GPU time (`pareto.png`) and the labelled comparison
//! strip (`compare.png`), drawn with plotters.

use std::path::Path;

use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::prelude::*;

use super::font::{ensure_font, FAMILY};
use crate::output::write_atomic;
use vkao::error::{Error, Result};
use vkao::settings::method::Method;

fn plot_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn method_color(method: Method) -> RGBColor {
    let [r, g, b] = method.spec().plot_rgb;
    RGBColor(r, g, b)
}

/// One measured point of a method: `x` and `y` in the chart's units, and whether the blur
/// ran and whether the kernel ran at half resolution (separate lines).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MethodPoint {
    /// The method measured.
    pub method: Method,
    /// Whether its blur ran.
    pub blur: bool,
    /// Whether it ran at half resolution.
    pub half: bool,
    /// The x value.
    pub x: f64,
    /// The y value.
    pub y: f64,
    /// A name drawn beside the point (a preset's, on the Pareto plot), if any.
    pub label: Option<&'static str>,
}

/// The indices of the non-dominated points of `points` (x and y both lower is better), in
/// order of x: no other point has an x and a y both at most this one's and one of them
/// lower. Of equal points, the first is kept.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| {
        let (pa, pb) = (points[a], points[b]);
        pa.0.total_cmp(&pb.0)
            .then(pa.1.total_cmp(&pb.1))
            .then(a.cmp(&b))
    });
    let mut best = f64::INFINITY;
    order
        .into_iter()
        .filter(|&i| {
            let keep = points[i].1 < best;
            best = best.min(points[i].1);
            keep
        })
        .collect()
}

/// Which of a line's points its segments join.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Join {
    /// Every point, in order of x.
    All,
    /// Only the non-dominated points ([`pareto_front`]), in order of x; the others are
    /// drawn unjoined and fainter.
    Front,
}

/// One line per method and blur setting, of the points in `points` that have them; and
/// one per method and blur setting of the half-resolution points, where there are any (in
/// a lighter shade of the method's colour, its label ending in `half`).
fn method_lines(
    points: &[MethodPoint],
    blur_settings: &[bool],
    join: Join,
    label: impl Fn(Method, bool) -> String,
) -> Vec<Line> {
    let mut lines = Vec::new();
    for half in [false, true] {
        for method in Method::ALL {
            for &blur in blur_settings {
                let of: Vec<&MethodPoint> = points
                    .iter()
                    .filter(|p| p.method == method && p.blur == blur && p.half == half)
                    .collect();
                if half && of.is_empty() {
                    continue;
                }
                let RGBColor(r, g, b) = method_color(method);
                let (color, label) = match half {
                    false => (RGBColor(r, g, b), label(method, blur)),
                    true => (
                        RGBColor(r / 2 + 128, g / 2 + 128, b / 2 + 128),
                        format!("{} half", label(method, blur)),
                    ),
                };
                lines.push(Line {
                    label,
                    color,
                    bold: blur,
                    join,
                    points: of.iter().map(|p| (p.x, p.y)).collect(),
                    point_labels: of.iter().map(|p| p.label).collect(),
                });
            }
        }
    }
    lines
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

/// Interior RMSE (y) against GPU ms (x, log axis), per method and blur setting (solid with
/// filled dots: blur on; thin with hollow dots: blur off): its front, the configurations no
/// other of its configurations beats in both time and error, joined in order of time; the
/// others as fainter dots, unjoined; each point with a label (the presets) named.
pub fn pareto(path: &Path, points: &[MethodPoint], title: &str) -> Result<()> {
    let lines = method_lines(points, &[true, false], Join::Front, |method, blur| {
        format!(
            "{} (blur {})",
            method.name(),
            if blur { "on" } else { "off" }
        )
    });
    let axes = Axes {
        x_desc: "GPU time of the AO passes, ms (log scale)",
        y_desc: "RMSE against the ray-traced reference",
        log_x: true,
        log_y: false,
    };
    line_chart(path, title, (1000, 640), &axes, &lines)
}

/// The legend of a path bench's line: the method, accumulated or per frame.
fn accumulation_label(method: Method, accumulated: bool) -> String {
    let kind = if accumulated {
        "accumulated"
    } else {
        "per frame"
    };
    format!("{} ({kind})", method.name())
}

/// The path bench's Pareto plot: settled RMSE (y) against GPU ms (x, log axis), per method
/// with accumulation (bold: `blur` set on the point) and without (thin), each line's front
/// joined as [`pareto`]'s.
pub fn path_pareto(path: &Path, points: &[MethodPoint], title: &str) -> Result<()> {
    let lines = method_lines(points, &[true, false], Join::Front, accumulation_label);
    let axes = Axes {
        x_desc: "GPU time of the AO passes, ms (log scale)",
        y_desc: "settled RMSE against the ray-traced reference",
        log_x: true,
        log_y: false,
    };
    line_chart(path, title, (1000, 640), &axes, &lines)
}

/// Interior RMSE (y) of every frame (x: its index along the path), per method with
/// accumulation (bold: `blur` set on the point) and without (thin), every point joined.
pub fn path_errors(path: &Path, points: &[MethodPoint], title: &str) -> Result<()> {
    let lines = method_lines(points, &[true, false], Join::All, accumulation_label);
    let axes = Axes {
        x_desc: "frame along the path",
        y_desc: "RMSE against the frame's ray-traced reference",
        log_x: false,
        log_y: false,
    };
    line_chart(path, title, (1000, 640), &axes, &lines)
}

/// One line of a chart: solid and filled when `bold`, thin and hollow otherwise.
struct Line {
    label: String,
    color: RGBColor,
    bold: bool,
    join: Join,
    points: Vec<(f64, f64)>,
    /// A name for each point, drawn beside it (none: nothing drawn).
    point_labels: Vec<Option<&'static str>>,
}

/// The axes of a chart: x logarithmic or linear; y logarithmic only with a logarithmic x.
struct Axes {
    x_desc: &'static str,
    y_desc: &'static str,
    log_x: bool,
    log_y: bool,
}

/// Draws `lines` (joined in order of x, each as its [`Join`] says) with a legend into a PNG.
fn line_chart(
    path: &Path,
    title: &str,
    (width, height): (u32, u32),
    axes: &Axes,
    lines: &[Line],
) -> Result<()> {
    ensure_font()?;
    let (x_lo, x_hi, y_lo, y_hi) = bounds(lines, axes);
    let mut rgb = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        let builder = |root| {
            let mut b = ChartBuilder::on(root);
            b.caption(title, (FAMILY, 22))
                .margin(16)
                .x_label_area_size(48)
                .y_label_area_size(72);
            b
        };
        let log_x = || (x_lo * 0.8..x_hi * 1.25).log_scale();
        let linear_y = 0.0..y_hi * 1.1 + 1e-6;
        match (axes.log_x, axes.log_y) {
            (true, true) => {
                let y = (y_lo * 0.8..y_hi * 1.25).log_scale();
                let chart = builder(&root).build_cartesian_2d(log_x(), y);
                draw_lines(path, chart.map_err(|e| plot_error(path, e))?, axes, lines)?;
            }
            (true, false) => {
                let chart = builder(&root).build_cartesian_2d(log_x(), linear_y);
                draw_lines(path, chart.map_err(|e| plot_error(path, e))?, axes, lines)?;
            }
            (false, _) => {
                let x = x_lo.min(0.0)..x_hi + 1.0;
                let chart = builder(&root).build_cartesian_2d(x, linear_y);
                draw_lines(path, chart.map_err(|e| plot_error(path, e))?, axes, lines)?;
            }
        }
        root.present().map_err(|e| plot_error(path, e))?;
    }
    encode_png(path, rgb, width, height)
}

/// The bounds of `lines`' points, (x_lo, x_hi, y_lo, y_hi), counting on a logarithmic axis
/// only positive values. Without such a point (a view whose interior holds no pixel has no
/// error to plot) the unit range: a logarithmic axis over an empty or non-positive range
/// searches for its ticks without end.
fn bounds(lines: &[Line], axes: &Axes) -> (f64, f64, f64, f64) {
    let on_axis = |v: f64, log: bool| v.is_finite() && (!log || v > 0.0);
    let (x_lo, x_hi, y_lo, y_hi) = lines
        .iter()
        .flat_map(|l| l.points.iter().copied())
        .filter(|&(x, y)| on_axis(x, axes.log_x) && on_axis(y, axes.log_y))
        .fold(
            (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ),
            |(a, b, c, d), (x, y)| (a.min(x), b.max(x), c.min(y), d.max(y)),
        );
    match x_lo <= x_hi {
        true => (x_lo, x_hi, y_lo, y_hi),
        false => (1.0, 1.0, 1.0, 1.0),
    }
}

fn draw_lines<'a, X, Y>(
    path: &Path,
    mut chart: ChartContext<'a, BitMapBackend<'a>, Cartesian2d<X, Y>>,
    axes: &Axes,
    lines: &[Line],
) -> Result<()>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc(axes.x_desc)
        .y_desc(axes.y_desc)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .draw()
        .map_err(|e| plot_error(path, e))?;
    for line in lines.iter().filter(|l| !l.points.is_empty()) {
        let joined: Vec<usize> = match line.join {
            Join::Front => pareto_front(&line.points),
            Join::All => {
                let mut order: Vec<usize> = (0..line.points.len()).collect();
                order.sort_by(|&a, &b| line.points[a].0.total_cmp(&line.points[b].0));
                order
            }
        };
        let (color, bold) = (line.color, line.bold);
        let style = if bold {
            color.stroke_width(3)
        } else {
            color.mix(0.6).stroke_width(1)
        };
        chart
            .draw_series(LineSeries::new(
                joined.iter().map(|&i| line.points[i]),
                style,
            ))
            .map_err(|e| plot_error(path, e))?
            .label(line.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
        chart
            .draw_series(line.points.iter().enumerate().map(|(i, &p)| {
                // Points off the front are fainter.
                let shade = if joined.contains(&i) { 1.0 } else { 0.45 };
                if bold {
                    Circle::new(p, 4, color.mix(shade).filled())
                } else {
                    Circle::new(p, 4, color.mix(shade).stroke_width(1))
                }
            }))
            .map_err(|e| plot_error(path, e))?;
        let font = (FAMILY, 13).into_font().color(&color);
        // Above the point on bold lines, below it on thin ones: a preset's two points
        // (blur on and off) often sit close.
        let offset = if bold { (6, -16) } else { (6, 4) };
        chart
            .draw_series(
                line.points
                    .iter()
                    .zip(&line.point_labels)
                    .filter_map(|(&p, label)| {
                        label.map(|text| {
                            EmptyElement::at(p) + Text::new(text.to_string(), offset, font.clone())
                        })
                    }),
            )
            .map_err(|e| plot_error(path, e))?;
    }
    // No series, no legend (an empty box otherwise).
    if lines.iter().any(|l| !l.points.is_empty()) {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font((FAMILY, 15))
            .draw()
            .map_err(|e| plot_error(path, e))?;
    }
    Ok(())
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

/// GPU ms of each method's kernel and blur (y) against the number of pixels (x), both axes
/// logarithmic, one line per method (the points with `blur` set).
pub fn timing_plot(path: &Path, points: &[MethodPoint], title: &str) -> Result<()> {
    let lines = method_lines(points, &[true], Join::All, |method, _| {
        method.name().to_string()
    });
    let axes = Axes {
        x_desc: "pixels (log scale)",
        y_desc: "GPU ms, kernel and blur (log scale)",
        log_x: true,
        log_y: true,
    };
    line_chart(path, title, (900, 600), &axes, &lines)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_front_keeps_only_undominated_points_in_order_of_time() {
        // A sweep that zig-zags: (3, 0.5) is beaten by (2, 0.4), (5, 0.3) ties (4, 0.3) in
        // error and loses in time, and the duplicate of (2, 0.4) is dropped.
        let points = [
            (4.0, 0.3),
            (1.0, 0.9),
            (3.0, 0.5),
            (2.0, 0.4),
            (5.0, 0.3),
            (2.0, 0.4),
            (8.0, 0.1),
        ];
        assert_eq!(pareto_front(&points), [1, 3, 0, 6]);
        assert!(pareto_front(&[]).is_empty());
    }

    #[test]
    fn a_pareto_plot_with_labels_and_dominated_points_is_written() {
        let dir = std::env::temp_dir().join(format!("vkao-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("pareto.png");
        let point = |x, y, label| MethodPoint {
            method: Method::Gtao,
            blur: true,
            half: false,
            x,
            y,
            label,
        };
        let points = [
            point(1.0, 0.5, Some("low")),
            point(2.0, 0.6, None),
            point(3.0, 0.2, Some("medium")),
            MethodPoint {
                blur: false,
                ..point(1.5, 0.3, Some("thin"))
            },
            MethodPoint {
                half: true,
                ..point(0.7, 0.4, Some("medium"))
            },
        ];
        pareto(&path, &points, "test").unwrap();
        let (w, h) = image::image_dimensions(&path).unwrap();
        assert_eq!((w, h), (1000, 640));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn charts_without_a_point_are_written_with_empty_axes() {
        // A view whose interior holds no pixel gives no errors: its charts, logarithmic
        // axes included, once searched for ticks until memory ran out.
        let dir = std::env::temp_dir().join(format!("vkao-plot-empty-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        type Chart = fn(&Path, &[MethodPoint], &str) -> Result<()>;
        let charts: [(&str, Chart, (u32, u32)); 4] = [
            ("pareto.png", pareto, (1000, 640)),
            ("path-pareto.png", path_pareto, (1000, 640)),
            ("errors.png", path_errors, (1000, 640)),
            ("timing.png", timing_plot, (900, 600)),
        ];
        for (name, chart, size) in charts {
            let path = dir.join(name);
            chart(&path, &[], "no pixels").unwrap();
            assert_eq!(image::image_dimensions(&path).unwrap(), size, "{name}");
        }
        // A time of 0 on a logarithmic axis is left off its bounds too.
        let zero = MethodPoint {
            method: Method::Gtao,
            blur: true,
            half: false,
            x: 0.0,
            y: 0.0,
            label: None,
        };
        timing_plot(&dir.join("timing.png"), &[zero], "zero").unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
