//! A plumb-line estimate of the lens (see [`crate::camera::lens`] for the model).
//!
//! Plumb line: the images of straight lines are straight only under the right κ. The lines found
//! on the raw image (each the chord of a bent line, or one piece of it) gather the centre points
//! near them; the κ that makes each group straightest is the lens's, found before any court line
//! is identified. A barrel lens bends a long line by tens of pixels at the image border, which
//! splits it into pieces that join no vanishing point; the lines found again on the straightened
//! points do.

use crate::camera::lens::Lens;
use crate::vision::lines::{fit_line, DetectedLine};

/// Raw lines shorter than this fraction of the image diagonal carry too little bend to judge κ.
const PLUMB_MIN_LEN: f64 = 0.1;
/// How far a bent line may leave the chord the raw detector found, pixels.
const PLUMB_BAND_PX: f64 = 40.0;
/// Points within this distance of a traced curve belong to it, pixels.
const PLUMB_TRACE_PX: f64 = 2.0;
/// A gap along a traced curve wider than this ends it, pixels.
const PLUMB_GAP_PX: f64 = 25.0;
/// Residuals beyond this count as this (an outlier costs the same under every κ), pixels.
const PLUMB_TRUNC_PX: f64 = 3.0;
/// The straightest κ must cut the plumb-line cost of κ = 0 by this factor to count.
const PLUMB_GAIN: f64 = 0.75;

/// The centre points of the bent line whose chord (or a piece of it) is the raw line `l`: from
/// the points on the chord, a parabola across the line's direction is fitted and followed along
/// it, a sixth of the extent further each way per round, gathering the points within
/// [`PLUMB_TRACE_PX`] of it. At most 200 points (evenly thinned); None when the curve is not a
/// clean one (its points scatter about the parabola).
fn trace_curve(l: &DetectedLine, pts: &[[f64; 2]]) -> Option<Vec<[f64; 2]>> {
    let dir = l.direction();
    let along = |p: &[f64; 2]| p[0] * dir[0] + p[1] * dir[1];
    let (t0, t1) = (along(&l.p0), along(&l.p1));
    let (lo, hi) = (t0.min(t1), t0.max(t1));
    let len = hi - lo;
    if len <= 0.0 {
        return None;
    }
    // Local coordinates (t along, d across), t centred and scaled for a well-conditioned fit.
    let mid = 0.5 * (lo + hi);
    // Every other point: a painted line gives about one per pixel of length, plenty.
    let pool: Vec<(f64, f64)> = pts
        .iter()
        .step_by(2)
        .map(|p| ((along(p) - mid) / len, l.distance(*p)))
        .filter(|&(t, d)| d.abs() <= PLUMB_BAND_PX && t.abs() <= 1.5)
        .collect();
    let mut sel: Vec<(f64, f64)> = pool
        .iter()
        .copied()
        .filter(|&(t, d)| d.abs() <= PLUMB_TRACE_PX && t.abs() <= 0.5)
        .collect();
    let mut rms = f64::INFINITY;
    for _ in 0..4 {
        let coef = fit_parabola(&sel)?;
        let at = |t: f64| coef[0] + coef[1] * t + coef[2] * t * t;
        let (tmin, tmax) = sel
            .iter()
            .fold((f64::MAX, f64::MIN), |a, &(t, _)| (a.0.min(t), a.1.max(t)));
        let grow = (tmax - tmin) / 6.0;
        let mut next: Vec<(f64, f64)> = pool
            .iter()
            .copied()
            .filter(|&(t, d)| {
                t >= tmin - grow && t <= tmax + grow && (d - at(t)).abs() <= PLUMB_TRACE_PX
            })
            .collect();
        // Keep the run that holds the chord's middle: stray points strung along the
        // parabola's extrapolation are cut off at the first gap.
        next.sort_by(|a, b| a.0.total_cmp(&b.0));
        let gap = PLUMB_GAP_PX / len;
        let centre = next.partition_point(|&(t, _)| t < 0.0);
        let mut first = centre.min(next.len().saturating_sub(1));
        while first > 0 && next[first].0 - next[first - 1].0 <= gap {
            first -= 1;
        }
        let mut last = first.max(centre.min(next.len().saturating_sub(1)));
        while last + 1 < next.len() && next[last + 1].0 - next[last].0 <= gap {
            last += 1;
        }
        let next: Vec<(f64, f64)> = next.get(first..=last).unwrap_or(&[]).to_vec();
        if next.len() < 20 {
            return None;
        }
        rms = (next.iter().map(|&(t, d)| (d - at(t)).powi(2)).sum::<f64>() / next.len() as f64)
            .sqrt();
        sel = next;
    }
    if rms > 1.0 {
        return None;
    }
    let normal = l.normal;
    let stride = (sel.len() / 200).max(1);
    Some(
        sel.into_iter()
            .step_by(stride)
            .map(|(t, d)| {
                let (t, off) = (t * len + mid, d + l.offset);
                [dir[0] * t + normal[0] * off, dir[1] * t + normal[1] * off]
            })
            .collect(),
    )
}

