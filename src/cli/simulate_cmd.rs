//! `ballboy simulate`: one retrieval in the closed-loop simulator, the EV3 simulated on a pty;
//! `--port` makes a real brick on the bench follow along.

use super::CliError;
use crate::link::serial::connect;
use crate::link::{open_serial, PtyBrick};
use crate::robot::brick::{Brick, BrickError};
use crate::robot::mission::Action;
use crate::sim::closed_loop::{run_mirrored, Faults, SimOptions};
use crate::sim::scene::{Scene, Truth};
use clap::Args;
use std::path::PathBuf;
use std::time::Duration;

/// Arguments of `ballboy simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Scene seed (also seeds the noise and the GA).
    #[arg(long, default_value_t = 1, value_parser = super::non_negative)]
    pub seed: u64,
    /// A truth JSON from `ballboy render --robot --truth` to use instead of a random scene
    /// (its robot is the start pose and the drop point).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Faults to inject: any of link-cut, blackout, player-walks, comma-separated.
    #[arg(long, default_value = "")]
    pub faults: String,
    /// Frame width.
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    /// Frame height.
    #[arg(long, default_value_t = 720)]
    pub height: u32,
    /// Also send every motor command to a real EV3 on this serial device (`/dev/rfcomm0`), so the
    /// brick on the bench, wheels in the air, follows the simulated robot.
    #[arg(long)]
    pub port: Option<String>,
    /// Run on live frames from a source instead of the renderer (a file, a folder, an http://
    /// stream or webcam:N): calibrate and find the ball in the first frame, track the robot and
    /// drive the brick on `--port` (the simulated brick when omitted) in real time.
    #[arg(long)]
    pub source: Option<String>,
    /// Seconds before a live run (`--source`) gives up.
    #[arg(long, default_value_t = 300.0)]
    pub max_time: f64,
    /// Track with the renderer's camera instead of calibrating from the first frame.
    #[arg(long)]
    pub truth_camera: bool,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Run it.
///
/// # Errors
/// Bad arguments or files (exit 2), a serial path that does not open (exit 2), a scene that does
/// not calibrate or shows no ball (exit 3).
pub fn run(a: &SimulateArgs) -> Result<(), CliError> {
    let faults = Faults::parse(&a.faults).map_err(CliError::bad_input)?;
    if !(64..=4096).contains(&a.width) || !(48..=4096).contains(&a.height) {
        return Err(CliError::bad_input(format!(
            "frame size {}x{} out of range (64..4096 x 48..4096)",
            a.width, a.height
        )));
    }
    let scene = match &a.scene {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| CliError::bad_input(format!("cannot read {}: {e}", p.display())))?;
            let t: Truth = serde_json::from_str(&text).map_err(|e| {
                CliError::bad_input(format!("{} is not a truth JSON: {e}", p.display()))
            })?;
            let s = Scene::from_truth(&t);
            if s.robot.is_none() {
                return Err(CliError::bad_input(format!(
                    "{} has no robot (render it with --robot)",
                    p.display()
                )));
            }
            if s.balls.is_empty() {
                return Err(CliError::bad_input(format!("{} has no ball", p.display())));
            }
            Some(s)
        }
        None => None,
    };
    let opts = SimOptions {
        seed: a.seed,
        width: a.width,
        height: a.height,
        faults,
        truth_camera: a.truth_camera,
        scene,
        ..SimOptions::default()
    };
    if let Some(spec) = &a.source {
        return run_live_cmd(a, spec);
    }
    let mut bench = match &a.port {
        Some(port) => Some(connect(port, Duration::from_millis(300)).map_err(CliError::bad_input)?),
        None => None,
    };
    let sim = PtyBrick::spawn()
        .map_err(|e| CliError::bad_input(format!("cannot create a pseudo-terminal: {e}")))?;
    let link = open_serial(sim.path(), Duration::from_millis(100))
        .map_err(|e| CliError::bad_input(e.to_string()))?;
    let mut brick = Brick::new(link);
    let mission = opts.mission;
    let mut send = |a: &Action, dead_man_ms: i32| -> Result<(), BrickError> {
        let Some(b) = bench.as_mut() else {
            return Ok(());
        };
        a.send(b, dead_man_ms, &mission)
    };
    let report = run_mirrored(&opts, &mut brick, &sim, Some(&mut send)).map_err(|e| CliError {
        code: 3,
        message: e.to_string(),
    })?;
    if let Some(b) = bench.as_mut() {
        let _ = b.stop(true);
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report)
                .map_err(|e| CliError::bad_input(format!("cannot serialise: {e}")))?
        );
    } else {
        println!(
            "reached {} (pickup error {}), returned {}, {:.1} s, {} frames, {} commands, min clearance {}",
            report.reached,
            report
                .pickup_error_m
                .map_or("-".into(), |e| format!("{e:.3} m")),
            report.returned,
            report.duration_s,
            report.frames,
            report.commands_sent,
            report
                .min_clearance_m
                .map_or("-".into(), |c| format!("{c:.2} m")),
        );
        if let (Some(e), Some(share)) = (
            report.player_tracking_error_median_m,
            report.players_tracked_share,
        ) {
            println!(
                "  people tracked in {:.1} % of player-frames, feet error median {:.2} m",
                share * 100.0,
                e
            );
        }
        for s in &report.stops {
            println!(
                "  stop {} at {:.2} s, stopped after {}",
                s.reason,
                s.at_s,
                s.stopped_after_ms
                    .map_or("-".into(), |m| format!("{m:.0} ms"))
            );
        }
        if let Some(f) = &report.failure {
            println!("  failed: {f}");
        }
    }
    Ok(())
}

fn run_live_cmd(a: &SimulateArgs, spec: &str) -> Result<(), CliError> {
    use crate::live::{run_live, LiveOptions};
    use crate::source::{open, SourceSpec};
    if !(a.max_time > 0.0 && a.max_time <= 86_400.0) {
        return Err(CliError::bad_input(format!(
            "--max-time {} out of range",
            a.max_time
        )));
    }
    let spec = SourceSpec::parse(spec).map_err(|e| CliError::bad_input(e.to_string()))?;
    let mut src = open(&spec).map_err(|e| CliError::bad_input(e.to_string()))?;
    let opts = LiveOptions {
        max_time: Duration::from_secs_f64(a.max_time),
        ..LiveOptions::default()
    };
    let report = match &a.port {
        Some(port) => {
            let mut brick =
                connect(port, Duration::from_millis(300)).map_err(CliError::bad_input)?;
            run_live(src.as_mut(), &mut brick, &opts)
        }
        None => {
            let sim = PtyBrick::spawn().map_err(|e| {
                CliError::bad_input(format!("cannot create a pseudo-terminal: {e}"))
            })?;
            let link = open_serial(sim.path(), Duration::from_millis(100))
                .map_err(|e| CliError::bad_input(e.to_string()))?;
            run_live(src.as_mut(), &mut Brick::new(link), &opts)
        }
    }
    .map_err(|e| CliError {
        code: 3,
        message: e.to_string(),
    })?;
    println!(
        "{}",
        serde_json::to_string_pretty(&report)
            .map_err(|e| CliError::bad_input(format!("cannot serialise: {e}")))?
    );
    Ok(())
}
