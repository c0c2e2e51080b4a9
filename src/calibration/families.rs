//! Line families: the detected lines split by vanishing-point consensus, and each family's
//! lines ordered across the image.

use super::*;

/// The four intersections of two lines of one family with two of the other, in the order
/// (a0∩b0, a0∩b1, a1∩b0, a1∩b1).
pub(super) fn corners(a: [[f64; 3]; 2], b: [[f64; 3]; 2]) -> Option<[[f64; 2]; 4]> {
    Some([
        intersect(a[0], b[0])?,
        intersect(a[0], b[1])?,
        intersect(a[1], b[0])?,
        intersect(a[1], b[1])?,
    ])
}

/// Homogeneous cross product.
pub(super) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Angle (radians) between a line's direction and the direction from its midpoint to `vp`.
pub(super) fn vp_angle(l: &DetectedLine, vp: [f64; 3]) -> f64 {
    let m = l.midpoint();
    let d = l.direction();
    let (vx, vy) = if vp[2].abs() < 1e-9 {
        (vp[0], vp[1])
    } else {
        (vp[0] / vp[2] - m[0], vp[1] / vp[2] - m[1])
    };
    let n = vx.hypot(vy);
    if n < 1e-9 {
        return 0.0;
    }
    let c = ((d[0] * vx + d[1] * vy) / n).abs().min(1.0);
    c.acos()
}

/// Split lines into two families by vanishing-point consensus (RANSAC over line pairs).
pub fn line_families(lines: &[DetectedLine]) -> (Vec<Option<u8>>, [Option<[f64; 3]>; 2]) {
    let mut fam = vec![None; lines.len()];
    let mut vps = [None, None];
    let tol = 1.5f64.to_radians();
    for f in 0..2u8 {
        let free: Vec<usize> = (0..lines.len())
            .filter(|&i| fam[i].is_none())
            .take(24)
            .collect();
        let mut best: (f64, Vec<usize>, [f64; 3]) = (0.0, Vec::new(), [0.0; 3]);
        for a in 0..free.len() {
            for b in a + 1..free.len() {
                let vp = cross(lines[free[a]].homogeneous(), lines[free[b]].homogeneous());
                let members: Vec<usize> = free
                    .iter()
                    .copied()
                    .filter(|&i| vp_angle(&lines[i], vp) < tol)
                    .collect();
                let score: f64 = members.iter().map(|&i| lines[i].support as f64).sum();
                if members.len() >= 2 && score > best.0 {
                    best = (score, members, vp);
                }
            }
        }
        if best.1.len() < 2 {
            break;
        }
        // Least-squares vanishing point of the family: smallest singular vector of the lines.
        let vp = least_squares_vp(&best.1.iter().map(|&i| lines[i]).collect::<Vec<_>>())
            .unwrap_or(best.2);
        for &i in &best.1 {
            fam[i] = Some(f);
        }
        vps[f as usize] = Some(vp);
    }
    (fam, vps)
}

/// Least-squares intersection of lines (homogeneous), weighted by length.
pub fn least_squares_vp(lines: &[DetectedLine]) -> Option<[f64; 3]> {
    if lines.len() < 2 {
        return None;
    }
    let mut m = Matrix3::<f64>::zeros();
    for l in lines {
        let h = Vector3::from(l.homogeneous());
        m += h * h.transpose() * l.length();
    }
    let eig = nalgebra::SymmetricEigen::new(m);
    let (i, _) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    let v = eig.eigenvectors.column(i);
    Some([v[0], v[1], v[2]])
}

/// Sort key of a line across its family: where it crosses the probe through the image centre
/// perpendicular to the family's mean direction.
pub(super) fn probe_key(
    l: &DetectedLine,
    probe: [f64; 3],
    probe_dir: [f64; 2],
    centre: [f64; 2],
) -> f64 {
    match intersect(l.homogeneous(), probe) {
        Some(p) => (p[0] - centre[0]) * probe_dir[0] + (p[1] - centre[1]) * probe_dir[1],
        None => 0.0,
    }
}

pub(super) fn sorted_family(
    lines: &[DetectedLine],
    members: &[usize],
    centre: [f64; 2],
) -> Vec<usize> {
    // Mean direction (sign-aligned).
    let d0 = lines[members[0]].direction();
    let (mut dx, mut dy) = (0.0, 0.0);
    for &i in members {
        let d = lines[i].direction();
        let s = if d[0] * d0[0] + d[1] * d0[1] < 0.0 {
            -1.0
        } else {
            1.0
        };
        dx += s * d[0] * lines[i].length();
        dy += s * d[1] * lines[i].length();
    }
    let n = dx.hypot(dy).max(1e-12);
    let probe_dir = [-dy / n, dx / n];
    // Probe line through the centre along probe_dir: normal = (dx, dy)/n.
    let probe = [dx / n, dy / n, -(dx / n * centre[0] + dy / n * centre[1])];
    let mut v: Vec<(f64, usize)> = members
        .iter()
        .map(|&i| (probe_key(&lines[i], probe, probe_dir, centre), i))
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v.into_iter().map(|x| x.1).collect()
}

pub(super) fn intersect(a: [f64; 3], b: [f64; 3]) -> Option<[f64; 2]> {
    let p = cross(a, b);
    (p[2].abs() > 1e-12).then(|| [p[0] / p[2], p[1] / p[2]])
}
