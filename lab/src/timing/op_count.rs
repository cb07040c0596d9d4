//! Counts the arithmetic each pixel of a compute kernel executes, by rewriting its SPIR-V:
//! every basic block adds its own instruction count to a per-invocation counter, and every
//! `imageStore` writes the counter instead of its value. Run like the kernel itself, the
//! instrumented kernel's output image holds the exact dynamic count of each pixel, with its
//! loops, early returns and skipped background as they really ran.
//!
//! What counts, one per scalar operation (per vector component): adds, multiplies,
//! divisions, negations, comparisons, selects, conversions, bit operations and GLSL.std.450
//! functions. A fused multiply-add counts as its multiply and its add (2), as the same
//! expression written out does, so that a compiler's choice to fuse changes no count; a dot
//! product or length of w components as its w multiplies and w - 1 adds, a mix as 3
//! (subtract, multiply, add), a clamp as 2 (min, max), a smoothstep as 8, a cross product as
//! 9. Transcendentals (sin, cos, tan and their inverses and hyperbolics, atan2, exp, exp2,
//! log, log2, pow, sqrt, inverse sqrt, and the root in a length, distance or normalize) form
//! their own class, since a device runs them at another rate. Loads, stores, texel fetches,
//! composites, swizzles and control flow are not arithmetic and are not counted: memory
//! traffic has its own floor. Matrix, carry and extended-multiply instructions are not
//! counted; no kernel here uses them. The memory classes count instructions instead: image
//! reads (fetches, loads, samples, gathers), image writes, and loads and stores of
//! workgroup-shared memory (the depth tile), so that a pass's traffic per pixel is a number
//! no CPU changes; and the bytes those image reads and writes move at each image's texel
//! format ([`super::texels`]). Not counted, since no kernel here uses them: atomics, texel pointers,
//! memory copies, projective and sparse samples, and loads and stores through storage
//! buffers (the accumulation's history, outside the kernels this counts).
//!
//! A block's whole count is added at its start, so the operations that follow an
//! `imageStore` in its own block count towards the value it writes (in these kernels the
//! store is followed only by a branch or a return).

use std::collections::HashMap;

use rspirv::binary::Assemble;
use rspirv::dr::{Instruction, Module, Operand};
use rspirv::spirv::{GlslStd450Op as Gl, Op, StorageClass, Word};

use vkao::error::{Error, Result};

use super::texels::{TexelBytesByBinding, TexelSizes};

/// Which instructions a count includes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum OpClass {
    /// Every arithmetic instruction that is not transcendental.
    Basic,
    /// sin, cos, tan, their inverses and hyperbolics, atan2, exp, exp2, log, log2, pow,
    /// sqrt and inverse sqrt.
    Transcendental,
    /// Image reads: texel fetches (`texelFetch`), image loads (`imageLoad`), samples and
    /// gathers, one each whatever their texel's size.
    ImageReads,
    /// Image writes (`imageStore`), one each.
    ImageWrites,
    /// Loads from workgroup-shared memory, one per load instruction (a scalar or a vector).
    SharedReads,
    /// Stores to workgroup-shared memory, one per store instruction.
    SharedWrites,
    /// The bytes image reads fetch, at each image's texel size (a gather four texels).
    ImageReadBytes,
    /// The bytes image writes store, at each image's texel size.
    ImageWriteBytes,
}

impl OpClass {
    fn counts_bytes(self) -> bool {
        matches!(self, OpClass::ImageReadBytes | OpClass::ImageWriteBytes)
    }
}

/// How many operations of each class one instruction performs.
#[derive(Default)]
struct Cost {
    basic: u32,
    transcendental: u32,
    image_reads: u32,
    image_writes: u32,
    shared_reads: u32,
    shared_writes: u32,
    image_read_bytes: u32,
    image_write_bytes: u32,
}

impl Cost {
    fn of(&self, class: OpClass) -> u32 {
        match class {
            OpClass::Basic => self.basic,
            OpClass::Transcendental => self.transcendental,
            OpClass::ImageReads => self.image_reads,
            OpClass::ImageWrites => self.image_writes,
            OpClass::SharedReads => self.shared_reads,
            OpClass::SharedWrites => self.shared_writes,
            OpClass::ImageReadBytes => self.image_read_bytes,
            OpClass::ImageWriteBytes => self.image_write_bytes,
        }
    }
}

