//! Following the people on court frame after frame (pure: no threads, no clocks; the caller
//! passes each frame and the time since the last).
//!
//! The camera is calibrated and does not move, so every person is a point on the ground with a
//! height that fits there. The whole geometry-aware search ([`detect_players`]) runs on the first
//! frame and then at a low rate to pick up people who come into view; in between, each track is
//! confirmed by the same search on a small crop round where its filter predicts it (the crop
//! keeps the camera exact: its principal point moves with the crop). Each person has a constant
//! velocity Kalman filter on the court (x, y, vx, vy), its measurement noise the ground distance
//! a few pixels span at the feet (far people are placed less surely), and a stable id.
//! Detections are given to tracks nearest first within a gate that grows with the track's
//! uncertainty; a track not confirmed for a while is dropped.

use super::background::Background;
use super::hog::LinearSvm;
use super::people::{detect_players, Player, PlayerOptions};
use crate::camera::Camera;
use crate::court::CourtPoint;
use image::RgbImage;
use serde::Serialize;

mod assign;
mod looks;
mod track;

use looks::{Motion, Vouch};
use track::Track;

/// A person newly found with at most this share of their box moving stood in the background
/// model.
const GHOST_MOVING: f64 = 0.1;

/// Knobs of the [`PlayerTracker`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerConfig {
    /// The detector's settings (the same search on the whole frame and on the crops).
    pub detector: PlayerOptions,
    /// Run the whole-frame search every this many frames (the first frame always).
    pub full_search_every: u64,
    /// While nobody is followed, search the whole frame at least this often, seconds; and at
    /// once after a followed person was lost (a camera that was blind — covered, dark — must
    /// look for everyone again before anything relies on its keep-outs).
    pub search_when_empty_s: f64,
    /// Random acceleration of a person, m/s² (1 σ): players sprint and stop.
    pub accel_mps2: f64,
    /// Pixel error of a foot point (1 σ), turned into metres at each person's feet.
    pub feet_sigma_px: f64,
    /// Smallest measurement error, metres.
    pub min_sigma_m: f64,
    /// A detection joins a track within this many of the track's σ (and at least `gate_min_m`).
    pub gate_sigmas: f64,
    /// Smallest gate, metres.
    pub gate_min_m: f64,
    /// A detection no gate took goes to the nearest track not confirmed in its frame within
    /// this distance (its prediction drifted), metres, rather than starting a new track.
    pub recover_m: f64,
    /// A track not confirmed for this long is dropped, seconds.
    pub max_unseen_s: f64,
    /// A track is reported once it was confirmed this many times.
    pub min_hits: u32,
    /// The crop round a predicted person reaches this many body heights to each side.
    pub crop_widths: f64,
    /// A crop is searched on the pyramid levels where the person's expected height (as tall as
    /// they last stood, where the filter predicts them) is between these factors of the
    /// detector's person size.
    pub around_scale: [f64; 2],
    /// A track the motion vouches for (see `motion_vouches`) is still looked at by the detector
    /// every this many frames (1: every track every frame).
    pub detector_every: u64,
    /// Another track within this distance makes the detector look every frame, metres.
    pub crowd_m: f64,
    /// A track with next to nothing moving in its box (at most `rest_moving` of its cells; a
    /// camera's noise moves a few) is at rest when it is slower than this, m/s, or when nothing
    /// moved in its box for `quiet_s` and nothing moves where the filter predicts it either (a
    /// seated person's windows jitter, and the filter reads that as speed; a person who walks
    /// on is seen where they are predicted).
    pub rest_mps: f64,
    /// See `rest_mps`.
    pub rest_moving: f64,
    /// A faster track counts as at rest only once nothing moved in its box for this long,
    /// seconds (the first frames' background holds everyone who stood in them: someone walking
    /// off leaves little motion at first).
    pub quiet_s: f64,
    /// A track at rest for this long, seconds, is looked at by the detector every
    /// `rest_detector_every` frames instead of `detector_every` (whatever moves in its box
    /// brings the detector back at once).
    pub long_rest_s: f64,
    /// See `long_rest_s`.
    pub rest_detector_every: u64,
    /// Two tracks closer than this merge into the older, metres.
    pub merge_m: f64,
    /// A track started from motion alone (no detector window) counts once it has moved this
    /// far from where it started, metres (a ghost of the background does not move)…
    pub motion_proof_m: f64,
    /// …within this long, seconds; else it is dropped.
    pub motion_proof_s: f64,
}

