//! Robot tracking: find the two-colour marker on top of the robot (front magenta, rear cyan) in a
//! frame, turn it into a pose in court metres through the calibration, and filter the poses with a
//! Kalman filter (constant velocity for the position, constant turn rate for the heading).
//!
//! The marker gives the heading even when the robot stands still: the heading is the direction
//! from the rear half's centroid to the front half's, both back-projected onto the plane of the
//! marker (the top of the robot, `marker_height_m` above the ground).

mod marker;

pub use marker::{find_marker, pose_from_marker, search_window, MarkerConfig, MarkerDetection};

use crate::camera::Camera;
use crate::world::{wrap, Pose};
use image::RgbImage;
use serde::{Deserialize, Serialize};

/// Noise levels of [`PoseFilter`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FilterConfig {
    /// Acceleration noise, m/s² (white, per axis).
    pub accel_noise: f64,
    /// Angular acceleration noise, rad/s².
    pub angular_noise: f64,
    /// Position measurement noise, metres (1 σ).
    pub position_sigma_m: f64,
    /// Heading measurement noise, radians (1 σ).
    pub heading_sigma_rad: f64,
    /// Measurements further than this many σ from the prediction are rejected.
    pub gate_sigma: f64,
}

impl Default for FilterConfig {
    fn default() -> Self {
        Self {
            accel_noise: 1.0,
            angular_noise: 6.0,
            position_sigma_m: 0.02,
            heading_sigma_rad: 0.08,
            gate_sigma: 6.0,
        }
    }
}

/// A 1-D constant-velocity Kalman filter (state: value, rate).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Kf1 {
    x: [f64; 2],
    p: [[f64; 2]; 2],
}

impl Kf1 {
    fn new(x0: f64, var0: f64) -> Self {
        Self {
            x: [x0, 0.0],
            p: [[var0, 0.0], [0.0, 1.0]],
        }
    }

    fn predict(&mut self, dt: f64, q: f64) {
        let [x, v] = self.x;
        self.x = [x + v * dt, v];
        let p = self.p;
        // F P Fᵀ + Q with F = [[1, dt], [0, 1]] and Q from white acceleration of density q².
        let p00 = p[0][0] + dt * (p[1][0] + p[0][1]) + dt * dt * p[1][1];
        let p01 = p[0][1] + dt * p[1][1];
        let p11 = p[1][1];
        let q2 = q * q;
        self.p = [
            [p00 + q2 * dt.powi(4) / 4.0, p01 + q2 * dt.powi(3) / 2.0],
            [p01 + q2 * dt.powi(3) / 2.0, p11 + q2 * dt * dt],
        ];
    }

    /// Innovation and its variance for a measurement with variance `r`.
    fn innovation(&self, z: f64, r: f64) -> (f64, f64) {
        (z - self.x[0], self.p[0][0] + r)
    }

    fn update_with(&mut self, y: f64, r: f64) {
        let s = self.p[0][0] + r;
        let k = [self.p[0][0] / s, self.p[1][0] / s];
        self.x[0] += k[0] * y;
        self.x[1] += k[1] * y;
        let p = self.p;
        self.p = [
            [(1.0 - k[0]) * p[0][0], (1.0 - k[0]) * p[0][1]],
            [p[1][0] - k[1] * p[0][0], p[1][1] - k[1] * p[0][1]],
        ];
    }
}

/// Consecutive headings the gate turned away that agree with each other (within
/// [`HEADING_AGREE_RAD`] of one another) restart the heading from the last of them: the marker
/// is read right and the filter has lost the turn (a robot spinning on the spot faster than its
/// turn rate can follow), not a mis-paired marker, which does not agree with itself frame after
/// frame.
const HEADING_AGREE_FRAMES: usize = 3;

/// See [`HEADING_AGREE_FRAMES`], radians.
const HEADING_AGREE_RAD: f64 = 0.6;

/// The turn rate's variance when the heading restarts, (rad/s)²: unknown, the next frames
/// measure it.
const RESTART_RATE_VAR: f64 = 4.0;

/// Kalman filter of the robot's pose: x and y with constant velocity, heading with constant turn
/// rate (its innovation wrapped to ±π). Measurements far from the prediction are gated out.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseFilter {
    cfg: FilterConfig,
    x: Kf1,
    y: Kf1,
    heading: Kf1,
    /// The headings the gate turned away since it last let one through (the latest
    /// [`HEADING_AGREE_FRAMES`]).
    turned_away: Vec<f64>,
    /// Seconds since the last accepted measurement.
    pub since_measurement_s: f64,
}

