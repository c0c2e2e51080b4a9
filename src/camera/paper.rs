//! The paper's camera parameterisation (Eng & Scavino 2015, eqs 1–8).
//!
//! The paper measures image points `(x, y)` from the image centre (here: the principal point),
//! `x` to the right and `y` **up**. Its camera stands at height `H`, looks along the heading
//! `(sin α, −cos α)` in the court frame with a downward tilt `θ`, and has focal length `d`
//! (pixels). Reading eqs 1–2, `b` is the camera's court `x` and `a` its court `y`; the paper's
//! printed example lists the position as `(x, y, H)`.
//!
//! Two corrections to the printed text, both checked against the general pinhole model in the
//! tests below:
//! - eq 5 has a sign typo; the right form is `tan θ = y_F / d`;
//! - in eqs 6–8, `q1`, `q3` are the court `y` of the two sidelines and `q2` the court `x` of the
//!   baseline (the known positions of those lines), while `m1`, `m2`, `m3` are the slopes of their
//!   images in the paper's image frame.
//!
//! Vanishing points: `vp_x` is where the images of lines parallel to the court's `x` axis meet
//! (sidelines, centre line), `vp_y` where the images of lines parallel to `y` meet (baselines,
//! service lines). In eqs 3–4 the paper's `x_{F_S}` is the abscissa of `vp_y` and `x_{F_B}` that of
//! `vp_x`.

use super::{Camera, ImagePoint};
use crate::court::CourtPoint;
use serde::{Deserialize, Serialize};

/// The paper's six camera parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PaperParams {
    /// Focal length `d`, pixels.
    pub d_px: f64,
    /// Heading angle `α`, degrees; the optical axis points along `(sin α, −cos α)`.
    pub alpha_deg: f64,
    /// Downward tilt `θ`, degrees.
    pub theta_deg: f64,
    /// Camera court `y`, metres (the paper's `a`).
    pub a_m: f64,
    /// Camera court `x`, metres (the paper's `b`).
    pub b_m: f64,
    /// Camera height `H`, metres.
    pub h_m: f64,
}

/// Convert a pixel to the paper's image frame (origin at the principal point, y up).
pub fn paper_from_pixel(principal_px: [f64; 2], px: ImagePoint) -> [f64; 2] {
    [px.u - principal_px[0], principal_px[1] - px.v]
}

/// Convert a point in the paper's image frame back to a pixel.
pub fn pixel_from_paper(principal_px: [f64; 2], p: [f64; 2]) -> ImagePoint {
    ImagePoint::new(p[0] + principal_px[0], principal_px[1] - p[1])
}

/// Wrap an angle to (−180°, 180°].
fn wrap_deg(a: f64) -> f64 {
    let mut x = a % 360.0;
    if x <= -180.0 {
        x += 360.0;
    } else if x > 180.0 {
        x -= 360.0;
    }
    x
}

impl PaperParams {
    /// The paper's parameters of a camera. `None` when the camera is rolled (the paper levels the
    /// horizon first) — distortion and the principal point offset are not part of the paper's
    /// model and are ignored.
    pub fn from_camera(cam: &Camera) -> Option<Self> {
        if cam.roll_deg.abs() > 1e-9 {
            return None;
        }
        Some(Self {
            d_px: cam.focal_px,
            alpha_deg: wrap_deg(cam.pan_deg + 90.0),
            theta_deg: cam.tilt_deg,
            a_m: cam.position_m[1],
            b_m: cam.position_m[0],
            h_m: cam.position_m[2],
        })
    }

    /// The general camera with these parameters, principal point at the image centre.
    pub fn to_camera(&self, width: u32, height: u32) -> Camera {
        Camera::new(
            width,
            height,
            [self.b_m, self.a_m, self.h_m],
            wrap_deg(self.alpha_deg - 90.0),
            self.theta_deg,
            self.d_px,
        )
    }

