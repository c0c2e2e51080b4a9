//! Balls crossing the net: a bump on the net's top tape, followed through the camera, with the
//! lit ground behind it.

use super::*;

/// Balls crossing the net (beyond the paper): seen from behind a baseline a ball flying over
/// the net is a small pale bump on the net's top tape, which every ring of the contrast stage
/// crosses. The tape is followed through `cam` (found within 6 px of its projection, its offset
/// smoothed along it), and what stands just above it (2–5 px) is compared with the ground behind
/// (9–13 px): a run of samples brighter there than the tape's own blur leaves elsewhere along
/// it, ball-sized and not where a court line (`lines`) crosses the tape, is a ball.
pub(super) fn net_balls(
    img: &RgbImage,
    cam: &Posed,
    grounds: &[[f64; 3]],
    lines: &[Vec<ImagePoint>],
) -> Vec<Ball> {
    let Some(samples) = tape_samples(img, cam) else {
        return Vec::new();
    };
    // The tape's offset from its projection, smoothed along it.
    let offs: Vec<i32> = samples.iter().map(|s| s.offset).collect();
    let smooth = sliding_median(&offs, 20, i32::cmp);
    // Excess brightness just above the tape, and of the tape itself, over the ground behind it.
    let (excess, tape_contrast): (Vec<f64>, Vec<f64>) = samples
        .iter()
        .zip(&smooth)
        .map(|(s, &t)| {
            let at = |k: i32| s.profile[(k + 6).clamp(0, 20) as usize];
            let above = (2..=5).map(|k| at(t + k)).sum::<f64>() / 4.0;
            let back = (9..=13).map(|k| at(t + k)).sum::<f64>() / 5.0;
            (above - back, at(t) - back)
        })
        .unzip();
    // The white tape must be there (a scene without a net, or the tape out of view, has none).
    if median(&tape_contrast) < TAPE_CONTRAST_MIN {
        return Vec::new();
    }
    let bump: Vec<f64> = excess
        .iter()
        .zip(sliding_median(&excess, 40, f64::total_cmp))
        .map(|(e, m)| e - m)
        .collect();
    let mut tape = Tape {
        samples,
        smooth,
        tape_contrast,
        bump,
        crossed_at: Vec::new(),
    };
    // Where a court line crosses the tape (looked up only where the tape bumps by more than the
    // third of the least peak: nowhere else does it matter).
    tape.crossed_at = (0..tape.samples.len())
        .map(|i| {
            tape.bump[i] > CROSSING_LOOKUP_MIN && {
                let q = tape.above_point(i);
                lines.iter().any(|l| {
                    l.windows(2)
                        .any(|ab| segment_distance_px(q, ab[0], ab[1]) <= 4.0)
                })
            }
        })
        .collect();
    // Runs of samples ≥ 50 above the tape's usual blur, peaking at ≥ 100 (R + G + B), clear of
    // the court lines that cross the tape, and ball-sized along it (½–4 diameters; blur).
    let mut out = Vec::new();
    let mut k = 0;
    while k < tape.bump.len() {
        if tape.bump[k] < BUMP_RUN_MIN {
            k += 1;
            continue;
        }
        let start = k;
        while k < tape.bump.len() && tape.bump[k] >= BUMP_RUN_MIN {
            k += 1;
        }
        out.extend(tape.ball_in_run(img, grounds, start..k));
    }
    out
}

/// The tape is there when it is this much brighter (R + G + B) than the ground behind it, median
/// along it.
const TAPE_CONTRAST_MIN: f64 = 90.0;
/// A run of the bump profile: samples at least this high (R + G + B above the tape's usual blur).
const BUMP_RUN_MIN: f64 = 50.0;
/// A run is a ball when it peaks at least this high.
const BUMP_PEAK_MIN: f64 = 100.0;
/// Court-line crossings are looked up only where the bump exceeds this (about a third of
/// [`BUMP_PEAK_MIN`]: a smaller bump cannot matter).
const CROSSING_LOOKUP_MIN: f64 = 33.0;

