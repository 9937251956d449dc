//! The `gearwear` command line: argument parsing only; the physics lives in the library.

use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = gearwear_cli::Cli::parse();
    match gearwear_cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::from(2)
        }
    }
}

#[path = "cli/mod.rs"]
mod gearwear_cli;
