//! Straight court lines from the white mask.
//!
//! 1. Centre points: the midpoint of every horizontal run of mask pixels and of every vertical
//!    run, when the run is no longer than the widest expected line. The midpoint of a chord of a
//!    painted strip lies on the strip's centre line, so both edges of a line give one centre line.
//! 2. Hough transform of those points (θ in `theta_step_deg` steps, ρ in 1 px bins), peaks taken
//!    one at a time with their points' votes removed (each point belongs to one line).
//! 3. Each line refined by total least squares on its own points (sub-pixel), rejected when its
//!    points do not lie on a straight line or are too few, and near-duplicates merged.

use super::hough::Accumulator;
use super::mask::Mask;
use super::point_grid::PointGrid;
use serde::{Deserialize, Serialize};

/// Knobs of [`detect_lines`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct LineOptions {
    /// Widest run kept as a line cross-section, as a fraction of the image width.
    pub max_run_frac: f64,
    /// Angular resolution of the accumulator, degrees.
    pub theta_step_deg: f64,
    /// Fewest points on a line, as a fraction of the image diagonal.
    pub min_points_frac: f64,
    /// Largest distance of a point from its line, pixels.
    pub inlier_px: f64,
    /// Largest RMS distance of a line's points after refinement, pixels.
    pub max_rms_px: f64,
    /// Most lines returned.
    pub max_lines: usize,
    /// Fewest centre points per pixel of length: a painted line gives about one per pixel,
    /// scattered points that happen to line up give far fewer.
    pub min_density: f64,
}

impl Default for LineOptions {
    fn default() -> Self {
        Self {
            max_run_frac: 0.04,
            theta_step_deg: 0.5,
            min_points_frac: 0.02,
            inlier_px: 2.5,
            max_rms_px: 1.2,
            max_lines: 30,
            min_density: 0.35,
        }
    }
}

/// A detected straight line: `normal · p = offset`, with its visible extent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DetectedLine {
    /// Unit normal.
    pub normal: [f64; 2],
    /// Signed offset, pixels.
    pub offset: f64,
    /// One end of the visible segment, pixels.
    pub p0: [f64; 2],
    /// The other end, pixels.
    pub p1: [f64; 2],
    /// Number of centre points on it.
    pub support: usize,
    /// RMS distance of its points, pixels.
    pub rms_px: f64,
}

impl DetectedLine {
    /// Homogeneous form `(a, b, c)` with `a u + b v + c = 0`.
    pub fn homogeneous(&self) -> [f64; 3] {
        [self.normal[0], self.normal[1], -self.offset]
    }

    /// Signed distance of `p` from the line, pixels.
    pub fn distance(&self, p: [f64; 2]) -> f64 {
        self.normal[0] * p[0] + self.normal[1] * p[1] - self.offset
    }

    /// Unit direction along the line.
    pub fn direction(&self) -> [f64; 2] {
        [-self.normal[1], self.normal[0]]
    }

    /// Midpoint of the visible segment.
    pub fn midpoint(&self) -> [f64; 2] {
        [
            0.5 * (self.p0[0] + self.p1[0]),
            0.5 * (self.p0[1] + self.p1[1]),
        ]
    }

    /// Length of the visible segment, pixels.
    pub fn length(&self) -> f64 {
        (self.p1[0] - self.p0[0]).hypot(self.p1[1] - self.p0[1])
    }
}

