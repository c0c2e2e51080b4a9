//! What a simulation is asked to do and what it reports: the faults to inject, the options,
//! each stop as measured and the run's report ([`super::closed_loop`] runs it).

use super::scene::Scene;
use crate::retrieval::SetupError;
use crate::robot::brick::BrickError;
use crate::robot::mission::MissionConfig;
use serde::Serialize;
use thiserror::Error;

/// Faults to inject.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Faults {
    /// Cut the link for 1.5 s while the robot drives to the ball.
    pub link_cut: bool,
    /// Cover the camera for 1 s while the robot drives back.
    pub blackout: bool,
    /// A player walks onto the path ahead of the robot on its way to the ball, stands there for
    /// [`WALKER_STANDS_S`] and walks off (back, or on across, away from the robot).
    pub player_walks: bool,
}

/// How long the player who walks onto the path stands there before walking off, seconds.
pub const WALKER_STANDS_S: f64 = 8.0;

impl Faults {
    /// Parse `link-cut,blackout,player-walks` (any subset).
    ///
    /// # Errors
    /// An unknown name.
    pub fn parse(s: &str) -> Result<Self, String> {
        let mut f = Self::default();
        for name in s.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            match name {
                "link-cut" => f.link_cut = true,
                "blackout" => f.blackout = true,
                "player-walks" => f.player_walks = true,
                other => {
                    return Err(format!(
                        "unknown fault `{other}` (expected link-cut, blackout, player-walks)"
                    ))
                }
            }
        }
        Ok(f)
    }
}

/// Settings of one simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// Seed of the scene, the noise and the GA.
    pub seed: u64,
    /// Frame size.
    pub width: u32,
    /// Frame size.
    pub height: u32,
    /// Frames per second of simulated time.
    pub fps: f64,
    /// Faults to inject.
    pub faults: Faults,
    /// Use the renderer's camera instead of calibrating from the first frame.
    pub truth_camera: bool,
    /// Give up after this much simulated time, seconds.
    pub max_time_s: f64,
    /// Wheel speed noise, m/s (1 σ, per wheel per step).
    pub wheel_noise_mps: f64,
    /// Dead-man time of each drive command, ms.
    pub dead_man_ms: i32,
    /// Supervise the link with a replied poll every this many frames.
    pub poll_every: u32,
    /// The controller's settings.
    pub mission: MissionConfig,
    /// A scene to use instead of a random one (its robot is the start pose).
    pub scene: Option<Scene>,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            seed: 1,
            width: 1280,
            height: 720,
            fps: 30.0,
            faults: Faults::default(),
            truth_camera: false,
            max_time_s: 240.0,
            wheel_noise_mps: 0.01,
            dead_man_ms: 120,
            poll_every: 3,
            mission: MissionConfig::default(),
            scene: None,
        }
    }
}

/// A stop as measured by the simulator.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StopReport {
    /// `link_lost`, `tracking_lost`, `player_in_path`, `player_too_close`, `stop_pressed`.
    pub reason: String,
    /// When the controller noticed, seconds of simulated time.
    pub at_s: f64,
    /// From the cause (the injected fault, or the notice) until both wheel motors were off, ms.
    pub stopped_after_ms: Option<f64>,
}

/// The outcome of one simulation, as `ballboy simulate --json` prints it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimReport {
    /// The gripper closed with the ball within 10 cm of the robot's centre.
    pub reached: bool,
    /// Distance from the robot's centre to the ball when the gripper closed, metres.
    pub pickup_error_m: Option<f64>,
    /// The ball was released within 15 cm of the drop point.
    pub returned: bool,
    /// Closest approach of the robot's centre to a player's keep-out edge (negative = entered),
    /// metres (null with no player).
    pub min_clearance_m: Option<f64>,
    /// Simulated time, seconds.
    pub duration_s: f64,
    /// Frames rendered and tracked.
    pub frames: u64,
    /// Frames sent to the brick.
    pub commands_sent: u64,
    /// Every stop.
    pub stops: Vec<StopReport>,
    /// Median tracking error (filtered pose vs truth) over the frames with a track, metres.
    pub tracking_error_median_m: Option<f64>,
    /// Median distance from each true player to the nearest tracked person, over the frames
    /// (players with no tracked person within 1 m left out), metres; null with no player.
    pub player_tracking_error_median_m: Option<f64>,
    /// Share of player-frames with a tracked person within 1 m (null with no player).
    pub players_tracked_share: Option<f64>,
    /// Median heading error, degrees.
    pub heading_error_median_deg: Option<f64>,
    /// Error of the ball position found in the first frame, metres.
    pub ball_error_m: f64,
    /// When the player of `--faults player-walks` set off towards the path, seconds (null when
    /// that fault is off or no walker could be placed on the path).
    pub walker_set_off_s: Option<f64>,
    /// Why the retrieval failed, if it did.
    pub failure: Option<String>,
}

/// Why a simulation could not run.
#[derive(Debug, Error)]
pub enum SimError {
    /// No court or no ball in the first frame.
    #[error("{0}")]
    Setup(#[from] SetupError),
    /// The brick did not answer at the start.
    #[error("the brick does not answer: {0}")]
    Brick(#[from] BrickError),
    /// No usable scene for this seed.
    #[error("{0}")]
    Scene(String),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_faults() {
        let f = Faults::parse("link-cut,blackout").unwrap();
        assert!(f.link_cut && f.blackout && !f.player_walks);
        assert!(Faults::parse("").unwrap() == Faults::default());
        assert!(Faults::parse("meteor").unwrap_err().contains("meteor"));
    }
}
