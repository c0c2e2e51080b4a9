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

use crate::camera::{Camera, ImagePoint};
use crate::court::CourtPoint;
use crate::sim::scene::BALL_RADIUS_M;
use crate::vision::people::{channel_median, differs_from_ground, is_paint};
use image::RgbImage;
use serde::{Deserialize, Serialize};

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

/// A cheap pre-test that never rejects a pixel a colour rule of [`BallOptions`] accepts: it is at
/// least as bright and saturated as the loosest rule asks (S = (max − min) / max > s_floor, tested
/// as 64 (max − min) ≥ ⌊63.9 s_floor⌋ max, which never asks more), and with every hue band inside
/// 0–1/3 (red to green) blue is its smallest channel and the hue lies in the widest band: with
/// d = max − min, red the largest, hue = (G − B) / 6d ≥ h_lo asks G − B ≥ 6 h_lo d; green the
/// largest, hue = 1/3 − (R − B) / 6d ≤ h_hi asks R − B ≥ 6 (1/3 − h_hi) d (each holds by itself
/// when the other channel is the largest). Integer and branch-free, so it runs along a row fast;
/// only the pixels it passes get the full HSV conversion.
struct PreTest {
    s_need: u16,
    v_need: u8,
    warm_only: bool,
    g_need: u16,
    r_need: u16,
}

impl PreTest {
    fn new(opts: &BallOptions) -> Self {
        let v_floor = opts.v_min.min(opts.shade_v_min).min(opts.grow_v_min);
        let s_floor = opts.s_min.min(opts.shade_s_min).min(opts.grow_s_min);
        let (h_lo, h_hi) = (
            opts.hue[0].min(opts.grow_hue[0]),
            opts.hue[1].max(opts.grow_hue[1]),
        );
        let warm_only = h_lo > 0.0 && h_hi < 1.0 / 3.0;
        let need = |k: f32| {
            if warm_only {
                (63.9 * 6.0 * k).floor().clamp(0.0, 64.0) as u16
            } else {
                0
            }
        };
        Self {
            s_need: (63.9 * s_floor.clamp(0.0, 1.0)).floor() as u16,
            v_need: (255.0 * v_floor.clamp(0.0, 1.0)).floor() as u8,
            warm_only,
            g_need: need(h_lo),
            r_need: need(1.0 / 3.0 - h_hi),
        }
    }

    /// 1 when the pixel may pass a rule, 0 when it cannot.
    #[inline]
    fn pass(&self, r: u8, g: u8, b: u8) -> u8 {
        let mx = r.max(g).max(b);
        let mn = r.min(g).min(b);
        let d = u16::from(mx - mn);
        u8::from(64 * d >= self.s_need * u16::from(mx))
            & u8::from(mx >= self.v_need)
            & u8::from(!self.warm_only || b == mn)
            & u8::from(64 * u16::from(g - mn) >= self.g_need * d)
            & u8::from(64 * u16::from(r - mn) >= self.r_need * d)
    }
}

