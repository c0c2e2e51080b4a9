//! Calibration by clicking: the user is asked for named court keypoints one at a time (points
//! out of view are skipped), may undo and drag points, and from four points on the camera is
//! re-fitted (ground homography by DLT, then focal length and pose from it).

use crate::camera::{camera_from_homography, Camera, Homography, ImagePoint};
use crate::court::{Court, CourtPoint, Keypoint};
use serde::{Deserialize, Serialize};

/// The order in which the keypoints are asked for: the near half's outer corners first (they
/// pin the homography best), then the inner points, then the far half.
pub const CLICK_ORDER: [&str; 21] = [
    "near_baseline_left_doubles",
    "near_baseline_right_doubles",
    "net_right_doubles",
    "net_left_doubles",
    "near_service_left_singles",
    "near_service_right_singles",
    "near_service_centre",
    "near_baseline_left_singles",
    "near_baseline_right_singles",
    "near_baseline_centre",
    "net_left_singles",
    "net_centre",
    "net_right_singles",
    "far_service_left_singles",
    "far_service_centre",
    "far_service_right_singles",
    "far_baseline_left_doubles",
    "far_baseline_left_singles",
    "far_baseline_centre",
    "far_baseline_right_singles",
    "far_baseline_right_doubles",
];

/// Words for a keypoint name, e.g. "near baseline, left doubles corner".
pub fn describe(name: &str) -> String {
    let (part, rest) = if let Some(r) = name.strip_prefix("near_baseline_") {
        ("near baseline", r)
    } else if let Some(r) = name.strip_prefix("far_baseline_") {
        ("far baseline", r)
    } else if let Some(r) = name.strip_prefix("near_service_") {
        ("near service line", r)
    } else if let Some(r) = name.strip_prefix("far_service_") {
        ("far service line", r)
    } else if let Some(r) = name.strip_prefix("net_") {
        ("net line", r)
    } else {
        return name.replace('_', " ");
    };
    let what = match rest {
        "centre" => "centre mark / T".to_string(),
        r => format!("{} corner", r.replace('_', " ")),
    };
    format!("{part}, {what}")
}

/// Whether court points all lie on one straight line (the camera is then not fixed by them).
fn on_one_line(pts: &[[f64; 2]]) -> bool {
    let Some(a) = pts.first() else { return true };
    let Some(b) = pts.iter().max_by(|p, q| {
        (p[0] - a[0])
            .hypot(p[1] - a[1])
            .total_cmp(&(q[0] - a[0]).hypot(q[1] - a[1]))
    }) else {
        return true;
    };
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len = dx.hypot(dy);
    len < 1e-9
        || pts
            .iter()
            .all(|p| ((p[0] - a[0]) * dy - (p[1] - a[1]) * dx).abs() / len < 1e-6)
}

/// One clicked keypoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClickedPoint {
    /// Keypoint name.
    pub name: String,
    /// Its court position, metres.
    pub court_m: CourtPoint,
    /// Where it was clicked, pixels.
    pub pixel: [f64; 2],
}

#[derive(Debug, Clone, PartialEq)]
enum Step {
    Clicked,
    Skipped(&'static str),
    Moved(usize, [f64; 2]),
}

/// An undone step, with what it takes to do it again.
#[derive(Debug, Clone, PartialEq)]
enum Undone {
    Clicked(ClickedPoint),
    Skipped(&'static str),
    /// Point `i` back to `to`, from `from`.
    Moved(usize, [f64; 2], [f64; 2]),
}

/// The clicks so far.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ManualCalibration {
    /// Clicked points in click order.
    pub points: Vec<ClickedPoint>,
    skipped: Vec<&'static str>,
    history: Vec<Step>,
    undone: Vec<Undone>,
}

/// The camera fitted to the clicks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManualFit {
    /// The camera (no lens distortion).
    pub camera: Camera,
    /// RMS distance between the clicks and the camera's projections of their keypoints, pixels.
    pub rms_px: f64,
}

impl ManualCalibration {
    /// The keypoint to click next, or None when every one is clicked or skipped.
    pub fn next(&self) -> Option<Keypoint> {
        CLICK_ORDER
            .iter()
            .find(|n| !self.skipped.contains(n) && !self.points.iter().any(|p| p.name == **n))
            .and_then(|n| Court::keypoint(n))
    }

