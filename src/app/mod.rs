//! The desktop app (egui): the court image with its overlays, the court map, and the GA
//! evolving live on the planner thread.
//!
//! Threads: the UI never blocks; the planner runs on its own named thread and talks through
//! [`planner_worker::PlanCmd`] / [`planner_worker::PlanEvent`]; STOP sets the worker's cancel flag
//! directly, bypassing the queue.

pub mod planner_worker;
pub mod robot_worker;
mod view;
pub mod vision_worker;

use crate::camera::calibrate::{Analysis, CalibrationOptions};
use crate::camera::Camera;
use crate::court::CourtPoint;
use crate::planning::{GaConfig, GenerationReport, Mode, Plan, Problem};
use crate::sim::Truth;
use planner_worker::{PlanCmd, PlanEvent, PlannerWorker};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use vision_worker::{VisionCmd, VisionEvent, VisionWorker};

/// The bundled demo court (rendered by `ballboy render --seed 33 --width 1600 --height 900
/// --viewpoint corner --surface hard_blue --net-and-player true --robot`).
const DEMO_JPG: &[u8] = include_bytes!("../../assets/demo_court.jpg");
const DEMO_JSON: &str = include_str!("../../assets/demo_court.json");

/// Settings saved between runs.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    /// GA configuration.
    pub ga: GaConfig,
    /// Pause per generation so the GA can be watched, milliseconds.
    pub pace_ms: u64,
    /// Keep-out radius, metres.
    pub radius_m: f64,
    /// Robot parking spot (SP), metres.
    pub start_m: [f64; 2],
    /// Overlays.
    pub show_court_model: bool,
    /// Show the keypoints.
    pub show_keypoints: bool,
    /// Show every GA individual, not only the best.
    pub show_population: bool,
    /// Show the exact optimum.
    pub show_optimum: bool,
    /// Show the white-line mask.
    pub show_mask: bool,
    /// Show the detected lines coloured by family.
    pub show_lines: bool,
    /// Show the vanishing points and the horizon.
    pub show_vanishing: bool,
    /// The last live source opened (`http://…`, `webcam:0`, a folder).
    pub source_spec: String,
    /// Show the live source's frames as they come (a still is taken for calibration).
    pub live_view: bool,
    /// White-line mask and Hough line options.
    pub vision: CalibrationOptions,
    /// Ball detector options.
    pub ball: crate::vision::ball::BallOptions,
    /// Path follower PID gains and powers.
    pub follower: crate::robot::drive::FollowerConfig,
    /// Serial port of the real EV3 (`/dev/rfcomm0` for Bluetooth).
    pub brick_port: String,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            ga: GaConfig::default(),
            pace_ms: 15,
            radius_m: 2.0,
            start_m: [0.0, 7.0],
            show_court_model: true,
            show_keypoints: true,
            show_population: true,
            show_optimum: true,
            show_mask: false,
            show_lines: true,
            show_vanishing: true,
            source_spec: String::new(),
            live_view: true,
            vision: CalibrationOptions::default(),
            ball: crate::vision::ball::BallOptions::default(),
            follower: crate::robot::drive::FollowerConfig::default(),
            brick_port: "/dev/rfcomm0".into(),
        }
    }
}

/// What is loaded: an image and, when known, its camera and scene truth.
pub struct Frame {
    /// Where it came from (for the title and the status bar).
    pub name: String,
    /// Pixels.
    pub rgb: Arc<image::RgbImage>,
    /// The camera: from the calibration once it has run, or the truth file's until then.
    pub camera: Option<Camera>,
    /// Ground truth, when known.
    pub truth: Option<Truth>,
    /// Balls found by the vision thread (None until it has run).
    pub detected_balls: Option<Vec<crate::vision::ball::Ball>>,
    /// Players the vision thread found (None until it has run).
    pub detected_players: Option<Vec<crate::vision::people::Player>>,
}

impl Frame {
    /// The bundled demo court.
    ///
    /// # Errors
    /// When the bundled asset is corrupt (a build problem).
    pub fn demo() -> Result<Self, String> {
        let rgb = image::load_from_memory(DEMO_JPG)
            .map_err(|e| format!("demo image: {e}"))?
            .to_rgb8();
        let truth: Truth =
            serde_json::from_str(DEMO_JSON).map_err(|e| format!("demo truth: {e}"))?;
        Ok(Self {
            name: "demo court".into(),
            rgb: Arc::new(rgb),
            camera: Some(truth.camera),
            truth: Some(truth),
            detected_balls: None,
            detected_players: None,
        })
    }

    /// An image file, with `NAME.json` ground truth beside it when there is one.
    ///
    /// # Errors
    /// Unreadable or corrupt image, in one line.
    pub fn open(path: &Path) -> Result<Self, String> {
        let rgb = image::open(path)
            .map_err(|e| format!("cannot open {}: {e}", path.display()))?
            .to_rgb8();
        let truth = std::fs::read_to_string(path.with_extension("json"))
            .ok()
            .and_then(|s| serde_json::from_str::<Truth>(&s).ok())
            .filter(|t| t.width == rgb.width() && t.height == rgb.height());
        Ok(Self {
            name: path.display().to_string(),
            rgb: Arc::new(rgb),
            camera: truth.as_ref().map(|t| t.camera),
            truth,
            detected_balls: None,
            detected_players: None,
        })
    }

    /// Ball positions on the court, metres: the detected balls once the frame is analysed, the
    /// truth file's until then.
    pub fn balls(&self) -> Vec<CourtPoint> {
        if let Some(d) = &self.detected_balls {
            return d
                .iter()
                .filter_map(|b| b.court_m.map(|g| CourtPoint::new(g[0], g[1])))
                .collect();
        }
        self.truth
            .iter()
            .flat_map(|t| {
                t.balls
                    .iter()
                    .map(|b| CourtPoint::new(b.court_m[0], b.court_m[1]))
            })
            .collect()
    }

    /// Player positions on the court, metres: the detected players once the frame is analysed,
    /// the truth file's until then.
    pub fn players(&self) -> Vec<CourtPoint> {
        if let Some(d) = &self.detected_players {
            return d
                .iter()
                .filter_map(|p| p.feet_court_m.map(|g| CourtPoint::new(g[0], g[1])))
                .collect();
        }
        self.truth
            .iter()
            .flat_map(|t| {
                t.players
                    .iter()
                    .map(|p| CourtPoint::new(p.feet_court_m[0], p.feet_court_m[1]))
            })
            .collect()
    }
}

