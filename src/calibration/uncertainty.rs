//! How sure a fitted calibration is: the covariance of the camera's seven fitted parameters
//! (from the line fit, with the court lines as the units of error), and what it means where it
//! matters: a keypoint's pixel, the camera's position, a court point's place on the ground.
//!
//! The lens coefficient is not among the parameters (it is chosen before the camera's last fit
//! and held), so a lens the lines do not pin down is not in these figures.

use crate::camera::{Camera, ImagePoint};
use crate::court::CourtPoint;
use nalgebra::{Matrix2, SMatrix};
use serde::{Deserialize, Serialize};

/// The parameters, in the covariance's order.
pub const PARAMS: [&str; 7] = [
    "x_m", "y_m", "z_m", "pan_deg", "tilt_deg", "roll_deg", "focal_px",
];

/// Covariance of the camera's fitted parameters (order [`PARAMS`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CameraCovariance {
    /// The 7×7 matrix, row by row.
    pub matrix: [[f64; 7]; 7],
}

impl CameraCovariance {
    /// From the matrix.
    pub fn new(matrix: [[f64; 7]; 7]) -> Self {
        Self { matrix }
    }

    /// Standard deviation of each parameter (order [`PARAMS`]).
    pub fn sigmas(&self) -> [f64; 7] {
        std::array::from_fn(|i| self.matrix[i][i].max(0.0).sqrt())
    }

    /// Standard deviation of the camera's position along x, y and z, metres.
    pub fn position_sigma_m(&self) -> [f64; 3] {
        let s = self.sigmas();
        [s[0], s[1], s[2]]
    }

    /// The larger axis (1 σ) of the uncertainty of `f(camera)`, a point that depends on the
    /// camera, propagated linearly (central differences, a hundredth of each parameter's σ).
    /// None where `f` is undefined near `cam`.
    pub fn sigma_of(&self, cam: &Camera, f: impl Fn(&Camera) -> Option<[f64; 2]>) -> Option<f64> {
        let p0 = params_of(cam);
        let sig = self.sigmas();
        let mut jac = SMatrix::<f64, 2, 7>::zeros();
        for i in 0..7 {
            if sig[i] <= 0.0 {
                continue;
            }
            let h = 0.01 * sig[i];
            let (mut lo, mut hi) = (p0, p0);
            lo[i] -= h;
            hi[i] += h;
            let (a, b) = (f(&with_params(cam, &lo))?, f(&with_params(cam, &hi))?);
            jac[(0, i)] = (b[0] - a[0]) / (2.0 * h);
            jac[(1, i)] = (b[1] - a[1]) / (2.0 * h);
        }
        let c = SMatrix::<f64, 7, 7>::from_fn(|i, j| self.matrix[i][j]);
        let s: Matrix2<f64> = jac * c * jac.transpose();
        // Largest eigenvalue of the symmetric 2×2.
        let (m, d) = (0.5 * (s[(0, 0)] + s[(1, 1)]), 0.5 * (s[(0, 0)] - s[(1, 1)]));
        let top = m + d.hypot(0.5 * (s[(0, 1)] + s[(1, 0)]));
        top.is_finite().then(|| top.max(0.0).sqrt())
    }

    /// How far (1 σ, pixels) the image of court point `g` may be from where `cam` puts it.
    pub fn pixel_sigma_px(&self, cam: &Camera, g: CourtPoint) -> Option<f64> {
        self.sigma_of(cam, |c| c.project_ground(g).map(|q| [q.u, q.v]))
    }

    /// How far (1 σ, metres) from `g` the ground point of the pixel where `cam` sees `g` may
    /// be: the error of placing something seen there (a ball, the robot, a person's feet) on
    /// the court.
    pub fn ground_sigma_m(&self, cam: &Camera, g: CourtPoint) -> Option<f64> {
        let q: ImagePoint = cam.project_ground(g)?;
        self.sigma_of(cam, |c| c.court_from_image(q).map(|p| [p.x, p.y]))
    }
}

/// Court points with the expected ground error there (1 σ, metres).
pub type GroundErrorGrid = Vec<(CourtPoint, f64)>;

