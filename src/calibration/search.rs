//! The hypothesis search: every choice of two lines of each family matched to two court lines
//! of each orientation gives a homography, scored by how much of the projected model lands on
//! line pixels; [`fit_court`] keeps the best and refines it.

use super::*;

/// Homography taking the court rectangle `[x0, x1] × [y0, y1]` to the image quadrilateral `dst`
/// (corners in the order `(x0, y0), (x0, y1), (x1, y0), (x1, y1)`), h33 = 1: the closed form of
/// Heckbert's square-to-quadrilateral map after scaling the rectangle to the unit square, the
/// same homography as [`homography4`] at a fraction of its cost (the fit tries thousands).
pub(super) fn rect_homography(
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    dst: &[[f64; 2]; 4],
) -> Option<Matrix3<f64>> {
    // Unit square (s, t): (0,0) → dst[0], (1,0) → dst[2], (1,1) → dst[3], (0,1) → dst[1].
    let (p0, p1, p2, p3) = (dst[0], dst[2], dst[3], dst[1]);
    let sx = p0[0] - p1[0] + p2[0] - p3[0];
    let sy = p0[1] - p1[1] + p2[1] - p3[1];
    let (dx1, dx2) = (p1[0] - p2[0], p3[0] - p2[0]);
    let (dy1, dy2) = (p1[1] - p2[1], p3[1] - p2[1]);
    let den = dx1 * dy2 - dx2 * dy1;
    if den.abs() < 1e-12 {
        return None;
    }
    let g = (sx * dy2 - dx2 * sy) / den;
    let h = (dx1 * sy - sx * dy1) / den;
    let m = Matrix3::new(
        p1[0] - p0[0] + g * p1[0],
        p3[0] - p0[0] + h * p3[0],
        p0[0],
        p1[1] - p0[1] + g * p1[1],
        p3[1] - p0[1] + h * p3[1],
        p0[1],
        g,
        h,
        1.0,
    );
    let (wx, wy) = (x1 - x0, y1 - y0);
    if wx.abs() < 1e-12 || wy.abs() < 1e-12 {
        return None;
    }
    let to_unit = Matrix3::new(
        1.0 / wx,
        0.0,
        -x0 / wx,
        0.0,
        1.0 / wy,
        -y0 / wy,
        0.0,
        0.0,
        1.0,
    );
    let hm = m * to_unit;
    let s = hm[(2, 2)];
    (s.abs() > 1e-12 && hm.iter().all(|v| v.is_finite())).then(|| hm / s)
}

/// Homography from exactly four correspondences `dst ∝ H src` (8×8 solve, h33 = 1): the
/// reference [`rect_homography`] is tested against.
#[cfg(test)]
pub(super) fn homography4(src: &[[f64; 2]; 4], dst: &[[f64; 2]; 4]) -> Option<Matrix3<f64>> {
    let mut a = nalgebra::SMatrix::<f64, 8, 8>::zeros();
    let mut b = nalgebra::SVector::<f64, 8>::zeros();
    for k in 0..4 {
        let (x, y) = (src[k][0], src[k][1]);
        let (u, v) = (dst[k][0], dst[k][1]);
        let r = 2 * k;
        a.row_mut(r)
            .copy_from_slice(&[x, y, 1.0, 0.0, 0.0, 0.0, -u * x, -u * y]);
        a.row_mut(r + 1)
            .copy_from_slice(&[0.0, 0.0, 0.0, x, y, 1.0, -v * x, -v * y]);
        b[r] = u;
        b[r + 1] = v;
    }
    let h = a.lu().solve(&b)?;
    Some(Matrix3::new(
        h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], 1.0,
    ))
}