impl PoseFilter {
    /// Start from a first measurement.
    pub fn new(first: Pose, cfg: FilterConfig) -> Self {
        let pv = cfg.position_sigma_m.powi(2);
        let hv = cfg.heading_sigma_rad.powi(2);
        Self {
            cfg,
            x: Kf1::new(first.x_m, pv),
            y: Kf1::new(first.y_m, pv),
            heading: Kf1::new(first.heading_rad, hv),
            turned_away: Vec::new(),
            since_measurement_s: 0.0,
        }
    }

    /// Advance the state `dt_s` seconds.
    pub fn predict(&mut self, dt_s: f64) {
        self.x.predict(dt_s, self.cfg.accel_noise);
        self.y.predict(dt_s, self.cfg.accel_noise);
        self.heading.predict(dt_s, self.cfg.angular_noise);
        self.heading.x[0] = wrap(self.heading.x[0]);
        self.since_measurement_s += dt_s;
    }

    /// Fuse a measured pose; returns false when it was gated out as an outlier.
    pub fn update(&mut self, z: Pose) -> bool {
        let pr = self.cfg.position_sigma_m.powi(2);
        let hr = self.cfg.heading_sigma_rad.powi(2);
        let (yx, sx) = self.x.innovation(z.x_m, pr);
        let (yy, sy) = self.y.innovation(z.y_m, pr);
        let (yh, sh) = self.heading.innovation(z.heading_rad, hr);
        let yh = wrap(yh);
        let g = self.cfg.gate_sigma.powi(2);
        if yx * yx / sx + yy * yy / sy > 2.0 * g {
            return false;
        }
        self.x.update_with(yx, pr);
        self.y.update_with(yy, pr);
        // A heading far off (a mis-paired marker) leaves the heading alone but keeps the position,
        // unless the last few agree (see `HEADING_AGREE_FRAMES`).
        if yh * yh / sh <= g {
            self.heading.update_with(yh, hr);
            self.heading.x[0] = wrap(self.heading.x[0]);
            self.turned_away.clear();
        } else {
            self.turned_away.push(z.heading_rad);
            let n = self.turned_away.len();
            if n > HEADING_AGREE_FRAMES {
                self.turned_away.drain(..n - HEADING_AGREE_FRAMES);
            }
            let seen = &self.turned_away;
            let agree = seen.len() == HEADING_AGREE_FRAMES
                && seen
                    .iter()
                    .all(|a| seen.iter().all(|b| wrap(a - b).abs() <= HEADING_AGREE_RAD));
            if agree {
                self.heading = Kf1 {
                    x: [wrap(z.heading_rad), 0.0],
                    p: [[hr, 0.0], [0.0, RESTART_RATE_VAR]],
                };
                self.turned_away.clear();
            }
        }
        self.since_measurement_s = 0.0;
        true
    }

    /// The filtered pose.
    pub fn pose(&self) -> Pose {
        Pose {
            x_m: self.x.x[0],
            y_m: self.y.x[0],
            heading_rad: self.heading.x[0],
        }
    }

    /// Filtered speed over the ground, m/s.
    pub fn speed_mps(&self) -> f64 {
        self.x.x[1].hypot(self.y.x[1])
    }

    /// One-σ position uncertainty, metres.
    pub fn position_sigma_m(&self) -> f64 {
        (0.5 * (self.x.p[0][0] + self.y.p[0][0])).sqrt()
    }
}

/// How long after the marker was last seen the whole frame is still searched on every frame,
/// seconds.
pub const SEARCH_EVERY_FRAME_S: f64 = 1.0;

/// After that (and before the robot was ever seen), the whole frame is searched on every this
/// many frames: the first frame the robot is in view plus at most two (at 15 fps 0.13 s).
pub const WHOLE_FRAME_EVERY: u64 = 3;

/// Marker detection plus filtering, frame after frame: searches a window around the prediction
/// and falls back to the whole frame when the robot is lost.
#[derive(Debug, Clone)]
pub struct RobotTracker {
    /// Camera used to place the marker on the court.
    pub camera: Camera,
    /// Marker colours and geometry.
    pub marker: MarkerConfig,
    /// Filter noise levels.
    pub filter_cfg: FilterConfig,
    filter: Option<PoseFilter>,
    /// Frames since the marker was last found (or since the start).
    unseen_frames: u64,
    /// The last frame's detection (None when the marker was not seen).
    pub last_detection: Option<MarkerDetection>,
}

impl RobotTracker {
    /// A tracker for frames from `camera`.
    pub fn new(camera: Camera) -> Self {
        Self {
            camera,
            marker: MarkerConfig::default(),
            filter_cfg: FilterConfig::default(),
            filter: None,
            unseen_frames: 0,
            last_detection: None,
        }
    }

