//! The Live source panel.

use super::*;

impl BallboyApp {
    pub(crate) fn source_ui(&mut self, ui: &mut egui::Ui) {
        ui.label("Live source");
        ui.add(
            egui::TextEdit::singleline(&mut self.settings.source_spec)
                .hint_text("http://phone:8080/video · webcam:0 · folder/"),
        );
        ui.horizontal(|ui| {
            if self.grabber.is_none() {
                if ui.button("Open source").clicked() {
                    self.commands.push(Command::OpenSource);
                }
            } else if ui.button("Close source").clicked() {
                self.commands.push(Command::CloseSource);
            }
            let shutter = ui.input(|i| i.key_pressed(egui::Key::AudioVolumeUp));
            if ui
                .add_enabled(self.grabber.is_some(), egui::Button::new("Grab still"))
                .clicked()
                || (shutter && self.grabber.is_some())
            {
                self.commands.push(Command::GrabStill);
            }
        });
        if self.grabber.is_some() {
            ui.checkbox(&mut self.settings.live_view, "Show live frames");
            ui.label(format!(
                "frame {} · {:.1} fps",
                self.live_number, self.live_count.2
            ));
            if self.live_still {
                let text = if self.people_status.is_empty() {
                    "people: waiting for the first live frame"
                } else {
                    &self.people_status
                };
                ui.label(text)
                    .on_hover_text("the people on court, followed on every live frame the tracker keeps up with: id, speed, σ; the plan is made again when one moves 0.5 m");
            } else {
                ui.label("people: grab a still to calibrate, then they are followed");
            }
        }
    }
}