/// The SPIR-V of `spirv` instrumented to write, at every `imageStore`, the number of
/// `class` operations its invocation has executed so far (in every channel, as a float
/// into a float image and as an unsigned integer into an unsigned one).
pub fn instrument(spirv: &[u8], class: OpClass) -> Result<Vec<u8>> {
    instrument_with(spirv, class, TexelBytesByBinding::new())
}

/// [`instrument`], with the texel size of the images at some bindings `given` (for the byte
/// classes: required for an image whose type declares no format, and preferred to one that
/// does).
pub fn instrument_with(
    spirv: &[u8],
    class: OpClass,
    given: TexelBytesByBinding,
) -> Result<Vec<u8>> {
    let malformed = |e: String| Error::Invariant(format!("cannot instrument SPIR-V: {e}"));
    let words = ash::util::read_spv(&mut std::io::Cursor::new(spirv))
        .map_err(|e| malformed(e.to_string()))?;
    let (words, mode_ids) = take_execution_mode_ids(&words);
    let mut module = rspirv::dr::load_words(&words).map_err(|e| malformed(e.to_string()))?;
    let texels = TexelSizes::of(&module, given);
    Instrumenter::new(&mut module, class, texels)
        .ok_or_else(|| malformed("no module header or no 32-bit float type".to_string()))?
        .run(&mut module)
        .map_err(malformed)?;
    let words = put_execution_mode_ids(module.assemble(), &mode_ids).map_err(malformed)?;
    Ok(words.iter().flat_map(|w| w.to_ne_bytes()).collect())
}

/// Every value's type, by id: globals, function parameters and instructions.
fn value_types(module: &Module) -> HashMap<Word, Word> {
    module
        .types_global_values
        .iter()
        .chain(module.functions.iter().flat_map(|f| {
            f.parameters
                .iter()
                .chain(f.blocks.iter().flat_map(|b| &b.instructions))
        }))
        .filter_map(|inst| Some((inst.result_id?, inst.result_type?)))
        .collect()
}

/// rspirv's loader rejects OpExecutionModeId (which `local_size_x_id` compiles to), so those
/// instructions are taken out before loading (`words` without them, and them) ...
pub(super) fn take_execution_mode_ids(words: &[u32]) -> (Vec<u32>, Vec<u32>) {
    let (mut kept, mut taken) = (words[..HEADER_WORDS.min(words.len())].to_vec(), Vec::new());
    let mut end = HEADER_WORDS;
    for (offset, inst) in instructions(words) {
        if inst[0] & 0xFFFF == Op::ExecutionModeId as u32 {
            taken.extend_from_slice(inst);
        } else {
            kept.extend_from_slice(inst);
        }
        end = offset + inst.len();
    }
    // Words past a malformed instruction stay, for the loader to report.
    kept.extend_from_slice(words.get(end..).unwrap_or(&[]));
    (kept, taken)
}

/// ... and put back after the entry points and execution modes, where they belong.
pub(super) fn put_execution_mode_ids(
    words: Vec<u32>,
    mode_ids: &[u32],
) -> std::result::Result<Vec<u32>, String> {
    if mode_ids.is_empty() {
        return Ok(words);
    }
    let at = instructions(&words)
        .filter(|(_, inst)| {
            let opcode = inst[0] & 0xFFFF;
            opcode == Op::EntryPoint as u32 || opcode == Op::ExecutionMode as u32
        })
        .map(|(offset, inst)| offset + inst.len())
        .last()
        .ok_or("execution modes without an entry point")?;
    let mut out = words[..at].to_vec();
    out.extend_from_slice(mode_ids);
    out.extend_from_slice(&words[at..]);
    Ok(out)
}

const HEADER_WORDS: usize = 5;

