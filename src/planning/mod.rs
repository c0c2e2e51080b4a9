//! Path planning for the robot: the paper's genetic algorithm, the exact optimum it is measured
//! against, smoothing, safety checks and multi-ball tours.
//!
//! Obstacles are keep-out discs around the players (2 m by default; when the ball or the start
//! lies inside one, its radius shrinks so the point stays reachable, as the paper says) and the
//! net: a wall along `x = 0` between the posts, whose ends are small discs around the posts.
//! Paths stay inside the court plus run-off ([`Court::in_play_area`]).
//!
//! - **Nearness penalty.** Eq 10 as printed, `N = max(40 − 10·d)`, only vanishes 4 m from the
//!   player; its optimum on the paper's scene keeps 4 m away (L ≈ 14.3 m), so it cannot have
//!   produced the paper's 11.90 m. The default is `N = max(0, 40·(1 − d/r))`, vanishing at the
//!   keep-out radius `r`, measured at the path's closest approach (every point of every segment,
//!   not only the vertices); [`Penalty::Literal`] is the printed form.
//! - **Hard safety.** Every returned path is checked on its segments against every keep-out
//!   disc, the net and the court plus run-off ([`check_path`]); a GA path that fails is repaired
//!   (vertices pushed out, else the exact optimum), then smoothed without entering a disc.
//! - **Exact optimum** ([`exact`]): a visibility graph over disc tangents, bitangents and arcs
//!   (players and posts), solved with Dijkstra; every plan reports `ratio = length / optimum`.
//! - **Improved mode**: the same cost and operators, seeded from the optimum's route, Gaussian
//!   mutation that shrinks over the run, 400 generations, and more intermediate points when the
//!   optimum winds round several discs.

pub mod exact;
pub mod ga;
pub mod smooth;
pub mod tour;

use crate::court::{self, Court, CourtPoint};
use serde::{Deserialize, Serialize};
use thiserror::Error;

pub use exact::shortest_path;
pub use ga::{GaConfig, GaRun, GenerationReport, Mode, Penalty};

/// Default keep-out radius around a player, metres (the paper's 2 m circle).
pub const DEFAULT_KEEP_OUT_M: f64 = 2.0;
/// Clearance kept around each net post, metres.
pub const POST_CLEARANCE_M: f64 = 0.30;
/// How far inside a shrunken keep-out disc the start or goal stays from its edge, metres.
pub const SHRINK_MARGIN_M: f64 = 0.05;

/// A polyline in court metres.
pub type Path = Vec<CourtPoint>;

/// A disc the path must not enter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Disc {
    /// Centre, metres.
    pub centre: CourtPoint,
    /// Radius, metres.
    pub radius_m: f64,
}

/// Why a planning problem cannot be solved.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlanError {
    /// A point lies outside the court plus run-off.
    #[error("{what} ({x:.2}, {y:.2}) is outside the court and its run-off")]
    OutsideArea {
        /// Which point.
        what: &'static str,
        /// x, metres.
        x: f64,
        /// y, metres.
        y: f64,
    },
    /// The start lies inside a player's keep-out.
    #[error("the start ({x:.2}, {y:.2}) is inside a player's keep-out disc")]
    StartInKeepOut {
        /// x, metres.
        x: f64,
        /// y, metres.
        y: f64,
    },
    /// A point lies on the net.
    #[error("{what} ({x:.2}, {y:.2}) is on the net")]
    OnNet {
        /// Which point.
        what: &'static str,
        /// x, metres.
        x: f64,
        /// y, metres.
        y: f64,
    },
    /// An argument is out of range.
    #[error("{0}")]
    BadArgument(String),
    /// No path exists.
    #[error("no collision-free path from the start to the ball")]
    NoPath,
}

/// One leg to plan: from `start` to `goal` around the players.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Problem {
    /// Where the robot is, metres.
    pub start: CourtPoint,
    /// Where it must go (the ball), metres.
    pub goal: CourtPoint,
    /// Players' positions, metres (up to 4).
    pub players: Vec<CourtPoint>,
    /// Keep-out radius around each player, metres.
    pub radius_m: f64,
    /// Further discs to avoid (the ground the players hide from the camera, say); they shrink
    /// like the keep-out discs when the start or the goal lies inside.
    #[serde(default)]
    pub obstacles: Vec<Disc>,
}

