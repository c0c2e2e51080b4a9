//! Camera calibration from the court lines in one image.
//!
//! The default route fits the court model to the detected lines (Farin et al. 2004): the lines
//! are split into two families by vanishing-point consensus; every choice of two lines of each
//! family matched to two court lines of each orientation (in order, either direction) gives a
//! homography, scored by how many projected model-line samples land on line pixels; the best is
//! refined by Gauss–Newton on the distances of every line centre point to its model line, the
//! baseline width is measured and the fit repeated, and the camera (focal length, pose, position)
//! is recovered from the homography. The court's 180° symmetry is resolved by the convention
//! that the camera stands at x ≥ 0.
//!
//! The paper's route (vanishing points → levelled horizon → eqs 3–8) is computed from the same
//! identified lines and reported beside it.

use super::lens::{golden_section, plumb_line_kappa, search_kappa, Lens};
use super::paper::{
    angles_from_vanishing_points, paper_from_pixel, position_from_lines, LineSlope, PaperParams,
};
use super::{Camera, Homography};
use crate::court::{
    Court, CourtPoint, LineId, HALF_LENGTH_M, HALF_WIDTH_DOUBLES_M, HALF_WIDTH_SINGLES_M,
    NET_HEIGHT_CENTRE_M, NET_HEIGHT_POST_M, NET_POST_Y_M, SERVICE_LINE_X_M,
};
use crate::vision::lines::{centre_points, detect_lines_in_points, DetectedLine, LineOptions};
use crate::vision::mask::{surface_texture, white_line_mask, Mask, WhiteMaskOptions};
use image::RgbImage;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why no court was found.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CalibrationError {
    /// Not enough lines in one of the two families.
    #[error("found {found} court lines, need 4 (two in each direction)")]
    TooFewLines {
        /// Lines found in the two families together.
        found: usize,
    },
    /// No model placement explained the lines.
    #[error("no placement of the court model matches the lines ({0})")]
    NoFit(String),
}

/// Knobs of [`analyze`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(default)]
pub struct CalibrationOptions {
    /// White-line mask.
    pub mask: WhiteMaskOptions,
    /// Line detection.
    pub lines: LineOptions,
}

/// The paper's route, from the identified lines.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PaperRoute {
    /// The six parameters.
    pub params: PaperParams,
    /// Roll that levelled the horizon, degrees (the paper rotates the image by this).
    pub levelling_deg: f64,
}

/// A fitted calibration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// Ground homography, `[u, v, 1] ∝ H [x, y, 1]`.
    pub image_from_court: Homography,
    /// The recovered camera.
    pub camera: Camera,
    /// RMS distance of the line centre points to their model lines, pixels.
    pub reprojection_rms_px: f64,
    /// Court lines that had points in the final fit.
    pub lines_used: usize,
    /// Baseline width measured in the image, metres.
    pub baseline_width_m: f64,
    /// Placement score of the final fit: image length of the projected model lines (through
    /// the lens) on line pixels minus half the length off them, pixels.
    pub score: f64,
}

/// Everything the analysis found, for output and overlays (also when no court was found).
#[derive(Debug, Clone)]
pub struct Analysis {
    /// The white-line mask.
    pub mask: Mask,
    /// Detected lines.
    pub lines: Vec<DetectedLine>,
    /// Family (0 or 1) of each detected line, or None.
    pub families: Vec<Option<u8>>,
    /// Which court line each detected line is, once fitted.
    pub court_lines: Vec<Option<LineId>>,
    /// Vanishing point of each family, pixels (None for a family at infinity or missing).
    pub vanishing_points: [Option<[f64; 2]>; 2],
    /// The paper's route, when it could be computed.
    pub paper: Option<PaperRoute>,
    /// The calibration, or why there is none.
    pub calibration: Result<Calibration, CalibrationError>,
}

/// The four intersections of two lines of one family with two of the other, in the order
/// (a0∩b0, a0∩b1, a1∩b0, a1∩b1).
fn corners(a: [[f64; 3]; 2], b: [[f64; 3]; 2]) -> Option<[[f64; 2]; 4]> {
    Some([
        intersect(a[0], b[0])?,
        intersect(a[0], b[1])?,
        intersect(a[1], b[0])?,
        intersect(a[1], b[1])?,
    ])
}

