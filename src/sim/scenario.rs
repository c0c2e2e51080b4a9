//! The simulator's scenes: a seeded court with the ball and the robot's start in view and clear
//! of the players, and the player who walks onto the robot's path.

use super::closed_loop::SimError;
use super::scene::{Player, RandomSceneOptions, Scene};
use crate::camera::Camera;
use crate::court::{self, CourtPoint};
use crate::planning::Disc;
use crate::robot::leg::occlusion_discs;
use crate::robot::mission::{Mission, MissionConfig};
pub use crate::robot::view::{marker_area_px, MIN_MARKER_PX};
use crate::world::{Pose, BALL_RADIUS_M};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A scene for the simulator: the static court (ball, players, no robot), the robot's start
/// pose (also the drop point), all visible to the camera.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The scene without the robot.
    pub scene: Scene,
    /// The robot's start pose.
    pub start: Pose,
}

/// A seeded random scenario: a random viewpoint and surface, the ball and the robot's start in
/// view, `min_leg_m` to `min_leg_m + 7` m apart (at least 3 m), clear of the players' keep-out
/// discs and of the ground they hide from the camera.
///
/// # Errors
/// No valid placement for this seed.
pub fn scenario(
    seed: u64,
    width: u32,
    height: u32,
    keep_out_m: f64,
    min_leg_m: f64,
) -> Result<Scenario, SimError> {
    let mut scene = Scene::random(
        seed,
        width,
        height,
        RandomSceneOptions {
            balls: Some(0),
            ..RandomSceneOptions::default()
        },
    );
    // Frames in the loop are raw (no JPEG) so the re-rendered patches match the background.
    scene.jpeg_quality = None;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x513c_e4a1);
    let cam = scene.camera;
    let in_view = |p: CourtPoint, m: f64| {
        cam.project([p.x, p.y, 0.0]).is_some_and(|q| {
            q.u > m * f64::from(width)
                && q.u < (1.0 - m) * f64::from(width)
                && q.v > m * f64::from(height)
                && q.v < (1.0 - m) * f64::from(height)
        })
    };
    // Clear of the players' keep-out and not hidden behind one of them from the camera (the
    // ground their bodies hide, as the planner keeps out of it).
    let c = cam.centre();
    let hidden: Vec<Disc> = scene
        .players
        .iter()
        .flat_map(|pl| occlusion_discs(pl.feet_m, [c.x, c.y, c.z], keep_out_m, 40.0))
        .collect();
    let clear = |p: CourtPoint, players: &[Player]| {
        players
            .iter()
            .all(|pl| pl.feet_m.distance(p) > keep_out_m + 0.6)
            && hidden.iter().all(|d| d.centre.distance(p) > d.radius_m)
    };
    for _ in 0..2000 {
        let draw = |rng: &mut ChaCha8Rng| {
            CourtPoint::new(
                rng.random_range(0.8..court::HALF_LENGTH_M + 0.5),
                rng.random_range(
                    -court::HALF_WIDTH_DOUBLES_M - 0.5..court::HALF_WIDTH_DOUBLES_M + 0.5,
                ),
            )
        };
        let (ball, start) = (draw(&mut rng), draw(&mut rng));
        let d = ball.distance(start);
        if !(min_leg_m..=min_leg_m.max(3.0) + 7.0).contains(&d)
            || !in_view(ball, 0.1)
            || !in_view(start, 0.1)
            || !clear(ball, &scene.players)
            || !clear(start, &scene.players)
            || !court::Court::in_play_area(ball)
            || !court::Court::in_play_area(start)
        {
            continue;
        }
        // The midpoint stays in view too, and the camera sees the marker and the ball well
        // enough: the marker's top face covers at least `MIN_MARKER_PX` pixels at both ends, the
        // ball is at least 5 px across.
        let mid = CourtPoint::new(0.5 * (ball.x + start.x), 0.5 * (ball.y + start.y));
        if !in_view(mid, 0.08)
            || marker_area_px(&cam, start) < MIN_MARKER_PX
            || marker_area_px(&cam, ball) < MIN_MARKER_PX
            || ball_radius_px(&cam, ball) < 2.5
        {
            continue;
        }
        scene.balls = vec![ball];
        let heading_rad = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        return Ok(Scenario {
            scene,
            start: Pose {
                x_m: start.x,
                y_m: start.y,
                heading_rad,
            },
        });
    }
    Err(SimError::Scene(format!(
        "seed {seed}: no placement of the ball and the robot in view"
    )))
}

/// Apparent radius of a ball lying at `p`, pixels.
pub fn ball_radius_px(cam: &Camera, p: CourtPoint) -> f64 {
    let c = cam.centre();
    let d = ((p.x - c.x).powi(2) + (p.y - c.y).powi(2) + (BALL_RADIUS_M - c.z).powi(2)).sqrt();
    cam.focal_px * BALL_RADIUS_M / d.max(1e-6)
}

