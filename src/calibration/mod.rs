//! Camera calibration from the court lines in one image (above [`crate::vision`], which finds
//! the lines; below the app and the CLI).
//!
//! The default route fits the court model to the detected lines (Farin et al. 2004): the lines
//! are split into two families by vanishing-point consensus; every choice of two lines of each
//! family matched to two court lines of each orientation (in order, either direction) gives a
//! homography, scored by how many projected model-line samples land on line pixels; the best is
//! refined by Gauss–Newton on the distances of every line centre point to its model line, the
//! baseline width is measured and the fit repeated, and the camera (focal length, pose, position)
//! is recovered from the homography and refined on the centre points; last, the camera is fitted
//! to the paint itself: the centre of each line's painted stripe measured across it in the image
//! (see `paint`). The court's 180° symmetry is resolved by the convention that the camera stands
//! at x ≥ 0.
//!
//! The paper's route (vanishing points → levelled horizon → eqs 3–8) is computed from the same
//! identified lines and reported beside it.

mod families;
pub mod file;
pub mod follow;
mod lens_test;
pub mod manual;
mod model;
mod net_tape;
mod paint;
mod paper_route;
pub mod plumb_line;
mod refine;
mod search;
pub mod uncertainty;

use families::*;
pub use families::{least_squares_vp, line_families};
use lens_test::*;
use model::*;
use net_tape::*;
use paint::*;
use paper_route::*;
use refine::*;
pub use search::placement_score;
use search::*;
pub use uncertainty::CameraCovariance;

use crate::camera::lens::Lens;
use crate::camera::paper::{
    angles_from_vanishing_points, paper_from_pixel, position_from_lines, LineSlope, PaperParams,
};
use crate::camera::{camera_from_homography, Camera, Homography};
use crate::court::{
    Court, CourtPoint, LineId, HALF_LENGTH_M, HALF_WIDTH_DOUBLES_M, HALF_WIDTH_SINGLES_M,
    NET_HEIGHT_CENTRE_M, NET_HEIGHT_POST_M, NET_POST_Y_M, SERVICE_LINE_X_M,
};
use crate::vision::lines::{detect_lines_in_points, line_centre_points, DetectedLine, LineOptions};
use crate::vision::mask::{surface_texture, white_line_mask, Mask, WhiteMaskOptions};
use image::RgbImage;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use plumb_line::{golden_section, plumb_line_kappa, search_kappa};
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
    /// RMS distance of the points of the last fit (the paint's centres, or the mask's centre
    /// points where the paint shows too few lines) to their model lines, pixels.
    pub reprojection_rms_px: f64,
    /// Court lines that had points in the final fit.
    pub lines_used: usize,
    /// Baseline width measured in the image, metres.
    pub baseline_width_m: f64,
    /// Placement score of the final fit: image length of the projected model lines (through
    /// the lens) on line pixels minus half the length off them, pixels.
    pub score: f64,
    /// Covariance of the camera's fitted parameters (None with too few lines to judge it).
    #[serde(default)]
    pub covariance: Option<CameraCovariance>,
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
            let a = analyze_mask(img, white_line_mask(img, &raised.mask), &raised);
            if a.calibration.is_ok() {
                return a;
            }
        }
    }
    analyze_mask(img, mask, opts)
}

/// The plumb-line κ times these are tried (see [`analyze_mask`]).
const PLUMB_FACTORS: [f64; 1] = [1.25];

/// Share of the image in the line mask above which it counts as flooded.
const FLOODED: f64 = 0.2;

/// Median |ΔV| (V's bytes, see [`surface_texture`]) from which a surface counts as speckled.
const TEXTURED: u8 = 8;

/// [`analyze`] on a white-line mask already made with `opts.mask`.
fn analyze_mask(img: &RgbImage, mask: Mask, opts: &CalibrationOptions) -> Analysis {
    // The centre points feed both the line detector and the refinement: compute them once.
    let (w, h) = (f64::from(mask.width), f64::from(mask.height));
    let pts = line_centre_points(&mask, &opts.lines);
    let lines = detect_lines_in_points(&pts, w, h, &opts.lines);
    let lens = Lens::centred(mask.width, mask.height);
    // A lens that bends the lines (plumb-line test): find them again on points straightened by
    // that κ and fit the court there as well; the placement that explains most of the mask
    // wins. The plumb-line κ runs short of the court fit's on real lenses (measured: real 07's
    // −0.079 against −0.10 to −0.11 from its keypoints), so a stronger one is tried. Trying
    // 1.0, 1.25 and 1.5 times it as well cost a second round of trials on two cores and won
    // nothing: the fit refines κ itself, the broadcast frames' trials all came out alike, 06's
    // straight trial won, 07's 1.25 won, and 02 scored within 0.1 % at 1.0 and 1.25.
    if let Some(kappa0) = plumb_line_kappa(&lines, &pts, lens) {
        // The straight trial and the bent one are independent: run them on two cores, then
        // judge them in the same order as one after the other.
        let trials = crate::par::map_ordered(1 + PLUMB_FACTORS.len(), |i| {
            if i == 0 {
                return analyze_lines(img, mask.clone(), lines.clone(), &pts, lens, 0.0);
            }
            let kappa = kappa0 * PLUMB_FACTORS[i - 1];
            let straight: Vec<[f64; 2]> = pts
                .iter()
                .filter_map(|&p| lens.try_undistort(kappa, p))
                .collect();
            let bent_lines = detect_lines_in_points(&straight, w, h, &opts.lines);
            analyze_lines(img, mask.clone(), bent_lines, &pts, lens, kappa)
        });
        let mut trials = trials.into_iter();
        let mut best = trials.next().expect("the straight trial");
        for bent in trials {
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
    analyze_lines(img, mask, lines, &pts, lens, 0.0)
}

/// The analysis from lines found on the centre points `pts` straightened by distortion `kappa`
/// of `lens` (0: as they are); the lines are reported in image pixels.
fn analyze_lines(
    img: &RgbImage,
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
    a.calibration = fit_court(&mut a, img, pts, lens, kappa);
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