/// The instructions of a SPIR-V module, each as its word offset and its words; stops at a
/// malformed length.
fn instructions(words: &[u32]) -> impl Iterator<Item = (usize, &[u32])> {
    let mut offset = HEADER_WORDS;
    std::iter::from_fn(move || {
        let count = (*words.get(offset)? >> 16) as usize;
        let inst = words.get(offset..offset + count).filter(|_| count > 0)?;
        offset += count;
        Some((offset - count, inst))
    })
}

struct Instrumenter {
    class: OpClass,
    next_id: Word,
    glsl: Option<Word>,
    /// Component type and count of every vector type, by id; scalars are absent.
    vectors: HashMap<Word, (Word, u32)>,
    /// Result type of every value, by id.
    types: HashMap<Word, Word>,
    /// Pointer types into workgroup-shared memory.
    shared_pointers: std::collections::HashSet<Word>,
    uint: Word,
    float: Word,
    counter: Word,
    constants: HashMap<u32, Word>,
    new_globals: Vec<Instruction>,
    texels: TexelSizes,
}

impl Instrumenter {
    fn new(module: &mut Module, class: OpClass, texels: TexelSizes) -> Option<Instrumenter> {
        let (mut uint, mut float, mut private_uint) = (None, None, None);
        let mut vectors = HashMap::new();
        let mut shared_pointers = std::collections::HashSet::new();
        for inst in &module.types_global_values {
            let id = inst.result_id;
            match (inst.class.opcode, inst.operands.as_slice()) {
                (Op::TypeInt, [Operand::LiteralBit32(32), Operand::LiteralBit32(0)]) => uint = id,
                (Op::TypeFloat, [Operand::LiteralBit32(32), ..]) => float = id,
                (Op::TypeVector, [Operand::IdRef(component), Operand::LiteralBit32(n)]) => {
                    vectors.insert(id?, (*component, *n));
                }
                (
                    Op::TypePointer,
                    [Operand::StorageClass(StorageClass::Private), Operand::IdRef(t)],
                ) if Some(*t) == uint => {
                    private_uint = id;
                }
                (Op::TypePointer, [Operand::StorageClass(StorageClass::Workgroup), _]) => {
                    shared_pointers.extend(id);
                }
                _ => {}
            }
        }
        let types = value_types(module);
        let glsl = module
            .ext_inst_imports
            .iter()
            .find(|i| matches!(i.operands.as_slice(), [Operand::LiteralString(s)] if s == "GLSL.std.450"))
            .and_then(|i| i.result_id);
        let mut instrumenter = Instrumenter {
            class,
            next_id: module.header.as_ref()?.bound,
            glsl,
            vectors,
            types,
            shared_pointers,
            uint: 0,
            float: float?,
            counter: 0,
            constants: HashMap::new(),
            new_globals: Vec::new(),
            texels,
        };
        instrumenter.uint = match uint {
            Some(id) => id,
            None => instrumenter.global(
                Op::TypeInt,
                None,
                vec![Operand::LiteralBit32(32), Operand::LiteralBit32(0)],
            ),
        };
        let pointer = match private_uint {
            Some(id) => id,
            None => {
                let operands = vec![
                    Operand::StorageClass(StorageClass::Private),
                    Operand::IdRef(instrumenter.uint),
                ];
                instrumenter.global(Op::TypePointer, None, operands)
            }
        };
        instrumenter.counter = instrumenter.global(
            Op::Variable,
            Some(pointer),
            vec![Operand::StorageClass(StorageClass::Private)],
        );
        Some(instrumenter)
    }

    fn fresh(&mut self) -> Word {
        self.next_id += 1;
        self.next_id - 1
    }

    /// A new type, constant or global variable; returns its id.
    fn global(&mut self, op: Op, result_type: Option<Word>, operands: Vec<Operand>) -> Word {
        let id = self.fresh();
        self.new_globals
            .push(Instruction::new(op, result_type, Some(id), operands));
        id
    }

    fn constant(&mut self, value: u32) -> Word {
        if let Some(&id) = self.constants.get(&value) {
            return id;
        }
        let id = self.global(
            Op::Constant,
            Some(self.uint),
            vec![Operand::LiteralBit32(value)],
        );
        self.constants.insert(value, id);
        id
    }

