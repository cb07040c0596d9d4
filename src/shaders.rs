//! The SPIR-V of every shader in `glsl/`, shipped prebuilt in `spirv/` (by
//! `vkao-shader-build`; `build.rs` checks it is current) and embedded in the binary: the AO
//! kernels and the passes around them, named after their source file (`GTAO_COMP` for
//! `glsl/gtao.comp`).

include!(concat!(env!("CARGO_MANIFEST_DIR"), "/spirv/shaders.rs"));

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vk::spirv::push_constant_bytes;

    fn words(bytes: &[u8]) -> Vec<u32> {
        bytes
            .chunks_exact(4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect()
    }

    #[test]
    fn the_push_blocks_of_the_shaders_are_read_from_their_spirv() {
        // Sizes of the std430 blocks as the GLSL declares them.
        for kernel in [
            SSAO_COMP,
            HEMI_COMP,
            HBAO_COMP,
            GTAO_COMP,
            MEMORY_FLOOR_COMP,
            ARITHMETIC_PROBE_COMP,
        ] {
            assert_eq!(push_constant_bytes(&words(kernel)), Some(80));
        }
        // The normal matrix after 8 bytes of padding; the accumulation's full block: both
        // the 128 bytes every device takes.
        assert_eq!(push_constant_bytes(&words(GTAO_COMP_NORMALS)), Some(128));
        assert_eq!(push_constant_bytes(&words(TEMPORAL_COMP)), Some(128));
        assert_eq!(push_constant_bytes(&words(BLUR_COMP)), Some(40));
        assert_eq!(push_constant_bytes(&words(UPSAMPLE_COMP)), Some(36));
        assert_eq!(push_constant_bytes(&words(CONTROLS_COMP)), Some(24));
        assert_eq!(push_constant_bytes(&words(LINEAR_DEPTH_COMP)), Some(24));
        assert_eq!(push_constant_bytes(&words(PREPASS_VERT)), Some(64));
        for output in [
            OUTPUT_COMP_R8,
            OUTPUT_COMP_R16F,
            OUTPUT_COMP_R32F,
            OUTPUT_COMP_RGBA16F,
        ] {
            assert_eq!(push_constant_bytes(&words(output)), Some(16));
        }
        assert_eq!(push_constant_bytes(&[0x0723_0203, 0, 0, 1, 0]), None);
    }
}
