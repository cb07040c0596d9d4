//! The view a frame renders: image size, camera, projection and guard band, with the
//! figures the passes derive from them (the rendered extent, the widened projection, the
//! kernels' frustum).

use ash::vk;
use glam::DMat4;

use super::{Camera, Frustum, Projection};
use crate::error::{Error, Result};
use crate::vk::Context;

/// Image size, camera and projection of a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameSettings {
    /// Output image width in pixels, without the guard band.
    pub width: u32,
    /// Output image height in pixels, without the guard band.
    pub height: u32,
    /// Where the view is seen from.
    pub camera: Camera,
    /// The perspective and depth convention of the view.
    pub projection: Projection,
    /// Where the view axis lands in the view's NDC (x right, y down): (0, 0) for a centred
    /// frustum, a TAA jitter or an asymmetric frustum otherwise ([`Frustum::offset`]).
    pub off_centre: [f64; 2],
    /// Pixels rendered around the view on each side so that AO sees occluders just outside
    /// it; outputs are cropped back to exactly `width` x `height`.
    pub guard_band: u32,
}

impl FrameSettings {
    /// A view without guard band.
    pub fn new(width: u32, height: u32, camera: Camera, projection: Projection) -> Self {
        FrameSettings {
            width,
            height,
            camera,
            projection,
            off_centre: [0.0; 2],
            guard_band: 0,
        }
    }

    /// Checks the camera, the projection and that the size (with guard band) fits the device.
    pub fn validate(&self, ctx: &Context) -> Result<()> {
        self.camera.validate()?;
        self.projection.validate()?;
        if !self.off_centre.iter().all(|o| o.is_finite()) {
            return Err(Error::setting(
                "off_centre",
                "finite",
                format!("{:?}", self.off_centre),
            ));
        }
        let max = ctx.info().max_image_dimension_2d;
        for (name, value) in [("width", self.width), ("height", self.height)] {
            if value == 0 || value > max {
                return Err(Error::setting(
                    name,
                    format!("between 1 and {max} (this device's limit)"),
                    value,
                ));
            }
        }
        let rendered = self.render_extent_u64();
        if rendered.0.max(rendered.1) > u64::from(max) {
            return Err(Error::setting(
                "guard_band",
                format!("small enough for the rendered image to fit this device's limit of {max}"),
                format!(
                    "{} (a {}x{} image)",
                    self.guard_band, rendered.0, rendered.1
                ),
            ));
        }
        Ok(())
    }

    fn render_extent_u64(&self) -> (u64, u64) {
        let g = 2 * u64::from(self.guard_band);
        (u64::from(self.width) + g, u64::from(self.height) + g)
    }

    /// Width over height of the view.
    pub fn aspect(&self) -> f64 {
        f64::from(self.width) / f64::from(self.height)
    }

    /// The size of the output images.
    pub fn extent(&self) -> vk::Extent2D {
        vk::Extent2D {
            width: self.width,
            height: self.height,
        }
    }

    /// The size every pass renders at: the view plus the guard band on each side.
    pub fn render_extent(&self) -> vk::Extent2D {
        vk::Extent2D {
            width: self.width + 2 * self.guard_band,
            height: self.height + 2 * self.guard_band,
        }
    }

    /// Where the view lies in the rendered image: inside the guard band.
    pub fn view_rect(&self) -> vk::Rect2D {
        let band = self.guard_band as i32;
        vk::Rect2D {
            offset: vk::Offset2D { x: band, y: band },
            extent: self.extent(),
        }
    }

    /// The view's part of an image of the rendered size (one value a pixel, row 0 at the
    /// top): the rendered image without its guard band.
    pub fn crop_to_view<T: Copy>(&self, rendered: &[T]) -> Vec<T> {
        let band = self.guard_band as usize;
        let width = self.width as usize;
        rendered
            .chunks_exact(self.render_extent().width as usize)
            .skip(band)
            .take(self.height as usize)
            .flat_map(|row| &row[band..band + width])
            .copied()
            .collect()
    }

