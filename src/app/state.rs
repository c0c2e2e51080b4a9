//! View state the panels share: the brick link, the UI's frame times, the tracked robot, the
//! plan on show.

use super::*;

/// A real EV3 held by the robot thread.
#[derive(Debug, Clone)]
pub struct BrickLink {
    /// Its serial port.
    pub port: String,
    /// Its battery, last read.
    pub battery: Option<crate::robot::brick::Battery>,
}

/// The time of the last UI frames (the frame-time log), milliseconds.
#[derive(Debug, Clone, Default)]
pub struct FrameTimes {
    /// Newest last, at most [`FrameTimes::KEEP`].
    pub ms: std::collections::VecDeque<f64>,
}

impl FrameTimes {
    /// Frames kept.
    pub const KEEP: usize = 240;

    pub(crate) fn push(&mut self, ms: f64) {
        self.ms.push_back(ms);
        if self.ms.len() > Self::KEEP {
            self.ms.pop_front();
        }
    }

    /// Median and worst of the frames kept (0 before any).
    pub fn stats(&self) -> (f64, f64) {
        let mut v: Vec<f64> = self.ms.iter().copied().collect();
        if v.is_empty() {
            return (0.0, 0.0);
        }
        v.sort_by(f64::total_cmp);
        (v[v.len() / 2], v[v.len() - 1])
    }
}

/// The robot as the UI knows it during a retrieval.
#[derive(Debug, Clone, Default)]
pub struct RobotTrack {
    /// Its pose as the camera tracks it (None while unseen).
    pub tracked: Option<crate::world::Pose>,
    /// The tracked positions so far (at most [`RobotTrack::MAX_TRAIL`]).
    pub trail: Vec<CourtPoint>,
    /// The path it follows.
    pub path: Vec<CourtPoint>,
}

impl RobotTrack {
    /// Most trail points kept (the oldest go first).
    pub const MAX_TRAIL: usize = 4000;

    pub(crate) fn update(&mut self, tracked: Option<crate::world::Pose>, path: Vec<CourtPoint>) {
        self.tracked = tracked;
        if let Some(p) = tracked {
            let q = CourtPoint::new(p.x_m, p.y_m);
            if self.trail.last().is_none_or(|l| l.distance(q) > 0.01) {
                self.trail.push(q);
            }
            if self.trail.len() > Self::MAX_TRAIL {
                self.trail.drain(..self.trail.len() - Self::MAX_TRAIL);
            }
        }
        self.path = path;
    }
}

/// Live state of the planner as the UI knows it.
#[derive(Default)]
pub struct PlanView {
    /// Latest generation.
    pub latest: Option<GenerationReport>,
    /// Best and mean cost per generation, for the plot.
    pub history: Vec<[f64; 2]>,
    /// Final plan.
    pub plan: Option<Plan>,
    /// A run is in progress.
    pub running: bool,
}

/// A worker whose latest state the status area shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Worker {
    /// Calibration and detection.
    Vision,
    /// The GA.
    Planner,
    /// The live source.
    Source,
    /// The retrieval and the EV3.
    Robot,
    /// The people tracker.
    People,
}

impl Worker {
    /// Every worker, in the order shown.
    pub const ALL: [Self; 5] = [
        Self::Vision,
        Self::Planner,
        Self::Source,
        Self::Robot,
        Self::People,
    ];

    /// Its name in the status area.
    pub fn name(self) -> &'static str {
        match self {
            Self::Vision => "vision",
            Self::Planner => "planner",
            Self::Source => "source",
            Self::Robot => "robot",
            Self::People => "people",
        }
    }
}

/// Each worker's latest state and when it came.
#[derive(Debug, Clone, Default)]
pub struct WorkerLog {
    latest: [Option<(String, std::time::Instant)>; 5],
}

impl WorkerLog {
    /// Record `now` for `w` when it differs from `before` (and is not empty).
    pub fn note_if_changed(&mut self, w: Worker, before: &str, now: &str) {
        let slot = &mut self.latest[w as usize];
        if now != before && !now.is_empty() && slot.as_ref().is_none_or(|(t, _)| t != now) {
            *slot = Some((now.to_string(), std::time::Instant::now()));
        }
    }

    /// The latest state of `w` and its age.
    pub fn get(&self, w: Worker) -> Option<(&str, std::time::Duration)> {
        self.latest[w as usize]
            .as_ref()
            .map(|(t, at)| (t.as_str(), at.elapsed()))
    }
}

/// An age in words: "now", "12 s ago", "3 min ago".
pub fn age_words(d: std::time::Duration) -> String {
    let s = d.as_secs();
    match s {
        0 => "now".into(),
        1..=119 => format!("{s} s ago"),
        _ => format!("{} min ago", s / 60),
    }
}
