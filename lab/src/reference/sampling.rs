//! Deterministic sample points for the reference: a Hammersley set per pixel, shifted by a
//! per-pixel random offset (Cranley-Patterson rotation), mapped to the cosine-weighted
//! hemisphere. Each pixel's estimate is unbiased and stratified, and the same seed gives the
//! same image on any machine and thread count.

use glam::DVec3;

/// splitmix64: a well-mixed 64-bit hash, used as the per-pixel random source.
pub fn mix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// A uniform number in [0, 1) from 53 bits of a hash.
fn unit(hash: u64) -> f64 {
    (hash >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The per-pixel shift of the point set.
pub fn pixel_shift(seed: u64, pixel: u64) -> (f64, f64) {
    let h = mix64(seed ^ mix64(pixel));
    (unit(h), unit(mix64(h)))
}

/// The base-2 radical inverse of i.
fn radical_inverse2(i: u32) -> f64 {
    f64::from(i.reverse_bits()) / 4_294_967_296.0
}

/// Point `i` of `n` of the shifted Hammersley set, in [0, 1)^2.
pub fn hammersley(i: u32, n: u32, shift: (f64, f64)) -> (f64, f64) {
    let u = (f64::from(i) + 0.5) / f64::from(n) + shift.0;
    let v = radical_inverse2(i) + shift.1;
    (u.fract(), v.fract())
}

/// A cosine-weighted direction around the unit `normal` from a point in [0, 1)^2.
pub fn cosine_direction(normal: DVec3, (u, v): (f64, f64)) -> DVec3 {
    let (tangent, bitangent) = normal.any_orthonormal_pair();
    let r = u.sqrt();
    let phi = std::f64::consts::TAU * v;
    (tangent * (r * phi.cos()) + bitangent * (r * phi.sin()) + normal * (1.0 - u).max(0.0).sqrt())
        .normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cosine_directions_have_the_cosine_distribution_mean() {
        // E[cos theta] under the cosine density is 2/3.
        let n = DVec3::new(0.3, 0.9, -0.2).normalize();
        let count = 4096;
        let mean = (0..count)
            .map(|i| cosine_direction(n, hammersley(i, count, (0.37, 0.81))).dot(n))
            .sum::<f64>()
            / f64::from(count);
        assert!((mean - 2.0 / 3.0).abs() < 1e-3, "{mean}");
        assert!(
            (0..count).all(|i| cosine_direction(n, hammersley(i, count, (0.1, 0.2))).dot(n) >= 0.0)
        );
    }

    #[test]
    fn shifts_are_deterministic_and_differ_between_pixels() {
        assert_eq!(pixel_shift(7, 42), pixel_shift(7, 42));
        assert_ne!(pixel_shift(7, 42), pixel_shift(7, 43));
        assert_ne!(pixel_shift(7, 42), pixel_shift(8, 42));
        let (u, v) = hammersley(5, 16, (0.9, 0.95));
        assert!((0.0..1.0).contains(&u) && (0.0..1.0).contains(&v));
    }
}
