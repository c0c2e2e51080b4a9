//! Tennis ball detection: the paper's HSV thresholds, connected components, region properties,
//! and (with a calibration) the expected size of a 6.7 cm ball at each ground position.
//!
//! Pixels passing the paper's thresholds (H 0.16–0.20, S > 0.85, V > 0.7; beyond the paper, also
//! S > 0.7 and V > 0.45 in the same hue band, for balls in shade, far away or worn: such a yellow is
//! rare elsewhere on a court) seed regions that grow
//! into a looser optic-yellow band (the shaded side of the ball, blur, JPEG), so a ball in shade or
//! a few pixels across is still found. Regions are ranked by how round they are and, when the
//! camera is known, by how well their size matches a ball lying at that spot. The ground position
//! is where the camera ray through the ball's centre meets the plane z = 3.35 cm (the ball's
//! centre height), not where the centroid would land on the ground.
//!
//! Beyond the paper, a second stage finds balls the camera has pushed out of every yellow band
//! (white balance, clipping, JPEG, motion blur: a broadcast ball on a blue court images as a pale
//! cyan smear) by their contrast with the ground around them: a spot that is yellower, or
//! brighter, than every sample on a ring around it, at one of a few ring radii. A court line
//! fails that test (it is as bright along itself), a yellow ball lying on a line passes the
//! yellowness one. These contrast balls rank below every colour ball (scores under 0.5; colour
//! balls score 0.5–1) and, with a camera, only spots over the court and its run-off count.
mod colour;
mod contrast;
mod net;
mod streak;
use crate::camera::{Camera, ImagePoint, Posed};
use crate::court::{Court, CourtPoint};
use crate::vision::colour::{channel_median, differs_from_ground, is_paint};
use crate::world::BALL_RADIUS_M;
use colour::*;
use contrast::*;
use image::RgbImage;
use net::*;
use serde::{Deserialize, Serialize};
use streak::*;
/// Knobs of [`detect_balls`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BallOptions {
    /// Hue range, 0–1 (paper: 0.16–0.20).
    pub hue: [f32; 2],
    /// Smallest saturation (paper: 0.85).
    pub s_min: f32,
    /// Smallest value (paper: 0.7).
    pub v_min: f32,
    /// Beyond the paper, for balls in shade, far away or worn: seeds may also be this dark…
    pub shade_v_min: f32,
    /// …and this little saturated, when the hue is in the paper's band.
    pub shade_s_min: f32,
    /// Looser band the seeds grow into: hue range.
    pub grow_hue: [f32; 2],
    /// Looser band: smallest saturation.
    pub grow_s_min: f32,
    /// Looser band: smallest value.
    pub grow_v_min: f32,
    /// Largest eccentricity of a ball region (0 = circle).
    pub max_eccentricity: f64,
    /// With a camera: accepted ratio of region area to the expected ball area.
    pub area_ratio: [f64; 2],
    /// Most balls returned.
    pub max_balls: usize,
    /// Beyond the paper: also look for balls by their contrast with the ground around them.
    pub contrast: bool,
    /// Contrast stage: how much yellower (min(R, G) − B, 0–255) than every ring sample a spot
    /// must be.
    pub contrast_yellow: f32,
    /// Contrast stage: how much brighter (R + G + B, 0–765) than every ring sample a spot must be.
    pub contrast_bright: f32,
    /// Contrast stage: a spot brighter than every ring sample by less than `contrast_bright` but
    /// by this much counts only as a flying ball's motion streak (needs a camera).
    pub streak_bright: f32,
}
impl Default for BallOptions {
    fn default() -> Self {
        Self {
            hue: [0.16, 0.20],
            s_min: 0.85,
            v_min: 0.7,
            shade_v_min: 0.45,
            shade_s_min: 0.7,
            grow_hue: [0.13, 0.23],
            grow_s_min: 0.55,
            grow_v_min: 0.3,
            max_eccentricity: 0.85,
            area_ratio: [0.2, 2.5],
            max_balls: 8,
            contrast: true,
            contrast_yellow: 18.0,
            contrast_bright: 100.0,
            streak_bright: 70.0,
        }
    }
}
/// A detected ball.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ball {
    /// Centre of the ball in the image, pixels.
    pub pixel: [f64; 2],
    /// Where it touches the ground, metres (None without a camera).
    pub court_m: Option<[f64; 2]>,
    /// Radius of the region, pixels (from its area).
    pub radius_px: f64,
    /// 0–1, higher is more ball-like.
    pub score: f64,
    /// Found flying: a motion streak, or crossing the net's tape.
    #[serde(default)]
    pub flying: bool,
}