    /// Process one frame taken `dt_s` after the previous one; returns the filtered pose, or None
    /// while the robot has never been seen.
    pub fn track(&mut self, img: &RgbImage, dt_s: f64) -> Option<Pose> {
        if let Some(f) = &mut self.filter {
            f.predict(dt_s);
        }
        let roi = self
            .filter
            .as_ref()
            .filter(|f| f.since_measurement_s < 0.5)
            .and_then(|f| {
                search_window(&self.camera, &f.pose(), 0.45 + 0.5 * f.since_measurement_s)
            });
        // The window with the marker's colours, then with the window's pale rear half, then the
        // whole frame.
        let cam = Some(&self.camera);
        let det = roi
            .and_then(|r| {
                find_marker(img, Some(r), cam, &self.marker)
                    .or_else(|| find_marker(img, Some(r), cam, &self.marker.in_window()))
            })
            .or_else(|| {
                // A robot just lost is looked for over the whole frame on every frame; once it
                // has been out of sight for a while (or was never seen), on every few frames.
                let due = self.lost_for_s() <= SEARCH_EVERY_FRAME_S
                    || self.unseen_frames.is_multiple_of(WHOLE_FRAME_EVERY);
                due.then(|| find_marker(img, None, cam, &self.marker))
                    .flatten()
            });
        self.unseen_frames = if det.is_some() {
            0
        } else {
            self.unseen_frames + 1
        };
        self.last_detection = det;
        match (det.and_then(|d| d.pose), &mut self.filter) {
            (Some(z), Some(f)) => {
                if !f.update(z) && f.since_measurement_s > 0.3 {
                    // Lost for a while and now seen elsewhere: start again from the measurement.
                    *f = PoseFilter::new(z, self.filter_cfg);
                }
            }
            (Some(z), None) => self.filter = Some(PoseFilter::new(z, self.filter_cfg)),
            (None, _) => {}
        }
        self.filter.as_ref().map(PoseFilter::pose)
    }

    /// Seconds since the marker was last seen (infinite before the first sighting).
    pub fn lost_for_s(&self) -> f64 {
        self.filter
            .as_ref()
            .map_or(f64::INFINITY, |f| f.since_measurement_s)
    }

    /// The filter, once the robot has been seen.
    pub fn filter(&self) -> Option<&PoseFilter> {
        self.filter.as_ref()
    }

    /// Forget the track (a new run).
    pub fn reset(&mut self) {
        self.filter = None;
        self.unseen_frames = 0;
        self.last_detection = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A frame of green court from `cam` (640 × 480) with, if `at` is given, the robot's marker
    /// there: its two halves as 8-pixel squares, front towards the net.
    fn frame_with_marker(cam: &Camera, at: Option<[f64; 2]>) -> RgbImage {
        let mut img = RgbImage::from_pixel(640, 480, image::Rgb([46, 112, 78]));
        let cfg = MarkerConfig::default();
        if let Some([x, y]) = at {
            let half = cfg.separation_m / 2.0;
            for (dx, rgb) in [
                (-half, crate::world::MARKER_FRONT_RGB),
                (half, crate::world::MARKER_REAR_RGB),
            ] {
                let c = cam
                    .project([x + dx, y, cfg.marker_height_m])
                    .expect("in view");
                let (cu, cv) = (c.u.round() as u32, c.v.round() as u32);
                for (u, v) in (cu - 4..cu + 4).flat_map(|u| (cv - 4..cv + 4).map(move |v| (u, v))) {
                    img.put_pixel(u, v, image::Rgb(rgb));
                }
            }
        }
        img
    }

    /// A robot never seen, or out of sight for over a second, is looked for over the whole
    /// frame on every third frame: found at most two frames after it comes into view. One just
    /// lost is looked for on every frame: found again on the first frame it shows, far from
    /// where it was.
    #[test]
    fn the_whole_frame_is_searched_often_enough() {
        let cam = Camera::new(640, 480, [16.0, 0.0, 4.0], 180.0, 10.0, 900.0);
        let (blank, here, there) = (
            frame_with_marker(&cam, None),
            frame_with_marker(&cam, Some([2.0, 1.0])),
            frame_with_marker(&cam, Some([-4.0, -3.0])),
        );
        let dt = 1.0 / 15.0;
        for empty in 0..6 {
            let mut t = RobotTracker::new(cam);
            for _ in 0..empty {
                assert!(t.track(&blank, dt).is_none());
            }
            let waited = (0..3).position(|_| t.track(&here, dt).is_some());
            assert!(
                waited.is_some(),
                "after {empty} empty frames: not found in three"
            );
            // Searched on every third frame: found on the first of those.
            assert_eq!(
                waited,
                Some((3 - empty % 3) % 3),
                "after {empty} empty frames"
            );
        }
        // Seen, then gone for half a second, then back elsewhere.
        let mut t = RobotTracker::new(cam);
        assert!(t.track(&here, dt).is_some());
        for _ in 0..7 {
            t.track(&blank, dt);
        }
        assert!(t.lost_for_s() > 0.4 && t.lost_for_s() < SEARCH_EVERY_FRAME_S);
        let p = t.track(&there, dt).expect("found at once");
        assert!((p.x_m + 4.0).hypot(p.y_m + 3.0) < 0.15, "{p:?}");
        assert_eq!(t.lost_for_s(), 0.0);
    }

    /// Uniform noise in ±`width`/2 from a linear congruential generator seeded with `seed`.
    fn uniform_noise(seed: u64, width: f64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            ((state >> 33) as f64 / (1u64 << 31) as f64 - 0.5) * width
        }
    }