/// Find balls, best first. With `camera`, sizes are checked against a ball lying at the spot and
/// the ground position is filled in.
pub fn detect_balls(img: &RgbImage, camera: Option<&Camera>, opts: &BallOptions) -> Vec<Ball> {
    let (w, h) = (img.width() as usize, img.height() as usize);
    let raw = img.as_raw();
    // 0 = no, 1 = grow band, 2 = seed.
    let mut class = vec![0u8; w * h];
    let mut seeds = Vec::new();
    let pre = PreTest::new(opts);
    let spans = search_spans(camera, w, h);
    let mut pass = vec![0u8; w];
    for (y, row) in raw.chunks_exact(3 * w).enumerate() {
        let (u0, u1) = spans[y];
        let pass = &mut pass[u0..u1];
        for (f, px) in pass.iter_mut().zip(row[3 * u0..3 * u1].chunks_exact(3)) {
            *f = pre.pass(px[0], px[1], px[2]);
        }
        for x in pass
            .iter()
            .enumerate()
            .filter(|(_, &f)| f != 0)
            .map(|(x, _)| x + u0)
        {
            let i = y * w + x;
            let px = &row[3 * x..3 * x + 3];
            let (hh, s, v) = hsv([px[0], px[1], px[2]]);
            let in_band = hh >= opts.hue[0] && hh <= opts.hue[1];
            let paper = in_band && s > opts.s_min && v > opts.v_min;
            let shade = in_band && s > opts.shade_s_min && v > opts.shade_v_min;
            if paper || shade {
                class[i] = 2;
                seeds.push(i);
            } else if hh >= opts.grow_hue[0]
                && hh <= opts.grow_hue[1]
                && s > opts.grow_s_min
                && v > opts.grow_v_min
            {
                class[i] = 1;
            }
        }
    }
    let mut seen = vec![false; w * h];
    let mut out = Vec::new();
    let mut stack = Vec::new();
    for &start in &seeds {
        if seen[start] {
            continue;
        }
        // Flood fill (8-connected) over seed and grow pixels.
        let (mut n, mut sx, mut sy, mut sxx, mut syy, mut sxy) = (0.0f64, 0.0, 0.0, 0.0, 0.0, 0.0);
        stack.push(start);
        seen[start] = true;
        while let Some(i) = stack.pop() {
            let (x, y) = ((i % w) as f64, (i / w) as f64);
            n += 1.0;
            sx += x;
            sy += y;
            sxx += x * x;
            syy += y * y;
            sxy += x * y;
            let (xi, yi) = (i % w, i / w);
            for dy in [-1i64, 0, 1] {
                for dx in [-1i64, 0, 1] {
                    let (nx, ny) = (xi as i64 + dx, yi as i64 + dy);
                    if nx < 0 || ny < 0 || nx >= w as i64 || ny >= h as i64 {
                        continue;
                    }
                    let j = ny as usize * w + nx as usize;
                    if !seen[j] && class[j] != 0 {
                        seen[j] = true;
                        stack.push(j);
                    }
                }
            }
        }
        if n < 3.0 || n > 0.02 * (w * h) as f64 {
            continue;
        }
        let (cx, cy) = (sx / n, sy / n);
        // Eccentricity of the equivalent ellipse.
        let ecc = eccentricity(sxx / n - cx * cx, syy / n - cy * cy, sxy / n - cx * cy);
        let radius_px = (n / std::f64::consts::PI).sqrt();
        // Off the optical axis a sphere images as an ellipse stretched radially: semi-axes
        // f·α/cos²θ and f·α/cosθ for angular radius α at angle θ off axis, so its eccentricity
        // is sin θ and its area grows as 1/cos³θ (wide webcams see θ of 50° at the edges).
        let cos_off = camera.map_or(1.0, |cam| {
            let ray = cam.ray(ImagePoint::new(cx, cy)).normalize();
            let axis = cam.world_from_camera() * nalgebra::Vector3::new(0.0, 0.0, 1.0);
            ray.dot(&axis).clamp(0.2, 1.0)
        });
        let ecc_allowed = opts
            .max_eccentricity
            .max((1.0 - cos_off * cos_off).sqrt() + 0.15)
            .min(0.97);
        // Small regions cannot show their shape.
        if radius_px >= 2.5 && ecc > ecc_allowed {
            continue;
        }
        // Colour balls rank above every contrast ball: 0.5–1.
        let mut score = 0.5 + 0.5 * (1.0 - 0.5 * ecc);
        let mut court_m = None;
        if let Some(cam) = camera {
            let Some(p) = ball_point(cam, cx, cy) else {
                continue;
            };
            let expected = cam.focal_px * BALL_RADIUS_M / distance_m(cam, p);
            let expected_area = std::f64::consts::PI * expected * expected / cos_off.powi(3);
            let ratio = n / expected_area.max(1.0);
            if ratio < opts.area_ratio[0] || ratio > opts.area_ratio[1] {
                continue;
            }
            score = 0.5 + (score - 0.5) * (-(ratio.ln()).powi(2)).exp();
            court_m = Some([p[0], p[1]]);
        }
        out.push(Ball {
            pixel: [cx, cy],
            court_m,
            radius_px,
            score,
        });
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
fn ball_point(cam: &Camera, u: f64, v: f64) -> Option<[f64; 3]> {
    cam.back_project(ImagePoint::new(u, v), BALL_RADIUS_M)
        .filter(|p| CourtPoint::new(p[0], p[1]).within_runoff(RUNOFF_MARGIN_M))
}

/// Cell size of [`search_spans`], pixels.
const SPAN_CELL_PX: usize = 32;

/// Per image row, the columns `[start, end)` where a ball could be seen: with a camera, the
/// 32-px cells with a corner whose ray meets the ball's centre height within the run-off and its
/// margin, and the cells next to those (the seen area is convex, so one run per row); without
/// one, every column.
fn search_spans(camera: Option<&Camera>, w: usize, h: usize) -> Vec<(usize, usize)> {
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

/// Ring radii of the contrast stage, half-resolution pixels (4–16 px at full resolution).
const RING_RADII: [i32; 4] = [2, 3, 5, 8];

/// Offsets of 16 samples on a circle of radius `r` (deduplicated; the four axis samples first, as
/// they fail soonest on flat ground).
fn ring_offsets(r: i32) -> Vec<(i32, i32)> {
    let mut out = vec![(r, 0), (-r, 0), (0, r), (0, -r)];
    for k in 0..16 {
        let a = f64::from(k) * std::f64::consts::PI / 8.0;
        let o = (
            (f64::from(r) * a.cos()).round() as i32,
            (f64::from(r) * a.sin()).round() as i32,
        );
        if !out.contains(&o) {
            out.push(o);
        }
    }
    out
}

/// Yellowness (min(R, G) − B) and brightness (R + G + B) of an sRGB pixel.
fn yellow_bright(p: &[u8]) -> (i32, i32) {
    let (r, g, b) = (i32::from(p[0]), i32::from(p[1]), i32::from(p[2]));
    (r.min(g) - b, r + g + b)
}

/// The contrast stage (see the module doc): spots yellower or brighter than every sample on a ring
/// around them, found on a half-resolution image, then measured at full resolution. Spots within
/// a ball's size of a ball in `found` are left out.
fn contrast_balls(
    img: &RgbImage,
    camera: Option<&Camera>,
    opts: &BallOptions,
    found: &[Ball],
    spans: &[(usize, usize)],
    (grounds, lines): (&[[f64; 3]], &[Vec<ImagePoint>]),
) -> Vec<Ball> {
    let (w, h) = (img.width() as usize, img.height() as usize);
    let (hw, hh) = (w / 2, h / 2);
    let margin = RING_RADII[RING_RADII.len() - 1] as usize + 1;
    if hw <= 2 * margin || hh <= 2 * margin {
        return Vec::new();
    }
    let raw = img.as_raw();
    // Spots are looked for where a ball could be seen (`spans`, per full-resolution row); their
    // rings reach `margin` half-resolution pixels further, where the planes are computed too.
    let half_span = |y2: usize, grow: usize| {
        let (lo, hi) = (y2.saturating_sub(grow), (y2 + grow + 1).min(hh));
        let (a, b) = (lo * 2..hi * 2)
            .map(|y| spans[y])
            .filter(|&(a, b)| a < b)
            .fold((usize::MAX, 0), |(a0, b0), (a, b)| (a0.min(a), b0.max(b)));
        if a >= b {
            (0, 0)
        } else {
            ((a / 2).saturating_sub(grow), (b.div_ceil(2) + grow).min(hw))
        }
    };
    // 2×2 sums of yellowness and brightness.
    let mut planes = [vec![0i16; hw * hh], vec![0i16; hw * hh]];
    for y in 0..2 * hh {
        let (x0, x1) = half_span(y / 2, margin);
        let row = &raw[(y * w + 2 * x0) * 3..(y * w + 2 * x1) * 3];
        let base = (y / 2) * hw + x0;
        let [yel, lum] = &mut planes;
        for (x, px) in row.chunks_exact(6).enumerate() {
            let (y0, l0) = yellow_bright(&px[..3]);
            let (y1, l1) = yellow_bright(&px[3..]);
            yel[base + x] += (y0 + y1) as i16;
            lum[base + x] += (l0 + l1) as i16;
        }
    }
    let thresholds = [
        (4.0 * opts.contrast_yellow).round() as i16,
        (4.0 * opts.contrast_bright).round() as i16,
    ];
    // Fainter bright spots are looked for too, as streaks, when the camera says how big a ball is.
    let search = [
        thresholds[0],
        if camera.is_some() {
            thresholds[1].min((4.0 * opts.streak_bright).round() as i16)
        } else {
            thresholds[1]
        },
    ];
    let rings: Vec<Vec<isize>> = RING_RADII
        .iter()
        .map(|&r| {
            ring_offsets(r)
                .into_iter()
                .map(|(dx, dy)| dy as isize * hw as isize + dx as isize)
                .collect()
        })
        .collect();
    let neighbours: [isize; 8] = {
        let s = hw as isize;
        [-s - 1, -s, -s + 1, -1, 1, s - 1, s, s + 1]
    };
    // (half-resolution index, ring indices, plane (0 yellowness, 1 brightness), streak only).
    let mut spots = Vec::new();
    let mut best = vec![i16::MIN; hw];
    for (which, plane) in planes.iter().enumerate() {
        let t = search[which];
        for y in margin..hh - margin {
            let (x0, x1) = half_span(y, 0);
            let (x0, x1) = (x0.max(margin), x1.min(hw - margin));
            if x0 >= x1 {
                continue;
            }
            let row = &plane[y * hw..(y + 1) * hw];
            // A cheap necessary test, vectorised along the row: some ring's left and right
            // samples are both darker by the threshold.
            best.fill(i16::MIN);
            for &r in &RING_RADII {
                let r = r as usize;
                let n = hw - 2 * r;
                let (left, mid, right) = (&row[..n], &row[r..r + n], &row[2 * r..]);
                for (((b, &l), &m), &rr) in best[r..r + n].iter_mut().zip(left).zip(mid).zip(right)
                {
                    *b = (*b).max(m.saturating_sub(l.max(rr)));
                }
            }
            for (x, &b) in best.iter().enumerate().take(x1).skip(x0) {
                if b < t {
                    continue;
                }
                let c = y * hw + x;
                let v = plane[c];
                if neighbours
                    .iter()
                    .any(|&o| plane[(c as isize + o) as usize] > v)
                {
                    continue;
                }
                // Each passing ring's contrast: how much darker its brightest sample is (a ring
                // is left as soon as one sample fails).
                let margins: Vec<(usize, i16)> = rings
                    .iter()
                    .enumerate()
                    .filter_map(|(k, ring)| {
                        let mut m = i16::MAX;
                        for &o in ring {
                            m = m.min(v - plane[(c as isize + o) as usize]);
                            if m < t {
                                return None;
                            }
                        }
                        Some((k, m))
                    })
                    .collect();
                if !margins.is_empty() {
                    // The rings a spot passes at the full threshold, or, for a faint spot (a
                    // streak or nothing), the rings it passes at the streak threshold.
                    let strong = margins.iter().any(|&(_, m)| m >= thresholds[which]);
                    let ks: Vec<usize> = margins
                        .into_iter()
                        .filter(|&(_, m)| !strong || m >= thresholds[which])
                        .map(|(k, _)| k)
                        .collect();
                    spots.push((c, ks, which, !strong));
                }
            }
        }
    }
    let mut out: Vec<Ball> = Vec::new();
    for (c, ks, which, faint) in spots {
        let (u0, v0) = (2 * (c % hw), 2 * (c / hw));
        // Measured with every ring that passed; the best measurement stands.
        let ball = ks
            .iter()
            .filter_map(|&k| {
                let ring_px = 2 * RING_RADII[k] as usize;
                let spot = Spot {
                    u0,
                    v0,
                    ring_px,
                    which,
                    streak_only: faint,
                };
                measure_spot(img, camera, grounds, lines, spot)
            })
            .max_by(|a, b| a.score.total_cmp(&b.score));
        if let Some(ball) = ball {
            let near = |b: &Ball| {
                (b.pixel[0] - ball.pixel[0]).hypot(b.pixel[1] - ball.pixel[1])
                    < (2.0 * b.radius_px.max(ball.radius_px)).max(3.0)
            };
            if found.iter().any(near) {
                continue;
            }
            if let Some(i) = out.iter().position(near) {
                if out[i].score < ball.score {
                    out[i] = ball;
                }
                continue;
            }
            out.push(ball);
        }
    }
    out
}

/// The colours of the court's surface and of its run-off (medians of a grid of ground points
/// seen by `cam`; the few that land on lines do not move a median).
fn ground_colours(img: &RgbImage, cam: &Camera) -> Vec<[f64; 3]> {
    let (w, h) = (f64::from(img.width()), f64::from(img.height()));
    let mut inside = Vec::new();
    let mut around = Vec::new();
    let step = 0.7;
    let (xmax, ymax) = (
        crate::court::HALF_LENGTH_M + crate::court::RUNOFF_BEHIND_M,
        crate::court::HALF_WIDTH_DOUBLES_M + crate::court::RUNOFF_SIDE_M,
    );
    let mut x = -xmax + step / 2.0;
    while x < xmax {
        let mut y = -ymax + step / 2.0;
        while y < ymax {
            if let Some(q) = cam.project_ground(crate::court::CourtPoint::new(x, y)) {
                if q.u >= 0.0 && q.v >= 0.0 && q.u <= w - 1.0 && q.v <= h - 1.0 {
                    let p = img.get_pixel(q.u.round() as u32, q.v.round() as u32).0;
                    if x.abs() < crate::court::HALF_LENGTH_M
                        && y.abs() < crate::court::HALF_WIDTH_DOUBLES_M
                    {
                        inside.push(p);
                    } else {
                        around.push(p);
                    }
                }
            }
            y += step;
        }
        x += step;
    }
    let mut buf = [Vec::new(), Vec::new(), Vec::new()];
    [inside, around]
        .into_iter()
        .filter(|v| v.len() >= 5)
        .map(|v| crate::vision::people::channel_median(v.into_iter(), &mut buf))
        .collect()
}

/// Measure a contrast spot found near full-resolution pixel (`u0`, `v0`) (the top-left of its 2×2
/// cell) whose ring of radius `ring_px` was darker (`which` 1) or less yellow (`which` 0): the
/// ground colour is the per-channel median of the ring, the spot is every pixel connected to the
/// peak whose excess over the ground is at least half the peak's. With `grounds` (the court's
/// colours) a ball lies on them: most of the ring must look like the ground or its shadow, nearly
/// all of it like those or line paint. None when that fails, when the spot reaches past the ring
/// (part of something bigger) or is too small, or with a camera when it lies off the court and
/// its run-off, is not ball-sized for a ball lying there, or is a spot on a court line that is
/// not yellow itself (far lines break up into dashes of paint).
///
/// A spot may also be a flying ball's motion streak (see [`streak_score`]): then it scores as
/// one, if that is more. A spot found only as a streak (`streak_only`) is None unless it is one.
fn measure_spot(
    img: &RgbImage,
    camera: Option<&Camera>,
    grounds: &[[f64; 3]],
    lines: &[Vec<ImagePoint>],
    spot: Spot,
) -> Option<Ball> {
    let Spot {
        u0,
        v0,
        ring_px,
        which,
        streak_only,
    } = spot;
    let (w, h) = (img.width() as usize, img.height() as usize);
    // The spot may reach a little past the ring between its samples: measured out to 1.5 rings.
    let r = (3 * ring_px / 2) as i64 + 1;
    let (cu, cv) = (u0 as i64 + 1, v0 as i64 + 1);
    if cu - r - 1 < 0 || cv - r - 1 < 0 || cu + r + 1 >= w as i64 || cv + r + 1 >= h as i64 {
        return None;
    }
    if camera.is_some_and(|cam| ball_point(cam, cu as f64, cv as f64).is_none()) {
        return None;
    }
    let px = |u: i64, v: i64| img.get_pixel(u as u32, v as u32).0;
    let ring: Vec<[u8; 3]> = ring_offsets(ring_px as i32)
        .into_iter()
        .map(|(dx, dy)| px(cu + i64::from(dx), cv + i64::from(dy)))
        .collect();
    // Share of the ring on the ground or its shadow, and on those or the paint of a line.
    let on_court = if grounds.is_empty() {
        1.0
    } else {
        let (mut bare, mut painted) = (0usize, 0usize);
        for &p in &ring {
            if grounds.iter().any(|&g| !differs_from_ground(p, g)) {
                bare += 1;
            } else if grounds.iter().any(|&g| is_paint(p, g)) {
                painted += 1;
            }
        }
        let n = ring.len() as f64;
        if (bare as f64) < 0.6 * n || ((bare + painted) as f64) < 0.8 * n {
            return None;
        }
        (bare + painted) as f64 / n
    };
    let mut buf = [Vec::new(), Vec::new(), Vec::new()];
    let ground = channel_median(ring.iter().copied(), &mut buf).map(|c| c as u8);
    let q = |p: [u8; 3]| {
        let (y, l) = yellow_bright(&p);
        if which == 0 {
            y
        } else {
            l
        }
    };
    let q_ground = q(ground);
    // A ball lies on even ground: the spread of the ring (less its two extremes at each end: a
    // line or the ball's own blur may cross it) says how cluttered the spot's surroundings are
    // (letters, people, chairs).
    let mut qs: Vec<i32> = ring.iter().map(|&p| q(p)).collect();
    qs.sort_unstable();
    let spread = qs[qs.len() - 3] - qs[2];
    // Excess over the ground inside the ring's disc (side 2r − 1).
    let side = (2 * r - 1) as usize;
    let (u_lo, v_lo) = (cu - r + 1, cv - r + 1);
    let mut excess = vec![0i32; side * side];
    let (mut peak, mut at) = (0, 0);
    for (j, row) in excess.chunks_exact_mut(side).enumerate() {
        for (i, e) in row.iter_mut().enumerate() {
            *e = q(px(u_lo + i as i64, v_lo + j as i64)) - q_ground;
            if *e > peak {
                (peak, at) = (*e, j * side + i);
            }
        }
    }
    if peak <= 0 {
        return None;
    }
    let half = (peak + 1) / 2;
    let mut inside = vec![false; side * side];
    let mut stack = vec![at];
    inside[at] = true;
    // Excess-weighted sums for the centre, plain ones for the shape, and the colour excess.
    let (mut sw, mut sx, mut sy) = (0.0f64, 0.0f64, 0.0f64);
    let mut m = [0.0f64; 6]; // n, Σx, Σy, Σxx, Σyy, Σxy
    let mut colour = [0.0f64; 3];
    while let Some(k) = stack.pop() {
        let (i, j) = (k % side, k / side);
        if i == 0 || j == 0 || i == side - 1 || j == side - 1 {
            return None;
        }
        let (x, y) = (i as f64, j as f64);
        let e = f64::from(excess[k]);
        sw += e;
        sx += e * x;
        sy += e * y;
        for (acc, add) in m.iter_mut().zip([1.0, x, y, x * x, y * y, x * y]) {
            *acc += add;
        }
        let p = px(u_lo + i as i64, v_lo + j as i64);
        for ch in 0..3 {
            colour[ch] += f64::from(p[ch]) - f64::from(ground[ch]);
        }
        for kk in [
            k - side - 1,
            k - side,
            k - side + 1,
            k - 1,
            k + 1,
            k + side - 1,
            k + side,
            k + side + 1,
        ] {
            if !inside[kk] && excess[kk] >= half {
                inside[kk] = true;
                stack.push(kk);
            }
        }
    }
    let n = m[0];
    if n < 3.0 {
        return None;
    }
    let (cx, cy) = (u_lo as f64 + sx / sw, v_lo as f64 + sy / sw);
    let (mx, my) = (m[1] / n, m[2] / n);
    let ecc = eccentricity(m[3] / n - mx * mx, m[4] / n - my * my, m[5] / n - mx * my);
    let radius_px = (n / std::f64::consts::PI).sqrt();
    // How much of the excess is yellow (1: all of it, 0: neutral or blue).
    let [dr, dg, db] = colour.map(|c| c / n);
    let yellow = ((dr.min(dg) - db) / dr.max(dg).max(db).max(1.0)).clamp(0.0, 1.0);
    let contrast = f64::from(peak) / if which == 0 { 60.0 } else { 300.0 };
    let even = (-2.0 * f64::from(spread) / f64::from(peak)).exp();
    let mut score = 0.5
        * (1.0 - 0.5 * ecc)
        * (0.25 + 0.75 * yellow)
        * (1.0 - (-contrast).exp())
        * even
        * on_court;
    let mut court_m = None;
    if let Some(cam) = camera {
        let p = ball_point(cam, cx, cy)?;
        // Paint is neutral (on a blue court it is yellower than the ground, but not yellow).
        let [sr, sg, sb] = [0, 1, 2].map(|c| f64::from(ground[c]) + colour[c] / n);
        if sr.min(sg) - sb < 20.0 {
            // Within 2 px of a line's paint, widened by the spot's radius.
            let on_paint = lines.iter().any(|l| {
                l.windows(2).any(|ab| {
                    segment_distance_px(ImagePoint::new(cx, cy), ab[0], ab[1]) <= 2.0 + radius_px
                })
            });
            if on_paint {
                return None;
            }
        }
        let expected = cam.focal_px * BALL_RADIUS_M / distance_m(cam, p);
        // Motion blur smears a flying ball over several of its own sizes.
        let ratio = n / (std::f64::consts::PI * expected * expected).max(1.0);
        if !(0.2..=8.0).contains(&ratio) {
            return None;
        }
        score *= (-(ratio.ln()).powi(2) / 4.0).exp();
        court_m = Some([p[0], p[1]]);
        let streak = (which == 1)
            .then(|| {
                let headroom = 765 - ground.iter().map(|&c| i32::from(c)).sum::<i32>();
                let bar = Bar {
                    moments: m,
                    centre: [cx, cy],
                    peak,
                    headroom,
                };
                streak_score(img, grounds, lines, bar, 2.0 * expected, contrast, even)
            })
            .flatten();
        match streak {
            Some(s) => score = score.max(s),
            None if streak_only => return None,
            None => {}
        }
    } else if streak_only {
        return None;
    }
    Some(Ball {
        pixel: [cx, cy],
        court_m,
        radius_px,
        score,
    })
}

/// A spot of the contrast stage: the top-left full-resolution pixel (`u0`, `v0`) of its 2×2
/// cell, the radius of the ring it passed (full-resolution pixels), the plane (0 yellowness,
/// 1 brightness), and whether it passed only the fainter streak threshold.
#[derive(Debug, Clone, Copy)]
struct Spot {
    u0: usize,
    v0: usize,
    ring_px: usize,
    which: usize,
    streak_only: bool,
}

/// A bright region of the contrast stage, as a candidate streak: its moments (n, Σx, Σy, Σxx,
/// Σyy, Σxy), centre (pixels), peak excess brightness over the ground (R + G + B) and the most
/// any object could have there (white less the ground).
#[derive(Debug, Clone, Copy)]
struct Bar {
    moments: [f64; 6],
    centre: [f64; 2],
    peak: i32,
    headroom: i32,
}

/// A flying ball's motion streak (beyond the paper): a broadcast camera's exposure smears a
/// served or struck ball into a faint straight bar, a ball wide and several long. Each pixel in
/// it sees the ball for about a diameter's share of the bar's length, so the bar is paler than
/// the ball by that share. The bar is a streak when
/// - it is at least 2.5 times as long as wide, two ball diameters (`diameter_px`, for a ball at
///   that spot) long and at most 30, and 0.55–1.5 diameters (and 1 px) wide (the slide marks of
///   a clay court and line pieces are thinner than the ball there);
/// - it is no brighter than a white ball diluted by its length allows, with 20 % to spare
///   (sunlit stripes between shadows and white shoes are far brighter);
/// - it does not run along a court line of `lines` (within 15° and 3 px plus its width: a far
///   line seen through the net's mesh breaks into such bars);
/// - the frame around it is bare ground (≥ 90 % of its samples): shoes, chairs and posts touch
///   something else;
/// - its surroundings are even: a faint bar can only be told from a surface's marks on an even
///   surface, so the ring's spread must be within about 8 % of the bar's peak (`even` ≥ 0.85;
///   clay courts' slide marks measured 0.66–0.85, a served ball's streak on a hard court 0.94, a
///   rendered one with sensor noise 0.86).
///
/// Its score, under 0.5 like every contrast ball, then rests on its `contrast`, evenness and
/// bare frame, not on roundness, yellowness or area (a streak has none of a ball's).
fn streak_score(
    img: &RgbImage,
    grounds: &[[f64; 3]],
    lines: &[Vec<ImagePoint>],
    bar: Bar,
    diameter_px: f64,
    contrast: f64,
    even: f64,
) -> Option<f64> {
    if grounds.is_empty() || even < 0.85 {
        return None;
    }
    let (len, wid, axis) = principal_axes(&bar.moments);
    if len < 2.5 * wid
        || len < 2.0 * diameter_px
        || len > 30.0 * diameter_px
        || wid > 1.5 * diameter_px + 1.0
        || wid < 0.55 * diameter_px
        || f64::from(bar.peak) * len / diameter_px > 1.2 * f64::from(bar.headroom)
    {
        return None;
    }
    let c = ImagePoint::new(bar.centre[0], bar.centre[1]);
    let along_line = lines.iter().any(|l| {
        l.windows(2).any(|ab| {
            let (du, dv) = (ab[1].u - ab[0].u, ab[1].v - ab[0].v);
            let sin = (axis[0] * dv - axis[1] * du).abs() / du.hypot(dv).max(1e-9);
            sin < 0.26 && segment_distance_px(c, ab[0], ab[1]) <= 3.0 + wid
        })
    });
    if along_line {
        return None;
    }
    let gap = (wid / 2.0).max(2.0);
    let bare = frame_bare(img, grounds, bar.centre, axis, len / 2.0, wid / 2.0, gap);
    (bare >= 0.9).then(|| 0.5 * (1.0 - (-contrast).exp()) * even * bare)
}

/// Length and width (pixels) of the rectangle with the region moments `m` (n, Σx, Σy, Σxx, Σyy,
/// Σxy), and the unit direction of its length.
fn principal_axes(m: &[f64; 6]) -> (f64, f64, [f64; 2]) {
    let n = m[0].max(1.0);
    let (mx, my) = (m[1] / n, m[2] / n);
    let (vxx, vyy, vxy) = (m[3] / n - mx * mx, m[4] / n - my * my, m[5] / n - mx * my);
    let tr = vxx + vyy;
    let disc = ((vxx - vyy).powi(2) / 4.0 + vxy * vxy).sqrt();
    let (l1, l2) = (tr / 2.0 + disc, (tr / 2.0 - disc).max(0.0));
    let phi = 0.5 * (2.0 * vxy).atan2(vxx - vyy);
    // A uniform bar of length L has variance L²/12 along it (pixels are 1 wide: +1).
    (
        (12.0 * l1).sqrt().max(1.0),
        (12.0 * l2).sqrt().max(1.0),
        [phi.cos(), phi.sin()],
    )
}

/// Share of samples on the frame `gap` px outside the rectangle centred at `c` with half-length
/// `half_len` along `axis` and half-width `half_wid` that look like bare ground (one of
/// `grounds` or its shadow).
fn frame_bare(
    img: &RgbImage,
    grounds: &[[f64; 3]],
    c: [f64; 2],
    axis: [f64; 2],
    half_len: f64,
    half_wid: f64,
    gap: f64,
) -> f64 {
    let (w, h) = (f64::from(img.width()), f64::from(img.height()));
    let normal = [-axis[1], axis[0]];
    let (a, b) = (half_len + gap, half_wid + gap);
    let mut samples = Vec::new();
    // A sample about every 2 px along each side (extent is half the side).
    let steps = |extent: f64| (extent.ceil() as usize).max(2);
    let nl = steps(a);
    for k in 0..=nl {
        let t = -a + 2.0 * a * k as f64 / nl as f64;
        samples.push((t, b));
        samples.push((t, -b));
    }
    let nw = steps(b);
    for k in 1..nw {
        let s = -b + 2.0 * b * k as f64 / nw as f64;
        samples.push((a, s));
        samples.push((-a, s));
    }
    let (mut bare, mut seen) = (0usize, 0usize);
    for (t, s) in samples {
        let (u, v) = (
            c[0] + t * axis[0] + s * normal[0],
            c[1] + t * axis[1] + s * normal[1],
        );
        if u < 0.0 || v < 0.0 || u > w - 1.0 || v > h - 1.0 {
            continue;
        }
        seen += 1;
        let p = img.get_pixel(u.round() as u32, v.round() as u32).0;
        bare += usize::from(grounds.iter().any(|&g| !differs_from_ground(p, g)));
    }
    if seen == 0 {
        0.0
    } else {
        bare as f64 / seen as f64
    }
}

/// Balls crossing the net (beyond the paper): seen from behind a baseline a ball flying over
/// the net is a small pale bump on the net's top tape, which every ring of the contrast stage
/// crosses. The tape is followed through `cam` (found within 6 px of its projection, its offset
/// smoothed along it), and what stands just above it (2–5 px) is compared with the ground behind
/// (9–13 px): a run of samples brighter there than the tape's own blur leaves elsewhere along
/// it, ball-sized and not where a court line (`lines`) crosses the tape, is a ball.
fn net_balls(
    img: &RgbImage,
    cam: &Camera,
    grounds: &[[f64; 3]],
    lines: &[Vec<ImagePoint>],
) -> Vec<Ball> {
    use crate::court::{NET_HEIGHT_CENTRE_M, NET_HEIGHT_POST_M, NET_POST_Y_M};
    let (w, h) = (f64::from(img.width()), f64::from(img.height()));
    let tape = |y: f64| {
        NET_HEIGHT_CENTRE_M + (NET_HEIGHT_POST_M - NET_HEIGHT_CENTRE_M) * y.abs() / NET_POST_Y_M
    };
    let y_end = NET_POST_Y_M - 0.3;
    let (Some(a), Some(b)) = (
        cam.project([0.0, -y_end, tape(y_end)]),
        cam.project([0.0, y_end, tape(y_end)]),
    ) else {
        return Vec::new();
    };
    let n = ((a.u - b.u).hypot(a.v - b.v).ceil() as usize).clamp(2, 8192);
    let lum = |u: f64, v: f64| -> Option<f64> {
        if u < 0.0 || v < 0.0 || u > w - 1.0 || v > h - 1.0 {
            return None;
        }
        let p = img.get_pixel(u.round() as u32, v.round() as u32).0;
        Some(p.iter().map(|&c| f64::from(c)).sum())
    };
    // Per sample: tape point, unit normal pointing up in the world, tape offset, ball diameter.
    let mut samples = Vec::with_capacity(n);
    for i in 0..n {
        let y = -y_end + 2.0 * y_end * i as f64 / (n - 1) as f64;
        let z = tape(y);
        let (Some(p), Some(up)) = (cam.project([0.0, y, z]), cam.project([0.0, y, z + 0.3])) else {
            continue;
        };
        let (du, dv) = (up.u - p.u, up.v - p.v);
        let len = du.hypot(dv);
        if len < 1e-6 {
            continue;
        }
        let nrm = [du / len, dv / len];
        let profile: Option<Vec<f64>> = (-6..=14)
            .map(|k| lum(p.u + f64::from(k) * nrm[0], p.v + f64::from(k) * nrm[1]))
            .collect();
        let Some(profile) = profile else {
            continue;
        };
        let peak = (0..13)
            .max_by(|&x, &y| profile[x].total_cmp(&profile[y]))
            .unwrap_or(6);
        let diameter = 2.0 * cam.focal_px * BALL_RADIUS_M / distance_m(cam, [0.0, y, z]);
        samples.push((y, p, nrm, peak as i32 - 6, profile, diameter));
    }
    if samples.len() < 50 {
        return Vec::new();
    }
    // The tape's offset from its projection, smoothed along it.
    let offs: Vec<i32> = samples.iter().map(|s| s.3).collect();
    let smooth: Vec<i32> = (0..offs.len())
        .map(|i| {
            let mut win: Vec<i32> = offs[i.saturating_sub(20)..(i + 21).min(offs.len())].to_vec();
            win.sort_unstable();
            win[win.len() / 2]
        })
        .collect();
    // Excess brightness just above the tape, and of the tape itself, over the ground behind it.
    let (excess, tape_contrast): (Vec<f64>, Vec<f64>) = samples
        .iter()
        .zip(&smooth)
        .map(|(s, &t)| {
            let at = |k: i32| s.4[(k + 6).clamp(0, 20) as usize];
            let above = (2..=5).map(|k| at(t + k)).sum::<f64>() / 4.0;
            let back = (9..=13).map(|k| at(t + k)).sum::<f64>() / 5.0;
            (above - back, at(t) - back)
        })
        .unzip();
    // The white tape must be there (a scene without a net, or the tape out of view, has none).
    let median = |v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(0.0)
    };
    if median(&tape_contrast) < 90.0 {
        return Vec::new();
    }
    let bump: Vec<f64> = (0..excess.len())
        .map(|i| {
            let mut win: Vec<f64> =
                excess[i.saturating_sub(40)..(i + 41).min(excess.len())].to_vec();
            win.sort_by(f64::total_cmp);
            excess[i] - win[win.len() / 2]
        })
        .collect();
    // Runs of samples ≥ 50 above the tape's usual blur, peaking at ≥ 100 (R + G + B), clear of
    // the court lines that cross the tape, and ball-sized along it (½–4 diameters; blur).
    let above_point = |k: usize| {
        let (_, p, nrm, _, _, _) = &samples[k];
        let off = f64::from(smooth[k]) + 3.5;
        ImagePoint::new(p.u + off * nrm[0], p.v + off * nrm[1])
    };
    // Where a court line crosses the tape (looked up only where the tape bumps by more than the
    // third of the least peak: nowhere else does it matter).
    let crossed_at: Vec<bool> = (0..samples.len())
        .map(|i| {
            bump[i] > 33.0 && {
                let q = above_point(i);
                lines.iter().any(|l| {
                    l.windows(2)
                        .any(|ab| segment_distance_px(q, ab[0], ab[1]) <= 4.0)
                })
            }
        })
        .collect();
    let mut out = Vec::new();
    let mut k = 0;
    while k < bump.len() {
        if bump[k] < 50.0 {
            k += 1;
            continue;
        }
        let start = k;
        while k < bump.len() && bump[k] >= 50.0 {
            k += 1;
        }
        let run = start..k;
        let peak = run.clone().map(|i| bump[i]).fold(0.0, f64::max);
        let diameter = samples[(start + k) / 2].5;
        let length = (k - start) as f64;
        if peak < 100.0 || length < 0.5 * diameter || length > 4.0 * diameter {
            continue;
        }
        let margin = (3.0 * diameter).ceil() as usize;
        let near = start.saturating_sub(margin)..(k + margin).min(bump.len());
        if run.clone().any(|i| crossed_at[i]) || median(&tape_contrast[near]) < 90.0 {
            continue;
        }
        // What stands behind the ball is the ground itself, lit (a player behind the net's end,
        // or the wall behind a far net seen from low down, is not).
        let mid = samples[(start + k) / 2].1;
        let nrm = samples[(start + k) / 2].2;
        let off = f64::from(smooth[(start + k) / 2]) + 11.0;
        let (bu, bv) = (mid.u + off * nrm[0], mid.v + off * nrm[1]);
        if bu < 0.0 || bv < 0.0 || bu > w - 1.0 || bv > h - 1.0 {
            continue;
        }
        let behind = img.get_pixel(bu.round() as u32, bv.round() as u32).0;
        if !grounds.iter().any(|&g| is_ground_lit(behind, g)) {
            continue;
        }
        // One ball on an otherwise even tape: the rest of the tape (clear of lines, 3 diameters
        // away) bumps at most a third as high; a fence, stands or a far court behind the net
        // bump all along it.
        let rest = (0..bump.len())
            .filter(|&i| !crossed_at[i] && (i + margin < start || i > k + margin))
            .map(|i| bump[i])
            .fold(0.0, f64::max);
        if 3.0 * rest > peak {
            continue;
        }
        let (mut sw, mut su, mut sv, mut sy) = (0.0, 0.0, 0.0, 0.0);
        for i in run {
            let q = above_point(i);
            sw += bump[i];
            su += bump[i] * q.u;
            sv += bump[i] * q.v;
            sy += bump[i] * samples[i].0;
        }
        out.push(Ball {
            pixel: [su / sw, sv / sw],
            court_m: Some([0.0, sy / sw]),
            radius_px: diameter / 2.0,
            score: 0.5 * (1.0 - (-peak / 300.0).exp()),
        });
    }
    out
}

/// True when pixel `p` has the ground colour `g`'s chromaticity (within 0.06) and its brightness
/// (within 25 %): the ground in the light, not its shadow nor something merely like it.
fn is_ground_lit(p: [u8; 3], g: [f64; 3]) -> bool {
    let p = p.map(f64::from);
    let (psum, gsum) = (
        p.iter().sum::<f64>().max(1.0),
        g.iter().sum::<f64>().max(1.0),
    );
    let chroma: f64 = (0..3).map(|c| (p[c] / psum - g[c] / gsum).abs()).sum();
    chroma < 0.06 && (0.75..=1.25).contains(&(psum / gsum))
}

/// Every court line's centre line as seen by `cam`: image points every metre along it (so the
/// lens's bending is followed), split where a point falls behind the camera.
fn court_polylines(cam: &Camera) -> Vec<Vec<ImagePoint>> {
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
    let (dx, dy) = (b.u - a.u, b.v - a.v);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p.u - a.u) * dx + (p.v - a.v) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p.u - a.u - t * dx).hypot(p.v - a.v - t * dy)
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
fn distance_m(cam: &Camera, p: [f64; 3]) -> f64 {
    ((p[0] - cam.position_m[0]).powi(2)
        + (p[1] - cam.position_m[1]).powi(2)
        + (p[2] - cam.position_m[2]).powi(2))
    .sqrt()
}

#[cfg(test)]
mod tests {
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