/// What a ball is doing, for the robot: only a ball on the ground is fetched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BallState {
    /// Lying on the ground (or rolling): a target.
    Ground,
    /// In a person's hand or on a racket: inside a person's box, above the ankles.
    Held,
    /// In the air: a motion streak, or crossing the net.
    Flight,
    /// Not on the court's surface: what surrounds it is not the court's ground (a mark on a
    /// score panel, a ball in the stands).
    Elsewhere,
}

/// The lowest share of a person's box that is the feet and ankles: a ball there lies on the
/// ground beside them.
const ANKLE_FRAC: f64 = 0.12;

/// Each ball's state on a still, given the people found in it: flying when found as a streak or
/// over the net; held when inside a person's box (`bbox_px`) above its lowest part (the ankles;
/// a racket's optic-yellow frame is held too); else on the ground.
pub fn ball_states(balls: &[Ball], people_bbox_px: &[[f64; 4]]) -> Vec<BallState> {
    balls
        .iter()
        .map(|b| {
            let [u, v] = b.pixel;
            let held = people_bbox_px.iter().any(|&[x, y, w, h]| {
                u >= x && u <= x + w && v >= y && v <= y + (1.0 - ANKLE_FRAC) * h
            });
            if b.flying {
                BallState::Flight
            } else if held {
                BallState::Held
            } else {
                BallState::Ground
            }
        })
        .collect()
}

/// [`ball_states`], and with the camera a ball said to lie on the ground must lie on the court's
/// own colours: most of a ring 2.5 radii round it is the court's or the run-off's ground (or its
/// shadow, or line paint), else it is [`BallState::Elsewhere`].
pub fn ball_states_in(
    img: &RgbImage,
    cam: &Camera,
    balls: &[Ball],
    people_bbox_px: &[[f64; 4]],
) -> Vec<BallState> {
    let grounds = ground_colours(img, &cam.posed());
    let (w, h) = (img.width() as i32, img.height() as i32);
    ball_states(balls, people_bbox_px)
        .into_iter()
        .zip(balls)
        .map(|(state, b)| {
            if state != BallState::Ground || grounds.is_empty() {
                return state;
            }
            let r = (2.5 * b.radius_px).round().max(4.0) as i32;
            let (cu, cv) = (b.pixel[0].round() as i32, b.pixel[1].round() as i32);
            let ring: Vec<[u8; 3]> = ring_offsets_of(r as usize)
                .iter()
                .map(|&(dx, dy)| (cu + dx, cv + dy))
                .filter(|&(u, v)| u >= 0 && v >= 0 && u < w && v < h)
                .map(|(u, v)| img.get_pixel(u as u32, v as u32).0)
                .collect();
            let court = ring
                .iter()
                .filter(|&&p| {
                    grounds
                        .iter()
                        .any(|&g| !differs_from_ground(p, g) || is_paint(p, g))
                })
                .count();
            if ring.is_empty() || (court as f64) < 0.5 * ring.len() as f64 {
                BallState::Elsewhere
            } else {
                state
            }
        })
        .collect()
}