/// Centre points of the mask's runs (see the module doc).
pub fn centre_points(mask: &Mask, max_run: usize) -> Vec<[f64; 2]> {
    let (w, h) = (mask.width as usize, mask.height as usize);
    let mut pts = Vec::new();
    let d = &mask.data;
    // The mask is mostly empty: eight pixels at a time are skipped when all are 0.
    let zero8 = |row: &[u8], x: usize| {
        x + 8 <= row.len() && u64::from_ne_bytes(row[x..x + 8].try_into().unwrap_or([1; 8])) == 0
    };
    for y in 0..h {
        let row = &d[y * w..(y + 1) * w];
        let mut x = 0;
        while x < w {
            if zero8(row, x) {
                x += 8;
                continue;
            }
            if row[x] == 0 {
                x += 1;
                continue;
            }
            let s = x;
            while x < w && row[x] != 0 {
                x += 1;
            }
            let len = x - s;
            if len <= max_run && s > 0 && x < w {
                pts.push([(s + x - 1) as f64 / 2.0, y as f64]);
            }
        }
    }
    // Vertical runs, a row at a time (cache-friendly): where each column's open run started, and
    // how many runs are open in each group of eight columns (a group with none open and eight
    // 0 pixels has nothing to do).
    const NONE: usize = usize::MAX;
    let mut start = vec![NONE; w];
    let mut open = vec![0u8; w.div_ceil(8)];
    for y in 0..h {
        let row = &d[y * w..(y + 1) * w];
        let mut x = 0;
        while x < w {
            if x % 8 == 0 && open[x / 8] == 0 && zero8(row, x) {
                x += 8;
                continue;
            }
            let s = &mut start[x];
            if row[x] != 0 {
                if *s == NONE {
                    *s = y;
                    open[x / 8] += 1;
                }
            } else if *s != NONE {
                if y - *s <= max_run && *s > 0 {
                    pts.push([x as f64, (*s + y - 1) as f64 / 2.0]);
                }
                *s = NONE;
                open[x / 8] -= 1;
            }
            x += 1;
        }
    }
    pts
}

