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
