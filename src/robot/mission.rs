//! One retrieval as a pure state machine: plan to the ball, follow, grab, plan to the drop point,
//! follow, release — with the safety rules applied first on every step. Time, the tracked pose,
//! the players and the link state come in; actions for the brick go out. The closed-loop
//! simulator and the app's robot worker both run it.

use super::brick::{Brick, BrickError};
use super::drive::{DriveCommand, FollowerConfig, PathFollower};
use super::leg::{self, Margins, Sight};
use crate::court::CourtPoint;
use crate::planning::{check_path, Disc, GaConfig, Path, DEFAULT_KEEP_OUT_M};
use crate::world::{Person, Pose};
use serde::{Deserialize, Serialize};

/// Tunables of a retrieval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MissionConfig {
    /// PID gains and speeds.
    pub follower: FollowerConfig,
    /// GA settings (the seed is varied per plan).
    pub ga: GaConfig,
    /// Keep-out radius around each player, metres.
    pub keep_out_m: f64,
    /// Extra radius the planner keeps on top of the keep-out (tracking and following error),
    /// metres.
    pub plan_margin_m: f64,
    /// Stop when the robot has not been seen for this long, seconds.
    pub lost_stop_s: f64,
    /// Resume after this long with the robot seen again, the link up and the players still,
    /// seconds.
    pub resume_after_s: f64,
    /// A player who moved less than this (plus twice their position σ) in `resume_after_s` is
    /// standing, metres.
    pub still_m: f64,
    /// Each keep-out grows by this many of its person's position σ (a person placed less surely
    /// is kept further from).
    pub keep_out_sigmas: f64,
    /// Gripper power and time.
    pub gripper_power: i32,
    /// Gripper move time, ms.
    pub gripper_ms: i32,
}

impl Default for MissionConfig {
    fn default() -> Self {
        Self {
            follower: FollowerConfig::default(),
            ga: GaConfig::default(),
            keep_out_m: DEFAULT_KEEP_OUT_M,
            plan_margin_m: 0.3,
            lost_stop_s: 0.09,
            resume_after_s: 0.5,
            still_m: 0.08,
            keep_out_sigmas: KEEP_OUT_SIGMAS,
            gripper_power: 40,
            gripper_ms: 400,
        }
    }
}

/// Why the robot was halted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HaltReason {
    /// The camera lost the robot.
    TrackingLost,
    /// The brick stopped answering.
    LinkLost,
    /// A player's keep-out crosses the path ahead.
    PlayerInPath,
    /// A player is within the keep-out of the robot.
    PlayerTooClose,
    /// The operator pressed STOP.
    StopPressed,
}

impl HaltReason {
    /// The snake_case name.
    pub fn name(self) -> &'static str {
        match self {
            Self::TrackingLost => "tracking_lost",
            Self::LinkLost => "link_lost",
            Self::PlayerInPath => "player_in_path",
            Self::PlayerTooClose => "player_too_close",
            Self::StopPressed => "stop_pressed",
        }
    }

    /// In words, for the operator.
    pub fn words(self) -> &'static str {
        match self {
            Self::TrackingLost => "the camera lost the robot",
            Self::LinkLost => "the brick stopped answering",
            Self::PlayerInPath => "a player in the path",
            Self::PlayerTooClose => "a player too close",
            Self::StopPressed => "STOP pressed",
        }
    }
}

/// Where the retrieval is.
#[derive(Debug, Clone, PartialEq)]
pub enum Phase {
    /// Driving to the ball.
    ToBall,
    /// Closing the gripper until the given time.
    Grabbing {
        /// When the gripper is closed, seconds.
        until_s: f64,
    },
    /// Driving to the drop point.
    ToDrop,
    /// Opening the gripper until the given time.
    Releasing {
        /// When the gripper is open, seconds.
        until_s: f64,
    },
    /// Ball delivered.
    Done,
    /// Given up, with the reason.
    Failed(String),
}