/// The ball to fetch: the best-ranked one on the ground that lies where the robot may drive, the
/// court and its run-off ([`Court::in_play_area`]). A ball seen on the ground beyond it (behind
/// the fence, in the next court) is still reported, but the planner could not reach it.
pub fn target_ball(balls: &[Ball], states: &[BallState]) -> Option<Ball> {
    balls
        .iter()
        .zip(states)
        .find(|(b, s)| {
            **s == BallState::Ground
                && b.court_m
                    .is_some_and(|c| Court::in_play_area(CourtPoint::new(c[0], c[1])))
        })
        .map(|(b, _)| *b)
}
/// HSV (all 0–1) of an sRGB pixel.
pub fn hsv(p: [u8; 3]) -> (f32, f32, f32) {
    let (r, g, b) = (f32::from(p[0]), f32::from(p[1]), f32::from(p[2]));
    let mx = r.max(g).max(b);
    let mn = r.min(g).min(b);
    let d = mx - mn;
    let v = mx / 255.0;
    let s = if mx > 0.0 { d / mx } else { 0.0 };
    if d <= 0.0 {
        return (0.0, s, v);
    }
    let h = if mx == r {
        ((g - b) / d).rem_euclid(6.0)
    } else if mx == g {
        (b - r) / d + 2.0
    } else {
        (r - g) / d + 4.0
    };
    (h / 6.0, s, v)
}
/// Find balls, best first. With `camera`, sizes are checked against a ball lying at the spot and
/// the ground position is filled in.
pub fn detect_balls(img: &RgbImage, camera: Option<&Camera>, opts: &BallOptions) -> Vec<Ball> {
    let (w, h) = (img.width() as usize, img.height() as usize);
    // The camera's rotation worked out once for the many rays below.
    let posed = camera.map(Camera::posed);
    let camera = posed.as_ref();
    let spans = search_spans(camera, w, h);
    let (class, seeds) = classify_pixels(img, &spans, opts);
    let mut seen = vec![false; w * h];
    let mut out = Vec::new();
    let mut stack = Vec::new();
    for &start in &seeds {
        if seen[start] {
            continue;
        }
        let m = region_moments(start, (w, h), &class, &mut seen, &mut stack);
        out.extend(colour_ball(m, (w, h), camera, opts));
    }
    if opts.contrast {
        // The court's colours and lines, as the camera sees them, for both stages below.
        let grounds = camera
            .map(|cam| ground_colours(img, cam))
            .unwrap_or_default();
        let lines = camera.map(court_polylines).unwrap_or_default();
        let more = contrast_balls(img, camera, opts, &out, &spans, (&grounds, &lines));
        out.extend(more);
        if let Some(cam) = camera {
            out.extend(net_balls(img, cam, &grounds, &lines));
        }
    }
    out.sort_by(|a, b| b.score.total_cmp(&a.score));
    out.truncate(opts.max_balls);
    out
}
/// How far beyond the run-off's edge a ball may seem to lie, metres (a flying ball is seen beyond
/// the point under it).
const RUNOFF_MARGIN_M: f64 = 2.0;
/// Where the camera ray through pixel (`u`, `v`) meets the height of a ball's centre, when that
/// point is over the court or its run-off: a ball (lying, or flying over the court) is seen there,
/// not in the stands. None elsewhere, and above the horizon.
fn ball_point(cam: &Posed, u: f64, v: f64) -> Option<[f64; 3]> {
    cam.back_project(ImagePoint::new(u, v), BALL_RADIUS_M)
        .filter(|p| CourtPoint::new(p[0], p[1]).within_runoff(RUNOFF_MARGIN_M))
}
/// Cell size of [`search_spans`], pixels.
const SPAN_CELL_PX: usize = 32;
/// Per image row, the columns `[start, end)` where a ball could be seen: with a camera, the
/// 32-px cells with a corner whose ray meets the ball's centre height within the run-off and its
/// margin, and the cells next to those (the seen area is convex, so one run per row); without
/// one, every column.
fn search_spans(camera: Option<&Posed>, w: usize, h: usize) -> Vec<(usize, usize)> {
    let Some(cam) = camera else {
        return vec![(0, w); h];
    };
    let (cw, ch) = (w.div_ceil(SPAN_CELL_PX), h.div_ceil(SPAN_CELL_PX));
    // Corner (i, j) of the cell grid is in view of the area.
    let corner: Vec<bool> = (0..=ch)
        .flat_map(|j| (0..=cw).map(move |i| (i, j)))
        .map(|(i, j)| {
            let (u, v) = (
                (i * SPAN_CELL_PX).min(w) as f64,
                (j * SPAN_CELL_PX).min(h) as f64,
            );
            ball_point(cam, u, v).is_some()
        })
        .collect();
    let at = |i: usize, j: usize| corner[j * (cw + 1) + i];
    let grow = 1; // the cells next to those seen
    let mut cells = vec![(usize::MAX, 0usize); ch];
    for j in 0..ch {
        for i in 0..cw {
            if at(i, j) || at(i + 1, j) || at(i, j + 1) || at(i + 1, j + 1) {
                for c in &mut cells[j.saturating_sub(grow)..(j + grow + 1).min(ch)] {
                    c.0 = c.0.min(i.saturating_sub(grow));
                    c.1 = c.1.max((i + grow + 1).min(cw));
                }
            }
        }
    }
    (0..h)
        .map(|v| {
            let (a, b) = cells[v / SPAN_CELL_PX];
            if a >= b {
                (0, 0)
            } else {
                (a * SPAN_CELL_PX, (b * SPAN_CELL_PX).min(w))
            }
        })
        .collect()
}
/// Every court line's centre line as seen by `cam`: image points every metre along it (so the
/// lens's bending is followed), split where a point falls behind the camera.
fn court_polylines(cam: &Posed) -> Vec<Vec<ImagePoint>> {
    let mut out = Vec::new();
    for line in crate::court::Court::default().lines() {
        let (a, b) = line.centre_segment();
        let n = (a.distance(b).ceil() as usize).max(1);
        let mut run = Vec::new();
        for k in 0..=n {
            let t = k as f64 / n as f64;
            let p = CourtPoint::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
            match cam.project_ground(p) {
                Some(q) => run.push(q),
                None if run.len() >= 2 => out.push(std::mem::take(&mut run)),
                None => run.clear(),
            }
        }
        if run.len() >= 2 {
            out.push(run);
        }
    }
    out
}
/// Distance from `p` to the segment `a`–`b`, pixels.
fn segment_distance_px(p: ImagePoint, a: ImagePoint, b: ImagePoint) -> f64 {
    crate::geometry::point_segment_distance([p.u, p.v], [a.u, a.v], [b.u, b.v])
}
/// Eccentricity (0 = circle) of the ellipse with second moments `vxx`, `vyy`, `vxy`.
fn eccentricity(vxx: f64, vyy: f64, vxy: f64) -> f64 {
    let tr = vxx + vyy;
    let det = (vxx * vyy - vxy * vxy).max(0.0);
    let disc = (tr * tr / 4.0 - det).max(0.0).sqrt();
    let (l1, l2) = (tr / 2.0 + disc, (tr / 2.0 - disc).max(1e-9));
    (1.0 - l2 / l1).max(0.0).sqrt()
}
/// Distance from the camera to the point `p`, metres.
fn distance_m(cam: &Posed, p: [f64; 3]) -> f64 {
    ((p[0] - cam.position_m[0]).powi(2)
        + (p[1] - cam.position_m[1]).powi(2)
        + (p[2] - cam.position_m[2]).powi(2))
    .sqrt()
}
#[cfg(test)]
mod tests {
    /// A ball in a person's hand or on the racket is held, one by the feet lies on the ground,
    /// a streak flies; the target is the best-ranked ball on the ground.
    #[test]
    fn held_and_flying_balls_are_not_targets() {
        let ball = |u: f64, v: f64, score: f64, flying: bool| Ball {
            pixel: [u, v],
            court_m: Some([u / 100.0, v / 100.0]),
            radius_px: 4.0,
            score,
            flying,
        };
        let person = [[100.0, 100.0, 60.0, 170.0]];
        let balls = [
            ball(120.0, 180.0, 0.9, false), // in the hand
            ball(620.0, 300.0, 0.8, true),  // a streak
            ball(130.0, 265.0, 0.7, false), // by the feet
            ball(400.0, 400.0, 0.6, false), // alone on the court
        ];
        let states = ball_states(&balls, &person);
        assert_eq!(
            states,
            [
                BallState::Held,
                BallState::Flight,
                BallState::Ground,
                BallState::Ground
            ]
        );
        assert_eq!(
            target_ball(&balls, &states).map(|b| b.pixel),
            Some([130.0, 265.0])
        );
        assert_eq!(
            target_ball(&balls[..2], &states[..2]),
            None,
            "nothing to fetch"
        );
        // The best ball on the ground lies beyond the side run-off (9.145 m from the centre
        // line): the next one is fetched, and with it alone there is nothing to fetch.
        let beyond = Ball {
            court_m: Some([0.5, 10.5]),
            ..ball(300.0, 100.0, 0.95, false)
        };
        let with_beyond = [beyond, balls[3]];
        let grounds = [BallState::Ground, BallState::Ground];
        assert_eq!(
            target_ball(&with_beyond, &grounds).map(|b| b.pixel),
            Some([400.0, 400.0])
        );
        assert_eq!(target_ball(&with_beyond[..1], &grounds[..1]), None);
    }