impl Default for TrackerConfig {
    fn default() -> Self {
        Self {
            detector: PlayerOptions::default(),
            full_search_every: 15,
            search_when_empty_s: 0.3,
            accel_mps2: 4.0,
            feet_sigma_px: 3.0,
            min_sigma_m: 0.05,
            gate_sigmas: 3.0,
            gate_min_m: 0.8,
            recover_m: 2.0,
            max_unseen_s: 1.0,
            min_hits: 2,
            crop_widths: 0.6,
            around_scale: [0.8, 1.25],
            detector_every: 3,
            crowd_m: 1.5,
            rest_mps: 0.6,
            rest_moving: 0.03,
            quiet_s: 0.5,
            long_rest_s: 1.0,
            rest_detector_every: 9,
            merge_m: 0.4,
            motion_proof_m: 0.5,
            motion_proof_s: 1.5,
        }
    }
}

/// One person followed on the court.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackedPerson {
    /// Stable id.
    pub id: u32,
    /// The ground point between the feet, metres (the filter's).
    pub feet_court_m: [f64; 2],
    /// Velocity on the court, m/s.
    pub velocity_mps: [f64; 2],
    /// Position uncertainty (1 σ, the larger axis), metres.
    pub sigma_m: f64,
    /// The last detection's box `[x, y, w, h]`, pixels.
    pub bbox_px: [f64; 4],
    /// The filter's feet in the image, pixels.
    pub feet_px: [f64; 2],
    /// Frames that confirmed it.
    pub hits: u32,
    /// Seconds since it was last confirmed (0 when confirmed in this frame).
    pub unseen_s: f64,
}

/// Follows every person in view of a calibrated, still camera.
#[derive(Debug, Clone)]
pub struct PlayerTracker {
    camera: Camera,
    cfg: TrackerConfig,
    tracks: Vec<Track>,
    next_id: u32,
    frames: u64,
    background: Option<Background>,
    /// Seconds since the last whole-frame search (infinite before the first).
    since_full_s: f64,
    /// A followed person was lost since the last whole-frame search.
    lost_someone: bool,
    /// Crops the detector searched in the last step (0 on a whole-frame search).
    crops_searched: usize,
    /// The camera moved since the last step: what moves may be the new view's small error,
    /// and starts no track.
    camera_moved: bool,
}

impl PlayerTracker {
    /// A tracker for frames from `camera`.
    pub fn new(camera: Camera, cfg: TrackerConfig) -> Self {
        Self {
            camera,
            cfg,
            tracks: Vec::new(),
            next_id: 1,
            frames: 0,
            background: None,
            since_full_s: f64::INFINITY,
            lost_someone: false,
            crops_searched: 0,
            camera_moved: false,
        }
    }

    /// Seconds since the last whole-frame search (infinite before the first): everyone in view
    /// was looked for at most this long ago.
    pub fn since_full_search_s(&self) -> f64 {
        self.since_full_s
    }

    /// How many tracks the detector looked at on their own crop in the last step (0 when it
    /// searched the whole frame): the others the motion vouched for.
    pub fn crops_searched(&self) -> usize {
        self.crops_searched
    }