impl Problem {
    /// The paper's scene (section III): start (0, 7), ball (10.38, 1.85), player (7.64, 1.98),
    /// 2 m keep-out. Straight line 11.59 m; the paper's GA reached 11.90 m.
    pub fn paper_example() -> Self {
        Self {
            start: CourtPoint::new(0.0, 7.0),
            goal: CourtPoint::new(10.38, 1.85),
            players: vec![CourtPoint::new(7.64, 1.98)],
            radius_m: DEFAULT_KEEP_OUT_M,
            obstacles: Vec::new(),
        }
    }

    /// A seeded random valid problem: 1–4 players and the ball anywhere on the court, the start
    /// beside the net on either side (where the paper parks the robot).
    pub fn random(rng: &mut impl rand::Rng) -> Self {
        use rand::RngExt;
        let xm = court::HALF_LENGTH_M;
        let ym = court::HALF_WIDTH_DOUBLES_M;
        loop {
            let n = rng.random_range(1..=4);
            let players: Vec<CourtPoint> = (0..n)
                .map(|_| CourtPoint::new(rng.random_range(-xm..xm), rng.random_range(-ym..ym)))
                .collect();
            let side = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
            let start = CourtPoint::new(rng.random_range(-1.0..3.0), 7.0 * side);
            let goal = CourtPoint::new(rng.random_range(-xm..xm), rng.random_range(-ym..ym));
            let p = Self {
                start,
                goal,
                players,
                radius_m: DEFAULT_KEEP_OUT_M,
                obstacles: Vec::new(),
            };
            if p.validate().is_ok() && goal.x.abs() > 0.1 {
                return p;
            }
        }
    }

    /// Check the problem. The start may not lie inside a full-size keep-out disc; the goal may
    /// (its disc shrinks).
    pub fn validate(&self) -> Result<(), PlanError> {
        if !(self.radius_m.is_finite() && (0.0..=10.0).contains(&self.radius_m)) {
            return Err(PlanError::BadArgument(format!(
                "keep-out radius {} m out of range (0 to 10)",
                self.radius_m
            )));
        }
        if self.players.len() > 4 {
            return Err(PlanError::BadArgument(format!(
                "{} players: at most 4",
                self.players.len()
            )));
        }
        for (what, p) in [("start", self.start), ("ball", self.goal)] {
            if !Court::in_play_area(p) {
                return Err(PlanError::OutsideArea {
                    what,
                    x: p.x,
                    y: p.y,
                });
            }
            if on_net(p) {
                return Err(PlanError::OnNet {
                    what,
                    x: p.x,
                    y: p.y,
                });
            }
        }
        for p in &self.players {
            if !Court::in_play_area(*p) {
                return Err(PlanError::OutsideArea {
                    what: "player",
                    x: p.x,
                    y: p.y,
                });
            }
            if p.distance(self.start) < self.radius_m {
                return Err(PlanError::StartInKeepOut {
                    x: self.start.x,
                    y: self.start.y,
                });
            }
        }
        Ok(())
    }

    /// The keep-out discs with radii shrunk so that start and goal lie outside them.
    pub fn discs(&self) -> Vec<Disc> {
        let shrink = |c: CourtPoint, r: f64| {
            let reach = c.distance(self.goal).min(c.distance(self.start)) - SHRINK_MARGIN_M;
            Disc {
                centre: c,
                radius_m: r.min(reach).max(0.0),
            }
        };
        self.players
            .iter()
            .map(|&c| shrink(c, self.radius_m))
            .chain(self.obstacles.iter().map(|d| shrink(d.centre, d.radius_m)))
            .collect()
    }

    /// True when the net separates start and goal (the path must go round a post).
    pub fn crosses_net(&self) -> bool {
        self.start.x * self.goal.x < 0.0
    }
}

/// True when `p` lies on the net (within the post clearance of the net line between the posts).
pub fn on_net(p: CourtPoint) -> bool {
    p.x.abs() < 0.05 && p.y.abs() <= court::NET_POST_Y_M
}

