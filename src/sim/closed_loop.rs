//! The closed-loop simulator: a rendered court with the simulated robot at 30 frames per second of
//! simulated time; the camera is calibrated and the ball found from the first frame with the real
//! vision code, the robot tracked by its marker in every frame, the retrieval planned with the GA
//! and driven through a [`Brick`] — in practice the serial code talking to the simulated brick on
//! a pseudo-terminal ([`crate::link::PtyBrick`]). Faults can be injected: the radio link cut, a
//! camera blackout, a player walking into the path.
//!
//! Players are placed on the court from the scene (player detection is the detection issue's);
//! everything else the controller knows comes from the images and the brick.

use super::render::{render, render_region};
use super::scene::{Player, RandomSceneOptions, RobotPose, Scene, BALL_RADIUS_M, ROBOT_SIZE_M};
use crate::camera::calibrate::{analyze, CalibrationOptions};
use crate::camera::Camera;
use crate::court::{self, CourtPoint};
use crate::planning::check_path;
use crate::planning::Disc;
use crate::robot::brick::{Brick, BrickError};
use crate::robot::drive::{DiffDrive, Pose};
use crate::robot::mission::{Action, Mission, MissionConfig, Observation, Phase};
use crate::vision::ball::{detect_balls, BallOptions};
use crate::vision::tracker::RobotTracker;
use image::RgbImage;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::io::{Read, Write};
use thiserror::Error;

/// The far side of a brick link as the simulator needs it: the motor outputs, the clock, and a
/// switch that cuts the radio.
pub trait BrickSide {
    /// Effective power of outputs A–D (0 when stopped).
    fn outputs(&self) -> [i32; 4];
    /// Let `ms` of simulated time pass on the brick (timed moves run out) and set its tacho counts.
    fn advance(&self, ms: f64, tacho_deg: [i32; 4]);
    /// Frames the brick has executed.
    fn frames(&self) -> usize;
    /// Wait (in real time) until the brick has executed `frames` frames; false on timeout.
    fn sync(&self, frames: usize) -> bool;
    /// Cut or restore the radio link.
    fn set_cut(&self, cut: bool);
}

/// Faults to inject.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Faults {
    /// Cut the link for 1.5 s while the robot drives to the ball.
    pub link_cut: bool,
    /// Cover the camera for 1 s while the robot drives back.
    pub blackout: bool,
    /// A player walks onto the path ahead of the robot on its way to the ball.
    pub player_walks: bool,
}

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
    /// Median heading error, degrees.
    pub heading_error_median_deg: Option<f64>,
    /// Error of the ball position found in the first frame, metres.
    pub ball_error_m: f64,
    /// Why the retrieval failed, if it did.
    pub failure: Option<String>,
}

/// Why a simulation could not run.
#[derive(Debug, Error)]
pub enum SimError {
    /// The first frame did not calibrate.
    #[error("calibration failed on the first frame: {0}")]
    Calibration(String),
    /// No ball was found in the first frame.
    #[error("no ball found in the first frame")]
    NoBall,
    /// The brick did not answer at the start.
    #[error("the brick does not answer: {0}")]
    Brick(#[from] BrickError),
    /// No usable scene for this seed.
    #[error("{0}")]
    Scene(String),
}

/// A scene for the simulator: the static court (ball, players, no robot), the robot's start
/// pose (also the drop point), all visible to the camera.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The scene without the robot.
    pub scene: Scene,
    /// The robot's start pose.
    pub start: Pose,
}