/// How well a homography explains the mask: the image length (pixels) of the projected model
/// lines that lies on line pixels, minus half the length that does not. Pieces thinner than a
/// pixel in the image (too far to be seen), pieces outside the image and pieces behind the camera
/// (homogeneous scale of the other sign than `front`, the sign of a point known to be in view) do
/// not count. The model is projected through the lens `kappa` of `lens`. With `flood_check`, a
/// piece whose line pixels continue on both sides of it (three line widths and 4 px away) counts
/// neither way: railings, bleachers and nets are line pixels everywhere, and a wrong placement
/// that lays the far court over them would otherwise score there.
pub(super) fn score(
    h: &Matrix3<f64>,
    samples: &[(LineId, CourtPoint)],
    mask: &Mask,
    front: f64,
    lens: Lens,
    kappa: f64,
    flood_check: bool,
) -> Option<f64> {
    let (w, hh) = (f64::from(mask.width), f64::from(mask.height));
    // The image of a 5 cm step across a line, added to a point's: H (x, y + 0.05, 1) etc.
    let (step_x, step_y) = (h.column(0) * 0.05, h.column(1) * 0.05);
    let mut s = 0.0;
    let mut prev: Option<(LineId, f64, f64)> = None;
    for (id, p) in samples {
        let q = h * Vector3::new(p.x, p.y, 1.0);
        if q.z * front <= 0.0 {
            prev = None;
            continue;
        }
        let Some([u, v]) = lens.try_distort(kappa, [q.x / q.z, q.y / q.z]) else {
            prev = None;
            continue;
        };
        let same_line = matches!(prev, Some((pid, _, _)) if pid == *id);
        let (pu, pv) = prev.map_or((u, v), |(_, pu, pv)| (pu, pv));
        prev = Some((*id, u, v));
        if !same_line || u < 0.0 || v < 0.0 || u > w - 1.0 || v > hh - 1.0 {
            continue;
        }
        // Only the piece of the segment inside the image counts (the previous sample may lie
        // far outside it, where the projection runs off towards the horizon).
        let mut inside = 1.0f64;
        for (c, pc, hi) in [(u, pu, w - 1.0), (v, pv, hh - 1.0)] {
            if pc < 0.0 {
                inside = inside.min(c / (c - pc));
            } else if pc > hi {
                inside = inside.min((hi - c) / (pc - c));
            }
        }
        let seg2 = ((u - pu) * (u - pu) + (v - pv) * (v - pv)) * inside * inside;
        if seg2 <= 0.0 {
            continue;
        }
        // Apparent width of a 5 cm line here: skip pieces too thin to be in any mask.
        let qa = q + if id.along_x() { step_y } else { step_x };
        let [au, av] = lens.distort(kappa, [qa.x / qa.z, qa.y / qa.z]);
        let (du, dv) = (au - u, av - v);
        if du * du + dv * dv < 1.0 {
            continue;
        }
        let seg = seg2.sqrt();
        // u, v ≥ 0 here: adding ½ and truncating rounds them.
        if mask.get((u + 0.5) as i64, (v + 0.5) as i64) != 0 {
            // Line pixels on both sides of the line as well: a flooded patch (railings,
            // bleachers, a net) that any line through it would hit is no evidence either way.
            if flood_check {
                let full = seg / inside;
                let n = [-(v - pv) / full, (u - pu) / full];
                let off = 3.0 * (du * du + dv * dv).sqrt() + 4.0;
                let on = |k: f64| {
                    mask.get(
                        (u + k * off * n[0]).round() as i64,
                        (v + k * off * n[1]).round() as i64,
                    ) != 0
                };
                if on(1.0) && on(-1.0) {
                    continue;
                }
            }
            s += seg;
        } else {
            s -= 0.5 * seg;
        }
    }
    Some(s)
}

/// The placement score of a homography against a mask (as used to rank hypotheses; the mask
/// is dilated as in the fit).
pub fn placement_score(h: &Homography, mask: &Mask) -> Option<f64> {
    let dil = mask.dilate(1 + (f64::from(mask.width) / 1000.0) as usize);
    let m = h.matrix();
    let front = front_sign(&m, mask.width, mask.height)?;
    let lens = Lens::centred(mask.width, mask.height);
    score(
        &m,
        &model_samples(&Court::default(), 0.25),
        &dil,
        front,
        lens,
        0.0,
        true,
    )
}

/// Sign of the homogeneous scale of court points in front of the camera, from the ground point
/// seen at the bottom centre of the image.
pub(super) fn front_sign(h: &Matrix3<f64>, width: u32, height: u32) -> Option<f64> {
    let g = h.try_inverse()? * Vector3::new(f64::from(width) / 2.0, f64::from(height) - 1.0, 1.0);
    (g.z.abs() > 1e-15).then(|| g.z.signum())
}

/// Hypotheses rescored with the flood check after the fine scoring.
pub(super) const FLOOD_RESCORE: usize = 64;

