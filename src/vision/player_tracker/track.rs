//! One person's constant-velocity Kalman filter on the court and its bookkeeping.

use super::*;
use nalgebra::{Matrix2, Matrix4, Vector2, Vector4};

/// The fastest a person runs on a court, m/s (a sprinting player reaches about 8).
pub(super) const MAX_SPEED_MPS: f64 = 9.0;

/// A track's filter and bookkeeping.
#[derive(Debug, Clone)]
pub(super) struct Track {
    pub(super) id: u32,
    pub(super) x: Vector4<f64>,
    pub(super) p: Matrix4<f64>,
    pub(super) last: Player,
    pub(super) hits: u32,
    pub(super) unseen_s: f64,
    /// Where it started, and whether the detector has confirmed it (else it came from motion).
    pub(super) born: CourtPoint,
    pub(super) age_s: f64,
    pub(super) detector_seen: bool,
    /// How many frames the detector has confirmed it in.
    pub(super) detector_hits: u32,
    /// Seconds since the detector (not the motion) last confirmed it.
    pub(super) since_detector_s: f64,
    /// Seconds it has been at rest without a break (see `PlayerTracker::motion_vouches`).
    pub(super) rest_s: f64,
    /// Seconds without anything moving in its box (see `TrackerConfig::rest_moving`), counted
    /// on each frame's motion before the tracks are looked at (0: something moves in it now).
    pub(super) quiet_s: f64,
}

impl Track {
    /// Whether it is a person: found by the detector, or moved like one.
    pub(super) fn proven(&self, cfg: &TrackerConfig) -> bool {
        self.detector_seen || self.position().distance(self.born) >= cfg.motion_proof_m
    }

    /// Take the filter and the last sighting of `newer`, another track of the same person
    /// confirmed more recently; the id, the birth and the history stay (the detector's
    /// confirmation from either counts).
    pub(super) fn take_filter_of(&mut self, newer: &Track) {
        self.x = newer.x;
        self.p = newer.p;
        self.last = newer.last;
        self.unseen_s = newer.unseen_s;
        self.hits = self.hits.max(newer.hits);
        self.detector_seen |= newer.detector_seen;
        self.detector_hits += newer.detector_hits;
        self.since_detector_s = self.since_detector_s.min(newer.since_detector_s);
        self.rest_s = newer.rest_s;
        self.quiet_s = newer.quiet_s;
    }

    pub(super) fn position(&self) -> CourtPoint {
        CourtPoint::new(self.x[0], self.x[1])
    }

    pub(super) fn sigma_m(&self) -> f64 {
        let m = self.p.fixed_view::<2, 2>(0, 0).into_owned();
        m.symmetric_eigenvalues().max().max(0.0).sqrt()
    }

    pub(super) fn predict(&mut self, dt: f64, accel: f64) {
        let f = Matrix4::new(
            1.0, 0.0, dt, 0.0, //
            0.0, 1.0, 0.0, dt, //
            0.0, 0.0, 1.0, 0.0, //
            0.0, 0.0, 0.0, 1.0,
        );
        let q2 = accel * accel;
        let (a, b, c) = (dt.powi(4) / 4.0, dt.powi(3) / 2.0, dt * dt);
        let q = Matrix4::new(
            a, 0.0, b, 0.0, //
            0.0, a, 0.0, b, //
            b, 0.0, c, 0.0, //
            0.0, b, 0.0, c,
        ) * q2;
        self.x = f * self.x;
        self.p = f * self.p * f.transpose() + q;
        self.unseen_s += dt;
        self.age_s += dt;
        self.since_detector_s += dt;
    }

    pub(super) fn update(&mut self, z: CourtPoint, sigma_m: f64, det: Player) {
        let r = Matrix2::identity() * (sigma_m * sigma_m);
        let s = self.p.fixed_view::<2, 2>(0, 0).into_owned() + r;
        let Some(s_inv) = s.try_inverse() else {
            return;
        };
        let k = self.p.fixed_view::<4, 2>(0, 0).into_owned() * s_inv;
        let y = Vector2::new(z.x - self.x[0], z.y - self.x[1]);
        self.x += k * y;
        let mut kh = Matrix4::zeros();
        kh.fixed_view_mut::<4, 2>(0, 0).copy_from(&k);
        self.p = (Matrix4::identity() - kh) * self.p;
        // Nobody on a court runs faster: a larger velocity is a measurement of someone else.
        let speed = self.x[2].hypot(self.x[3]);
        if speed > MAX_SPEED_MPS {
            self.x[2] *= MAX_SPEED_MPS / speed;
            self.x[3] *= MAX_SPEED_MPS / speed;
        }
        self.last = det;
        self.hits += 1;
        self.unseen_s = 0.0;
    }
}