/// A seeded random scenario: a random viewpoint and surface, the ball and the robot's start in
/// view, `min_leg_m` to `min_leg_m + 7` m apart (at least 3 m), clear of the players' keep-out
/// discs.
///
/// # Errors
/// No valid placement for this seed.
pub fn scenario(
    seed: u64,
    width: u32,
    height: u32,
    keep_out_m: f64,
    min_leg_m: f64,
) -> Result<Scenario, SimError> {
    let mut scene = Scene::random(
        seed,
        width,
        height,
        RandomSceneOptions {
            balls: Some(0),
            ..RandomSceneOptions::default()
        },
    );
    // Frames in the loop are raw (no JPEG) so the re-rendered patches match the background.
    scene.jpeg_quality = None;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x513c_e4a1);
    let cam = scene.camera;
    let in_view = |p: CourtPoint, m: f64| {
        cam.project([p.x, p.y, 0.0]).is_some_and(|q| {
            q.u > m * f64::from(width)
                && q.u < (1.0 - m) * f64::from(width)
                && q.v > m * f64::from(height)
                && q.v < (1.0 - m) * f64::from(height)
        })
    };
    let clear = |p: CourtPoint, players: &[Player]| {
        players
            .iter()
            .all(|pl| pl.feet_m.distance(p) > keep_out_m + 0.6)
    };
    for _ in 0..2000 {
        let draw = |rng: &mut ChaCha8Rng| {
            CourtPoint::new(
                rng.random_range(0.8..court::HALF_LENGTH_M + 0.5),
                rng.random_range(
                    -court::HALF_WIDTH_DOUBLES_M - 0.5..court::HALF_WIDTH_DOUBLES_M + 0.5,
                ),
            )
        };
        let (ball, start) = (draw(&mut rng), draw(&mut rng));
        let d = ball.distance(start);
        if !(min_leg_m..=min_leg_m.max(3.0) + 7.0).contains(&d)
            || !in_view(ball, 0.1)
            || !in_view(start, 0.1)
            || !clear(ball, &scene.players)
            || !clear(start, &scene.players)
            || !court::Court::in_play_area(ball)
            || !court::Court::in_play_area(start)
        {
            continue;
        }
        // The midpoint stays in view too, and the camera sees the marker and the ball well
        // enough: the marker's top face covers at least `MIN_MARKER_PX` pixels at both ends, the
        // ball is at least 5 px across.
        let mid = CourtPoint::new(0.5 * (ball.x + start.x), 0.5 * (ball.y + start.y));
        if !in_view(mid, 0.08)
            || marker_area_px(&cam, start) < MIN_MARKER_PX
            || marker_area_px(&cam, ball) < MIN_MARKER_PX
            || ball_radius_px(&cam, ball) < 2.5
        {
            continue;
        }
        scene.balls = vec![ball];
        let heading_rad = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        return Ok(Scenario {
            scene,
            start: Pose {
                x_m: start.x,
                y_m: start.y,
                heading_rad,
            },
        });
    }
    Err(SimError::Scene(format!(
        "seed {seed}: no placement of the ball and the robot in view"
    )))
}

/// Smallest image area of the robot's marker the simulator's scenes allow, pixels.
pub const MIN_MARKER_PX: f64 = 60.0;

/// Image area of the marker (the robot's top face inside its rim) at `p`, the smaller of the
/// headings along and across the view, pixels.
pub fn marker_area_px(cam: &Camera, p: CourtPoint) -> f64 {
    let (hl, hw) = (ROBOT_SIZE_M[0] / 2.0 - 0.015, ROBOT_SIZE_M[1] / 2.0 - 0.015);
    let z = ROBOT_SIZE_M[2];
    let mut best = f64::MAX;
    for heading in [0.0f64, std::f64::consts::FRAC_PI_2, 0.8, 2.4] {
        let (s, c) = heading.sin_cos();
        let corners = [(hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw)]
            .map(|(a, b)| cam.project([p.x + a * c - b * s, p.y + a * s + b * c, z]));
        let mut area = 0.0;
        for i in 0..4 {
            let (Some(a), Some(b)) = (corners[i], corners[(i + 1) % 4]) else {
                return 0.0;
            };
            area += a.u * b.v - b.u * a.v;
        }
        best = best.min(0.5 * area.abs());
    }
    best
}

/// Apparent radius of a ball lying at `p`, pixels.
pub fn ball_radius_px(cam: &Camera, p: CourtPoint) -> f64 {
    let c = cam.centre();
    let d = ((p.x - c.x).powi(2) + (p.y - c.y).powi(2) + (BALL_RADIUS_M - c.z).powi(2)).sqrt();
    cam.focal_px * BALL_RADIUS_M / d.max(1e-6)
}

/// Renders frames quickly: the static background once, then only the rectangles around the
/// moving objects.
struct FrameMaker {
    scene: Scene,
    base: RgbImage,
    frame: RgbImage,
    dirty: Vec<[u32; 4]>,
    noise_seed: u64,
}

