//! One retrieval loop, driven alike by the simulator ([`crate::sim::closed_loop`], which owns a
//! simulated clock and renders its frames) and the live loop ([`crate::live`], which reads a
//! camera and the wall clock): the first frame's setup (camera and ball), the robot tracked in
//! every frame, the link supervised with replied polls and paced reconnects, and the
//! [`Mission`]'s actions sent to the [`Brick`]. The people on court come from the
//! [`PlayerTracker`] on the same frames (a few times a second), never from outside: the mission's
//! keep-outs are where the camera sees people now, grown with how unsure each place is. The safety rules live in the mission; this is the
//! one place that feeds it and carries out what it says.
//!
//! Pure: no threads and no clocks (time is the caller's `t_s`); the brick is any byte stream.

use crate::backoff::Backoff;
use crate::calibration::follow::line_support;
use crate::calibration::{analyze, CalibrationError, CalibrationOptions};
use crate::camera::Camera;
use crate::court::{Court, CourtPoint};
use crate::robot::brick::{Brick, BrickError};
use crate::robot::mission::{Action, Mission, MissionConfig, Observation};
use crate::vision::ball::{ball_states_in, detect_balls, target_ball, BallOptions};
use crate::vision::hog::LinearSvm;
use crate::vision::people::{detect_players, PlayerOptions};
use crate::vision::player_tracker::{PlayerTracker, TrackedPerson, TrackerConfig};
use crate::vision::tracker::RobotTracker;
use crate::world::{Person, Pose};
use image::RgbImage;
use std::io::{Read, Write};
use thiserror::Error;

/// Why the first frame gives no retrieval.
#[derive(Debug, Error)]
pub enum SetupError {
    /// No court in the first frame.
    #[error("calibration failed on the first frame: {0}")]
    Calibration(#[from] CalibrationError),
    /// No ball on the ground in the first frame.
    #[error("no ball found in the first frame")]
    NoBall,
}

/// The camera and the ball of a retrieval from its first frame: a given camera or one
/// calibrated from the court lines, then a given ball or the best-ranked one found lying on the
/// ground (not held by a person found in the frame, not flying).
///
/// # Errors
/// No court, or no ball.
pub fn first_frame(
    img: &RgbImage,
    camera: Option<Camera>,
    ball_m: Option<CourtPoint>,
) -> Result<(Camera, CourtPoint), SetupError> {
    let camera = match camera {
        Some(c) => c,
        None => {
            analyze(img, &CalibrationOptions::default())
                .calibration?
                .camera
        }
    };
    let ball = match ball_m {
        Some(b) => b,
        None => {
            // Only a ball on the ground is a target: not one in a hand, on a racket or flying.
            let balls = detect_balls(img, Some(&camera), &BallOptions::default());
            let svm = LinearSvm::default_people();
            let boxes: Vec<[f64; 4]> =
                detect_players(img, Some(&camera), &svm, &PlayerOptions::default())
                    .iter()
                    .map(|p| p.bbox_px)
                    .collect();
            target_ball(&balls, &ball_states_in(img, &camera, &balls, &boxes))
                .and_then(|b| b.court_m)
                .map(|c| CourtPoint::new(c[0], c[1]))
                .ok_or(SetupError::NoBall)?
        }
    };
    Ok((camera, ball))
}

/// Settings of the loop round the mission.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RetrievalConfig {
    /// The controller's settings.
    pub mission: MissionConfig,
    /// Dead-man time of each drive command, ms: the brick stops the wheels by itself when no
    /// newer command arrives in time.
    pub dead_man_ms: i32,
    /// Supervise the link with a replied poll every this many frames.
    pub poll_every: u32,
    /// Follow the people on every this many frames (the robot is tracked on every frame).
    pub people_every: u32,
    /// The people tracker's settings.
    pub people: TrackerConfig,
}

impl Default for RetrievalConfig {
    fn default() -> Self {
        Self {
            mission: MissionConfig::default(),
            dead_man_ms: 120,
            poll_every: 3,
            people_every: 3,
            people: TrackerConfig::default(),
        }
    }
}

/// What a loop adds round each exchange with the brick: the simulator waits for its simulated
/// brick to execute what was sent, and may mirror each action to a real brick on the bench.
pub trait LinkHooks<T: Read + Write> {
    /// Called before each action is sent; an error counts as a link failure.
    ///
    /// # Errors
    /// The mirror's link failed.
    fn before_send(&mut self, _action: &Action, _dead_man_ms: i32) -> Result<(), BrickError> {
        Ok(())
    }
    /// Called after each exchange with the brick (a poll, an action, a stop).
    fn after_io(&mut self, _brick: &Brick<T>) {}
}

/// Hooks that add nothing (a real brick).
#[derive(Debug, Clone, Copy, Default)]
pub struct NoHooks;

impl<T: Read + Write> LinkHooks<T> for NoHooks {}

