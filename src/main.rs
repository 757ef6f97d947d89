//! The `odori` command line: parse, call the library, print errors. Nothing here computes.

mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("odori: error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