/// What to do with the brick this step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action {
    /// Wheel powers (sent as a dead-man timed move).
    Drive {
        /// Left power.
        left: i32,
        /// Right power.
        right: i32,
    },
    /// Stop both wheels, braking.
    Stop,
    /// Close (true) or open the gripper.
    Gripper(bool),
}

impl Action {
    /// Send it to a brick: a drive as a dead-man timed move of `dead_man_ms`, a braking stop, or
    /// the gripper with the configured power and time.
    ///
    /// # Errors
    /// The brick's link errors.
    pub fn send<T: std::io::Read + std::io::Write>(
        &self,
        brick: &mut Brick<T>,
        dead_man_ms: i32,
        cfg: &MissionConfig,
    ) -> Result<(), BrickError> {
        match *self {
            Self::Drive { left, right } => brick.drive_for(left, right, dead_man_ms),
            Self::Stop => brick.stop(true),
            Self::Gripper(close) => brick.gripper(close, cfg.gripper_power, cfg.gripper_ms),
        }
    }
}

/// A halt as it happened.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HaltEvent {
    /// Why.
    pub reason: HaltReason,
    /// When the controller noticed, seconds.
    pub at_s: f64,
}

/// What the controller sees at one step.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// Time, seconds.
    pub t_s: f64,
    /// The tracked pose (the filter's, possibly predicted).
    pub pose: Option<Pose>,
    /// Seconds since the marker was last seen.
    pub lost_for_s: f64,
    /// The people on court.
    pub players: &'a [Person],
    /// Whether the brick answers.
    pub link_ok: bool,
    /// Seconds since the people tracker last searched the whole frame (`players` holds
    /// everyone in view only as of then).
    pub people_search_age_s: f64,
}

impl<'a> Observation<'a> {
    /// All well at `t_s`: the robot seen at `pose` this frame, the link up, the whole frame just
    /// searched for the `players`.
    pub fn seen(t_s: f64, pose: Pose, players: &'a [Person]) -> Self {
        Self {
            t_s,
            pose: Some(pose),
            lost_for_s: 0.0,
            players,
            link_ok: true,
            people_search_age_s: 0.0,
        }
    }
}

/// One retrieval.
#[derive(Debug, Clone)]
pub struct Mission {
    cfg: MissionConfig,
    /// The ball, metres.
    pub ball: CourtPoint,
    /// Where to bring it, metres.
    pub drop: CourtPoint,
    /// Where the retrieval is.
    pub phase: Phase,
    follower: Option<PathFollower>,
    path: Path,
    halt: Option<HaltReason>,
    /// Every halt so far.
    pub halts: Vec<HaltEvent>,
    ok_since_s: Option<f64>,
    players_ref: Vec<Person>,
    players_moved_at_s: f64,
    plans: u64,
    last_t_s: Option<f64>,
    last_replan_try_s: f64,
    camera_m: Option<[f64; 3]>,
    /// The walls round the ground where the camera can follow the robot.
    view_walls: Vec<Disc>,
    /// The leg's route had to leave the camera's view (no route inside it when it was planned).
    leg_blind: bool,
    /// The last re-plan after a halt found no safe route (in view, unless the leg was blind).
    no_route: bool,
}

/// The point `dist_m` along `path` from its start (its end when shorter).
fn point_along(path: &[CourtPoint], dist_m: f64) -> CourtPoint {
    let mut left = dist_m;
    for w in path.windows(2) {
        let seg = w[0].distance(w[1]);
        if seg >= left && seg > 0.0 {
            let k = left / seg;
            return CourtPoint::new(
                w[0].x + k * (w[1].x - w[0].x),
                w[0].y + k * (w[1].y - w[0].y),
            );
        }
        left -= seg;
    }
    path.last().copied().unwrap_or_default()
}

/// How many of a person's position σ their keep-out grows by, by default.
pub const KEEP_OUT_SIGMAS: f64 = 2.0;

