//! The Live source panel.

use super::*;

impl BallboyApp {
    pub(crate) fn source_ui(&mut self, ui: &mut egui::Ui) {
        ui.label(egui::RichText::new("Live source").strong());
        ui.add(
            egui::TextEdit::singleline(&mut self.settings.source_spec)
                .desired_width(f32::INFINITY)
                .hint_text("http://phone:8080/video · webcam:0 · folder/"),
        )
        .on_hover_text("an MJPEG or snapshot URL (http or https, user:pass@ if it asks), webcam:N, or a folder of frames (folder@15 for 15 fps)");
        ui.horizontal(|ui| {
            if self.grabber.is_none() {
                if ui
                    .add_enabled(
                        !self.settings.source_spec.trim().is_empty(),
                        egui::Button::new("Open source"),
                    )
                    .on_hover_text("start reading frames on the source thread")
                    .on_disabled_hover_text("type a source first")
                    .clicked()
                {
                    self.commands.push(Command::OpenSource);
                }
            } else if ui
                .button("Close source")
                .on_hover_text("stop reading frames and forget the people followed")
                .clicked()
            {
                self.commands.push(Command::CloseSource);
            }
            let has_frame = self.grabber.as_ref().is_some_and(|g| g.latest().is_some());
            let shutter = ui.input(|i| i.key_pressed(egui::Key::AudioVolumeUp));
            if ui
                .add_enabled(has_frame, egui::Button::new("Grab still"))
                .on_hover_text("take the newest frame to calibrate and analyse (or the camera shutter's volume-up key)")
                .on_disabled_hover_text("no frame from a live source yet")
                .clicked()
                || (shutter && has_frame)
            {
                self.commands.push(Command::GrabStill);
            }
        });
        if self.grabber.is_some() {
            ui.checkbox(&mut self.settings.live_view, "Show live frames")
                .on_hover_text(
                    "show each frame as it comes (the overlays stay those of the grabbed still)",
                );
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