/// One sample along the net's top tape.
struct TapeSample {
    /// Court y of the tape point, metres.
    y_m: f64,
    /// Its projection.
    p: ImagePoint,
    /// Unit image normal pointing up in the world.
    nrm: [f64; 2],
    /// Where the tape is found across it, pixels from the projection.
    offset: i32,
    /// Brightness (R + G + B) from 6 px below to 14 px above.
    profile: Vec<f64>,
    /// A ball's diameter there, pixels.
    diameter_px: f64,
}

/// Samples every pixel along the tape's projection between the posts (less 30 cm): None when the
/// tape is out of view or too short to tell a ball from it.
fn tape_samples(img: &RgbImage, cam: &Posed) -> Option<Vec<TapeSample>> {
    use crate::court::{NET_HEIGHT_CENTRE_M, NET_HEIGHT_POST_M, NET_POST_Y_M};
    let (w, h) = (f64::from(img.width()), f64::from(img.height()));
    let tape = |y: f64| {
        NET_HEIGHT_CENTRE_M + (NET_HEIGHT_POST_M - NET_HEIGHT_CENTRE_M) * y.abs() / NET_POST_Y_M
    };
    let y_end = NET_POST_Y_M - 0.3;
    let a = cam.project([0.0, -y_end, tape(y_end)])?;
    let b = cam.project([0.0, y_end, tape(y_end)])?;
    let n = ((a.u - b.u).hypot(a.v - b.v).ceil() as usize).clamp(2, 8192);
    let lum = |u: f64, v: f64| -> Option<f64> {
        if u < 0.0 || v < 0.0 || u > w - 1.0 || v > h - 1.0 {
            return None;
        }
        let p = img.get_pixel(u.round() as u32, v.round() as u32).0;
        Some(p.iter().map(|&c| f64::from(c)).sum())
    };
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
        let diameter_px = 2.0 * cam.focal_px * BALL_RADIUS_M / distance_m(cam, [0.0, y, z]);
        samples.push(TapeSample {
            y_m: y,
            p,
            nrm,
            offset: peak as i32 - 6,
            profile,
            diameter_px,
        });
    }
    (samples.len() >= 50).then_some(samples)
}

/// Median of `v` (0 when empty).
/// Per index `i` of `xs`, the median of `xs[i − half ..= i + half]` (cut at the ends; the upper
/// of the two middle values of an even count), kept sorted as the window slides.
fn sliding_median<T: Copy>(
    xs: &[T],
    half: usize,
    cmp: impl Fn(&T, &T) -> std::cmp::Ordering,
) -> Vec<T> {
    let mut win: Vec<T> = Vec::with_capacity(2 * half + 1);
    let insert = |win: &mut Vec<T>, x: T| {
        let at = win.partition_point(|w| cmp(w, &x).is_lt());
        win.insert(at, x);
    };
    for &x in xs.iter().take(half) {
        insert(&mut win, x);
    }
    let mut out = Vec::with_capacity(xs.len());
    for i in 0..xs.len() {
        if let Some(&x) = xs.get(i + half) {
            insert(&mut win, x);
        }
        if i > half {
            let old = xs[i - half - 1];
            let at = win.partition_point(|w| cmp(w, &old).is_lt());
            win.remove(at);
        }
        out.push(win[win.len() / 2]);
    }
    out
}

fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// The tape as measured: its samples, the smoothed offset, the tape's contrast, the bump above
/// it and where court lines cross it.
struct Tape {
    samples: Vec<TapeSample>,
    smooth: Vec<i32>,
    tape_contrast: Vec<f64>,
    bump: Vec<f64>,
    crossed_at: Vec<bool>,
}

impl Tape {
    /// The image point just above the tape at sample `k`.
    fn above_point(&self, k: usize) -> ImagePoint {
        let s = &self.samples[k];
        let off = f64::from(self.smooth[k]) + 3.5;
        ImagePoint::new(s.p.u + off * s.nrm[0], s.p.v + off * s.nrm[1])
    }

