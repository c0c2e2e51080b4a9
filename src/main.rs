//! The `ballboy` binary: the desktop app by default, headless subcommands otherwise.

use std::process::ExitCode;

#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    ballboy::cli::main_with_args(std::env::args_os(), open_app)
}

#[cfg(feature = "gui")]
fn open_app(path: Option<std::path::PathBuf>) -> Result<(), ballboy::cli::CliError> {
    ballboy::app::run_app(path).map_err(ballboy::cli::CliError::bad_input)
}

#[cfg(not(feature = "gui"))]
fn open_app(_path: Option<std::path::PathBuf>) -> Result<(), ballboy::cli::CliError> {
    Err(ballboy::cli::CliError::bad_input(
        "this build has no desktop app (built without the `gui` feature); use a subcommand",
    ))
}