    /// Eqs 1–2: the court point seen at `(x, y)` in the paper's image frame, or `None` at or above
    /// the horizon.
    pub fn court_from_paper_image(&self, p: [f64; 2]) -> Option<CourtPoint> {
        let (x, y) = (p[0], p[1]);
        let (sa, ca) = self.alpha_deg.to_radians().sin_cos();
        let th = self.theta_deg.to_radians();
        let (tt, ct) = (th.tan(), th.cos());
        let den = self.d_px * tt - y;
        if den <= 1e-12 {
            return None;
        }
        let fwd = (self.d_px + y * tt) / den;
        let side = x / den / ct;
        Some(CourtPoint::new(
            self.b_m + self.h_m * sa * fwd - self.h_m * ca * side,
            self.a_m - self.h_m * ca * fwd - self.h_m * sa * side,
        ))
    }
}

/// Eqs 3–5: focal length and angles from the two vanishing points in the paper's image frame
/// (levelled: the ordinates are averaged). Returns `(d_px, alpha_deg, theta_deg)`, choosing the
/// heading that looks towards −x (the camera stands at x ≥ 0). `None` when the points are not
/// on opposite sides of the image centre or lie too close to the horizon for a real camera.
pub fn angles_from_vanishing_points(vp_x: [f64; 2], vp_y: [f64; 2]) -> Option<(f64, f64, f64)> {
    let y_f = 0.5 * (vp_x[1] + vp_y[1]);
    let prod = -vp_x[0] * vp_y[0];
    let d2 = prod - y_f * y_f;
    if prod <= 0.0 || d2 <= 0.0 {
        return None;
    }
    let d = d2.sqrt();
    let mut alpha = (vp_y[0] / prod.sqrt()).atan().to_degrees();
    if alpha >= 0.0 {
        alpha -= 180.0;
    }
    // Eq 5 corrected: tan θ = y_F / d.
    let theta = (y_f / d).atan().to_degrees();
    Some((d, alpha, theta))
}

/// The image of a court line in the paper's frame, `y = m x + q`: only the slope `m` is used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineSlope {
    /// Slope in the paper's image frame.
    pub m: f64,
    /// The line's known court coordinate: `y` for a sideline, `x` for a baseline, metres.
    pub court_m: f64,
}

