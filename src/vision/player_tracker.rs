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

use super::background::{Background, Blob};
use super::hog::{LinearSvm, WIN_H};
use super::people::{
    detect_players, detect_players_around_all, Around, Player, PlayerOptions, FEET_FRAC, HEAD_FRAC,
};
use crate::camera::{Camera, ImagePoint};
use crate::court::CourtPoint;
use image::RgbImage;
use nalgebra::{Matrix2, Matrix4, Vector2, Vector4};
use serde::Serialize;

/// A person newly found with at most this share of their box moving stood in the background
/// model.
const GHOST_MOVING: f64 = 0.1;

/// A window inside a followed person's box who looks this much taller is part of them.
const NEARER_TALLER: f64 = 1.3;

/// A detector window whose top is above a nearer followed person's by this share of their
/// height reaches over their head (see `PlayerTracker::hidden_by_nearer`).
const OVER_HEAD: f64 = 0.15;

/// A track confirmed fewer than [`ESTABLISHED_HITS`] times is dropped once unseen this long,
/// seconds.
const YOUNG_UNSEEN_S: f64 = 0.25;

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

/// A track's filter and bookkeeping.
#[derive(Debug, Clone)]
struct Track {
    id: u32,
    x: Vector4<f64>,
    p: Matrix4<f64>,
    last: Player,
    hits: u32,
    unseen_s: f64,
    /// Where it started, and whether the detector has confirmed it (else it came from motion).
    born: CourtPoint,
    age_s: f64,
    detector_seen: bool,
    /// Seconds since the detector (not the motion) last confirmed it.
    since_detector_s: f64,
    /// Seconds it has been at rest without a break (see `PlayerTracker::motion_vouches`).
    rest_s: f64,
    /// Seconds without anything moving in its box (see `TrackerConfig::rest_moving`), counted
    /// on each frame's motion before the tracks are looked at (0: something moves in it now).
    quiet_s: f64,
}

impl Track {
    /// Whether it is a person: found by the detector, or moved like one.
    fn proven(&self, cfg: &TrackerConfig) -> bool {
        self.detector_seen || self.position().distance(self.born) >= cfg.motion_proof_m
    }

    fn position(&self) -> CourtPoint {
        CourtPoint::new(self.x[0], self.x[1])
    }

    fn sigma_m(&self) -> f64 {
        let m = self.p.fixed_view::<2, 2>(0, 0).into_owned();
        m.symmetric_eigenvalues().max().max(0.0).sqrt()
    }