impl FrameMaker {
    fn new(scene: Scene) -> Self {
        let base = render(&scene);
        Self {
            frame: base.clone(),
            base,
            scene,
            dirty: Vec::new(),
            noise_seed: 0,
        }
    }

    /// The static scene changed everywhere: render the background again.
    fn set_background(&mut self, scene: Scene) {
        self.scene = scene;
        self.base = render(&self.scene);
        self.frame = self.base.clone();
        self.dirty.clear();
    }

    /// The static scene changed around `at` (a ball picked up or put down): re-render that part
    /// of the background.
    fn set_static(&mut self, scene: Scene, at: CourtPoint) {
        self.scene = scene;
        if let Some(r) = Self::rect(&self.scene, at, 0.3, 2.0 * BALL_RADIUS_M) {
            self.noise_seed += 1;
            let (patch, r) =
                render_region(&self.scene, r, self.scene.seed ^ (self.noise_seed << 20));
            image::imageops::replace(&mut self.base, &patch, i64::from(r[0]), i64::from(r[1]));
            image::imageops::replace(&mut self.frame, &patch, i64::from(r[0]), i64::from(r[1]));
        }
    }

    /// Image rectangle of an object standing at `centre` (a box `half_m` around it, `top_m`
    /// high) and its shadow on the ground, plus a margin for the blur.
    fn rect(scene: &Scene, centre: CourtPoint, half_m: f64, top_m: f64) -> Option<[u32; 4]> {
        let cam = &scene.camera;
        let (sa, ca) = scene.sun_azimuth_deg.to_radians().sin_cos();
        let el = scene.sun_elevation_deg.to_radians().max(0.1);
        // The shadow of the top falls this far from the foot, away from the sun.
        let reach = top_m / el.tan();
        let (sx, sy) = (-ca * reach, -sa * reach);
        let mut b = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
        let mut any = false;
        for dx in [-half_m, half_m] {
            for dy in [-half_m, half_m] {
                for (z, ox, oy) in [(0.0, 0.0, 0.0), (top_m, 0.0, 0.0), (0.0, sx, sy)] {
                    if let Some(q) = cam.project([centre.x + dx + ox, centre.y + dy + oy, z]) {
                        b = [b[0].min(q.u), b[1].min(q.v), b[2].max(q.u), b[3].max(q.v)];
                        any = true;
                    }
                }
            }
        }
        let (w, h) = (f64::from(cam.width), f64::from(cam.height));
        if !any || b[2] < 0.0 || b[3] < 0.0 || b[0] > w || b[1] > h {
            return None;
        }
        let c = |x: f64, m: f64| x.clamp(0.0, m) as u32;
        Some([
            c(b[0] - 3.0, w),
            c(b[1] - 3.0, h),
            c(b[2] + 4.0, w),
            c(b[3] + 4.0, h),
        ])
    }

