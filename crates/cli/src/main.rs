//! `titan-sim`: the command-line front end of the titan-sim engine.
//!
//! Modules follow the pipeline: arguments ([`cli`]) -> scenario loading ([`input`]) -> one
//! module per command ([`commands`]). Errors are printed once, here; bad input exits with
//! code 2, internal failures with 1.

mod cli;
mod commands;
mod input;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match commands::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        // A closed pipe (`titan-sim ... | head`) is the reader's choice, not a failure.
        Err(err)
            if err.chain().any(|e| {
                e.downcast_ref::<std::io::Error>()
                    .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
            }) =>
        {
            ExitCode::SUCCESS
        }
        // The command said what it saved and how to continue.
        Err(err) if err.is::<input::Interrupted>() => ExitCode::from(130),
        Err(err) => {
            eprintln!("error: {err:#}");
            if input::is_bad_input(&err) {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}