    /// The next frame, `dt_s` after the previous one: the people followed in it (those confirmed
    /// at least [`TrackerConfig::min_hits`] times), by id.
    pub fn step(&mut self, img: &RgbImage, dt_s: f64, svm: &LinearSvm) -> Vec<TrackedPerson> {
        let dt = dt_s.max(1e-3);
        for t in &mut self.tracks {
            t.predict(dt, self.cfg.accel_mps2);
        }
        self.since_full_s += dt;
        let nobody = !self.tracks.iter().any(|t| t.hits >= self.cfg.min_hits);
        let full = self
            .frames
            .is_multiple_of(self.cfg.full_search_every.max(1))
            || self.lost_someone
            || (nobody && self.since_full_s >= self.cfg.search_when_empty_s);
        if full {
            self.since_full_s = 0.0;
            self.lost_someone = false;
        }
        // Out of `self` while the tracks are looked at, back before it learns this frame.
        let mut bg = self
            .background
            .take()
            .unwrap_or_else(|| Background::new(img.width(), img.height()));
        let fg = bg.foreground(img);
        let blobs = bg.blobs(&fg, &self.camera);
        for t in &mut self.tracks {
            let quiet = bg.moving_share(&fg, grown(t.last.bbox_px)) <= self.cfg.rest_moving;
            t.quiet_s = if quiet { t.quiet_s + dt } else { 0.0 };
        }
        self.crops_searched = 0;
        let mut at_rest: Vec<usize> = Vec::new();
        let detections: Vec<Player> = if full {
            detect_players(img, Some(&self.camera), svm, &self.cfg.detector)
        } else {
            // Each crop confirms its own track: the detection nearest the prediction. New
            // people come from the whole-frame search only. A track whose motion alone vouches
            // for it this frame is looked at by the detector only on its turn.
            let frame = self.frames;
            let motion = Motion {
                background: &bg,
                fg: &fg,
                blobs: &blobs,
            };
            let vouched: Vec<Vouch> = (0..self.tracks.len())
                .map(|k| self.motion_vouches(k, &motion, frame, dt))
                .collect();
            at_rest = (0..self.tracks.len())
                .filter(|&k| vouched[k] == Vouch::AtRest)
                .collect();
            // A look of the detector's on its turn keeps the rest; anything else ends it.
            for (t, v) in self.tracks.iter_mut().zip(&vouched) {
                match v {
                    Vouch::AtRest => t.rest_s += dt,
                    Vouch::Due if t.rest_s > 0.0 => t.rest_s += dt,
                    _ => t.rest_s = 0.0,
                }
            }
            let looked: Vec<usize> = (0..self.tracks.len())
                .filter(|&k| matches!(vouched[k], Vouch::No | Vouch::Due))
                .collect();
            self.crops_searched = looked.len();
            self.search_near(img, &looked, svm)
                .into_iter()
                .zip(&looked)
                .filter_map(|(found, &k)| {
                    let here = self.tracks[k].position();
                    found
                        .into_iter()
                        .filter_map(|d| {
                            let g = d.feet_court_m?;
                            Some((CourtPoint::new(g[0], g[1]).distance(here), d))
                        })
                        .min_by(|a, b| a.0.total_cmp(&b.0))
                        .map(|(_, d)| d)
                })
                .collect()
        };
        self.frames += 1;
        // A window on a part of a nearer person, or with its feet on them, places nobody.
        let detections: Vec<Player> = detections
            .into_iter()
            .filter(|d| !self.hidden_by_nearer(d))
            .collect();
        self.associate(detections, true);
        // Nothing moved where a person at rest stands: they are where the detector last saw them.
        for k in at_rest {
            let last = self.tracks[k].last;
            if let (true, Some([x, y])) = (self.tracks[k].unseen_s > 0.0, last.feet_court_m) {
                self.confirm(k, last, CourtPoint::new(x, y), false);
            }
        }
        self.follow_motion(blobs);
        self.camera_moved = false;
        self.prune();
        let protect: Vec<[f64; 4]> = self.tracks.iter().map(|t| grown(t.last.bbox_px)).collect();
        // A person the detector found for the first time with (next to) nothing moving on them
        // stands in the model: forget them there, so they leave no ghost when they walk off.
        let standing: Vec<[f64; 4]> = self
            .tracks
            .iter()
            .zip(&protect)
            .filter(|(t, b)| {
                t.hits == 1 && t.detector_seen && bg.moving_share(&fg, **b) <= GHOST_MOVING
            })
            .map(|(_, b)| *b)
            .collect();
        bg.forget(&standing);
        bg.learn(img, &fg, &protect);
        self.background = Some(bg);
        self.people()
    }

