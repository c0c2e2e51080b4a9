//! Refinement: line centre points assigned to their model lines, Gauss–Newton on their
//! distances, the lens's κ, the baseline width measured, and the camera refined on the court
//! model.

use super::*;

/// How far from the straight fit's court lines a point may lie and still judge a distortion.
pub(super) const NEAR_PX: f64 = 16.0;

/// The distortion κ (see [`Lens`]) that makes the centre points fit the court model best, with
/// the homography refitted on the undistorted points. `h0` is the fit to the points straightened
/// by `kappa0` (0: a straight fit). From a straight fit: probes at ±0.03 (no gain: None, keep
/// κ = 0), a grid over −0.35…0.15, then a golden section around the best; from a plumb-line
/// `kappa0`, the golden section around it. Each candidate is judged by the truncated squared
/// distance of every point near the court lines to its model line (points farther than 2 px
/// count 4 px²), so a κ cannot win by dropping points. None when no κ improves on `kappa0`
/// (by 2 % from a straight fit).
pub(super) fn estimate_distortion(
    h0: &Matrix3<f64>,
    pts: &[[f64; 2]],
    court: &Court,
    lens: Lens,
    kappa0: f64,
) -> Option<(f64, Matrix3<f64>, f64, usize)> {
    const TOL: f64 = 2.0;
    // Judge every κ on the same points: those near the court lines under the first fit (the
    // rest, fences and other courts, would only add the same constant to every cost).
    let models = all_model_lines(court);
    let straight0: Vec<[f64; 2]> = pts
        .iter()
        .filter_map(|&p| lens.try_undistort(kappa0, p))
        .collect();
    let near: Vec<[f64; 2]> = assign(&(h0 / h0[(2, 2)]), &straight0, &models, NEAR_PX)?
        .into_iter()
        .map(|(_, p)| lens.distort(kappa0, p))
        .collect();
    let eval = |kappa: f64| {
        let up: Vec<[f64; 2]> = near
            .iter()
            .filter_map(|&p| lens.try_undistort(kappa, p))
            .collect();
        let mut hm = *h0;
        let mut out = (hm, f64::INFINITY, 0, 0);
        for tol in [8.0, 4.0, TOL] {
            out = refine(&hm, &up, court, tol);
            hm = out.0;
        }
        let (hm, rms, used, n) = out;
        let cost = if rms.is_finite() {
            rms * rms * n as f64 + (near.len() - n) as f64 * TOL * TOL
        } else {
            f64::INFINITY
        };
        (cost, (hm, rms, used))
    };
    let (best, base) = if kappa0 == 0.0 {
        let (kappa, e, base) = search_kappa(eval, 0.05, 10)?;
        ((kappa, e), base)
    } else {
        let base = eval(kappa0);
        let g = golden_section(kappa0 - 0.05, kappa0 + 0.05, 10, eval);
        let base_cost = base.0;
        (if g.1 .0 < base.0 { g } else { (kappa0, base) }, base_cost)
    };
    let gain = if kappa0 == 0.0 { 0.98 } else { 1.0 };
    let (kappa, (cost, (hm, rms, used))) = best;
    (kappa != kappa0 && cost < gain * base).then_some((kappa, hm, rms, used))
}

/// A point with the index of the model line it was assigned to.
pub(super) type Assigned = (usize, [f64; 2]);

