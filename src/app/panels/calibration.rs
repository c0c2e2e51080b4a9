//! The Calibration panel: click to calibrate, save and load.

use super::*;

impl BallboyApp {
    pub(crate) fn calibration_ui(&mut self, ui: &mut egui::Ui) {
        ui.label("Calibration");
        ui.horizontal(|ui| {
            let label = if self.manual.is_some() {
                "Done clicking"
            } else {
                "Click to calibrate"
            };
            if ui.button(label).clicked() {
                self.commands.push(Command::ToggleManual);
            }
            if ui.button("Save…").clicked() {
                self.commands.push(Command::SaveCalibration);
            }
            if ui.button("Load…").clicked() {
                self.commands.push(Command::LoadCalibration);
            }
        });
        let Some(m) = &self.manual else { return };
        let next = m.next();
        let (done, all) = m.progress();
        ui.label(match next {
            Some(k) => format!(
                "Click: {} ({}/{all})",
                crate::calibration::manual::describe(k.name),
                done + 1
            ),
            None => "All keypoints done".into(),
        });
        view::keypoint_diagram_ui(ui, next.map(|k| k.court_m), &m.points);
        ui.horizontal(|ui| {
            if ui.button("Skip").clicked() {
                self.commands.push(Command::ManualSkip);
            }
            if ui.button("Undo").clicked() {
                self.commands.push(Command::ManualUndo);
            }
        });
        ui.label("Drag a clicked point to move it.");
    }
}
