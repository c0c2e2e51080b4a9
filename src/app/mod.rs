//! The desktop app (egui): the court image with its overlays, the court map, and the GA
//! evolving live on the planner thread.
//!
//! Threads: the UI never blocks; the planner runs on its own named thread and talks through
//! [`workers::planner::PlanCmd`] / [`workers::planner::PlanEvent`]; STOP sets the worker's cancel flag
//! directly, bypassing the queue.

mod actions;
mod events;
mod files;
mod frame;
mod help;
mod map;
mod panels;
mod people;
mod settings;
mod state;
mod view;
pub mod workers;

pub use actions::{Command, SIM_SPEED};
pub use frame::Frame;
pub use settings::Settings;
use settings::SETTINGS_KEY;
use state::{BrickLink, FrameTimes, PlanView, RobotTrack};

use crate::calibration::{Analysis, CalibrationOptions};
use crate::camera::Camera;
use crate::court::CourtPoint;
use crate::planning::{GaConfig, GenerationReport, Mode, Plan, Problem};
use crate::sim::Truth;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use workers::planner::{PlanCmd, PlanEvent, PlannerWorker};
use workers::vision::{VisionCmd, VisionEvent, VisionWorker};

/// Width of the side panel, points.
const SIDE_PANEL_PX: f32 = 340.0;
/// Height of the cost plot's strip under the image, points.
const PLOT_STRIP_PX: f32 = 170.0;

/// The app.
pub struct BallboyApp {
    /// Saved settings.
    pub settings: Settings,
    /// What the panels asked for this frame, applied after the UI pass.
    commands: Vec<Command>,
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
    /// The court map's expected ground error (1 σ, metres, on 1 m squares), for the analysis
    /// it was computed from.
    pub ground_error: Option<(
        Arc<Analysis>,
        crate::calibration::uncertainty::GroundErrorGrid,
    )>,
    view: view::ViewState,
    /// The live source, when one is open.
    grabber: Option<crate::source::FrameGrabber>,
    live_number: u64,
    live_texture: Option<egui::TextureHandle>,
    live_count: (std::time::Instant, u64, f64),
    robot: Option<workers::robot::RobotWorker>,
    /// The people tracked on court (on the live frames, or by the robot thread during a
    /// retrieval).
    pub people: people::PeopleTrack,
    /// What the people tracker last said.
    pub people_status: String,
    /// The players the current plan keeps out of (None before a plan).
    planned_players: Option<Vec<CourtPoint>>,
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
    pub manual: Option<crate::calibration::manual::ManualCalibration>,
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
    /// A system file dialog can open on this desktop (else the path field is used at once).
    pub dialogs: bool,
    /// The in-app path field, while a path is asked for.
    pub path_prompt: Option<files::PathPrompt>,
    /// The command line's image did not open (shown above the image until dismissed).
    pub startup_error: Option<String>,
    /// The shortcuts window (F1 or ?) is open.
    pub show_help: bool,
    /// Each worker's latest state and when it came.
    pub workers_seen: state::WorkerLog,
    /// The first frame of the running simulation: wall clock and simulated time.
    sim_clock: Option<(std::time::Instant, f64)>,
    /// Simulated seconds per wall-clock second, measured during a simulated retrieval.
    pub time_factor: Option<f64>,
}

