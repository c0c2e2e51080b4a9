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
pub(super) fn is_ground_lit(p: [u8; 3], g: [f64; 3]) -> bool {
    let p = p.map(f64::from);
    let (psum, gsum) = (
        p.iter().sum::<f64>().max(1.0),
        g.iter().sum::<f64>().max(1.0),
    );
    let chroma: f64 = (0..3).map(|c| (p[c] / psum - g[c] / gsum).abs()).sum();
    chroma < 0.06 && (0.75..=1.25).contains(&(psum / gsum))
}
