//! How much memory a frame needs, estimated before anything is created, against what the
//! device reports: a frame that cannot fit is refused with the estimate instead of failing
//! (or swapping) part-way.
//!
//! The estimate counts what [`crate::headless::Frame`] allocates at the rendered size (the view
//! and its guard band): the prepass's D32 depth, linear depth and (for given normals) normal
//! image, the intermediates of the chain's plan ([`crate::chain::plan::Plan::device_bytes`]:
//! the R16F AO image, the blur's R16F temporary, gtao's weight image, bent normals, half
//! resolution's images and each method's two history buffers), the vertex and index
//! buffers, and the host-visible readbacks of linear depth at the rendered size, and of each
//! method's AO, bent normals and normals at the view's size. The host side of a command-line run holds those readbacks
//! once more, and encodes one image at a time (RGB f32 for EXR, 12 bytes a pixel).

use ash::vk;
use serde::Serialize;

use crate::chain::plan::{Plan, PlanInputs};
use crate::error::{Error, Result};
use crate::headless::Mesh;
use crate::passes::temporal::HISTORY_TEXEL_BYTES;
use crate::settings::normals::{NormalEncoding, NormalSource};
use crate::settings::{AoSettings, FrameSettings};
use crate::vk::Context;

/// What the ray-traced reference's structure (Embree's BVH and its copy of the triangles)
/// takes a triangle, measured: 44.7 M triangles of a strip took 4.3 GB beyond the same run
/// without the reference (96 bytes each), rounded up.
pub const REFERENCE_TRIANGLE_BYTES: u64 = 128;

/// The memory a frame needs, in bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Footprint {
    /// Device-local images and buffers.
    pub device_bytes: u64,
    /// Of those, the scene's vertex and index buffers.
    pub geometry_bytes: u64,
    /// Host-visible readback buffers (device memory on a GPU that maps them, host memory on
    /// a CPU device).
    pub readback_bytes: u64,
    /// The command line's own copies: the scene itself (f64 positions and u32 triangles),
    /// the images read back, one EXR being encoded, and when the reference is traced its
    /// values and its ray-tracing structure ([`REFERENCE_TRIANGLE_BYTES`] a triangle).
    pub host_bytes: u64,
}

impl Footprint {
    /// The estimate for `frame` with `ao`'s methods and blur, drawing `mesh`; `reference`
    /// when the ray-traced reference is computed too.
    pub fn of(frame: &FrameSettings, ao: &AoSettings, mesh: &Mesh, reference: bool) -> Footprint {
        let rendered = frame.render_extent();
        let pixels = |e: vk::Extent2D| u64::from(e.width) * u64::from(e.height);
        let view = pixels(frame.extent());
        let given_normals = ao.normals == NormalSource::Given;
        // The chain the frame builds, from the prepass's linear depth.
        let plan = Plan::new(
            ao,
            PlanInputs {
                linearizes: false,
                normals: given_normals.then_some(NormalEncoding::Xyz),
                orthographic: frame.projection.depth_mapping().orthographic,
                // The depth reads change no image, so not a byte: either device will do.
                cpu_device: false,
                views: 1,
            },
        );
        let geometry = mesh.positions.len() as u64 * 12 + mesh.triangles.len() as u64 * 12;
        // The prepass's D32 depth and R32F linear depth, and its RGBA16F normals.
        let prepass = (4 + 4 + if given_normals { 8 } else { 0 }) * pixels(rendered);
        let device_bytes = prepass + plan.device_bytes(rendered, HISTORY_TEXEL_BYTES) + geometry;
        // Linear depth (R32F) of the whole rendered image (the march reads the guard band
        // too); each method's AO (R16F), each bent normal and the normals (RGBA16F), at the
        // view's size.
        let bent = plan
            .methods
            .iter()
            .filter_map(|m| m.kernel())
            .filter(|k| k.bent_normals);
        let readback_texels =
            2 * ao.methods.len() as u64 + 8 * (bent.count() as u64 + u64::from(given_normals));
        let readback_bytes = readback_texels * view + 4 * pixels(rendered);
        // The reference's values, and its ray-tracing structure over every triangle.
        let reference_bytes = if reference {
            4 * view + REFERENCE_TRIANGLE_BYTES * mesh.triangles.len() as u64
        } else {
            0
        };
        // The mesh as loaded (24 bytes a vertex, 12 a triangle) and its upload's f32 copy.
        let scene = mesh.positions.len() as u64 * (24 + 12) + mesh.triangles.len() as u64 * 12;
        Footprint {
            device_bytes,
            geometry_bytes: geometry,
            readback_bytes,
            host_bytes: scene + readback_bytes + reference_bytes + 12 * view,
        }
    }