/// Hypotheses kept from the coarse scoring for the fine one.
pub(super) const KEEP: usize = 1500;

/// A few thousand points pin a fit's parameters: `pts` thinned evenly, every k-th kept, k the
/// number of whole 6,000s in their count (at least 1).
pub(super) fn thinned(pts: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let stride = (pts.len() / 6000).max(1);
    pts.iter().copied().step_by(stride).collect()
}

/// The camera's k1 for distortion `kappa` of `lens` at focal length `focal_px`: κ is on radii
/// over the half-diagonal, k1 on normalised coordinates.
pub(super) fn k1_of_kappa(kappa: f64, focal_px: f64, lens: Lens) -> f64 {
    kappa * (focal_px / lens.radius_px).powi(2)
}

/// The distortion κ of `lens` that a camera's `k1` at focal length `focal_px` is (the inverse
/// of [`k1_of_kappa`]).
pub(super) fn kappa_of_k1(k1: f64, focal_px: f64, lens: Lens) -> f64 {
    k1 / (focal_px / lens.radius_px).powi(2)
}

/// Fit the court to the analysis's lines (found on points straightened by `kappa0` of `lens`)
/// and the raw centre points `all_pts`.
pub(super) fn fit_court(
    a: &mut Analysis,
    img: &RgbImage,
    all_pts: &[[f64; 2]],
    lens: Lens,
    kappa0: f64,
) -> Result<Calibration, CalibrationError> {
    let fam: [Vec<usize>; 2] = [0u8, 1].map(|f| {
        (0..a.lines.len())
            .filter(|&i| a.families[i] == Some(f))
            .collect()
    });
    let found = fam[0].len() + fam[1].len();
    if fam[0].len() < 2 || fam[1].len() < 2 {
        return Err(CalibrationError::TooFewLines { found });
    }
    let (w, h) = (f64::from(a.mask.width), f64::from(a.mask.height));
    let centre = [w / 2.0, h / 2.0];
    let cap = |v: Vec<usize>| -> Vec<usize> {
        let mut v = v;
        v.sort_by_key(|&x| std::cmp::Reverse(a.lines[x].support));
        v.truncate(5);
        v
    };
    let sorted = [
        sorted_family(&a.lines, &cap(fam[0].clone()), centre),
        sorted_family(&a.lines, &cap(fam[1].clone()), centre),
    ];
    let mut court = Court::default();
    let dil = a.mask.dilate(1 + (w / 1000.0) as usize);
    let best = hypotheses(a, &sorted, &court, &dil, lens, kappa0);
    let fine = model_samples(&court, 0.25);
    let cands = rank_placements(best, a, &fine, &dil, lens, kappa0);
    let Some(&(top_score, _)) = cands.first() else {
        return Err(CalibrationError::NoFit(
            "no placement gives a real camera above the court".into(),
        ));
    };
    if top_score <= 0.0 {
        return Err(CalibrationError::NoFit(format!(
            "best score {top_score:.0}"
        )));
    }
    // Refine on centre points, then measure the baseline width and refine again.
    let raw = thinned(all_pts);
    let pts: Vec<[f64; 2]> = if kappa0 == 0.0 {
        raw.clone()
    } else {
        raw.iter()
            .filter_map(|&p| lens.try_undistort(kappa0, p))
            .collect()
    };
    let mut hm = cands[0].1;
    let mut rms = 0.0;
    let mut used = 0;
    let (width, height) = (a.mask.width, a.mask.height);
    // The net tape's points are set aside, first loosely (the hypothesis is rough), then
    // closely with the first round's fit.
    let straight = pts;
    let mut pts = off_net_tape(&straight, &hm, &court, width, height, 8.0);
    for round in 0..2 {
        if round == 1 {
            pts = off_net_tape(&straight, &hm, &court, width, height, 4.0);
        }
        for tol in [6.0, 3.0, 2.0] {
            let (hn, r, u, _) = refine(&hm, &pts, &court, tol);
            hm = hn;
            rms = r;
            used = u;
        }
        if round == 0 {
            if let Some(wb) = measure_baseline_width(&hm, &a.mask, lens, kappa0) {
                court.baseline_width_m = wb;
            }
        }
    }
    if !rms.is_finite() {
        return Err(CalibrationError::NoFit(format!(
            "the fit rests on {used} court lines, need 4 (two in each direction)"
        )));
    }
    // Lens distortion, when bending the points straight explains them better.
    // The raw points off the net tape (judged on their straightened positions).
    let raw: Vec<[f64; 2]> = {
        let tape = net_tape_px(&hm, width, height);
        let ground = image_lines(&(hm / hm[(2, 2)]), &all_model_lines(&court));
        raw.into_iter()
            .filter(|&p| {
                lens.try_undistort(kappa0, p)
                    .is_none_or(|q| !on_tape(&tape, &ground, q, 4.0))
            })
            .collect()
    };
    let kappa = fitted_lens(&mut hm, &mut rms, &mut used, &raw, &court, lens, kappa0);
    let mut camera = camera_in_front(hm, a.mask.width, a.mask.height)?;
    // The last word goes to the camera: its 7 parameters fitted to the (undistorted) points.
    let up: Vec<[f64; 2]> = raw
        .iter()
        .filter_map(|&p| lens.try_undistort(kappa, p))
        .collect();
    let mut assigned = None;
    for tol in [6.0, 3.0, 2.0] {
        if let Some((c, r, a)) = refine_camera(&camera, &up, &court, tol) {
            camera = c;
            rms = r;
            assigned = Some(a);
        }
    }
    // The paint's own centres have the last word where the camera's lines find them.
    if let Some(fit) = refine_on_paint(img, &camera, &court, lens, kappa) {
        camera = fit.camera;
        rms = fit.rms_px;
        assigned = Some(fit.centres);
        court.baseline_width_m = fit.baseline_width_m;
    }
    // How sure the last fit is, once, on the points it was fitted to.
    let covariance = assigned.and_then(|a| camera_covariance(&camera, &a, &court));
    let hm = camera.image_from_court().matrix();
    camera.k1 = k1_of_kappa(kappa, camera.focal_px, lens);
    name_lines(a, &hm, &court);
    let final_score = front_sign(&hm, a.mask.width, a.mask.height)
        .and_then(|front| score(&hm, &fine, &dil, front, lens, kappa, true))
        .unwrap_or(f64::NEG_INFINITY);
    Ok(Calibration {
        image_from_court: Homography::new(hm),
        camera,
        reprojection_rms_px: rms,
        lines_used: used,
        baseline_width_m: court.baseline_width_m,
        score: final_score,
        covariance,
    })
}

