//! Detections and blobs given to tracks (nearest pairs first, within each track's gate), new
//! tracks started, and tracks dropped.

use super::*;
use crate::camera::ImagePoint;
use crate::vision::background::Blob;
use nalgebra::{Matrix4, Vector4};

/// A track confirmed this often is a person followed for a while (see `PlayerTracker::prune`).
pub(super) const ESTABLISHED_HITS: u32 = 6;

/// A track confirmed fewer than [`ESTABLISHED_HITS`] times is dropped once unseen this long,
/// seconds.
pub(super) const YOUNG_UNSEEN_S: f64 = 0.25;

/// A detection beside a followed person with its feet this close to theirs, metres, may be a
/// part of them (see `PlayerTracker::beside_followed`).
pub(super) const PART_M: f64 = 1.0;

impl PlayerTracker {
    /// Give each detection to the nearest free track within its gate, nearest pairs first; the
    /// rest start tracks.
    pub(super) fn associate(&mut self, detections: Vec<Player>, from_detector: bool) {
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
            if det_used[di] || self.beside_followed(&det, g) {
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
                detector_hits: u32::from(from_detector),
                since_detector_s: if from_detector { 0.0 } else { f64::INFINITY },
                rest_s: 0.0,
                quiet_s: 0.0,
            });
            self.next_id += 1;
        }
    }

    /// The pairs (distance, track, detection) of free tracks and free detections at most
    /// `within(track)` apart (None: that track takes none), nearest first.
    pub(super) fn nearest_pairs(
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
    pub(super) fn confirm(&mut self, ti: usize, det: Player, g: CourtPoint, from_detector: bool) {
        let sigma = measurement_sigma(&self.camera, &self.cfg, &det, g);
        let t = &mut self.tracks[ti];
        t.update(g, sigma, det);
        t.detector_seen |= from_detector;
        if from_detector {
            t.since_detector_s = 0.0;
            t.detector_hits += 1;
        }
    }

    /// Motion: the tracks no detector window confirmed in this frame take the blob nearest their
    /// prediction (its silhouette's feet); blobs clear of every track start tracks of their own.
    pub(super) fn follow_motion(&mut self, blobs: Vec<Blob>) {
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

    /// Whether detection `det` (its feet at `g`), which no track took, stands beside a person
    /// followed for a while: its feet on the same row of the picture as theirs where the filter
    /// predicts them, and within [`PART_M`] of them on the court. Nobody appears beside a
    /// followed person (people come into view from the frame's edges, or from behind someone
    /// nearer, lower in the picture): it is a part of them the window left out, the other leg of
    /// a wide stance.
    fn beside_followed(&self, det: &Player, g: CourtPoint) -> bool {
        self.tracks
            .iter()
            .filter(|t| t.hits >= ESTABLISHED_HITS && t.detector_seen)
            .any(|t| {
                let b = self.predicted_box(t);
                (det.feet_px[1] - (b[1] + b[3])).abs() < 0.1 * b[3]
                    && g.distance(t.position()) <= PART_M
            })
    }

    /// Whether track `k`, unseen in this frame and seen by the detector before, stands where a
    /// person confirmed in this frame may hide it: its box where the filter predicts it touches
    /// theirs (grown, as everywhere a box stands for a person), and they stand nearer the camera
    /// (their feet lower in the picture than its predicted feet, their box taller than its).
    pub(super) fn behind_someone(&self, k: usize) -> bool {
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
    pub(super) fn prune(&mut self) {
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
                // person disagree): the older one stays (tracks are kept in creation order: `a`),
                // with the filter of the one confirmed more recently (so a young track born
                // beside a person, of a blob on their shadow, that drifts onto them and is
                // confirmed there first does not take their id).
                let same = a.position().distance(b.position()) < self.cfg.merge_m
                    || same_pixels(&a.last, &b.last);
                if same {
                    if b.unseen_s < a.unseen_s {
                        let newer = self.tracks[j].clone();
                        self.tracks[i].take_filter_of(&newer);
                    }
                    keep[j] = false;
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

/// Whether two boxes are one person seen twice: they cover each other, and their feet are
/// within a quarter of the taller's height in the image (one person hiding another stands
/// further back, their feet higher in the picture).
pub(super) fn same_pixels(a: &Player, b: &Player) -> bool {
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
