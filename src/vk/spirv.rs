//! What the host must agree on with a SPIR-V module, read from the module itself: the size
//! of its push-constant block, checked when a kernel is created.

use std::collections::HashMap;

const OP_TYPE_INT: u32 = 21;
const OP_TYPE_FLOAT: u32 = 22;
const OP_TYPE_VECTOR: u32 = 23;
const OP_TYPE_MATRIX: u32 = 24;
const OP_TYPE_STRUCT: u32 = 30;
const OP_TYPE_POINTER: u32 = 32;
const OP_VARIABLE: u32 = 59;
const OP_MEMBER_DECORATE: u32 = 72;
const DECORATION_OFFSET: u32 = 35;
const STORAGE_PUSH_CONSTANT: u32 = 9;

/// The byte size of the module's push-constant block (the end of its last member), `None`
/// when it has none or it holds a type this reader does not size (arrays, nested structs).
pub fn push_constant_bytes(words: &[u32]) -> Option<u32> {
    let mut sizes: HashMap<u32, u32> = HashMap::new();
    let mut structs: HashMap<u32, Vec<u32>> = HashMap::new();
    let mut offsets: HashMap<(u32, u32), u32> = HashMap::new();
    let mut pointers: HashMap<u32, u32> = HashMap::new();
    let mut block = None;
    let mut at = 5;
    while at < words.len() {
        let count = (words[at] >> 16) as usize;
        let op = words[at] & 0xffff;
        let Some(args) = words.get(at + 1..at + count.max(1)) else {
            break;
        };
        match (op, args) {
            (OP_TYPE_INT | OP_TYPE_FLOAT, [id, width, ..]) => {
                sizes.insert(*id, width / 8);
            }
            (OP_TYPE_VECTOR | OP_TYPE_MATRIX, [id, component, n]) => {
                // Vectors of unsized components (bool) stay unsized.
                if let Some(size) = sizes.get(component) {
                    sizes.insert(*id, size * n);
                }
            }
            (OP_TYPE_STRUCT, [id, members @ ..]) => {
                structs.insert(*id, members.to_vec());
            }
            (OP_TYPE_POINTER, [id, _class, pointee]) => {
                pointers.insert(*id, *pointee);
            }
            (OP_VARIABLE, [pointer, _id, class, ..]) if *class == STORAGE_PUSH_CONSTANT => {
                block = pointers.get(pointer).copied();
            }
            (OP_MEMBER_DECORATE, [id, member, DECORATION_OFFSET, offset]) => {
                offsets.insert((*id, *member), *offset);
            }
            _ => {}
        }
        at += count.max(1);
    }
    let block = block?;
    let members = structs.get(&block)?;
    members
        .iter()
        .enumerate()
        .map(|(i, ty)| Some(offsets.get(&(block, i as u32))? + sizes.get(ty)?))
        .try_fold(0, |end, member| Some(end.max(member?)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vk::shaders;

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
            shaders::SSAO_COMP,
            shaders::HEMI_COMP,
            shaders::HBAO_COMP,
            shaders::GTAO_COMP,
            shaders::MEMORY_FLOOR_COMP,
            shaders::ARITHMETIC_PROBE_COMP,
        ] {
            assert_eq!(push_constant_bytes(&words(kernel)), Some(64));
        }
        assert_eq!(push_constant_bytes(&words(shaders::BLUR_COMP)), Some(40));
        assert_eq!(
            push_constant_bytes(&words(shaders::UPSAMPLE_COMP)),
            Some(36)
        );
        assert_eq!(
            push_constant_bytes(&words(shaders::CONTROLS_COMP)),
            Some(24)
        );
        assert_eq!(
            push_constant_bytes(&words(shaders::LINEAR_DEPTH_COMP)),
            Some(24)
        );
        assert_eq!(push_constant_bytes(&words(shaders::PREPASS_VERT)), Some(64));
        for output in [
            shaders::OUTPUT_COMP_R8,
            shaders::OUTPUT_COMP_R16F,
            shaders::OUTPUT_COMP_R32F,
            shaders::OUTPUT_COMP_RGBA16F,
        ] {
            assert_eq!(push_constant_bytes(&words(output)), Some(16));
        }
        assert_eq!(push_constant_bytes(&[0x0723_0203, 0, 0, 1, 0]), None);
    }
}