    /// The camera the tracker sees the court through.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The camera turned or zoomed (a [`crate::calibration::follow::CameraFollower`] found it
    /// again): the people stay where they stand on the court, their last boxes move to where
    /// the new camera sees them, and the background model is carried over to the new view
    /// (where the old view saw the same place).
    pub fn set_camera(&mut self, camera: Camera) {
        let old = self.camera;
        let zoom = camera.focal_px / old.focal_px;
        for t in &mut self.tracks {
            let ground = t
                .last
                .feet_court_m
                .map_or_else(|| t.position(), |g| CourtPoint::new(g[0], g[1]));
            let (Some(f0), Some(f1)) = (old.project_ground(ground), camera.project_ground(ground))
            else {
                continue;
            };
            // A pixel's offset from the feet scales with the zoom.
            let moved = |p: [f64; 2]| [f1.u + (p[0] - f0.u) * zoom, f1.v + (p[1] - f0.v) * zoom];
            let moved_box = |b: [f64; 4]| {
                let [x, y] = moved([b[0], b[1]]);
                [x, y, b[2] * zoom, b[3] * zoom]
            };
            t.last.bbox_px = moved_box(t.last.bbox_px);
            t.last.window_px = moved_box(t.last.window_px);
            t.last.feet_px = moved(t.last.feet_px);
        }
        if let Some(bg) = &mut self.background {
            bg.reproject(&old, &camera);
        }
        self.camera = camera;
        self.camera_moved = true;
    }

    /// The people as they stand now (confirmed tracks), by id.
    pub fn people(&self) -> Vec<TrackedPerson> {
        let mut out: Vec<TrackedPerson> = self
            .tracks
            .iter()
            .filter(|t| t.hits >= self.cfg.min_hits && t.proven(&self.cfg))
            .map(|t| {
                let feet_px = self
                    .camera
                    .project_ground(t.position())
                    .map_or(t.last.feet_px, |q| [q.u, q.v]);
                TrackedPerson {
                    id: t.id,
                    feet_court_m: [t.x[0], t.x[1]],
                    velocity_mps: [t.x[2], t.x[3]],
                    sigma_m: t.sigma_m(),
                    bbox_px: t.last.bbox_px,
                    feet_px,
                    hits: t.hits,
                    unseen_s: t.unseen_s,
                }
            })
            .collect();
        out.sort_by_key(|p| p.id);
        out
    }
}

/// How much of the smaller of two boxes `[x, y, w, h]` the other covers (0–1).
fn overlap(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    let ix = (a[0] + a[2]).min(b[0] + b[2]) - a[0].max(b[0]);
    let iy = (a[1] + a[3]).min(b[1] + b[3]) - a[1].max(b[1]);
    if ix <= 0.0 || iy <= 0.0 {
        return 0.0;
    }
    let smaller = (a[2] * a[3]).min(b[2] * b[3]).max(1e-9);
    ix * iy / smaller
}

/// A box `[x, y, w, h]` grown by a quarter of its size on every side.
fn grown(b: [f64; 4]) -> [f64; 4] {
    [
        b[0] - 0.25 * b[2],
        b[1] - 0.25 * b[3],
        1.5 * b[2],
        1.5 * b[3],
    ]
}

#[cfg(test)]
mod tests;
