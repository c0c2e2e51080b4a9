//! The people on court as the UI follows them: each tracked person's place, trail and keep-out
//! disc (grown with the tracker's uncertainty, as the controller grows it), drawn on the image
//! and on the court map.

use crate::court::CourtPoint;
use crate::vision::player_tracker::TrackedPerson;
use egui::{Color32, Pos2, Stroke};
use std::collections::BTreeMap;

/// The tracked people and where each has been.
#[derive(Debug, Clone, Default)]
pub struct PeopleTrack {
    /// The people in the latest tracked frame, by id.
    pub people: Vec<TrackedPerson>,
    /// Each id's recent positions, oldest first (at most [`PeopleTrack::MAX_TRAIL`]).
    pub trails: BTreeMap<u32, Vec<CourtPoint>>,
    /// How many times people were reported.
    pub updates: u64,
}

impl PeopleTrack {
    /// Positions kept per person.
    pub const MAX_TRAIL: usize = 150;

    /// The people of a new frame: trails grow, people no longer followed lose theirs.
    pub fn update(&mut self, people: Vec<TrackedPerson>) {
        self.trails
            .retain(|id, _| people.iter().any(|p| p.id == *id));
        for p in &people {
            let q = CourtPoint::new(p.feet_court_m[0], p.feet_court_m[1]);
            let trail = self.trails.entry(p.id).or_default();
            if trail.last().is_none_or(|l| l.distance(q) > 0.02) {
                trail.push(q);
            }
            if trail.len() > Self::MAX_TRAIL {
                trail.drain(..trail.len() - Self::MAX_TRAIL);
            }
        }
        self.people = people;
        self.updates += 1;
    }

    /// Forget everyone (a new source or a new camera).
    pub fn clear(&mut self) {
        *self = Self::default();
    }

    /// The keep-out radius the controller keeps round `p`, metres.
    pub fn keep_out_m(p: &TrackedPerson, keep_out_m: f64, sigmas: f64) -> f64 {
        keep_out_m + sigmas * p.sigma_m.max(0.0)
    }
}

/// Colour of the tracked people's marks.
pub const PERSON: Color32 = Color32::from_rgb(120, 200, 255);
/// Colour of their keep-out discs.
pub const KEEP_OUT: Color32 = Color32::from_rgb(255, 120, 60);

/// A circle of radius `radius_m` round `c` on the ground, as a closed polyline (48 sides).
pub fn ground_circle(c: CourtPoint, radius_m: f64) -> Vec<CourtPoint> {
    (0..=48)
        .map(|k| {
            let a = f64::from(k) / 48.0 * std::f64::consts::TAU;
            CourtPoint::new(c.x + radius_m * a.cos(), c.y + radius_m * a.sin())
        })
        .collect()
}

/// Every tracked person: the keep-out disc (`keep_out_m` grown by `sigmas` σ), the trail, the
/// feet and the id, drawn through `point` / `polyline` from court metres to the screen.
pub fn draw_people(
    painter: &egui::Painter,
    track: &PeopleTrack,
    keep_out_m: f64,
    sigmas: f64,
    point: impl Fn(CourtPoint) -> Option<Pos2>,
    polyline: impl Fn(&[CourtPoint]) -> Vec<Pos2>,
) {
    for p in &track.people {
        let c = CourtPoint::new(p.feet_court_m[0], p.feet_court_m[1]);
        let r = PeopleTrack::keep_out_m(p, keep_out_m, sigmas);
        let disc = ground_circle(c, r);
        painter.line(polyline(&disc), Stroke::new(1.5, KEEP_OUT));
        if let Some(trail) = track.trails.get(&p.id) {
            if trail.len() >= 2 {
                painter.line(
                    polyline(trail),
                    Stroke::new(2.0, PERSON.gamma_multiply(0.7)),
                );
            }
        }
        if let Some(at) = point(c) {
            painter.circle_filled(at, 5.0, PERSON);
            let speed = p.velocity_mps[0].hypot(p.velocity_mps[1]);
            painter.text(
                at + egui::Vec2::new(7.0, -7.0),
                egui::Align2::LEFT_BOTTOM,
                format!("#{} {speed:.1} m/s ±{:.0} cm", p.id, p.sigma_m * 100.0),
                egui::FontId::proportional(13.0),
                PERSON,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn person(id: u32, x: f64) -> TrackedPerson {
        TrackedPerson {
            id,
            feet_court_m: [x, 1.0],
            velocity_mps: [1.0, 0.0],
            sigma_m: 0.1,
            bbox_px: [0.0; 4],
            feet_px: [0.0; 2],
            hits: 3,
            unseen_s: 0.0,
        }
    }

    /// Trails grow per id and go with their person; the keep-out grows with σ.
    #[test]
    fn trails_follow_ids() {
        let mut t = PeopleTrack::default();
        t.update(vec![person(1, 0.0), person(2, 5.0)]);
        t.update(vec![person(1, 0.5), person(2, 5.0)]);
        t.update(vec![person(1, 1.0)]);
        assert_eq!(t.trails[&1].len(), 3);
        assert!(
            !t.trails.contains_key(&2),
            "a person no longer followed loses the trail"
        );
        assert_eq!(t.updates, 3);
        let r = PeopleTrack::keep_out_m(&person(1, 0.0), 2.0, 2.0);
        assert!((r - 2.2).abs() < 1e-12);
    }
}
