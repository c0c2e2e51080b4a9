//! The Calibration panel: click to calibrate, save and load.

use super::*;

impl BallboyApp {
    pub(crate) fn calibration_ui(&mut self, ui: &mut egui::Ui) {
        ui.label(egui::RichText::new("Calibration").strong());
        ui.horizontal(|ui| {
            let (label, tip) = if self.manual.is_some() {
                ("Done clicking", "keep the camera fitted to the clicks and leave this mode")
            } else {
                (
                    "Click to calibrate",
                    "click the court's keypoints in the image, one by one, when the automatic fit fails",
                )
            };
            if ui.button(label).on_hover_text(tip).clicked() {
                self.commands.push(Command::ToggleManual);
            }
            let has_camera = self.frame.as_ref().is_some_and(|f| f.camera.is_some());
            if ui
                .add_enabled(has_camera, egui::Button::new("Save…"))
                .on_hover_text("write the camera as JSON (the shape ballboy analyze --json writes)")
                .on_disabled_hover_text("no calibration to save yet")
                .clicked()
            {
                self.commands.push(Command::SaveCalibration);
            }
            if ui
                .add_enabled(self.frame.is_some(), egui::Button::new("Load…"))
                .on_hover_text("read a saved calibration for an image of this size")
                .clicked()
            {
                self.commands.push(Command::LoadCalibration);
            }
        });
        let Some(m) = &self.manual else { return };
        let next = m.next();
        let (done, all) = m.progress();
        let clicked = m.points.clone();
        ui.horizontal(|ui| {
            view::keypoint_diagram_ui(ui, next.map(|k| k.court_m), &clicked);
            ui.vertical(|ui| {
                match next {
                    Some(k) => {
                        ui.label(format!("Click {} of {all}:", done + 1));
                        ui.label(
                            egui::RichText::new(crate::calibration::manual::describe(k.name))
                                .strong()
                                .color(egui::Color32::from_rgb(255, 90, 90)),
                        );
                    }
                    None => {
                        ui.label("Every keypoint is clicked or skipped.");
                    }
                }
                ui.label(
                    egui::RichText::new(
                        "Left and right as seen from the camera; near is the camera's half.",
                    )
                    .small(),
                );
                ui.horizontal(|ui| {
                    self.command_button(
                        ui,
                        "Skip",
                        "this keypoint is not in view (or hidden)",
                        Command::ManualSkip,
                    );
                    self.command_button(
                        ui,
                        "Undo",
                        "take back the last click, skip or drag (Ctrl+Z)",
                        Command::ManualUndo,
                    );
                    self.command_button(
                        ui,
                        "Redo",
                        "do the undone step again (Ctrl+Shift+Z)",
                        Command::ManualRedo,
                    );
                });
                ui.label(egui::RichText::new("Drag a clicked point to move it.").small());
            });
        });
    }
}