/// A player who will walk onto the robot's path: the target is a path point ahead of the robot
/// (at least the keep-out plus 0.6 m along the path from it, and the keep-out plus 0.1 m from the
/// ball); the player starts 5 m to the side, feet and head in the frame, and walks at 1.2 m/s.
pub(super) fn walker_for(
    mission: &Mission,
    pose: &Pose,
    players: &[Player],
    cfg: &MissionConfig,
    cam: &Camera,
) -> Option<(Player, CourtPoint)> {
    let rem = mission.remaining(pose);
    let mut along = 0.0;
    for w in rem.windows(2) {
        let seg = w[0].distance(w[1]);
        let n = (seg / 0.1).ceil().max(1.0) as usize;
        for i in 0..n {
            let k = i as f64 / n as f64;
            let q = CourtPoint::new(
                w[0].x + k * (w[1].x - w[0].x),
                w[0].y + k * (w[1].y - w[0].y),
            );
            let s = along + k * seg;
            if s < cfg.keep_out_m + 0.6 || q.distance(mission.ball) < cfg.keep_out_m + 0.1 {
                continue;
            }
            let dir = ((w[1].y - w[0].y).atan2(w[1].x - w[0].x)) + std::f64::consts::FRAC_PI_2;
            for sgn in [1.0, -1.0] {
                let from =
                    CourtPoint::new(q.x + sgn * 5.0 * dir.cos(), q.y + sgn * 5.0 * dir.sin());
                let far_from_robot = crate::planning::point_segment_distance(pose.point(), from, q)
                    > cfg.keep_out_m + 1.0;
                // In the frame from the start, feet and head, so the tracker can see them come.
                let visible = [0.0, 1.8].iter().all(|&z| {
                    cam.project([from.x, from.y, z]).is_some_and(|q| {
                        let (w, h) = (f64::from(cam.width), f64::from(cam.height));
                        q.u > 0.05 * w && q.u < 0.95 * w && q.v > 0.0 && q.v < 0.95 * h
                    })
                });
                if court::Court::in_play_area(from)
                    && far_from_robot
                    && visible
                    && players.iter().all(|p| p.feet_m.distance(from) > 1.0)
                {
                    let p = Player {
                        feet_m: from,
                        height_m: 1.8,
                        facing_deg: 0.0,
                        shirt: [200, 30, 40],
                        shorts: [30, 30, 35],
                        skin: [214, 160, 120],
                        hair: [40, 30, 25],
                    };
                    return Some((p, q));
                }
            }
        }
        along += seg;
    }
    None
}

/// Move `p` up to `step_m` towards `target`, facing where it goes.
pub(super) fn walk(p: &mut Player, target: CourtPoint, step_m: f64) {
    let d = target.distance(p.feet_m);
    if d > 1e-6 {
        let k = (step_m / d).min(1.0);
        p.feet_m = CourtPoint::new(
            p.feet_m.x + k * (target.x - p.feet_m.x),
            p.feet_m.y + k * (target.y - p.feet_m.y),
        );
        p.facing_deg = (target.y - p.feet_m.y)
            .atan2(target.x - p.feet_m.x)
            .to_degrees();
    }
}

/// Where a walker standing at `at` (who came from `origin`) walks off to: back where they came
/// from or on across, whichever way keeps further from the robot at `robot`; `None` (they wait)
/// while both ways pass within half a metre of the robot's keep-out and more than 5 cm closer to
/// the robot than they stand.
pub(super) fn walk_off(
    at: CourtPoint,
    origin: CourtPoint,
    robot: CourtPoint,
    keep_out_m: f64,
) -> Option<CourtPoint> {
    let across = CourtPoint::new(2.0 * at.x - origin.x, 2.0 * at.y - origin.y);
    [origin, across]
        .into_iter()
        .filter(|p| court::Court::in_play_area(*p))
        .map(|p| (p, crate::planning::point_segment_distance(robot, at, p)))
        .filter(|(_, d)| *d >= (keep_out_m + 0.5).min(robot.distance(at)) - 0.05)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(p, _)| p)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The walker walks off the way that keeps further from the robot, and waits while both ways
    /// pass within half a metre of its keep-out and closer than they stand.
    #[test]
    fn the_walker_walks_off_away_from_the_robot() {
        let (at, origin) = (CourtPoint::new(5.0, 0.0), CourtPoint::new(5.0, 5.0));
        // The robot beside where they came from: they walk on across.
        let to = walk_off(at, origin, CourtPoint::new(8.0, 4.0), 2.0);
        assert_eq!(to, Some(CourtPoint::new(5.0, -5.0)));
        // The robot on the far side: back where they came from.
        let to = walk_off(at, origin, CourtPoint::new(8.0, -4.0), 2.0);
        assert_eq!(to, Some(origin));
        // By the side fence (on across is out of the run-off), with the robot just off their way
        // back: they wait.
        let (by_fence, from) = (CourtPoint::new(5.0, 8.0), CourtPoint::new(5.0, 3.0));
        assert_eq!(
            walk_off(by_fence, from, CourtPoint::new(7.3, 5.4), 2.0),
            None
        );
        assert_eq!(
            walk_off(by_fence, from, CourtPoint::new(9.0, 5.4), 2.0),
            Some(from)
        );
        // The robot halted 2.2 m away, beside them: either way leads away; the farther is taken.
        let to = walk_off(at, origin, CourtPoint::new(7.2, 0.2), 2.0);
        assert_eq!(to, Some(CourtPoint::new(5.0, -5.0)));
        // By the fence with the robot 2.32 m away, square to the way back (which passes it a
        // millimetre closer than they stand): back.
        let (by_fence2, from2) = (CourtPoint::new(5.23, -5.63), CourtPoint::new(5.42, -0.63));
        let robot = CourtPoint::new(7.55, -5.69);
        assert_eq!(walk_off(by_fence2, from2, robot, 2.0), Some(from2));
        // Walking: 1.2 m/s for a second, facing the way.
        let mut p = Player {
            feet_m: at,
            height_m: 1.8,
            facing_deg: 0.0,
            shirt: [0; 3],
            shorts: [0; 3],
            skin: [0; 3],
            hair: [0; 3],
        };
        for _ in 0..30 {
            walk(&mut p, origin, 1.2 / 30.0);
        }
        assert!((p.feet_m.y - 1.2).abs() < 1e-9 && (p.facing_deg - 90.0).abs() < 1e-9);
    }
}
