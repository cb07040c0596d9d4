//! 64-bit FNV-1a: the key of a shared pipeline's code, the fingerprint of the shaders'
//! sources (`src/shader_sources.rs`, which `build.rs` and the shader tool include with this
//! file by path, as their `checksum` module), and in the lab the checksum of output files and of its caches. Stable
//! across platforms and Rust versions, unlike std's hasher, and a few lines in any language:
//! offset basis 0xcbf29ce484222325, prime 0x100000001b3, for each byte
//! `h = (h ^ byte) * prime` modulo 2^64. Depends on nothing, so that it can be included by
//! path.

/// An FNV-1a hash being computed.
#[derive(Debug, Clone, Copy)]
pub struct Fnv(pub u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xCBF2_9CE4_8422_2325)
    }
}

impl Fnv {
    /// Hashes `bytes` in.
    pub fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01B3);
        }
    }

    /// Hashes the little-endian bytes of `v` in.
    pub fn f64(&mut self, v: f64) {
        self.bytes(&v.to_le_bytes());
    }
}

/// The FNV-1a hash of `bytes`.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h = Fnv::default();
    h.bytes(bytes);
    h.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        // The reference values of the FNV authors' test suite.
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }
}
