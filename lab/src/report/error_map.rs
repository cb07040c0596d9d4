//! Where a method's error lies: its signed difference from the reference per pixel, drawn
//! on a fixed diverging scale with a legend (`error-METHOD.png`, the values themselves in
//! `error-METHOD.exr`), and the angle of its bent normals to the reference's
//! (`bent-error-METHOD.png`).
//!
//! The colours are ColorBrewer's RdBu, a diverging map that reads for the common forms of
//! colour blindness (it runs from dark blue through white to dark red, so its two sides
//! also differ in lightness from the middle): red where the method is too bright (k_A above
//! the reference's), blue where it is too dark, white where it is exact. Pixels the metrics
//! leave out (background, and geometry next to a depth discontinuity: see
//! [`super::metrics::interior`]) are a neutral grey that no value maps to.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::font::{ensure_font, FAMILY};
use super::metrics::{interior, BENT_NORMAL_MIN_K};
use crate::output::{write_exr, write_png_rgb, OutputSet};
use crate::reference::ReferenceImage;
use vkao::error::{Error, Result};
use vkao::settings::method::Method;

/// |error| at or beyond which the map shows full colour.
pub const ERROR_SCALE: f32 = 0.5;

/// Degrees at or beyond which the bent-normal map shows full colour.
pub const ANGLE_SCALE_DEGREES: f32 = 45.0;

/// The tone of pixels the metrics leave out.
pub const LEFT_OUT: [u8; 3] = [128, 128, 128];

/// Rows of the legend drawn under each map.
pub const LEGEND_ROWS: u32 = 36;

/// RdBu's anchors from -1 (too dark) to +1 (too bright), white at 0.
const DIVERGING: [[u8; 3]; 5] = [
    [33, 102, 172],
    [146, 197, 222],
    [255, 255, 255],
    [244, 165, 130],
    [178, 24, 43],
];

/// From white (0 degrees) to dark red (the scale and beyond): one hue, lightness falling.
const SEQUENTIAL: [[u8; 3]; 3] = [[255, 255, 255], [244, 165, 130], [178, 24, 43]];

/// The colour at `t` in 0..=1 along `anchors`, linear between them.
fn along(anchors: &[[u8; 3]], t: f32) -> [u8; 3] {
    let t = t.clamp(0.0, 1.0) * (anchors.len() - 1) as f32;
    let i = (t.floor() as usize).min(anchors.len() - 2);
    let f = t - i as f32;
    let [a, b] = [anchors[i], anchors[i + 1]];
    [0, 1, 2].map(|c| (f32::from(a[c]) + (f32::from(b[c]) - f32::from(a[c])) * f).round() as u8)
}

/// The map's colour of a signed error (method minus reference).
pub fn error_color(error: f32) -> [u8; 3] {
    along(&DIVERGING, 0.5 + 0.5 * error / ERROR_SCALE)
}

/// The map's colour of an angle in degrees.
pub fn angle_color(degrees: f32) -> [u8; 3] {
    along(&SEQUENTIAL, degrees / ANGLE_SCALE_DEGREES)
}

/// Each pixel's signed error, `estimate - reference`, where `measured`; 0 elsewhere (the
/// EXR of the map; its PNG shows those pixels grey).
pub fn signed_error(estimate: &[f32], reference: &[f32], measured: &[bool]) -> Vec<f32> {
    estimate
        .iter()
        .zip(reference)
        .zip(measured)
        .map(|((&e, &r), &m)| if m { e - r } else { 0.0 })
        .collect()
}

/// The angle in degrees between each pixel's bent normal and the reference's, where it is
/// compared (measured, and the reference's k_A at least [`BENT_NORMAL_MIN_K`], as the
/// metrics compare them); `None` elsewhere.
pub fn bent_angles(
    bent: &[[f32; 3]],
    reference: &[[f32; 3]],
    reference_k: &[f32],
    measured: &[bool],
) -> Vec<Option<f32>> {
    let unit = |v: [f32; 3]| {
        let length = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        (length > 0.0).then(|| v.map(|c| c / length))
    };
    bent.iter()
        .zip(reference)
        .zip(reference_k.iter().zip(measured))
        .map(|((&bent, &reference), (&k, &measured))| {
            if !measured || k < BENT_NORMAL_MIN_K {
                return None;
            }
            let (a, b) = (unit(bent)?, unit(reference)?);
            let cos = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]).clamp(-1.0, 1.0);
            Some(cos.acos().to_degrees())
        })
        .collect()
}

