//! The settings that persist between runs.

use super::*;

pub(crate) const SETTINGS_KEY: &str = "ballboy-settings";

/// Settings saved between runs.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    /// GA configuration.
    pub ga: GaConfig,
    /// Pause per generation so the GA can be watched, milliseconds.
    pub pace_ms: u64,
    /// Keep-out radius, metres.
    pub radius_m: f64,
    /// Robot parking spot (SP), metres.
    pub start_m: [f64; 2],
    /// Overlays.
    pub show_court_model: bool,
    /// Show the keypoints.
    pub show_keypoints: bool,
    /// Show every GA individual, not only the best.
    pub show_population: bool,
    /// Show the exact optimum.
    pub show_optimum: bool,
    /// Show the white-line mask.
    pub show_mask: bool,
    /// Show the detected lines coloured by family.
    pub show_lines: bool,
    /// Show the vanishing points and the horizon.
    pub show_vanishing: bool,
    /// Shade the court map by the calibration's expected ground error.
    pub show_ground_error: bool,
    /// The last live source opened (`http://…`, `webcam:0`, a folder).
    pub source_spec: String,
    /// Show the live source's frames as they come (a still is taken for calibration).
    pub live_view: bool,
    /// White-line mask and Hough line options.
    pub vision: CalibrationOptions,
    /// Ball detector options.
    pub ball: crate::vision::ball::BallOptions,
    /// Path follower PID gains and powers.
    pub follower: crate::robot::drive::FollowerConfig,
    /// Serial port of the real EV3 (`/dev/rfcomm0` for Bluetooth).
    pub brick_port: String,
    /// Files opened, saved or loaded, newest first (at most [`Settings::MAX_RECENT`]).
    pub recent_files: Vec<String>,
}

impl Settings {
    /// Recent files kept.
    pub const MAX_RECENT: usize = 8;

    /// Put `path` first among the recent files.
    pub fn remember(&mut self, path: &Path) {
        let p = path.display().to_string();
        self.recent_files.retain(|r| *r != p);
        self.recent_files.insert(0, p);
        self.recent_files.truncate(Self::MAX_RECENT);
    }
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            ga: GaConfig::default(),
            pace_ms: 15,
            radius_m: 2.0,
            start_m: [0.0, 7.0],
            show_court_model: true,
            show_keypoints: true,
            show_population: true,
            show_optimum: true,
            show_mask: false,
            show_lines: true,
            show_vanishing: true,
            show_ground_error: true,
            source_spec: String::new(),
            live_view: true,
            vision: CalibrationOptions::default(),
            ball: crate::vision::ball::BallOptions::default(),
            follower: crate::robot::drive::FollowerConfig::default(),
            brick_port: "/dev/rfcomm0".into(),
            recent_files: Vec::new(),
        }
    }
}
