//! A deterministic, photo-like ray caster for court scenes.
//!
//! Every pixel's ray is intersected with the ground, the surrounding windscreen, trees and sky,
//! the net, and the objects (balls, players, robot). Lines are anti-aliased analytically: each
//! painted rectangle's coverage of the pixel is its overlap with a one-pixel box filter measured
//! along the image gradient of the court coordinate. Object pixels are super-sampled. Then come a
//! lighting gradient, a Gaussian blur, sensor noise and (optionally) JPEG compression — all
//! seeded, so one scene always gives the same bytes.

mod post;
mod shade;
mod shapes;

use post::*;
use shade::*;
use shapes::*;

use super::scene::{Player, Scene, Surface};
use crate::court::{self, Court, CourtLine, CourtPoint};
use crate::world::{Pose, BALL_RADIUS_M, MARKER_FRONT_RGB, MARKER_REAR_RGB, ROBOT_SIZE_M};
use image::{Rgb, RgbImage};
use nalgebra::{Matrix3, Vector3};
use rand::RngExt;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::OnceLock;

type V3 = Vector3<f64>;

/// Render a scene to an sRGB image.
pub fn render(scene: &Scene) -> RgbImage {
    let (w, h) = (scene.camera.width, scene.camera.height);
    let buf = trace_rect(scene, [0, 0, w, h]);
    let mut rng = ChaCha8Rng::seed_from_u64(scene.seed ^ 0x005e_ed0f_ba11);
    let img = finish(scene, buf, [0, 0, w, h], &mut rng);
    if let Some(q) = scene.jpeg_quality {
        let mut bytes = Vec::new();
        let enc = image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, q);
        if img.write_with_encoder(enc).is_ok() {
            if let Ok(dec) = image::load_from_memory_with_format(&bytes, image::ImageFormat::Jpeg) {
                return dec.to_rgb8();
            }
        }
    }
    img
}

/// Render only the pixels `rect = [u0, v0, u1, v1)` of the scene (clipped to the image), with the
/// same lighting, blur and sensor model as [`render`] but noise drawn from `noise_seed` and no JPEG.
/// Returns the patch and the clipped rectangle. The closed-loop simulator renders a static
/// background once and only the moving objects' rectangles per frame.
pub fn render_region(scene: &Scene, rect: [u32; 4], noise_seed: u64) -> (RgbImage, [u32; 4]) {
    let (w, h) = (scene.camera.width, scene.camera.height);
    let r = [
        rect[0].min(w),
        rect[1].min(h),
        rect[2].min(w),
        rect[3].min(h),
    ];
    if r[2] <= r[0] || r[3] <= r[1] {
        return (RgbImage::new(0, 0), [r[0], r[1], r[0], r[1]]);
    }
    // Blur needs the neighbours: trace a padded rectangle, crop after.
    let pad = if scene.blur_sigma_px > 0.05 {
        (scene.blur_sigma_px * 3.0).ceil() as u32 + 1
    } else {
        0
    };
    let p = [
        r[0].saturating_sub(pad),
        r[1].saturating_sub(pad),
        (r[2] + pad).min(w),
        (r[3] + pad).min(h),
    ];
    let buf = trace_rect(scene, p);
    let mut rng = ChaCha8Rng::seed_from_u64(noise_seed);
    let padded = finish(scene, buf, p, &mut rng);
    let patch =
        image::imageops::crop_imm(&padded, r[0] - p[0], r[1] - p[1], r[2] - r[0], r[3] - r[1])
            .to_image();
    (patch, r)
}

/// Linear RGB of the pixels in `rect = [u0, v0, u1, v1)`, row-major.
fn trace_rect(scene: &Scene, rect: [u32; 4]) -> Vec<[f32; 3]> {
    let ctx = Ctx::new(scene);
    let (rw, rh) = ((rect[2] - rect[0]) as usize, (rect[3] - rect[1]) as usize);
    let mut buf = vec![[0f32; 3]; rw * rh];
    let boxes = ctx.object_boxes();
    for v in rect[1]..rect[3] {
        for u in rect[0]..rect[2] {
            let (fu, fv) = (f64::from(u), f64::from(v));
            // Super-sample where objects are: the finest grid of the boxes that cover the pixel.
            let n = boxes
                .iter()
                .filter(|b| fu >= b.0[0] && fu <= b.0[2] && fv >= b.0[1] && fv <= b.0[3])
                .map(|b| b.1)
                .max()
                .unwrap_or(1);
            let c = if n > 1 {
                let mut acc = V3::zeros();
                for i in 0..n {
                    for j in 0..n {
                        let du = (f64::from(i) + 0.5) / f64::from(n) - 0.5;
                        let dv = (f64::from(j) + 0.5) / f64::from(n) - 0.5;
                        acc += ctx.trace(fu + du, fv + dv, 1.0 / f64::from(n));
                    }
                }
                acc / f64::from(n * n)
            } else {
                ctx.trace(fu, fv, 1.0)
            };
            let i = (v - rect[1]) as usize * rw + (u - rect[0]) as usize;
            buf[i] = [c.x as f32, c.y as f32, c.z as f32];
        }
    }
    buf
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Camera;

    /// A region rendered alone equals the same pixels of the full frame, but for sensor noise.
    #[test]
    fn region_matches_the_frame() {
        let cam = Camera::looking_at(200, 120, [15.0, 3.0, 3.0], [6.0, 0.0, 0.0], 150.0);
        let mut s = Scene::with_camera(cam, 3);
        s.noise_sigma = 0.0;
        s.jpeg_quality = None;
        s.blur_sigma_px = 0.8;
        let full = render(&s);
        let (patch, r) = render_region(&s, [40, 30, 120, 90], 1);
        assert_eq!(r, [40, 30, 120, 90]);
        for (x, y, p) in patch.enumerate_pixels() {
            let q = full.get_pixel(x + r[0], y + r[1]);
            for k in 0..3 {
                assert!((i32::from(p[k]) - i32::from(q[k])).abs() <= 1, "({x},{y})");
            }
        }
    }

    /// Rendering is deterministic for a seed.
    #[test]
    fn deterministic() {
        let cam = Camera::looking_at(160, 90, [15.0, 3.0, 3.0], [6.0, 0.0, 0.0], 120.0);
        let s = Scene::with_camera(cam, 7);
        assert_eq!(render(&s).as_raw(), render(&s).as_raw());
    }

    /// Capsule hits at the expected distance.
    #[test]
    fn capsule_intersection() {
        let c = Capsule {
            a: V3::new(5.0, 0.0, 0.0),
            b: V3::new(5.0, 0.0, 2.0),
            r: 0.5,
            part: Part::Leg,
        };
        let (t, n) = hit_capsule(&V3::new(0.0, 0.0, 1.0), &V3::new(1.0, 0.0, 0.0), &c).unwrap();
        assert!((t - 4.5).abs() < 1e-9, "t {t}");
        assert!((n.x + 1.0).abs() < 1e-9, "normal {n:?}");
        assert!(hit_capsule(&V3::new(0.0, 2.0, 1.0), &V3::new(1.0, 0.0, 0.0), &c).is_none());
    }
}
