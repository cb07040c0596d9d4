//! `vkao stress`: the numerical-stability matrix as a table.

use std::process::ExitCode;

use anyhow::Result;
use vkao_lab::output::OutputSet;
use vkao_lab::stress::{run_matrix, StressReport};

use super::args::StressArgs;
use super::view::{check_out_folder, create_context, create_out_folder, print_validation};

pub fn run(args: &StressArgs) -> Result<ExitCode> {
    check_out_folder(&args.out, "stress.json", &[])?;
    let ctx = create_context(args.validate, args.device.as_deref())?;
    let log = ctx.validation().cloned();
    let rows = run_matrix(&ctx)?;
    say!(
        "{:<40} {:<9} {:>8} {:>8} {:>8} {:>6} {:>10} {:>9}  result",
        "case",
        "method",
        "min",
        "max",
        "mean",
        "NaN",
        "worst",
        "limit"
    );
    for r in &rows {
        let limit = r
            .limit
            .map_or("reported".to_string(), |l| format!("{l:.1e}"));
        say!(
            "{:<40} {:<9} {:>8.4} {:>8.4} {:>8.4} {:>6} {:>10.2e} {:>9}  {}",
            r.case,
            r.method,
            r.min,
            r.max,
            r.mean,
            r.non_finite,
            r.worst,
            limit,
            if r.pass { "pass" } else { "FAIL" }
        );
    }
    let report = StressReport::new(ctx.info(), rows);
    say!(
        "{} rows, {} passed, {} failed",
        report.rows.len(),
        report.passed,
        report.failed
    );
    let out = &args.out;
    create_out_folder(out)?;
    let path = OutputSet::begin(out, "stress.json", &[])?.finish(&report)?;
    say!("wrote {}", path.display());
    let failed = report.failed;
    drop(ctx);
    print_validation(log);
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
