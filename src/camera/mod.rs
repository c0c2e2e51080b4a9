//! Pinhole camera model, lens, homographies, the pose from a ground homography, and the paper's
//! parameterisation. Ground floor: it imports only [`crate::court`].
//!
//! Pixels: origin at the centre of the top-left pixel, `u` to the right, `v` down. The principal
//! point defaults to `((W−1)/2, (H−1)/2)`. Camera axes (OpenCV): `x` right, `y` down, `z` along
//! the optical axis.
//!
//! Orientation is given as pan (the heading of the optical axis in the court frame, from +x
//! towards +y), tilt (downwards from horizontal) and roll (clockwise rotation of the image content
//! about the optical axis, as a person sees it).
//!
//! Lens distortion: one radial coefficient `k1` on normalised coordinates,
//! `x_d = x_u · (1 + k1 · r_u²)` with `r_u² = x_u² + y_u²`.

mod homography;
pub mod lens;
pub mod paper;
mod pose;

pub use homography::Homography;
pub use pose::camera_from_homography;

use crate::court::CourtPoint;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// A pixel position: origin at the centre of the top-left pixel, `u` right, `v` down.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct ImagePoint {
    /// Column, pixels.
    pub u: f64,
    /// Row, pixels.
    pub v: f64,
}

impl ImagePoint {
    /// A pixel position.
    pub const fn new(u: f64, v: f64) -> Self {
        Self { u, v }
    }

    /// Euclidean distance, pixels.
    pub fn distance(self, other: Self) -> f64 {
        (self.u - other.u).hypot(self.v - other.v)
    }
}

/// A pinhole camera looking at the court.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Optical centre in the court frame, metres.
    pub position_m: [f64; 3],
    /// Heading of the optical axis, degrees from +x towards +y.
    pub pan_deg: f64,
    /// Downward tilt of the optical axis, degrees.
    pub tilt_deg: f64,
    /// Roll about the optical axis, degrees (positive turns the image content clockwise).
    pub roll_deg: f64,
    /// Focal length, pixels.
    pub focal_px: f64,
    /// Principal point, pixels.
    pub principal_px: [f64; 2],
    /// One-parameter radial distortion on normalised coordinates (0 = none).
    pub k1: f64,
}

impl Camera {
    /// A distortion-free camera with the principal point at the image centre.
    pub fn new(
        width: u32,
        height: u32,
        position_m: [f64; 3],
        pan_deg: f64,
        tilt_deg: f64,
        focal_px: f64,
    ) -> Self {
        Self {
            width,
            height,
            position_m,
            pan_deg,
            tilt_deg,
            roll_deg: 0.0,
            focal_px,
            principal_px: [
                (f64::from(width) - 1.0) / 2.0,
                (f64::from(height) - 1.0) / 2.0,
            ],
            k1: 0.0,
        }
    }

    /// A camera at `position_m` aimed at the ground point `target`.
    pub fn looking_at(
        width: u32,
        height: u32,
        position_m: [f64; 3],
        target: [f64; 3],
        focal_px: f64,
    ) -> Self {
        let dx = target[0] - position_m[0];
        let dy = target[1] - position_m[1];
        let dz = target[2] - position_m[2];
        let pan_deg = dy.atan2(dx).to_degrees();
        let tilt_deg = (-dz).atan2(dx.hypot(dy)).to_degrees();
        Self::new(width, height, position_m, pan_deg, tilt_deg, focal_px)
    }

    /// Optical centre as a vector, metres.
    pub fn centre(&self) -> Vector3<f64> {
        Vector3::from(self.position_m)
    }

    /// Rotation `world_from_camera`: its columns are the camera's x (right), y (down) and z
    /// (forward) axes in court coordinates.
    pub fn world_from_camera(&self) -> Matrix3<f64> {
        let (sp, cp) = self.pan_deg.to_radians().sin_cos();
        let (st, ct) = self.tilt_deg.to_radians().sin_cos();
        let (sr, cr) = self.roll_deg.to_radians().sin_cos();
        let heading = Vector3::new(cp, sp, 0.0);
        let forward = heading * ct + Vector3::new(0.0, 0.0, -st);
        let right0 = Vector3::new(sp, -cp, 0.0);
        let up0 = heading * st + Vector3::new(0.0, 0.0, ct);
        let down0 = -up0;
        // Rolling the camera clockwise by r turns the image content anticlockwise; we define
        // positive roll as the content turning clockwise, so the camera axes turn the other way.
        let right = right0 * cr - down0 * sr;
        let down = down0 * cr + right0 * sr;
        Matrix3::from_columns(&[right, down, forward])
    }

    /// Intrinsic matrix `K`.
    pub fn intrinsics(&self) -> Matrix3<f64> {
        Matrix3::new(
            self.focal_px,
            0.0,
            self.principal_px[0],
            0.0,
            self.focal_px,
            self.principal_px[1],
            0.0,
            0.0,
            1.0,
        )
    }

