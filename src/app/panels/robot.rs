//! The Robot panel: the serial port, the brick's state, the retrieval's phase and pose.

use super::*;

impl BallboyApp {
    pub(crate) fn robot_ui(&mut self, ui: &mut egui::Ui) {
        ui.label("Robot");
        ui.horizontal(|ui| {
            ui.label(format!(
                "serial ports: {}",
                if self.ports.is_empty() {
                    "none".to_string()
                } else {
                    self.ports.join(", ")
                }
            ));
            if ui
                .small_button("Rescan")
                .on_hover_text("list the serial ports again")
                .clicked()
            {
                self.commands.push(Command::RescanPorts);
            }
        });
        ui.horizontal(|ui| {
            egui::ComboBox::from_label("EV3 port")
                .selected_text("listed")
                .show_ui(ui, |ui| {
                    for p in &self.ports {
                        ui.selectable_value(&mut self.settings.brick_port, p.clone(), p);
                    }
                });
            ui.add(
                egui::TextEdit::singleline(&mut self.settings.brick_port)
                    .desired_width(120.0)
                    .hint_text("/dev/rfcomm0"),
            );
        });
        ui.horizontal(|ui| {
            let connected = self.brick_link.is_some();
            if ui
                .add_enabled(!connected, egui::Button::new("Connect EV3"))
                .clicked()
            {
                self.commands.push(Command::ConnectBrick);
            }
            if ui
                .add_enabled(connected, egui::Button::new("Disconnect"))
                .clicked()
            {
                self.commands.push(Command::DisconnectBrick);
            }
            if ui
                .add_enabled(connected, egui::Button::new("Test motors"))
                .on_hover_text("both wheels at power 30 for half a second")
                .clicked()
            {
                self.commands.push(Command::TestMotors);
            }
        });
        ui.label(match &self.brick_link {
            Some(l) => format!(
                "EV3 on {}{}",
                l.port,
                l.battery.map_or(String::new(), |b| format!(
                    " · battery {:.2} V ({} %)",
                    b.volts, b.percent
                ))
            ),
            None => "EV3: not connected".into(),
        });
        let running = self
            .robot
            .as_ref()
            .is_some_and(workers::robot::RobotWorker::running);
        ui.horizontal(|ui| {
            ui.label("Drive:");
            ui.radio_value(&mut self.drive_ev3, false, "simulated EV3");
            ui.add_enabled_ui(self.brick_link.is_some(), |ui| {
                ui.radio_value(&mut self.drive_ev3, true, "connected EV3")
                    .on_hover_text("on the live source's frames, from a grabbed still");
            });
        });
        let shutter =
            ui.input(|i| i.key_pressed(egui::Key::AudioVolumeUp)) && self.grabber.is_none();
        if ui
            .add_enabled(!running, egui::Button::new("Start retrieval"))
            .clicked()
            || (shutter && !running)
        {
            self.commands.push(Command::StartRetrieval);
        }
        ui.label(&self.robot_status);
    }
}
