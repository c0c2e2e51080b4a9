//! Keep-out-preserving smoothing and repair of GA paths.

use super::ga::resample;
use super::{check_path, path_length, point_segment_distance, Disc, Path};
use crate::court::CourtPoint;

fn segments_ok(a: CourtPoint, b: CourtPoint, c: CourtPoint, discs: &[Disc]) -> bool {
    check_path(&[a, b, c], discs).ok()
}

/// Smooth a path without entering any disc: each pass moves every interior vertex halfway towards
/// the midpoint of its neighbours when that keeps both adjacent segments safe and does not make the
/// path longer. This rounds off the sharp angles the paper mentions and pulls the path taut.
pub fn smooth(path: &[CourtPoint], discs: &[Disc], passes: usize) -> Path {
    let mut p = path.to_vec();
    if p.len() < 3 || !check_path(&p, discs).ok() {
        return p;
    }
    for _ in 0..passes {
        let mut moved = false;
        for i in 1..p.len() - 1 {
            let (a, b, c) = (p[i - 1], p[i], p[i + 1]);
            let mid = CourtPoint::new(0.5 * (a.x + c.x), 0.5 * (a.y + c.y));
            let cand = CourtPoint::new(0.5 * (b.x + mid.x), 0.5 * (b.y + mid.y));
            let before = a.distance(b) + b.distance(c);
            let after = a.distance(cand) + cand.distance(c);
            if after <= before && segments_ok(a, cand, c, discs) {
                p[i] = cand;
                moved |= (cand.x - b.x).abs() + (cand.y - b.y).abs() > 1e-9;
            }
        }
        if !moved {
            break;
        }
    }
    p
}

/// Make an unsafe path safe: push vertices out of the discs their segments cut into, a few times;
/// when that does not clear every constraint, fall back to the exact optimum resampled to the same
/// number of vertices (safe by construction).
pub fn repair(path: &[CourtPoint], discs: &[Disc], optimum: &[CourtPoint]) -> Path {
    let mut p = path.to_vec();
    for _ in 0..30 {
        if check_path(&p, discs).ok() {
            return p;
        }
        for i in 1..p.len().saturating_sub(1) {
            for d in discs {
                let near = point_segment_distance(d.centre, p[i - 1], p[i])
                    .min(point_segment_distance(d.centre, p[i], p[i + 1]));
                if near < d.radius_m {
                    let (dx, dy) = (p[i].x - d.centre.x, p[i].y - d.centre.y);
                    let r = dx.hypot(dy).max(1e-9);
                    let push = d.radius_m - near + 0.02;
                    p[i] = CourtPoint::new(p[i].x + dx / r * push, p[i].y + dy / r * push);
                }
            }
        }
    }
    if check_path(&p, discs).ok() {
        return p;
    }
    // The optimum's polyline keeps every constraint; thin it to about the GA's vertex count while
    // it stays safe, else return it whole.
    let n = path.len().saturating_sub(2).max(1);
    let mut thin = vec![optimum[0]];
    thin.extend(resample(optimum, n));
    thin.push(optimum[optimum.len() - 1]);
    if check_path(&thin, discs).ok() && path_length(&thin) > 0.0 {
        thin
    } else {
        optimum.to_vec()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Smoothing shortens a zig-zag and keeps the keep-out.
    #[test]
    fn smoothing_shortens_and_stays_clear() {
        let discs = [Disc {
            centre: CourtPoint::new(6.0, 0.0),
            radius_m: 1.0,
        }];
        let zig: Path = (0..=10)
            .map(|i| CourtPoint::new(f64::from(i) + 1.0, if i % 2 == 0 { 1.5 } else { 2.5 }))
            .collect();
        let s = smooth(&zig, &discs, 100);
        assert!(path_length(&s) < path_length(&zig) - 1.0, "shorter");
        assert!(check_path(&s, &discs).ok(), "still clear");
    }

    /// Repair clears a path that cuts through a disc.
    #[test]
    fn repair_clears() {
        let discs = [Disc {
            centre: CourtPoint::new(6.0, 0.0),
            radius_m: 2.0,
        }];
        let bad: Path = (0..=10)
            .map(|i| CourtPoint::new(f64::from(i) + 1.0, 0.5))
            .collect();
        let opt = crate::planning::shortest_path(bad[0], bad[10], &discs).unwrap();
        let fixed = repair(&bad, &discs, &opt.path);
        assert!(check_path(&fixed, &discs).ok(), "repaired");
    }
}
