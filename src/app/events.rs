//! Draining each worker's events into the app's state, once per frame.

use super::*;

/// The plan is made again when a followed person moved this far from where they stood when it
/// was made, metres.
const REPLAN_MOVE_M: f64 = 0.5;

impl BallboyApp {
    pub(crate) fn drain_vision(&mut self) {
        let Some(v) = &self.vision else { return };
        let events: Vec<VisionEvent> = v.rx.try_iter().collect();
        for ev in events {
            match ev {
                VisionEvent::FrameAnalyzed {
                    id,
                    analysis,
                    balls,
                    players,
                    elapsed_ms,
                } => self.on_analyzed(id, analysis, balls, players, elapsed_ms),
                VisionEvent::People {
                    number,
                    people,
                    elapsed_ms,
                    view,
                } => {
                    self.on_view(view);
                    self.on_people(number, people, elapsed_ms);
                }
            }
        }
    }

    /// The live camera turned or zoomed: the overlays and the tracker's next frames use the
    /// camera followed from the court lines; when they no longer fit, the user is told.
    fn on_view(&mut self, view: crate::calibration::follow::Follow) {
        use crate::calibration::follow::Follow;
        match view {
            Follow::Still => {}
            Follow::Moved(c) => {
                if let Some(f) = self.frame.as_mut() {
                    f.camera = Some(c);
                }
                self.status = format!(
                    "the camera moved: followed it from the court lines (pan {:.2}°, tilt {:.2}°, focal {:.0} px)",
                    c.pan_deg, c.tilt_deg, c.focal_px
                );
            }
            Follow::Lost => {
                self.status =
                    "the camera moved and its court lines no longer fit: calibrate again".into();
            }
        }
    }

    /// The people on a live frame: shown with their trails; the plan is made again when
    /// someone moved since it was made (the robot thread follows them itself).
    fn on_people(
        &mut self,
        number: u64,
        people: Vec<crate::vision::player_tracker::TrackedPerson>,
        elapsed_ms: f64,
    ) {
        if self.robot_frames || self.grabber.is_none() {
            return;
        }
        self.people.update(people);
        self.people_status = format!(
            "live frame {number}: {} people followed in {elapsed_ms:.0} ms",
            self.people.people.len()
        );
        let moved = self.planned_players.as_ref().is_some_and(|then| {
            let now = self.players_now();
            then.len() != now.len()
                || then
                    .iter()
                    .zip(&now)
                    .any(|(a, b)| a.distance(*b) > REPLAN_MOVE_M)
        });
        if moved && !self.plan.running {
            self.start_plan();
            self.status = format!("someone moved: planning again; {}", self.status);
        }
    }