/// The net posts as discs the path must keep clear of.
pub fn post_discs() -> [Disc; 2] {
    Court::net_posts().map(|c| Disc {
        centre: c,
        radius_m: POST_CLEARANCE_M,
    })
}

/// Distance from `p` to the segment `a`–`b`.
pub fn point_segment_distance(p: CourtPoint, a: CourtPoint, b: CourtPoint) -> f64 {
    crate::geometry::point_segment_distance([p.x, p.y], [a.x, a.y], [b.x, b.y])
}

/// True when segment `a`–`b` crosses the net wall (x = 0 between the posts).
pub fn segment_crosses_net(a: CourtPoint, b: CourtPoint) -> bool {
    if (a.x > 0.0) == (b.x > 0.0) && a.x != 0.0 && b.x != 0.0 {
        return false;
    }
    if (a.x - b.x).abs() < 1e-15 {
        return a.x.abs() < 1e-12
            && (a.y.abs() <= court::NET_POST_Y_M || b.y.abs() <= court::NET_POST_Y_M);
    }
    let t = a.x / (a.x - b.x);
    let y = a.y + t * (b.y - a.y);
    y.abs() <= court::NET_POST_Y_M
}

/// Total length of a polyline, metres (eq 9).
pub fn path_length(path: &[CourtPoint]) -> f64 {
    path.windows(2).map(|w| w[0].distance(w[1])).sum()
}

/// What a safety check found on a path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Safety {
    /// Smallest distance from the path (all of every segment) to a player minus that player's
    /// keep-out radius, metres (positive = clear; +inf with no player).
    pub min_margin_m: f64,
    /// Smallest distance from the path to a player centre, metres.
    pub min_clearance_m: f64,
    /// Number of segments crossing the net wall.
    pub net_crossings: usize,
    /// Whether every vertex and segment stays in the play area (the area is convex, so the
    /// vertices decide).
    pub in_area: bool,
}

impl Safety {
    /// True when the path keeps every keep-out (to a tolerance), never crosses the net, and
    /// stays in the area.
    pub fn ok(&self) -> bool {
        self.min_margin_m >= -1e-6 && self.net_crossings == 0 && self.in_area
    }
}

/// Check a path against the discs, the net and the play area; the segments are checked, not only
/// the vertices.
pub fn check_path(path: &[CourtPoint], discs: &[Disc]) -> Safety {
    let mut min_margin = f64::INFINITY;
    let mut min_clear = f64::INFINITY;
    for w in path.windows(2) {
        for d in discs {
            let dist = point_segment_distance(d.centre, w[0], w[1]);
            min_clear = min_clear.min(dist);
            min_margin = min_margin.min(dist - d.radius_m);
        }
    }
    let net_crossings = path
        .windows(2)
        .filter(|w| segment_crosses_net(w[0], w[1]))
        .count()
        + path
            .windows(2)
            .filter(|w| {
                post_discs()
                    .iter()
                    .any(|d| point_segment_distance(d.centre, w[0], w[1]) < d.radius_m - 1e-6)
            })
            .count();
    Safety {
        min_margin_m: min_margin,
        min_clearance_m: min_clear,
        net_crossings,
        in_area: path.iter().all(|p| Court::in_play_area(*p)),
    }
}

/// The result of planning one leg.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The path to drive, start to goal, metres (GA result, repaired if needed, smoothed).
    pub path_m: Path,
    /// Its length, metres.
    pub length_m: f64,
    /// Length of the GA's best individual before smoothing, metres.
    pub ga_length_m: f64,
    /// The exact optimum's length, metres.
    pub optimal_length_m: f64,
    /// The exact optimum path, metres.
    pub optimal_path_m: Path,
    /// `length_m / optimal_length_m`.
    pub ratio: f64,
    /// Smallest distance from the path to a player, metres.
    pub min_clearance_m: f64,
    /// Generations run.
    pub generations: usize,
    /// True when the GA's best path violated a constraint and was replaced by a repaired path.
    pub repaired: bool,
}