    /// How many keypoints are clicked or skipped, of how many.
    pub fn progress(&self) -> (usize, usize) {
        (self.points.len() + self.skipped.len(), CLICK_ORDER.len())
    }

    /// The next keypoint is at `pixel`. Returns its name, or None when all are done.
    pub fn click(&mut self, pixel: [f64; 2]) -> Option<&'static str> {
        let k = self.next()?;
        self.points.push(ClickedPoint {
            name: k.name.to_string(),
            court_m: k.court_m,
            pixel,
        });
        self.history.push(Step::Clicked);
        self.undone.clear();
        Some(k.name)
    }

    /// The next keypoint is not in view.
    pub fn skip(&mut self) {
        if let Some(k) = self.next() {
            self.skipped.push(k.name);
            self.history.push(Step::Skipped(k.name));
            self.undone.clear();
        }
    }

    /// Undo the last click, skip or drag. Returns false when there is nothing to undo.
    pub fn undo(&mut self) -> bool {
        let undone = match self.history.pop() {
            Some(Step::Clicked) => match self.points.pop() {
                Some(p) => Undone::Clicked(p),
                None => return false,
            },
            Some(Step::Skipped(n)) => {
                self.skipped.retain(|s| *s != n);
                Undone::Skipped(n)
            }
            Some(Step::Moved(i, from)) => match self.points.get_mut(i) {
                Some(p) => {
                    let to = p.pixel;
                    p.pixel = from;
                    Undone::Moved(i, from, to)
                }
                None => return false,
            },
            None => return false,
        };
        self.undone.push(undone);
        true
    }

    /// Do the last undone step again. Returns false when there is nothing to redo (nothing was
    /// undone, or a click, skip or drag came after the undo).
    pub fn redo(&mut self) -> bool {
        match self.undone.pop() {
            Some(Undone::Clicked(p)) => {
                self.points.push(p);
                self.history.push(Step::Clicked);
            }
            Some(Undone::Skipped(n)) => {
                self.skipped.push(n);
                self.history.push(Step::Skipped(n));
            }
            Some(Undone::Moved(i, from, to)) => {
                if let Some(p) = self.points.get_mut(i) {
                    p.pixel = to;
                }
                self.history.push(Step::Moved(i, from));
            }
            None => return false,
        }
        true
    }

    /// The clicked point within `radius_px` of `pixel`, nearest first.
    pub fn nearest(&self, pixel: [f64; 2], radius_px: f64) -> Option<usize> {
        self.points
            .iter()
            .enumerate()
            .map(|(i, p)| (i, (p.pixel[0] - pixel[0]).hypot(p.pixel[1] - pixel[1])))
            .filter(|(_, d)| *d <= radius_px)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }

    /// Start dragging point `i` (one undo step restores where the drag began).
    pub fn begin_drag(&mut self, i: usize) {
        if let Some(p) = self.points.get(i) {
            self.history.push(Step::Moved(i, p.pixel));
            self.undone.clear();
        }
    }

    /// Move point `i` to `pixel`.
    pub fn drag_to(&mut self, i: usize, pixel: [f64; 2]) {
        if let Some(p) = self.points.get_mut(i) {
            p.pixel = pixel;
        }
    }

    /// Fit the camera to the clicks of a `width × height` image.
    ///
    /// # Errors
    /// A sentence when fewer than four points are clicked or they give no camera (three on one
    /// line, a click far off).
    pub fn fit(&self, width: u32, height: u32) -> Result<ManualFit, String> {
        if self.points.len() < 4 {
            let n = self.points.len();
            return Err(format!(
                "{n} of the 4 points a camera needs are clicked: click {} more",
                4 - n
            ));
        }
        let src: Vec<[f64; 2]> = self
            .points
            .iter()
            .map(|p| [p.court_m.x, p.court_m.y])
            .collect();
        if on_one_line(&src) {
            return Err(format!(
                "the {} clicks so far all lie on one court line: keep clicking, the camera needs a keypoint off it",
                src.len()
            ));
        }
        let dst: Vec<[f64; 2]> = self.points.iter().map(|p| p.pixel).collect();
        let h = Homography::from_points(&src, &dst)
            .ok_or("these clicks do not fix the camera: three of them lie on one court line; click a keypoint off that line (Skip the ones on it)")?;
        let camera = camera_from_homography(&h.matrix(), width, height)
            .ok_or("no camera sees the court like this: a click is probably on the wrong keypoint; drag it onto the one the diagram rings, or Undo (Ctrl+Z)")?;
        let mut sum = 0.0;
        for p in &self.points {
            let q = camera
                .project_ground(p.court_m)
                .ok_or("with these clicks a keypoint would lie behind the camera: one is on the wrong corner (left and right are as seen from the camera); drag it, or Undo (Ctrl+Z)")?;
            sum += q.distance(ImagePoint::new(p.pixel[0], p.pixel[1])).powi(2);
        }
        Ok(ManualFit {
            camera,
            rms_px: (sum / self.points.len() as f64).sqrt(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn truth_camera() -> Camera {
        Camera::looking_at(1600, 900, [17.0, 6.5, 4.0], [2.0, 0.0, 0.0], 1100.0)
    }

    #[test]
    fn every_keypoint_is_asked_once() {
        let mut names: Vec<&str> = CLICK_ORDER.to_vec();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), Court::keypoints().len());
        assert!(CLICK_ORDER.iter().all(|n| Court::keypoint(n).is_some()));
        assert_eq!(
            describe("near_baseline_left_doubles"),
            "near baseline, left doubles corner"
        );
        assert_eq!(describe("net_centre"), "net line, centre mark / T");
    }

    /// Clicking the true projections of the near half's keypoints recovers the camera.
    #[test]
    fn clicks_on_true_projections_recover_the_camera() {
        let cam = truth_camera();
        let mut m = ManualCalibration::default();
        assert!(m.fit(1600, 900).is_err());
        let mut n = 0;
        while let Some(k) = m.next() {
            match cam.project_ground(k.court_m).filter(|q| cam.contains(*q)) {
                Some(q) if k.court_m.x >= 0.0 => {
                    m.click([q.u, q.v]);
                    n += 1;
                }
                _ => m.skip(),
            }
        }
        assert!(n >= 8, "{n} near-half points in view");
        let fit = m.fit(1600, 900).unwrap();
        assert!(fit.rms_px < 1e-6, "rms {}", fit.rms_px);
        let d: f64 = (0..3)
            .map(|i| (fit.camera.position_m[i] - cam.position_m[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(d < 1e-4, "camera {d} m off");
        assert!((fit.camera.focal_px - cam.focal_px).abs() < 0.1);
    }

    /// Undo takes back clicks, skips and drags; a dragged point changes the fit.
    #[test]
    fn undo_skip_and_drag() {
        let cam = truth_camera();
        let mut m = ManualCalibration::default();
        let first = m.next().unwrap().name;
        m.skip();
        assert_ne!(m.next().unwrap().name, first);
        assert!(m.undo());
        assert_eq!(m.next().unwrap().name, first);
        for _ in 0..5 {
            let k = m.next().unwrap();
            let q = cam.project_ground(k.court_m).unwrap();
            m.click([q.u, q.v]);
        }
        let good = m.fit(1600, 900).unwrap();
        let i = m.nearest(m.points[2].pixel, 3.0).unwrap();
        assert_eq!(i, 2);
        let at = m.points[2].pixel;
        m.begin_drag(2);
        m.drag_to(2, [at[0] + 40.0, at[1] - 25.0]);
        let bad = m.fit(1600, 900).unwrap();
        assert!(
            bad.rms_px > good.rms_px + 1.0,
            "{} vs {}",
            bad.rms_px,
            good.rms_px
        );
        assert!(m.undo());
        assert_eq!(m.points[2].pixel, at);
        assert!(m.undo());
        assert_eq!(m.points.len(), 4);
        assert_eq!(m.progress(), (4, 21));
        // Clicks along one court line fix no camera.
        assert!(on_one_line(&[[11.885, -5.0], [11.885, 1.0], [11.885, 4.1]]));
        assert!(!on_one_line(&[[11.885, -5.0], [11.885, 1.0], [6.4, 4.1]]));
        // Redo gives back the click and the drag, in order.
        assert!(m.redo());
        assert_eq!(m.points.len(), 5);
        assert!(m.redo());
        assert_eq!(m.points[2].pixel, [at[0] + 40.0, at[1] - 25.0]);
        assert!(!m.redo(), "nothing more to redo");
        assert!(m.undo());
        m.skip();
        assert!(!m.redo(), "a new step ends the redo");
        while m.undo() {}
        assert!(m.points.is_empty());
    }
}