    use super::*;
    use image::Rgb;

    /// A yellow disc on blue is found at its centre; a yellow bar is not a ball.
    #[test]
    fn disc_found_bar_rejected() {
        let mut img = RgbImage::from_pixel(200, 120, Rgb([40, 90, 160]));
        for y in 0..120u32 {
            for x in 0..200u32 {
                let (dx, dy) = (f64::from(x) - 60.3, f64::from(y) - 40.7);
                if dx.hypot(dy) <= 6.0 {
                    img.put_pixel(x, y, Rgb([214, 255, 28]));
                }
                if (140..190).contains(&x) && (80..84).contains(&y) {
                    img.put_pixel(x, y, Rgb([214, 255, 28]));
                }
            }
        }
        let balls = detect_balls(&img, None, &BallOptions::default());
        assert_eq!(balls.len(), 1, "{balls:?}");
        assert!(
            (balls[0].pixel[0] - 60.3).abs() < 0.3 && (balls[0].pixel[1] - 40.7).abs() < 0.3,
            "{balls:?}"
        );
        assert!((balls[0].radius_px - 6.0).abs() < 0.6);
    }

    /// The pre-test never rejects a pixel that a colour rule accepts (every 3rd level of each
    /// channel), and it rejects most of a grass court's green and a clay court's orange.
    #[test]
    fn pre_test_is_necessary() {
        let opts = BallOptions::default();
        let pre = PreTest::new(&opts);
        let accepted = |p: [u8; 3]| {
            let (h, s, v) = hsv(p);
            let band = |b: [f32; 2]| h >= b[0] && h <= b[1];
            (band(opts.hue) && s > opts.s_min && v > opts.v_min)
                || (band(opts.hue) && s > opts.shade_s_min && v > opts.shade_v_min)
                || (band(opts.grow_hue) && s > opts.grow_s_min && v > opts.grow_v_min)
        };
        let (mut n_acc, mut n_pass) = (0, 0);
        for r in (0..=255u8).step_by(3) {
            for g in (0..=255u8).step_by(3) {
                for b in (0..=255u8).step_by(3) {
                    let ok = pre.pass(r, g, b) == 1;
                    if accepted([r, g, b]) {
                        n_acc += 1;
                        assert!(ok, "{r} {g} {b} accepted but pre-rejected");
                    }
                    n_pass += usize::from(ok);
                }
            }
        }
        assert!(n_acc > 1000, "{n_acc}");
        // It is a pre-test, not a copy: it passes a few more than are accepted, far from all.
        assert!(n_pass < 4 * n_acc, "{n_pass} pass, {n_acc} accepted");
        for grass in [[70, 140, 50], [60, 120, 40], [90, 160, 60]] {
            assert_eq!(pre.pass(grass[0], grass[1], grass[2]), 0, "{grass:?}");
        }
        assert_eq!(pre.pass(180, 90, 60), 0, "clay");
    }

