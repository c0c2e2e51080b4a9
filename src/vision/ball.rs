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

use crate::camera::{Camera, ImagePoint};
use crate::sim::scene::BALL_RADIUS_M;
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

/// Find balls, best first. With `camera`, sizes are checked against a ball lying at the spot and
/// the ground position is filled in.
pub fn detect_balls(img: &RgbImage, camera: Option<&Camera>, opts: &BallOptions) -> Vec<Ball> {
    let (w, h) = (img.width() as usize, img.height() as usize);
    let raw = img.as_raw();
    // 0 = no, 1 = grow band, 2 = seed.
    let mut class = vec![0u8; w * h];
    let mut seeds = Vec::new();
    // A cheap exact pre-test: a pixel any rule accepts is at least as bright and saturated as the
    // loosest rule asks, and with every hue band inside 0–1/3 (red to green) blue is its smallest
    // channel. Only those pixels get the full HSV conversion.
    let v_floor = opts.v_min.min(opts.shade_v_min).min(opts.grow_v_min);
    let s_floor = opts.s_min.min(opts.shade_s_min).min(opts.grow_s_min);
    // Per largest channel m: the least max − min a pixel needs (256: too dark for any rule).
    let need: [u16; 256] = std::array::from_fn(|m| {
        if m as f32 / 255.0 > v_floor {
            (0.999 * s_floor * m as f32).ceil().max(0.0) as u16
        } else {
            256
        }
    });
    let warm_only =
        opts.hue[0].min(opts.grow_hue[0]) > 0.0 && opts.hue[1].max(opts.grow_hue[1]) < 1.0 / 3.0;
    for (i, (c, px)) in class.iter_mut().zip(raw.chunks_exact(3)).enumerate() {
        let mx = px[0].max(px[1]).max(px[2]);
        let mn = px[0].min(px[1]).min(px[2]);
        // S = (max − min) / max > s_floor; the 0.999 keeps rounding on the accepting side.
        if u16::from(mx - mn) < need[usize::from(mx)] || (warm_only && px[2] != mn) {
            continue;
        }
        let (hh, s, v) = hsv([px[0], px[1], px[2]]);
        let in_band = hh >= opts.hue[0] && hh <= opts.hue[1];
        let paper = in_band && s > opts.s_min && v > opts.v_min;
        let shade = in_band && s > opts.shade_s_min && v > opts.shade_v_min;
        if paper || shade {
            *c = 2;
            seeds.push(i);
        } else if hh >= opts.grow_hue[0]
            && hh <= opts.grow_hue[1]
            && s > opts.grow_s_min
            && v > opts.grow_v_min
        {
            *c = 1;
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
        let (vxx, vyy, vxy) = (sxx / n - cx * cx, syy / n - cy * cy, sxy / n - cx * cy);
        // Eccentricity of the equivalent ellipse.
        let tr = vxx + vyy;
        let det = (vxx * vyy - vxy * vxy).max(0.0);
        let disc = (tr * tr / 4.0 - det).max(0.0).sqrt();
        let (l1, l2) = (tr / 2.0 + disc, (tr / 2.0 - disc).max(1e-9));
        let ecc = (1.0 - l2 / l1).max(0.0).sqrt();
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
        let mut score = 1.0 - 0.5 * ecc;
        let mut court_m = None;
        if let Some(cam) = camera {
            let Some(p) = cam.back_project(ImagePoint::new(cx, cy), BALL_RADIUS_M) else {
                continue;
            };
            let d = ((p[0] - cam.position_m[0]).powi(2)
                + (p[1] - cam.position_m[1]).powi(2)
                + (p[2] - cam.position_m[2]).powi(2))
            .sqrt();
            let expected = cam.focal_px * BALL_RADIUS_M / d;
            let expected_area = std::f64::consts::PI * expected * expected / cos_off.powi(3);
            let ratio = n / expected_area.max(1.0);
            if ratio < opts.area_ratio[0] || ratio > opts.area_ratio[1] {
                continue;
            }
            score *= (-(ratio.ln()).powi(2)).exp();
            court_m = Some([p[0], p[1]]);
        }
        out.push(Ball {
            pixel: [cx, cy],
            court_m,
            radius_px,
            score,
        });
    }
    out.sort_by(|a, b| b.score.total_cmp(&a.score));
    out.truncate(opts.max_balls);
    out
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