    /// The frame with the moving objects drawn: the robot, a carried ball, walking players.
    fn frame(
        &mut self,
        robot: RobotPose,
        carried: Option<CourtPoint>,
        walkers: &[Player],
    ) -> &RgbImage {
        // Restore last frame's rectangles.
        for r in self.dirty.drain(..) {
            for y in r[1]..r[3] {
                for x in r[0]..r[2] {
                    self.frame.put_pixel(x, y, *self.base.get_pixel(x, y));
                }
            }
        }
        let mut s = self.scene.clone();
        s.robot = Some(robot);
        if let Some(b) = carried {
            s.balls.push(b);
        }
        s.players.extend_from_slice(walkers);
        let mut rects = Vec::new();
        // Robot (any heading fits in its circumscribed square) and its shadow.
        let half = 0.5 * ROBOT_SIZE_M[0].hypot(ROBOT_SIZE_M[1]) + 0.01;
        rects.extend(Self::rect(&s, robot.position_m, half, ROBOT_SIZE_M[2]));
        if let Some(b) = carried {
            rects.extend(Self::rect(&s, b, BALL_RADIUS_M + 0.01, 2.0 * BALL_RADIUS_M));
        }
        for w in walkers {
            rects.extend(Self::rect(&s, w.feet_m, 0.6, w.height_m + 0.1));
        }
        for r in rects {
            self.noise_seed += 1;
            let (patch, r) = render_region(&s, r, self.scene.seed ^ (self.noise_seed << 20));
            image::imageops::replace(&mut self.frame, &patch, i64::from(r[0]), i64::from(r[1]));
            self.dirty.push(r);
        }
        &self.frame
    }
}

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
    /// The current plan.
    pub path: &'a [CourtPoint],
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
#[allow(clippy::too_many_lines)]
pub fn run_with<T: Read + Write, S: BrickSide>(
    opts: &SimOptions,
    brick: &mut Brick<T>,
    side: &S,
    mut mirror: Option<Mirror<'_>>,
    mut observer: Option<FrameObserver<'_>>,
) -> Result<SimReport, SimError> {
    let sc = match &opts.scene {
        Some(s) => {
            let mut scene = s.clone();
            let r = scene
                .robot
                .take()
                .ok_or_else(|| SimError::Scene("the scene has no robot (its start pose)".into()))?;
            scene.jpeg_quality = None;
            Scenario {
                scene,
                start: Pose {
                    x_m: r.position_m.x,
                    y_m: r.position_m.y,
                    heading_rad: r.heading_deg.to_radians(),
                },
            }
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
    let dt = 1.0 / opts.fps;
    let substeps = 3;
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed ^ 0x000d_15c0);
    let mut robot = DiffDrive::ev3(sc.start);
    let robot_pose = |p: &Pose| RobotPose {
        position_m: p.point(),
        heading_deg: p.heading_rad.to_degrees(),
    };
    let mut maker = FrameMaker::new(sc.scene.clone());
    // First frame: calibrate and find the ball with the real vision code.
    let first = maker.frame(robot_pose(&robot.pose), None, &[]).clone();
    let camera = if opts.truth_camera {
        sc.scene.camera
    } else {
        let a = analyze(&first, &CalibrationOptions::default());
        a.calibration
            .map_err(|e| SimError::Calibration(e.to_string()))?
            .camera
    };
    let balls = detect_balls(&first, Some(&camera), &BallOptions::default());
    let ball_m = balls
        .iter()
        .find_map(|b| b.court_m)
        .map(|c| CourtPoint::new(c[0], c[1]))
        .ok_or(SimError::NoBall)?;
    let ball_error_m = ball_m.distance(true_ball);
    // Link check, as the app does on connect.
    brick.beep()?;
    let mut expected = side.frames();
    let mut synced_sent = brick.sent();
    let mut sync = |brick: &Brick<T>, side: &S, cut: bool, expected: &mut usize| {
        let d = brick.sent() - synced_sent;
        synced_sent = brick.sent();
        if !cut {
            *expected += d as usize;
            side.sync(*expected);
        }
    };
    sync(brick, side, false, &mut expected);

    let mut tracker = RobotTracker::new(camera);
    let mut mcfg = opts.mission;
    mcfg.ga.seed = opts.seed;
    let mut mission = Mission::new(ball_m, sc.start.point(), mcfg).with_camera(camera.position_m);

    let mut players: Vec<Player> = sc.scene.players.clone();
    let mut walkers: Vec<(Player, CourtPoint)> = Vec::new();
    let mut carried = false;
    let mut ball_pos = true_ball;
    let mut pickup_error_m = None;
    let mut returned = false;
    let mut min_clear: Option<f64> = None;
    let mut track_err = Vec::new();
    let mut head_err = Vec::new();
    let mut clock = StopClock::default();
    let mut onsets: Vec<(&'static str, f64)> = Vec::new();
    let mut link_cut_at: Option<f64> = None;
    let mut link_cut_done = false;
    let mut blackout_at: Option<f64> = None;
    let mut blackout_done = false;
    let mut walk_started = false;
    let mut walk_onset = false;
    let mut link_ok = true;
    let mut backoff = crate::link::Backoff::new(0.25, 2.0);
    let mut first_leg_len: Option<f64> = None;
    let mut tacho = [0f64; 4];
    let mut frames = 0u64;
    let mut t = 0.0;
    let mut gripper_closed_at: Option<f64> = None;
    let mut stopped_by_operator = false;

    while t < opts.max_time_s && !mission.finished() {
        // --- faults ---
        let phase = mission.phase.clone();
        let remaining_m = {
            let rem = mission.remaining(&robot.pose);
            crate::planning::path_length(&rem)
        };
        if phase == Phase::ToBall && first_leg_len.is_none() && mission.path().len() > 1 {
            first_leg_len = Some(crate::planning::path_length(mission.path()));
        }
        let leg = first_leg_len.unwrap_or(f64::INFINITY);
        let mid_first_leg = phase == Phase::ToBall
            && mission.halted().is_none()
            && remaining_m < 0.6 * leg
            && remaining_m > 1.0;
        if opts.faults.link_cut && !link_cut_done && link_cut_at.is_none() && mid_first_leg {
            link_cut_at = Some(t);
            side.set_cut(true);
            onsets.push(("link_lost", t));
            clock.pending.push((onsets.len() - 1, t));
        }
        if let Some(c) = link_cut_at {
            if t - c >= 1.5 {
                side.set_cut(false);
                link_cut_at = None;
                link_cut_done = true;
            }
        }
        let mid_second_leg = phase == Phase::ToDrop
            && mission.halted().is_none()
            && mission.path().len() > 1
            && remaining_m < 0.6 * crate::planning::path_length(mission.path())
            && remaining_m > 1.0;
        if opts.faults.blackout && !blackout_done && blackout_at.is_none() && mid_second_leg {
            blackout_at = Some(t);
            onsets.push(("tracking_lost", t));
            clock.pending.push((onsets.len() - 1, t));
        }
        if let Some(b) = blackout_at {
            if t - b >= 1.0 {
                blackout_at = None;
                blackout_done = true;
            }
        }
        let early_first_leg =
            phase == Phase::ToBall && mission.halted().is_none() && remaining_m < leg - 0.5;
        if opts.faults.player_walks && !walk_started && early_first_leg {
            if let Some((p, target)) =
                walker_for(&mission, &robot.pose, &players, &mcfg, &sc.scene.camera)
            {
                walk_started = true;
                walkers.push((p, target));
            }
        }
        // --- the camera frame at time t ---
        let walker_players: Vec<Player> = walkers.iter().map(|w| w.0).collect();
        let carried_at = carried.then(|| front_of(&robot.pose));
        let black;
        let frame: &RgbImage = if blackout_at.is_some() {
            black = RgbImage::new(maker.base.width(), maker.base.height());
            &black
        } else {
            maker.frame(robot_pose(&robot.pose), carried_at, &walker_players)
        };
        frames += 1;
        let est = tracker.track(frame, dt);
        if let Some(obs) = observer.as_mut() {
            let out = side.outputs();
            let info = FrameInfo {
                t_s: t,
                image: frame,
                true_pose: robot.pose,
                tracked: est,
                phase: &mission.phase,
                path: mission.path(),
                motors_off: out[1] == 0 && out[2] == 0,
            };
            if !obs(&info) {
                // STOP: the wheels first, then the report.
                let _ = mission.stop_pressed(t);
                let _ = brick.stop(true);
                sync(brick, side, link_cut_at.is_some(), &mut expected);
                stopped_by_operator = true;
                break;
            }
        }
        if let (Some(e), true) = (est, tracker.lost_for_s() == 0.0) {
            track_err.push(e.point().distance(robot.pose.point()));
            head_err.push(
                crate::robot::drive::wrap(e.heading_rad - robot.pose.heading_rad)
                    .abs()
                    .to_degrees(),
            );
        }
        // --- link supervision: a replied poll every few frames; reconnect with back-off ---
        let cut = link_cut_at.is_some();
        if link_ok {
            if frames.is_multiple_of(u64::from(opts.poll_every.max(1))) {
                match brick.battery() {
                    Ok(_) => {}
                    Err(_) => {
                        link_ok = false;
                        backoff.failed(t);
                    }
                }
                sync(brick, side, cut, &mut expected);
            }
        } else if backoff.due(t) {
            if brick.battery().is_ok() {
                link_ok = true;
                backoff.succeeded();
            } else {
                backoff.failed(t);
            }
            sync(brick, side, cut, &mut expected);
        }
        // The walking player's onset: its keep-out (with the controller's 10 cm margin) first
        // touching the path ahead, judged on the truth before the controller sees the frame.
        if walk_started && !walk_onset {
            let rem = mission.remaining(&robot.pose);
            let discs: Vec<Disc> = walkers
                .iter()
                .map(|w| Disc {
                    centre: w.0.feet_m,
                    radius_m: mcfg.keep_out_m + 0.1,
                })
                .collect();
            if rem.len() > 1 && !check_path(&rem, &discs).ok() {
                walk_onset = true;
                onsets.push(("player_in_path", t));
                clock.pending.push((onsets.len() - 1, t));
            }
        }
        // --- the controller ---
        let all_players: Vec<CourtPoint> = players
            .iter()
            .chain(walkers.iter().map(|w| &w.0))
            .map(|p| p.feet_m)
            .collect();
        let actions = mission.step(&Observation {
            t_s: t,
            pose: est,
            lost_for_s: tracker.lost_for_s(),
            players: &all_players,
            link_ok,
        });
        for a in actions {
            if let Some(m) = mirror.as_mut() {
                if m(&a, opts.dead_man_ms).is_err() {
                    link_ok = false;
                }
            }
            // The world's side of the gripper: the ball is picked up or put down.
            if let Action::Gripper(close) = a {
                if close {
                    gripper_closed_at = Some(t);
                    let e = robot.pose.point().distance(ball_pos);
                    pickup_error_m = Some(e);
                    carried = e < 0.10;
                    if carried {
                        // The ball leaves the ground: re-render the background without it.
                        let mut s = maker.scene.clone();
                        s.balls.clear();
                        maker.set_static(s, ball_pos);
                    }
                } else if carried {
                    carried = false;
                    ball_pos = front_of(&robot.pose);
                    returned = robot.pose.point().distance(sc.start.point()) < 0.15;
                    let mut s = maker.scene.clone();
                    s.balls = vec![ball_pos];
                    maker.set_static(s, ball_pos);
                }
            }
            // Sending to a dead link fails or is lost; the dead-man time stops the wheels.
            let _ = a.send(brick, opts.dead_man_ms, &mcfg);
            sync(brick, side, cut, &mut expected);
        }
        // --- the world for one frame period ---
        for _ in 0..substeps {
            let h = dt / f64::from(substeps);
            let out = side.outputs();
            let n = [
                opts.wheel_noise_mps * gauss(&mut rng),
                opts.wheel_noise_mps * gauss(&mut rng),
            ];
            robot.step([out[1], out[2]], h, n);
            let circ = std::f64::consts::PI * 0.056;
            for k in 0..2 {
                tacho[k + 1] += robot.wheel_mps[k] * h / circ * 360.0;
            }
            side.advance(
                h * 1000.0,
                [0, tacho[1].round() as i32, tacho[2].round() as i32, 0],
            );
            let after = side.outputs();
            if after[1] == 0 && after[2] == 0 {
                let te = t + h;
                for (i, t0) in clock.pending.drain(..) {
                    clock.resolved.push((i, t0, te));
                }
            }
            for (p, target) in &mut walkers {
                let d = target.distance(p.feet_m);
                let step = 1.2 * h;
                if d > 1e-6 {
                    let k = (step / d).min(1.0);
                    p.feet_m = CourtPoint::new(
                        p.feet_m.x + k * (target.x - p.feet_m.x),
                        p.feet_m.y + k * (target.y - p.feet_m.y),
                    );
                    p.facing_deg = (target.y - p.feet_m.y)
                        .atan2(target.x - p.feet_m.x)
                        .to_degrees();
                }
            }
        }
        t += dt;
        // A walker who arrived stands still: draw them into the background once.
        if walkers
            .iter()
            .any(|(p, target)| p.feet_m.distance(*target) < 1e-6)
        {
            let (arrived, walking): (Vec<_>, Vec<_>) = walkers
                .drain(..)
                .partition(|(p, target)| p.feet_m.distance(*target) < 1e-6);
            walkers = walking;
            players.extend(arrived.into_iter().map(|w| w.0));
            let mut s = maker.scene.clone();
            s.players.clone_from(&players);
            maker.set_background(s);
        }
        // Clearance to every player's keep-out.
        for p in players.iter().chain(walkers.iter().map(|w| &w.0)) {
            let c = robot.pose.point().distance(p.feet_m) - mcfg.keep_out_m;
            min_clear = Some(min_clear.map_or(c, |m: f64| m.min(c)));
        }
        if let Some(g) = gripper_closed_at {
            if t - g > 10.0 && !carried && pickup_error_m.is_some_and(|e| e >= 0.10) {
                break;
            }
        }
    }
    let _ = brick.stop(true);
    side.set_cut(false);
    let mut stops: Vec<StopReport> = mission
        .halts
        .iter()
        .map(|h| StopReport {
            reason: h.reason.name().to_string(),
            at_s: h.at_s,
            stopped_after_ms: None,
        })
        .collect();
    // Each injected fault: its stop is the controller's first halt for that reason after it (or
    // the dead-man's, for a cut link noticed later), timed from the fault.
    for (i, t0, te) in &clock.resolved {
        let (reason, _) = onsets[*i];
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
    let med = |v: &mut Vec<f64>| -> Option<f64> {
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        Some(v[v.len() / 2])
    };
    let failure = match &mission.phase {
        _ if stopped_by_operator => Some(format!("stopped by the operator at {t:.2} s")),
        Phase::Failed(w) => Some(w.clone()),
        Phase::Done => None,
        _ => Some(format!("not finished after {t:.1} s ({:?})", mission.phase)),
    };
    Ok(SimReport {
        reached: pickup_error_m.is_some_and(|e| e < 0.10),
        pickup_error_m,
        returned,
        min_clearance_m: min_clear,
        duration_s: t,
        frames,
        commands_sent: brick.sent(),
        stops,
        tracking_error_median_m: med(&mut track_err),
        heading_error_median_deg: med(&mut head_err),
        ball_error_m,
        failure,
    })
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

/// A player who will walk onto the robot's path: the target is a path point ahead of the robot
/// (at least the keep-out plus 0.6 m along the path from it, and the keep-out plus 0.1 m from the
/// ball); the player starts 5 m to the side and walks at 1.2 m/s.
fn walker_for(
    mission: &Mission,
    pose: &Pose,
    players: &[Player],
    cfg: &MissionConfig,
    cam: &Camera,
) -> Option<(Player, CourtPoint)> {
    let rem = mission.remaining(pose);
    let mut along = 0.0;
    for w in rem.windows(2) {
        let seg = w[0].distance(w[1]);
        let n = (seg / 0.1).ceil().max(1.0) as usize;
        for i in 0..n {
            let k = i as f64 / n as f64;
            let q = CourtPoint::new(
                w[0].x + k * (w[1].x - w[0].x),
                w[0].y + k * (w[1].y - w[0].y),
            );
            let s = along + k * seg;
            if s < cfg.keep_out_m + 0.6 || q.distance(mission.ball) < cfg.keep_out_m + 0.1 {
                continue;
            }
            let dir = ((w[1].y - w[0].y).atan2(w[1].x - w[0].x)) + std::f64::consts::FRAC_PI_2;
            for sgn in [1.0, -1.0] {
                let from =
                    CourtPoint::new(q.x + sgn * 5.0 * dir.cos(), q.y + sgn * 5.0 * dir.sin());
                let far_from_robot = crate::planning::point_segment_distance(pose.point(), from, q)
                    > cfg.keep_out_m + 1.0;
                let visible = cam.project([from.x, from.y, 0.0]).is_some();
                if court::Court::in_play_area(from)
                    && far_from_robot
                    && visible
                    && players.iter().all(|p| p.feet_m.distance(from) > 1.0)
                {
                    let p = Player {
                        feet_m: from,
                        height_m: 1.8,
                        facing_deg: 0.0,
                        shirt: [200, 30, 40],
                        shorts: [30, 30, 35],
                        skin: [214, 160, 120],
                        hair: [40, 30, 25],
                    };
                    return Some((p, q));
                }
            }
        }
        along += seg;
    }
    None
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