/// The expected ground error across the court: [`CameraCovariance::ground_sigma_m`] at the
/// centres of `cell_m` squares covering the court and its run-off, where `cam` sees them (in
/// front of it, inside the image). Empty for a cell size under 10 cm.
pub fn ground_error_grid(cov: &CameraCovariance, cam: &Camera, cell_m: f64) -> GroundErrorGrid {
    use crate::court::{HALF_LENGTH_M, HALF_WIDTH_DOUBLES_M, RUNOFF_BEHIND_M, RUNOFF_SIDE_M};
    if cell_m.is_nan() || cell_m < 0.1 {
        return Vec::new();
    }
    let (xm, ym) = (
        HALF_LENGTH_M + RUNOFF_BEHIND_M,
        HALF_WIDTH_DOUBLES_M + RUNOFF_SIDE_M,
    );
    let (nx, ny) = ((2.0 * xm / cell_m).ceil(), (2.0 * ym / cell_m).ceil());
    let (w, h) = (f64::from(cam.width), f64::from(cam.height));
    let mut out = Vec::new();
    for i in 0..nx as usize {
        for j in 0..ny as usize {
            let g = CourtPoint::new(
                -xm + (i as f64 + 0.5) * cell_m,
                -ym + (j as f64 + 0.5) * cell_m,
            );
            let seen = cam
                .project_ground(g)
                .is_some_and(|q| q.u >= 0.0 && q.v >= 0.0 && q.u <= w - 1.0 && q.v <= h - 1.0);
            if let Some(s) = seen.then(|| cov.ground_sigma_m(cam, g)).flatten() {
                out.push((g, s));
            }
        }
    }
    out
}

/// The fitted parameters of `cam` (order [`PARAMS`]).
pub fn params_of(cam: &Camera) -> [f64; 7] {
    let [x, y, z] = cam.position_m;
    [
        x,
        y,
        z,
        cam.pan_deg,
        cam.tilt_deg,
        cam.roll_deg,
        cam.focal_px,
    ]
}

/// `cam` with its fitted parameters replaced by `p` (order [`PARAMS`]).
pub fn with_params(cam: &Camera, p: &[f64; 7]) -> Camera {
    let mut c = *cam;
    c.position_m = [p[0], p[1], p[2]];
    c.pan_deg = p[3];
    c.tilt_deg = p[4];
    c.roll_deg = p[5];
    c.focal_px = p[6];
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cam() -> Camera {
        Camera::looking_at(1280, 720, [16.0, 3.0, 4.0], [0.0, 0.0, 0.0], 1000.0)
    }

    /// A camera sure of everything but its height: pixels and ground move as a height change
    /// moves them, by the numbers the camera itself gives.
    #[test]
    fn propagation_matches_the_camera() {
        let c = cam();
        let mut m = [[0.0; 7]; 7];
        m[2][2] = 0.05f64.powi(2);
        let cov = CameraCovariance::new(m);
        assert_eq!(cov.position_sigma_m(), [0.0, 0.0, 0.05]);
        let g = CourtPoint::new(-11.885, 0.0);
        let mut up = c;
        up.position_m[2] += 0.05;
        let (a, b) = (c.project_ground(g).unwrap(), up.project_ground(g).unwrap());
        let px = cov.pixel_sigma_px(&c, g).unwrap();
        assert!(
            (px - a.distance(b)).abs() < 0.02 * px,
            "{px} vs {}",
            a.distance(b)
        );
        let moved = up.court_from_image(a).unwrap();
        let m_err = cov.ground_sigma_m(&c, g).unwrap();
        assert!((m_err - moved.distance(g)).abs() < 0.02 * m_err, "{m_err}");
        // The far baseline is less sure than the near one.
        let near = cov
            .ground_sigma_m(&c, CourtPoint::new(11.885, 0.0))
            .unwrap();
        assert!(near < m_err, "{near} vs {m_err}");
    }

    /// The grid covers what the camera sees, and only that; the error grows away from it.
    #[test]
    fn the_grid_is_where_the_camera_looks() {
        let c = cam();
        let mut m = [[0.0; 7]; 7];
        m[3][3] = 0.1f64.powi(2);
        m[4][4] = 0.1f64.powi(2);
        let grid = ground_error_grid(&CameraCovariance::new(m), &c, 1.0);
        assert!(grid.len() > 100, "{}", grid.len());
        for (g, _) in &grid {
            let q = c.project_ground(*g).unwrap();
            assert!(q.u >= 0.0 && q.v >= 0.0 && q.u < 1280.0 && q.v < 720.0);
        }
        let at = |x: f64| {
            grid.iter()
                .filter(|(g, _)| (g.x - x).abs() < 0.6 && g.y.abs() < 0.6)
                .map(|(_, s)| *s)
                .next()
        };
        let (near, far) = (at(10.5).unwrap(), at(-10.5).unwrap());
        assert!(near > 0.0 && far > 2.0 * near, "{near} {far}");
        assert!(ground_error_grid(&CameraCovariance::new(m), &c, 0.0).is_empty());
    }

    /// No uncertainty, no error; and the parameters round-trip.
    #[test]
    fn zero_covariance_is_exact() {
        let c = cam();
        let cov = CameraCovariance::new([[0.0; 7]; 7]);
        let g = CourtPoint::new(0.0, 4.115);
        assert_eq!(cov.pixel_sigma_px(&c, g), Some(0.0));
        assert_eq!(cov.ground_sigma_m(&c, g), Some(0.0));
        assert_eq!(with_params(&c, &params_of(&c)), c);
    }
}
