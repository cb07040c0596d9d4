//! A deliberately slowed kernel, for testing that a timing comparison notices a slower
//! kernel: the SPIR-V of a compute kernel whose entry point calls the kernel's own `main`
//! `times` times over. Each call computes and stores the same values, so the output is
//! unchanged and the work is `times` as much. Never used outside tests and
//! `VKAO_TEST_SLOW_KERNEL` (see `docs/testing.md`).

use rspirv::binary::Assemble;
use rspirv::dr::{Block, Function, Instruction, Operand};
use rspirv::spirv::{FunctionControl, Op};

use super::op_count::{put_execution_mode_ids, take_execution_mode_ids};
use vkao::error::{Error, Result};

/// `spirv` with its entry point running the original entry function `times` times.
pub fn repeat_entry_point(spirv: &[u8], times: u32) -> Result<Vec<u8>> {
    let malformed = |e: String| Error::Invariant(format!("cannot slow SPIR-V down: {e}"));
    let words = ash::util::read_spv(&mut std::io::Cursor::new(spirv))
        .map_err(|e| malformed(e.to_string()))?;
    let (words, mut mode_ids) = take_execution_mode_ids(&words);
    let mut module = rspirv::dr::load_words(&words).map_err(|e| malformed(e.to_string()))?;
    let entry = match module.entry_points.first().and_then(|e| e.operands.get(1)) {
        Some(&Operand::IdRef(id)) => id,
        _ => return Err(malformed("no entry point".into())),
    };
    let def = module
        .functions
        .iter()
        .filter_map(|f| f.def.as_ref())
        .find(|d| d.result_id == Some(entry))
        .ok_or_else(|| malformed("no entry function".into()))?;
    let (void, function_type) = match (def.result_type, def.operands.get(1)) {
        (Some(void), Some(&Operand::IdRef(ty))) => (void, ty),
        _ => return Err(malformed("an entry function without its type".into())),
    };
    let header = module
        .header
        .as_mut()
        .ok_or_else(|| malformed("no header".into()))?;
    let mut fresh = || {
        header.bound += 1;
        header.bound - 1
    };
    let (wrapper, label) = (fresh(), fresh());
    let mut instructions: Vec<Instruction> = (0..times)
        .map(|_| {
            Instruction::new(
                Op::FunctionCall,
                Some(void),
                Some(fresh()),
                vec![Operand::IdRef(entry)],
            )
        })
        .collect();
    instructions.push(Instruction::new(Op::Return, None, None, vec![]));
    module.functions.push(Function {
        def: Some(Instruction::new(
            Op::Function,
            Some(void),
            Some(wrapper),
            vec![
                Operand::FunctionControl(FunctionControl::NONE),
                Operand::IdRef(function_type),
            ],
        )),
        end: Some(Instruction::new(Op::FunctionEnd, None, None, vec![])),
        parameters: Vec::new(),
        blocks: vec![Block {
            label: Some(Instruction::new(Op::Label, None, Some(label), vec![])),
            instructions,
        }],
    });
    // The entry point and its execution modes now name the wrapper.
    module.entry_points[0].operands[1] = Operand::IdRef(wrapper);
    for mode in &mut module.execution_modes {
        if mode.operands.first() == Some(&Operand::IdRef(entry)) {
            mode.operands[0] = Operand::IdRef(wrapper);
        }
    }
    // OpExecutionModeId: [opcode and length, entry point, mode, ids...], by the word.
    let mut at = 0;
    while at + 1 < mode_ids.len() {
        if mode_ids[at + 1] == entry {
            mode_ids[at + 1] = wrapper;
        }
        at += (mode_ids[at] >> 16).max(1) as usize;
    }
    let words = put_execution_mode_ids(module.assemble(), &mode_ids).map_err(malformed)?;
    Ok(words.iter().flat_map(|w| w.to_ne_bytes()).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use vkao::settings::method::Method;

    #[test]
    fn the_entry_point_calls_the_kernel_the_given_times() {
        for method in Method::ALL {
            let original = method.spec().shader;
            let slowed = repeat_entry_point(original, 3).unwrap();
            let words = ash::util::read_spv(&mut std::io::Cursor::new(&slowed)).unwrap();
            let module = rspirv::dr::load_words(take_execution_mode_ids(&words).0).unwrap();
            let entry = match module.entry_points[0].operands[1] {
                Operand::IdRef(id) => id,
                _ => unreachable!(),
            };
            let wrapper = module
                .functions
                .iter()
                .find(|f| f.def.as_ref().unwrap().result_id == Some(entry))
                .unwrap();
            let calls = &wrapper.blocks[0].instructions;
            assert_eq!(calls.len(), 4, "{method:?}");
            assert!(calls[..3]
                .iter()
                .all(|c| c.class.opcode == Op::FunctionCall));
            assert_eq!(calls[3].class.opcode, Op::Return);
        }
    }
}