    #[test]
    fn pre_test_of_a_row_is_the_pixels_pre_test() {
        let pre = PreTest::new(&BallOptions::default());
        // Every 997th colour of the cube, 87 pixels a row (five runs of sixteen and seven more).
        let colours: Vec<u8> = (0..(1u32 << 24))
            .step_by(997)
            .flat_map(|c| [(c >> 16) as u8, (c >> 8) as u8, c as u8])
            .collect();
        let mut n_pass = 0;
        for row in colours.chunks(3 * 87) {
            let mut out = vec![9u8; row.len() / 3];
            pre.pass_row(row, &mut out);
            for (f, p) in out.iter().zip(row.chunks_exact(3)) {
                assert_eq!(*f, pre.pass(p[0], p[1], p[2]), "{p:?}");
                n_pass += usize::from(*f);
            }
        }
        assert!(n_pass > 0);
    }

    /// The contrast stage: a pale cyan-white blob on a blue court (what a broadcast camera makes
    /// of a ball) is found, below every colour ball's score; a line of the same colour is not a
    /// ball, nor is a pale yellow-green blob big enough to be a wall.
    #[test]
    fn contrast_ball_found_line_not() {
        let court = [85u8, 117, 164];
        let mut img = RgbImage::from_pixel(320, 240, Rgb(court));
        for y in 0..240u32 {
            for x in 0..320u32 {
                let d = (f64::from(x) - 100.4).hypot(f64::from(y) - 120.6);
                // Soft edge: full ball colour inside 3 px, fading out by 5 px.
                let t = ((5.0 - d) / 2.0).clamp(0.0, 1.0);
                if t > 0.0 {
                    let ball = [200.0, 235.0, 255.0];
                    let p =
                        [0, 1, 2].map(|c| (f64::from(court[c]) * (1.0 - t) + ball[c] * t) as u8);
                    img.put_pixel(x, y, Rgb(p));
                }
                if (40..280).contains(&y) && (220..223).contains(&x) {
                    img.put_pixel(x, y, Rgb([203, 235, 255]));
                }
                if (20..80).contains(&y) && (20..90).contains(&x) {
                    img.put_pixel(x, y, Rgb([150, 170, 120]));
                }
            }
        }
        let balls = detect_balls(&img, None, &BallOptions::default());
        assert_eq!(balls.len(), 1, "{balls:?}");
        let b = balls[0];
        assert!(
            (b.pixel[0] - 100.4).abs() < 0.5 && (b.pixel[1] - 120.6).abs() < 0.5,
            "{b:?}"
        );
        assert!(b.score > 0.0 && b.score < 0.5, "{b:?}");
        let off = BallOptions {
            contrast: false,
            ..Default::default()
        };
        assert!(detect_balls(&img, None, &off).is_empty());
    }

    /// HSV of optic yellow is inside the paper's band.
    #[test]
    fn optic_yellow_hsv() {
        let (h, s, v) = hsv([214, 255, 28]);
        assert!(
            (0.16..=0.20).contains(&h) && s > 0.85 && v > 0.7,
            "{h} {s} {v}"
        );
    }
}