/// The points within `tol` px of a projected model segment under `h0` (normalised), each with the
/// index of its nearest model line; None when `h0` is singular.
pub(super) fn assign(
    h0: &Matrix3<f64>,
    pts: &[[f64; 2]],
    models: &[ModelLine],
    tol: f64,
) -> Option<Vec<(usize, [f64; 2])>> {
    // Extents of each model line in court metres along its length.
    let extent = |m: &ModelLine| -> (f64, f64) {
        match m.id {
            LineId::NearServiceLine | LineId::FarServiceLine => {
                (-HALF_WIDTH_SINGLES_M, HALF_WIDTH_SINGLES_M)
            }
            LineId::CentreServiceLine => (-SERVICE_LINE_X_M, SERVICE_LINE_X_M),
            _ if m.const_x => (-HALF_WIDTH_DOUBLES_M, HALF_WIDTH_DOUBLES_M),
            _ => (-HALF_LENGTH_M, HALF_LENGTH_M),
        }
    };
    let inv = h0.try_inverse()?;
    let mut assigned: Vec<(usize, [f64; 2])> = Vec::new();
    let lines0 = image_lines(h0, models);
    for p in pts {
        let g = inv * Vector3::new(p[0], p[1], 1.0);
        if g.z.abs() < 1e-12 {
            continue;
        }
        let (gx, gy) = (g.x / g.z, g.y / g.z);
        let mut best = (tol, usize::MAX);
        for (k, m) in models.iter().enumerate() {
            let along = if m.const_x { gy } else { gx };
            let (lo, hi) = extent(m);
            if along < lo - 0.3 || along > hi + 0.3 {
                continue;
            }
            let d = dist_line(lines0[k], *p).abs();
            if d < best.0 {
                best = (d, k);
            }
        }
        if best.1 != usize::MAX {
            assigned.push((best.1, *p));
        }
    }
    Some(assigned)
}

/// Gauss–Newton on the 8 homography parameters minimising the distances of the centre points to
/// the image lines of their model lines (points assigned to the nearest projected model segment
/// within `tol` px). Returns the refined matrix, the RMS distance and how many model lines had
/// points.
pub(super) fn refine(
    h0: &Matrix3<f64>,
    pts: &[[f64; 2]],
    court: &Court,
    tol: f64,
) -> (Matrix3<f64>, f64, usize, usize) {
    let models = all_model_lines(court);
    let h0 = h0 / h0[(2, 2)];
    let Some(assigned) = assign(&h0, pts, &models, tol) else {
        return (h0, f64::INFINITY, 0, 0);
    };
    let per_direction = lines_per_direction(&models, &assigned, 1);
    let used = per_direction[0] + per_direction[1];
    // A homography from lines needs two in each direction.
    if assigned.len() < 12 || per_direction.iter().any(|&n| n < 2) {
        return (h0, f64::INFINITY, used, 0);
    }
    let moments = line_moments(&assigned, models.len());
    let (p, cost) = fit_lines(
        homography_params(&h0),
        homography_of,
        homography_step,
        &models,
        &moments,
    );
    let rms = (cost / assigned.len() as f64).sqrt();
    (homography_of(&p), rms, used, assigned.len())
}

/// A ground homography as [`fit_lines`]' parameters: its first eight entries, row by row, once
/// it is scaled to end in 1.
pub(super) fn homography_params(m: &Matrix3<f64>) -> DVector<f64> {
    let m = m / m[(2, 2)];
    DVector::<f64>::from_iterator(8, (0..8).map(|i| m[(i / 3, i % 3)]))
}

/// The homography of [`homography_params`]' parameters.
pub(super) fn homography_of(p: &DVector<f64>) -> Matrix3<f64> {
    Matrix3::new(p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], 1.0)
}

/// The numeric derivative's step for a homography parameter of value `v`.
pub(super) fn homography_step(v: f64) -> f64 {
    1e-6 * v.abs().max(1e-6)
}

/// The second moments `Σ (u, v, 1)(u, v, 1)ᵀ` of points.
pub(super) fn point_moments(pts: &[[f64; 2]]) -> Matrix3<f64> {
    let mut m = Matrix3::<f64>::zeros();
    for p in pts {
        let v = Vector3::new(p[0], p[1], 1.0);
        m += v * v.transpose();
    }
    m
}

