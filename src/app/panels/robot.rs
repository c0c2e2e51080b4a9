//! The Robot panel: start a retrieval (simulated or with the EV3) and its state; the EV3
//! connection (serial port, battery, motor test) in its own section.

use super::*;

impl BallboyApp {
    /// Drive choice, Start retrieval, the retrieval's phase and pose.
    pub(crate) fn robot_ui(&mut self, ui: &mut egui::Ui) {
        let running = self.retrieval_running();
        ui.horizontal(|ui| {
            ui.radio_value(&mut self.drive_ev3, false, "simulated EV3")
                .on_hover_text("the robot rendered into the scene and driven over a pseudo-terminal, through the same serial code as a real brick");
            ui.add_enabled_ui(self.brick_link.is_some(), |ui| {
                ui.radio_value(&mut self.drive_ev3, true, "connected EV3")
                    .on_hover_text("the real brick, tracked in the live source's frames, from a grabbed still")
                    .on_disabled_hover_text("connect the EV3 first (EV3 connection, below)");
            });
        });
        let shutter =
            ui.input(|i| i.key_pressed(egui::Key::AudioVolumeUp)) && self.grabber.is_none();
        if ui
            .add_enabled(!running, egui::Button::new("Start retrieval"))
            .on_hover_text(
                "plan from the robot to the ball, drive there, grab it and bring it back (Enter)",
            )
            .on_disabled_hover_text("a retrieval is running: STOP ends it")
            .clicked()
            || (shutter && !running)
        {
            self.commands.push(Command::StartRetrieval);
        }
        ui.add(egui::Label::new(&self.robot_status).wrap());
    }

    /// The EV3 on a serial port: choose, connect, test, disconnect.
    pub(crate) fn brick_ui(&mut self, ui: &mut egui::Ui) {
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
            egui::ComboBox::from_id_salt("ev3-port")
                .selected_text("listed")
                .width(70.0)
                .show_ui(ui, |ui| {
                    for p in &self.ports {
                        ui.selectable_value(&mut self.settings.brick_port, p.clone(), p);
                    }
                })
                .response
                .on_hover_text("pick one of the ports the system lists");
            ui.add(
                egui::TextEdit::singleline(&mut self.settings.brick_port)
                    .desired_width(150.0)
                    .hint_text("/dev/rfcomm0"),
            )
            .on_hover_text("the EV3's serial port: /dev/rfcomm0 for Bluetooth after `rfcomm bind`");
        });
        ui.horizontal(|ui| {
            let connected = self.brick_link.is_some();
            if ui
                .add_enabled(!connected, egui::Button::new("Connect EV3"))
                .on_hover_text("open the port and read the brick's battery")
                .clicked()
            {
                self.commands.push(Command::ConnectBrick);
            }
            if ui
                .add_enabled(connected, egui::Button::new("Disconnect"))
                .on_hover_text("stop the motors, then close the port")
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
    }
}
