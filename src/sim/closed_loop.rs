//! The closed-loop simulator: a rendered court with the simulated robot at 30 frames per second of
//! simulated time; the camera is calibrated and the ball found from the first frame with the real
//! vision code, the robot tracked by its marker in every frame, the retrieval planned with the GA
//! and driven through a [`Brick`] — in practice the serial code talking to the simulated brick on
//! a pseudo-terminal ([`crate::link::PtyBrick`]). Faults can be injected: the radio link cut, a
//! camera blackout, a player walking into the path.
//!
//! The loop itself is [`crate::retrieval::Retrieval`], the same one the live loop drives; this
//! module owns the simulated clock, the world it renders and the faults it injects, and scores
//! the run against the truth. Players are placed on the court from the scene; everything else
//! the controller knows comes from the images and the brick.

use super::frames::FrameMaker;
pub use super::report::{Faults, SimError, SimOptions, SimReport, StopReport, WALKER_STANDS_S};
pub use super::scenario::{ball_radius_px, marker_area_px, scenario, Scenario, MIN_MARKER_PX};
use super::scenario::{walk, walk_off, walker_for};
use super::scene::Player;
use crate::court::CourtPoint;
use crate::planning::{check_path, path_length, Disc};
use crate::retrieval::{first_frame, LinkHooks, Retrieval, RetrievalConfig};
use crate::robot::brick::{Brick, BrickError, BrickSide};
use crate::robot::drive::DiffDrive;
use crate::robot::mission::{Action, HaltReason, Mission, Phase};
use crate::world::{wrap, Pose, BALL_RADIUS_M, ROBOT_SIZE_M};
use image::RgbImage;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::io::{Read, Write};

/// Fault onsets waiting for the wheels to stop.
#[derive(Debug, Default)]
struct StopClock {
    pending: Vec<(usize, f64)>,
    resolved: Vec<(usize, f64, f64)>,
}

/// Run one retrieval in the simulator through `brick`, whose far side is `side`.
///
/// # Errors
/// No scene, no calibration, no ball, or a brick that does not answer at the start.
pub fn run<T: Read + Write, S: BrickSide>(
    opts: &SimOptions,
    brick: &mut Brick<T>,
    side: &S,
) -> Result<SimReport, SimError> {
    run_mirrored(opts, brick, side, None)
}

/// A function that also receives every brick action (with the dead-man time), e.g. to make a real
/// brick on the bench follow the simulated one.
pub type Mirror<'a> = &'a mut dyn FnMut(&Action, i32) -> Result<(), BrickError>;

/// [`run`], also handing every action to `mirror`; a mirror error counts as a link failure.
///
/// # Errors
/// As [`run`].
pub fn run_mirrored<T: Read + Write, S: BrickSide>(
    opts: &SimOptions,
    brick: &mut Brick<T>,
    side: &S,
    mirror: Option<Mirror<'_>>,
) -> Result<SimReport, SimError> {
    run_with(opts, brick, side, mirror, None)
}

/// What a frame observer sees after each frame.
#[derive(Debug)]
pub struct FrameInfo<'a> {
    /// Simulated time, seconds.
    pub t_s: f64,
    /// The camera frame.
    pub image: &'a RgbImage,
    /// Where the robot really is.
    pub true_pose: Pose,
    /// Where the tracker puts it.
    pub tracked: Option<Pose>,
    /// The retrieval's phase.
    pub phase: &'a Phase,
    /// Where the retrieval is, in words ([`Mission::status`]).
    pub status: String,
    /// The current plan.
    pub path: &'a [CourtPoint],
    /// The people the retrieval tracks.
    pub people: &'a [crate::vision::player_tracker::TrackedPerson],
    /// Both wheel motors are off on the brick.
    pub motors_off: bool,
}