/// A real EV3 held by the robot thread.
#[derive(Debug, Clone)]
pub struct BrickLink {
    /// Its serial port.
    pub port: String,
    /// Its battery, last read.
    pub battery: Option<crate::robot::brick::Battery>,
}

/// The time of the last UI frames (the frame-time log), milliseconds.
#[derive(Debug, Clone, Default)]
pub struct FrameTimes {
    /// Newest last, at most [`FrameTimes::KEEP`].
    pub ms: std::collections::VecDeque<f64>,
}

impl FrameTimes {
    /// Frames kept.
    pub const KEEP: usize = 240;

    fn push(&mut self, ms: f64) {
        self.ms.push_back(ms);
        if self.ms.len() > Self::KEEP {
            self.ms.pop_front();
        }
    }

    /// Median and worst of the frames kept (0 before any).
    pub fn stats(&self) -> (f64, f64) {
        let mut v: Vec<f64> = self.ms.iter().copied().collect();
        if v.is_empty() {
            return (0.0, 0.0);
        }
        v.sort_by(f64::total_cmp);
        (v[v.len() / 2], v[v.len() - 1])
    }
}

/// The robot as the UI knows it during a retrieval.
#[derive(Debug, Clone, Default)]
pub struct RobotTrack {
    /// Its pose as the camera tracks it (None while unseen).
    pub tracked: Option<crate::robot::drive::Pose>,
    /// The tracked positions so far (at most [`RobotTrack::MAX_TRAIL`]).
    pub trail: Vec<CourtPoint>,
    /// The path it follows.
    pub path: Vec<CourtPoint>,
}

impl RobotTrack {
    /// Most trail points kept (the oldest go first).
    pub const MAX_TRAIL: usize = 4000;

    fn update(&mut self, tracked: Option<crate::robot::drive::Pose>, path: Vec<CourtPoint>) {
        self.tracked = tracked;
        if let Some(p) = tracked {
            let q = CourtPoint::new(p.x_m, p.y_m);
            if self.trail.last().is_none_or(|l| l.distance(q) > 0.01) {
                self.trail.push(q);
            }
            if self.trail.len() > Self::MAX_TRAIL {
                self.trail.drain(..self.trail.len() - Self::MAX_TRAIL);
            }
        }
        self.path = path;
    }
}

/// Live state of the planner as the UI knows it.
#[derive(Default)]
pub struct PlanView {
    /// Latest generation.
    pub latest: Option<GenerationReport>,
    /// Best and mean cost per generation, for the plot.
    pub history: Vec<[f64; 2]>,
    /// Final plan.
    pub plan: Option<Plan>,
    /// A run is in progress.
    pub running: bool,
}

/// The app.
pub struct BallboyApp {
    /// Saved settings.
    pub settings: Settings,
    /// Loaded frame.
    pub frame: Option<Frame>,
    texture: Option<egui::TextureHandle>,
    /// Planner state.
    pub plan: PlanView,
    /// Last message for the status bar (errors in words).
    pub status: String,
    planner: Option<PlannerWorker>,
    vision: Option<VisionWorker>,
    frame_id: u64,
    /// Latest analysis of the current frame (lines, families, vanishing points, calibration).
    pub analysis: Option<Arc<Analysis>>,
    mask_texture: Option<egui::TextureHandle>,
    view: view::ViewState,
    /// The live source, when one is open.
    grabber: Option<crate::source::FrameGrabber>,
    live_number: u64,
    live_texture: Option<egui::TextureHandle>,
    live_count: (std::time::Instant, u64, f64),
    robot: Option<robot_worker::RobotWorker>,
    /// What the robot panel shows (brick, phase, pose).
    pub robot_status: String,
    /// Wheel powers read back after the last STOP (None before any).
    pub motors_after_stop: Option<[i32; 2]>,
    robot_frames: bool,
    ports: Vec<String>,
    /// The robot's pose, trail and plan during a retrieval.
    pub robot_track: RobotTrack,
    /// How long the last UI frames took.
    pub frame_times: FrameTimes,
    /// The EV3 connected on a serial port, when one is.
    pub brick_link: Option<BrickLink>,
    /// Calibration by clicking, while that mode is on.
    pub manual: Option<crate::camera::manual::ManualCalibration>,
    /// The camera was set by hand (clicked or loaded): new analyses keep it.
    pub camera_by_hand: bool,
    /// The current frame is a still grabbed from the open live source (so its calibration,
    /// ball and players hold for the live frames).
    pub live_still: bool,
    /// Start retrieval drives the connected EV3 (on live frames) instead of the simulated one.
    pub drive_ev3: bool,
    /// Reprojection rms of the camera set by hand (the last fit to the clicks, or the loaded
    /// file's), pixels.
    hand_rms_px: Option<f64>,
}

const SETTINGS_KEY: &str = "ballboy-settings";

impl BallboyApp {
    /// Build the app, restoring settings and showing `frame` (or the demo court).
    pub fn new(cc: &eframe::CreationContext<'_>, frame: Option<Frame>) -> Self {
        let settings = cc
            .storage
            .and_then(|s| eframe::get_value(s, SETTINGS_KEY))
            .unwrap_or_default();
        let ctx = cc.egui_ctx.clone();
        let planner = PlannerWorker::spawn(Arc::new(move || ctx.request_repaint()));
        let ctx = cc.egui_ctx.clone();
        let vision = VisionWorker::spawn(Arc::new(move || ctx.request_repaint()));
        let mut app = Self {
            settings,
            frame: None,
            texture: None,
            plan: PlanView::default(),
            status: String::new(),
            planner: None,
            vision: None,
            frame_id: 0,
            analysis: None,
            mask_texture: None,
            view: view::ViewState::default(),
            grabber: None,
            live_number: 0,
            live_texture: None,
            live_count: (std::time::Instant::now(), 0, 0.0),
            robot: None,
            robot_status: "simulated EV3 (pty), not started".into(),
            motors_after_stop: None,
            robot_frames: false,
            ports: list_ports(),
            manual: None,
            camera_by_hand: false,
            live_still: false,
            drive_ev3: false,
            hand_rms_px: None,
            robot_track: RobotTrack::default(),
            frame_times: FrameTimes::default(),
            brick_link: None,
        };
        let ctx = cc.egui_ctx.clone();
        match robot_worker::RobotWorker::spawn(Arc::new(move || ctx.request_repaint())) {
            Ok(r) => app.robot = Some(r),
            Err(e) => app.status = format!("cannot start the robot thread: {e}"),
        }
        match planner {
            Ok(p) => app.planner = Some(p),
            Err(e) => app.status = format!("cannot start the planner thread: {e}"),
        }
        match vision {
            Ok(v) => app.vision = Some(v),
            Err(e) => app.status = format!("cannot start the vision thread: {e}"),
        }
        let loaded = match frame {
            Some(f) => Ok(f),
            None => Frame::demo(),
        };
        match loaded {
            Ok(f) => app.set_frame(f),
            Err(e) => app.status = e,
        }
        app
    }