/// Per model line, the second moments `Σ (u, v, 1)(u, v, 1)ᵀ` of its assigned points.
pub(super) fn line_moments(assigned: &[(usize, [f64; 2])], n_models: usize) -> Vec<Matrix3<f64>> {
    let mut moments = vec![Matrix3::<f64>::zeros(); n_models];
    for (k, p) in assigned {
        let v = Vector3::new(p[0], p[1], 1.0);
        moments[*k] += v * v.transpose();
    }
    moments
}

/// Levenberg–Marquardt on the parameters `p` of the ground homography `unpack(p)`, minimising the
/// squared distances of the points to their model lines. A point's residual is l · (u, v, 1)
/// with l its model line's normalised image line, linear in l: the squared residuals of line k's
/// points sum to lᵀ M l with M their second moments, so each step costs a few 3×3 products per
/// line, however many points there are. Returns the parameters and the summed squared distance.
pub(super) fn fit_lines(
    p0: DVector<f64>,
    unpack: impl Fn(&DVector<f64>) -> Matrix3<f64>,
    step_of: impl Fn(f64) -> f64,
    models: &[ModelLine],
    moments: &[Matrix3<f64>],
) -> (DVector<f64>, f64) {
    let lines_of = |m: &Matrix3<f64>| -> Vec<Vector3<f64>> {
        image_lines(m, models)
            .into_iter()
            .map(Vector3::from)
            .collect()
    };
    let cost_of = |ls: &[Vector3<f64>]| -> f64 {
        ls.iter()
            .zip(moments)
            .map(|(l, mk)| l.dot(&(mk * l)))
            .sum::<f64>()
            .max(0.0)
    };
    let n = p0.len();
    let mut p = p0;
    let mut ls = lines_of(&unpack(&p));
    let mut cost = cost_of(&ls);
    let mut lambda = 1e-3;
    for _ in 0..20 {
        let dl = line_jacobians(&p, &ls, &unpack, &step_of, models);
        let mut jtj = DMatrix::<f64>::zeros(n, n);
        let mut jtr = DVector::<f64>::zeros(n);
        for ((d, mk), l) in dl.iter().zip(moments).zip(&ls) {
            let md = mk * d;
            jtj += d.transpose() * &md;
            jtr += d.transpose() * (mk * l);
        }
        let mut improved = false;
        for _ in 0..8 {
            let mut a = jtj.clone();
            for d in 0..n {
                a[(d, d)] *= 1.0 + lambda;
            }
            let Some(delta) = a.lu().solve(&(-&jtr)) else {
                break;
            };
            let pn = &p + delta;
            let ln = lines_of(&unpack(&pn));
            let cn = cost_of(&ln);
            if cn < cost {
                p = pn;
                ls = ln;
                let rel = (cost - cn) / cost.max(1e-300);
                cost = cn;
                lambda = (lambda / 3.0).max(1e-9);
                improved = rel > 1e-9;
                break;
            }
            lambda *= 5.0;
        }
        if !improved {
            break;
        }
    }
    (p, cost)
}

/// Jacobian of each model line's image line (`ls`, at `p`) in the parameters, numeric, one
/// `step_of(p[i])` forward step per parameter; a point's Jacobian row is (u, v, 1) times its
/// line's.
fn line_jacobians(
    p: &DVector<f64>,
    ls: &[Vector3<f64>],
    unpack: impl Fn(&DVector<f64>) -> Matrix3<f64>,
    step_of: impl Fn(f64) -> f64,
    models: &[ModelLine],
) -> Vec<DMatrix<f64>> {
    let n = p.len();
    let mut dl = vec![DMatrix::<f64>::zeros(3, n); models.len()];
    for i in 0..n {
        let step = step_of(p[i]);
        let mut pp = p.clone();
        pp[i] += step;
        let moved = image_lines(&unpack(&pp), models);
        for (d, (a, b)) in dl.iter_mut().zip(moved.iter().zip(ls)) {
            d.set_column(i, &((Vector3::from(*a) - b) / step));
        }
    }
    dl
}