    /// The filter follows a robot turning on a circle within a centimetre from noisy measurements.
    #[test]
    fn filter_tracks_a_turn() {
        let truth = |t: f64| Pose {
            x_m: 3.0 + 2.0 * (0.2 * t).cos(),
            y_m: 1.0 + 2.0 * (0.2 * t).sin(),
            heading_rad: wrap(0.2 * t + std::f64::consts::FRAC_PI_2),
        };
        let mut f = PoseFilter::new(truth(0.0), FilterConfig::default());
        let mut noise = uniform_noise(1, 0.04);
        let dt = 1.0 / 30.0;
        let mut errs = Vec::new();
        for k in 1..300 {
            let t = f64::from(k) * dt;
            f.predict(dt);
            let p = truth(t);
            assert!(f.update(Pose {
                x_m: p.x_m + noise(),
                y_m: p.y_m + noise(),
                heading_rad: p.heading_rad + 2.0 * noise(),
            }));
            if k > 30 {
                let e = f.pose();
                errs.push((
                    (e.x_m - p.x_m).hypot(e.y_m - p.y_m),
                    wrap(e.heading_rad - p.heading_rad).abs(),
                ));
            }
        }
        let mean_pos = errs.iter().map(|e| e.0).sum::<f64>() / errs.len() as f64;
        let mean_head = errs.iter().map(|e| e.1).sum::<f64>() / errs.len() as f64;
        assert!(mean_pos < 0.01, "position {mean_pos}");
        assert!(mean_head < 0.03, "heading {mean_head}");
        // An outlier 2 m away is rejected.
        let p = f.pose();
        assert!(!f.update(Pose {
            x_m: p.x_m + 2.0,
            ..p
        }));
    }

    /// A robot that starts spinning on the spot faster than the turn rate can follow (0 to
    /// 450°/s in three frames at 30 fps, each heading read up to 0.25 rad off: the sim's EV3
    /// turning round after a pick-up, seed 21 of `--faults player-walks`) loses the filter's
    /// heading: the gate turns the marker's headings away, and the filter coasts on a turn rate
    /// of its own (without the restart the heading ends 3.1 rad off). Those headings agree with
    /// one another, so the filter restarts from them and follows the spin within a few frames;
    /// a single heading read the wrong way round is still turned away.
    #[test]
    fn a_robot_spinning_faster_than_the_filter_is_followed_again() {
        let dt = 1.0 / 30.0;
        let at = |heading_rad: f64| Pose {
            x_m: 6.3,
            y_m: -3.4,
            heading_rad: wrap(heading_rad),
        };
        let mut f = PoseFilter::new(at(0.0), FilterConfig::default());
        for _ in 0..30 {
            f.predict(dt);
            assert!(f.update(at(0.0)));
        }
        // A heading read the wrong way round, once: left alone.
        f.predict(dt);
        f.update(at(std::f64::consts::PI));
        assert!(f.pose().heading_rad.abs() < 0.05, "{:?}", f.pose());
        // The spin: the turn rate ramps up to 7.85 rad/s in 3 frames, then holds; each heading
        // read up to 0.25 rad off (the small marker's halves).
        let mut noise = uniform_noise(7, 0.5);
        let (mut heading, mut errs) = (0.0f64, Vec::new());
        for k in 0..60 {
            let rate = 7.85 * (f64::from(k + 1) / 3.0).min(1.0);
            heading += rate * dt;
            f.predict(dt);
            f.update(at(heading + noise()));
            errs.push(wrap(f.pose().heading_rad - heading).abs());
        }
        let worst_late = errs[30..].iter().copied().fold(0.0, f64::max);
        assert!(
            worst_late < 0.3,
            "heading off by {worst_late} rad once spinning"
        );
    }
}