    fn set_frame(&mut self, f: Frame) {
        self.status = match (&f.truth, &f.camera) {
            (Some(t), _) => format!(
                "{}: {}×{}, camera known from its truth file ({} balls, {} players)",
                f.name,
                t.width,
                t.height,
                t.balls.len(),
                t.players.len()
            ),
            (None, _) => format!("{}: {}×{}", f.name, f.rgb.width(), f.rgb.height()),
        };
        self.texture = None;
        self.mask_texture = None;
        self.manual = None;
        self.camera_by_hand = false;
        self.live_still = false;
        self.hand_rms_px = None;
        self.analysis = None;
        self.plan = PlanView::default();
        self.frame = Some(f);
        self.reanalyze_with(None);
        if self.vision.is_some() {
            self.status.push_str("; calibrating…");
        }
    }

    fn drain_vision(&mut self) {
        let Some(v) = &self.vision else { return };
        while let Ok(VisionEvent::FrameAnalyzed {
            id,
            analysis,
            balls,
            players,
            elapsed_ms,
        }) = v.rx.try_recv()
        {
            if id != self.frame_id {
                continue;
            }
            match &analysis.calibration {
                Ok(_) if self.camera_by_hand => {
                    self.status = format!(
                        "analysed in {elapsed_ms:.0} ms; detections placed with the camera set by hand"
                    );
                }
                Err(_) if self.camera_by_hand => {
                    self.status = format!(
                        "analysed in {elapsed_ms:.0} ms (no court found automatically); detections placed with the camera set by hand"
                    );
                }
                Ok(cal) => {
                    let p = cal.camera.position_m;
                    self.status = format!(
                        "calibrated in {elapsed_ms:.0} ms from {} court lines: camera at ({:.2}, {:.2}, {:.2}) m, focal {:.0} px, rms {:.2} px",
                        cal.lines_used, p[0], p[1], p[2], cal.camera.focal_px, cal.reprojection_rms_px
                    );
                    if let Some(f) = &mut self.frame {
                        f.camera = Some(cal.camera);
                    }
                }
                Err(e) => self.status = format!("no court found: {e}"),
            }
            if let Some(f) = &mut self.frame {
                if let Some(b) = balls.first() {
                    self.status.push_str(&format!(
                        "; ball at ({:.1}, {:.1}) px{}",
                        b.pixel[0],
                        b.pixel[1],
                        b.court_m.map_or(String::new(), |g| format!(
                            " = ({:.2}, {:.2}) m",
                            g[0], g[1]
                        ))
                    ));
                }
                self.status
                    .push_str(&format!("; {} player(s)", players.len()));
                f.detected_balls = Some(balls);
                f.detected_players = Some(players);
            }
            self.mask_texture = None;
            self.analysis = Some(analysis);
        }
    }

    /// The planning problem for the current frame.
    pub fn problem(&self) -> Option<Problem> {
        let f = self.frame.as_ref()?;
        let goal = *f.balls().first()?;
        Some(Problem {
            start: CourtPoint::new(self.settings.start_m[0], self.settings.start_m[1]),
            goal,
            players: f.players(),
            radius_m: self.settings.radius_m,
            obstacles: Vec::new(),
        })
    }

    /// Start planning (the "Plan path" button).
    pub fn start_plan(&mut self) {
        let Some(problem) = self.problem() else {
            self.status = "nothing to plan: no ball on the court".into();
            return;
        };
        if let Err(e) = problem.validate() {
            self.status = format!("cannot plan: {e}");
            return;
        }
        let Some(w) = &self.planner else {
            self.status = "the planner thread is not running".into();
            return;
        };
        self.plan = PlanView {
            running: true,
            ..PlanView::default()
        };
        w.send(PlanCmd::Start {
            problem,
            cfg: self.settings.ga,
            pace_ms: self.settings.pace_ms,
        });
        self.status = "planning…".into();
    }

    /// STOP: cancel everything in progress, at once.
    pub fn stop(&mut self) {
        // The robot first: its flag is read on the robot thread's next frame.
        if let Some(r) = &self.robot {
            if r.running() {
                r.stop();
                self.status = "STOP: stopping the wheels…".into();
            }
            if self.brick_link.is_some() {
                r.send(robot_worker::RobotCmd::StopMotors);
                self.status = "STOP: stopping the EV3's motors…".into();
            }
        }
        if let Some(w) = &self.planner {
            w.cancel();
        }
        if self.plan.running {
            self.status = "stopped".into();
        }
    }

    fn drain_events(&mut self) {
        let Some(w) = &self.planner else { return };
        while let Ok(ev) = w.rx.try_recv() {
            match ev {
                PlanEvent::GenerationDone(r) => {
                    self.plan.history.push([r.best_cost, r.mean_cost]);
                    self.plan.latest = Some(r);
                }
                PlanEvent::PlanFinished(Ok(p)) => {
                    self.status = format!(
                        "plan: {:.2} m (GA best {:.2} m), optimum {:.2} m, ratio {:.4}, closest approach {:.2} m",
                        p.length_m, p.ga_length_m, p.optimal_length_m, p.ratio, p.min_clearance_m
                    );
                    self.plan.plan = Some(p);
                    self.plan.running = false;
                }
                PlanEvent::PlanFinished(Err(e)) => {
                    self.status = format!("planning failed: {e}");
                    self.plan.running = false;
                }
                PlanEvent::Cancelled => {
                    self.status = "planning stopped".into();
                    self.plan.running = false;
                }
            }
        }
    }