/// Called after every frame; returning false is the operator's STOP: the wheels are stopped at
/// once and the run ends.
pub type FrameObserver<'a> = &'a mut dyn FnMut(&FrameInfo<'_>) -> bool;

/// [`run_mirrored`] with a frame observer (the app shows the frames and passes STOP through it).
///
/// # Errors
/// As [`run`].
pub fn run_with<T: Read + Write, S: BrickSide>(
    opts: &SimOptions,
    brick: &mut Brick<T>,
    side: &S,
    mirror: Option<Mirror<'_>>,
    mut observer: Option<FrameObserver<'_>>,
) -> Result<SimReport, SimError> {
    let mut run = SimRun::start(opts, brick)?;
    let mut hooks = SimHooks {
        side,
        cut: false,
        expected: side.frames(),
        synced_sent: brick.sent(),
        mirror,
    };
    hooks.after_io(brick);
    while run.t < opts.max_time_s && !run.retrieval.finished() {
        run.inject_faults(side);
        hooks.cut = run.link_cut.active();
        let est = run.camera_frame();
        if let Some(obs) = observer.as_mut() {
            if !obs(&run.frame_info(est, side)) {
                // STOP: the wheels first, then the report.
                run.retrieval.stop(run.t, brick, &mut hooks);
                run.stopped_by_operator = true;
                break;
            }
        }
        run.score_tracking(est);
        run.notice_walker_onset();
        run.retrieval.supervise_link(brick, run.t, &mut hooks);
        run.score_people();
        let actions = run.retrieval.control(run.t, est, brick, &mut hooks);
        run.apply_actions(&actions);
        run.advance_world(side);
        if run.gave_up_on_pickup() {
            break;
        }
    }
    let _ = brick.stop(true);
    side.set_cut(false);
    Ok(run.report(brick.sent()))
}

/// The simulator's side of each brick exchange: wait until the simulated brick has executed
/// what was sent (unless the link is cut, when it never will), and mirror each action.
struct SimHooks<'s, 'm, S> {
    side: &'s S,
    cut: bool,
    expected: usize,
    synced_sent: u64,
    mirror: Option<Mirror<'m>>,
}

impl<T: Read + Write, S: BrickSide> LinkHooks<T> for SimHooks<'_, '_, S> {
    fn before_send(&mut self, action: &Action, dead_man_ms: i32) -> Result<(), BrickError> {
        match self.mirror.as_mut() {
            Some(m) => m(action, dead_man_ms),
            None => Ok(()),
        }
    }

    fn after_io(&mut self, brick: &Brick<T>) {
        let d = brick.sent() - self.synced_sent;
        self.synced_sent = brick.sent();
        if !self.cut {
            self.expected += d as usize;
            self.side.sync(self.expected);
        }
    }
}

/// A fault that happens once and lasts a while.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
enum FaultWindow {
    /// Not yet.
    #[default]
    Waiting,
    /// Since this time, seconds.
    Active(f64),
    /// Over.
    Done,
}

impl FaultWindow {
    fn active(self) -> bool {
        matches!(self, Self::Active(_))
    }

    /// Start it at `t_s` if it is waiting and `when` holds; true when it starts.
    fn start_if(&mut self, when: bool, t_s: f64) -> bool {
        let start = *self == Self::Waiting && when;
        if start {
            *self = Self::Active(t_s);
        }
        start
    }

    /// End it at `t_s` once it has lasted `length_s`; true when it ends.
    fn end_after(&mut self, length_s: f64, t_s: f64) -> bool {
        let end = matches!(*self, Self::Active(since) if t_s - since >= length_s);
        if end {
            *self = Self::Done;
        }
        end
    }
}

/// One simulation between frames: the world (the robot's true motion, the ball, the players),
/// the faults, the retrieval, and the truth it is scored against.
struct SimRun<'o> {
    opts: &'o SimOptions,
    start: Pose,
    dt: f64,
    t: f64,
    rng: ChaCha8Rng,
    robot: DiffDrive,
    tacho: [f64; 4],
    maker: FrameMaker,
    black: Option<RgbImage>,
    retrieval: Retrieval,
    players: Vec<Player>,
    walkers: Vec<(Player, CourtPoint)>,
    carried: bool,
    ball_pos: CourtPoint,
    ball_error_m: f64,
    pickup_error_m: Option<f64>,
    gripper_closed_at: Option<f64>,
    returned: bool,
    min_clear: Option<f64>,
    track_err: Vec<f64>,
    head_err: Vec<f64>,
    people_err: Vec<f64>,
    people_missed: u64,
    clock: StopClock,
    onsets: Vec<(&'static str, f64)>,
    link_cut: FaultWindow,
    blackout: FaultWindow,
    /// When the walker set off (None before, or without that fault).
    walk_set_off_s: Option<f64>,
    walk_onset: bool,
    /// The walker who arrived: their index in `players`, when they leave, where they came from.
    walk_back: Option<(usize, f64, CourtPoint)>,
    /// Where the walker came from, until they arrive on the path.
    walk_origin: Option<CourtPoint>,
    first_leg_len: Option<f64>,
    stopped_by_operator: bool,
}

impl<'o> SimRun<'o> {
    /// The scenario, the first frame (calibrated, the ball found with the real vision code) and
    /// the link checked, as the app does on connect.
    fn start<T: Read + Write>(
        opts: &'o SimOptions,
        brick: &mut Brick<T>,
    ) -> Result<Self, SimError> {
        let sc = match &opts.scene {
            Some(s) => {
                let mut scene = s.clone();
                let start = scene.robot.take().ok_or_else(|| {
                    SimError::Scene("the scene has no robot (its start pose)".into())
                })?;
                scene.jpeg_quality = None;
                Scenario { scene, start }
            }
            None => scenario(
                opts.seed,
                opts.width,
                opts.height,
                opts.mission.keep_out_m,
                // A player can only walk onto a path long enough to leave room around the ball.
                if opts.faults.player_walks { 6.5 } else { 3.0 },
            )?,
        };
        let true_ball = *sc
            .scene
            .balls
            .first()
            .ok_or_else(|| SimError::Scene("the scene has no ball".into()))?;
        let robot = DiffDrive::ev3(sc.start);
        let mut maker = FrameMaker::new(sc.scene.clone());
        let first = maker.frame(robot.pose, None, &[]).clone();
        let truth = opts.truth_camera.then_some(sc.scene.camera);
        let (camera, ball_m) = first_frame(&first, truth, None)?;
        brick.beep()?;
        let mut cfg = RetrievalConfig {
            mission: opts.mission,
            dead_man_ms: opts.dead_man_ms,
            poll_every: opts.poll_every,
            ..RetrievalConfig::default()
        };
        cfg.mission.ga.seed = opts.seed;
        let mission = Mission::new(ball_m, sc.start.point(), cfg.mission).with_view(&camera);
        Ok(Self {
            opts,
            start: sc.start,
            dt: 1.0 / opts.fps,
            t: 0.0,
            rng: ChaCha8Rng::seed_from_u64(opts.seed ^ 0x000d_15c0),
            robot,
            tacho: [0.0; 4],
            maker,
            black: None,
            retrieval: Retrieval::started(camera, mission, cfg),
            players: sc.scene.players.clone(),
            walkers: Vec::new(),
            carried: false,
            ball_pos: true_ball,
            ball_error_m: ball_m.distance(true_ball),
            pickup_error_m: None,
            gripper_closed_at: None,
            returned: false,
            min_clear: None,
            track_err: Vec::new(),
            head_err: Vec::new(),
            people_err: Vec::new(),
            people_missed: 0,
            clock: StopClock::default(),
            onsets: Vec::new(),
            link_cut: FaultWindow::Waiting,
            blackout: FaultWindow::Waiting,
            walk_set_off_s: None,
            walk_onset: false,
            walk_back: None,
            walk_origin: None,
            first_leg_len: None,
            stopped_by_operator: false,
        })
    }

    fn mission(&self) -> &Mission {
        self.retrieval
            .mission()
            .expect("the simulator's mission starts planned")
    }

    /// A fault began at `t`: its stop is timed from now.
    fn onset(&mut self, reason: &'static str) {
        self.onsets.push((reason, self.t));
        self.clock.pending.push((self.onsets.len() - 1, self.t));
    }

    /// The injected faults: the link cut mid-way to the ball for 1.5 s, the camera covered
    /// mid-way back for 1 s, a player set walking onto the path early on the way to the ball.
    fn inject_faults<S: BrickSide>(&mut self, side: &S) {
        let (t, faults) = (self.t, self.opts.faults);
        let mission = self.mission();
        let phase = mission.phase.clone();
        let halted = mission.halted().is_some();
        let remaining_m = path_length(&mission.remaining(&self.robot.pose));
        let path_m = path_length(mission.path());
        let planned = mission.path().len() > 1;
        if phase == Phase::ToBall && self.first_leg_len.is_none() && planned {
            self.first_leg_len = Some(path_m);
        }
        let leg = self.first_leg_len.unwrap_or(f64::INFINITY);
        let mid_first_leg =
            phase == Phase::ToBall && !halted && remaining_m < 0.6 * leg && remaining_m > 1.0;
        if self.link_cut.start_if(faults.link_cut && mid_first_leg, t) {
            side.set_cut(true);
            self.onset("link_lost");
        }
        if self.link_cut.end_after(1.5, t) {
            side.set_cut(false);
        }
        let mid_second_leg = phase == Phase::ToDrop
            && !halted
            && planned
            && remaining_m < 0.6 * path_m
            && remaining_m > 1.0;
        if self.blackout.start_if(faults.blackout && mid_second_leg, t) {
            self.onset("tracking_lost");
        }
        self.blackout.end_after(1.0, t);
        let early_first_leg = phase == Phase::ToBall && !halted && remaining_m < leg - 0.5;
        if faults.player_walks && self.walk_set_off_s.is_none() && early_first_leg {
            let walker = walker_for(
                self.mission(),
                &self.robot.pose,
                &self.players,
                &self.retrieval.config().mission,
                &self.maker.scene.camera,
            );
            if let Some(w) = walker {
                self.walk_set_off_s = Some(t);
                self.walk_origin = Some(w.0.feet_m);
                self.walkers.push(w);
            }
        }
    }

    /// The camera frame at `t` (black while covered), tracked.
    fn camera_frame(&mut self) -> Option<Pose> {
        if self.blackout.active() {
            let (w, h) = (self.maker.base.width(), self.maker.base.height());
            let black = self.black.get_or_insert_with(|| RgbImage::new(w, h));
            return self.retrieval.track(black, self.dt);
        }
        let walkers: Vec<Player> = self.walkers.iter().map(|w| w.0).collect();
        let carried_at = self.carried.then(|| front_of(&self.robot.pose));
        let frame = self.maker.frame(self.robot.pose, carried_at, &walkers);
        self.retrieval.track(frame, self.dt)
    }

    /// The frame last made, as [`camera_frame`](Self::camera_frame) saw it.
    fn frame(&self) -> &RgbImage {
        match &self.black {
            Some(b) if self.blackout.active() => b,
            _ => self.maker.current(),
        }
    }

    fn frame_info<'a, S: BrickSide>(&'a self, est: Option<Pose>, side: &S) -> FrameInfo<'a> {
        let out = side.outputs();
        let mission = self.mission();
        FrameInfo {
            t_s: self.t,
            image: self.frame(),
            true_pose: self.robot.pose,
            tracked: est,
            phase: &mission.phase,
            status: mission.status(),
            path: mission.path(),
            people: self.retrieval.people(),
            motors_off: out[1] == 0 && out[2] == 0,
        }
    }

    /// The tracking error of a fresh fix against the truth.
    fn score_tracking(&mut self, est: Option<Pose>) {
        if let (Some(e), true) = (est, self.retrieval.tracker().lost_for_s() == 0.0) {
            let truth = self.robot.pose;
            self.track_err.push(e.point().distance(truth.point()));
            self.head_err
                .push(wrap(e.heading_rad - truth.heading_rad).abs().to_degrees());
        }
    }

    /// The walking player's onset: its keep-out (with the controller's 10 cm margin) first
    /// touching the path ahead, judged on the truth before the controller sees the frame.
    fn notice_walker_onset(&mut self) {
        let Some(set_off_s) = self.walk_set_off_s.filter(|_| !self.walk_onset) else {
            return;
        };
        // The controller may stop for the walker before the true disc reaches the path (the
        // tracked disc grows with its σ): stopped 0 ms after the cause.
        let early = self.mission().halts.last().copied().filter(|h| {
            matches!(
                h.reason,
                HaltReason::PlayerInPath | HaltReason::PlayerTooClose
            ) && h.at_s >= set_off_s
                && self.mission().halted() == Some(h.reason)
        });
        if let Some(h) = early {
            self.walk_onset = true;
            self.onsets.push(("player_in_path", h.at_s));
            self.clock
                .resolved
                .push((self.onsets.len() - 1, h.at_s, h.at_s));
            return;
        }
        let rem = self.mission().remaining(&self.robot.pose);
        let keep_out_m = self.retrieval.config().mission.keep_out_m;
        let discs: Vec<Disc> = self
            .walkers
            .iter()
            .map(|w| Disc {
                centre: w.0.feet_m,
                radius_m: keep_out_m + 0.1,
            })
            .collect();
        if rem.len() > 1 && !check_path(&rem, &discs).ok() {
            self.walk_onset = true;
            self.onset("player_in_path");
        }
    }

    /// Every player's true feet (standing and walking), metres.
    fn players_m(&self) -> Vec<CourtPoint> {
        self.players
            .iter()
            .chain(self.walkers.iter().map(|w| &w.0))
            .map(|p| p.feet_m)
            .collect()
    }

    /// The people tracker against the truth: each true player's distance to the nearest tracked
    /// person (a player with none within 1 m counts as missed).
    fn score_people(&mut self) {
        let tracked = self.retrieval.persons();
        for p in self.players_m() {
            let d = tracked
                .iter()
                .map(|q| q.feet_m.distance(p))
                .fold(f64::INFINITY, f64::min);
            if d <= 1.0 {
                self.people_err.push(d);
            } else {
                self.people_missed += 1;
            }
        }
    }

    /// The world's side of the gripper: the ball is picked up or put down.
    fn apply_actions(&mut self, actions: &[Action]) {
        for a in actions {
            let Action::Gripper(close) = *a else {
                continue;
            };
            if close {
                self.gripper_closed_at = Some(self.t);
                let e = self.robot.pose.point().distance(self.ball_pos);
                self.pickup_error_m = Some(e);
                self.carried = e < 0.10;
                if self.carried {
                    // The ball leaves the ground: re-render the background without it.
                    let mut s = self.maker.scene.clone();
                    s.balls.clear();
                    self.maker.set_static(s, self.ball_pos);
                }
            } else if self.carried {
                self.carried = false;
                self.ball_pos = front_of(&self.robot.pose);
                self.returned = self.robot.pose.point().distance(self.start.point()) < 0.15;
                let mut s = self.maker.scene.clone();
                s.balls = vec![self.ball_pos];
                self.maker.set_static(s, self.ball_pos);
            }
        }
    }

    /// The world for one frame period: the robot drives on the brick's motor powers (with lag
    /// and wheel noise), the brick's clock and tachos follow, walkers walk; a walker who arrived
    /// stands still from then on; the clearance to every true keep-out is measured.
    fn advance_world<S: BrickSide>(&mut self, side: &S) {
        let substeps = 3;
        let h = self.dt / f64::from(substeps);
        for _ in 0..substeps {
            let out = side.outputs();
            let noise_mps = self.opts.wheel_noise_mps;
            let n = [
                noise_mps * gauss(&mut self.rng),
                noise_mps * gauss(&mut self.rng),
            ];
            self.robot.step([out[1], out[2]], h, n);
            let circ = std::f64::consts::PI * 0.056;
            for k in 0..2 {
                self.tacho[k + 1] += self.robot.wheel_mps[k] * h / circ * 360.0;
            }
            let tacho = [
                0,
                self.tacho[1].round() as i32,
                self.tacho[2].round() as i32,
                0,
            ];
            side.advance(h * 1000.0, tacho);
            let after = side.outputs();
            if after[1] == 0 && after[2] == 0 {
                let te = self.t + h;
                for (i, t0) in self.clock.pending.drain(..) {
                    self.clock.resolved.push((i, t0, te));
                }
            }
            for (p, target) in &mut self.walkers {
                walk(p, *target, 1.2 * h);
            }
        }
        self.t += self.dt;
        self.settle_walkers();
        let keep_out_m = self.retrieval.config().mission.keep_out_m;
        for p in self.players.iter().chain(self.walkers.iter().map(|w| &w.0)) {
            let c = self.robot.pose.point().distance(p.feet_m) - keep_out_m;
            self.min_clear = Some(self.min_clear.map_or(c, |m: f64| m.min(c)));
        }
    }

    /// A walker who arrived stands still: drawn into the background once. The player who walked
    /// onto the path walks off after standing [`WALKER_STANDS_S`] ([`walk_off`]).
    fn settle_walkers(&mut self) {
        if let Some((i, at_s, origin)) = self.walk_back {
            let keep_out_m = self.retrieval.config().mission.keep_out_m;
            let away = (self.t >= at_s)
                .then(|| {
                    walk_off(
                        self.players[i].feet_m,
                        origin,
                        self.robot.pose.point(),
                        keep_out_m,
                    )
                })
                .flatten();
            if let Some(to) = away {
                self.walk_back = None;
                let p = self.players.remove(i);
                self.walkers.push((p, to));
                self.redraw_standing();
            }
        }
        let arrived = |(p, target): &(Player, CourtPoint)| p.feet_m.distance(*target) < 1e-6;
        if !self.walkers.iter().any(arrived) {
            return;
        }
        let (done, walking): (Vec<_>, Vec<_>) = self.walkers.drain(..).partition(arrived);
        self.walkers = walking;
        for w in done {
            if let Some(origin) = self.walk_origin.take() {
                self.walk_back = Some((self.players.len(), self.t + WALKER_STANDS_S, origin));
            }
            self.players.push(w.0);
        }
        self.redraw_standing();
    }

    /// Draw the players who stand still into the background again.
    fn redraw_standing(&mut self) {
        let mut s = self.maker.scene.clone();
        s.players.clone_from(&self.players);
        self.maker.set_background(s);
    }

    /// The gripper closed on nothing more than 10 s ago: the run cannot succeed.
    fn gave_up_on_pickup(&self) -> bool {
        self.gripper_closed_at.is_some_and(|g| {
            self.t - g > 10.0 && !self.carried && self.pickup_error_m.is_some_and(|e| e >= 0.10)
        })
    }

    /// The report: every halt, each injected fault's stop timed from the fault, the errors
    /// against the truth.
    fn report(mut self, commands_sent: u64) -> SimReport {
        let mission = self.mission();
        let mut stops: Vec<StopReport> = mission
            .halts
            .iter()
            .map(|h| StopReport {
                reason: h.reason.name().to_string(),
                at_s: h.at_s,
                stopped_after_ms: None,
            })
            .collect();
        // Each injected fault: its stop is the controller's first halt for that reason after it
        // (or the dead-man's, for a cut link noticed later), timed from the fault.
        for (i, t0, te) in &self.clock.resolved {
            let (reason, _) = self.onsets[*i];
            let ms = (te - t0) * 1000.0;
            if let Some(s) = stops.iter_mut().find(|s| {
                s.stopped_after_ms.is_none()
                    && s.at_s >= *t0 - 1e-9
                    && reason_matches(reason, &s.reason)
            }) {
                s.stopped_after_ms = Some(ms);
            } else {
                stops.push(StopReport {
                    reason: reason.to_string(),
                    at_s: *t0,
                    stopped_after_ms: Some(ms),
                });
            }
        }
        let t = self.t;
        let failure = match &mission.phase {
            _ if self.stopped_by_operator => Some(format!("stopped by the operator at {t:.2} s")),
            Phase::Failed(w) => Some(w.clone()),
            Phase::Done => None,
            _ => Some(format!("not finished after {t:.1} s ({:?})", mission.phase)),
        };
        SimReport {
            reached: self.pickup_error_m.is_some_and(|e| e < 0.10),
            pickup_error_m: self.pickup_error_m,
            returned: self.returned,
            min_clearance_m: self.min_clear,
            duration_s: t,
            frames: self.retrieval.frames(),
            commands_sent,
            stops,
            tracking_error_median_m: median(&mut self.track_err),
            heading_error_median_deg: median(&mut self.head_err),
            player_tracking_error_median_m: median(&mut self.people_err),
            players_tracked_share: {
                let seen = self.people_err.len() as f64;
                let all = seen + self.people_missed as f64;
                (all > 0.0).then(|| seen / all)
            },
            ball_error_m: self.ball_error_m,
            walker_set_off_s: self.walk_set_off_s,
            failure,
        }
    }
}

/// Median of `v` (sorted in place), None when empty.
fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v[v.len() / 2])
}

fn reason_matches(fault: &str, halt: &str) -> bool {
    fault == halt || (fault == "player_in_path" && halt == "player_too_close")
}

/// Where a carried ball sits: in the gripper, in front of the robot.
fn front_of(p: &Pose) -> CourtPoint {
    let d = ROBOT_SIZE_M[0] / 2.0 + BALL_RADIUS_M + 0.01;
    CourtPoint::new(
        p.x_m + d * p.heading_rad.cos(),
        p.y_m + d * p.heading_rad.sin(),
    )
}

fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let (a, b): (f64, f64) = (rng.random_range(1e-12..1.0), rng.random_range(0.0..1.0));
    (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
}
