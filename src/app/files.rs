//! Open, Save and Load: the system's file dialog where one can open, and an in-app path field
//! (with the recent files) where none can, or when the dialog was closed without a choice.

use super::*;

/// What a path is asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FilePurpose {
    /// An image to open.
    OpenImage,
    /// Where to save the calibration.
    SaveCalibration,
    /// A calibration to load.
    LoadCalibration,
}

impl FilePurpose {
    /// The field's title.
    pub fn title(self) -> &'static str {
        match self {
            Self::OpenImage => "Open image (PNG or JPEG)",
            Self::SaveCalibration => "Save calibration to (JSON)",
            Self::LoadCalibration => "Load calibration from (JSON)",
        }
    }

    /// The button that acts.
    pub fn verb(self) -> &'static str {
        match self {
            Self::OpenImage => "Open",
            Self::SaveCalibration => "Save",
            Self::LoadCalibration => "Load",
        }
    }
}

/// The in-app path field, while open.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PathPrompt {
    /// What the path is for.
    pub purpose: FilePurpose,
    /// The path typed so far.
    pub text: String,
}

/// Whether a system file dialog can open here: rfd's portal needs a D-Bus session.
pub fn system_dialogs_available() -> bool {
    std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_some_and(|v| !v.is_empty())
}

impl BallboyApp {
    /// Ask for a file: the system dialog when there is one, else (or when it gave nothing)
    /// the path field.
    pub(crate) fn ask_file(&mut self, purpose: FilePurpose) {
        if purpose == FilePurpose::SaveCalibration
            && self.frame.as_ref().and_then(|f| f.camera).is_none()
        {
            self.status = "no calibration to save yet: calibrate first (automatically, or Click to calibrate)".into();
            return;
        }
        if self.dialogs {
            let d = match purpose {
                FilePurpose::OpenImage => {
                    rfd::FileDialog::new().add_filter("images", &["png", "jpg", "jpeg"])
                }
                _ => rfd::FileDialog::new().add_filter("json", &["json"]),
            };
            let picked = match purpose {
                FilePurpose::SaveCalibration => d.set_file_name("calibration.json").save_file(),
                _ => d.pick_file(),
            };
            if let Some(p) = picked {
                return self.use_path(purpose, &p);
            }
            self.status = "no file chosen in the dialog: type the path in the field instead".into();
        } else {
            self.status =
                "no file dialog on this desktop (no D-Bus session): type the path in the field"
                    .into();
        }
        let text = match purpose {
            FilePurpose::SaveCalibration => std::env::current_dir()
                .map(|d| d.join("calibration.json").display().to_string())
                .unwrap_or_default(),
            _ => self
                .settings
                .recent_files
                .first()
                .cloned()
                .unwrap_or_default(),
        };
        self.path_prompt = Some(PathPrompt { purpose, text });
    }

    /// Open, save or load `path`; every outcome ends in a message.
    pub(crate) fn use_path(&mut self, purpose: FilePurpose, path: &Path) {
        let result = match purpose {
            FilePurpose::OpenImage => Frame::open(path).map(|f| self.set_frame(f)),
            FilePurpose::SaveCalibration => self.save_calibration(path).map(|()| {
                self.status = format!("calibration saved to {}", path.display());
            }),
            FilePurpose::LoadCalibration => self.load_calibration(path),
        };
        match result {
            Ok(()) => {
                self.settings.remember(path);
                self.path_prompt = None;
            }
            Err(e) => self.status = e,
        }
    }

    /// The path field (in the side panel while asked for).
    pub(crate) fn path_prompt_ui(&mut self, ui: &mut egui::Ui) {
        let Some(p) = &mut self.path_prompt else {
            return;
        };
        let purpose = p.purpose;
        let mut go = false;
        let mut cancel = false;
        egui::Frame::group(ui.style()).show(ui, |ui| {
            ui.label(egui::RichText::new(purpose.title()).strong());
            let r = ui.add(
                egui::TextEdit::singleline(&mut p.text)
                    .desired_width(f32::INFINITY)
                    .hint_text("/path/to/file"),
            );
            r.clone()
                .on_hover_text("a path on this computer; ~ is not expanded");
            if r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
                go = true;
            }
            if !self.settings.recent_files.is_empty() {
                egui::ComboBox::from_id_salt("recent-files")
                    .selected_text("recent files")
                    .width(ui.available_width() - 8.0)
                    .show_ui(ui, |ui| {
                        for f in &self.settings.recent_files {
                            if ui.selectable_label(p.text == *f, f).clicked() {
                                p.text.clone_from(f);
                            }
                        }
                    })
                    .response
                    .on_hover_text("the files opened, saved or loaded last");
            }
            ui.horizontal(|ui| {
                go |= ui
                    .add_enabled(!p.text.trim().is_empty(), egui::Button::new(purpose.verb()))
                    .on_hover_text("use this path (Enter)")
                    .clicked();
                cancel = ui
                    .button("Cancel")
                    .on_hover_text("close the field")
                    .clicked();
            });
        });
        if go {
            let path = PathBuf::from(p.text.trim());
            self.use_path(purpose, &path);
        } else if cancel {
            self.path_prompt = None;
            self.status = format!("{}: cancelled", purpose.verb());
        }
    }
}
