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
                crate::calibration::manual::describe(k.name),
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
}