/// The retrieval's state between frames.
#[derive(Debug, Clone)]
pub struct Retrieval {
    camera: Camera,
    tracker: RobotTracker,
    people: PlayerTracker,
    svm: LinearSvm,
    /// The people as last tracked, and the time since their frame.
    players: Vec<TrackedPerson>,
    people_dt_s: f64,
    people_steps: u32,
    mission: Option<Mission>,
    ball_m: CourtPoint,
    drop_m: Option<CourtPoint>,
    cfg: RetrievalConfig,
    link_ok: bool,
    backoff: Backoff,
    frames: u64,
    /// The camera against the court lines: the share of the court model's line probes on a
    /// line in the first frame, and how many frames in a row it has been far below that.
    view_reference: Option<f64>,
    view_off_frames: u32,
}

/// The camera counts as moved (bumped, turned) when under this share of the first frame's line
/// probes are on a line…
const VIEW_OFF_BELOW: f64 = 0.5;

/// …in this many frames in a row (a person or the robot hides a few lines, never half).
const VIEW_OFF_FRAMES: u32 = 2;

impl Retrieval {
    /// A retrieval whose mission is already planned from a known start (the simulator's).
    pub fn started(camera: Camera, mission: Mission, cfg: RetrievalConfig) -> Self {
        let (ball_m, drop_m) = (mission.ball, Some(mission.drop));
        Self {
            mission: Some(mission),
            ..Self::waiting(camera, ball_m, drop_m, cfg)
        }
    }

    /// A retrieval that starts when the robot is first seen; the ball goes to `drop_m`, or to
    /// where the robot was first seen.
    pub fn waiting(
        camera: Camera,
        ball_m: CourtPoint,
        drop_m: Option<CourtPoint>,
        cfg: RetrievalConfig,
    ) -> Self {
        Self {
            camera,
            tracker: RobotTracker::new(camera),
            people: PlayerTracker::new(camera, cfg.people),
            svm: LinearSvm::default_people(),
            players: Vec::new(),
            people_dt_s: 0.0,
            people_steps: 0,
            mission: None,
            ball_m,
            drop_m,
            cfg,
            link_ok: true,
            backoff: Backoff::new(0.25, 2.0),
            frames: 0,
            view_reference: None,
            view_off_frames: 0,
        }
    }

    /// The mission, once the robot has been seen.
    pub fn mission(&self) -> Option<&Mission> {
        self.mission.as_ref()
    }

    /// The robot tracker.
    pub fn tracker(&self) -> &RobotTracker {
        &self.tracker
    }

    /// Frames tracked.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// The loop's settings.
    pub fn config(&self) -> &RetrievalConfig {
        &self.cfg
    }

    /// The people as last tracked (id, place, velocity, σ).
    pub fn people(&self) -> &[TrackedPerson] {
        &self.players
    }

    /// The people as the mission sees them.
    pub fn persons(&self) -> Vec<Person> {
        self.players
            .iter()
            .map(|p| Person {
                id: p.id,
                feet_m: CourtPoint::new(p.feet_court_m[0], p.feet_court_m[1]),
                velocity_mps: p.velocity_mps,
                sigma_m: p.sigma_m,
            })
            .collect()
    }

    /// Track the robot in the next frame, `dt_s` after the previous one, and the people on
    /// every [`RetrievalConfig::people_every`]-th frame (the first one included).
    pub fn track(&mut self, frame: &RgbImage, dt_s: f64) -> Option<Pose> {
        self.people_dt_s += dt_s;
        if self
            .frames
            .is_multiple_of(u64::from(self.cfg.people_every.max(1)))
        {
            self.players = self.people.step(frame, self.people_dt_s, &self.svm);
            self.people_dt_s = 0.0;
            self.people_steps = self.people_steps.saturating_add(1);
        }
        self.frames += 1;
        let pose = self.tracker.track(frame, dt_s);
        self.check_view(frame);
        // A camera that moved places the robot wrongly: it is not seen (the mission stops it).
        pose.filter(|_| !self.camera_moved())
    }

    /// Whether the camera no longer sees the court where it was calibrated (bumped, turned,
    /// covered): nothing it places can be trusted until it does again.
    pub fn camera_moved(&self) -> bool {
        self.view_off_frames >= VIEW_OFF_FRAMES
    }

    /// Check the frame's court lines against the camera (a few hundred pixel probes).
    fn check_view(&mut self, frame: &RgbImage) {
        let support = line_support(frame, &self.camera, &Court::default());
        match self.view_reference {
            None => self.view_reference = support,
            Some(r) => {
                if support.is_some_and(|s| s >= VIEW_OFF_BELOW * r) {
                    self.view_off_frames = 0;
                } else {
                    self.view_off_frames = self.view_off_frames.saturating_add(1);
                }
            }
        }
    }