/// Least-squares `d = c0 + c1 t + c2 t²` through `(t, d)` points; None when degenerate.
fn fit_parabola(pts: &[(f64, f64)]) -> Option<[f64; 3]> {
    if pts.len() < 3 {
        return None;
    }
    let mut m = nalgebra::Matrix3::<f64>::zeros();
    let mut b = nalgebra::Vector3::<f64>::zeros();
    for &(t, d) in pts {
        let v = nalgebra::Vector3::new(1.0, t, t * t);
        m += v * v.transpose();
        b += v * d;
    }
    let c = m.lu().solve(&b)?;
    Some([c[0], c[1], c[2]])
}

/// The plumb-line κ of the lens from the lines found on the raw image and the centre points
/// they were found in (see the module doc), or None when a straight lens explains them as well
/// (within [`PLUMB_GAIN`]). Each group's cost is the truncated squared distance of its
/// straightened points to their total-least-squares line, in pixels of the raw image; κ is
/// searched over −0.35…0.15 (barrel to mild pincushion), after probes at ±0.03 that stop the
/// search on a straight lens.
pub(crate) fn plumb_line_kappa(
    lines: &[DetectedLine],
    pts: &[[f64; 2]],
    lens: Lens,
) -> Option<f64> {
    let diag = 2.0 * lens.radius_px;
    let mut long: Vec<&DetectedLine> = lines
        .iter()
        .filter(|l| l.length() >= PLUMB_MIN_LEN * diag)
        .collect();
    long.sort_by_key(|l| std::cmp::Reverse(l.support));
    long.truncate(8);
    if long.len() < 2 {
        return None;
    }
    let groups: Vec<Vec<[f64; 2]>> = long.iter().filter_map(|l| trace_curve(l, pts)).collect();
    if groups.len() < 2 {
        return None;
    }
    // Each curve straightened by κ: the truncated squared distances of its points to their
    // total-least-squares line, in raw-image pixels (the straightening stretches a curve by its
    // mean scale).
    let cost = |kappa: f64| -> f64 {
        let t2 = PLUMB_TRUNC_PX * PLUMB_TRUNC_PX;
        let mut total = 0.0;
        for g in &groups {
            let mut up = Vec::with_capacity(g.len());
            let mut scale = 0.0;
            for p in g {
                match lens.try_undistort(kappa, *p) {
                    Some(q) => {
                        let (dp, dq) = (
                            (p[0] - lens.centre_px[0]).hypot(p[1] - lens.centre_px[1]),
                            (q[0] - lens.centre_px[0]).hypot(q[1] - lens.centre_px[1]),
                        );
                        scale += if dp > 1.0 { dq / dp } else { 1.0 };
                        up.push(q);
                    }
                    None => total += t2,
                }
            }
            let scale = scale / up.len() as f64;
            // Total least squares, twice refitted to the points within the truncation.
            let mut sel = up.clone();
            let mut res: Vec<f64> = Vec::new();
            for _ in 0..3 {
                let Some((n, o, _)) = fit_line(&sel) else {
                    break;
                };
                res = up
                    .iter()
                    .map(|q| (n[0] * q[0] + n[1] * q[1] - o) / scale)
                    .collect();
                sel = up
                    .iter()
                    .zip(&res)
                    .filter(|(_, r)| r.abs() <= PLUMB_TRUNC_PX)
                    .map(|(q, _)| *q)
                    .collect();
                if sel.len() < 10 {
                    break;
                }
            }
            total += if res.is_empty() {
                t2 * up.len() as f64
            } else {
                res.iter().map(|r| (r * r).min(t2)).sum::<f64>()
            };
        }
        total
    };
    let (kappa, (c, ()), c0) = search_kappa(|k| (cost(k), ()), 0.025, 8)?;
    (c0 > 0.0 && c < PLUMB_GAIN * c0).then_some(kappa)
}