    /// Start a retrieval: with the connected EV3 on live frames when that is chosen, else with
    /// the simulated EV3 on the current scene (it needs the scene's truth: the demo court, or an
    /// image rendered with `--robot --truth`).
    pub fn start_retrieval(&mut self) {
        let Some(r) = &self.robot else { return };
        if r.running() {
            self.status = "a retrieval is already running".into();
            return;
        }
        if self.drive_ev3 {
            return self.start_live_retrieval();
        }
        let scene = self
            .frame
            .as_ref()
            .and_then(|f| f.truth.as_ref())
            .map(crate::sim::Scene::from_truth)
            .filter(|s| s.robot.is_some() && !s.balls.is_empty());
        match scene {
            Some(scene) => {
                self.robot_track = RobotTrack::default();
                r.send(robot_worker::RobotCmd::Start {
                    scene: Box::new(scene),
                    seed: self.settings.ga.seed,
                    speed: 2.0,
                    follower: self.settings.follower,
                });
                self.motors_after_stop = None;
                self.status = "retrieval started (simulated EV3 over a pty, 2× real time)".into();
            }
            None => {
                self.status = "a retrieval needs a scene with the robot in it (the demo court, or an image rendered with --robot --truth)".into();
            }
        }
    }

    /// Start a retrieval with the connected EV3, tracked in the live source's frames. The
    /// current frame must be a still grabbed from that source, calibrated and with a ball found
    /// on it, so that what the robot will do has been seen first; its players are kept out of.
    pub fn start_live_retrieval(&mut self) {
        let why_not = if self.brick_link.is_none() {
            Some("connect the EV3 first (or choose the simulated EV3)")
        } else if self.grabber.is_none() {
            Some("a retrieval with the EV3 needs a live source that sees the court: open it")
        } else if !self.live_still {
            Some("grab a still from the live source first: it calibrates the camera and finds the ball and the players")
        } else {
            None
        };
        if let Some(w) = why_not {
            self.status = w.into();
            return;
        }
        let (Some(r), Some(g), Some(f)) = (&self.robot, &self.grabber, &self.frame) else {
            return;
        };
        let Some(camera) = f.camera else {
            self.status = "no calibration on the still: click to calibrate, or grab another".into();
            return;
        };
        let Some(ball) = f.balls().first().copied() else {
            self.status = "no ball on the court in the still".into();
            return;
        };
        self.robot_track = RobotTrack::default();
        r.send(robot_worker::RobotCmd::StartLive {
            frames: Box::new(g.follow(
                self.settings.source_spec.trim(),
                std::time::Duration::from_millis(500),
            )),
            camera: Some(camera),
            ball_m: Some(ball),
            players_m: f.players(),
            follower: self.settings.follower,
        });
        self.motors_after_stop = None;
        self.status = format!(
            "retrieval started with the EV3 (ball at ({:.2}, {:.2}) m)",
            ball.x, ball.y
        );
    }

    /// Upload a frame from the live source or the robot thread into the live texture.
    fn show_live(&mut self, ctx: &egui::Context, frame: &image::RgbImage) {
        let img = egui::ColorImage::from_rgb(
            [frame.width() as usize, frame.height() as usize],
            frame.as_raw(),
        );
        match &mut self.live_texture {
            Some(t) => t.set(img, egui::TextureOptions::LINEAR),
            None => {
                self.live_texture =
                    Some(ctx.load_texture("live", img, egui::TextureOptions::LINEAR));
            }
        }
    }

    fn drain_robot(&mut self, ctx: &egui::Context) {
        let Some(r) = &self.robot else { return };
        let events: Vec<robot_worker::RobotEvent> = r.rx.try_iter().collect();
        for e in events {
            match e {
                robot_worker::RobotEvent::Connected(p) => {
                    self.robot_status = format!("simulated EV3 connected on {p}");
                }
                robot_worker::RobotEvent::Frame {
                    t_s,
                    image,
                    pose,
                    tracked,
                    phase,
                    path,
                } => {
                    self.robot_track.update(tracked, path);
                    self.robot_status = format!(
                        "t {t_s:.1} s · {phase}{}{}",
                        pose.map_or(String::new(), |p| format!(
                            " · robot ({:.2}, {:.2}) m",
                            p.x_m, p.y_m
                        )),
                        tracked.map_or(" · not tracked".into(), |p| format!(
                            " · tracked ({:.2}, {:.2})",
                            p.x_m, p.y_m
                        ))
                    );
                    self.show_live(ctx, &image);
                    self.robot_frames = true;
                }
                robot_worker::RobotEvent::Stopped { motors } => {
                    self.motors_after_stop = Some(motors);
                    self.status =
                        format!("STOP: wheel motors off (B {}, C {})", motors[0], motors[1]);
                }
                robot_worker::RobotEvent::Finished(rep) => {
                    self.robot_status = match &rep.failure {
                        Some(f) => format!("retrieval ended: {f}"),
                        None => format!(
                            "ball delivered in {:.1} s (pickup error {:.1} cm, {} commands)",
                            rep.duration_s,
                            rep.pickup_error_m.unwrap_or(0.0) * 100.0,
                            rep.commands_sent
                        ),
                    };
                }
                robot_worker::RobotEvent::LiveFinished(rep) => {
                    self.robot_status = match &rep.failure {
                        Some(f) => format!("retrieval with the EV3 ended: {f}"),
                        None => format!(
                            "ball delivered in {:.1} s ({} frames, {} commands)",
                            rep.duration_s, rep.frames, rep.commands_sent
                        ),
                    };
                }
                robot_worker::RobotEvent::Error(e) => {
                    self.robot_status = format!("robot: {e}");
                    self.status = self.robot_status.clone();
                }
                robot_worker::RobotEvent::BrickConnected { port, battery } => {
                    self.status = format!("EV3 connected on {port}");
                    self.brick_link = Some(BrickLink {
                        port,
                        battery: Some(battery),
                    });
                }
                robot_worker::RobotEvent::BrickBattery(b) => {
                    if let Some(l) = &mut self.brick_link {
                        l.battery = Some(b);
                    }
                }
                robot_worker::RobotEvent::BrickStopped(r) => {
                    self.status = match r {
                        Ok(()) => "STOP: EV3 motors stopped".into(),
                        Err(e) => format!("STOP: the EV3 did not take the stop: {e}"),
                    };
                }
                robot_worker::RobotEvent::BrickDisconnected { port, reason } => {
                    self.status = format!("EV3 on {port}: {reason}");
                    self.brick_link = None;
                    self.drive_ev3 = false;
                }
            }
        }
    }