    /// Device-local and readback bytes together.
    pub fn device_total(&self) -> u64 {
        self.device_bytes + self.readback_bytes
    }
}

/// What the device reports of its memory, in bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct DeviceMemory {
    /// The largest device-local heap.
    pub largest_device_local: u64,
    /// All heaps together.
    pub total: u64,
}

impl DeviceMemory {
    /// The heaps of `ctx`'s device.
    pub fn of(ctx: &Context) -> DeviceMemory {
        // SAFETY: the physical device was enumerated from this instance, and both live as
        // long as `ctx`; the call only reads properties.
        let properties = unsafe {
            ctx.instance
                .get_physical_device_memory_properties(ctx.physical_device)
        };
        let heaps = &properties.memory_heaps[..properties.memory_heap_count as usize];
        let largest_device_local = heaps
            .iter()
            .filter(|h| h.flags.contains(ash::vk::MemoryHeapFlags::DEVICE_LOCAL))
            .map(|h| h.size)
            .max()
            .unwrap_or(0);
        DeviceMemory {
            largest_device_local,
            total: heaps.iter().map(|h| h.size).sum(),
        }
    }
}

/// Gigabytes, for messages.
pub fn gigabytes(bytes: u64) -> String {
    let gb = bytes as f64 / 1e9;
    if gb >= 10.0 {
        format!("{gb:.0} GB")
    } else if gb >= 0.1 {
        format!("{gb:.1} GB")
    } else {
        format!("{:.1} MB", bytes as f64 / 1e6)
    }
}