/// Plan one leg with the GA (config `cfg`), then verify, repair if needed, and smooth.
pub fn plan(problem: &Problem, cfg: &GaConfig) -> Result<Plan, PlanError> {
    plan_with_progress(problem, cfg, |_| true)
}

/// As [`plan`], calling `on_generation` after every generation; returning `false` stops the GA
/// early (the best path so far is still verified and returned).
pub fn plan_with_progress(
    problem: &Problem,
    cfg: &GaConfig,
    mut on_generation: impl FnMut(&GenerationReport) -> bool,
) -> Result<Plan, PlanError> {
    problem.validate()?;
    let discs = problem.discs();
    let optimum = shortest_path(problem.start, problem.goal, &discs).ok_or(PlanError::NoPath)?;
    let mut run = GaRun::new(problem, cfg, Some(&optimum.path));
    let mut generations = 0;
    while let Some(report) = run.step() {
        generations = report.generation;
        if !on_generation(&report) {
            break;
        }
    }
    let best = run.best_path();
    let ga_length_m = path_length(&best);
    let (mut path, repaired) = if check_path(&best, &discs).ok() {
        (best, false)
    } else {
        (smooth::repair(&best, &discs, &optimum.path), true)
    };
    path = smooth::smooth(&path, &discs, cfg.smoothing_passes);
    let length_m = path_length(&path);
    let safety = check_path(&path, &discs);
    if !safety.ok() {
        return Err(PlanError::NoPath);
    }
    Ok(Plan {
        length_m,
        ga_length_m,
        optimal_length_m: optimum.length_m,
        ratio: length_m / optimum.length_m.max(1e-9),
        min_clearance_m: safety.min_clearance_m,
        optimal_path_m: optimum.path,
        path_m: path,
        generations,
        repaired,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The net wall blocks segments crossing between the posts and not outside them.
    #[test]
    fn net_crossing() {
        let a = CourtPoint::new(5.0, 0.0);
        assert!(segment_crosses_net(a, CourtPoint::new(-5.0, 1.0)));
        assert!(
            !segment_crosses_net(a, CourtPoint::new(-5.0, 14.0)),
            "passes outside the post"
        );
        assert!(!segment_crosses_net(
            CourtPoint::new(5.0, 7.0),
            CourtPoint::new(-5.0, 7.0)
        ));
        assert!(!segment_crosses_net(a, CourtPoint::new(3.0, 1.0)));
    }

    /// The start inside a keep-out is an error; the goal inside one shrinks the disc.
    #[test]
    fn shrink_and_reject() {
        let p = Problem {
            start: CourtPoint::new(0.5, 7.0),
            goal: CourtPoint::new(7.0, 1.0),
            players: vec![CourtPoint::new(7.5, 1.2)],
            radius_m: 2.0,
            obstacles: Vec::new(),
        };
        assert!(p.validate().is_ok());
        let d = p.discs()[0];
        assert!(
            d.radius_m < 0.6 && d.radius_m > 0.4,
            "shrunk to {}",
            d.radius_m
        );
        let bad = Problem {
            start: CourtPoint::new(7.0, 2.0),
            ..p.clone()
        };
        assert!(matches!(
            bad.validate(),
            Err(PlanError::StartInKeepOut { .. })
        ));
        let out = Problem {
            goal: CourtPoint::new(30.0, 0.0),
            ..p
        };
        assert!(matches!(out.validate(), Err(PlanError::OutsideArea { .. })));
    }

    /// Segment checks catch a chord through a disc even when both ends are outside.
    #[test]
    fn chord_through_disc_is_unsafe() {
        let discs = [Disc {
            centre: CourtPoint::new(5.0, 0.0),
            radius_m: 2.0,
        }];
        let path = vec![CourtPoint::new(3.0, -2.1), CourtPoint::new(7.0, -2.1)];
        assert!(check_path(&path, &discs).ok());
        let path = vec![
            CourtPoint::new(3.0, -2.5),
            CourtPoint::new(5.0, 2.5),
            CourtPoint::new(7.0, -2.5),
        ];
        assert!(!check_path(&path, &discs).ok(), "chord crosses the disc");
    }
}
