//! The colour stage (the paper's, widened): pixels in the optic-yellow HSV band seed regions that
//! grow into a looser band; round regions of a ball's size at that spot are balls.

use super::*;

/// A cheap pre-test that never rejects a pixel a colour rule of [`BallOptions`] accepts: it is at
/// least as bright and saturated as the loosest rule asks (S = (max − min) / max > s_floor, tested
/// as 64 (max − min) ≥ ⌊63.9 s_floor⌋ max, which never asks more), and with every hue band inside
/// 0–1/3 (red to green) blue is its smallest channel and the hue lies in the widest band: with
/// d = max − min, red the largest, hue = (G − B) / 6d ≥ h_lo asks G − B ≥ 6 h_lo d; green the
/// largest, hue = 1/3 − (R − B) / 6d ≤ h_hi asks R − B ≥ 6 (1/3 − h_hi) d (each holds by itself
/// when the other channel is the largest). Integer and branch-free, so it runs along a row fast;
/// only the pixels it passes get the full HSV conversion.
pub(super) struct PreTest {
    s_need: u16,
    v_need: u8,
    warm_only: bool,
    g_need: u16,
    r_need: u16,
}

impl PreTest {
    pub(super) fn new(opts: &BallOptions) -> Self {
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
    #[inline(always)]
    pub(super) fn pass(&self, r: u8, g: u8, b: u8) -> u8 {
        let mx = r.max(g).max(b);
        let mn = r.min(g).min(b);
        let d = u16::from(mx - mn);
        u8::from(64 * d >= self.s_need * u16::from(mx))
            & u8::from(mx >= self.v_need)
            & u8::from(!self.warm_only || b == mn)
            & u8::from(64 * u16::from(g - mn) >= self.g_need * d)
            & u8::from(64 * u16::from(r - mn) >= self.r_need * d)
    }

    /// [`Self::pass`] of each pixel of a row of RGB pixels into `out`, sixteen at a time with
    /// their channels apart (so that the test runs on all sixteen at once).
    #[inline(always)]
    pub(super) fn pass_row(&self, px: &[u8], out: &mut [u8]) {
        let mut whole = px.chunks_exact(48).zip(out.chunks_exact_mut(16));
        for (p, f) in &mut whole {
            let (mut r, mut g, mut b) = ([0u8; 16], [0u8; 16], [0u8; 16]);
            for k in 0..16 {
                (r[k], g[k], b[k]) = (p[3 * k], p[3 * k + 1], p[3 * k + 2]);
            }
            for k in 0..16 {
                f[k] = self.pass(r[k], g[k], b[k]);
            }
        }
        let done = px.len() / 48 * 16;
        for (f, p) in out[done..].iter_mut().zip(px[3 * done..].chunks_exact(3)) {
            *f = self.pass(p[0], p[1], p[2]);
        }
    }
}

/// Each searched pixel's class in the colour bands (0 = no, 1 = grow band, 2 = seed) and the
/// seeds, in scan order.
pub(super) fn classify_pixels(
    img: &RgbImage,
    spans: &[(usize, usize)],
    opts: &BallOptions,
) -> (Vec<u8>, Vec<usize>) {
    let (w, h) = (img.width() as usize, img.height() as usize);
    // Bands of rows on all cores, put together in order.
    let bands = crate::par::map_row_bands(h, |rows| classify_rows(img, rows, spans, opts));
    let mut class = Vec::with_capacity(w * h);
    let mut seeds = Vec::new();
    for (c, s) in bands {
        class.extend_from_slice(&c);
        seeds.extend(s);
    }
    (class, seeds)
}

/// [`classify_pixels`] of the image rows `rows`: their classes, and the seeds (indices into the
/// whole image).
fn classify_rows(
    img: &RgbImage,
    rows: std::ops::Range<usize>,
    spans: &[(usize, usize)],
    opts: &BallOptions,
) -> (Vec<u8>, Vec<usize>) {
    let w = img.width() as usize;
    let first = rows.start;
    let raw = &img.as_raw()[3 * w * rows.start..3 * w * rows.end];
    let mut class = vec![0u8; w * rows.len()];
    let mut seeds = Vec::new();
    let pre = PreTest::new(opts);
    let mut pass = vec![0u8; w];
    for (r, row) in raw.chunks_exact(3 * w).enumerate() {
        let y = first + r;
        let (u0, u1) = spans[y];
        let pass = &mut pass[u0..u1];
        crate::simd::fast(
            #[inline(always)]
            || pre.pass_row(&row[3 * u0..3 * u1], pass),
        );
        // Sixteen flags at a time: on most rows hardly any pixel passes.
        let passed = pass
            .chunks(16)
            .enumerate()
            .filter(|(_, f16)| f16.iter().fold(0u8, |a, &f| a | f) != 0)
            .flat_map(|(c, f16)| {
                f16.iter()
                    .enumerate()
                    .filter(|(_, &f)| f != 0)
                    .map(move |(x, _)| u0 + 16 * c + x)
            });
        for x in passed {
            let (i, local) = (y * w + x, r * w + x);
            let px = &row[3 * x..3 * x + 3];
            let (hh, s, v) = hsv([px[0], px[1], px[2]]);
            let in_band = hh >= opts.hue[0] && hh <= opts.hue[1];
            let paper = in_band && s > opts.s_min && v > opts.v_min;
            let shade = in_band && s > opts.shade_s_min && v > opts.shade_v_min;
            if paper || shade {
                class[local] = 2;
                seeds.push(i);
            } else if hh >= opts.grow_hue[0]
                && hh <= opts.grow_hue[1]
                && s > opts.grow_s_min
                && v > opts.grow_v_min
            {
                class[local] = 1;
            }
        }
    }
    (class, seeds)
}

/// Flood fill (8-connected) from `start` over seed and grow pixels: the region's moments
/// `[n, Σx, Σy, Σx², Σy², Σxy]`.
pub(super) fn region_moments(
    start: usize,
    (w, h): (usize, usize),
    class: &[u8],
    seen: &mut [bool],
    stack: &mut Vec<usize>,
) -> [f64; 6] {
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
    [n, sx, sy, sxx, syy, sxy]
}

/// The ball a colour region with moments `m` is, if its shape and (with a camera) its size fit
/// one lying at that spot.
pub(super) fn colour_ball(
    m: [f64; 6],
    (w, h): (usize, usize),
    camera: Option<&Posed>,
    opts: &BallOptions,
) -> Option<Ball> {
    let [n, sx, sy, sxx, syy, sxy] = m;
    if n < 3.0 || n > 0.02 * (w * h) as f64 {
        return None;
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
        return None;
    }
    // Colour balls rank above every contrast ball: 0.5–1.
    let mut score = 0.5 + 0.5 * (1.0 - 0.5 * ecc);
    let mut court_m = None;
    if let Some(cam) = camera {
        let p = ball_point(cam, cx, cy)?;
        let expected = cam.focal_px * BALL_RADIUS_M / distance_m(cam, p);
        let expected_area = std::f64::consts::PI * expected * expected / cos_off.powi(3);
        let ratio = n / expected_area.max(1.0);
        if ratio < opts.area_ratio[0] || ratio > opts.area_ratio[1] {
            return None;
        }
        score = 0.5 + (score - 0.5) * (-(ratio.ln()).powi(2)).exp();
        court_m = Some([p[0], p[1]]);
    }
    Some(Ball {
        pixel: [cx, cy],
        court_m,
        radius_px,
        score,
        flying: false,
    })
}
