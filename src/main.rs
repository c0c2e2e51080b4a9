//! The `ballboy` binary: the desktop app by default, headless subcommands otherwise.

use std::process::ExitCode;

fn main() -> ExitCode {
    ballboy::cli::main_with_args(std::env::args_os(), || {
        Err(ballboy::cli::CliError::bad_input(
            "the desktop app is not built yet; use a subcommand (see --help)",
        ))
    })
}
