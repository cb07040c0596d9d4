//! The bytes each image instruction of a SPIR-V module moves, at the size of its image's
//! texel format: what the op counter's byte classes add up ([`super::op_count`]).
//!
//! A storage image declares its format in its type (`r32f`, `rg16f`, ...). A sampled image,
//! and any image whose SPIR-V says `Unknown` (HLSL's textures compile so), takes its texel
//! size from the caller, by descriptor set and binding, which also overrides a declared
//! format (a harness that makes an R8 image R32_UINT to count it still counts its bytes as
//! R8's). A gather fetches four texels; every other read or write one: vkao and XeGTAO
//! sample with point filtering only.

use std::collections::HashMap;

use rspirv::dr::{Instruction, Module, Operand};
use rspirv::spirv::{Decoration, ImageFormat, Op, Word};

/// Texel bytes by (descriptor set, binding), given by the caller.
pub type TexelBytesByBinding = HashMap<(u32, u32), u32>;

/// The texel size of every image a module's instructions use.
pub(super) struct TexelSizes {
    /// Declared format of every image type, and the image type of every sampled image type.
    formats: HashMap<Word, ImageFormat>,
    sampled: HashMap<Word, Word>,
    /// What each value in the functions was made from: its opcode and first id operand.
    made_from: HashMap<Word, (Op, Word)>,
    /// (set, binding) of every decorated global variable.
    bindings: HashMap<Word, (u32, u32)>,
    given: TexelBytesByBinding,
}

impl TexelSizes {
    pub(super) fn of(module: &Module, given: TexelBytesByBinding) -> TexelSizes {
        let mut formats = HashMap::new();
        let mut sampled = HashMap::new();
        for inst in &module.types_global_values {
            match (inst.class.opcode, inst.result_id, inst.operands.as_slice()) {
                (Op::TypeImage, Some(id), operands) => {
                    if let Some(Operand::ImageFormat(format)) = operands.get(6) {
                        formats.insert(id, *format);
                    }
                }
                (Op::TypeSampledImage, Some(id), [Operand::IdRef(image)]) => {
                    sampled.insert(id, *image);
                }
                _ => {}
            }
        }
        let made_from = module
            .functions
            .iter()
            .flat_map(|f| f.blocks.iter().flat_map(|b| &b.instructions))
            .filter_map(|inst| match inst.operands.first() {
                Some(Operand::IdRef(source)) => {
                    Some((inst.result_id?, (inst.class.opcode, *source)))
                }
                _ => None,
            })
            .collect();
        let (mut sets, mut numbers) = (HashMap::new(), HashMap::new());
        for inst in &module.annotations {
            if let [Operand::IdRef(target), Operand::Decoration(decoration), Operand::LiteralBit32(n)] =
                inst.operands.as_slice()
            {
                match decoration {
                    Decoration::DescriptorSet => sets.insert(*target, *n),
                    Decoration::Binding => numbers.insert(*target, *n),
                    _ => None,
                };
            }
        }
        let bindings = numbers
            .into_iter()
            .map(|(variable, binding)| {
                (
                    variable,
                    (sets.get(&variable).copied().unwrap_or(0), binding),
                )
            })
            .collect();
        TexelSizes {
            formats,
            sampled,
            made_from,
            bindings,
            given,
        }
    }

    /// The bytes `inst` reads or writes at its image's format (0 for any other
    /// instruction), or why they cannot be known; `types` is every value's type, by id.
    pub(super) fn bytes_of(
        &self,
        inst: &Instruction,
        types: &HashMap<Word, Word>,
    ) -> Result<u32, String> {
        let texels = match inst.class.opcode {
            Op::ImageGather | Op::ImageDrefGather => 4,
            Op::ImageFetch
            | Op::ImageRead
            | Op::ImageWrite
            | Op::ImageSampleImplicitLod
            | Op::ImageSampleExplicitLod
            | Op::ImageSampleDrefImplicitLod
            | Op::ImageSampleDrefExplicitLod => 1,
            _ => return Ok(0),
        };
        let Some(Operand::IdRef(image)) = inst.operands.first() else {
            return Err(format!("{:?} without an image operand", inst.class.opcode));
        };
        Ok(texels * self.texel_bytes(*image, types)?)
    }

    /// The texel size of the image value `image`: the caller's for its binding, else its
    /// type's declared format.
    fn texel_bytes(&self, image: Word, types: &HashMap<Word, Word>) -> Result<u32, String> {
        let binding = self.variable_of(image).and_then(|v| self.bindings.get(&v));
        if let Some(bytes) = binding.and_then(|b| self.given.get(b)) {
            return Ok(*bytes);
        }
        let ty = types.get(&image).copied().unwrap_or(0);
        let image_type = self.sampled.get(&ty).copied().unwrap_or(ty);
        match self
            .formats
            .get(&image_type)
            .copied()
            .and_then(format_bytes)
        {
            Some(bytes) => Ok(bytes),
            None => Err(match binding {
                Some((set, binding)) => format!(
                    "the image at set {set}, binding {binding} has no texel size in its \
                     type: give it with --texel-bytes {set}.{binding}=BYTES"
                ),
                None => "an image with no texel size in its type and no binding".to_string(),
            }),
        }
    }

    /// The global variable the image value `id` was loaded from, through sampled-image
    /// constructions and copies.
    fn variable_of(&self, mut id: Word) -> Option<Word> {
        for _ in 0..16 {
            match self.made_from.get(&id) {
                Some((Op::Load | Op::SampledImage | Op::Image | Op::CopyObject, source)) => {
                    id = *source;
                }
                Some(_) => return None,
                None => return Some(id),
            }
        }
        None
    }
}

/// The bytes of one texel of `format`; `None` for `Unknown`.
fn format_bytes(format: ImageFormat) -> Option<u32> {
    use ImageFormat as F;
    Some(match format {
        F::R8 | F::R8Snorm | F::R8i | F::R8ui => 1,
        F::R16f
        | F::R16
        | F::R16Snorm
        | F::R16i
        | F::R16ui
        | F::Rg8
        | F::Rg8Snorm
        | F::Rg8i
        | F::Rg8ui => 2,
        F::R32f
        | F::R32i
        | F::R32ui
        | F::Rg16f
        | F::Rg16
        | F::Rg16Snorm
        | F::Rg16i
        | F::Rg16ui
        | F::Rgba8
        | F::Rgba8Snorm
        | F::Rgba8i
        | F::Rgba8ui
        | F::R11fG11fB10f
        | F::Rgb10A2
        | F::Rgb10a2ui => 4,
        F::Rg32f
        | F::Rg32i
        | F::Rg32ui
        | F::Rgba16f
        | F::Rgba16
        | F::Rgba16Snorm
        | F::Rgba16i
        | F::Rgba16ui
        | F::R64i
        | F::R64ui => 8,
        F::Rgba32f | F::Rgba32i | F::Rgba32ui => 16,
        F::Unknown => return None,
    })
}