    fn predict(&mut self, dt: f64, accel: f64) {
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

    fn update(&mut self, z: CourtPoint, sigma_m: f64, det: Player) {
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

/// The fastest a person runs on a court, m/s (a sprinting player reaches about 8).
const MAX_SPEED_MPS: f64 = 9.0;

/// A track the motion started is looked at by the detector on every frame until it was
/// confirmed this many times (see `PlayerTracker::motion_vouches`).
const EARLY_LOOKS: u32 = 3;

/// A track confirmed this often is a person followed for a while (see `PlayerTracker::prune`).
const ESTABLISHED_HITS: u32 = 6;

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

    /// Whether the motion alone vouches for track `k` in this frame (`frame`, `dt` seconds after
    /// the last), so that its crop need not be searched, and how. The detector confirmed it in
    /// the last [`TrackerConfig::detector_every`] frames (`rest_detector_every` once it has been
    /// at rest for `long_rest_s`) and it is not its turn (tracks take turns by id), and either
    /// nothing moved where it stands and where it is predicted (a person at rest who was there
    /// when the background was first seen), or one blob and only one stands where it is predicted, with
    /// the height and box it last had, and no other track is near (people crossing are told apart
    /// by the detector).
    fn motion_vouches(&self, k: usize, motion: &Motion, frame: u64, dt: f64) -> Vouch {
        let (t, cfg) = (&self.tracks[k], &self.cfg);
        let every = if cfg.detector_every > 1 && t.rest_s >= cfg.long_rest_s {
            cfg.rest_detector_every
        } else {
            cfg.detector_every
        }
        .max(1);
        let turn = (frame + u64::from(t.id)).is_multiple_of(every);
        let box_now = grown(t.last.bbox_px);
        let here = t.position();
        let crowded = self.tracks.iter().enumerate().any(|(j, o)| {
            j != k
                && (o.position().distance(here) < cfg.crowd_m
                    || overlap(&grown(o.last.bbox_px), &box_now) > 0.0)
        });
        // A track the motion started and the detector has never confirmed is looked for on its
        // first frames (someone the whole-frame search missed is confirmed at once), unless it
        // touches someone else (a limb of theirs moving: the windows on them would vouch for
        // it); then on its turn only, and in between the motion follows it (it is not reported
        // before it has moved or the detector has seen it).
        let early = t.hits < EARLY_LOOKS && !crowded;
        if !t.detector_seen && !turn && !early {
            return Vouch::Later;
        }
        if every == 1 || !t.detector_seen || t.since_detector_s >= (every as f64 - 0.5) * dt || turn
        {
            return Vouch::Due;
        }
        let speed = t.x[2].hypot(t.x[3]);
        // `quiet_s` was counted on this frame's motion: above 0, nothing moves in its box now.
        let quiet_now = t.quiet_s > 0.0;
        let still_where_predicted = || {
            let predicted = grown(self.predicted_box(t));
            motion.background.moving_share(motion.fg, predicted) <= cfg.rest_moving
        };
        if quiet_now
            && (speed < cfg.rest_mps || (t.quiet_s >= cfg.quiet_s && still_where_predicted()))
        {
            return Vouch::AtRest;
        }
        if crowded {
            return Vouch::No;
        }
        let gate = (cfg.gate_sigmas * t.sigma_m()).max(cfg.gate_min_m);
        let near: Vec<&Blob> = motion
            .blobs
            .iter()
            .filter(|b| b.feet_court_m.distance(here) <= gate)
            .collect();
        let [_, _, w, h] = t.last.bbox_px;
        let one_blob = matches!(near.as_slice(), [b] if {
            let [_, _, bw, bh] = b.bbox_px;
            (bh / h.max(1.0) - 1.0).abs() < 0.25
                && (bw / w.max(1.0) - 1.0).abs() < 0.5
                && overlap(&box_now, &b.bbox_px) > 0.5
        });
        if one_blob {
            Vouch::Blob
        } else {
            Vouch::No
        }
    }

    /// Track `t`'s box where the filter predicts it: its last box moved with its feet, and grown
    /// or shrunk as a person standing there looks taller or shorter than where it was seen (a
    /// person walking at the camera grows frame after frame).
    fn predicted_box(&self, t: &Track) -> [f64; 4] {
        let [x, y, w, h] = t.last.bbox_px;
        let [fu, fv] = t.last.feet_px;
        let cam = &self.camera;
        let height_m = t.last.height_m.unwrap_or(1.8).clamp(1.2, 2.2);
        let tall_px = |g: CourtPoint| {
            let feet = cam.project_ground(g)?;
            let head = cam.project([g.x, g.y, height_m])?;
            Some(feet.distance(head))
        };
        let (here, seen) = (t.position(), t.last.feet_court_m);
        let Some(q) = cam.project_ground(here) else {
            return t.last.bbox_px;
        };
        let scale = seen
            .and_then(|[sx, sy]| Some(tall_px(here)? / tall_px(CourtPoint::new(sx, sy))?))
            .filter(|k| k.is_finite() && *k > 0.0)
            .unwrap_or(1.0);
        // Anchored at the feet: the box's corners keep their offsets from them, scaled.
        [
            q.u + (x - fu) * scale,
            q.v + (y - fv) * scale,
            w * scale,
            h * scale,
        ]
    }

    /// Whether detection `d` places nobody because of a followed person whose feet are lower in
    /// the picture (nearer the camera). Where they look much taller, a window inside their
    /// predicted box is a part of them (their top half looks like someone further back), and a
    /// window beside them with its feet on them is someone behind whose legs were followed down
    /// into the nearer person; so is a window round them, its feet on them, that reaches well
    /// above their head (someone behind them, head and shoulders over theirs, on their legs).
    fn hidden_by_nearer(&self, d: &Player) -> bool {
        let [u, v] = d.feet_px;
        self.tracks
            .iter()
            .filter(|t| t.hits >= self.cfg.min_hits)
            .any(|t| {
                let b = self.predicted_box(t);
                if b[1] + b[3] <= v + 0.1 * b[3] {
                    return false;
                }
                let g = grown(b);
                let feet_on = u >= g[0] && u <= g[0] + g[2] && v >= b[1] && v <= g[1] + g[3];
                let covers = overlap(&b, &d.bbox_px) > 0.6;
                if b[3] > NEARER_TALLER * d.bbox_px[3] {
                    feet_on || covers
                } else {
                    feet_on && covers && d.bbox_px[1] < b[1] - OVER_HEAD * b[3]
                }
            })
    }

    /// The detector on a crop round each of tracks `ks`' predictions: each one's people, in
    /// full-frame pixels (the crops searched together, on all cores).
    fn search_near(&self, img: &RgbImage, ks: &[usize], svm: &LinearSvm) -> Vec<Vec<Player>> {
        // Each track's crop, its camera, where in the pyramid to look, and the crop's corner.
        type Job = (RgbImage, Camera, Around, [u32; 2]);
        let jobs: Vec<Option<Job>> = ks
            .iter()
            .map(|&k| {
                let t = &self.tracks[k];
                let roi = self.crop_round(t.position(), t.last.bbox_px[3])?;
                let around = self.around(t)?;
                let [x0, y0, w, h] = roi;
                let crop = image::imageops::crop_imm(img, x0, y0, w, h).to_image();
                let mut cam = self.camera;
                cam.width = w;
                cam.height = h;
                cam.principal_px = [
                    cam.principal_px[0] - f64::from(x0),
                    cam.principal_px[1] - f64::from(y0),
                ];
                Some((crop, cam, around, [x0, y0]))
            })
            .collect();
        let crops: Vec<(&RgbImage, &Camera, &Around)> = jobs
            .iter()
            .flatten()
            .map(|(i, c, a, _)| (i, c, a))
            .collect();
        let mut opts = self.cfg.detector;
        // Where a person was a moment ago, fewer windows need to agree that one is there.
        opts.min_support = (opts.min_support / 2).max(2);
        let mut found = detect_players_around_all(&crops, svm, &opts).into_iter();
        jobs.iter()
            .map(|job| {
                let Some((_, _, _, [x0, y0])) = job else {
                    return Vec::new();
                };
                let (dx, dy) = (f64::from(*x0), f64::from(*y0));
                let players = found.next().unwrap_or_default();
                players
                    .into_iter()
                    .map(|mut p| {
                        p.window_px[0] += dx;
                        p.window_px[1] += dy;
                        p.bbox_px[0] += dx;
                        p.bbox_px[1] += dy;
                        p.feet_px[0] += dx;
                        p.feet_px[1] += dy;
                        p
                    })
                    .collect()
            })
            .collect()
    }

    /// Where track `t`'s person can be in the detector's pyramid: the levels on which a person as
    /// tall as they last stood (1.4–2.2 m), standing where the filter predicts, is
    /// `around_scale` of the detector's person size (96 px at scale 1), and the lean of a
    /// person standing there.
    fn around(&self, t: &Track) -> Option<Around> {
        let cam = &self.camera;
        let g = t.position();
        let feet = cam.project_ground(g)?;
        let height_m = t.last.height_m.unwrap_or(1.8).clamp(1.4, 2.2);
        let head = cam.project([g.x, g.y, height_m])?;
        let person_px = feet.distance(head);
        let expected = person_px / (WIN_H as f64 * (FEET_FRAC - HEAD_FRAC));
        let opts = &self.cfg.detector;
        let [lo, hi] = self.cfg.around_scale;
        // The first and last level of the detector's grid inside [lo, hi] × expected.
        let level = |f: f64| (f * expected / opts.min_scale).ln() / opts.scale_step.ln();
        let (k0, k1) = (level(lo).ceil().max(0.0), level(hi).floor().max(0.0));
        let lean_head = cam.project([g.x, g.y, opts.height_m[1]])?;
        Some(Around {
            scales: [
                opts.min_scale * opts.scale_step.powf(k0),
                opts.min_scale * opts.scale_step.powf(k1),
            ],
            lean_rad: (lean_head.u - feet.u).atan2(feet.v - lean_head.v),
        })
    }

    /// The image rectangle `[x, y, w, h]` round a person whose feet are at `feet` and who looked
    /// `height_px` tall: the body, `crop_widths` heights to each side, a third of one below the
    /// feet (the legs are followed down to the ground) and above the head.
    fn crop_round(&self, feet: CourtPoint, height_px: f64) -> Option<[u32; 4]> {
        let cam = &self.camera;
        let f = cam.project_ground(feet)?;
        let head = cam.project([feet.x, feet.y, 1.9])?;
        let hpx = (f.v - head.v).abs().max(height_px).max(40.0);
        let (iw, ih) = (f64::from(cam.width), f64::from(cam.height));
        // At least two detector windows wide and high, for the small far people.
        let half_w = (self.cfg.crop_widths * hpx + 32.0).max(64.0);
        let (top, bottom) = ((1.4 * hpx).max(200.0), (0.4 * hpx).max(56.0));
        let x0 = (f.u - half_w).clamp(0.0, iw);
        let x1 = (f.u + half_w).clamp(0.0, iw);
        let y0 = (f.v - top).clamp(0.0, ih);
        let y1 = (f.v + bottom).clamp(0.0, ih);
        let (w, h) = ((x1 - x0).floor(), (y1 - y0).floor());
        (w >= 64.0 && h >= 128.0).then_some([x0 as u32, y0 as u32, w as u32, h as u32])
    }

    /// Give each detection to the nearest free track within its gate, nearest pairs first; the
    /// rest start tracks.
    fn associate(&mut self, detections: Vec<Player>, from_detector: bool) {
        let mut dets: Vec<(Player, CourtPoint)> = detections
            .into_iter()
            .filter_map(|d| {
                let g = d.feet_court_m?;
                Some((d, CourtPoint::new(g[0], g[1])))
            })
            .collect();
        // The same person found from two tracks' crops (or two windows on one person): keep one.
        let mut unique: Vec<(Player, CourtPoint)> = Vec::new();
        for (d, g) in dets.drain(..) {
            match unique
                .iter_mut()
                .find(|(u, q)| q.distance(g) < self.cfg.merge_m || same_pixels(u, &d))
            {
                Some(u) if u.0.score < d.score => *u = (d, g),
                Some(_) => {}
                None => unique.push((d, g)),
            }
        }
        let (mut track_used, mut det_used) =
            (vec![false; self.tracks.len()], vec![false; unique.len()]);
        let gated = self.nearest_pairs(&unique, &track_used, &det_used, |t| {
            Some((self.cfg.gate_sigmas * t.sigma_m()).max(self.cfg.gate_min_m))
        });
        for (ti, di) in claim(gated, &mut track_used, &mut det_used) {
            let (det, g) = unique[di];
            self.confirm(ti, det, g, from_detector);
        }
        // A detector's window no track's gate took, near a track not confirmed in this frame:
        // that track's person, seen again after its prediction drifted (a lunge, a serve), not a
        // new person. Nearest pairs first, within the wider `recover_m`.
        if from_detector {
            let late = self.nearest_pairs(&unique, &track_used, &det_used, |t| {
                (t.unseen_s > 0.0).then_some(self.cfg.recover_m)
            });
            for (ti, di) in claim(late, &mut track_used, &mut det_used) {
                let (det, g) = unique[di];
                let t = &mut self.tracks[ti];
                // Its velocity was wrong: start it again from rest, give or take a run.
                t.p[(2, 2)] = t.p[(2, 2)].max(4.0);
                t.p[(3, 3)] = t.p[(3, 3)].max(4.0);
                self.confirm(ti, det, g, true);
            }
        }
        for (di, (det, g)) in unique.into_iter().enumerate() {
            if det_used[di] {
                continue;
            }
            let sigma = measurement_sigma(&self.camera, &self.cfg, &det, g);
            let mut p = Matrix4::zeros();
            p[(0, 0)] = sigma * sigma;
            p[(1, 1)] = sigma * sigma;
            // A person starts at rest, give or take a run.
            p[(2, 2)] = 4.0;
            p[(3, 3)] = 4.0;
            self.tracks.push(Track {
                id: self.next_id,
                x: Vector4::new(g.x, g.y, 0.0, 0.0),
                p,
                last: det,
                hits: 1,
                unseen_s: 0.0,
                born: g,
                age_s: 0.0,
                detector_seen: from_detector,
                since_detector_s: if from_detector { 0.0 } else { f64::INFINITY },
                rest_s: 0.0,
                quiet_s: 0.0,
            });
            self.next_id += 1;
        }
    }

    /// The pairs (distance, track, detection) of free tracks and free detections at most
    /// `within(track)` apart (None: that track takes none), nearest first.
    fn nearest_pairs(
        &self,
        dets: &[(Player, CourtPoint)],
        track_used: &[bool],
        det_used: &[bool],
        within: impl Fn(&Track) -> Option<f64>,
    ) -> Vec<(f64, usize, usize)> {
        let mut pairs = Vec::new();
        for (ti, t) in self.tracks.iter().enumerate() {
            let Some(r) = within(t).filter(|_| !track_used[ti]) else {
                continue;
            };
            for (di, (_, g)) in dets.iter().enumerate() {
                let d = t.position().distance(*g);
                if !det_used[di] && d <= r {
                    pairs.push((d, ti, di));
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        pairs
    }

    /// Track `ti` measured at `g` by `det` (from the detector or not).
    fn confirm(&mut self, ti: usize, det: Player, g: CourtPoint, from_detector: bool) {
        let sigma = measurement_sigma(&self.camera, &self.cfg, &det, g);
        let t = &mut self.tracks[ti];
        t.update(g, sigma, det);
        t.detector_seen |= from_detector;
        if from_detector {
            t.since_detector_s = 0.0;
        }
    }

    /// Motion: the tracks no detector window confirmed in this frame take the blob nearest their
    /// prediction (its silhouette's feet); blobs clear of every track start tracks of their own.
    fn follow_motion(&mut self, blobs: Vec<Blob>) {
        let as_player = |b: &Blob| Player {
            window_px: b.bbox_px,
            bbox_px: b.bbox_px,
            feet_px: b.feet_px,
            feet_court_m: Some([b.feet_court_m.x, b.feet_court_m.y]),
            height_m: Some(b.height_m),
            score: 0.0,
            support: 0,
        };
        // A blob on two people's boxes (one passing in front of the other) places neither: its
        // feet are the nearer one's and its box both.
        let mut used: Vec<bool> = blobs
            .iter()
            .map(|b| {
                self.tracks
                    .iter()
                    .filter(|t| overlap(&grown(t.last.bbox_px), &b.bbox_px) > 0.5)
                    .count()
                    >= 2
            })
            .collect();
        for t in &mut self.tracks {
            if t.unseen_s == 0.0 {
                // Confirmed by the detector: the blobs on it are this person.
                for (k, b) in blobs.iter().enumerate() {
                    if overlap(&grown(t.last.bbox_px), &b.bbox_px) > 0.5 {
                        used[k] = true;
                    }
                }
                continue;
            }
            let gate = (self.cfg.gate_sigmas * t.sigma_m()).max(self.cfg.gate_min_m);
            let best = blobs
                .iter()
                .enumerate()
                .filter(|(k, b)| !used[*k] && b.feet_court_m.distance(t.position()) <= gate)
                .min_by(|a, b| {
                    let da = a.1.feet_court_m.distance(t.position());
                    da.total_cmp(&b.1.feet_court_m.distance(t.position()))
                });
            if let Some((k, b)) = best {
                used[k] = true;
                let det = as_player(b);
                let sigma = measurement_sigma(&self.camera, &self.cfg, &det, b.feet_court_m);
                t.update(b.feet_court_m, sigma, det);
            }
        }
        let fresh: Vec<Player> = blobs
            .iter()
            .enumerate()
            .filter(|(k, b)| {
                !self.camera_moved
                    && !used[*k]
                    && self
                        .tracks
                        .iter()
                        .all(|t| overlap(&grown(t.last.bbox_px), &b.bbox_px) < 0.3)
            })
            .map(|(_, b)| as_player(b))
            .collect();
        self.associate(fresh, false);
    }

    /// Whether track `k`, unseen in this frame and seen by the detector before, stands where a
    /// person confirmed in this frame may hide it: its box where the filter predicts it touches
    /// theirs (grown, as everywhere a box stands for a person), and they stand nearer the camera
    /// (their feet lower in the picture than its predicted feet, their box taller than its).
    fn behind_someone(&self, k: usize) -> bool {
        let t = &self.tracks[k];
        if t.unseen_s == 0.0 || !t.detector_seen {
            return false;
        }
        let Some(f) = self.camera.project_ground(t.position()) else {
            return false;
        };
        let b = self.predicted_box(t);
        self.tracks.iter().enumerate().any(|(j, o)| {
            j != k
                && o.unseen_s == 0.0
                && o.last.feet_px[1] > f.v
                && o.last.bbox_px[3] > b[3]
                && overlap(&b, &grown(o.last.bbox_px)) > 0.0
        })
    }

    /// Drop tracks not confirmed for too long, tracks from motion that never moved like a
    /// person, and the younger of two that merged.
    fn prune(&mut self) {
        let (max_unseen, cfg) = (self.cfg.max_unseen_s, self.cfg);
        let mut lost = false;
        let hidden: Vec<bool> = (0..self.tracks.len())
            .map(|k| self.behind_someone(k))
            .collect();
        let mut hidden = hidden.into_iter();
        self.tracks.retain(|t| {
            // A young track that goes unseen was most likely never a person: it goes soon,
            // unless a nearer person stands in front of it.
            let hidden = hidden.next().unwrap_or(false);
            let max_unseen = if t.hits < ESTABLISHED_HITS && !hidden {
                max_unseen.min(YOUNG_UNSEEN_S)
            } else {
                max_unseen
            };
            let keep =
                t.unseen_s <= max_unseen && (t.proven(&cfg) || t.age_s <= cfg.motion_proof_s);
            lost |= !keep && t.hits >= cfg.min_hits && t.proven(&cfg);
            keep
        });
        self.lost_someone |= lost;
        let mut keep = vec![true; self.tracks.len()];
        for i in 0..self.tracks.len() {
            for j in i + 1..self.tracks.len() {
                let (a, b) = (&self.tracks[i], &self.tracks[j]);
                if !(keep[i] && keep[j]) {
                    continue;
                }
                // One person, two tracks: near on the court, or on the same pixels with the
                // same feet (far away a pixel is tens of centimetres, and two detections of one
                // person disagree): the one confirmed more recently stays; on a tie the older
                // (tracks are kept in creation order, so the smaller id).
                let same = a.position().distance(b.position()) < self.cfg.merge_m
                    || same_pixels(&a.last, &b.last);
                if same {
                    if b.unseen_s < a.unseen_s {
                        keep[i] = false;
                    } else {
                        keep[j] = false;
                    }
                    continue;
                }
                // On the same pixels with other feet: one person hiding another (both followed
                // for a while: both stay), or a young track born of a window on both, which goes.
                if overlap(&a.last.bbox_px, &b.last.bbox_px) > 0.5 {
                    let young = |t: &Track| t.hits < ESTABLISHED_HITS;
                    if young(b) && !young(a) {
                        keep[j] = false;
                    } else if young(a) && !young(b) {
                        keep[i] = false;
                    }
                }
            }
        }
        let mut k = keep.into_iter();
        self.tracks.retain(|_| k.next().unwrap_or(true));
    }
}

/// Take `pairs` (distance, track, detection) in order, each track and detection once: the
/// (track, detection) pairs taken, marked used.
fn claim(
    pairs: Vec<(f64, usize, usize)>,
    track_used: &mut [bool],
    det_used: &mut [bool],
) -> Vec<(usize, usize)> {
    let mut taken = Vec::new();
    for (_, ti, di) in pairs {
        if !track_used[ti] && !det_used[di] {
            track_used[ti] = true;
            det_used[di] = true;
            taken.push((ti, di));
        }
    }
    taken
}

/// What the motion says of a track in a frame (see `PlayerTracker::motion_vouches`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Vouch {
    /// Nothing: the detector looks at its crop.
    No,
    /// The detector looks at its crop: its turn, or it has not confirmed it for a turn.
    Due,
    /// Nothing moved where it stands: it is where the detector last saw it.
    AtRest,
    /// One blob of its size stands where it is predicted: the motion places it.
    Blob,
    /// Not its turn, and the detector has not confirmed it yet: the motion alone follows it.
    Later,
}

/// What moved in a frame: the background model, its foreground cells and their blobs.
struct Motion<'a> {
    background: &'a Background,
    fg: &'a [bool],
    blobs: &'a [Blob],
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

/// Whether two boxes are one person seen twice: they cover each other, and their feet are
/// within a quarter of the taller's height in the image (one person hiding another stands
/// further back, their feet higher in the picture).
fn same_pixels(a: &Player, b: &Player) -> bool {
    let feet = (a.feet_px[0] - b.feet_px[0]).hypot(a.feet_px[1] - b.feet_px[1]);
    overlap(&a.bbox_px, &b.bbox_px) > 0.5 && feet < 0.25 * a.bbox_px[3].max(b.bbox_px[3])
}

/// The ground distance a few pixels span at `feet`, metres: the measurement's σ.
fn measurement_sigma(cam: &Camera, cfg: &TrackerConfig, det: &Player, feet: CourtPoint) -> f64 {
    let [u, v] = det.feet_px;
    let s = cfg.feet_sigma_px;
    let d = [(s, 0.0), (0.0, s)]
        .iter()
        .filter_map(|&(du, dv)| {
            cam.court_from_image(ImagePoint::new(u + du, v + dv))
                .map(|q| q.distance(feet))
        })
        .fold(0.0, f64::max);
    d.max(cfg.min_sigma_m)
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
#[path = "player_tracker_tests.rs"]
mod tests;