    /// Components of the value `id` (1 for a scalar or an unknown id).
    fn width_of_value(&self, id: Word) -> u32 {
        self.types
            .get(&id)
            .and_then(|t| self.vectors.get(t))
            .map_or(1, |&(_, n)| n)
    }

    fn width_of_type(&self, ty: Option<Word>) -> u32 {
        ty.and_then(|t| self.vectors.get(&t)).map_or(1, |&(_, n)| n)
    }

    /// The bytes the image instruction `inst` moves, where the class counts them (0
    /// otherwise, so that a count of another class needs no texel size), or why they cannot
    /// be known.
    fn image_bytes(&self, inst: &Instruction) -> std::result::Result<u32, String> {
        match self.class.counts_bytes() {
            true => self.texels.bytes_of(inst, &self.types),
            false => Ok(0),
        }
    }

    /// The operations `inst` performs, by class, or why its bytes cannot be known.
    fn cost(&self, inst: &Instruction) -> std::result::Result<Cost, String> {
        let n = self.width_of_type(inst.result_type);
        let basic = |basic| Cost {
            basic,
            ..Cost::default()
        };
        let first_operand_width = || match inst.operands.first() {
            Some(Operand::IdRef(id)) => self.width_of_value(*id),
            _ => 1,
        };
        let op = inst.class.opcode as u32;
        let into_shared = || match inst.operands.first() {
            Some(Operand::IdRef(pointer)) => self
                .types
                .get(pointer)
                .is_some_and(|t| self.shared_pointers.contains(t)),
            _ => false,
        };
        Ok(match inst.class.opcode {
            Op::ImageFetch
            | Op::ImageRead
            | Op::ImageGather
            | Op::ImageDrefGather
            | Op::ImageSampleImplicitLod
            | Op::ImageSampleExplicitLod
            | Op::ImageSampleDrefImplicitLod
            | Op::ImageSampleDrefExplicitLod => Cost {
                image_reads: 1,
                image_read_bytes: self.image_bytes(inst)?,
                ..Cost::default()
            },
            Op::ImageWrite => Cost {
                image_writes: 1,
                image_write_bytes: self.image_bytes(inst)?,
                ..Cost::default()
            },
            Op::Load if into_shared() => Cost {
                shared_reads: 1,
                ..Cost::default()
            },
            Op::Store if into_shared() => Cost {
                shared_writes: 1,
                ..Cost::default()
            },
            Op::Dot => basic(2 * first_operand_width() - 1),
            Op::ExtInst => self.ext_cost(inst, n),
            // Negation, arithmetic, vector x scalar, any/all/isnan/isinf, logical ops,
            // select, comparisons, bit ops and conversions.
            _ if (126..=142).contains(&op)
                || (154..=157).contains(&op)
                || (164..=191).contains(&op)
                || (194..=205).contains(&op)
                || (109..=116).contains(&op) =>
            {
                basic(n)
            }
            _ => basic(0),
        })
    }

    fn ext_cost(&self, inst: &Instruction, n: u32) -> Cost {
        let (Some(set), Some(Operand::LiteralExtInstInteger(number))) =
            (inst.operands.first(), inst.operands.get(1))
        else {
            return Cost::default();
        };
        if !matches!(set, Operand::IdRef(id) if Some(*id) == self.glsl) {
            return Cost::default();
        }
        let argument_width = match inst.operands.get(2) {
            Some(Operand::IdRef(id)) => self.width_of_value(*id),
            _ => n,
        };
        let (basic, transcendental) = match Gl::from_u32(*number) {
            Some(
                Gl::Sin
                | Gl::Cos
                | Gl::Tan
                | Gl::Asin
                | Gl::Acos
                | Gl::Atan
                | Gl::Atan2
                | Gl::Pow
                | Gl::Exp
                | Gl::Log
                | Gl::Exp2
                | Gl::Log2
                | Gl::Sqrt
                | Gl::InverseSqrt
                | Gl::Sinh
                | Gl::Cosh
                | Gl::Tanh
                | Gl::Asinh
                | Gl::Acosh
                | Gl::Atanh,
            ) => (0, n),
            Some(Gl::Length) => (2 * argument_width - 1, 1),
            Some(Gl::Distance) => (3 * argument_width - 1, 1),
            Some(Gl::Normalize) => (3 * argument_width - 1, 1),
            Some(Gl::Cross) => (9, 0),
            Some(Gl::Fma | Gl::FClamp | Gl::UClamp | Gl::SClamp | Gl::NClamp) => (2 * n, 0),
            Some(Gl::FMix | Gl::IMix) => (3 * n, 0),
            Some(Gl::SmoothStep) => (8 * n, 0),
            Some(_) => (n, 0),
            None => (0, 0),
        };
        Cost {
            basic,
            transcendental,
            ..Cost::default()
        }
    }

