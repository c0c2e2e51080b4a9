//! The simulator's scenes: a seeded court with the ball and the robot's start in view and clear
//! of the players, and the player who walks onto the robot's path.

use super::closed_loop::SimError;
use super::scene::{Player, RandomSceneOptions, Scene};
use crate::camera::Camera;
use crate::court::{self, CourtPoint};
use crate::robot::mission::{Mission, MissionConfig};
use crate::world::{Pose, BALL_RADIUS_M, ROBOT_SIZE_M};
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
/// discs.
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
    let clear = |p: CourtPoint, players: &[Player]| {
        players
            .iter()
            .all(|pl| pl.feet_m.distance(p) > keep_out_m + 0.6)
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

/// Smallest image area of the robot's marker the simulator's scenes allow, pixels.
pub const MIN_MARKER_PX: f64 = 60.0;

/// Image area of the marker (the robot's top face inside its rim) at `p`, the smaller of the
/// headings along and across the view, pixels.
pub fn marker_area_px(cam: &Camera, p: CourtPoint) -> f64 {
    let (hl, hw) = (ROBOT_SIZE_M[0] / 2.0 - 0.015, ROBOT_SIZE_M[1] / 2.0 - 0.015);
    let z = ROBOT_SIZE_M[2];
    let mut best = f64::MAX;
    for heading in [0.0f64, std::f64::consts::FRAC_PI_2, 0.8, 2.4] {
        let (s, c) = heading.sin_cos();
        let corners = [(hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw)]
            .map(|(a, b)| cam.project([p.x + a * c - b * s, p.y + a * s + b * c, z]));
        let mut area = 0.0;
        for i in 0..4 {
            let (Some(a), Some(b)) = (corners[i], corners[(i + 1) % 4]) else {
                return 0.0;
            };
            area += a.u * b.v - b.u * a.v;
        }
        best = best.min(0.5 * area.abs());
    }
    best
}

/// Apparent radius of a ball lying at `p`, pixels.
pub fn ball_radius_px(cam: &Camera, p: CourtPoint) -> f64 {
    let c = cam.centre();
    let d = ((p.x - c.x).powi(2) + (p.y - c.y).powi(2) + (BALL_RADIUS_M - c.z).powi(2)).sqrt();
    cam.focal_px * BALL_RADIUS_M / d.max(1e-6)
}

/// A player who will walk onto the robot's path: the target is a path point ahead of the robot
/// (at least the keep-out plus 0.6 m along the path from it, and the keep-out plus 0.1 m from the
/// ball); the player starts 5 m to the side and walks at 1.2 m/s.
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
                let visible = cam.project([from.x, from.y, 0.0]).is_some();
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