/// Every hypothesis (two lines of each family matched to two court lines of each orientation)
/// scored coarsely on the dilated mask: the best [`KEEP`], best first.
fn hypotheses(
    a: &Analysis,
    sorted: &[Vec<usize>; 2],
    court: &Court,
    dil: &Mask,
    lens: Lens,
    kappa0: f64,
) -> Vec<(f64, Matrix3<f64>)> {
    let coarse = model_samples(court, 3.0);
    let (xs, ys) = model_lines(court);
    let mut best: Vec<(f64, Matrix3<f64>)> = Vec::new();
    let pairs = |n: usize| -> Vec<(usize, usize)> {
        (0..n)
            .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
            .collect()
    };
    for swap in [false, true] {
        // fa ↔ lines of constant x, fb ↔ lines of constant y.
        let (fa, fb) = if swap {
            (&sorted[1], &sorted[0])
        } else {
            (&sorted[0], &sorted[1])
        };
        // One orientation per family is enough: the court's symmetries (180° rotation, mirror
        // y → −y) map the reversed orders onto these, and both are resolved after the fit.
        for &(i, j) in &pairs(fa.len()) {
            let li = [a.lines[fa[i]].homogeneous(), a.lines[fa[j]].homogeneous()];
            for &(k, l) in &pairs(fb.len()) {
                let lk = [a.lines[fb[k]].homogeneous(), a.lines[fb[l]].homogeneous()];
                let Some(dst) = corners(li, lk) else {
                    continue;
                };
                for &(p, q) in &pairs(xs.len()) {
                    for &(r, s) in &pairs(ys.len()) {
                        let src = [
                            [xs[p].value, ys[r].value],
                            [xs[p].value, ys[s].value],
                            [xs[q].value, ys[r].value],
                            [xs[q].value, ys[s].value],
                        ];
                        let Some(hm) = rect_homography(
                            xs[p].value,
                            xs[q].value,
                            ys[r].value,
                            ys[s].value,
                            &dst,
                        ) else {
                            continue;
                        };
                        // The correspondences are in view: their scale sign is "front".
                        let front = (hm * Vector3::new(src[0][0], src[0][1], 1.0)).z.signum();
                        if let Some(sc) = score(&hm, &coarse, dil, front, lens, kappa0, false) {
                            best.push((sc, hm));
                            if best.len() > 4 * KEEP {
                                best.sort_by(|x, y| y.0.total_cmp(&x.0));
                                best.truncate(KEEP);
                            }
                        }
                    }
                }
            }
        }
    }
    best.sort_by(|x, y| y.0.total_cmp(&x.0));
    best.truncate(KEEP);
    best
}

