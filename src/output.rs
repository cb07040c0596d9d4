//! Output files, each written completely or not at all: encoded in memory, written to a
//! temporary name in the same folder, then renamed over the final name.

use std::io::Cursor;
use std::path::{Path, PathBuf};

use image::{ImageFormat, Luma, Rgb};

use crate::error::{Error, Result};

fn output_error(path: &Path, message: impl ToString) -> Error {
    Error::Output {
        path: path.to_path_buf(),
        message: message.to_string(),
    }
}

/// Writes `bytes` to `path` atomically (same-folder temporary file, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| output_error(path, "not a file path"))?;
    let temporary: PathBuf = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    std::fs::write(&temporary, bytes)
        .and_then(|()| std::fs::rename(&temporary, path))
        .map_err(|e| {
            let _ = std::fs::remove_file(&temporary);
            output_error(path, e)
        })
}

fn check_size(path: &Path, width: u32, height: u32, len: usize) -> Result<()> {
    if width as usize * height as usize != len {
        return Err(output_error(
            path,
            format!("{len} values do not fill a {width}x{height} image"),
        ));
    }
    Ok(())
}

/// A 32-bit float OpenEXR image whose R channel (and G and B, for viewers) holds `values`,
/// row 0 at the top.
pub fn write_exr(path: &Path, width: u32, height: u32, values: &[f32]) -> Result<()> {
    check_size(path, width, height, values.len())?;
    let image = image::ImageBuffer::from_fn(width, height, |x, y| {
        let v = values[(y * width + x) as usize];
        Rgb([v, v, v])
    });
    let mut bytes = Cursor::new(Vec::new());
    image::DynamicImage::ImageRgb32F(image)
        .write_to(&mut bytes, ImageFormat::OpenExr)
        .map_err(|e| output_error(path, e))?;
    write_atomic(path, bytes.get_ref())
}

/// An 8-bit grayscale PNG of `values`, row 0 at the top.
pub fn write_png_gray(path: &Path, width: u32, height: u32, values: &[u8]) -> Result<()> {
    check_size(path, width, height, values.len())?;
    let image: image::ImageBuffer<Luma<u8>, Vec<u8>> =
        image::ImageBuffer::from_raw(width, height, values.to_vec())
            .ok_or_else(|| output_error(path, "image buffer size mismatch"))?;
    let mut bytes = Cursor::new(Vec::new());
    image
        .write_to(&mut bytes, ImageFormat::Png)
        .map_err(|e| output_error(path, e))?;
    write_atomic(path, bytes.get_ref())
}

/// k_A as 8-bit gray, round(k_A * 255) per the conventions.
pub fn ao_for_eyes(ao: &[f32]) -> Vec<u8> {
    ao.iter()
        .map(|&k| (k.clamp(0.0, 1.0) * 255.0).round() as u8)
        .collect()
}

/// Linear depth for eyes: near geometry bright, far geometry dark, background black.
/// Uses the logarithm of depth so that near and far detail both show.
pub fn depth_for_eyes(depth: &[f32]) -> Vec<u8> {
    let seen = depth.iter().copied().filter(|&d| d > 0.0);
    let (lo, hi) = seen.fold((f32::INFINITY, 0.0f32), |(lo, hi), d| {
        (lo.min(d), hi.max(d))
    });
    let (log_lo, log_hi) = (lo.ln(), hi.ln());
    let span = (log_hi - log_lo).max(f32::MIN_POSITIVE);
    depth
        .iter()
        .map(|&d| {
            if d > 0.0 {
                let t = ((d.ln() - log_lo) / span).clamp(0.0, 1.0);
                (255.0 - t * 215.0).round() as u8
            } else {
                0
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ao_for_eyes_rounds_and_clamps() {
        assert_eq!(
            ao_for_eyes(&[0.0, 1.0, 0.5, 0.999, -0.1, 1.5]),
            vec![0, 255, 128, 255, 0, 255]
        );
    }

    #[test]
    fn depth_for_eyes_maps_near_to_white_far_to_grey_background_to_black() {
        assert_eq!(
            depth_for_eyes(&[1.0, 100.0, 0.0, 10.0]),
            vec![255, 40, 0, 148]
        );
        assert_eq!(depth_for_eyes(&[0.0, 0.0]), vec![0, 0]);
        assert_eq!(depth_for_eyes(&[3.0]), vec![255]);
    }

    #[test]
    fn exr_round_trips_and_failed_writes_leave_nothing() {
        let dir = std::env::temp_dir().join(format!("vkao-output-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.exr");
        let values = [0.0, 0.25, 1.5, 1e6, 3.0, 7.0];
        write_exr(&path, 3, 2, &values).unwrap();
        let back = image::open(&path).unwrap().to_rgb32f();
        assert_eq!((back.width(), back.height()), (3, 2));
        let red: Vec<f32> = back.pixels().map(|p| p.0[0]).collect();
        assert_eq!(red, values);
        assert!(write_exr(&dir.join("bad.exr"), 4, 2, &values).is_err());
        assert!(!dir.join("bad.exr").exists());
        let missing = dir.join("no/such/dir/x.png");
        assert!(write_png_gray(&missing, 1, 1, &[0]).is_err());
        let leftovers = std::fs::read_dir(&dir).unwrap().count();
        assert_eq!(leftovers, 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
