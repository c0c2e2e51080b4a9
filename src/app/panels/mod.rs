//! The side panel's sections, each an `impl BallboyApp` of its own.

use super::*;

mod calibration;
mod controls;
mod parameters;
mod robot;
mod source;

impl BallboyApp {
    /// A button with its tooltip that queues `cmd` when clicked.
    pub(crate) fn command_button(
        &mut self,
        ui: &mut egui::Ui,
        label: &str,
        tip: &str,
        cmd: Command,
    ) {
        if ui.button(label).on_hover_text(tip).clicked() {
            self.commands.push(cmd);
        }
    }
}
