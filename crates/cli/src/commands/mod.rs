//! One module per subcommand.

mod env;
mod inspect;
mod mc;
mod mc_stream;
mod mc_table;
mod run;
mod scenario;
mod sensitivity;
mod sensitivity_table;
mod sweep;
mod trim;
mod validate;
mod vehicle;

use anyhow::Result;

use crate::cli::{Cli, Command, ScenarioCommand};

/// Runs the parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Scenario(ScenarioCommand::Show { file }) => scenario::show(file.as_deref()),
        Command::Scenario(ScenarioCommand::List) => scenario::list(),
        Command::Env(args) => env::run(&args),
        Command::Vehicle(args) => vehicle::run(&args),
        Command::Trim(args) => trim::run(&args),
        Command::Run(args) => run::run(&args),
        Command::Mc(args) => mc::run(&args),
        Command::Sweep(args) => sweep::run(&args),
        Command::Sensitivity(args) => sensitivity::run(&args),
        Command::Merge(args) if args.dirs[0].join("sweep.json").exists() => {
            sweep::merge(&args.dirs, &args.out)
        }
        Command::Merge(args) => mc::merge(&args),
        Command::Rerun(args) => mc::rerun(&args),
        Command::Inspect(args) => inspect::run(&args),
        Command::Validate(args) => validate::run(&args),
    }
}