    fn run(mut self, module: &mut Module) -> std::result::Result<(), String> {
        let class = self.class;
        let entry_points: Vec<Word> = module
            .entry_points
            .iter()
            .filter_map(|e| match e.operands.get(1) {
                Some(Operand::IdRef(id)) => Some(*id),
                _ => None,
            })
            .collect();
        let zero = self.constant(0);
        let mut functions = std::mem::take(&mut module.functions);
        for function in &mut functions {
            let is_entry = function
                .def
                .as_ref()
                .and_then(|d| d.result_id)
                .is_some_and(|id| entry_points.contains(&id));
            for (index, block) in function.blocks.iter_mut().enumerate() {
                let count = block
                    .instructions
                    .iter()
                    .map(|i| Ok(self.cost(i)?.of(class)))
                    .sum::<std::result::Result<u32, String>>()?;
                let mut rewritten = Vec::with_capacity(block.instructions.len() + 8);
                let mut instructions = std::mem::take(&mut block.instructions)
                    .into_iter()
                    .peekable();
                // Phis and function variables must stay first in their block.
                while let Some(inst) = instructions.next_if(|i| {
                    matches!(
                        i.class.opcode,
                        Op::Phi | Op::Variable | Op::Line | Op::NoLine
                    )
                }) {
                    rewritten.push(inst);
                }
                if is_entry && index == 0 {
                    rewritten.push(store(self.counter, zero));
                }
                if count > 0 {
                    let (loaded, sum) = (self.fresh(), self.fresh());
                    let addend = self.constant(count);
                    rewritten.push(load(self.uint, loaded, self.counter));
                    rewritten.push(Instruction::new(
                        Op::IAdd,
                        Some(self.uint),
                        Some(sum),
                        vec![Operand::IdRef(loaded), Operand::IdRef(addend)],
                    ));
                    rewritten.push(store(self.counter, sum));
                }
                for mut inst in instructions {
                    if inst.class.opcode == Op::ImageWrite {
                        self.write_counter(&mut inst, &mut rewritten)?;
                    }
                    rewritten.push(inst);
                }
                block.instructions = rewritten;
            }
        }
        module.functions = functions;
        // SPIR-V 1.4 and later list every global an entry point uses in its interface.
        let version = module.header.as_ref().map_or(0, |h| h.version);
        if version >= 0x0001_0400 {
            for entry in &mut module.entry_points {
                entry.operands.push(Operand::IdRef(self.counter));
            }
        }
        module.types_global_values.append(&mut self.new_globals);
        if let Some(header) = module.header.as_mut() {
            header.bound = self.next_id;
        }
        Ok(())
    }