impl BallboyApp {
    /// Build the app, restoring settings and showing `frame` (or the demo court).
    pub fn new(cc: &eframe::CreationContext<'_>, frame: Option<Frame>) -> Self {
        let settings = cc
            .storage
            .and_then(|s| eframe::get_value(s, SETTINGS_KEY))
            .unwrap_or_default();
        // A focus cue that shows: the widget that has the keyboard (Tab moves it, Space or
        // Enter presses it) gets a bright outline.
        cc.egui_ctx.all_styles_mut(|s| {
            s.visuals.widgets.active.bg_stroke =
                egui::Stroke::new(2.0, egui::Color32::from_rgb(255, 200, 40));
        });
        let ctx = cc.egui_ctx.clone();
        let planner = PlannerWorker::spawn(Arc::new(move || ctx.request_repaint()));
        let ctx = cc.egui_ctx.clone();
        let vision = VisionWorker::spawn(Arc::new(move || ctx.request_repaint()));
        let mut app = Self {
            commands: Vec::new(),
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
            ground_error: None,
            view: view::ViewState::default(),
            people: people::PeopleTrack::default(),
            people_status: String::new(),
            planned_players: None,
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
            dialogs: files::system_dialogs_available(),
            path_prompt: None,
            show_help: false,
            startup_error: None,
            workers_seen: state::WorkerLog::default(),
            sim_clock: None,
            time_factor: None,
            robot_track: RobotTrack::default(),
            frame_times: FrameTimes::default(),
            brick_link: None,
        };
        let ctx = cc.egui_ctx.clone();
        match workers::robot::RobotWorker::spawn(Arc::new(move || ctx.request_repaint())) {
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

    /// Where image pixel `px` was drawn on screen in the last frame (None before the first).
    pub fn image_point_on_screen(&self, px: [f64; 2]) -> Option<egui::Pos2> {
        let (o, s) = self.view.drawn?;
        Some(egui::pos2(
            o.x + (px[0] as f32 + 0.5) * s,
            o.y + (px[1] as f32 + 0.5) * s,
        ))
    }

    /// The area of the image view in the last frame.
    pub fn image_area(&self) -> egui::Rect {
        self.view.area
    }

    /// The image asked for on the command line did not open: say so over the demo court.
    pub fn show_startup_error(&mut self, error: &str) {
        self.status = format!("{error} — showing the demo court instead");
        self.startup_error = Some(error.to_string());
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
        let screen = ui.ctx().content_rect();
        // STOP lives in the bottom bar, always in view whatever the side panel scrolls to.
        egui::Panel::bottom("status").show(ui, |ui| self.bottom_bar_ui(ui));
        // Fixed widths: opening a section never widens a panel; the image takes the rest.
        egui::Panel::left("controls")
            .resizable(false)
            .exact_size(SIDE_PANEL_PX)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.controls_ui(ui));
            });
        egui::Panel::right("map")
            .resizable(false)
            .exact_size((screen.width() * 0.2).clamp(230.0, 380.0))
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.map_panel_ui(ui));
            });
        egui::CentralPanel::default().show(ui, |ui| {
            // The cost plot is a strip under the image, always in view; it takes whatever
            // height the image, fitted to the width, leaves (at least PLOT_STRIP_PX).
            let avail = ui.available_size();
            let aspect = self.frame.as_ref().map_or(0.5625, |f| {
                f.rgb.height() as f32 / f.rgb.width().max(1) as f32
            });
            let strip = (avail.y - 34.0 - avail.x * aspect)
                .clamp(PLOT_STRIP_PX, (avail.y * 0.5).max(PLOT_STRIP_PX));
            let generations = self.settings.ga.generations;
            egui::Panel::bottom("cost-plot")
                .resizable(false)
                .exact_size(strip)
                .show(ui, |ui| map::fitness_plot_ui(ui, &self.plan, generations));
            self.image_toolbar_ui(ui);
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
                    people: &self.people,
                },
                &self.plan,
                &self.settings,
            );
            match action {
                view::ImageAction::Click(px) => self.commands.push(Command::ManualClick(px)),
                view::ImageAction::Moved => self.commands.push(Command::ManualMoved),
                view::ImageAction::Outside => {
                    self.status =
                        "that click is outside the image: click on the keypoint itself".into();
                }
                view::ImageAction::Fit => self.commands.push(Command::FitView),
                view::ImageAction::None => {}
            }
        });
        if self.show_help {
            help::shortcuts_window(ui.ctx(), &mut self.show_help);
        }
        // What the panels asked for, in the order they asked; the next frame shows the result.
        let commands = std::mem::take(&mut self.commands);
        if !commands.is_empty() {
            ui.ctx().request_repaint();
        }
        for cmd in commands {
            self.apply(cmd, ui.ctx());
        }
    }
}

impl eframe::App for BallboyApp {
    fn logic(&mut self, ctx: &egui::Context, _frame: &mut eframe::Frame) {
        // Each worker's news goes to the status bar and, with its time, to that worker's line.
        let before = self.status.clone();
        self.drain_events();
        self.workers_seen
            .note_if_changed(state::Worker::Planner, &before, &self.status);
        let before = self.status.clone();
        self.drain_vision();
        self.workers_seen
            .note_if_changed(state::Worker::Vision, &before, &self.status);
        let before = self.status.clone();
        self.drain_source(ctx);
        self.workers_seen
            .note_if_changed(state::Worker::Source, &before, &self.status);
        let before = self.robot_status.clone();
        self.drain_robot(ctx);
        self.workers_seen
            .note_if_changed(state::Worker::Robot, &before, &self.robot_status);
        self.workers_seen
            .note_if_changed(state::Worker::People, "", &self.people_status);
        self.shortcuts(ctx);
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

/// The frame to open with, from the command line's path: a bad path opens the app on the demo
/// court with the error in view (a person who double-clicked a file sees why).
pub fn startup(path: Option<&Path>) -> (Option<Frame>, Option<String>) {
    match path.map(Frame::open).transpose() {
        Ok(f) => (f, None),
        Err(e) => (None, Some(e)),
    }
}

/// Open the app window (glow renderer).
///
/// # Errors
/// No display or no GL, in one line.
pub fn run_app(path: Option<PathBuf>) -> Result<(), String> {
    let (frame, error) = startup(path.as_deref());
    let also = error
        .as_ref()
        .map_or(String::new(), |e| format!(" (and {e})"));
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Glow,
        viewport: egui::ViewportBuilder::default()
            .with_title("ballboy")
            .with_inner_size([1280.0, 720.0])
            .with_min_inner_size([1024.0, 640.0])
            .with_drag_and_drop(true),
        ..Default::default()
    };
    eframe::run_native(
        "ballboy",
        options,
        Box::new(move |cc| {
            let mut app = BallboyApp::new(cc, frame);
            if let Some(e) = error {
                // In the window for whoever double-clicked the file, and on stderr for a shell.
                eprintln!("ballboy: {e}; showing the demo court");
                app.show_startup_error(&e);
            }
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| format!("cannot open the window: {e}{also}"))
}

/// Serial ports the system lists (sysfs; no libudev needed).
fn list_ports() -> Vec<String> {
    serialport::available_ports()
        .map(|v| v.into_iter().map(|p| p.port_name).collect())
        .unwrap_or_default()
}
