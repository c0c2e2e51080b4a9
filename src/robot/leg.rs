//! Planning one leg of a retrieval round the people on court: the keep-out grown by each
//! person's uncertainty, the planning margin on top, the ground each person hides from the
//! camera, and a step straight out of a margin the robot already stands in.
//!
//! A robot halted close to a person (just outside the keep-out, inside the margin) used to be
//! planned a path hugging the margin shrunk to where it stood: its arc lay within millimetres of
//! the disc the halt rule checks, so the tracker's jitter halted it again at once, and a path
//! that close left no room for the person's true place either. Stepping out first (straight
//! away from the person) keeps the rest of the leg a whole margin clear.

use crate::court::{Court, CourtPoint};
use crate::planning::{check_path, plan, Disc, GaConfig, Path, Problem};
use crate::world::Person;

/// Tallest player assumed when working out what a player hides from the camera, metres.
pub const PLAYER_HEIGHT_M: f64 = 1.95;
/// Half the width a player hides from the camera (arms included), metres.
pub const PLAYER_HALF_WIDTH_M: f64 = 0.35;
/// How far beyond a person's planning margin a step out of it ends, metres.
pub const STEP_OUT_BEYOND_M: f64 = 0.05;

/// How far the planner keeps from people.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margins {
    /// Keep-out radius round a person, metres.
    pub keep_out_m: f64,
    /// Extra radius the planner keeps on top of the (grown) keep-out, metres.
    pub plan_margin_m: f64,
    /// The keep-out grows by this many of the person's position σ.
    pub keep_out_sigmas: f64,
}

impl Margins {
    /// A person's keep-out radius: the configured one grown with how unsure their place is.
    pub fn keep_out_of(&self, p: &Person) -> f64 {
        self.keep_out_m + self.keep_out_sigmas * p.sigma_m.max(0.0)
    }

    /// The radius the planner keeps from a person when it has room: the grown keep-out and the
    /// margin.
    pub fn planned_of(&self, p: &Person) -> f64 {
        self.keep_out_of(p) + self.plan_margin_m
    }
}

/// Discs covering the ground a standing player hides from a camera at `camera_m`, out to
/// `max_m` behind the player (so the robot stays in sight). The wedge starts at the keep-out
/// edge (inside it the keep-out rules), is a body with arms wide at the player and widens with
/// distance, and each disc adds the robot's half-length.
pub fn occlusion_discs(
    player: CourtPoint,
    camera_m: [f64; 3],
    keep_out_m: f64,
    max_m: f64,
) -> Vec<Disc> {
    let (cx, cy, ch) = (camera_m[0], camera_m[1], camera_m[2]);
    let d = (player.x - cx).hypot(player.y - cy);
    if d < 0.5 {
        return Vec::new();
    }
    let (ux, uy) = ((player.x - cx) / d, (player.y - cy) / d);
    // Ground hidden behind the head: out to d·H/(H−h) from the camera when the camera is higher.
    let behind = if ch > PLAYER_HEIGHT_M + 0.05 {
        (d * ch / (ch - PLAYER_HEIGHT_M) - d).min(max_m)
    } else {
        max_m
    };
    let mut out = Vec::new();
    let mut s = (keep_out_m - 0.3).max(0.0);
    while s <= behind {
        let r = PLAYER_HALF_WIDTH_M * (d + s) / d + 0.15;
        let c = CourtPoint::new(player.x + ux * s, player.y + uy * s);
        if !Court::in_play_area(c) {
            break;
        }
        out.push(Disc {
            centre: c,
            radius_m: r,
        });
        s += r;
    }
    out
}

/// What a leg keeps clear of besides the people: the camera (whose view each person blocks) and
/// the walls round the ground where the camera can follow the robot ([`super::view`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct Sight<'a> {
    /// The camera's centre, court metres.
    pub camera_m: Option<[f64; 3]>,
    /// Discs just outside the ground the camera follows the robot on.
    pub walls: &'a [Disc],
}