    /// Replaces the texel `write` stores with the counter in every component of the
    /// texel's type: converted to float for a float image (vkao's kernels write R32F), as
    /// it is for an unsigned one (XeGTAO's passes write R8_UINT and R32_UINT images, which
    /// the harness makes R32_UINT to count).
    fn write_counter(
        &mut self,
        write: &mut Instruction,
        out: &mut Vec<Instruction>,
    ) -> std::result::Result<(), String> {
        let Some(Operand::IdRef(texel)) = write.operands.get(2).cloned() else {
            return Err("an image write without a texel".to_string());
        };
        let texel_type = self.types.get(&texel).copied().unwrap_or(self.float);
        let (component, width) = match self.vectors.get(&texel_type) {
            Some(&(component, n)) => (component, Some(n)),
            None => (texel_type, None),
        };
        if component != self.float && component != self.uint {
            return Err(
                "an image write of a texel that is neither 32-bit float nor 32-bit unsigned"
                    .to_string(),
            );
        }
        let loaded = self.fresh();
        out.push(load(self.uint, loaded, self.counter));
        let value = if component == self.float {
            let converted = self.fresh();
            out.push(Instruction::new(
                Op::ConvertUToF,
                Some(self.float),
                Some(converted),
                vec![Operand::IdRef(loaded)],
            ));
            converted
        } else {
            loaded
        };
        let replacement = match width {
            Some(n) => {
                let composite = self.fresh();
                out.push(Instruction::new(
                    Op::CompositeConstruct,
                    Some(texel_type),
                    Some(composite),
                    vec![Operand::IdRef(value); n as usize],
                ));
                composite
            }
            None => value,
        };
        write.operands[2] = Operand::IdRef(replacement);
        Ok(())
    }
}

fn load(ty: Word, id: Word, pointer: Word) -> Instruction {
    Instruction::new(Op::Load, Some(ty), Some(id), vec![Operand::IdRef(pointer)])
}