/// The covariance of the parameters `p` fitted by [`fit_lines`] to the `assigned` points, with
/// the lines as the units of error: a line's points err together (a line's centre drawn off by
/// its thinness, the net tape, a lens the model lacks), so treating thousands of points as
/// independent would claim far too much. Each line with points is measured by its two ends (the
/// extremes of its points along their own straight line); the distance of each end to the
/// model line is one observation, σ² their mean square over the degrees of freedom, and the
/// covariance σ² (JᵀJ)⁻¹. None with no more ends than parameters or a singular JᵀJ.
fn line_covariance(
    p: &DVector<f64>,
    unpack: impl Fn(&DVector<f64>) -> Matrix3<f64>,
    step_of: impl Fn(f64) -> f64,
    models: &[ModelLine],
    assigned: &[(usize, [f64; 2])],
) -> Option<DMatrix<f64>> {
    let n = p.len();
    let ls: Vec<Vector3<f64>> = image_lines(&unpack(p), models)
        .into_iter()
        .map(Vector3::from)
        .collect();
    let dl = line_jacobians(p, &ls, &unpack, step_of, models);
    let (mut jtj, mut ss, mut ends) = (DMatrix::<f64>::zeros(n, n), 0.0, 0usize);
    for (k, (d, l)) in dl.iter().zip(&ls).enumerate() {
        let pts: Vec<[f64; 2]> = assigned
            .iter()
            .filter(|(m, _)| *m == k)
            .map(|(_, q)| *q)
            .collect();
        let Some([e0, e1]) = line_ends(&pts) else {
            continue;
        };
        for e in [e0, e1] {
            let x = Vector3::new(e[0], e[1], 1.0);
            let row = x.transpose() * d;
            jtj += row.transpose() * &row;
            ss += l.dot(&x).powi(2);
            ends += 1;
        }
    }
    if ends <= n {
        return None;
    }
    let sigma2 = ss / (ends - n) as f64;
    let cov = jtj.try_inverse()? * sigma2;
    cov.iter().all(|v| v.is_finite()).then_some(cov)
}

/// The two ends of a line's points: the extremes of the points along their own best straight
/// line (total least squares), on it. None with fewer than 10 points.
fn line_ends(pts: &[[f64; 2]]) -> Option<[[f64; 2]; 2]> {
    if pts.len() < 10 {
        return None;
    }
    let (normal, offset, _) = crate::vision::lines::fit_line(pts)?;
    let dir = [-normal[1], normal[0]];
    let (lo, hi) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            let t = p[0] * dir[0] + p[1] * dir[1];
            (a.min(t), b.max(t))
        });
    let at = |t: f64| {
        [
            normal[0] * offset + dir[0] * t,
            normal[1] * offset + dir[1] * t,
        ]
    };
    (hi > lo).then_some([at(lo), at(hi)])
}

/// Least squares on the camera itself (position, pan, tilt, roll, focal length; the principal
/// point stays at the image centre): the same point-to-model-line distances as [`refine`] with
/// 7 parameters instead of the homography's 8, so the reported homography is one a real camera
/// makes. Returns the camera, the RMS distance and the points assigned to their model lines
/// (for [`camera_covariance`]), None with too few points.
pub(super) fn refine_camera(
    cam: &Camera,
    pts: &[[f64; 2]],
    court: &Court,
    tol: f64,
) -> Option<(Camera, f64, Vec<Assigned>)> {
    let models = all_model_lines(court);
    let h0 = cam.image_from_court().matrix();
    let assigned = assign(&h0, pts, &models, tol)?;
    if assigned.len() < 12 {
        return None;
    }
    let (camera, rms) = fit_camera(cam, &assigned, court);
    Some((camera, rms, assigned))
}