    fn robot_ui(&mut self, ui: &mut egui::Ui) {
        ui.label("Robot");
        ui.horizontal(|ui| {
            ui.label(format!(
                "serial ports: {}",
                if self.ports.is_empty() {
                    "none".to_string()
                } else {
                    self.ports.join(", ")
                }
            ));
            if ui
                .small_button("Rescan")
                .on_hover_text("list the serial ports again")
                .clicked()
            {
                self.ports = list_ports();
            }
        });
        ui.horizontal(|ui| {
            egui::ComboBox::from_label("EV3 port")
                .selected_text("listed")
                .show_ui(ui, |ui| {
                    for p in &self.ports {
                        ui.selectable_value(&mut self.settings.brick_port, p.clone(), p);
                    }
                });
            ui.add(
                egui::TextEdit::singleline(&mut self.settings.brick_port)
                    .desired_width(120.0)
                    .hint_text("/dev/rfcomm0"),
            );
        });
        ui.horizontal(|ui| {
            let connected = self.brick_link.is_some();
            if ui
                .add_enabled(!connected, egui::Button::new("Connect EV3"))
                .clicked()
            {
                self.connect_brick();
            }
            if ui
                .add_enabled(connected, egui::Button::new("Disconnect"))
                .clicked()
            {
                if let Some(r) = &self.robot {
                    r.send(robot_worker::RobotCmd::Disconnect);
                }
            }
            if ui
                .add_enabled(connected, egui::Button::new("Test motors"))
                .on_hover_text("both wheels at power 30 for half a second")
                .clicked()
            {
                if let Some(r) = &self.robot {
                    r.send(robot_worker::RobotCmd::TestDrive { power: 30, ms: 500 });
                }
            }
        });
        ui.label(match &self.brick_link {
            Some(l) => format!(
                "EV3 on {}{}",
                l.port,
                l.battery.map_or(String::new(), |b| format!(
                    " · battery {:.2} V ({} %)",
                    b.volts, b.percent
                ))
            ),
            None => "EV3: not connected".into(),
        });
        let running = self
            .robot
            .as_ref()
            .is_some_and(robot_worker::RobotWorker::running);
        ui.horizontal(|ui| {
            ui.label("Drive:");
            ui.radio_value(&mut self.drive_ev3, false, "simulated EV3");
            ui.add_enabled_ui(self.brick_link.is_some(), |ui| {
                ui.radio_value(&mut self.drive_ev3, true, "connected EV3")
                    .on_hover_text("on the live source's frames, from a grabbed still");
            });
        });
        let shutter =
            ui.input(|i| i.key_pressed(egui::Key::AudioVolumeUp)) && self.grabber.is_none();
        if ui
            .add_enabled(!running, egui::Button::new("Start retrieval"))
            .clicked()
            || (shutter && !running)
        {
            self.start_retrieval();
        }
        ui.label(&self.robot_status);
    }

    /// Connect to the EV3 on the port in the settings (on the robot thread).
    pub fn connect_brick(&mut self) {
        let port = self.settings.brick_port.trim().to_string();
        if port.is_empty() {
            self.status = "give the EV3's serial port (e.g. /dev/rfcomm0)".into();
            return;
        }
        match &self.robot {
            Some(r) => {
                r.send(robot_worker::RobotCmd::Connect { port: port.clone() });
                self.status = format!("connecting to the EV3 on {port}…");
            }
            None => self.status = "the robot thread is not running".into(),
        }
    }

    /// Open the live source named in the settings (on the `source` thread).
    pub fn open_source(&mut self, ctx: &egui::Context) {
        match crate::source::SourceSpec::parse(self.settings.source_spec.trim()) {
            Ok(spec) => {
                let c = ctx.clone();
                self.grabber = Some(crate::source::FrameGrabber::spawn(spec, move || {
                    c.request_repaint();
                }));
                self.live_number = 0;
                self.status = format!("opening {}…", self.settings.source_spec.trim());
            }
            Err(e) => self.status = e.to_string(),
        }
    }

    /// The robot is driving (a retrieval runs).
    pub fn retrieval_running(&self) -> bool {
        self.robot
            .as_ref()
            .is_some_and(robot_worker::RobotWorker::running)
    }

    /// Take the live source's newest frame as the still to calibrate and analyse.
    pub fn grab_still(&mut self) {
        let Some(g) = &self.grabber else {
            self.status = "no live source open".into();
            return;
        };
        match g.latest() {
            Some(l) => {
                let f = Frame {
                    name: format!("{} (frame {})", self.settings.source_spec.trim(), l.number),
                    rgb: l.frame,
                    camera: None,
                    truth: None,
                    detected_balls: None,
                    detected_players: None,
                };
                self.set_frame(f);
                self.live_still = true;
            }
            None => self.status = "the source has sent no frame yet".into(),
        }
    }

    /// Source events into the status bar; the newest live frame into the live texture.
    fn drain_source(&mut self, ctx: &egui::Context) {
        let Some(g) = &self.grabber else { return };
        for e in g.events() {
            self.status = match e {
                crate::source::SourceEvent::Opened(d) => format!("live: {d}"),
                crate::source::SourceEvent::Error(w) => format!("live source: {w}"),
                crate::source::SourceEvent::Finished(w) => format!("live source stopped: {w}"),
            };
        }
        if let Some(l) = g.latest() {
            if l.number != self.live_number {
                self.live_number = l.number;
                let (t0, n0, _) = self.live_count;
                let dt = t0.elapsed().as_secs_f64();
                if dt >= 1.0 {
                    self.live_count = (
                        std::time::Instant::now(),
                        l.number,
                        (l.number - n0) as f64 / dt,
                    );
                }
                if self.settings.live_view {
                    self.show_live(ctx, &l.frame);
                }
            }
        }
    }

    fn source_ui(&mut self, ui: &mut egui::Ui) {
        ui.label("Live source");
        ui.add(
            egui::TextEdit::singleline(&mut self.settings.source_spec)
                .hint_text("http://phone:8080/video · webcam:0 · folder/"),
        );
        ui.horizontal(|ui| {
            if self.grabber.is_none() {
                if ui.button("Open source").clicked() {
                    self.open_source(ui.ctx());
                }
            } else if ui.button("Close source").clicked() {
                self.grabber = None;
                self.live_still = false;
                self.live_texture = None;
                self.status = "live source closed".into();
            }
            let shutter = ui.input(|i| i.key_pressed(egui::Key::AudioVolumeUp));
            if ui
                .add_enabled(self.grabber.is_some(), egui::Button::new("Grab still"))
                .clicked()
                || (shutter && self.grabber.is_some())
            {
                self.grab_still();
            }
        });
        if self.grabber.is_some() {
            ui.checkbox(&mut self.settings.live_view, "Show live frames");
            ui.label(format!(
                "frame {} · {:.1} fps",
                self.live_number, self.live_count.2
            ));
        }
    }