/// Refuses a frame whose estimate exceeds what `memory` reports: its device-local part the
/// largest device-local heap, or its whole the heaps together. The message names the size
/// and the settings that shrink it.
pub fn check(frame: &FrameSettings, need: &Footprint, memory: &DeviceMemory) -> Result<()> {
    let too_much =
        need.device_bytes > memory.largest_device_local || need.device_total() > memory.total;
    if too_much && need.geometry_bytes > need.device_total() / 2 {
        // The scene, not the image, is what does not fit: say so.
        return Err(Error::invalid(
            "scene size",
            format!(
                "the scene's vertex and index buffers need about {} of device memory (the frame about {} more), more than this device reports ({} in its largest device-local heap, {} in all); use a smaller scene",
                gigabytes(need.geometry_bytes),
                gigabytes(need.device_total() - need.geometry_bytes),
                gigabytes(memory.largest_device_local),
                gigabytes(memory.total)
            ),
        ));
    }
    if too_much {
        let guard = 2 * frame.guard_band;
        return Err(Error::invalid(
            "image size",
            format!(
                "a {}x{} frame ({}x{} with its guard band) needs about {} of device memory ({} for images, {} for readbacks), more than this device reports ({} in its largest device-local heap, {} in all); use a smaller width and height, a smaller guard band or fewer methods",
                frame.width,
                frame.height,
                frame.width + guard,
                frame.height + guard,
                gigabytes(need.device_total()),
                gigabytes(need.device_bytes),
                gigabytes(need.readback_bytes),
                gigabytes(memory.largest_device_local),
                gigabytes(memory.total)
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::method::Method;
    use crate::view::{Camera, Far, Projection};
    use glam::DVec3;

    fn frame(side: u32, guard_band: u32) -> FrameSettings {
        FrameSettings {
            guard_band,
            ..FrameSettings::new(
                side,
                side,
                Camera::new(DVec3::Z, DVec3::ZERO, DVec3::Y),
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
    fn the_estimate_counts_every_image_and_readback() {
        let mesh = Mesh {
            positions: vec![DVec3::ZERO; 3],
            triangles: vec![[0, 1, 2]],
        };
        let ao = AoSettings {
            methods: vec![Method::Ssao, Method::Hemi, Method::Hbao, Method::Gtao],
            ..AoSettings::default()
        };
        let f = Footprint::of(&frame(100, 10), &ao, &mesh, true);
        // At 120 x 120: the D32 depth and R32F linear depth (4 bytes each), the R16F AO and
        // the one-pass denoise's R16F temporary (2 each), gtao's RG16F weights (4); 36 + 12
        // bytes of geometry. Readbacks: linear depth at 120 x 120 (4), four R16F AO at
        // 100 x 100 (2).
        assert_eq!(f.device_bytes, (4 + 4 + 2 + 2 + 4) * 120 * 120 + 48);
        assert_eq!(f.readback_bytes, 4 * 120 * 120 + 4 * 2 * 100 * 100);
        // The scene on the host: 3 vertices of 24 + 12 bytes, one triangle of 12 (and 128
        // of the reference's ray-tracing structure).
        assert_eq!(
            f.host_bytes,
            3 * 36 + 12 + f.readback_bytes + 4 * 100 * 100 + 128 + 12 * 100 * 100
        );
        // A 22M-triangle scene is no longer "0.0 MB on the host".
        let big = Mesh {
            positions: vec![DVec3::ZERO; 11_000_000],
            triangles: vec![[0, 1, 2]; 22_000_000],
        };
        let host = Footprint::of(&frame(100, 10), &ao, &big, false).host_bytes;
        assert!(host > 11_000_000 * 36 + 22_000_000 * 12, "{host}");
        let no_blur = AoSettings {
            blur_radius: 0,
            ..ao.clone()
        };
        assert_eq!(
            Footprint::of(&frame(100, 10), &no_blur, &mesh, false).device_bytes,
            (4 + 4 + 2 + 4) * 120 * 120 + 48
        );
        // Accumulation adds two history buffers a method.
        let accumulated = AoSettings {
            temporal_frames: 16,
            ..ao.clone()
        };
        assert_eq!(
            Footprint::of(&frame(100, 10), &accumulated, &mesh, false).device_bytes,
            f.device_bytes + 4 * 2 * HISTORY_TEXEL_BYTES * 120 * 120
        );
        // Given normals: the prepass's RGBA16F normals (8 bytes), and their readback.
        let given = AoSettings {
            normals: NormalSource::Given,
            ..ao.clone()
        };
        let with_normals = Footprint::of(&frame(100, 10), &given, &mesh, true);
        assert_eq!(with_normals.device_bytes, f.device_bytes + 8 * 120 * 120);
        assert_eq!(
            with_normals.readback_bytes,
            f.readback_bytes + 8 * 100 * 100
        );
        // A 16384 x 16384 render with every method: 16 bytes a rendered pixel and 12 a view
        // pixel, about 7.5 GB on the device.
        let big = Footprint::of(&frame(16384, 16), &ao, &mesh, false);
        assert_eq!(gigabytes(big.device_total()), "7.5 GB");
    }

    #[test]
    fn a_frame_over_the_reported_heaps_is_refused_with_its_estimate() {
        let need = Footprint {
            device_bytes: 6_000_000_000,
            geometry_bytes: 1_000,
            readback_bytes: 5_000_000_000,
            host_bytes: 0,
        };
        let roomy = DeviceMemory {
            largest_device_local: 8_000_000_000,
            total: 24_000_000_000,
        };
        check(&frame(16384, 16), &need, &roomy).unwrap();
        let small = DeviceMemory {
            largest_device_local: 8_000_000_000,
            total: 10_000_000_000,
        };
        let text = check(&frame(16384, 16), &need, &small)
            .unwrap_err()
            .to_string();
        assert_eq!(
            text,
            "invalid image size: a 16384x16384 frame (16416x16416 with its guard band) needs about 11 GB of device memory (6.0 GB for images, 5.0 GB for readbacks), more than this device reports (8.0 GB in its largest device-local heap, 10 GB in all); use a smaller width and height, a smaller guard band or fewer methods"
        );
        let tight = DeviceMemory {
            largest_device_local: 5_000_000_000,
            total: 24_000_000_000,
        };
        assert!(check(&frame(16384, 16), &need, &tight).is_err());
        // A scene that is most of it is named as the cause, not the image.
        let heavy = Footprint {
            device_bytes: 9_000_000_000,
            geometry_bytes: 8_500_000_000,
            readback_bytes: 1_000_000,
            host_bytes: 0,
        };
        let text = check(&frame(32, 16), &heavy, &small)
            .unwrap_err()
            .to_string();
        assert!(
            text.starts_with(
                "invalid scene size: the scene's vertex and index buffers need about 8.5 GB of \
                 device memory (the frame about 0.5 GB more)"
            ) && text.ends_with("use a smaller scene"),
            "{text}"
        );
    }
}
