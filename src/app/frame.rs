//! The frame on show: an image with its name and, for a rendered one, its truth.

use super::*;

/// The bundled demo court (rendered by `ballboy render --seed 33 --width 1600 --height 900
/// --viewpoint corner --surface hard_blue --net-and-player true --robot`).
pub(crate) const DEMO_JPG: &[u8] = include_bytes!("../../assets/demo_court.jpg");
const DEMO_JSON: &str = include_str!("../../assets/demo_court.json");

/// What is loaded: an image and, when known, its camera and scene truth.
pub struct Frame {
    /// Where it came from (for the title and the status bar).
    pub name: String,
    /// Pixels.
    pub rgb: Arc<image::RgbImage>,
    /// The camera: from the calibration once it has run, or the truth file's until then.
    pub camera: Option<Camera>,
    /// Ground truth, when known.
    pub truth: Option<Truth>,
    /// Balls found by the vision thread (None until it has run).
    pub detected_balls: Option<Vec<crate::vision::ball::Ball>>,
    /// Players the vision thread found (None until it has run).
    pub detected_players: Option<Vec<crate::vision::people::Player>>,
}

impl Frame {
    /// The bundled demo court.
    ///
    /// # Errors
    /// When the bundled asset is corrupt (a build problem).
    pub fn demo() -> Result<Self, String> {
        let rgb = image::load_from_memory(DEMO_JPG)
            .map_err(|e| format!("demo image: {e}"))?
            .to_rgb8();
        let truth: Truth =
            serde_json::from_str(DEMO_JSON).map_err(|e| format!("demo truth: {e}"))?;
        Ok(Self {
            name: "demo court".into(),
            rgb: Arc::new(rgb),
            camera: Some(truth.camera),
            truth: Some(truth),
            detected_balls: None,
            detected_players: None,
        })
    }

    /// An image file, with `NAME.json` ground truth beside it when there is one.
    ///
    /// # Errors
    /// Unreadable or corrupt image, in one line.
    pub fn open(path: &Path) -> Result<Self, String> {
        let rgb = image::open(path)
            .map_err(|e| format!("cannot open {}: {e}", path.display()))?
            .to_rgb8();
        let truth = std::fs::read_to_string(path.with_extension("json"))
            .ok()
            .and_then(|s| serde_json::from_str::<Truth>(&s).ok())
            .filter(|t| t.width == rgb.width() && t.height == rgb.height());
        Ok(Self {
            name: path.display().to_string(),
            rgb: Arc::new(rgb),
            camera: truth.as_ref().map(|t| t.camera),
            truth,
            detected_balls: None,
            detected_players: None,
        })
    }

    /// Ball positions on the court, metres: the detected balls once the frame is analysed, the
    /// truth file's until then.
    pub fn balls(&self) -> Vec<CourtPoint> {
        if let Some(d) = &self.detected_balls {
            return d
                .iter()
                .filter_map(|b| b.court_m.map(|g| CourtPoint::new(g[0], g[1])))
                .collect();
        }
        self.truth
            .iter()
            .flat_map(|t| {
                t.balls
                    .iter()
                    .map(|b| CourtPoint::new(b.court_m[0], b.court_m[1]))
            })
            .collect()
    }

    /// Player positions on the court, metres: the detected players once the frame is analysed,
    /// the truth file's until then.
    pub fn players(&self) -> Vec<CourtPoint> {
        if let Some(d) = &self.detected_players {
            return d
                .iter()
                .filter_map(|p| p.feet_court_m.map(|g| CourtPoint::new(g[0], g[1])))
                .collect();
        }
        self.truth
            .iter()
            .flat_map(|t| {
                t.players
                    .iter()
                    .map(|p| CourtPoint::new(p.feet_court_m[0], p.feet_court_m[1]))
            })
            .collect()
    }
}
