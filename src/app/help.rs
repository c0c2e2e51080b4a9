//! The keyboard shortcuts window (F1 or ?) and the shortcuts themselves.

use super::*;

/// Every shortcut, as the window lists it.
pub const SHORTCUTS: [(&str, &str); 9] = [
    (
        "Space",
        "STOP: the wheels, the EV3's motors and the planner, at once",
    ),
    ("Enter", "start a retrieval"),
    (
        "Volume up",
        "a Bluetooth camera shutter: Grab still (or start a retrieval with no live source)",
    ),
    (
        "Ctrl+Z",
        "undo the last click, skip or drag (calibrating by clicking)",
    ),
    ("Ctrl+Shift+Z", "redo it"),
    (
        "Double-click",
        "fit the image to the view (outside calibration)",
    ),
    ("Wheel", "zoom the image about the pointer"),
    (
        "Drag",
        "pan the image; while calibrating: right button, or Shift + drag",
    ),
    ("F1 or ?", "this list"),
];

/// The shortcuts window.
pub fn shortcuts_window(ctx: &egui::Context, open: &mut bool) {
    egui::Window::new("Keyboard and mouse")
        .open(open)
        .collapsible(false)
        .resizable(false)
        .default_pos(ctx.content_rect().center() - egui::vec2(200.0, 150.0))
        .show(ctx, |ui| {
            egui::Grid::new("shortcuts").striped(true).show(ui, |ui| {
                for (k, what) in SHORTCUTS {
                    ui.label(egui::RichText::new(k).strong());
                    ui.label(what);
                    ui.end_row();
                }
            });
        });
}

impl BallboyApp {
    /// The keyboard shortcuts that are not a button's (Space and Enter are read where their
    /// buttons are): undo and redo while clicking, F1 / ? for the list.
    pub(crate) fn shortcuts(&mut self, ctx: &egui::Context) {
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let redo = egui::KeyboardShortcut::new(
            egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
            egui::Key::Z,
        );
        let undo = egui::KeyboardShortcut::new(egui::Modifiers::COMMAND, egui::Key::Z);
        // The longer shortcut first: Ctrl+Shift+Z also matches Ctrl+Z's keys.
        if ctx.input_mut(|i| i.consume_shortcut(&redo)) {
            self.commands.push(Command::ManualRedo);
        } else if ctx.input_mut(|i| i.consume_shortcut(&undo)) {
            self.commands.push(Command::ManualUndo);
        }
        let help = ctx.input(|i| {
            i.key_pressed(egui::Key::F1)
                || i.events
                    .iter()
                    .any(|e| matches!(e, egui::Event::Text(t) if t == "?"))
        });
        if help {
            self.show_help = !self.show_help;
        }
    }
}
