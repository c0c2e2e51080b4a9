//! The side panel: every section, then the planner's controls and its cost plot.

use super::*;

impl BallboyApp {
    pub(crate) fn controls_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("ballboy");
        if ui.button("Open image…").clicked() {
            self.commands.push(Command::OpenImage);
        }
        if ui.button("Demo court").clicked() {
            self.commands.push(Command::DemoCourt);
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
            self.commands.push(Command::Plan);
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
