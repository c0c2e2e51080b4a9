//! Whether a fitted lens distortion is real: it must straighten court lines it was not fitted to.

use super::*;

/// The κ tried in each fold, as multiples of the fitted κ.
const FACTORS: [f64; 7] = [0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5];

/// Fewest points that make a line take part in the test.
const MIN_POINTS: usize = 12;

/// A lens is kept when the held-out lines keep at most this share of the crookedness they have
/// as they are.
const KEEP: f64 = 0.9;

/// How far from its court line a point may lie and still be that line's, pixels.
const TOL_PX: f64 = 3.0;

/// The lens distortion of the fit: [`estimate_distortion`]'s κ (or `kappa0`, the κ the
/// points `raw` were straightened by for `hm`) when it straightens lines it was not fitted to
/// ([`lens_holds_out`]), with `hm`, `rms` and `used` its fit's; else 0, with the straight fit.
pub(super) fn fitted_lens(
    hm: &mut Matrix3<f64>,
    rms: &mut f64,
    used: &mut usize,
    raw: &[[f64; 2]],
    court: &Court,
    lens: Lens,
    kappa0: f64,
) -> f64 {
    let kappa = match estimate_distortion(hm, raw, court, lens, kappa0) {
        Some((kappa, h_u, r, u)) => {
            *hm = h_u;
            *rms = r;
            *used = u;
            kappa
        }
        None => kappa0,
    };
    if lens_holds_out(hm, raw, court, lens, kappa) {
        return kappa;
    }
    for tol in [6.0, 3.0, 2.0] {
        let (hn, r, u, _) = refine(hm, raw, court, tol);
        if r.is_finite() {
            *hm = hn;
            *rms = r;
            *used = u;
        }
    }
    0.0
}

/// Whether distortion `kappa` of `lens` explains the bending of lines it was not fitted to.
/// The raw centre points `raw` within 3 px of the court lines under `hm` (the homography fitted
/// to the points straightened by `kappa`) are assigned to their lines once. Each line in turn
/// is held out: on the others, the court model is fitted with κ on a grid from 0 to 1.5 ×
/// `kappa`, and the κ of the best fit straightens the held-out line's points; its crookedness is
/// their squared distances to their own best straight line. The lens is kept when the held-out
/// lines, summed, keep at most [`KEEP`] of the crookedness they have unstraightened. A fold that
/// would leave fewer than two lines in a direction is skipped; when none is left (four lines in
/// view) nothing can be held out and the lens stands.
pub(super) fn lens_holds_out(
    hm: &Matrix3<f64>,
    raw: &[[f64; 2]],
    court: &Court,
    lens: Lens,
    kappa: f64,
) -> bool {
    if kappa == 0.0 {
        return true;
    }
    let models = all_model_lines(court);
    let straight: Vec<[f64; 2]> = raw
        .iter()
        .filter_map(|&p| lens.try_undistort(kappa, p))
        .collect();
    let Some(assigned) = assign(&(hm / hm[(2, 2)]), &straight, &models, TOL_PX) else {
        return true;
    };
    let mut by_line: Vec<Vec<[f64; 2]>> = vec![Vec::new(); models.len()];
    for (k, p) in assigned {
        by_line[k].push(lens.distort(kappa, p));
    }
    let used: Vec<usize> = (0..models.len())
        .filter(|&k| by_line[k].len() >= MIN_POINTS)
        .collect();
    let per_direction = |const_x: bool, without: usize| {
        used.iter()
            .filter(|&&k| k != without && models[k].const_x == const_x)
            .count()
    };
    let folds: Vec<usize> = used
        .iter()
        .copied()
        .filter(|&j| per_direction(true, j) >= 2 && per_direction(false, j) >= 2)
        .collect();
    if folds.is_empty() {
        return true;
    }
    // Per κ of the grid: each line's moments and crookedness on its straightened points.
    let grid: Vec<(Vec<Matrix3<f64>>, Vec<f64>)> = FACTORS
        .iter()
        .map(|f| {
            let k = f * kappa;
            let moments: Vec<Matrix3<f64>> = by_line
                .iter()
                .enumerate()
                .map(|(i, pts)| {
                    if !used.contains(&i) {
                        return Matrix3::zeros();
                    }
                    let up: Vec<[f64; 2]> = pts
                        .iter()
                        .filter_map(|&p| lens.try_undistort(k, p))
                        .collect();
                    point_moments(&up)
                })
                .collect();
            let crooked = moments.iter().map(crookedness).collect();
            (moments, crooked)
        })
        .collect();
    let (mut held, mut base) = (0.0, 0.0);
    for &j in &folds {
        let mut best = (f64::INFINITY, 0);
        for (g, (moments, _)) in grid.iter().enumerate() {
            let mut train = moments.clone();
            train[j] = Matrix3::zeros();
            let (_, cost) = fit_lines(
                homography_params(hm),
                homography_of,
                homography_step,
                &models,
                &train,
            );
            if cost < best.0 {
                best = (cost, g);
            }
        }
        held += grid[best.1].1[j];
        base += grid[0].1[j];
    }
    held < KEEP * base
}