    /// Re-run detection on the current frame, placing it with `camera`.
    fn reanalyze_with(&mut self, camera: Option<crate::camera::Camera>) {
        let (Some(f), Some(v)) = (&self.frame, &self.vision) else {
            return;
        };
        self.frame_id += 1;
        v.send(VisionCmd::Analyze {
            id: self.frame_id,
            image: Arc::clone(&f.rgb),
            opts: self.settings.vision,
            ball: self.settings.ball,
            camera,
        });
    }

    /// Turn calibration by clicking on (fresh clicks) or off (keeping the fitted camera).
    pub fn toggle_manual(&mut self) {
        if self.manual.take().is_none() {
            self.manual = Some(crate::camera::manual::ManualCalibration::default());
            self.status = self.manual_prompt();
        } else if self.camera_by_hand {
            let cam = self.frame.as_ref().and_then(|f| f.camera);
            self.reanalyze_with(cam);
        }
    }

    /// What to click next, in words.
    pub fn manual_prompt(&self) -> String {
        let Some(m) = &self.manual else {
            return String::new();
        };
        let (done, all) = m.progress();
        match m.next() {
            Some(k) => format!(
                "click: {} ({} of {all}; Skip when it is out of view)",
                crate::camera::manual::describe(k.name),
                done + 1
            ),
            None => "every keypoint clicked or skipped: Done keeps the fit".into(),
        }
    }

    /// Re-fit the camera to the clicks (called after every click, skip, undo and drag).
    pub fn manual_refit(&mut self) {
        let prompt = self.manual_prompt();
        let (Some(m), Some(f)) = (&self.manual, &mut self.frame) else {
            return;
        };
        match m.fit(f.rgb.width(), f.rgb.height()) {
            Ok(fit) => {
                f.camera = Some(fit.camera);
                self.camera_by_hand = true;
                self.hand_rms_px = Some(fit.rms_px);
                let p = fit.camera.position_m;
                self.status = format!(
                    "fitted to {} clicks: camera at ({:.2}, {:.2}, {:.2}) m, focal {:.0} px, rms {:.2} px; {prompt}",
                    m.points.len(), p[0], p[1], p[2], fit.camera.focal_px, fit.rms_px
                );
            }
            Err(e) => self.status = format!("{e}; {prompt}"),
        }
    }

    /// The next keypoint is at this image pixel.
    pub fn manual_click(&mut self, pixel: [f64; 2]) {
        if let Some(m) = &mut self.manual {
            m.click(pixel);
        }
        self.manual_refit();
    }

    /// Save the current camera as `{"calibration": …}`, the shape `ballboy analyze --json`
    /// writes and `ballboy map --calibration` reads.
    ///
    /// # Errors
    /// No camera yet, or the file cannot be written.
    pub fn save_calibration(&self, path: &std::path::Path) -> Result<(), String> {
        let cam = self
            .frame
            .as_ref()
            .and_then(|f| f.camera)
            .ok_or("no calibration to save yet")?;
        let rms = if self.camera_by_hand {
            self.hand_rms_px
        } else {
            self.analysis
                .as_ref()
                .and_then(|a| a.calibration.as_ref().ok())
                .map(|c| c.reprojection_rms_px)
        }
        .unwrap_or(0.0);
        let v = serde_json::json!({ "calibration": crate::cli::analyze_cmd::calibration_value(&cam, cam.image_from_court().rows(), rms, 0) });
        let text = serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?;
        std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
    }

