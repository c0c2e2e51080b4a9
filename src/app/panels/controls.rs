//! The side panel: the essentials first (image, calibrate, live source, plan, retrieve), each
//! always in view, then the settings in sections that open below them; the bottom bar and the
//! image's toolbar.

use super::*;

impl BallboyApp {
    pub(crate) fn controls_ui(&mut self, ui: &mut egui::Ui) {
        // Sliders wide enough to set a value to a hundredth by dragging.
        ui.spacing_mut().slider_width = 150.0;
        ui.horizontal(|ui| {
            ui.heading("ballboy");
            if ui
                .small_button("?")
                .on_hover_text("keyboard and mouse shortcuts (F1)")
                .clicked()
            {
                self.show_help = !self.show_help;
            }
        });
        ui.horizontal(|ui| {
            self.command_button(
                ui,
                "Open image…",
                "a PNG or JPEG of a court (also: drop a file on the window)",
                Command::OpenImage,
            );
            self.command_button(
                ui,
                "Demo court",
                "the bundled rendered court, with its ground truth and the robot",
                Command::DemoCourt,
            );
        });
        self.path_prompt_ui(ui);
        ui.separator();
        self.calibration_ui(ui);
        ui.separator();
        self.source_ui(ui);
        ui.separator();
        self.plan_ui(ui);
        ui.separator();
        self.robot_ui(ui);
        ui.separator();
        egui::CollapsingHeader::new("Planner settings").show(ui, |ui| self.planner_settings_ui(ui));
        egui::CollapsingHeader::new("Overlays").show(ui, |ui| self.overlays_ui(ui));
        egui::CollapsingHeader::new("EV3 connection").show(ui, |ui| self.brick_ui(ui));
        self.parameters_ui(ui);
    }

    /// Plan path, the generation and the result.
    fn plan_ui(&mut self, ui: &mut egui::Ui) {
        let (start, from) = self.plan_start();
        ui.horizontal(|ui| {
            let can = !self.plan.running && self.problem().is_some();
            if ui
                .add_enabled(can, egui::Button::new("Plan path"))
                .on_hover_text("run the paper's GA from the robot to the ball, around the players' keep-out discs")
                .on_disabled_hover_text("needs a ball on the court (and no plan running)")
                .clicked()
            {
                self.commands.push(Command::Plan);
            }
            ui.label(format!("from ({:.1}, {:.1}) m", start.x, start.y))
                .on_hover_text(format!("the plan starts at {from}"));
        });
        match &self.plan.latest {
            Some(r) => {
                ui.label(format!(
                    "generation {} / {} · best cost {:.2} · {:.2} m",
                    r.generation, r.generations, r.best_cost, r.best_length_m
                ));
                if self.plan.running {
                    ui.add(egui::ProgressBar::new(
                        r.generation as f32 / r.generations.max(1) as f32,
                    ));
                }
            }
            None => {
                ui.label("no plan yet");
            }
        }
        if let Some(p) = &self.plan.plan {
            ui.label(format!(
                "plan {:.2} m · exact optimum {:.2} m (×{:.4})",
                p.length_m, p.optimal_length_m, p.ratio
            ))
            .on_hover_text("the optimum is the shortest path round the discs, found exactly; it is drawn dashed green");
        }
    }

