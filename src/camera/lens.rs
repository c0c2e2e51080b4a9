//! The radial distortion model of the line fit.
//!
//! `p_d = c + (p_u − c)(1 + κ r_u²)` with `r_u` the undistorted radius over `radius_px` (the
//! half-diagonal), about the image centre `c` (the principal point of
//! [`super::camera_from_homography`]). With `f` the focal length, the camera's
//! `k1 = κ (f / radius_px)²`. The plumb-line estimate of κ is in
//! [`crate::calibration::plumb_line`].

/// The fit's radial distortion model (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Lens {
    /// Centre of distortion, pixels.
    pub centre_px: [f64; 2],
    /// Radius normalising κ (half the image diagonal), pixels.
    pub radius_px: f64,
}

impl Lens {
    /// The model about the centre of a `width × height` image.
    pub fn centred(width: u32, height: u32) -> Self {
        let (w, h) = (f64::from(width), f64::from(height));
        Self {
            centre_px: [(w - 1.0) / 2.0, (h - 1.0) / 2.0],
            radius_px: 0.5 * w.hypot(h),
        }
    }

    /// A pixel's offset from the centre, over the radius.
    fn normalised(&self, p: [f64; 2]) -> [f64; 2] {
        [
            (p[0] - self.centre_px[0]) / self.radius_px,
            (p[1] - self.centre_px[1]) / self.radius_px,
        ]
    }

    /// The pixel at normalised offset `d` scaled by `s`.
    fn pixel(&self, d: [f64; 2], s: f64) -> [f64; 2] {
        [
            self.centre_px[0] + d[0] * s * self.radius_px,
            self.centre_px[1] + d[1] * s * self.radius_px,
        ]
    }

    /// `r_u / r_d` at distorted radius² `rd2` (over the half-diagonal): the root `s` of
    /// `s (1 + κ r_d² s²) = 1` nearest 1 (Newton). None past the fold of a barrel lens, where no
    /// undistorted radius maps to `r_d`.
    fn undistort_scale(kappa: f64, rd2: f64) -> Option<f64> {
        if kappa == 0.0 {
            return Some(1.0);
        }
        let a = kappa * rd2;
        let mut s: f64 = 1.0;
        for _ in 0..20 {
            let g = s * (1.0 + a * s * s) - 1.0;
            let dg = 1.0 + 3.0 * a * s * s;
            if dg <= 1e-3 {
                return None;
            }
            let step = g / dg;
            s -= step;
            if step.abs() < 1e-13 {
                break;
            }
        }
        (s > 0.2 && s < 5.0 && (s * (1.0 + a * s * s) - 1.0).abs() < 1e-9).then_some(s)
    }

    /// Remove distortion `kappa` from a pixel; None past the fold of a barrel lens.
    pub fn try_undistort(&self, kappa: f64, p: [f64; 2]) -> Option<[f64; 2]> {
        let d = self.normalised(p);
        let s = Self::undistort_scale(kappa, d[0] * d[0] + d[1] * d[1])?;
        Some(self.pixel(d, s))
    }

    /// Remove distortion `kappa` from a pixel (a pixel past the fold is left where it is).
    pub fn undistort(&self, kappa: f64, p: [f64; 2]) -> [f64; 2] {
        self.try_undistort(kappa, p).unwrap_or(p)
    }

    /// Apply distortion `kappa` to an undistorted pixel.
    pub fn distort(&self, kappa: f64, p: [f64; 2]) -> [f64; 2] {
        if kappa == 0.0 {
            return p;
        }
        let d = self.normalised(p);
        self.pixel(d, 1.0 + kappa * (d[0] * d[0] + d[1] * d[1]))
    }

    /// [`Self::distort`], or None past the fold of a barrel lens (where the distorted radius
    /// stops growing with the undistorted one, and points far outside the view would fold back
    /// into it).
    pub fn try_distort(&self, kappa: f64, p: [f64; 2]) -> Option<[f64; 2]> {
        if kappa == 0.0 {
            return Some(p);
        }
        let d = self.normalised(p);
        let r2 = d[0] * d[0] + d[1] * d[1];
        (1.0 + 3.0 * kappa * r2 > 1e-3).then(|| self.pixel(d, 1.0 + kappa * r2))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Undistort inverts distort across the image for barrel and pincushion κ, and a point past
    /// a barrel lens's fold has no undistorted position.
    #[test]
    fn undistort_inverts_distort() {
        let lens = Lens::centred(1920, 1080);
        for kappa in [-0.3, -0.1, 0.0, 0.1] {
            for (u, v) in [(0.0, 0.0), (1919.0, 1079.0), (400.0, 900.0), (960.0, 540.0)] {
                let p = [u * 0.8 + 96.0, v * 0.8 + 54.0];
                let d = lens.distort(kappa, p);
                let back = lens.try_undistort(kappa, d).expect("inside the fold");
                assert!(
                    (back[0] - p[0]).hypot(back[1] - p[1]) < 1e-6,
                    "κ {kappa} {p:?}"
                );
            }
        }
        // κ r² < −4/27 has no root: the corner of a −0.3 lens.
        assert!(lens.try_undistort(-0.3, [0.0, 0.0]).is_none());
    }
}
