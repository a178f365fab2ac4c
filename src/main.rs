//! The `sctc` command line: parses the arguments ([`cli::args`]) and runs
//! the command ([`cli::run`]); everything else is the library's.

mod cli;

use clap::Parser as _;

fn main() -> std::process::ExitCode {
    cli::run::run(cli::args::Cli::parse())
}