/// The placements among `best` that give a real camera above the court (un-mirrored where the
/// mirror does), rescored finely, the best [`FLOOD_RESCORE`] of them again without the evidence
/// of flooded patches: best first.
fn rank_placements(
    best: Vec<(f64, Matrix3<f64>)>,
    a: &Analysis,
    fine: &[(LineId, CourtPoint)],
    dil: &Mask,
    lens: Lens,
    kappa0: f64,
) -> Vec<(f64, Matrix3<f64>)> {
    let w = f64::from(a.mask.width);
    // The court is mirror-symmetric (y → −y): a mirrored placement scores the same but implies a
    // camera below the ground. Keep plausible placements, un-mirroring them, and rescore finely.
    let mirror = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0);
    let plausible = |hm: &Matrix3<f64>| {
        camera_from_homography(hm, a.mask.width, a.mask.height)
            .is_some_and(|c| c.focal_px > 0.2 * w && c.focal_px < 20.0 * w && c.position_m[2] > 0.2)
    };
    let mut cands: Vec<(f64, Matrix3<f64>)> = best
        .into_iter()
        .filter_map(|(_, hm)| {
            let hm = if plausible(&hm) {
                hm
            } else if plausible(&(hm * mirror)) {
                hm * mirror
            } else {
                return None;
            };
            let front = front_sign(&hm, a.mask.width, a.mask.height)?;
            score(&hm, fine, dil, front, lens, kappa0, false).map(|s| (s, hm))
        })
        .collect();
    // The best of them rescored without the evidence of flooded patches (see [`score`]).
    cands.sort_by(|x, y| y.0.total_cmp(&x.0));
    cands.truncate(FLOOD_RESCORE);
    for c in &mut cands {
        c.0 = front_sign(&c.1, a.mask.width, a.mask.height)
            .and_then(|front| score(&c.1, fine, dil, front, lens, kappa0, true))
            .unwrap_or(f64::NEG_INFINITY);
    }
    cands.sort_by(|x, y| y.0.total_cmp(&x.0));
    cands
}

/// The camera `hm` implies, in the court frame where the camera stands at x ≥ 0 (the court's
/// 180° symmetry and its mirror resolved).
fn camera_in_front(
    mut hm: Matrix3<f64>,
    width: u32,
    height: u32,
) -> Result<Camera, CalibrationError> {
    let mirror = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0);
    // The camera stands at x ≥ 0: rotate the court frame by 180° when it does not.
    if camera_from_homography(&hm, width, height).is_none() {
        hm *= mirror;
    }
    let mut camera = camera_from_homography(&hm, width, height)
        .ok_or_else(|| CalibrationError::NoFit("the homography gives no real camera".into()))?;
    if camera.position_m[0] < 0.0 {
        hm *= Matrix3::new(-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0);
        camera = camera_from_homography(&hm, width, height)
            .ok_or_else(|| CalibrationError::NoFit("the homography gives no real camera".into()))?;
    }
    Ok(camera)
}

/// Name the detected lines after the model lines they lie on (within 4 px at both ends).
fn name_lines(a: &mut Analysis, hm: &Matrix3<f64>, court: &Court) {
    let models = all_model_lines(court);
    let image = image_lines(hm, &models);
    for (i, l) in a.lines.iter().enumerate() {
        let mut best_id = None;
        let mut best_d = 4.0;
        for (m, &il) in models.iter().zip(&image) {
            let d = dist_line(il, l.p0).abs().max(dist_line(il, l.p1).abs());
            if d < best_d {
                best_d = d;
                best_id = Some(m.id);
            }
        }
        a.court_lines[i] = best_id;
    }
}