    /// The projection of the view: [`Projection::matrix`] with its axis moved to
    /// `off_centre`.
    pub fn view_matrix(&self) -> DMat4 {
        let mut m = self.projection.matrix(self.aspect());
        // Perspective: x/w gains -m[2][0] since w = -z.
        m.z_axis.x = -self.off_centre[0];
        m.z_axis.y = -self.off_centre[1];
        m
    }

    /// The projection of the rendered image: the view's, widened so that the view's pixels
    /// keep their exact centres inside the guard band (NDC scaled by view / rendered size).
    pub fn render_matrix(&self) -> DMat4 {
        let mut m = self.view_matrix();
        let rendered = self.render_extent();
        let scale_x = f64::from(self.width) / f64::from(rendered.width);
        let scale_y = f64::from(self.height) / f64::from(rendered.height);
        m.x_axis.x *= scale_x;
        m.z_axis.x *= scale_x;
        m.y_axis.y *= scale_y;
        m.z_axis.y *= scale_y;
        m
    }

    /// How many pixels a world-space length `radius` at linear depth `depth` spans on
    /// screen (vertically), as the kernels compute it.
    pub fn radius_px(&self, radius: f64, depth: f64) -> f64 {
        radius * f64::from(self.frustum().scale[1]) * 0.5 * f64::from(self.render_extent().height)
            / depth
    }

    /// The same view moved by a TAA jitter of `pixels` (x right, y down): its axis lands
    /// that many pixels away ([`Frustum::offset`] changes by `2 pixels / size`).
    pub fn jittered(&self, pixels: [f64; 2]) -> FrameSettings {
        let size = [f64::from(self.width), f64::from(self.height)];
        FrameSettings {
            off_centre: [0, 1].map(|i| self.off_centre[i] + 2.0 * pixels[i] / size[i]),
            ..*self
        }
    }

    /// The frustum of [`Self::render_matrix`], as the kernels use it.
    pub fn frustum(&self) -> Frustum {
        let m = self.render_matrix();
        Frustum {
            scale: [m.x_axis.x as f32, -m.y_axis.y as f32],
            offset: [-m.z_axis.x as f32, -m.z_axis.y as f32],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::view::Far;
    use glam::{DVec3, DVec4};

    pub(crate) fn frame(guard_band: u32) -> FrameSettings {
        FrameSettings {
            guard_band,
            ..FrameSettings::new(
                64,
                40,
                Camera::new(DVec3::ZERO, DVec3::NEG_Z, DVec3::Y),
                Projection {
                    fov_y_degrees: 60.0,
                    near: 0.1,
                    far: Far::Infinite,
                    reverse_z: true,
                },
            )
        }
    }

    #[test]
    fn the_guard_band_keeps_every_view_pixel_centre() {
        let off = |f: FrameSettings| FrameSettings {
            off_centre: [0.3, -0.05],
            ..f
        };
        let (plain, guarded) = (off(frame(0)), off(frame(16)));
        let (a, b) = (plain.render_matrix(), guarded.render_matrix());
        let point = DVec4::new(0.7, -0.4, -3.0, 1.0);
        let pixel = |m: DMat4, size: (f64, f64)| {
            let c = m * point;
            (
                (c.x / c.w + 1.0) * 0.5 * size.0,
                (c.y / c.w + 1.0) * 0.5 * size.1,
            )
        };
        let p = pixel(a, (64.0, 40.0));
        let q = pixel(b, (96.0, 72.0));
        assert!((q.0 - 16.0 - p.0).abs() < 1e-9 && (q.1 - 16.0 - p.1).abs() < 1e-9);
        assert_eq!(guarded.render_extent().width, 96);
        // The view axis lands at off_centre in the view's NDC.
        let axis = plain.view_matrix() * DVec4::new(0.0, 0.0, -3.0, 1.0);
        assert!((axis.x / axis.w - 0.3).abs() < 1e-12 && (axis.y / axis.w + 0.05).abs() < 1e-12);
        // The frustum is what a host's matrix gives.
        let (_, frustum) =
            crate::view::DepthMapping::from_matrix(guarded.render_matrix().as_mat4()).unwrap();
        assert_eq!(frustum, guarded.frustum());
    }
}