impl Mission {
    /// A retrieval of `ball` to `drop`.
    pub fn new(ball: CourtPoint, drop: CourtPoint, cfg: MissionConfig) -> Self {
        Self {
            cfg,
            ball,
            drop,
            phase: Phase::ToBall,
            follower: None,
            path: Vec::new(),
            halt: None,
            halts: Vec::new(),
            ok_since_s: None,
            players_ref: Vec::new(),
            players_moved_at_s: f64::NEG_INFINITY,
            plans: 0,
            last_t_s: None,
            last_replan_try_s: f64::NEG_INFINITY,
            camera_m: None,
            view_walls: Vec::new(),
            leg_blind: false,
            no_route: false,
        }
    }

    /// Plan paths that stay in sight of a camera standing at `camera_m` (court metres): the
    /// ground each player hides from it is avoided like the keep-out.
    pub fn with_camera(mut self, camera_m: [f64; 3]) -> Self {
        self.camera_m = Some(camera_m);
        self
    }

    /// Plan paths the camera `cam` can follow: as [`Self::with_camera`], and the robot stays on
    /// the ground where its marker is in the frame and large enough to be found
    /// ([`super::view`]). A leg is planned through ground out of view only when no route inside
    /// it exists when the leg starts; a re-plan after a halt then may too, otherwise it waits
    /// for a route in view (a robot that drives out of view is lost for good).
    pub fn with_view(mut self, cam: &crate::camera::Camera) -> Self {
        self.camera_m = Some(cam.position_m);
        self.view_walls = super::view::out_of_view_discs(cam);
        self
    }

    /// The current planned path (empty before the first plan).
    pub fn path(&self) -> &[CourtPoint] {
        &self.path
    }

    /// The path still ahead of `pose`: the pose, then the waypoints not yet reached.
    pub fn remaining(&self, pose: &Pose) -> Path {
        let mut out = vec![pose.point()];
        if let Some(f) = &self.follower {
            out.extend_from_slice(&self.path[f.waypoint().min(self.path.len())..]);
        }
        out
    }

    /// Why the robot stands, if it is halted.
    pub fn halted(&self) -> Option<HaltReason> {
        self.halt
    }

    /// Where the retrieval is, in words for the operator: the phase, or why the robot stands
    /// and, after a halt, whether it waits for a safe route (one the camera can follow).
    pub fn status(&self) -> String {
        if let Some(h) = self.halt {
            let wait = if self.no_route && !self.leg_blind {
                ": waiting for a safe route the camera can follow"
            } else if self.no_route {
                ": waiting for a safe route"
            } else {
                ""
            };
            return format!("halted, {}{wait}", h.words());
        }
        match &self.phase {
            Phase::ToBall => "driving to the ball".into(),
            Phase::Grabbing { .. } => "closing the gripper".into(),
            Phase::ToDrop => "bringing the ball back".into(),
            Phase::Releasing { .. } => "opening the gripper".into(),
            Phase::Done => "ball delivered".into(),
            Phase::Failed(w) => format!("gave up: {w}"),
        }
    }

    /// Plans made so far.
    pub fn plans(&self) -> u64 {
        self.plans
    }

    /// Whether the retrieval is over (done or failed).
    pub fn finished(&self) -> bool {
        matches!(self.phase, Phase::Done | Phase::Failed(_))
    }

    /// The operator pressed STOP: halt now; the retrieval stays halted until [`Mission::resume`].
    pub fn stop_pressed(&mut self, t_s: f64) -> Action {
        self.halt_now(HaltReason::StopPressed, t_s);
        Action::Stop
    }

    /// Let a retrieval halted by STOP go on (it re-plans from where the robot is).
    pub fn resume(&mut self) {
        if self.halt == Some(HaltReason::StopPressed) {
            self.halt = None;
            self.follower = None;
        }
    }

    fn halt_now(&mut self, reason: HaltReason, t_s: f64) {
        if self.halt != Some(reason) {
            self.halts.push(HaltEvent { reason, at_s: t_s });
            self.no_route = false;
        }
        self.halt = Some(reason);
        self.ok_since_s = None;
        self.follower = None;
    }