    fn on_analyzed(
        &mut self,
        id: u64,
        analysis: Arc<Analysis>,
        balls: Vec<crate::vision::ball::Ball>,
        players: Vec<crate::vision::people::Player>,
        elapsed_ms: f64,
    ) {
        {
            if id != self.frame_id {
                return;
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

    pub(crate) fn drain_events(&mut self) {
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

    /// Upload a frame from the live source or the robot thread into the live texture.
    pub(crate) fn show_live(&mut self, ctx: &egui::Context, frame: &image::RgbImage) {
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

    pub(crate) fn drain_robot(&mut self, ctx: &egui::Context) {
        let Some(r) = &self.robot else { return };
        let events: Vec<workers::robot::RobotEvent> = r.rx.try_iter().collect();
        for e in events {
            match e {
                workers::robot::RobotEvent::Connected(p) => {
                    self.robot_status = format!("simulated EV3 connected on {p}");
                }
                workers::robot::RobotEvent::Frame {
                    t_s,
                    image,
                    pose,
                    tracked,
                    phase,
                    path,
                    people,
                } => {
                    self.robot_track.update(tracked, path);
                    self.people.update(people);
                    // The pace the simulation really runs at, measured since its first frame.
                    let (wall0, t0) = *self
                        .sim_clock
                        .get_or_insert((std::time::Instant::now(), t_s));
                    let wall = wall0.elapsed().as_secs_f64();
                    if wall > 0.5 {
                        self.time_factor = Some((t_s - t0) / wall);
                    }
                    self.robot_status = format!(
                        "t {t_s:.1} s{} · {phase}{}{}",
                        self.time_factor
                            .map_or(String::new(), |f| format!(" ({f:.1}× real time)")),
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
                workers::robot::RobotEvent::Stopped { motors } => {
                    self.motors_after_stop = Some(motors);
                    self.status =
                        format!("STOP: wheel motors off (B {}, C {})", motors[0], motors[1]);
                }
                workers::robot::RobotEvent::Finished(rep) => {
                    self.robot_status = match &rep.failure {
                        Some(f) => format!("retrieval ended: {f}"),
                        None => format!(
                            "ball delivered in {:.1} s (pickup error {:.1} cm, {} commands)",
                            rep.duration_s,
                            rep.pickup_error_m.unwrap_or(0.0) * 100.0,
                            rep.commands_sent
                        ),
                    };
                    self.status.clone_from(&self.robot_status);
                }
                workers::robot::RobotEvent::LiveFinished(rep) => {
                    self.robot_status = match &rep.failure {
                        Some(f) => format!("retrieval with the EV3 ended: {f}"),
                        None => format!(
                            "ball delivered in {:.1} s ({} frames, {} commands)",
                            rep.duration_s, rep.frames, rep.commands_sent
                        ),
                    };
                    self.status.clone_from(&self.robot_status);
                }
                workers::robot::RobotEvent::Error(e) => {
                    self.robot_status = format!("robot: {e}");
                    self.status = self.robot_status.clone();
                }
                workers::robot::RobotEvent::BrickConnected { port, battery } => {
                    self.status = format!("EV3 connected on {port}");
                    self.brick_link = Some(BrickLink {
                        port,
                        battery: Some(battery),
                    });
                }
                workers::robot::RobotEvent::BrickBattery(b) => {
                    if let Some(l) = &mut self.brick_link {
                        l.battery = Some(b);
                    }
                }
                workers::robot::RobotEvent::BrickStopped(r) => {
                    self.status = match r {
                        Ok(()) => "STOP: EV3 motors stopped".into(),
                        Err(e) => format!("STOP: the EV3 did not take the stop: {e}"),
                    };
                }
                workers::robot::RobotEvent::BrickDisconnected { port, reason } => {
                    self.status = format!("EV3 on {port}: {reason}");
                    self.brick_link = None;
                    self.drive_ev3 = false;
                }
            }
        }
    }

    /// Source events into the status bar; the newest live frame into the live texture.
    pub(crate) fn drain_source(&mut self, ctx: &egui::Context) {
        let Some(g) = &self.grabber else { return };
        let mut ended = false;
        for e in g.events() {
            self.status = match e {
                crate::source::SourceEvent::Opened(d) => format!("live: {d}"),
                crate::source::SourceEvent::Error(w) => format!("live source: {w}"),
                crate::source::SourceEvent::Finished(w) => {
                    ended = true;
                    format!("live source stopped: {w}")
                }
            };
        }
        let latest = g.latest();
        if ended && latest.is_none() {
            // No frame came and none will: the panel offers Open source again, no Grab still.
            self.grabber = None;
            self.live_texture = None;
            self.people.clear();
            return;
        }
        if let Some(l) = latest {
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
                self.follow_people(&l);
            }
        }
    }

    /// Hand a new live frame to the people tracker when the still grabbed from this source
    /// calibrated the camera (the robot thread follows the people itself during a retrieval).
    fn follow_people(&self, l: &crate::source::grabber::Latest) {
        if !self.live_still || self.robot_frames {
            return;
        }
        let (Some(v), Some(camera)) = (&self.vision, self.frame.as_ref().and_then(|f| f.camera))
        else {
            return;
        };
        if (l.frame.width(), l.frame.height()) != (camera.width, camera.height) {
            return;
        }
        v.send(VisionCmd::Track {
            number: l.number,
            image: l.frame.clone(),
            at: l.at,
            camera,
        });
    }
}
