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