    /// A person's keep-out radius: the configured one grown with how unsure their place is.
    fn keep_out_of(&self, p: &Person) -> f64 {
        self.margins().keep_out_of(p)
    }

    fn discs(&self, extra_m: f64, players: &[Person]) -> Vec<Disc> {
        players
            .iter()
            .map(|p| Disc {
                centre: p.feet_m,
                radius_m: self.keep_out_of(p) + extra_m,
            })
            .collect()
    }

    fn margins(&self) -> Margins {
        Margins {
            keep_out_m: self.cfg.keep_out_m,
            plan_margin_m: self.cfg.plan_margin_m,
            keep_out_sigmas: self.cfg.keep_out_sigmas,
        }
    }

    /// Plan the leg from `from`: inside the view's walls, else (when `blind_ok`) without them.
    fn plan_leg(
        &mut self,
        from: CourtPoint,
        to: CourtPoint,
        players: &[Person],
        blind_ok: bool,
    ) -> bool {
        self.plans += 1;
        let ga = GaConfig {
            seed: self.cfg.ga.seed.wrapping_add(self.plans),
            ..self.cfg.ga
        };
        let m = self.margins();
        let sight = Sight {
            camera_m: self.camera_m,
            walls: &self.view_walls,
        };
        let mut path = leg::plan_leg(&m, sight, from, to, players, &ga);
        let mut blind = false;
        if path.is_none() && blind_ok && !self.view_walls.is_empty() {
            let open = Sight {
                walls: &[],
                ..sight
            };
            path = leg::plan_leg(&m, open, from, to, players, &ga);
            blind = path.is_some();
        }
        match path {
            Some(path) => {
                self.leg_blind = blind;
                self.path = path;
                self.follower = Some(PathFollower::new(self.path.clone(), self.cfg.follower));
                true
            }
            None => false,
        }
    }

    /// Remember when the players last moved: someone came or went, or someone moved by more
    /// than `still_m` (and twice their σ, so a tracker's jitter is not a step) from where they
    /// stood.
    fn note_players(&mut self, players: &[Person], t: f64) {
        let mut now = players.to_vec();
        now.sort_by_key(|p| p.id);
        let moved = self.players_ref.len() != now.len()
            || self.players_ref.iter().zip(&now).any(|(a, b)| {
                a.id != b.id
                    || a.feet_m.distance(b.feet_m) > self.cfg.still_m + 2.0 * b.sigma_m.max(0.0)
            });
        if moved {
            self.players_ref = now;
            self.players_moved_at_s = t;
        }
    }

    /// The safety rule that halts the robot now, if any: the link, the tracking, a player too
    /// close or a keep-out across the path ahead (the last two only while driving).
    fn halt_reason(&self, obs: &Observation, moving: bool) -> Option<HaltReason> {
        let fresh = obs.lost_for_s <= self.cfg.lost_stop_s;
        if !obs.link_ok {
            Some(HaltReason::LinkLost)
        } else if obs.pose.is_none() || !fresh {
            Some(HaltReason::TrackingLost)
        } else {
            let pose = obs.pose.unwrap_or_default();
            let rem = self.remaining(&pose);
            // Within the keep-out is too close; within its growth by the person's σ only while
            // the path ahead does not lead away from them.
            let ahead = point_along(&rem, 0.3);
            let too_close = obs.players.iter().any(|p| {
                let d = p.feet_m.distance(pose.point());
                d < self.cfg.keep_out_m + 0.05
                    || (d < self.keep_out_of(p) + 0.05
                        && !(self.follower.is_some() && ahead.distance(p.feet_m) > d + 0.01))
            });
            // The discs ahead: one the robot already stands in counts from where it stands.
            let discs: Vec<Disc> = self
                .discs(0.1, obs.players)
                .into_iter()
                .map(|d| Disc {
                    radius_m: d.radius_m.min(d.centre.distance(pose.point()) - 0.05),
                    ..d
                })
                .collect();
            let blocked =
                self.follower.is_some() && rem.len() > 1 && !check_path(&rem, &discs).ok();
            if too_close && moving {
                Some(HaltReason::PlayerTooClose)
            } else if blocked && moving {
                Some(HaltReason::PlayerInPath)
            } else {
                None
            }
        }
    }