    /// Apply the radial distortion to normalised coordinates.
    pub fn distort(&self, xn: f64, yn: f64) -> (f64, f64) {
        let s = 1.0 + self.k1 * (xn * xn + yn * yn);
        (xn * s, yn * s)
    }

    /// Remove the radial distortion from normalised coordinates (fixed-point iteration).
    pub fn undistort(&self, xd: f64, yd: f64) -> (f64, f64) {
        if self.k1 == 0.0 {
            return (xd, yd);
        }
        let (mut x, mut y) = (xd, yd);
        for _ in 0..30 {
            let s = 1.0 + self.k1 * (x * x + y * y);
            let (nx, ny) = (xd / s, yd / s);
            let done = (nx - x).abs() + (ny - y).abs() < 1e-14;
            x = nx;
            y = ny;
            if done {
                break;
            }
        }
        (x, y)
    }

    /// Project a court-frame point (metres) to a pixel, or `None` when it lies behind the camera.
    pub fn project(&self, p_m: [f64; 3]) -> Option<ImagePoint> {
        self.posed().project(p_m)
    }

    /// Project a ground point.
    pub fn project_ground(&self, p: CourtPoint) -> Option<ImagePoint> {
        self.project([p.x, p.y, 0.0])
    }

    /// The viewing ray through a pixel, as a unit direction in the court frame.
    pub fn ray(&self, px: ImagePoint) -> Vector3<f64> {
        self.posed().ray(px)
    }

    /// Back-project a pixel onto the horizontal plane at height `z_m`, or `None` when the ray
    /// does not reach that plane in front of the camera.
    pub fn back_project(&self, px: ImagePoint, z_m: f64) -> Option<[f64; 3]> {
        self.posed().back_project(px, z_m)
    }

    /// Back-project a pixel onto the ground.
    pub fn court_from_image(&self, px: ImagePoint) -> Option<CourtPoint> {
        self.posed().court_from_image(px)
    }

    /// The camera with its rotation worked out once, for many projections.
    pub fn posed(&self) -> Posed {
        let world_from_camera = self.world_from_camera();
        Posed {
            camera: *self,
            world_from_camera,
            camera_from_world: world_from_camera.transpose(),
        }
    }

    /// The ground-plane homography `image_from_court` (ignores lens distortion):
    /// `[u, v, 1] ∝ H · [x, y, 1]`.
    pub fn image_from_court(&self) -> Homography {
        let r = self.world_from_camera().transpose();
        let t = -(r * self.centre());
        let m =
            self.intrinsics() * Matrix3::from_columns(&[r.column(0).into(), r.column(1).into(), t]);
        Homography::new(m / m[(2, 2)])
    }

    /// The horizon line in the image as `(a, b, c)` with `a·u + b·v + c = 0` (no distortion).
    pub fn horizon(&self) -> Vector3<f64> {
        let h = self.image_from_court().matrix();
        // Image of the line at infinity: H^-T · (0, 0, 1).
        h.try_inverse()
            .map(|inv| inv.transpose() * Vector3::new(0.0, 0.0, 1.0))
            .unwrap_or_else(Vector3::zeros)
    }

    /// True when the pixel lies inside the image.
    pub fn contains(&self, px: ImagePoint) -> bool {
        px.u >= -0.5
            && px.v >= -0.5
            && px.u <= f64::from(self.width) - 0.5
            && px.v <= f64::from(self.height) - 0.5
    }
}

/// A camera with its rotation worked out once: the projections of [`Camera`] (which are these)
/// without the rotation's three sines and cosines on every call, for loops over many points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Posed {
    /// The camera (private: the rotations below are worked out from it).
    camera: Camera,
    world_from_camera: Matrix3<f64>,
    camera_from_world: Matrix3<f64>,
}

/// A posed camera is its camera: its fields, and the methods it has no faster version of.
impl std::ops::Deref for Posed {
    type Target = Camera;

    fn deref(&self) -> &Camera {
        &self.camera
    }
}

impl Posed {
    /// Rotation `world_from_camera` (see [`Camera::world_from_camera`]), as worked out once.
    pub fn world_from_camera(&self) -> Matrix3<f64> {
        self.world_from_camera
    }

    /// Project a court-frame point (metres) to a pixel, or `None` when it lies behind the camera.
    pub fn project(&self, p_m: [f64; 3]) -> Option<ImagePoint> {
        let cam = &self.camera;
        let pc = self.camera_from_world * (Vector3::from(p_m) - cam.centre());
        if pc.z <= 1e-9 {
            return None;
        }
        let (xn, yn) = (pc.x / pc.z, pc.y / pc.z);
        // Past the fold of a barrel lens (where the distorted radius stops growing with the
        // undistorted one) the model folds far-off points back into view: none is seen there.
        if 1.0 + 3.0 * cam.k1 * (xn * xn + yn * yn) <= 0.0 {
            return None;
        }
        let (xd, yd) = cam.distort(xn, yn);
        Some(ImagePoint::new(
            cam.principal_px[0] + cam.focal_px * xd,
            cam.principal_px[1] + cam.focal_px * yd,
        ))
    }