/// The planning problem of a leg from `from` to `to`: every person's keep-out plus the margin,
/// the margin giving way where `from` already stands inside it (never the keep-out); a keep-out
/// grown by its person's σ as an obstacle of its own (with the same margin, giving way the same
/// way); with a camera, the ground each person hides from it; and the walls of `sight`.
pub fn leg_problem(
    m: &Margins,
    sight: Sight<'_>,
    from: CourtPoint,
    to: CourtPoint,
    players: &[Person],
) -> Problem {
    let nearest = players
        .iter()
        .map(|p| p.feet_m.distance(from))
        .fold(f64::INFINITY, f64::min);
    let radius_m = (m.keep_out_m + m.plan_margin_m)
        .min(nearest - 0.05)
        .max(m.keep_out_m);
    let mut obstacles: Vec<Disc> = players
        .iter()
        .map(|p| {
            let grown = m.keep_out_of(p);
            let r = m
                .planned_of(p)
                .min(p.feet_m.distance(from) - 0.05)
                .max(grown);
            Disc {
                centre: p.feet_m,
                radius_m: r,
            }
        })
        .filter(|d| d.radius_m > radius_m)
        .collect();
    obstacles.extend_from_slice(sight.walls);
    if let Some(c) = sight.camera_m {
        obstacles.extend(players.iter().flat_map(|p| {
            // Where the person stands is known to σ: so is the ground they hide.
            let grow_m = m.keep_out_sigmas * p.sigma_m.max(0.0);
            occlusion_discs(p.feet_m, c, m.keep_out_m, 12.0)
                .into_iter()
                .map(move |d| Disc {
                    radius_m: d.radius_m + grow_m,
                    ..d
                })
        }));
    }
    Problem {
        start: from,
        goal: to,
        players: players.iter().map(|p| p.feet_m).collect(),
        radius_m,
        obstacles,
    }
}

/// Where to step out to first when `from` lies inside the planning margin of a person: straight
/// away from the nearest such person to just beyond their margin. `None` when `from` is in no
/// margin, when the goal lies deeper in that person's margin than `from` (the leg must go in
/// anyway), or when the step's ground is not free (outside the play area, across the net, in
/// another person's margin, in ground someone hides from the camera or beyond a wall).
pub fn step_out(
    m: &Margins,
    sight: Sight<'_>,
    from: CourtPoint,
    to: CourtPoint,
    players: &[Person],
) -> Option<CourtPoint> {
    let p = players
        .iter()
        .filter(|p| p.feet_m.distance(from) < m.planned_of(p))
        .min_by(|a, b| a.feet_m.distance(from).total_cmp(&b.feet_m.distance(from)))?;
    let d = p.feet_m.distance(from);
    if d < 1e-6 || to.distance(p.feet_m) < m.planned_of(p) {
        return None;
    }
    let reach = m.planned_of(p) + STEP_OUT_BEYOND_M;
    let out = CourtPoint::new(
        p.feet_m.x + (from.x - p.feet_m.x) * reach / d,
        p.feet_m.y + (from.y - p.feet_m.y) * reach / d,
    );
    // The step itself keeps clear of everything the leg from `from` keeps clear of…
    let here = leg_problem(m, sight, from, to, players);
    if !check_path(&[from, out], &here.discs()).ok() {
        return None;
    }
    // …and ends outside every margin and hidden ground at their full size.
    let there = leg_problem(m, sight, out, to, players);
    let free = players
        .iter()
        .all(|q| q.feet_m.distance(out) >= m.planned_of(q))
        && there
            .obstacles
            .iter()
            .all(|o| o.centre.distance(out) >= o.radius_m);
    free.then_some(out)
}