    /// The GA's settings.
    fn planner_settings_ui(&mut self, ui: &mut egui::Ui) {
        egui::ComboBox::from_label("mode")
            .selected_text(match self.settings.ga.mode {
                Mode::Paper => "paper",
                Mode::Improved => "improved",
            })
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut self.settings.ga.mode, Mode::Paper, "paper")
                    .on_hover_text("exactly the paper's GA");
                ui.selectable_value(&mut self.settings.ga.mode, Mode::Improved, "improved")
                    .on_hover_text("the paper's GA with ballboy's repairs and local search");
            })
            .response
            .on_hover_text("paper: the GA as published; improved: with repairs and local search");
        let g = &mut self.settings.ga;
        ui.add(egui::Slider::new(&mut g.generations, 10..=1000).text("generations"))
            .on_hover_text("generations to run (paper: 200)");
        ui.add(egui::Slider::new(&mut g.population, 4..=200).text("population"))
            .on_hover_text("individuals per generation (paper: 20)");
        ui.add(egui::Slider::new(&mut g.seed, 1..=1000).text("seed"))
            .on_hover_text("the GA's random seed: the same seed gives the same plan");
        ui.add(
            egui::Slider::new(&mut self.settings.radius_m, 0.5..=4.0)
                .step_by(0.05)
                .text("keep-out m"),
        )
        .on_hover_text(
            "radius of the disc round each player the robot must not enter, metres (paper: 2 m)",
        );
        ui.add(egui::Slider::new(&mut self.settings.pace_ms, 0..=100).text("ms / generation"))
            .on_hover_text(
                "a pause after each generation so the GA can be watched (0: full speed)",
            );
        ui.horizontal(|ui| {
            ui.label("start without a robot:");
            for (k, name) in [(0, "x "), (1, "y ")] {
                ui.add(
                    egui::DragValue::new(&mut self.settings.start_m[k])
                        .speed(0.05)
                        .range(-20.0..=20.0)
                        .prefix(name)
                        .suffix(" m"),
                )
                .on_hover_text(
                    "where the plan starts when no robot is in view or in the scene, court metres",
                );
            }
        });
    }

    /// The overlay switches.
    fn overlays_ui(&mut self, ui: &mut egui::Ui) {
        let s = &mut self.settings;
        for (v, name, tip) in [
            (
                &mut s.show_mask,
                "White-line mask",
                "the pixels the paper's HSV test calls line paint (magenta)",
            ),
            (
                &mut s.show_lines,
                "Detected lines",
                "the Hough lines, red and blue by vanishing point",
            ),
            (
                &mut s.show_vanishing,
                "Vanishing points, horizon",
                "rings (arrows when off the image) and the horizon line",
            ),
            (
                &mut s.show_court_model,
                "Court model",
                "the ITF court drawn through the fitted camera",
            ),
            (
                &mut s.show_keypoints,
                "Keypoints",
                "the court's line crossings through the fitted camera",
            ),
            (
                &mut s.show_ground_error,
                "Ground error on the map",
                "the court map shaded by how far (1 σ) a point seen there may be placed from where it is, from the calibration's own uncertainty (green 0, red 30 cm or more; the true error on real photos is 2-5× it)",
            ),
            (
                &mut s.show_population,
                "GA population",
                "every individual of the current generation (thin purple)",
            ),
            (
                &mut s.show_optimum,
                "Exact optimum",
                "the shortest path round the discs (dashed green)",
            ),
        ] {
            ui.checkbox(v, name).on_hover_text(tip);
        }
    }

    /// The bottom bar: STOP, the latest message (cut to fit, whole on hover) and the UI's
    /// frame time.
    pub(crate) fn bottom_bar_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let stop = egui::Button::new(
                egui::RichText::new("STOP")
                    .size(28.0)
                    .strong()
                    .color(egui::Color32::WHITE),
            )
            .fill(egui::Color32::from_rgb(190, 30, 30))
            .min_size(egui::vec2(200.0, 44.0));
            if ui
                .add(stop)
                .on_hover_text("stop the wheels, the EV3's motors and the planner at once (Space)")
                .clicked()
                || ui.input(|i| i.key_pressed(egui::Key::Space))
                    && !ui.ctx().egui_wants_keyboard_input()
            {
                // STOP acts at once, not through the command queue.
                self.stop();
            }
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                let (median, worst) = self.frame_times.stats();
                ui.label(format!("UI {median:.1} ms/frame (worst {worst:.1})"))
                    .on_hover_text("how long the app took to draw its last 240 frames");
                ui.separator();
                ui.with_layout(egui::Layout::left_to_right(egui::Align::Center), |ui| {
                    ui.add(egui::Label::new(&self.status).truncate())
                        .on_hover_text(&self.status);
                });
            });
        });
    }

    /// Above the image: Fit, and the command line's error while it stands.
    pub(crate) fn image_toolbar_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            self.command_button(ui, "Fit", "the whole image in view (or double-click the image)", Command::FitView);
            let hint = if self.manual.is_some() {
                "click: next keypoint · drag a point: move it · right-drag or Shift+drag: pan · wheel: zoom · Ctrl+Z / Ctrl+Shift+Z: undo / redo"
            } else {
                "wheel: zoom · drag: pan · double-click: fit · F1: shortcuts"
            };
            ui.add(egui::Label::new(egui::RichText::new(hint).small()).truncate());
        });
        if let Some(e) = self.startup_error.clone() {
            ui.horizontal(|ui| {
                if ui.small_button("dismiss").clicked() {
                    self.startup_error = None;
                }
                ui.add(
                    egui::Label::new(
                        egui::RichText::new(format!(
                            "Could not open the image: {e}. This is the demo court."
                        ))
                        .color(egui::Color32::from_rgb(255, 110, 90)),
                    )
                    .wrap(),
                );
            });
        }
    }
}