    /// Supervise the link at `t_s`: while it is up, a replied poll every few frames; once it is
    /// down, reconnect attempts paced by an exponential back-off.
    pub fn supervise_link<T: Read + Write>(
        &mut self,
        brick: &mut Brick<T>,
        t_s: f64,
        hooks: &mut dyn LinkHooks<T>,
    ) {
        if self.link_ok {
            if self
                .frames
                .is_multiple_of(u64::from(self.cfg.poll_every.max(1)))
            {
                if brick.battery().is_err() {
                    self.link_ok = false;
                    self.backoff.failed(t_s);
                }
                hooks.after_io(brick);
            }
        } else if self.backoff.due(t_s) {
            if brick.battery().is_ok() {
                self.link_ok = true;
                self.backoff.succeeded();
            } else {
                self.backoff.failed(t_s);
            }
            hooks.after_io(brick);
        }
    }

    /// One controller step at `t_s` with the tracked pose and the tracked people: the mission
    /// decides (it starts here when the robot is first seen) and its actions are sent, each as
    /// soon as decided. Returns the actions, for the caller's bookkeeping (the simulator's world
    /// side of the gripper).
    pub fn control<T: Read + Write>(
        &mut self,
        t_s: f64,
        pose: Option<Pose>,
        brick: &mut Brick<T>,
        hooks: &mut dyn LinkHooks<T>,
    ) -> Vec<Action> {
        // Nothing moves before the people tracker could confirm whoever is on court.
        if self.people_steps < self.cfg.people.min_hits {
            return Vec::new();
        }
        if self.mission.is_none() {
            if let Some(p) = pose {
                let drop = self.drop_m.unwrap_or(p.point());
                self.mission =
                    Some(Mission::new(self.ball_m, drop, self.cfg.mission).with_view(&self.camera));
            }
        }
        let players = self.persons();
        let Some(mission) = self.mission.as_mut() else {
            return Vec::new();
        };
        let actions = mission.step(&Observation {
            t_s,
            pose,
            lost_for_s: self.tracker.lost_for_s(),
            players: &players,
            link_ok: self.link_ok,
            people_search_age_s: self.people.since_full_search_s() + self.people_dt_s,
        });
        for a in &actions {
            if hooks.before_send(a, self.cfg.dead_man_ms).is_err() {
                self.link_ok = false;
            }
            // A send to a dead link fails or is lost; the dead-man time stops the wheels.
            if a.send(brick, self.cfg.dead_man_ms, &self.cfg.mission)
                .is_err()
            {
                self.link_ok = false;
            }
            hooks.after_io(brick);
        }
        actions
    }

    /// STOP at `t_s`: the wheels first, then the mission is halted (it stays halted).
    pub fn stop<T: Read + Write>(
        &mut self,
        t_s: f64,
        brick: &mut Brick<T>,
        hooks: &mut dyn LinkHooks<T>,
    ) {
        let _ = brick.stop(true);
        hooks.after_io(brick);
        if let Some(m) = self.mission.as_mut() {
            let _ = m.stop_pressed(t_s);
        }
    }

    /// Whether the retrieval is over (delivered or given up).
    pub fn finished(&self) -> bool {
        self.mission.as_ref().is_some_and(Mission::finished)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{render, RandomSceneOptions, Scene};

    /// The camera bumped mid-retrieval (turned 1.5°): from the second frame so seen the robot is
    /// not placed (the mission stops it for lost tracking) and the retrieval says the camera
    /// moved; once the camera sees the court as calibrated again, the robot is placed again.
    /// Frames with the camera as calibrated never count as moved.
    #[test]
    fn a_bumped_camera_places_no_robot() {
        let opts = RandomSceneOptions {
            robot: Some(true),
            ..RandomSceneOptions::default()
        };
        let mut checked = 0;
        for seed in 1..=40u64 {
            let mut scene = Scene::random(seed, 960, 540, opts);
            let still = render(&scene);
            let camera = scene.camera;
            let ball = CourtPoint::new(5.0, 2.0);
            let mut run = Retrieval::waiting(camera, ball, None, RetrievalConfig::default());
            let seen: Vec<bool> = (0..3).map(|_| run.track(&still, 0.1).is_some()).collect();
            if !seen[2] {
                continue;
            }
            assert!(
                !run.camera_moved(),
                "seed {seed}: moved on the calibrated view"
            );
            scene.camera.pan_deg += 1.5;
            let bumped = render(&scene);
            run.track(&bumped, 0.1);
            let second = run.track(&bumped, 0.1);
            assert!(run.camera_moved(), "seed {seed}: the bump was not seen");
            assert!(
                second.is_none(),
                "seed {seed}: the robot placed through a moved camera"
            );
            assert!(
                run.track(&still, 0.1).is_some(),
                "seed {seed}: not seen again"
            );
            assert!(
                !run.camera_moved(),
                "seed {seed}: still moved after coming back"
            );
            checked += 1;
            if checked == 4 {
                break;
            }
        }
        assert_eq!(checked, 4, "only {checked} scenes had the robot seen");
    }
}