/// Plan a leg with the GA: out of a margin the robot stands in first when there is room
/// ([`step_out`]), else straight from where it stands. `None` when no safe path exists.
pub fn plan_leg(
    m: &Margins,
    sight: Sight<'_>,
    from: CourtPoint,
    to: CourtPoint,
    players: &[Person],
    ga: &GaConfig,
) -> Option<Path> {
    if let Some(out) = step_out(m, sight, from, to, players) {
        if let Ok(p) = plan(&leg_problem(m, sight, out, to, players), ga) {
            let mut path = vec![from];
            path.extend(p.path_m);
            return Some(path);
        }
    }
    plan(&leg_problem(m, sight, from, to, players), ga)
        .ok()
        .map(|p| p.path_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    const M: Margins = Margins {
        keep_out_m: 2.0,
        plan_margin_m: 0.3,
        keep_out_sigmas: 2.0,
    };

    fn person(x: f64, y: f64, sigma_m: f64) -> Person {
        Person {
            id: 1,
            feet_m: CourtPoint::new(x, y),
            velocity_mps: [0.0; 2],
            sigma_m,
        }
    }

    /// The distance from `c` to the path `path` after its first `skip` segments.
    fn clearance(path: &[CourtPoint], skip: usize, c: CourtPoint) -> f64 {
        path.windows(2)
            .skip(skip)
            .map(|w| crate::planning::point_segment_distance(c, w[0], w[1]))
            .fold(f64::INFINITY, f64::min)
    }

    /// Halted 2.29 m from a person (σ 7.5 cm: keep-out 2.15 m, margin to 2.45 m) with the goal
    /// beyond them: the leg steps straight out to 2.5 m, then keeps the whole margin; planned
    /// from where the robot stands it would hug the disc shrunk to 2.24 m.
    #[test]
    fn a_robot_inside_the_margin_steps_out_before_going_round() {
        let p = person(8.86, 3.18, 0.075);
        let from = CourtPoint::new(10.73, 1.86);
        let to = CourtPoint::new(5.03, 5.72);
        let ga = GaConfig::default();
        let path = plan_leg(&M, Sight::default(), from, to, &[p], &ga).expect("a path");
        assert_eq!(path[0], from);
        let out = path[1];
        assert!(
            (out.distance(p.feet_m) - 2.5).abs() < 1e-9,
            "steps out to 2.5 m: {out:?}"
        );
        // Straight away from the person: the step never comes closer than where it starts.
        let step = crate::planning::point_segment_distance(p.feet_m, from, out);
        assert!((step - from.distance(p.feet_m)).abs() < 1e-9);
        let rest = clearance(&path, 1, p.feet_m);
        assert!(
            rest >= 2.45 - 1e-6,
            "the rest keeps the margin: {rest:.3} m"
        );
        // Without the step, the same leg keeps only the shrunk disc.
        let hug = plan(&leg_problem(&M, Sight::default(), from, to, &[p]), &ga).expect("a path");
        let hugged = clearance(&hug.path_m, 0, p.feet_m);
        assert!(
            hugged < 2.3,
            "planned from inside the margin: {hugged:.3} m"
        );
    }

    /// No step out when the robot is in no margin, when the goal lies deeper in the margin, or
    /// when the step would leave the play area.
    #[test]
    fn no_step_out_where_it_cannot_help() {
        let p = person(8.0, 3.0, 0.0);
        let to = CourtPoint::new(2.0, 3.0);
        // Outside the 2.3 m margin.
        assert_eq!(
            step_out(&M, Sight::default(), CourtPoint::new(8.0, 5.4), to, &[p]),
            None
        );
        // The goal 2.1 m from the person.
        let near_goal = CourtPoint::new(8.0, 0.9);
        assert_eq!(
            step_out(
                &M,
                Sight::default(),
                CourtPoint::new(8.0, 5.2),
                near_goal,
                &[p]
            ),
            None
        );
        // Out of the run-off: a person by the back fence with the robot behind them.
        let by_fence = person(16.0, 0.0, 0.0);
        let behind = CourtPoint::new(18.2, 0.0);
        assert!(Court::in_play_area(behind) && !Court::in_play_area(CourtPoint::new(18.35, 0.0)));
        assert_eq!(
            step_out(&M, Sight::default(), behind, to, &[by_fence]),
            None
        );
        // Inside the margin with room: steps out.
        let s =
            step_out(&M, Sight::default(), CourtPoint::new(8.0, 5.2), to, &[p]).expect("a step");
        assert!((s.distance(p.feet_m) - 2.35).abs() < 1e-9, "{s:?}");
    }
}
