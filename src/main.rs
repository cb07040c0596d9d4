//! The `vkao` binary. Every failure ends with exit status 2 and one `error:` line on stderr.

mod cli;

use std::process::ExitCode;

use clap::error::ErrorKind;
use clap::Parser;

use cli::args::{Cli, Command};

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // clap's message ends with usage hints on further lines; keep the first.
            let rendered = e.render().to_string();
            let first = rendered
                .lines()
                .next()
                .unwrap_or("error: invalid arguments");
            eprintln!("{first}");
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Some(Command::Render(args)) => cli::render::run(&args).map(|()| ExitCode::SUCCESS),
        Some(Command::Bench(args)) => cli::bench::run(&args).map(|()| ExitCode::SUCCESS),
        Some(Command::Stress(args)) => cli::stress::run(&args),
        Some(Command::Timing(args)) => cli::timing::run(&args).map(|()| ExitCode::SUCCESS),
        None => cli::render::run(&cli.render).map(|()| ExitCode::SUCCESS),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", cli::flags::message(&e));
            ExitCode::from(2)
        }
    }
}