fn draw_error(e: impl std::fmt::Display) -> Error {
    Error::invalid("error map", format!("cannot draw the legend: {e}"))
}

/// The RGB image of a map: `colors` (row 0 at the top), and under it a legend of
/// [`LEGEND_ROWS`] rows: the scale from `ends.0` to `ends.1` as a bar, with its labels,
/// and a swatch of the left-out tone.
fn with_legend(
    colors: &[[u8; 3]],
    (width, height): (u32, u32),
    scale: impl Fn(f32) -> [u8; 3],
    labels: [&str; 3],
) -> Result<Vec<u8>> {
    ensure_font()?;
    let rows = height + LEGEND_ROWS;
    let mut rgb = vec![255u8; (width * rows * 3) as usize];
    for (pixel, color) in rgb.chunks_exact_mut(3).zip(colors) {
        pixel.copy_from_slice(color);
    }
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, rows)).into_drawing_area();
        let (_, legend) = root.split_vertically(height);
        let bar_width = (width as i32 * 2 / 3).max(8);
        let swatch_x = bar_width + (width as i32 / 10).max(4);
        for x in 0..bar_width {
            let [r, g, b] = scale(x as f32 / (bar_width - 1) as f32);
            let line = [(x, 2), (x, 12)];
            legend
                .draw(&PathElement::new(line, RGBColor(r, g, b)))
                .map_err(draw_error)?;
        }
        let [r, g, b] = LEFT_OUT;
        let swatch = [(swatch_x, 2), (width as i32 - 1, 12)];
        legend
            .draw(&Rectangle::new(swatch, RGBColor(r, g, b).filled()))
            .map_err(draw_error)?;
        let size = (f64::from(width) / 28.0).clamp(7.0, 14.0);
        let font = (FAMILY, size).into_font().color(&BLACK);
        let at = [0, bar_width / 2, bar_width];
        for (label, x) in labels.iter().zip(at) {
            let anchor = match x {
                0 => Pos::new(HPos::Left, VPos::Top),
                x if x == bar_width => Pos::new(HPos::Right, VPos::Top),
                _ => Pos::new(HPos::Center, VPos::Top),
            };
            let text = Text::new(label.to_string(), (x, 15), font.pos(anchor));
            legend.draw(&text).map_err(draw_error)?;
        }
        let text = Text::new("left out", (swatch_x, 15), font.clone());
        legend.draw(&text).map_err(draw_error)?;
        root.present().map_err(draw_error)?;
    }
    Ok(rgb)
}

/// The PNG pixels (RGB, `width` x (`height` + [`LEGEND_ROWS`])) of a signed error map:
/// `errors` where `measured`, grey elsewhere, with its legend.
pub fn error_map_rgb(errors: &[f32], measured: &[bool], size: (u32, u32)) -> Result<Vec<u8>> {
    let colors: Vec<[u8; 3]> = errors
        .iter()
        .zip(measured)
        .map(|(&e, &m)| if m { error_color(e) } else { LEFT_OUT })
        .collect();
    let scale = |t: f32| error_color((2.0 * t - 1.0) * ERROR_SCALE);
    let labels = ["-0.5 too dark", "exact", "+0.5 too bright"];
    with_legend(&colors, size, scale, labels)
}

/// The PNG pixels of a bent-normal angle map, as [`error_map_rgb`].
pub fn angle_map_rgb(angles: &[Option<f32>], size: (u32, u32)) -> Result<Vec<u8>> {
    let colors: Vec<[u8; 3]> = angles
        .iter()
        .map(|a| a.map_or(LEFT_OUT, angle_color))
        .collect();
    let scale = |t: f32| angle_color(t * ANGLE_SCALE_DEGREES);
    with_legend(&colors, size, scale, ["0 deg", "22.5", "45 deg off"])
}

/// The files the maps of the method named `name` are written to.
pub fn file_names(name: &str) -> [String; 3] {
    [
        format!("error-{name}.exr"),
        format!("error-{name}.png"),
        format!("bent-error-{name}.png"),
    ]
}

