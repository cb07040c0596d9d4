//! `vkao count-ops`: a compute shader's SPIR-V instrumented by
//! [`vkao_lab::timing::op_count`], so that a program outside vkao (the XeGTAO harness of
//! docs/bench/xegtao.md) can count its own passes the way `vkao timing` counts vkao's
//! kernels.

use anyhow::{anyhow, Result};
use vkao::error::Error;
use vkao_lab::input::read_regular;
use vkao_lab::output::write_atomic;
use vkao_lab::timing::op_count::instrument_with;

use super::args::CountOpsArgs;

/// The largest SPIR-V module read: far above any compute shader's.
const MAX_SPIRV_BYTES: u64 = 64 << 20;

pub fn run(args: &CountOpsArgs) -> Result<()> {
    let input = args.input.display();
    let spirv = read_regular(&args.input, MAX_SPIRV_BYTES)
        .map_err(|e| anyhow!("cannot read {input}: {e}"))?;
    // What instrument() calls malformed is the input's fault here, not vkao's.
    let given = args.texel_bytes.iter().copied().collect();
    let instrumented = instrument_with(&spirv, args.class, given).map_err(|e| match e {
        Error::Invariant(reason) => anyhow!("{input}: {reason}"),
        other => anyhow!(other),
    })?;
    write_atomic(&args.out, &instrumented)?;
    say!(
        "wrote {} ({:?} counts at every image write)",
        args.out.display(),
        args.class
    );
    Ok(())
}