/// Total-least-squares line through points: `(normal, offset, rms)`.
pub fn fit_line(pts: &[[f64; 2]]) -> Option<([f64; 2], f64, f64)> {
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let (mx, my) = pts
        .iter()
        .fold((0.0, 0.0), |a, p| (a.0 + p[0] / n, a.1 + p[1] / n));
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in pts {
        let (dx, dy) = (p[0] - mx, p[1] - my);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    // Direction = eigenvector of the largest eigenvalue of the scatter matrix.
    let theta = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let dir = [theta.cos(), theta.sin()];
    let normal = [-dir[1], dir[0]];
    let offset = normal[0] * mx + normal[1] * my;
    let ss: f64 = pts
        .iter()
        .map(|p| (normal[0] * p[0] + normal[1] * p[1] - offset).powi(2))
        .sum();
    Some((normal, offset, (ss / n).sqrt()))
}

fn make_line(pts: &[[f64; 2]]) -> Option<DetectedLine> {
    let (normal, offset, rms) = fit_line(pts)?;
    let dir = [-normal[1], normal[0]];
    let mut ts: Vec<f64> = pts.iter().map(|p| p[0] * dir[0] + p[1] * dir[1]).collect();
    // The 1st and 99th percentiles of the positions along the line (two selections, not a sort).
    let (k_lo, k_hi) = (ts.len() / 100, ts.len() - 1 - ts.len() / 100);
    let hi = *ts.select_nth_unstable_by(k_hi, f64::total_cmp).1;
    let lo = *ts[..=k_hi].select_nth_unstable_by(k_lo, f64::total_cmp).1;
    let at = |t: f64| {
        [
            normal[0] * offset + dir[0] * t,
            normal[1] * offset + dir[1] * t,
        ]
    };
    Some(DetectedLine {
        normal,
        offset,
        p0: at(lo),
        p1: at(hi),
        support: pts.len(),
        rms_px: rms,
    })
}

/// The mask's centre points (see [`centre_points`]), runs longer than `opts.max_run_frac` of
/// the width left out.
pub fn line_centre_points(mask: &Mask, opts: &LineOptions) -> Vec<[f64; 2]> {
    let max_run = ((opts.max_run_frac * f64::from(mask.width)).ceil() as usize).max(3);
    centre_points(mask, max_run)
}

/// Detect straight lines in the mask.
pub fn detect_lines(mask: &Mask, opts: &LineOptions) -> Vec<DetectedLine> {
    let (w, h) = (f64::from(mask.width), f64::from(mask.height));
    let pts = line_centre_points(mask, opts);
    detect_lines_in_points(&pts, w, h, opts)
}

/// Detect straight lines among centre points of an image `w × h`.
pub fn detect_lines_in_points(
    pts: &[[f64; 2]],
    w: f64,
    h: f64,
    opts: &LineOptions,
) -> Vec<DetectedLine> {
    let diag = w.hypot(h);
    let n_theta = (180.0 / opts.theta_step_deg).round() as usize;
    // ρ in 2 px bins: the peak only seeds the least-squares refinement.
    const RHO_BIN: f64 = 2.0;
    let n_rho = (2.0 * diag / RHO_BIN).ceil() as usize + 1;
    let (cx, cy) = (w / 2.0, h / 2.0);
    let trig: Vec<(f64, f64)> = (0..n_theta)
        .map(|k| {
            let t = (k as f64 * opts.theta_step_deg).to_radians();
            (t.cos(), t.sin())
        })
        .collect();
    // Bin of point p at angle k: p·(c, s)/bin + offset, rounded (all terms non-negative).
    let coef: Vec<(f32, f32, f32)> = trig
        .iter()
        .map(|&(c, s)| {
            (
                (c / RHO_BIN) as f32,
                (s / RHO_BIN) as f32,
                ((diag - cx * c - cy * s) / RHO_BIN + 0.5) as f32,
            )
        })
        .collect();
    let pts32: Vec<[f32; 2]> = pts.iter().map(|p| [p[0] as f32, p[1] as f32]).collect();
    // Every other point votes (a line gives about one centre point per pixel, and the peak only
    // seeds the refinement, which gathers all of them): half the votes, the same peaks.
    const VOTE_EVERY: usize = 2;
    let voters: Vec<[f32; 2]> = pts32.iter().copied().step_by(VOTE_EVERY).collect();
    let mut acc = Accumulator::new(coef, n_rho, &voters);
    let min_points = ((opts.min_points_frac * diag).round() as i32).max(15);
    let min_votes = min_points / VOTE_EVERY as i32;
    let mut used = vec![false; pts.len()];
    // Only the points in the cells a line's band crosses are looked at for its members.
    let grid = PointGrid::new(pts, 16.0);
    let mut lines: Vec<DetectedLine> = Vec::new();
    for _ in 0..opts.max_lines * 3 {
        let (best, bi) = acc.strongest_peak();
        if best < min_votes {
            break;
        }
        let (k, r) = (bi / n_rho, bi % n_rho);
        let (c, s) = trig[k];
        let rho = r as f64 * RHO_BIN - diag;
        let normal = [c, s];
        let offset = rho + c * cx + s * cy;
        let mut line = DetectedLine {
            normal,
            offset,
            p0: [0.0; 2],
            p1: [0.0; 2],
            support: 0,
            rms_px: 0.0,
        };
        let members = gather_and_refine(&mut line, pts, &grid, &used, opts);
        // Remove these points' votes whatever happens, so the next peak is a different line.
        let take: Vec<usize> = if members.is_empty() {
            // (p − centre)·(c, s) − ρ = p·(c, s) − offset, to a rounding: the band a little wider.
            grid.near_line(normal, offset, 1.0 + 1e-6 * diag, |i| {
                !used[i] && {
                    let p = pts[i];
                    ((p[0] - cx) * c + (p[1] - cy) * s - rho).abs() <= 1.0
                }
            })
        } else {
            members.clone()
        };
        for &i in &take {
            used[i] = true;
        }
        acc.take_back(
            take.iter()
                .filter(|&&i| i % VOTE_EVERY == 0)
                .map(|&i| pts32[i]),
        );
        if take.is_empty() {
            acc.clear(bi);
        }
        if line.support as i32 >= min_points
            && line.rms_px <= opts.max_rms_px
            && line.support as f64 >= opts.min_density * line.length()
        {
            lines.push(line);
            if lines.len() >= opts.max_lines {
                break;
            }
        }
    }
    merge_lines(lines, pts)
}

/// Gather the unused points near `line`, refine it on them, gather again (three passes, the
/// first a pixel wider): the members of the last gathering.
fn gather_and_refine(
    line: &mut DetectedLine,
    pts: &[[f64; 2]],
    grid: &PointGrid,
    used: &[bool],
    opts: &LineOptions,
) -> Vec<usize> {
    let mut members: Vec<usize> = Vec::new();
    for pass in 0..3 {
        let tol = if pass == 0 {
            opts.inlier_px + 1.0
        } else {
            opts.inlier_px
        };
        members = grid.near_line(line.normal, line.offset, tol, |i| {
            !used[i] && line.distance(pts[i]).abs() <= tol
        });
        let sel: Vec<[f64; 2]> = members.iter().map(|&i| pts[i]).collect();
        match make_line(&sel) {
            Some(l) => *line = l,
            None => break,
        }
    }
    members
}

/// Merge lines that are the same line (nearly parallel and within a few pixels along their
/// common extent).
fn merge_lines(mut lines: Vec<DetectedLine>, _pts: &[[f64; 2]]) -> Vec<DetectedLine> {
    lines.sort_by_key(|l| std::cmp::Reverse(l.support));
    let mut out: Vec<DetectedLine> = Vec::new();
    for l in lines {
        let dup = out.iter().any(|o| {
            let cos = (o.normal[0] * l.normal[0] + o.normal[1] * l.normal[1]).abs();
            cos > 0.9995 && o.distance(l.p0).abs() < 4.0 && o.distance(l.p1).abs() < 4.0
        });
        if !dup {
            out.push(l);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mask_with(f: impl Fn(f64, f64) -> bool, w: u32, h: u32) -> Mask {
        let mut data = vec![0u8; (w * h) as usize];
        for y in 0..h {
            for x in 0..w {
                data[(y * w + x) as usize] = u8::from(f(f64::from(x), f64::from(y)));
            }
        }
        Mask {
            width: w,
            height: h,
            data,
        }
    }

    /// A thick slanted stripe gives one centre line, to sub-pixel accuracy.
    #[test]
    fn thick_stripe_one_centre_line() {
        // Centre line: v = 0.3 u + 40, 9 px wide vertically.
        let m = mask_with(|u, v| (v - (0.3 * u + 40.0)).abs() <= 4.5, 400, 300);
        let lines = detect_lines(&m, &LineOptions::default());
        assert_eq!(lines.len(), 1, "{lines:?}");
        let l = lines[0];
        for u in [50.0, 200.0, 350.0] {
            let v = 0.3 * u + 40.0;
            assert!(
                l.distance([u, v]).abs() < 0.3,
                "off by {}",
                l.distance([u, v])
            );
        }
    }

    /// Two crossing lines are both found.
    #[test]
    fn two_crossing_lines() {
        let m = mask_with(
            |u, v| (v - (0.2 * u + 50.0)).abs() <= 2.0 || (u - (-0.5 * v + 300.0)).abs() <= 2.0,
            400,
            300,
        );
        let lines = detect_lines(&m, &LineOptions::default());
        assert_eq!(lines.len(), 2, "{lines:?}");
    }

    /// A circle is not a line.
    #[test]
    fn circle_rejected() {
        let m = mask_with(
            |u, v| ((u - 200.0).hypot(v - 150.0) - 100.0).abs() <= 2.0,
            400,
            300,
        );
        let lines = detect_lines(&m, &LineOptions::default());
        assert!(lines.iter().all(|l| l.length() < 60.0), "{lines:?}");
    }
}
