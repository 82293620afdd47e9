//! `cargo lagrange` (see the library's documentation).

use clap::Parser as _;

fn main() -> std::process::ExitCode {
    let cli = cargo_lagrange::Cli::parse_from(cargo_lagrange::arguments());
    match cargo_lagrange::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