/// The κ minimising `f` (its cost first), from a straight lens: probes at ±0.03 (neither better
/// than κ = 0: None, the usual case), a grid over −0.35…0.15 in `step`, then a golden section of
/// `iters` narrowings within `step` of the best. Returns κ, `f(κ)` and the cost at κ = 0.
pub(crate) fn search_kappa<T>(
    f: impl Fn(f64) -> (f64, T),
    step: f64,
    iters: usize,
) -> Option<(f64, (f64, T), f64)> {
    let base = f(0.0).0;
    let mut best: Option<(f64, (f64, T))> = None;
    let consider = |best: &mut Option<(f64, (f64, T))>, kappa: f64, e: (f64, T)| {
        if e.0 < best.as_ref().map_or(base, |b| b.1 .0) {
            *best = Some((kappa, e));
        }
    };
    for kappa in [-0.03, 0.03] {
        consider(&mut best, kappa, f(kappa));
    }
    best.as_ref()?;
    let n = (0.5 / step).round() as i32;
    for k in 0..=n {
        let kappa = -0.35 + step * f64::from(k);
        if kappa.abs() > 1e-9 {
            consider(&mut best, kappa, f(kappa));
        }
    }
    let centre = best.as_ref().map_or(0.0, |b| b.0);
    let (kappa, e) = golden_section(centre - step, centre + step, iters, &f);
    consider(&mut best, kappa, e);
    best.map(|(kappa, e)| (kappa, e, base))
}

/// Golden-section search for the minimum of `f` (its cost first) on `[lo, hi]` with `iters`
/// narrowings: the better of the last two probes, as `(x, f(x))`.
pub(crate) fn golden_section<T>(
    mut lo: f64,
    mut hi: f64,
    iters: usize,
    f: impl Fn(f64) -> (f64, T),
) -> (f64, (f64, T)) {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut fa, mut fb) = (f(a), f(b));
    for _ in 0..iters {
        if fa.0 < fb.0 {
            hi = b;
            b = a;
            fb = fa;
            a = hi - g * (hi - lo);
            fa = f(a);
        } else {
            lo = a;
            a = b;
            fa = fb;
            b = lo + g * (hi - lo);
            fb = f(b);
        }
    }
    if fa.0 < fb.0 {
        (a, fa)
    } else {
        (b, fb)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points every pixel along straight lines (undistorted), through a lens of `kappa`.
    fn bent_lines(lens: Lens, kappa: f64) -> Vec<[f64; 2]> {
        let segs: [([f64; 2], [f64; 2]); 5] = [
            ([100.0, 150.0], [1800.0, 250.0]),
            ([150.0, 900.0], [1750.0, 980.0]),
            ([300.0, 100.0], [500.0, 1000.0]),
            ([1500.0, 80.0], [1300.0, 1000.0]),
            ([200.0, 500.0], [1700.0, 600.0]),
        ];
        let mut pts = Vec::new();
        for (a, b) in segs {
            let n = (b[0] - a[0]).hypot(b[1] - a[1]) as usize;
            for k in 0..=n {
                let t = k as f64 / n as f64;
                let p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                pts.push(lens.distort(kappa, p));
            }
        }
        pts
    }

    /// The plumb-line estimate recovers a barrel lens's κ from the bent lines alone (the court
    /// fit refines it later), and finds no distortion in straight ones.
    #[test]
    fn plumb_line_finds_the_bend() {
        use crate::vision::lines::{detect_lines_in_points, LineOptions};
        let lens = Lens::centred(1920, 1080);
        for kappa in [-0.06, -0.12, -0.2] {
            let pts = bent_lines(lens, kappa);
            let lines = detect_lines_in_points(&pts, 1920.0, 1080.0, &LineOptions::default());
            let est = plumb_line_kappa(&lines, &pts, lens).expect("a bend");
            assert!((est - kappa).abs() < 0.2 * kappa.abs(), "κ {kappa}: {est}");
        }
        let pts = bent_lines(lens, 0.0);
        let lines = detect_lines_in_points(&pts, 1920.0, 1080.0, &LineOptions::default());
        assert_eq!(plumb_line_kappa(&lines, &pts, lens), None);
    }
}