    /// Project a ground point.
    pub fn project_ground(&self, p: CourtPoint) -> Option<ImagePoint> {
        self.project([p.x, p.y, 0.0])
    }

    /// The viewing ray through a pixel, as a unit direction in the court frame.
    pub fn ray(&self, px: ImagePoint) -> Vector3<f64> {
        let cam = &self.camera;
        let xd = (px.u - cam.principal_px[0]) / cam.focal_px;
        let yd = (px.v - cam.principal_px[1]) / cam.focal_px;
        let (x, y) = cam.undistort(xd, yd);
        (self.world_from_camera * Vector3::new(x, y, 1.0)).normalize()
    }

    /// Back-project a pixel onto the horizontal plane at height `z_m`, or `None` when the ray
    /// does not reach that plane in front of the camera.
    pub fn back_project(&self, px: ImagePoint, z_m: f64) -> Option<[f64; 3]> {
        let d = self.ray(px);
        let c = self.camera.centre();
        if d.z.abs() < 1e-12 {
            return None;
        }
        let s = (z_m - c.z) / d.z;
        (s > 0.0).then(|| {
            let p = c + d * s;
            [p.x, p.y, z_m]
        })
    }

    /// Back-project a pixel onto the ground.
    pub fn court_from_image(&self, px: ImagePoint) -> Option<CourtPoint> {
        self.back_project(px, 0.0)
            .map(|p| CourtPoint::new(p[0], p[1]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cam() -> Camera {
        let mut c = Camera::looking_at(1280, 720, [15.0, 4.0, 3.0], [5.0, 0.0, 0.0], 900.0);
        c.roll_deg = 3.0;
        c
    }

    /// The optical axis projects to the principal point and the target lies on it.
    #[test]
    fn target_projects_to_principal_point() {
        let c = Camera::looking_at(1280, 720, [15.0, 4.0, 3.0], [5.0, 0.0, 0.0], 900.0);
        let p = c.project([5.0, 0.0, 0.0]).unwrap();
        assert!(
            (p.u - 639.5).abs() < 1e-9 && (p.v - 359.5).abs() < 1e-9,
            "{p:?}"
        );
    }

    /// Rotation matrix is orthonormal and right-handed.
    #[test]
    fn rotation_is_orthonormal() {
        let r = cam().world_from_camera();
        let e = (r.transpose() * r - Matrix3::identity()).norm();
        assert!(e < 1e-12, "orthonormal");
        assert!((r.determinant() - 1.0).abs() < 1e-12, "right-handed");
    }

    /// pixel → court → pixel agrees to 1e-6 px, with and without distortion.
    #[test]
    fn round_trip_pixel_court_pixel() {
        for k1 in [0.0, -0.12, 0.05] {
            let mut c = cam();
            c.k1 = k1;
            for v in (400..720).step_by(37) {
                for u in (0..1280).step_by(53) {
                    let px = ImagePoint::new(f64::from(u), f64::from(v));
                    let g = c.court_from_image(px).unwrap();
                    let back = c.project_ground(g).unwrap();
                    assert!(back.distance(px) < 1e-6, "k1 {k1} {px:?} -> {back:?}");
                }
            }
        }
    }

    /// The homography agrees with the full projection for ground points.
    #[test]
    fn homography_matches_projection() {
        let c = cam();
        let h = c.image_from_court();
        for (x, y) in [(0.0, 0.0), (11.885, 5.485), (6.4, -4.115), (-11.885, 0.0)] {
            let a = c.project_ground(CourtPoint::new(x, y)).unwrap();
            let b = h.apply([x, y]).unwrap();
            assert!(
                a.distance(ImagePoint::new(b[0], b[1])) < 1e-6,
                "{a:?} vs {b:?}"
            );
            let g = h.inverse().unwrap().apply([a.u, a.v]).unwrap();
            assert!(
                (g[0] - x).abs() < 1e-9 && (g[1] - y).abs() < 1e-9,
                "inverse"
            );
        }
    }

    /// Points projected at a height back-project to that height.
    #[test]
    fn back_project_at_height() {
        let c = cam();
        let p = [7.0, 1.0, 0.0335];
        let px = c.project(p).unwrap();
        let q = c.back_project(px, 0.0335).unwrap();
        assert!(
            (q[0] - p[0]).abs() < 1e-9 && (q[1] - p[1]).abs() < 1e-9,
            "{q:?}"
        );
    }

    /// Points behind the camera do not project.
    #[test]
    fn behind_camera_is_none() {
        assert!(cam().project([30.0, 8.0, 1.0]).is_none(), "behind");
    }
}
