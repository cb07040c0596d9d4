//! What the host must agree on with a SPIR-V module, read from the module itself: the size
//! of its push-constant block, checked when a kernel is created, and its descriptor
//! bindings with their image formats, which the tests check against the host's lists.

use std::collections::HashMap;

use ash::vk;

const OP_TYPE_IMAGE: u32 = 25;
const OP_TYPE_SAMPLED_IMAGE: u32 = 27;
const OP_DECORATE: u32 = 71;
const DECORATION_BINDING: u32 = 33;
const DECORATION_DESCRIPTOR_SET: u32 = 34;
const OP_TYPE_INT: u32 = 21;
const OP_TYPE_FLOAT: u32 = 22;
const OP_TYPE_VECTOR: u32 = 23;
const OP_TYPE_MATRIX: u32 = 24;
const OP_TYPE_ARRAY: u32 = 28;
const OP_TYPE_STRUCT: u32 = 30;
const OP_CONSTANT: u32 = 43;
const DECORATION_ARRAY_STRIDE: u32 = 6;
const OP_TYPE_POINTER: u32 = 32;
const OP_VARIABLE: u32 = 59;
const OP_MEMBER_DECORATE: u32 = 72;
const DECORATION_OFFSET: u32 = 35;
const STORAGE_PUSH_CONSTANT: u32 = 9;

/// The byte size of the module's push-constant block (the end of its last member), `None`
/// when it has none or it holds a type this reader does not size (runtime arrays). A struct
/// inside it is sized as the end of its own last member, an array as its stride times its
/// length.
pub fn push_constant_bytes(words: &[u32]) -> Option<u32> {
    let mut sizes: HashMap<u32, u32> = HashMap::new();
    let mut structs: HashMap<u32, Vec<u32>> = HashMap::new();
    let mut offsets: HashMap<(u32, u32), u32> = HashMap::new();
    let mut pointers: HashMap<u32, u32> = HashMap::new();
    let mut strides: HashMap<u32, u32> = HashMap::new();
    let mut constants: HashMap<u32, u32> = HashMap::new();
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
            (OP_DECORATE, [id, DECORATION_ARRAY_STRIDE, stride]) => {
                strides.insert(*id, *stride);
            }
            (OP_CONSTANT, [_type, id, value, ..]) => {
                constants.insert(*id, *value);
            }
            (OP_TYPE_ARRAY, [id, element, length]) => {
                let stride = strides.get(id).or(sizes.get(element)).copied();
                if let (Some(stride), Some(n)) = (stride, constants.get(length)) {
                    sizes.insert(*id, stride * n);
                }
            }
            (OP_TYPE_STRUCT, [id, members @ ..]) => {
                // Member offsets are decorations, which come before every type.
                if let Some(size) = struct_end(*id, members, &sizes, &offsets) {
                    sizes.insert(*id, size);
                }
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
    struct_end(block, structs.get(&block)?, &sizes, &offsets)
}

/// The end of the last member of struct `id` with member types `members`, if each is sized.
fn struct_end(
    id: u32,
    members: &[u32],
    sizes: &HashMap<u32, u32>,
    offsets: &HashMap<(u32, u32), u32>,
) -> Option<u32> {
    members
        .iter()
        .enumerate()
        .map(|(i, ty)| Some(offsets.get(&(id, i as u32))? + sizes.get(ty)?))
        .try_fold(0, |end, member| Some(end.max(member?)))
}

/// One descriptor a module declares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DescriptorBinding {
    /// Its `DescriptorSet` decoration.
    pub set: u32,
    /// Its `Binding` decoration.
    pub binding: u32,
    /// What it is.
    pub kind: DescriptorKind,
}

/// What a descriptor holds, as far as the host's binding lists need to know.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DescriptorKind {
    /// A storage image (`image2D`) with the SPIR-V `ImageFormat` it is declared with (0:
    /// unknown; [`image_format`] names the others).
    StorageImage(u32),
    /// A combined image sampler (`sampler2D`).
    SampledImage,
    /// Anything else (buffers, texel buffers, plain samplers).
    Other,
}

/// The GLSL format qualifier and the Vulkan format of a SPIR-V `ImageFormat`, for those
/// vkao's shaders declare.
pub fn image_format(spirv_format: u32) -> Option<(&'static str, vk::Format)> {
    Some(match spirv_format {
        1 => ("rgba32f", vk::Format::R32G32B32A32_SFLOAT),
        2 => ("rgba16f", vk::Format::R16G16B16A16_SFLOAT),
        3 => ("r32f", vk::Format::R32_SFLOAT),
        7 => ("rg16f", vk::Format::R16G16_SFLOAT),
        9 => ("r16f", vk::Format::R16_SFLOAT),
        15 => ("r8", vk::Format::R8_UNORM),
        _ => return None,
    })
}

/// Every variable of the module decorated with a descriptor set and binding, in order of
/// set and binding.
pub fn descriptor_bindings(words: &[u32]) -> Vec<DescriptorBinding> {
    let mut sets: HashMap<u32, u32> = HashMap::new();
    let mut numbers: HashMap<u32, u32> = HashMap::new();
    let mut images: HashMap<u32, (u32, u32)> = HashMap::new();
    let mut sampled_images: HashMap<u32, u32> = HashMap::new();
    let mut pointers: HashMap<u32, u32> = HashMap::new();
    let mut variables: Vec<(u32, u32)> = Vec::new();
    let mut at = 5;
    while at < words.len() {
        let count = (words[at] >> 16) as usize;
        let op = words[at] & 0xffff;
        let Some(args) = words.get(at + 1..at + count.max(1)) else {
            break;
        };
        match (op, args) {
            (OP_DECORATE, [id, DECORATION_DESCRIPTOR_SET, set]) => {
                sets.insert(*id, *set);
            }
            (OP_DECORATE, [id, DECORATION_BINDING, binding]) => {
                numbers.insert(*id, *binding);
            }
            // id, sampled type, dim, depth, arrayed, multisampled, sampled, format[, access]
            (OP_TYPE_IMAGE, [id, _, _, _, _, _, sampled, format, ..]) => {
                images.insert(*id, (*sampled, *format));
            }
            (OP_TYPE_SAMPLED_IMAGE, [id, image]) => {
                sampled_images.insert(*id, *image);
            }
            (OP_TYPE_POINTER, [id, _class, pointee]) => {
                pointers.insert(*id, *pointee);
            }
            (OP_VARIABLE, [pointer, id, ..]) => {
                variables.push((*pointer, *id));
            }
            _ => {}
        }
        at += count.max(1);
    }
    let mut bindings: Vec<DescriptorBinding> = variables
        .into_iter()
        .filter_map(|(pointer, id)| {
            let ty = pointers.get(&pointer)?;
            let kind = match (images.get(ty), sampled_images.contains_key(ty)) {
                // Sampled 2: used without a sampler, a storage image.
                (Some(&(2, format)), _) => DescriptorKind::StorageImage(format),
                (_, true) => DescriptorKind::SampledImage,
                _ => DescriptorKind::Other,
            };
            Some(DescriptorBinding {
                set: *sets.get(&id)?,
                binding: *numbers.get(&id)?,
                kind,
            })
        })
        .collect();
    bindings.sort_by_key(|b| (b.set, b.binding));
    bindings
}
