//! What the app does when asked: plan, retrieve, STOP, connect, open a source, calibrate by
//! hand, save and load.

use super::*;

/// What a person asked for in a panel or on the image, collected while the UI draws and applied
/// in one place after the pass ([`BallboyApp::apply`]). STOP is not one: it acts at once.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// *Open image…*: a file dialog, then the image.
    OpenImage,
    /// *Demo court*.
    DemoCourt,
    /// *Plan path*.
    Plan,
    /// *Start retrieval* (or Enter, or the shutter key).
    StartRetrieval,
    /// *Rescan* the serial ports.
    RescanPorts,
    /// *Connect EV3* on the chosen port.
    ConnectBrick,
    /// *Disconnect* (the motors stopped first).
    DisconnectBrick,
    /// *Test motors*: both wheels at power 30 for half a second.
    TestMotors,
    /// *Open source*.
    OpenSource,
    /// *Close source*.
    CloseSource,
    /// *Grab still* (or the shutter key).
    GrabStill,
    /// *Click to calibrate* / *Done clicking*.
    ToggleManual,
    /// *Skip* the keypoint asked for.
    ManualSkip,
    /// *Redo* the last undone step (Ctrl+Shift+Z).
    ManualRedo,
    /// *Fit* the image to the view (or a double-click outside calibration).
    FitView,
    /// *Undo* the last click.
    ManualUndo,
    /// A click on the image at this pixel: the next keypoint.
    ManualClick([f64; 2]),
    /// A clicked point was dragged.
    ManualMoved,
    /// *Save…* the calibration.
    SaveCalibration,
    /// *Load…* a calibration.
    LoadCalibration,
    /// The vision parameters changed: analyse the frame again.
    Reanalyze,
}

/// The simulated retrieval's pace: simulated seconds per wall-clock second.
pub const SIM_SPEED: f64 = 2.0;

impl BallboyApp {
    /// Carry out one command.
    pub fn apply(&mut self, cmd: Command, ctx: &egui::Context) {
        match cmd {
            Command::OpenImage => self.ask_file(files::FilePurpose::OpenImage),
            Command::DemoCourt => match Frame::demo() {
                Ok(f) => self.set_frame(f),
                Err(e) => self.status = e,
            },
            Command::Plan => self.start_plan(),
            Command::StartRetrieval => self.start_retrieval(),
            Command::RescanPorts => {
                self.ports = list_ports();
                self.status = match self.ports.len() {
                    0 => "no serial ports listed (pair and bind the EV3: rfcomm bind …)".into(),
                    n => format!("{n} serial port(s): {}", self.ports.join(", ")),
                };
            }
            Command::ConnectBrick => self.connect_brick(),
            Command::DisconnectBrick => {
                if let Some(r) = &self.robot {
                    r.send(workers::robot::RobotCmd::Disconnect);
                    self.status = "disconnecting the EV3 (motors stopped first)…".into();
                }
            }
            Command::TestMotors => {
                if let Some(r) = &self.robot {
                    r.send(workers::robot::RobotCmd::TestDrive { power: 30, ms: 500 });
                    self.status = "motor test: both wheels at power 30 for 0.5 s".into();
                }
            }
            Command::OpenSource => self.open_source(ctx),
            Command::CloseSource => {
                self.grabber = None;
                self.live_still = false;
                self.live_texture = None;
                self.people.clear();
                self.people_status.clear();
                if let Some(v) = &self.vision {
                    v.send(VisionCmd::ResetTracking);
                }
                self.status = "live source closed".into();
            }
            Command::GrabStill => self.grab_still(),
            Command::ToggleManual => self.toggle_manual(),
            Command::ManualSkip | Command::ManualUndo | Command::ManualRedo => {
                let Some(m) = &mut self.manual else {
                    self.status = "not calibrating by clicking: press Click to calibrate".into();
                    return;
                };
                let did = match cmd {
                    Command::ManualSkip => {
                        m.skip();
                        true
                    }
                    Command::ManualUndo => m.undo(),
                    _ => m.redo(),
                };
                self.manual_refit();
                if !did {
                    self.status = if cmd == Command::ManualUndo {
                        "nothing to undo".into()
                    } else {
                        "nothing to redo".into()
                    };
                }
            }
            Command::ManualClick(px) => self.manual_click(px),
            Command::ManualMoved => self.manual_refit(),
            Command::SaveCalibration => self.ask_file(files::FilePurpose::SaveCalibration),
            Command::LoadCalibration => self.ask_file(files::FilePurpose::LoadCalibration),
            Command::FitView => {
                self.view = view::ViewState::default();
                self.status = "image fitted to the view".into();
            }
            Command::Reanalyze => {
                let cam = if self.camera_by_hand {
                    self.frame.as_ref().and_then(|f| f.camera)
                } else {
                    None
                };
                self.reanalyze_with(cam);
                self.status = "re-analysing with the new parameters…".into();
            }
        }
    }