    /// Load a calibration written by [`Self::save_calibration`] or `ballboy analyze --json`;
    /// it must be for an image of the current frame's size.
    ///
    /// # Errors
    /// Unreadable file, no calibration in it, or another image size.
    pub fn load_calibration(&mut self, path: &std::path::Path) -> Result<(), String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let cal = crate::cli::analyze_cmd::calibration_from_json(&text)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let cam = cal.camera();
        let f = self.frame.as_mut().ok_or("open an image first")?;
        if (cam.width, cam.height) != (f.rgb.width(), f.rgb.height()) {
            return Err(format!(
                "{} is for a {}×{} image, this one is {}×{}",
                path.display(),
                cam.width,
                cam.height,
                f.rgb.width(),
                f.rgb.height()
            ));
        }
        f.camera = Some(cam);
        self.camera_by_hand = true;
        self.hand_rms_px = Some(cal.reprojection_rms_px);
        self.manual = None;
        self.reanalyze_with(Some(cam));
        let p = cam.position_m;
        self.status = format!(
            "calibration loaded from {}: camera at ({:.2}, {:.2}, {:.2}) m",
            path.display(),
            p[0],
            p[1],
            p[2]
        );
        Ok(())
    }

    fn calibration_ui(&mut self, ui: &mut egui::Ui) {
        ui.label("Calibration");
        ui.horizontal(|ui| {
            let label = if self.manual.is_some() {
                "Done clicking"
            } else {
                "Click to calibrate"
            };
            if ui.button(label).clicked() {
                self.toggle_manual();
            }
            if ui.button("Save…").clicked() {
                if let Some(p) = rfd::FileDialog::new()
                    .add_filter("json", &["json"])
                    .set_file_name("calibration.json")
                    .save_file()
                {
                    self.status = match self.save_calibration(&p) {
                        Ok(()) => format!("calibration saved to {}", p.display()),
                        Err(e) => e,
                    };
                }
            }
            if ui.button("Load…").clicked() {
                if let Some(p) = rfd::FileDialog::new()
                    .add_filter("json", &["json"])
                    .pick_file()
                {
                    if let Err(e) = self.load_calibration(&p) {
                        self.status = e;
                    }
                }
            }
        });
        let Some(m) = &self.manual else { return };
        let next = m.next();
        let (done, all) = m.progress();
        ui.label(match next {
            Some(k) => format!(
                "Click: {} ({}/{all})",
                crate::camera::manual::describe(k.name),
                done + 1
            ),
            None => "All keypoints done".into(),
        });
        view::keypoint_diagram_ui(ui, next.map(|k| k.court_m), &m.points);
        ui.horizontal(|ui| {
            if ui.button("Skip").clicked() {
                if let Some(m) = &mut self.manual {
                    m.skip();
                }
                self.manual_refit();
            }
            if ui.button("Undo").clicked() {
                if let Some(m) = &mut self.manual {
                    m.undo();
                }
                self.manual_refit();
            }
        });
        ui.label("Drag a clicked point to move it.");
    }

    /// HSV, Hough, ball and PID parameters; vision changes re-analyse the frame at once.
    fn parameters_ui(&mut self, ui: &mut egui::Ui) {
        let before = (self.settings.vision, self.settings.ball);
        egui::CollapsingHeader::new("Vision parameters").show(ui, |ui| {
            let m = &mut self.settings.vision.mask;
            ui.label("White-line mask (HSV, paper: S < 0.55, V > 0.78)");
            ui.add(egui::Slider::new(&mut m.s_max, 0.05..=1.0).text("S max"));
            ui.add(egui::Slider::new(&mut m.v_min, 0.3..=1.0).text("V min"));
            ui.add(egui::Slider::new(&mut m.contrast_min, 0.0..=0.3).text("contrast"));
            let l = &mut self.settings.vision.lines;
            ui.label("Hough lines");
            ui.add(egui::Slider::new(&mut l.theta_step_deg, 0.1..=2.0).text("θ step °"));
            ui.add(
                egui::Slider::new(&mut l.min_points_frac, 0.005..=0.1)
                    .text("min points (× diagonal)"),
            );
            ui.add(egui::Slider::new(&mut l.inlier_px, 0.5..=6.0).text("inlier px"));
            let b = &mut self.settings.ball;
            ui.label("Ball (HSV, paper: H 0.16–0.20, S > 0.85, V > 0.7)");
            ui.add(egui::Slider::new(&mut b.hue[0], 0.0..=0.5).text("H from"));
            ui.add(egui::Slider::new(&mut b.hue[1], 0.0..=0.5).text("H to"));
            ui.add(egui::Slider::new(&mut b.s_min, 0.0..=1.0).text("S min"));
            ui.add(egui::Slider::new(&mut b.v_min, 0.0..=1.0).text("V min"));
            if ui.button("Paper defaults").clicked() {
                self.settings.vision = CalibrationOptions::default();
                self.settings.ball = crate::vision::ball::BallOptions::default();
            }
        });
        if (self.settings.vision, self.settings.ball) != before {
            // Show the mask the new thresholds give.
            self.settings.show_mask |= self.settings.vision.mask != before.0.mask;
            let cam = if self.camera_by_hand {
                self.frame.as_ref().and_then(|f| f.camera)
            } else {
                None
            };
            self.reanalyze_with(cam);
            self.status = "re-analysing with the new parameters…".into();
        }
        egui::CollapsingHeader::new("PID follower").show(ui, |ui| {
            let f = &mut self.settings.follower;
            ui.add(egui::Slider::new(&mut f.kp, 0.0..=200.0).text("Kp (power/rad)"));
            ui.add(egui::Slider::new(&mut f.ki, 0.0..=20.0).text("Ki"));
            ui.add(egui::Slider::new(&mut f.kd, 0.0..=40.0).text("Kd"));
            ui.add(egui::Slider::new(&mut f.cruise_power, 10.0..=100.0).text("cruise power"));
            ui.label("Used by the next retrieval.");
            if ui.button("Defaults").clicked() {
                *f = crate::robot::drive::FollowerConfig::default();
            }
        });
    }

    fn controls_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("ballboy");
        if ui.button("Open image…").clicked() {
            if let Some(p) = rfd::FileDialog::new()
                .add_filter("images", &["png", "jpg", "jpeg"])
                .pick_file()
            {
                match Frame::open(&p) {
                    Ok(f) => self.set_frame(f),
                    Err(e) => self.status = e,
                }
            } else {
                self.status = "no file chosen (or no file dialog on this desktop: pass a path on the command line or drop a file)".into();
            }
        }
        if ui.button("Demo court").clicked() {
            match Frame::demo() {
                Ok(f) => self.set_frame(f),
                Err(e) => self.status = e,
            }
        }
        ui.separator();
        self.calibration_ui(ui);
        ui.separator();
        self.source_ui(ui);
        ui.separator();
        self.robot_ui(ui);
        ui.separator();
        ui.label("Overlays");
        ui.checkbox(&mut self.settings.show_mask, "White-line mask");
        ui.checkbox(&mut self.settings.show_lines, "Detected lines");
        ui.checkbox(
            &mut self.settings.show_vanishing,
            "Vanishing points, horizon",
        );
        ui.checkbox(&mut self.settings.show_court_model, "Court model");
        ui.checkbox(&mut self.settings.show_keypoints, "Keypoints");
        ui.checkbox(&mut self.settings.show_population, "GA population");
        ui.checkbox(&mut self.settings.show_optimum, "Exact optimum");
        ui.separator();
        ui.label("Planner (paper's GA)");
        egui::ComboBox::from_label("Mode")
            .selected_text(match self.settings.ga.mode {
                Mode::Paper => "paper",
                Mode::Improved => "improved",
            })
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut self.settings.ga.mode, Mode::Paper, "paper");
                ui.selectable_value(&mut self.settings.ga.mode, Mode::Improved, "improved");
            });
        ui.add(egui::Slider::new(&mut self.settings.ga.generations, 10..=1000).text("generations"));
        ui.add(egui::Slider::new(&mut self.settings.ga.population, 4..=200).text("population"));
        ui.add(egui::Slider::new(&mut self.settings.ga.seed, 1..=1000).text("seed"));
        ui.add(egui::Slider::new(&mut self.settings.radius_m, 0.5..=4.0).text("keep-out m"));
        ui.add(egui::Slider::new(&mut self.settings.pace_ms, 0..=100).text("ms per generation"));
        ui.horizontal(|ui| {
            ui.add(
                egui::DragValue::new(&mut self.settings.start_m[0])
                    .speed(0.1)
                    .prefix("start x "),
            );
            ui.add(
                egui::DragValue::new(&mut self.settings.start_m[1])
                    .speed(0.1)
                    .prefix("y "),
            );
        });
        if ui
            .add_enabled(!self.plan.running, egui::Button::new("Plan path"))
            .clicked()
        {
            self.start_plan();
        }
        ui.separator();
        if let Some(r) = &self.plan.latest {
            ui.label(format!("Generation {} / {}", r.generation, r.generations));
            ui.label(format!(
                "best cost {:.2}, best length {:.2} m",
                r.best_cost, r.best_length_m
            ));
            if self.plan.running {
                ui.add(egui::ProgressBar::new(
                    r.generation as f32 / r.generations.max(1) as f32,
                ));
            }
        } else {
            ui.label("Generation 0");
        }
        if let Some(p) = &self.plan.plan {
            ui.label(format!(
                "Plan {:.2} m, optimum {:.2} m (ratio {:.4})",
                p.length_m, p.optimal_length_m, p.ratio
            ));
        }
        ui.separator();
        view::fitness_plot_ui(ui, &self.plan.history);
        ui.separator();
        self.parameters_ui(ui);
    }
}

