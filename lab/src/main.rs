//! The `vkao` binary. Every failure ends with exit status 2 and one `error:` line on stderr;
//! a `--fail-above` regression against a baseline, after a complete run, with status 1.

#[macro_use]
mod cli;

use std::process::ExitCode;

use clap::error::ErrorKind;
use clap::Parser;

use cli::args::{Cli, Command};

fn main() -> ExitCode {
    // Before any thread starts, so that each inherits the blocked signals.
    vkao_lab::interrupt::install();
    let args = cli::args::join_signed_values(std::env::args_os());
    cli::flags::remember_given(&args);
    let cli = match Cli::try_parse_from(&args) {
        Ok(cli) => cli,
        Err(e) => {
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                say!("{}", e.render().to_string().trim_end());
                return finish(ExitCode::SUCCESS);
            }
            warn!("{}", cli::flags::clap_message(&e.render().to_string()));
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Some(Command::Render(args)) => cli::render::run(&args).map(|()| ExitCode::SUCCESS),
        Some(Command::Bench(args)) => cli::bench::run(&args),
        Some(Command::Stress(args)) => cli::stress::run(&args),
        Some(Command::Timing(args)) => cli::timing::run(&args),
        Some(Command::CountOps(args)) => cli::count_ops::run(&args).map(|()| ExitCode::SUCCESS),
        None => cli::render::run(&cli.render).map(|()| ExitCode::SUCCESS),
    };
    match result {
        Ok(code) => finish(code),
        Err(e) => {
            warn!("error: {}", cli::flags::message(&e));
            ExitCode::from(2)
        }
    }
}

/// `code`, unless stdout could not be written (a closed pipe is no failure: see
/// [`cli::console`]).
fn finish(code: ExitCode) -> ExitCode {
    match cli::console::finish() {
        Some(failure) => {
            warn!("error: {failure}");
            ExitCode::from(2)
        }
        None => code,
    }
}
