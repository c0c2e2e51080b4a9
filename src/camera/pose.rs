//! A camera's pose and focal length from its ground homography.

use super::Camera;
use nalgebra::{Matrix3, Vector3};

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