/// The camera's 7 parameters, from `cam`, fitted to the `assigned` points (indices into
/// [`all_model_lines`]): the camera and the points' RMS distance to their model lines.
pub(super) fn fit_camera(cam: &Camera, assigned: &[Assigned], court: &Court) -> (Camera, f64) {
    let models = all_model_lines(court);
    let moments = line_moments(assigned, models.len());
    let camera_of =
        |p: &DVector<f64>| uncertainty::with_params(cam, &std::array::from_fn(|i| p[i]));
    let p0 = DVector::<f64>::from_row_slice(&uncertainty::params_of(cam));
    let (p, cost) = fit_lines(
        p0,
        |p| camera_of(p).image_from_court().matrix(),
        camera_step,
        &models,
        &moments,
    );
    let rms = (cost / assigned.len().max(1) as f64).sqrt();
    (camera_of(&p), rms)
}

/// The numeric derivative's step for a camera parameter of value `v`.
fn camera_step(v: f64) -> f64 {
    1e-7 * v.abs().max(1.0)
}

/// The covariance of the seven parameters of `cam`, fitted by [`refine_camera`] to the
/// `assigned` points (see [`line_covariance`]; order [`CameraCovariance`]'s).
pub(super) fn camera_covariance(
    cam: &Camera,
    assigned: &[Assigned],
    court: &Court,
) -> Option<CameraCovariance> {
    let models = all_model_lines(court);
    let p = DVector::<f64>::from_row_slice(&uncertainty::params_of(cam));
    let unpack = |p: &DVector<f64>| {
        uncertainty::with_params(cam, &std::array::from_fn(|i| p[i]))
            .image_from_court()
            .matrix()
    };
    let c = line_covariance(&p, unpack, camera_step, &models, assigned)?;
    Some(CameraCovariance::new(std::array::from_fn(|i| {
        std::array::from_fn(|j| c[(i, j)])
    })))
}

/// Measure the painted width of the baselines in the mask, metres (None when not measurable).
/// (`h` maps to points straightened by `kappa` of `lens`.)
pub(super) fn measure_baseline_width(
    h: &Matrix3<f64>,
    mask: &Mask,
    lens: Lens,
    kappa: f64,
) -> Option<f64> {
    let inv = h.try_inverse()?;
    let mut widths = Vec::new();
    for sign in [-1.0, 1.0] {
        let x0 = sign * HALF_LENGTH_M;
        for k in 0..=40 {
            let y = -HALF_WIDTH_SINGLES_M + 2.0 * HALF_WIDTH_SINGLES_M * f64::from(k) / 40.0;
            // Walk across the line in court metres, 0 to 20 cm inside the outer edge.
            let project = |x: f64| -> Option<(f64, f64)> {
                let q = h * Vector3::new(x, y, 1.0);
                if q.z.abs() <= 1e-12 {
                    return None;
                }
                let [u, v] = lens.try_distort(kappa, [q.x / q.z, q.y / q.z])?;
                Some((u, v))
            };
            let (Some(a), Some(b)) = (project(x0 + sign * 0.05), project(x0 - sign * 0.25)) else {
                continue;
            };
            let n = ((a.0 - b.0).hypot(a.1 - b.1).ceil() as usize * 2).max(2);
            if n < 16 {
                continue; // too few pixels across the line to measure
            }
            let mut on: Vec<f64> = Vec::new();
            for s in 0..=n {
                let t = s as f64 / n as f64;
                let (u, v) = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
                if mask.get(u.round() as i64, v.round() as i64) != 0 {
                    let [su, sv] = lens.undistort(kappa, [u, v]);
                    let g = inv * Vector3::new(su, sv, 1.0);
                    on.push(g.x / g.z);
                }
            }
            if on.len() >= 3 {
                let (lo, hi) = on
                    .iter()
                    .fold((f64::MAX, f64::MIN), |acc, &x| (acc.0.min(x), acc.1.max(x)));
                widths.push(hi - lo);
            }
        }
    }
    if widths.len() < 5 {
        return None;
    }
    widths.sort_by(f64::total_cmp);
    Some(widths[widths.len() / 2].clamp(0.04, 0.11))
}