fn store(pointer: Word, value: Word) -> Instruction {
    Instruction::new(
        Op::Store,
        None,
        None,
        vec![Operand::IdRef(pointer), Operand::IdRef(value)],
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use rspirv::dr::Builder;
    use rspirv::spirv::{
        AddressingModel, Capability, Decoration, Dim, ExecutionMode, ExecutionModel,
        FunctionControl, ImageFormat, MemoryModel,
    };

    /// A one-invocation compute shader that adds two constants and writes a four-component
    /// texel to a storage image of `format`: of 32-bit integers of `signedness` (0
    /// unsigned, 1 signed), or of 32-bit floats for `None`.
    fn one_write(signedness: Option<u32>, format: ImageFormat) -> Vec<u8> {
        let mut b = Builder::new();
        b.set_version(1, 0);
        b.capability(Capability::Shader);
        b.memory_model(AddressingModel::Logical, MemoryModel::GLSL450);
        let void = b.type_void();
        let function = b.type_function(void, []);
        let float = b.type_float(32, None);
        let uint = b.type_int(32, 0);
        let int = b.type_int(32, 1);
        let component = match signedness {
            Some(s) => b.type_int(32, s),
            None => float,
        };
        let texel_type = b.type_vector(component, 4);
        let coordinate_type = b.type_vector(int, 2);
        let image_type = b.type_image(component, Dim::Dim2D, 0, 0, 0, 2, format, None);
        let pointer = b.type_pointer(None, StorageClass::UniformConstant, image_type);
        let image = b.variable(pointer, None, StorageClass::UniformConstant, None);
        b.decorate(image, Decoration::DescriptorSet, [Operand::LiteralBit32(0)]);
        b.decorate(image, Decoration::Binding, [Operand::LiteralBit32(3)]);
        let zero = b.constant_bit32(int, 0);
        let coordinate = b.constant_composite(coordinate_type, [zero, zero]);
        let seven = b.constant_bit32(uint, 7);
        let value = b.constant_bit32(component, 0);
        let texel = b.constant_composite(texel_type, [value; 4]);
        let main = b
            .begin_function(void, None, FunctionControl::NONE, function)
            .unwrap();
        b.begin_block(None).unwrap();
        let loaded = b.load(image_type, None, image, None, []).unwrap();
        b.i_add(uint, None, seven, seven).unwrap();
        b.image_write(loaded, coordinate, texel, None, []).unwrap();
        b.ret().unwrap();
        b.end_function().unwrap();
        b.entry_point(ExecutionModel::GLCompute, main, "main", [image]);
        b.execution_mode(main, ExecutionMode::LocalSize, [1, 1, 1]);
        b.module()
            .assemble()
            .iter()
            .flat_map(|w| w.to_ne_bytes())
            .collect()
    }

    /// The instructions that compute the texel the instrumented module's one image write
    /// stores, from the counter's load on (the last load before the write).
    fn written_texel(spirv: &[u8]) -> Vec<Op> {
        let words = ash::util::read_spv(&mut std::io::Cursor::new(spirv)).unwrap();
        let module = rspirv::dr::load_words(words).unwrap();
        let block = &module.functions[0].blocks[0];
        let write = block
            .instructions
            .iter()
            .position(|i| i.class.opcode == Op::ImageWrite)
            .unwrap();
        let counter_load = block.instructions[..write]
            .iter()
            .rposition(|i| i.class.opcode == Op::Load)
            .unwrap();
        block.instructions[counter_load..=write]
            .iter()
            .map(|i| i.class.opcode)
            .collect()
    }

    #[test]
    fn an_unsigned_image_gets_the_counter_as_it_is_and_a_float_one_converted() {
        let uint = instrument(&one_write(Some(0), ImageFormat::R32ui), OpClass::Basic).unwrap();
        assert_eq!(
            written_texel(&uint),
            [Op::Load, Op::CompositeConstruct, Op::ImageWrite]
        );
        let float = instrument(&one_write(None, ImageFormat::R32f), OpClass::Basic).unwrap();
        assert_eq!(
            written_texel(&float),
            [
                Op::Load,
                Op::ConvertUToF,
                Op::CompositeConstruct,
                Op::ImageWrite
            ]
        );
    }

    #[test]
    fn a_signed_image_is_refused() {
        let error = instrument(&one_write(Some(1), ImageFormat::R32i), OpClass::Basic)
            .unwrap_err()
            .to_string();
        assert!(
            error.contains("neither 32-bit float nor 32-bit unsigned"),
            "{error}"
        );
    }

    /// The bytes the one image write of `spirv` stores, by [`TexelSizes`], with the texel
    /// sizes `given` by binding.
    fn written_bytes(spirv: &[u8], given: &[((u32, u32), u32)]) -> Result<u32, String> {
        let words = ash::util::read_spv(&mut std::io::Cursor::new(spirv)).unwrap();
        let module = rspirv::dr::load_words(words).unwrap();
        let texels = TexelSizes::of(&module, given.iter().copied().collect());
        let write = module.functions[0].blocks[0]
            .instructions
            .iter()
            .find(|i| i.class.opcode == Op::ImageWrite)
            .unwrap();
        texels.bytes_of(write, &value_types(&module))
    }

    #[test]
    fn image_bytes_are_the_declared_format_or_the_size_given_for_the_binding() {
        let of = |format| written_bytes(&one_write(None, format), &[]);
        assert_eq!(of(ImageFormat::R16f), Ok(2));
        assert_eq!(of(ImageFormat::Rg16f), Ok(4));
        assert_eq!(of(ImageFormat::Rgba16f), Ok(8));
        assert_eq!(of(ImageFormat::R32f), Ok(4));
        assert_eq!(of(ImageFormat::Rgba32f), Ok(16));
        // HLSL's textures declare no format: their size comes from the caller, by binding.
        let unknown = one_write(None, ImageFormat::Unknown);
        let refused = written_bytes(&unknown, &[]).unwrap_err();
        assert!(refused.contains("--texel-bytes 0.3=BYTES"), "{refused}");
        assert_eq!(written_bytes(&unknown, &[((0, 3), 1)]), Ok(1));
        // A size given for the binding wins over the declared one (a harness counts into
        // R32_UINT what is an R8 image).
        let counted = one_write(Some(0), ImageFormat::R32ui);
        assert_eq!(written_bytes(&counted, &[((0, 3), 1)]), Ok(1));
        assert_eq!(written_bytes(&counted, &[((0, 4), 1)]), Ok(4));
        // The instrumenter refuses a byte count it cannot make, with the same message.
        let error = instrument(&unknown, OpClass::ImageWriteBytes)
            .unwrap_err()
            .to_string();
        assert!(error.contains("--texel-bytes 0.3=BYTES"), "{error}");
        assert!(instrument_with(&unknown, OpClass::ImageWriteBytes, [((0, 3), 1)].into()).is_ok());
    }
}