/// Homogeneous cross product.
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Angle (radians) between a line's direction and the direction from its midpoint to `vp`.
fn vp_angle(l: &DetectedLine, vp: [f64; 3]) -> f64 {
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

/// A model line: constant x (`along_y` true) or constant y, at `value` metres (its centre).
#[derive(Clone, Copy, Debug)]
struct ModelLine {
    id: LineId,
    const_x: bool,
    value: f64,
}

impl ModelLine {
    /// The line in court coordinates, homogeneous: `x = value` or `y = value`.
    fn court_line(&self) -> Vector3<f64> {
        if self.const_x {
            Vector3::new(1.0, 0.0, -self.value)
        } else {
            Vector3::new(0.0, 1.0, -self.value)
        }
    }
}

/// Every model line, the constant-x ones first.
fn all_model_lines(court: &Court) -> Vec<ModelLine> {
    let (xs, ys) = model_lines(court);
    xs.into_iter().chain(ys).collect()
}

fn model_lines(court: &Court) -> (Vec<ModelLine>, Vec<ModelLine>) {
    let wb = court.baseline_width_m;
    let w = court.line_width_m;
    let xs = vec![
        ModelLine {
            id: LineId::FarBaseline,
            const_x: true,
            value: -HALF_LENGTH_M + wb / 2.0,
        },
        ModelLine {
            id: LineId::FarServiceLine,
            const_x: true,
            value: -SERVICE_LINE_X_M + w / 2.0,
        },
        ModelLine {
            id: LineId::NearServiceLine,
            const_x: true,
            value: SERVICE_LINE_X_M - w / 2.0,
        },
        ModelLine {
            id: LineId::NearBaseline,
            const_x: true,
            value: HALF_LENGTH_M - wb / 2.0,
        },
    ];
    let ys = vec![
        ModelLine {
            id: LineId::LeftDoublesSideline,
            const_x: false,
            value: -HALF_WIDTH_DOUBLES_M + w / 2.0,
        },
        ModelLine {
            id: LineId::LeftSinglesSideline,
            const_x: false,
            value: -HALF_WIDTH_SINGLES_M + w / 2.0,
        },
        ModelLine {
            id: LineId::CentreServiceLine,
            const_x: false,
            value: 0.0,
        },
        ModelLine {
            id: LineId::RightSinglesSideline,
            const_x: false,
            value: HALF_WIDTH_SINGLES_M - w / 2.0,
        },
        ModelLine {
            id: LineId::RightDoublesSideline,
            const_x: false,
            value: HALF_WIDTH_DOUBLES_M - w / 2.0,
        },
    ];
    (xs, ys)
}

/// Homography taking the court rectangle `[x0, x1] × [y0, y1]` to the image quadrilateral `dst`
/// (corners in the order `(x0, y0), (x0, y1), (x1, y0), (x1, y1)`), h33 = 1: the closed form of
/// Heckbert's square-to-quadrilateral map after scaling the rectangle to the unit square, the
/// same homography as [`homography4`] at a fraction of its cost (the fit tries thousands).
fn rect_homography(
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
fn homography4(src: &[[f64; 2]; 4], dst: &[[f64; 2]; 4]) -> Option<Matrix3<f64>> {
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

fn intersect(a: [f64; 3], b: [f64; 3]) -> Option<[f64; 2]> {
    let p = cross(a, b);
    (p[2].abs() > 1e-12).then(|| [p[0] / p[2], p[1] / p[2]])
}

/// Samples along every model line (centre lines of the painted rectangles), metres.
fn model_samples(court: &Court, step_m: f64) -> Vec<(LineId, CourtPoint)> {
    let mut out = Vec::new();
    for l in court.lines() {
        if matches!(l.id, LineId::NearCentreMark | LineId::FarCentreMark) {
            continue;
        }
        let (a, b) = l.centre_segment();
        let n = ((a.distance(b) / step_m).ceil() as usize).max(2);
        for k in 0..=n {
            let t = k as f64 / n as f64;
            out.push((
                l.id,
                CourtPoint::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)),
            ));
        }
    }
    out
}

/// How well a homography explains the mask: the image length (pixels) of the projected model
/// lines that lies on line pixels, minus half the length that does not. Pieces thinner than a
/// pixel in the image (too far to be seen), pieces outside the image and pieces behind the camera
/// (homogeneous scale of the other sign than `front`, the sign of a point known to be in view) do
/// not count. The model is projected through the lens `kappa` of `lens`. With `flood_check`, a
/// piece whose line pixels continue on both sides of it (three line widths and 4 px away) counts
/// neither way: railings, bleachers and nets are line pixels everywhere, and a wrong placement
/// that lays the far court over them would otherwise score there.
fn score(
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
fn front_sign(h: &Matrix3<f64>, width: u32, height: u32) -> Option<f64> {
    let g = h.try_inverse()? * Vector3::new(f64::from(width) / 2.0, f64::from(height) - 1.0, 1.0);
    (g.z.abs() > 1e-15).then(|| g.z.signum())
}

/// Sort key of a line across its family: where it crosses the probe through the image centre
/// perpendicular to the family's mean direction.
fn probe_key(l: &DetectedLine, probe: [f64; 3], probe_dir: [f64; 2], centre: [f64; 2]) -> f64 {
    match intersect(l.homogeneous(), probe) {
        Some(p) => (p[0] - centre[0]) * probe_dir[0] + (p[1] - centre[1]) * probe_dir[1],
        None => 0.0,
    }
}

fn sorted_family(lines: &[DetectedLine], members: &[usize], centre: [f64; 2]) -> Vec<usize> {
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

/// Run the whole analysis on an image.
pub fn analyze(img: &RgbImage, opts: &CalibrationOptions) -> Analysis {
    let mask = white_line_mask(img, &opts.mask);
    // On a speckled pale surface the contrast test passes on the speckle itself: the mask floods
    // (a painted court's covers a few per cent of the image, up to ~19 % with adjacent courts in
    // view) and the lines drown, or the fit even places the court in the noise. There the contrast
    // asked of a line pixel is first raised above the surface's own speckle (twice its 75th
    // percentile); if no court is found that way, the options as given are tried.
    let flooded = mask.count() as f64 > FLOODED * mask.data.len() as f64;
    if flooded {
        let (median, p75) = surface_texture(img, &opts.mask);
        let contrast = 2.0 * f32::from(p75) / 255.0;
        if median >= TEXTURED && contrast > opts.mask.contrast_min {
            let mut raised = *opts;
            raised.mask.contrast_min = contrast;
            raised.mask.ridge_contrast_min = raised.mask.ridge_contrast_min.max(contrast);
            let a = analyze_mask(white_line_mask(img, &raised.mask), &raised);
            if a.calibration.is_ok() {
                return a;
            }
        }
    }
    analyze_mask(mask, opts)
}

/// The plumb-line κ times these are tried (see [`analyze_mask`]).
const PLUMB_FACTORS: [f64; 3] = [1.0, 1.25, 1.5];

/// Share of the image in the line mask above which it counts as flooded.
const FLOODED: f64 = 0.2;

/// Median |ΔV| (V's bytes, see [`surface_texture`]) from which a surface counts as speckled.
const TEXTURED: u8 = 8;

/// [`analyze`] on a white-line mask already made with `opts.mask`.
fn analyze_mask(mask: Mask, opts: &CalibrationOptions) -> Analysis {
    // The centre points feed both the line detector and the refinement: compute them once.
    let (w, h) = (f64::from(mask.width), f64::from(mask.height));
    let max_run = ((opts.lines.max_run_frac * w).ceil() as usize).max(3);
    let pts = centre_points(&mask, max_run);
    let lines = detect_lines_in_points(&pts, w, h, &opts.lines);
    let lens = Lens::centred(mask.width, mask.height);
    // A lens that bends the lines (plumb-line test): find them again on points straightened by
    // that κ and fit the court there as well; the placement that explains most of the mask
    // wins. The plumb-line κ runs short of the court fit's on real lenses (measured: real 07's
    // −0.079 against −0.10 to −0.11 from its keypoints), so stronger ones are tried too.
    if let Some(kappa0) = plumb_line_kappa(&lines, &pts, lens) {
        let mut best = analyze_lines(mask.clone(), lines, &pts, lens, 0.0);
        for factor in PLUMB_FACTORS {
            let kappa = kappa0 * factor;
            let straight: Vec<[f64; 2]> = pts
                .iter()
                .filter_map(|&p| lens.try_undistort(kappa, p))
                .collect();
            let bent_lines = detect_lines_in_points(&straight, w, h, &opts.lines);
            let bent = analyze_lines(mask.clone(), bent_lines, &pts, lens, kappa);
            let better = match (&bent.calibration, &best.calibration) {
                (Ok(b), Ok(p)) => b.score > p.score,
                (Ok(_), Err(_)) => true,
                _ => false,
            };
            if better {
                best = bent;
            }
        }
        return best;
    }
    analyze_lines(mask, lines, &pts, lens, 0.0)
}

/// The analysis from lines found on the centre points `pts` straightened by distortion `kappa`
/// of `lens` (0: as they are); the lines are reported in image pixels.
fn analyze_lines(
    mask: Mask,
    lines: Vec<DetectedLine>,
    pts: &[[f64; 2]],
    lens: Lens,
    kappa: f64,
) -> Analysis {
    let (families, vps) = line_families(&lines);
    let vanishing_points =
        vps.map(|v| v.and_then(|p| (p[2].abs() > 1e-12).then(|| [p[0] / p[2], p[1] / p[2]])));
    let mut a = Analysis {
        court_lines: vec![None; lines.len()],
        mask,
        lines,
        families,
        vanishing_points,
        paper: None,
        calibration: Err(CalibrationError::TooFewLines { found: 0 }),
    };
    a.calibration = fit_court(&mut a, pts, lens, kappa);
    if let Ok(cal) = &a.calibration {
        a.paper = paper_route(&a, cal);
    }
    if kappa != 0.0 {
        for l in &mut a.lines {
            let (p0, p1) = (lens.distort(kappa, l.p0), lens.distort(kappa, l.p1));
            let len = (p1[0] - p0[0]).hypot(p1[1] - p0[1]).max(1e-12);
            l.normal = [-(p1[1] - p0[1]) / len, (p1[0] - p0[0]) / len];
            l.offset = l.normal[0] * p0[0] + l.normal[1] * p0[1];
            l.p0 = p0;
            l.p1 = p1;
        }
    }
    a
}

/// The image of the net's top tape under the ground homography `h` (through the camera it
/// implies, no lens distortion): two segments, post to centre to post (1.07 m high at the posts,
/// 0.914 m at the centre); none when `h` gives no camera or the tape is behind it.
fn net_tape_px(h: &Matrix3<f64>, width: u32, height: u32) -> Vec<[[f64; 2]; 2]> {
    let mirror = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0);
    // The tape is symmetric under the court's mirror: either camera sees it the same.
    let Some(cam) = camera_from_homography(h, width, height)
        .or_else(|| camera_from_homography(&(h * mirror), width, height))
    else {
        return Vec::new();
    };
    let at = |y: f64, z: f64| cam.project([0.0, y, z]).map(|p| [p.u, p.v]);
    let (Some(a), Some(c), Some(b)) = (
        at(-NET_POST_Y_M, NET_HEIGHT_POST_M),
        at(0.0, NET_HEIGHT_CENTRE_M),
        at(NET_POST_Y_M, NET_HEIGHT_POST_M),
    ) else {
        return Vec::new();
    };
    vec![[a, c], [c, b]]
}

/// Distance from a point to a segment, pixels.
fn segment_distance(s: [[f64; 2]; 2], p: [f64; 2]) -> f64 {
    let (d, q) = (
        [s[1][0] - s[0][0], s[1][1] - s[0][1]],
        [p[0] - s[0][0], p[1] - s[0][1]],
    );
    let len2 = d[0] * d[0] + d[1] * d[1];
    let t = if len2 > 0.0 {
        ((q[0] * d[0] + q[1] * d[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (q[0] - t * d[0]).hypot(q[1] - t * d[1])
}

/// The centre points not on the image of the net's top tape under `h` (see [`on_tape`]): seen
/// from behind a baseline the tape is a long white line just below the far service line and
/// baseline, and pulls the fit when its points are taken for theirs.
fn off_net_tape(
    pts: &[[f64; 2]],
    h: &Matrix3<f64>,
    court: &Court,
    width: u32,
    height: u32,
    band_px: f64,
) -> Vec<[f64; 2]> {
    let tape = net_tape_px(h, width, height);
    let ground = image_lines(&(h / h[(2, 2)]), &all_model_lines(court));
    pts.iter()
        .copied()
        .filter(|&p| !on_tape(&tape, &ground, p, band_px))
        .collect()
}

/// Whether `p` lies within `band_px` of the net tape's image and nearer it than every court
/// line's (a court line the tape crosses or runs beside keeps its own points).
fn on_tape(tape: &[[[f64; 2]; 2]], ground: &[[f64; 3]], p: [f64; 2], band_px: f64) -> bool {
    let d = tape
        .iter()
        .map(|s| segment_distance(*s, p))
        .fold(f64::INFINITY, f64::min);
    d <= band_px && ground.iter().all(|&l| dist_line(l, p).abs() > d)
}

/// Hypotheses rescored with the flood check after the fine scoring.
const FLOOD_RESCORE: usize = 64;

/// Hypotheses kept from the coarse scoring for the fine one.
const KEEP: usize = 1500;

/// Fit the court to the analysis's lines (found on points straightened by `kappa0` of `lens`)
/// and the raw centre points `all_pts`.
fn fit_court(
    a: &mut Analysis,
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
    let coarse = model_samples(&court, 3.0);
    let (xs, ys) = model_lines(&court);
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
                        if let Some(sc) = score(&hm, &coarse, &dil, front, lens, kappa0, false) {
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
    // The court is mirror-symmetric (y → −y): a mirrored placement scores the same but implies a
    // camera below the ground. Keep plausible placements, un-mirroring them, and rescore finely.
    let mirror = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0);
    let plausible = |hm: &Matrix3<f64>| {
        camera_from_homography(hm, a.mask.width, a.mask.height)
            .is_some_and(|c| c.focal_px > 0.2 * w && c.focal_px < 20.0 * w && c.position_m[2] > 0.2)
    };
    let fine = model_samples(&court, 0.25);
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
            score(&hm, &fine, &dil, front, lens, kappa0, false).map(|s| (s, hm))
        })
        .collect();
    // The best of them rescored without the evidence of flooded patches (see [`score`]).
    cands.sort_by(|x, y| y.0.total_cmp(&x.0));
    cands.truncate(FLOOD_RESCORE);
    for c in &mut cands {
        c.0 = front_sign(&c.1, a.mask.width, a.mask.height)
            .and_then(|front| score(&c.1, &fine, &dil, front, lens, kappa0, true))
            .unwrap_or(f64::NEG_INFINITY);
    }
    cands.sort_by(|x, y| y.0.total_cmp(&x.0));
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
    // A few thousand points pin eight parameters; thin the rest for speed.
    let stride = (all_pts.len() / 6000).max(1);
    let raw: Vec<[f64; 2]> = all_pts.iter().copied().step_by(stride).collect();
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
    let kappa = match estimate_distortion(&hm, &raw, &court, lens, kappa0) {
        Some((kappa, h_u, r, u)) => {
            hm = h_u;
            rms = r;
            used = u;
            kappa
        }
        None => kappa0,
    };
    // The camera stands at x ≥ 0: rotate the court frame by 180° when it does not.
    if camera_from_homography(&hm, a.mask.width, a.mask.height).is_none() {
        hm *= mirror;
    }
    let mut camera = camera_from_homography(&hm, a.mask.width, a.mask.height)
        .ok_or_else(|| CalibrationError::NoFit("the homography gives no real camera".into()))?;
    if camera.position_m[0] < 0.0 {
        hm *= Matrix3::new(-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0);
        camera = camera_from_homography(&hm, a.mask.width, a.mask.height)
            .ok_or_else(|| CalibrationError::NoFit("the homography gives no real camera".into()))?;
    }
    // The last word goes to the camera: its 7 parameters fitted to the (undistorted) points.
    let up: Vec<[f64; 2]> = raw
        .iter()
        .filter_map(|&p| lens.try_undistort(kappa, p))
        .collect();
    for tol in [6.0, 3.0, 2.0] {
        if let Some((c, r)) = refine_camera(&camera, &up, &court, tol) {
            camera = c;
            rms = r;
        }
    }
    let hm = camera.image_from_court().matrix();
    // κ is on radii over the half-diagonal; the camera's k1 is on normalised coordinates.
    camera.k1 = kappa * (camera.focal_px / lens.radius_px).powi(2);
    // Name the detected lines after the model lines they lie on.
    let models = all_model_lines(&court);
    let image = image_lines(&hm, &models);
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
    })
}

/// How far from the straight fit's court lines a point may lie and still judge a distortion.
const NEAR_PX: f64 = 16.0;

/// The distortion κ (see [`Lens`]) that makes the centre points fit the court model best, with
/// the homography refitted on the undistorted points. `h0` is the fit to the points straightened
/// by `kappa0` (0: a straight fit). From a straight fit: probes at ±0.03 (no gain: None, keep
/// κ = 0), a grid over −0.35…0.15, then a golden section around the best; from a plumb-line
/// `kappa0`, the golden section around it. Each candidate is judged by the truncated squared
/// distance of every point near the court lines to its model line (points farther than 2 px
/// count 4 px²), so a κ cannot win by dropping points. None when no κ improves on `kappa0`
/// (by 2 % from a straight fit).
fn estimate_distortion(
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

/// Image lines of the model lines under `h` (lines map by H⁻ᵀ: one inverse for all of them),
/// normalised so that `l · (u, v, 1)` is a distance in pixels; zeros when `h` is singular.
fn image_lines(h: &Matrix3<f64>, models: &[ModelLine]) -> Vec<[f64; 3]> {
    let inv_t = h
        .try_inverse()
        .map(|i| i.transpose())
        .unwrap_or_else(Matrix3::zeros);
    models
        .iter()
        .map(|m| {
            let li = inv_t * m.court_line();
            let n = li.x.hypot(li.y).max(1e-300);
            [li.x / n, li.y / n, li.z / n]
        })
        .collect()
}

fn dist_line(l: [f64; 3], p: [f64; 2]) -> f64 {
    l[0] * p[0] + l[1] * p[1] + l[2]
}

/// The points within `tol` px of a projected model segment under `h0` (normalised), each with the
/// index of its nearest model line; None when `h0` is singular.
fn assign(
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
fn refine(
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
    let mut used_lines = vec![false; models.len()];
    for (k, _) in &assigned {
        used_lines[*k] = true;
    }
    let used = used_lines.iter().filter(|&&u| u).count();
    // A homography from lines needs two in each direction.
    let per_direction = |const_x: bool| {
        models
            .iter()
            .zip(&used_lines)
            .filter(|(m, &u)| u && m.const_x == const_x)
            .count()
    };
    if assigned.len() < 12 || per_direction(true) < 2 || per_direction(false) < 2 {
        return (h0, f64::INFINITY, used, 0);
    }
    let params =
        |m: &Matrix3<f64>| DVector::<f64>::from_iterator(8, (0..8).map(|i| m[(i / 3, i % 3)]));
    let unpack =
        |p: &DVector<f64>| Matrix3::new(p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], 1.0);
    let moments = line_moments(&assigned, models.len());
    let (p, cost) = fit_lines(
        params(&h0),
        unpack,
        |v| 1e-6 * v.abs().max(1e-6),
        &models,
        &moments,
    );
    let rms = (cost / assigned.len() as f64).sqrt();
    (unpack(&p), rms, used, assigned.len())
}

/// Per model line, the second moments `Σ (u, v, 1)(u, v, 1)ᵀ` of its assigned points.
fn line_moments(assigned: &[(usize, [f64; 2])], n_models: usize) -> Vec<Matrix3<f64>> {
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
fn fit_lines(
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
        // Jacobian of each image line in the parameters (numeric); the points' Jacobian rows
        // are (u, v, 1) times it.
        let mut dl = vec![DMatrix::<f64>::zeros(3, n); models.len()];
        for i in 0..n {
            let step = step_of(p[i]);
            let mut pp = p.clone();
            pp[i] += step;
            for (d, (a, b)) in dl.iter_mut().zip(lines_of(&unpack(&pp)).iter().zip(&ls)) {
                d.set_column(i, &((a - b) / step));
            }
        }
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

/// Least squares on the camera itself (position, pan, tilt, roll, focal length; the principal
/// point stays at the image centre): the same point-to-model-line distances as [`refine`] with
/// 7 parameters instead of the homography's 8, so the reported homography is one a real camera
/// makes. Returns the camera and the RMS distance, None with too few points.
fn refine_camera(cam: &Camera, pts: &[[f64; 2]], court: &Court, tol: f64) -> Option<(Camera, f64)> {
    let models = all_model_lines(court);
    let h0 = cam.image_from_court().matrix();
    let assigned = assign(&h0, pts, &models, tol)?;
    if assigned.len() < 12 {
        return None;
    }
    let moments = line_moments(&assigned, models.len());
    let camera_of = |p: &DVector<f64>| {
        let mut c = *cam;
        c.position_m = [p[0], p[1], p[2]];
        c.pan_deg = p[3];
        c.tilt_deg = p[4];
        c.roll_deg = p[5];
        c.focal_px = p[6];
        c
    };
    let p0 = DVector::<f64>::from_vec(vec![
        cam.position_m[0],
        cam.position_m[1],
        cam.position_m[2],
        cam.pan_deg,
        cam.tilt_deg,
        cam.roll_deg,
        cam.focal_px,
    ]);
    let (p, cost) = fit_lines(
        p0,
        |p| camera_of(p).image_from_court().matrix(),
        |v| 1e-7 * v.abs().max(1.0),
        &models,
        &moments,
    );
    Some((camera_of(&p), (cost / assigned.len() as f64).sqrt()))
}

/// Measure the painted width of the baselines in the mask, metres (None when not measurable).
/// (`h` maps to points straightened by `kappa` of `lens`.)
fn measure_baseline_width(h: &Matrix3<f64>, mask: &Mask, lens: Lens, kappa: f64) -> Option<f64> {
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

/// Recover a camera from a ground homography with the principal point at the image centre and
/// square pixels (Zhang's constraints on `K⁻¹ H`).
pub fn camera_from_homography(h: &Matrix3<f64>, width: u32, height: u32) -> Option<Camera> {
    let cx = (f64::from(width) - 1.0) / 2.0;
    let cy = (f64::from(height) - 1.0) / 2.0;
    let t = Matrix3::new(1.0, 0.0, -cx, 0.0, 1.0, -cy, 0.0, 0.0, 1.0);
    let m = t * h;
    let (h1, h2) = (m.column(0), m.column(1));
    // r1·r2 = 0 and |r1| = |r2| with K = diag(f, f, 1).
    let a1 = h1[0] * h2[0] + h1[1] * h2[1];
    let b1 = h1[2] * h2[2];
    let a2 = h1[0] * h1[0] + h1[1] * h1[1] - h2[0] * h2[0] - h2[1] * h2[1];
    let b2 = h1[2] * h1[2] - h2[2] * h2[2];
    // Least squares for s = 1/f²: a1 s + b1 = 0, a2 s + b2 = 0.
    let s = -(a1 * b1 + a2 * b2) / (a1 * a1 + a2 * a2).max(1e-300);
    if s.is_nan() || s <= 0.0 {
        return None;
    }
    let f = 1.0 / s.sqrt();
    let kinv = Matrix3::new(1.0 / f, 0.0, 0.0, 0.0, 1.0 / f, 0.0, 0.0, 0.0, 1.0);
    let b = kinv * m;
    let lam = 2.0 / (b.column(0).norm() + b.column(1).norm());
    let mut r1 = b.column(0) * lam;
    let mut r2 = b.column(1) * lam;
    let mut tv = b.column(2) * lam;
    // Choose the sign that puts the ground seen at the bottom centre of the image (ground in every
    // view of a court) in front of the camera; the camera must then be above the ground, which
    // rejects mirrored placements.
    let g = h.try_inverse()? * Vector3::new(cx, f64::from(height) - 1.0, 1.0);
    if g.z.abs() < 1e-12 {
        return None;
    }
    let (gx, gy) = (g.x / g.z, g.y / g.z);
    if r1[2] * gx + r2[2] * gy + tv[2] < 0.0 {
        r1 = -r1;
        r2 = -r2;
        tv = -tv;
    }
    let r3 = r1.cross(&r2);
    let svd = Matrix3::from_columns(&[r1, r2, r3]).svd(true, true);
    let r = svd.u? * svd.v_t?;
    let c = -(r.transpose() * Vector3::from(tv));
    if c.z <= 0.0 {
        return None;
    }
    // world_from_camera = Rᵀ; its columns are the camera axes.
    let w = r.transpose();
    let fwd = w.column(2);
    let right = w.column(0);
    let pan = fwd.y.atan2(fwd.x).to_degrees();
    let tilt = (-fwd.z).atan2(fwd.x.hypot(fwd.y)).to_degrees();
    let mut cam = Camera::new(width, height, [c.x, c.y, c.z], pan, tilt, f);
    // Roll: angle of the true right axis from the unrolled right axis about the forward axis.
    let r0 = cam.world_from_camera().column(0).into_owned();
    let d0 = cam.world_from_camera().column(1).into_owned();
    cam.roll_deg = (-(right.dot(&d0))).atan2(right.dot(&r0)).to_degrees();
    Some(cam)
}

/// The paper's route from the fitted lines: vanishing points of the sideline and baseline
/// families, levelled, then eqs 3–8.
fn paper_route(a: &Analysis, cal: &Calibration) -> Option<PaperRoute> {
    let hm = cal.image_from_court.matrix();
    let pp = cal.camera.principal_px;
    // Families by court line identity.
    let mut along_x = Vec::new();
    let mut along_y = Vec::new();
    for (i, id) in a.court_lines.iter().enumerate() {
        match id {
            Some(id) if id.along_x() => along_x.push(a.lines[i]),
            Some(_) => along_y.push(a.lines[i]),
            None => {}
        }
    }
    let vx = least_squares_vp(&along_x)?;
    let vy = least_squares_vp(&along_y)?;
    if vx[2].abs() < 1e-12 || vy[2].abs() < 1e-12 {
        return None;
    }
    let px = paper_from_pixel(
        pp,
        crate::camera::ImagePoint::new(vx[0] / vx[2], vx[1] / vx[2]),
    );
    let py = paper_from_pixel(
        pp,
        crate::camera::ImagePoint::new(vy[0] / vy[2], vy[1] / vy[2]),
    );
    // Level: rotate by minus the tilt of the line through the two vanishing points.
    let phi = (py[1] - px[1]).atan2(py[0] - px[0]);
    let phi = if phi > std::f64::consts::FRAC_PI_2 {
        phi - std::f64::consts::PI
    } else if phi < -std::f64::consts::FRAC_PI_2 {
        phi + std::f64::consts::PI
    } else {
        phi
    };
    let rot = |p: [f64; 2]| {
        let (s, c) = (-phi).sin_cos();
        [c * p[0] - s * p[1], s * p[0] + c * p[1]]
    };
    let (lx, ly) = (rot(px), rot(py));
    let (d, alpha, theta) = angles_from_vanishing_points(lx, ly)?;
    // Slopes of the doubles sidelines and the near baseline in the levelled paper frame, from
    // the fitted homography (they are the detected lines, refined).
    let slope = |p0: CourtPoint, p1: CourtPoint| -> Option<f64> {
        let q0 = hm * Vector3::new(p0.x, p0.y, 1.0);
        let q1 = hm * Vector3::new(p1.x, p1.y, 1.0);
        let a = rot(paper_from_pixel(
            pp,
            crate::camera::ImagePoint::new(q0.x / q0.z, q0.y / q0.z),
        ));
        let b = rot(paper_from_pixel(
            pp,
            crate::camera::ImagePoint::new(q1.x / q1.z, q1.y / q1.z),
        ));
        let m = (b[1] - a[1]) / (b[0] - a[0]);
        m.is_finite().then_some(m)
    };
    let yd = HALF_WIDTH_DOUBLES_M;
    let s1 = LineSlope {
        m: slope(CourtPoint::new(11.0, yd), CourtPoint::new(3.0, yd))?,
        court_m: yd,
    };
    let s3 = LineSlope {
        m: slope(CourtPoint::new(11.0, -yd), CourtPoint::new(3.0, -yd))?,
        court_m: -yd,
    };
    let b2 = LineSlope {
        m: slope(
            CourtPoint::new(HALF_LENGTH_M, -4.0),
            CourtPoint::new(HALF_LENGTH_M, 4.0),
        )?,
        court_m: HALF_LENGTH_M,
    };
    let (pa, pb, ph) = position_from_lines(d, alpha, theta, s1, s3, b2)?;
    Some(PaperRoute {
        params: PaperParams {
            d_px: d,
            alpha_deg: alpha,
            theta_deg: theta,
            a_m: pa,
            b_m: pb,
            h_m: ph,
        },
        levelling_deg: phi.to_degrees(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{RandomSceneOptions, Scene};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The closed-form rectangle homography is the 8×8 solve's, and maps the corners.
    #[test]
    fn rect_homography_is_the_four_point_solve() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..200 {
            let (x0, y0) = (rng.random_range(-12.0..0.0), rng.random_range(-6.0..0.0));
            let (x1, y1) = (
                x0 + rng.random_range(1.0..20.0),
                y0 + rng.random_range(1.0..10.0),
            );
            let mut dst = [[0.0; 2]; 4];
            let base = [
                [100.0, 100.0],
                [100.0, 600.0],
                [900.0, 80.0],
                [1000.0, 700.0],
            ];
            for (d, b) in dst.iter_mut().zip(base) {
                *d = [
                    b[0] + rng.random_range(-60.0..60.0),
                    b[1] + rng.random_range(-60.0..60.0),
                ];
            }
            let src = [[x0, y0], [x0, y1], [x1, y0], [x1, y1]];
            let a = rect_homography(x0, x1, y0, y1, &dst).expect("closed form");
            let b = homography4(&src, &dst).expect("solve");
            assert!((a - b).norm() <= 1e-6 * b.norm(), "{a} vs {b}");
            for (p, d) in src.iter().zip(dst) {
                let q = a * Vector3::new(p[0], p[1], 1.0);
                assert!((q.x / q.z - d[0]).abs() < 1e-6 && (q.y / q.z - d[1]).abs() < 1e-6);
            }
        }
    }

    /// The camera recovered from a truth homography is the truth camera.
    #[test]
    fn camera_from_truth_homography() {
        for seed in 1..=30 {
            let scene = Scene::random(seed, 1280, 720, RandomSceneOptions::default());
            let truth = scene.camera;
            let h = truth.image_from_court().matrix();
            let c = camera_from_homography(&h, 1280, 720).expect("a camera");
            for k in 0..3 {
                assert!(
                    (c.position_m[k] - truth.position_m[k]).abs() < 1e-6,
                    "seed {seed}: {:?} vs {:?}",
                    c.position_m,
                    truth.position_m
                );
            }
            assert!(
                (c.focal_px - truth.focal_px).abs() < 1e-6,
                "seed {seed}: focal"
            );
            assert!(
                (c.roll_deg - truth.roll_deg).abs() < 1e-6,
                "seed {seed}: roll {} vs {}",
                c.roll_deg,
                truth.roll_deg
            );
            let dpan = (c.pan_deg - truth.pan_deg).rem_euclid(360.0);
            assert!(!(1e-6..=360.0 - 1e-6).contains(&dpan), "seed {seed}: pan");
            // The mirrored homography implies a camera below the ground: rejected.
            let m = h * Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0);
            assert!(
                camera_from_homography(&m, 1280, 720).is_none(),
                "seed {seed}: mirror rejected"
            );
        }
    }
}