impl eframe::App for BallboyApp {
    fn logic(&mut self, ctx: &egui::Context, _frame: &mut eframe::Frame) {
        self.drain_events();
        self.drain_vision();
        self.drain_source(ctx);
        self.drain_robot(ctx);
        // Enter starts a retrieval (unless a text field is being typed in).
        if ctx.input(|i| i.key_pressed(egui::Key::Enter))
            && !ctx.egui_wants_keyboard_input()
            && !self.retrieval_running()
        {
            self.start_retrieval();
        }
        let dropped: Vec<PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        });
        if let Some(p) = dropped.first() {
            match Frame::open(p) {
                Ok(f) => self.set_frame(f),
                Err(e) => self.status = e,
            }
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let t0 = std::time::Instant::now();
        self.ui_frame(ui, frame);
        self.frame_times.push(t0.elapsed().as_secs_f64() * 1e3);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, SETTINGS_KEY, &self.settings);
    }
}

impl BallboyApp {
    /// One frame of the UI (timed by `ui`).
    fn ui_frame(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        if self.texture.is_none() {
            if let Some(f) = &self.frame {
                let img = egui::ColorImage::from_rgb(
                    [f.rgb.width() as usize, f.rgb.height() as usize],
                    f.rgb.as_raw(),
                );
                self.texture = Some(ui.ctx().load_texture(
                    "frame",
                    img,
                    egui::TextureOptions::LINEAR,
                ));
            }
        }
        // The white-line mask as a translucent magenta layer, built once per analysis.
        if self.settings.show_mask && self.mask_texture.is_none() {
            if let Some(a) = &self.analysis {
                let m = &a.mask;
                let pixels: Vec<egui::Color32> = m
                    .data
                    .iter()
                    .map(|&v| {
                        if v != 0 {
                            egui::Color32::from_rgba_unmultiplied(255, 0, 200, 170)
                        } else {
                            egui::Color32::TRANSPARENT
                        }
                    })
                    .collect();
                let img = egui::ColorImage::new([m.width as usize, m.height as usize], pixels);
                self.mask_texture = Some(ui.ctx().load_texture(
                    "mask",
                    img,
                    egui::TextureOptions::NEAREST,
                ));
            }
        }
        // STOP lives in the bottom bar, always in view whatever the side panel scrolls to.
        egui::Panel::bottom("status").show(ui, |ui| {
            ui.horizontal(|ui| {
                let stop = egui::Button::new(
                    egui::RichText::new("STOP")
                        .size(28.0)
                        .strong()
                        .color(egui::Color32::WHITE),
                )
                .fill(egui::Color32::from_rgb(190, 30, 30))
                .min_size(egui::vec2(240.0, 48.0));
                if ui.add(stop).clicked() || ui.input(|i| i.key_pressed(egui::Key::Space)) {
                    self.stop();
                }
                ui.label(&self.status);
                ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                    let (median, worst) = self.frame_times.stats();
                    ui.label(format!("UI {median:.1} ms/frame (worst {worst:.1})"));
                });
            });
        });
        egui::Panel::left("controls")
            .default_size(300.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.controls_ui(ui));
            });
        egui::Panel::right("map")
            .default_size(360.0)
            .show(ui, |ui| {
                ui.label("Court map (metres, top-down)");
                view::court_map_ui(
                    ui,
                    self.frame.as_ref(),
                    &self.plan,
                    &self.robot_track,
                    &self.settings,
                );
            });
        egui::CentralPanel::default().show(ui, |ui| {
            let action = view::image_view_ui(
                ui,
                &mut self.view,
                self.manual.as_mut(),
                view::Layers {
                    frame: self.frame.as_ref(),
                    // A fixed camera: the still's overlays fit the live frames of the same size.
                    texture: self
                        .live_texture
                        .as_ref()
                        .filter(|t| {
                            ((self.settings.live_view && self.grabber.is_some())
                                || self.robot_frames)
                                && self.frame.as_ref().is_some_and(|f| {
                                    t.size() == [f.rgb.width() as usize, f.rgb.height() as usize]
                                })
                        })
                        .or(self.texture.as_ref()),
                    mask: self.mask_texture.as_ref(),
                    analysis: self.analysis.as_deref(),
                    robot: &self.robot_track,
                },
                &self.plan,
                &self.settings,
            );
            match action {
                view::ImageAction::Click(px) => self.manual_click(px),
                view::ImageAction::Moved => self.manual_refit(),
                view::ImageAction::None => {}
            }
        });
    }
}

/// Open the app window (glow renderer).
///
/// # Errors
/// No display or no GL, in one line.
pub fn run_app(path: Option<PathBuf>) -> Result<(), String> {
    // A bad path is reported before any window opens; the decoded frame is handed to the app.
    let frame = path.as_deref().map(Frame::open).transpose()?;
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Glow,
        viewport: egui::ViewportBuilder::default()
            .with_title("ballboy")
            .with_inner_size([1560.0, 900.0])
            .with_drag_and_drop(true),
        ..Default::default()
    };
    eframe::run_native(
        "ballboy",
        options,
        Box::new(move |cc| Ok(Box::new(BallboyApp::new(cc, frame)))),
    )
    .map_err(|e| format!("cannot open the window: {e}"))
}

/// Serial ports the system lists (sysfs; no libudev needed).
fn list_ports() -> Vec<String> {
    serialport::available_ports()
        .map(|v| v.into_iter().map(|p| p.port_name).collect())
        .unwrap_or_default()
}