/// Eqs 6–8: camera position `(a, b, H)` from the angles and the slopes of the images of two
/// sidelines and a baseline. `None` when the configuration is degenerate.
pub fn position_from_lines(
    d_px: f64,
    alpha_deg: f64,
    theta_deg: f64,
    side1: LineSlope,
    side3: LineSlope,
    base2: LineSlope,
) -> Option<(f64, f64, f64)> {
    let _ = d_px; // Eqs 6–8 need only the angles; d enters through them.
    let (sa, ca) = alpha_deg.to_radians().sin_cos();
    let th = theta_deg.to_radians();
    let (tt, ct) = (th.tan(), th.cos());
    let den = (side3.m - side1.m) * sa;
    if den.abs() < 1e-12 || side1.m.abs() < 1e-12 || base2.m.abs() < 1e-12 {
        return None;
    }
    let h = side1.m * side3.m * (side1.court_m - side3.court_m) * ct / den;
    let a = side1.court_m - h * tt * ca - h * sa / (side1.m * ct);
    let b = base2.court_m + h * tt * sa - h * ca / (base2.m * ct);
    (h.is_finite() && h > 0.0).then_some((a, b, h))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// The paper's example vanishing points give d ≈ 1390.2 px, α ≈ −59.4°, θ ≈ 23.8°.
    #[test]
    fn paper_example_vanishing_points() {
        // The paper's x_FS = −2572 is the baseline-family point, x_FB = 898 the sideline one.
        let (d, a, t) = angles_from_vanishing_points([898.0, 614.0], [-2572.0, 614.0]).unwrap();
        assert!((d - 1390.2).abs() < 0.1, "d {d}");
        assert!((a + 59.4).abs() < 0.05, "alpha {a}");
        assert!((t - 23.8).abs() < 0.05, "theta {t}");
    }

    fn vanishing_point(cam: &Camera, dir: [f64; 3]) -> [f64; 2] {
        let dc = cam.world_from_camera().transpose() * Vector3::from(dir);
        let px = ImagePoint::new(
            cam.principal_px[0] + cam.focal_px * dc.x / dc.z,
            cam.principal_px[1] + cam.focal_px * dc.y / dc.z,
        );
        paper_from_pixel(cam.principal_px, px)
    }

    fn slope(cam: &Camera, a: CourtPoint, b: CourtPoint) -> f64 {
        let pa = paper_from_pixel(cam.principal_px, cam.project_ground(a).unwrap());
        let pb = paper_from_pixel(cam.principal_px, cam.project_ground(b).unwrap());
        (pb[1] - pa[1]) / (pb[0] - pa[0])
    }

    fn cameras() -> Vec<Camera> {
        vec![
            // The paper's own camera.
            PaperParams {
                d_px: 1390.2,
                alpha_deg: -59.4,
                theta_deg: 23.8,
                a_m: 5.146,
                b_m: 15.486,
                h_m: 3.357,
            }
            .to_camera(2304, 1536),
            Camera::looking_at(1280, 720, [14.0, -7.0, 2.0], [5.0, 1.0, 0.0], 1000.0),
            Camera::looking_at(1920, 1080, [16.0, 8.0, 4.0], [6.0, -1.0, 0.0], 1400.0),
        ]
    }

    /// Eqs 1–2 agree with the general camera's back-projection.
    #[test]
    fn eqs_1_2_match_general_model() {
        for cam in cameras() {
            let pp = PaperParams::from_camera(&cam).unwrap();
            let back = pp.to_camera(cam.width, cam.height);
            assert!((back.pan_deg - cam.pan_deg).abs() < 1e-9, "round trip pan");
            for (x, y) in [(10.38, 1.85), (7.64, 1.98), (0.0, 5.485), (11.885, -4.115)] {
                let px = cam.project_ground(CourtPoint::new(x, y)).unwrap();
                let g = pp
                    .court_from_paper_image(paper_from_pixel(cam.principal_px, px))
                    .unwrap();
                assert!(
                    (g.x - x).abs() < 1e-6 && (g.y - y).abs() < 1e-6,
                    "{g:?} vs {x},{y}"
                );
            }
        }
    }

    /// Eqs 3–8 recover every parameter from vanishing points and line slopes.
    #[test]
    fn eqs_3_to_8_recover_camera() {
        for cam in cameras() {
            let truth = PaperParams::from_camera(&cam).unwrap();
            let vx = vanishing_point(&cam, [1.0, 0.0, 0.0]);
            let vy = vanishing_point(&cam, [0.0, 1.0, 0.0]);
            assert!((vx[1] - vy[1]).abs() < 1e-6, "level horizon");
            let (d, a, t) = angles_from_vanishing_points(vx, vy).unwrap();
            assert!((d - truth.d_px).abs() < 1e-6, "d {d} vs {}", truth.d_px);
            assert!(
                (a - truth.alpha_deg).abs() < 1e-6,
                "alpha {a} vs {}",
                truth.alpha_deg
            );
            assert!((t - truth.theta_deg).abs() < 1e-6, "theta");
            let s = |y: f64| LineSlope {
                m: slope(&cam, CourtPoint::new(11.885, y), CourtPoint::new(3.0, y)),
                court_m: y,
            };
            let base = LineSlope {
                m: slope(
                    &cam,
                    CourtPoint::new(11.885, -4.0),
                    CourtPoint::new(11.885, 4.0),
                ),
                court_m: 11.885,
            };
            let (pa, pb, ph) = position_from_lines(d, a, t, s(5.485), s(-5.485), base).unwrap();
            assert!((pa - truth.a_m).abs() < 1e-6, "a {pa} vs {}", truth.a_m);
            assert!((pb - truth.b_m).abs() < 1e-6, "b {pb} vs {}", truth.b_m);
            assert!((ph - truth.h_m).abs() < 1e-6, "H {ph} vs {}", truth.h_m);
        }
    }

    /// A rolled camera has no paper parameters.
    #[test]
    fn rolled_camera_has_none() {
        let mut cam = cameras()[1];
        cam.roll_deg = 2.0;
        assert!(PaperParams::from_camera(&cam).is_none(), "rolled");
    }
}
