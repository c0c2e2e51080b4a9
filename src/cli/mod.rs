//! Headless subcommands. Errors are one line on stderr with a non-zero exit code.

pub mod analyze_cmd;
pub mod overlay;
mod plan_cmd;
mod render_cmd;
mod simulate_cmd;
mod track_cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Exit code for bad input: unreadable file, malformed argument, unwritable path.
pub const EXIT_BAD_INPUT: u8 = 2;

/// An error that knows its exit code.
#[derive(Debug)]
pub struct CliError {
    /// Process exit code.
    pub code: u8,
    /// One-line message.
    pub message: String,
}

impl CliError {
    /// Bad input (exit 2).
    pub fn bad_input(message: impl Into<String>) -> Self {
        Self {
            code: EXIT_BAD_INPUT,
            message: message.into(),
        }
    }
}

/// ballboy command line.
#[derive(Debug, Parser)]
#[command(
    name = "ballboy",
    version,
    about = "A webcam and an EV3 robot as a tennis ball boy"
)]
pub struct Cli {
    /// Subcommand; none opens the desktop app on the bundled demo court.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Image to open in the app instead of the demo court.
    #[arg(global = false)]
    pub image: Option<std::path::PathBuf>,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render a synthetic court scene and its ground truth.
    Render(render_cmd::RenderArgs),
    /// Plan the robot's path to the ball(s) around the players.
    Plan(plan_cmd::PlanArgs),
    /// Calibrate the camera from the court lines in one image.
    Analyze(analyze_cmd::AnalyzeArgs),
    /// Convert points between court metres and pixels with a saved calibration.
    Map(analyze_cmd::MapArgs),
    /// Closed loop: rendered frames, tracking, GA, the simulated EV3 over a pty; one retrieval.
    Simulate(simulate_cmd::SimulateArgs),
    /// Follow every person on a source's frames (a folder, a stream, a webcam).
    Track(track_cmd::TrackArgs),
}

/// Run a parsed subcommand.
pub fn run(cmd: Command) -> Result<(), CliError> {
    match cmd {
        Command::Render(a) => render_cmd::run(&a),
        Command::Plan(a) => plan_cmd::run(&a),
        Command::Analyze(a) => analyze_cmd::run(&a),
        Command::Map(a) => analyze_cmd::run_map(&a),
        Command::Simulate(a) => simulate_cmd::run(&a),
        Command::Track(a) => track_cmd::run(&a),
    }
}

/// Parse and run, turning every failure into a one-line message and an exit code.
pub fn main_with_args<I, T>(
    args: I,
    gui: impl FnOnce(Option<std::path::PathBuf>) -> Result<(), CliError>,
) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = match Cli::try_parse_from(negatives_attached(args)) {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                print!("{e}");
                return ExitCode::SUCCESS;
            }
            let msg = e.to_string();
            let first = msg
                .lines()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("bad arguments");
            eprintln!("{}", first.trim());
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    let result = match cli.command {
        Some(cmd) => run(cmd),
        None => gui(cli.image),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", e.message);
            ExitCode::from(e.code)
        }
    }
}

/// The arguments with every value that starts with a minus sign (`-5,2`, `-1`, `-0.5`) attached
/// to the option it belongs to (`--to-image=-5,2`), so that it is not taken for an option: half
/// of all court points have a negative coordinate. A value after another value of a
/// multi-valued option becomes a new occurrence of that option.
fn negatives_attached<I, T>(args: I) -> Vec<std::ffi::OsString>
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let mut out: Vec<std::ffi::OsString> = Vec::new();
    let mut option: Option<String> = None;
    for a in args {
        let a: std::ffi::OsString = a.into();
        let text = a.to_string_lossy().to_string();
        let negative = text.len() > 1
            && text.starts_with('-')
            && text[1..].starts_with(|c: char| c.is_ascii_digit() || c == '.');
        // After an attached value, the option's next values are attached too.
        let after_attached = option.as_ref().is_some_and(|o| {
            out.last()
                .is_some_and(|l| l.to_string_lossy().starts_with(&format!("{o}=")))
        });
        if negative || (after_attached && !text.starts_with('-')) {
            if let Some(o) = &option {
                if out.last().is_some_and(|l| l.to_string_lossy() == *o) {
                    out.pop();
                }
                out.push(format!("{o}={text}").into());
                continue;
            }
        }
        option = (text.starts_with("--") && !text.contains('=') && text.len() > 2)
            .then(|| text.clone())
            .or(if text.starts_with('-') { None } else { option });
        out.push(a);
    }
    out
}

/// Parse a whole number at least 0 (a seed), saying so in words.
///
/// # Errors
/// Not a whole number, or negative.
pub fn non_negative(s: &str) -> Result<u64, String> {
    match s.trim().parse::<i128>() {
        Ok(v) if v < 0 => Err(format!("must be 0 or more, got {v}")),
        Ok(v) => u64::try_from(v).map_err(|_| format!("must be at most {}, got {v}", u64::MAX)),
        Err(_) => Err(format!("must be a whole number 0 or more, got {s:?}")),
    }
}

/// Parse `"x,y"` (or more comma-separated numbers) into floats.
pub fn parse_floats(s: &str, n: usize, what: &str) -> Result<Vec<f64>, CliError> {
    let v: Result<Vec<f64>, _> = s.split(',').map(|t| t.trim().parse::<f64>()).collect();
    match v {
        Ok(v) if v.len() == n && v.iter().all(|x| x.is_finite()) => Ok(v),
        _ => Err(CliError::bad_input(format!(
            "{what}: expected {n} comma-separated numbers, got {s:?}"
        ))),
    }
}