/// The summed squared distances of a line's points (second moments `m`, see [`point_moments`])
/// to their own best straight line: the smaller eigenvalue of their scatter.
fn crookedness(m: &Matrix3<f64>) -> f64 {
    let n = m[(2, 2)];
    if n < 2.0 {
        return 0.0;
    }
    let (mu, mv) = (m[(0, 2)] / n, m[(1, 2)] / n);
    let (a, b, c) = (
        m[(0, 0)] - n * mu * mu,
        m[(0, 1)] - n * mu * mv,
        m[(1, 1)] - n * mv * mv,
    );
    let half_trace = 0.5 * (a + c);
    let det = a * c - b * b;
    (half_trace - (half_trace * half_trace - det).max(0.0).sqrt()).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Centre points along every court line as `cam` sees them through distortion `kappa` of
    /// `lens`, with half a pixel of noise; and the ground homography.
    fn court_points(kappa: f64) -> (Vec<[f64; 2]>, Matrix3<f64>, Lens) {
        let cam = Camera::looking_at(1280, 720, [16.0, 4.0, 6.0], [-2.0, 0.0, 0.0], 700.0);
        let lens = Lens::centred(1280, 720);
        let h = cam.image_from_court().matrix();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut pts = Vec::new();
        for m in all_model_lines(&Court::default()) {
            for k in 0..=400 {
                let t = -1.0 + 2.0 * f64::from(k) / 400.0;
                let g = if m.const_x {
                    Vector3::new(m.value, t * HALF_WIDTH_DOUBLES_M, 1.0)
                } else {
                    Vector3::new(t * HALF_LENGTH_M, m.value, 1.0)
                };
                let q = h * g;
                if q.z <= 0.0 {
                    continue;
                }
                let p = lens.distort(kappa, [q.x / q.z, q.y / q.z]);
                let p = [
                    p[0] + rng.random_range(-0.5..0.5),
                    p[1] + rng.random_range(-0.5..0.5),
                ];
                if (0.0..1280.0).contains(&p[0]) && (0.0..720.0).contains(&p[1]) {
                    pts.push(p);
                }
            }
        }
        (pts, h, lens)
    }

    /// A barrel lens bends the lines: the lens fitted to it straightens the held-out ones.
    #[test]
    fn a_real_lens_is_kept() {
        for kappa in [-0.08, -0.03, 0.03] {
            let (pts, h, lens) = court_points(kappa);
            assert!(
                lens_holds_out(&h, &pts, &Court::default(), lens, kappa),
                "κ {kappa}"
            );
        }
    }

    /// Straight lines with a lens the fit made up: the held-out lines come out no straighter
    /// (bent, rather), and the lens goes.
    #[test]
    fn a_lens_the_lines_do_not_show_goes() {
        let (pts, h, lens) = court_points(0.0);
        for kappa in [-0.05, -0.02, 0.02] {
            assert!(
                !lens_holds_out(&h, &pts, &Court::default(), lens, kappa),
                "κ {kappa}"
            );
        }
    }
}