    /// The ball a run of the bump profile is, if it is one.
    fn ball_in_run(
        &self,
        img: &RgbImage,
        grounds: &[[f64; 3]],
        run: std::ops::Range<usize>,
    ) -> Option<Ball> {
        let (w, h) = (f64::from(img.width()), f64::from(img.height()));
        let (start, k) = (run.start, run.end);
        let bump = &self.bump;
        let peak = run.clone().map(|i| bump[i]).fold(0.0, f64::max);
        let mid = &self.samples[(start + k) / 2];
        let diameter = mid.diameter_px;
        let length = (k - start) as f64;
        if peak < BUMP_PEAK_MIN || length < 0.5 * diameter || length > 4.0 * diameter {
            return None;
        }
        let margin = (3.0 * diameter).ceil() as usize;
        let near = start.saturating_sub(margin)..(k + margin).min(bump.len());
        if run.clone().any(|i| self.crossed_at[i])
            || median(&self.tape_contrast[near]) < TAPE_CONTRAST_MIN
        {
            return None;
        }
        // What stands behind the ball is the ground itself, lit (a player behind the net's end,
        // or the wall behind a far net seen from low down, is not).
        let off = f64::from(self.smooth[(start + k) / 2]) + 11.0;
        let (bu, bv) = (mid.p.u + off * mid.nrm[0], mid.p.v + off * mid.nrm[1]);
        if bu < 0.0 || bv < 0.0 || bu > w - 1.0 || bv > h - 1.0 {
            return None;
        }
        let behind = img.get_pixel(bu.round() as u32, bv.round() as u32).0;
        if !grounds.iter().any(|&g| is_ground_lit(behind, g)) {
            return None;
        }
        // One ball on an otherwise even tape: the rest of the tape (clear of lines, 3 diameters
        // away) bumps at most a third as high; a fence, stands or a far court behind the net
        // bump all along it.
        let rest = (0..bump.len())
            .filter(|&i| !self.crossed_at[i] && (i + margin < start || i > k + margin))
            .map(|i| bump[i])
            .fold(0.0, f64::max);
        if 3.0 * rest > peak {
            return None;
        }
        let (mut sw, mut su, mut sv, mut sy) = (0.0, 0.0, 0.0, 0.0);
        for i in run {
            let q = self.above_point(i);
            sw += bump[i];
            su += bump[i] * q.u;
            sv += bump[i] * q.v;
            sy += bump[i] * self.samples[i].y_m;
        }
        Some(Ball {
            pixel: [su / sw, sv / sw],
            court_m: Some([0.0, sy / sw]),
            radius_px: diameter / 2.0,
            score: 0.5 * (1.0 - (-peak / 300.0).exp()),
            flying: true,
        })
    }
}

/// True when pixel `p` has the ground colour `g`'s chromaticity (within 0.06) and its brightness
/// (within 25 %): the ground in the light, not its shadow nor something merely like it.
pub(super) fn is_ground_lit(p: [u8; 3], g: [f64; 3]) -> bool {
    let p = p.map(f64::from);
    let (psum, gsum) = (
        p.iter().sum::<f64>().max(1.0),
        g.iter().sum::<f64>().max(1.0),
    );
    let chroma: f64 = (0..3).map(|c| (p[c] / psum - g[c] / gsum).abs()).sum();
    chroma < 0.06 && (0.75..=1.25).contains(&(psum / gsum))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sliding median is the median of each window, sorted afresh, at the ends too.
    #[test]
    fn sliding_median_is_each_windows_median() {
        let mut state = 12_345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            (state >> 33) as i32 % 50
        };
        for n in [0usize, 1, 5, 30, 200] {
            let xs: Vec<i32> = (0..n).map(|_| next()).collect();
            for half in [0usize, 3, 20, 40] {
                let want: Vec<i32> = (0..n)
                    .map(|i| {
                        let mut w = xs[i.saturating_sub(half)..(i + half + 1).min(n)].to_vec();
                        w.sort_unstable();
                        w[w.len() / 2]
                    })
                    .collect();
                assert_eq!(
                    sliding_median(&xs, half, i32::cmp),
                    want,
                    "n {n} half {half}"
                );
            }
        }
    }
}