/// Writes into `set` each method's `error-METHOD.exr` and `error-METHOD.png` against
/// `reference`, and for each method with bent normals its `bent-error-METHOD.png`, for a
/// view of `size` whose linear depth is `depth` (which says the pixels measured).
pub fn add_error_maps(
    set: &mut OutputSet,
    ao: &[(Method, Vec<f32>)],
    bent: &[(Method, Vec<[f32; 3]>)],
    reference: &ReferenceImage,
    view: (&[f32], (u32, u32)),
) -> Result<()> {
    for (method, values) in ao {
        add_error_map(set, method.name(), values, reference, view)?;
    }
    let (depth, (w, h)) = view;
    let measured = interior(depth, w as usize, h as usize);
    for (method, vectors) in bent {
        let angles = bent_angles(vectors, &reference.bent, &reference.k, &measured);
        let [_, _, png] = file_names(method.name());
        let rgb = angle_map_rgb(&angles, (w, h))?;
        set.add(&png, |p| write_png_rgb(p, w, h + LEGEND_ROWS, &rgb))?;
    }
    Ok(())
}

/// The signed error map of one method's k_A `values` (EXR and PNG), as
/// [`add_error_maps`] writes each.
pub fn add_error_map(
    set: &mut OutputSet,
    name: &str,
    values: &[f32],
    reference: &ReferenceImage,
    (depth, size): (&[f32], (u32, u32)),
) -> Result<()> {
    let (w, h) = size;
    let measured = interior(depth, w as usize, h as usize);
    let errors = signed_error(values, &reference.k, &measured);
    let [exr, png, _] = file_names(name);
    set.add(&exr, |p| write_exr(p, w, h, &errors))?;
    let rgb = error_map_rgb(&errors, &measured, size)?;
    set.add(&png, |p| write_png_rgb(p, w, h + LEGEND_ROWS, &rgb))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scale_is_white_at_zero_red_when_too_bright_and_blue_when_too_dark() {
        assert_eq!(error_color(0.0), [255, 255, 255]);
        assert_eq!(error_color(0.5), [178, 24, 43]);
        assert_eq!(error_color(9.0), [178, 24, 43]);
        assert_eq!(error_color(-0.5), [33, 102, 172]);
        assert_eq!(error_color(-0.25), [146, 197, 222]);
        // No value maps to the left-out grey.
        for i in -100..=100 {
            assert_ne!(error_color(i as f32 / 100.0), LEFT_OUT);
            assert_ne!(angle_color(i as f32), LEFT_OUT);
        }
    }

    #[test]
    fn the_signed_error_is_the_difference_where_measured_and_zero_elsewhere() {
        let errors = signed_error(&[0.5, 1.0, 1.0], &[0.75, 0.5, 0.25], &[true, true, false]);
        assert_eq!(errors, [-0.25, 0.5, 0.0]);
    }

    #[test]
    fn bent_angles_are_compared_where_the_reference_is_open_enough() {
        let up = [0.0, 1.0, 0.0];
        let side = [1.0, 0.0, 0.0];
        let angles = bent_angles(
            &[up, side, up, up],
            &[up, [0.0, 2.0, 0.0], up, up],
            &[1.0, 1.0, 0.2, 1.0],
            &[true, true, true, false],
        );
        assert_eq!(angles[0], Some(0.0));
        assert!((angles[1].unwrap() - 90.0).abs() < 1e-4);
        assert_eq!(angles[2..], [None, None]);
    }

    #[test]
    fn a_map_has_its_pixels_over_the_legend() {
        let (width, height) = (64, 2);
        let measured: Vec<bool> = (0..128).map(|i| i % 2 == 0).collect();
        let errors = vec![0.5; 128];
        let rgb = error_map_rgb(&errors, &measured, (width, height)).unwrap();
        assert_eq!(rgb.len(), (width * (height + LEGEND_ROWS) * 3) as usize);
        assert_eq!(rgb[0..3], [178, 24, 43]);
        assert_eq!(rgb[3..6], LEFT_OUT);
        // The legend's bar starts blue and ends red, on the first legend row of the bar.
        let row = (height + 4) as usize * width as usize * 3;
        assert_eq!(rgb[row..row + 3], [33, 102, 172]);
        let end = row + (width as usize * 2 / 3 - 1) * 3;
        assert_eq!(rgb[end..end + 3], [178, 24, 43]);
    }
}