    /// One control step.
    pub fn step(&mut self, obs: &Observation) -> Vec<Action> {
        let t = obs.t_s;
        let dt = self.last_t_s.map_or(1.0 / 30.0, |l| (t - l).max(1e-3));
        self.last_t_s = Some(t);
        self.note_players(obs.players, t);
        if self.finished() {
            return Vec::new();
        }
        if self.halt == Some(HaltReason::StopPressed) {
            return Vec::new();
        }
        let moving = matches!(self.phase, Phase::ToBall | Phase::ToDrop);
        // Safety first: each rule stops the wheels before anything else happens.
        let reason = self.halt_reason(obs, moving);
        if let Some(r) = reason {
            let was = self.halt;
            // A halt for one reason is not re-announced each step, but a new reason is logged.
            if was != Some(r) {
                self.halt_now(r, t);
                return vec![Action::Stop];
            }
            self.ok_since_s = None;
            return Vec::new();
        }
        let Some(pose) = obs.pose else {
            return Vec::new();
        };
        if self.halt.is_some() {
            // Everything is fine again: wait a little (and for the players to stand), then
            // re-plan from here.
            let since = *self.ok_since_s.get_or_insert(t);
            let players_still = t - self.players_moved_at_s >= self.cfg.resume_after_s;
            if t - since < self.cfg.resume_after_s || !players_still {
                return Vec::new();
            }
            // After the camera lost the robot it may have been blind to everyone: wait for a
            // whole-frame search for people made since the robot was seen again.
            if self.halt == Some(HaltReason::TrackingLost) && obs.people_search_age_s > t - since {
                return Vec::new();
            }
            if t - self.last_replan_try_s < 0.5 {
                return Vec::new();
            }
            self.last_replan_try_s = t;
            let to = match self.phase {
                Phase::ToBall => self.ball,
                _ => self.drop,
            };
            self.no_route = moving && !self.plan_leg(pose.point(), to, obs.players, self.leg_blind);
            if !self.no_route {
                self.halt = None;
                self.ok_since_s = None;
            }
            return Vec::new();
        }
        match self.phase.clone() {
            Phase::ToBall | Phase::ToDrop => {
                let to_ball = self.phase == Phase::ToBall;
                let goal = if to_ball { self.ball } else { self.drop };
                if self.follower.is_none() && !self.plan_leg(pose.point(), goal, obs.players, true)
                {
                    self.phase = Phase::Failed(format!(
                        "no safe path to the {} from ({:.2}, {:.2})",
                        if to_ball { "ball" } else { "drop point" },
                        pose.x_m,
                        pose.y_m
                    ));
                    return vec![Action::Stop];
                }
                let cmd: DriveCommand = self
                    .follower
                    .as_mut()
                    .map_or(DriveCommand::ARRIVED, |f| f.step(&pose, dt));
                if cmd.done {
                    self.follower = None;
                    let until_s = t + f64::from(self.cfg.gripper_ms) / 1000.0 + 0.1;
                    self.phase = if to_ball {
                        Phase::Grabbing { until_s }
                    } else {
                        Phase::Releasing { until_s }
                    };
                    return vec![Action::Stop, Action::Gripper(to_ball)];
                }
                vec![Action::Drive {
                    left: cmd.left,
                    right: cmd.right,
                }]
            }
            Phase::Grabbing { until_s } => {
                if t >= until_s {
                    self.phase = Phase::ToDrop;
                }
                Vec::new()
            }
            Phase::Releasing { until_s } => {
                if t >= until_s {
                    self.phase = Phase::Done;
                }
                Vec::new()
            }
            Phase::Done | Phase::Failed(_) => Vec::new(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &MissionConfig {
        &self.cfg
    }
}

#[cfg(test)]
#[path = "mission_tests.rs"]
mod tests;