    /// The planning problem for the current frame.
    pub fn problem(&self) -> Option<Problem> {
        let f = self.frame.as_ref()?;
        let goal = *f.balls().first()?;
        Some(Problem {
            start: self.plan_start().0,
            goal,
            players: self.players_now(),
            radius_m: self.settings.radius_m,
            obstacles: Vec::new(),
        })
    }

    /// The players to keep out of: the people followed on the live source when they are
    /// followed, else the still's.
    pub fn players_now(&self) -> Vec<CourtPoint> {
        if self.grabber.is_some() && self.people.updates > 0 {
            self.people
                .people
                .iter()
                .map(|p| CourtPoint::new(p.feet_court_m[0], p.feet_court_m[1]))
                .collect()
        } else {
            self.frame.as_ref().map_or_else(Vec::new, Frame::players)
        }
    }

    /// Start planning (the "Plan path" button).
    pub fn start_plan(&mut self) {
        let Some(problem) = self.problem() else {
            self.status = "nothing to plan: no ball on the court".into();
            return;
        };
        // Remembered even when the problem is refused, so that only a new move plans again.
        self.planned_players = Some(problem.players.clone());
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

    /// STOP: cancel everything in progress, at once, and say what was stopped (or that
    /// nothing ran).
    pub fn stop(&mut self) {
        let mut stopped = Vec::new();
        // The robot first: its flag is read on the robot thread's next frame.
        if let Some(r) = &self.robot {
            if r.running() {
                r.stop();
                stopped.push("the retrieval (stopping the wheels…)");
            }
            if self.brick_link.is_some() {
                r.send(workers::robot::RobotCmd::StopMotors);
                stopped.push("the EV3's motors");
            }
        }
        if let Some(w) = &self.planner {
            w.cancel();
        }
        if self.plan.running {
            stopped.push("the planner");
        }
        self.status = if stopped.is_empty() {
            "STOP: nothing was running".into()
        } else {
            format!("STOP: stopped {}", stopped.join(", "))
        };
    }

    /// A retrieval plans its own path from where the robot is: the GA's old paths go, and the
    /// measured time factor starts again.
    fn clear_for_retrieval(&mut self) {
        if let Some(w) = &self.planner {
            w.cancel();
        }
        self.plan = PlanView::default();
        self.sim_clock = None;
        self.time_factor = None;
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
                self.people.clear();
                r.send(workers::robot::RobotCmd::Start {
                    scene: Box::new(scene),
                    seed: self.settings.ga.seed,
                    speed: SIM_SPEED,
                    follower: self.settings.follower,
                });
                self.motors_after_stop = None;
                self.clear_for_retrieval();
                self.status = format!(
                    "retrieval started (simulated EV3 over a pty, paced at {SIM_SPEED}× real time)"
                );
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
        let Some(f) = &self.frame else {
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
        self.people.clear();
        self.clear_for_retrieval();
        let (Some(r), Some(g)) = (&self.robot, &self.grabber) else {
            return;
        };
        r.send(workers::robot::RobotCmd::StartLive {
            frames: Box::new(g.follow(
                self.settings.source_spec.trim(),
                std::time::Duration::from_millis(500),
            )),
            camera: Some(camera),
            ball_m: Some(ball),
            follower: self.settings.follower,
        });
        self.motors_after_stop = None;
        self.status = format!(
            "retrieval started with the EV3 (ball at ({:.2}, {:.2}) m)",
            ball.x, ball.y
        );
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
                r.send(workers::robot::RobotCmd::Connect { port: port.clone() });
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
            .is_some_and(workers::robot::RobotWorker::running)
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

    /// Re-run detection on the current frame, placing it with `camera`.
    pub(crate) fn reanalyze_with(&mut self, camera: Option<crate::camera::Camera>) {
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
            self.manual = Some(crate::calibration::manual::ManualCalibration::default());
            self.status = self.manual_prompt();
        } else if self.camera_by_hand {
            let cam = self.frame.as_ref().and_then(|f| f.camera);
            self.reanalyze_with(cam);
            self.status =
                "calibration by clicking done: the camera fitted to the clicks is kept".into();
        } else {
            self.status = "calibration by clicking left: too few clicks for a camera, the automatic one stays".into();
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
                crate::calibration::manual::describe(k.name),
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
                // A new camera moves every court point: a plan drawn for the old one is stale.
                if !self.plan.running {
                    self.plan = PlanView::default();
                }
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
        let v = serde_json::json!({ "calibration": crate::calibration::file::calibration_value(&cam, cam.image_from_court().rows(), rms, 0, None) });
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
        let cal = crate::calibration::file::calibration_from_json(&text)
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
}
