//! Where and when the detector looks: whether the motion alone vouches for a track this frame,
//! where its box is predicted, the crops round the tracks searched together, and which
//! detections a nearer person hides.

use super::*;
use crate::vision::background::Blob;
use crate::vision::hog::WIN_H;
use crate::vision::people::{detect_players_around_all, Around, FEET_FRAC, HEAD_FRAC};

/// A track the motion started is looked at by the detector on every frame until it was
/// confirmed this many times (see `PlayerTracker::motion_vouches`).
pub(super) const EARLY_LOOKS: u32 = 3;
/// Frames the detector must have confirmed a track in before, at rest, a missed look of its
/// waits for its next turn.
pub(super) const RESTING_DETECTOR_HITS: u32 = 4;

/// A window inside a followed person's box who looks this much taller is part of them.
pub(super) const NEARER_TALLER: f64 = 1.3;

/// A detector window whose top is above a nearer followed person's by this share of their
/// height reaches over their head (see `PlayerTracker::hidden_by_nearer`).
const OVER_HEAD: f64 = 0.15;

impl PlayerTracker {
    /// Whether the motion alone vouches for track `k` in this frame (`frame`, `dt` seconds after
    /// the last), so that its crop need not be searched, and how. The detector confirmed it in
    /// the last [`TrackerConfig::detector_every`] frames (`rest_detector_every` once it has been
    /// at rest for `long_rest_s`) and it is not its turn (tracks take turns by id), and either
    /// nothing moved where it stands and where it is predicted (a person at rest who was there
    /// when the background was first seen), or one blob and only one stands where it is predicted, with
    /// the height and box it last had, and no other track is near (people crossing are told apart
    /// by the detector).
    pub(super) fn motion_vouches(&self, k: usize, motion: &Motion, frame: u64, dt: f64) -> Vouch {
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
        let speed = t.x[2].hypot(t.x[3]);
        // `quiet_s` was counted on this frame's motion: above 0, nothing moves in its box now.
        let quiet_now = t.quiet_s > 0.0;
        let still_where_predicted = || {
            let predicted = grown(self.predicted_box(t));
            motion.background.moving_share(motion.fg, predicted) <= cfg.rest_moving
        };
        let at_rest = quiet_now
            && (speed < cfg.rest_mps || (t.quiet_s >= cfg.quiet_s && still_where_predicted()));
        // A person at rest the detector has found time and again but missed on their last turn
        // is looked at again on their next (nothing moved: they are still there); anyone else
        // at once (a window the detector found once on clutter is soon gone).
        let proven_at_rest = at_rest && t.detector_hits >= RESTING_DETECTOR_HITS;
        let overdue = t.since_detector_s >= (every as f64 - 0.5) * dt && !proven_at_rest;
        if every == 1 || !t.detector_seen || overdue || turn {
            return Vouch::Due;
        }
        if at_rest {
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
    pub(super) fn predicted_box(&self, t: &Track) -> [f64; 4] {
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
    pub(super) fn hidden_by_nearer(&self, d: &Player) -> bool {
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
    pub(super) fn search_near(
        &self,
        img: &RgbImage,
        ks: &[usize],
        svm: &LinearSvm,
    ) -> Vec<Vec<Player>> {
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
    pub(super) fn around(&self, t: &Track) -> Option<Around> {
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
    pub(super) fn crop_round(&self, feet: CourtPoint, height_px: f64) -> Option<[u32; 4]> {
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
}

/// What the motion says of a track in a frame (see `PlayerTracker::motion_vouches`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Vouch {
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
pub(super) struct Motion<'a> {
    pub(super) background: &'a Background,
    pub(super) fg: &'a [bool],
    pub(super) blobs: &'a [Blob],
}
