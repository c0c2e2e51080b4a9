//! Frames for the closed loop, rendered quickly: the static background once, then only the
//! rectangles round what moves.

use super::render::{render, render_region};
use super::scene::{Player, Scene};
use crate::court::CourtPoint;
use crate::world::{Pose, BALL_RADIUS_M, ROBOT_SIZE_M};
use image::RgbImage;

/// Renders frames quickly: the static background once, then only the rectangles around the
/// moving objects.
pub(super) struct FrameMaker {
    pub(super) scene: Scene,
    pub(super) base: RgbImage,
    frame: RgbImage,
    dirty: Vec<[u32; 4]>,
    noise_seed: u64,
}

impl FrameMaker {
    pub(super) fn new(scene: Scene) -> Self {
        let base = render(&scene);
        Self {
            frame: base.clone(),
            base,
            scene,
            dirty: Vec::new(),
            noise_seed: 0,
        }
    }

    /// The frame last made by [`frame`](Self::frame).
    pub(super) fn current(&self) -> &RgbImage {
        &self.frame
    }

    /// The static scene changed everywhere: render the background again.
    pub(super) fn set_background(&mut self, scene: Scene) {
        self.scene = scene;
        self.base = render(&self.scene);
        self.frame = self.base.clone();
        self.dirty.clear();
    }

    /// The static scene changed around `at` (a ball picked up or put down): re-render that part
    /// of the background.
    pub(super) fn set_static(&mut self, scene: Scene, at: CourtPoint) {
        self.scene = scene;
        if let Some(r) = Self::rect(&self.scene, at, 0.3, 2.0 * BALL_RADIUS_M) {
            self.noise_seed += 1;
            let (patch, r) =
                render_region(&self.scene, r, self.scene.seed ^ (self.noise_seed << 20));
            image::imageops::replace(&mut self.base, &patch, i64::from(r[0]), i64::from(r[1]));
            image::imageops::replace(&mut self.frame, &patch, i64::from(r[0]), i64::from(r[1]));
        }
    }

    /// Image rectangle of an object standing at `centre` (a box `half_m` around it, `top_m`
    /// high) and its shadow on the ground, plus a margin for the blur.
    fn rect(scene: &Scene, centre: CourtPoint, half_m: f64, top_m: f64) -> Option<[u32; 4]> {
        let cam = &scene.camera;
        let (sa, ca) = scene.sun_azimuth_deg.to_radians().sin_cos();
        let el = scene.sun_elevation_deg.to_radians().max(0.1);
        // The shadow of the top falls this far from the foot, away from the sun.
        let reach = top_m / el.tan();
        let (sx, sy) = (-ca * reach, -sa * reach);
        let mut b = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
        let mut any = false;
        for dx in [-half_m, half_m] {
            for dy in [-half_m, half_m] {
                for (z, ox, oy) in [(0.0, 0.0, 0.0), (top_m, 0.0, 0.0), (0.0, sx, sy)] {
                    if let Some(q) = cam.project([centre.x + dx + ox, centre.y + dy + oy, z]) {
                        b = [b[0].min(q.u), b[1].min(q.v), b[2].max(q.u), b[3].max(q.v)];
                        any = true;
                    }
                }
            }
        }
        let (w, h) = (f64::from(cam.width), f64::from(cam.height));
        if !any || b[2] < 0.0 || b[3] < 0.0 || b[0] > w || b[1] > h {
            return None;
        }
        let c = |x: f64, m: f64| x.clamp(0.0, m) as u32;
        Some([
            c(b[0] - 3.0, w),
            c(b[1] - 3.0, h),
            c(b[2] + 4.0, w),
            c(b[3] + 4.0, h),
        ])
    }

    /// The frame with the moving objects drawn: the robot, a carried ball, walking players.
    pub(super) fn frame(
        &mut self,
        robot: Pose,
        carried: Option<CourtPoint>,
        walkers: &[Player],
    ) -> &RgbImage {
        // Restore last frame's rectangles.
        for r in self.dirty.drain(..) {
            for y in r[1]..r[3] {
                for x in r[0]..r[2] {
                    self.frame.put_pixel(x, y, *self.base.get_pixel(x, y));
                }
            }
        }
        let mut s = self.scene.clone();
        s.robot = Some(robot);
        if let Some(b) = carried {
            s.balls.push(b);
        }
        s.players.extend_from_slice(walkers);
        let mut rects = Vec::new();
        // Robot (any heading fits in its circumscribed square) and its shadow.
        let half = 0.5 * ROBOT_SIZE_M[0].hypot(ROBOT_SIZE_M[1]) + 0.01;
        rects.extend(Self::rect(&s, robot.point(), half, ROBOT_SIZE_M[2]));
        if let Some(b) = carried {
            rects.extend(Self::rect(&s, b, BALL_RADIUS_M + 0.01, 2.0 * BALL_RADIUS_M));
        }
        for w in walkers {
            rects.extend(Self::rect(&s, w.feet_m, 0.6, w.height_m + 0.1));
        }
        for r in rects {
            self.noise_seed += 1;
            let (patch, r) = render_region(&s, r, self.scene.seed ^ (self.noise_seed << 20));
            image::imageops::replace(&mut self.frame, &patch, i64::from(r[0]), i64::from(r[1]));
            self.dirty.push(r);
        }
        &self.frame
    }
}
