//! A deterministic, photo-like ray caster for court scenes.
//!
//! Every pixel's ray is intersected with the ground, the surrounding windscreen, trees and sky,
//! the net, and the objects (balls, players, robot). Lines are anti-aliased analytically: each
//! painted rectangle's coverage of the pixel is its overlap with a one-pixel box filter measured
//! along the image gradient of the court coordinate. Object pixels are super-sampled. Then come a
//! lighting gradient, a Gaussian blur, sensor noise and (optionally) JPEG compression — all
//! seeded, so one scene always gives the same bytes.

use super::scene::{
    Player, RobotPose, Scene, Surface, BALL_RADIUS_M, MARKER_FRONT_RGB, MARKER_REAR_RGB,
    ROBOT_SIZE_M,
};
use crate::court::{self, Court, CourtLine, CourtPoint};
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

/// Lighting gradient, blur, noise and quantisation of the pixels in `rect` (image coordinates of
/// the full frame, so the gradient and vignette match across patches).
fn finish(scene: &Scene, mut buf: Vec<[f32; 3]>, rect: [u32; 4], rng: &mut ChaCha8Rng) -> RgbImage {
    let (fw, fh) = (scene.camera.width as f64, scene.camera.height as f64);
    let (w, h) = ((rect[2] - rect[0]) as usize, (rect[3] - rect[1]) as usize);
    // The gradient comes from the scene seed, not the noise stream, so patches match the frame.
    let mut grng = ChaCha8Rng::seed_from_u64(scene.seed ^ 0x0000_97ad_1e17);
    let gx: f64 = grng.random_range(-0.06..0.06);
    let gy: f64 = grng.random_range(-0.04..0.04);
    for y in 0..h {
        for x in 0..w {
            let nx = (x + rect[0] as usize) as f64 / fw - 0.5;
            let ny = (y + rect[1] as usize) as f64 / fh - 0.5;
            let vignette = 1.0 - 0.12 * (nx * nx + ny * ny);
            let g = (scene.exposure * (1.0 + gx * nx * 2.0 + gy * ny * 2.0) * vignette) as f32;
            for c in &mut buf[y * w + x] {
                *c *= g;
            }
        }
    }
    if scene.blur_sigma_px > 0.05 {
        gaussian_blur(&mut buf, w, h, scene.blur_sigma_px);
    }
    let mut img = RgbImage::new(w as u32, h as u32);
    let sigma = scene.noise_sigma as f32;
    for (i, px) in img.pixels_mut().enumerate() {
        let c = buf[i];
        let mut out = [0u8; 3];
        for k in 0..3 {
            // Box–Muller would be exact; a sum of uniforms is close enough for sensor noise.
            let n: f32 =
                (rng.random::<f32>() + rng.random::<f32>() + rng.random::<f32>() - 1.5) * 2.0;
            let s = linear_to_srgb(c[k]) * 255.0 + n * sigma;
            out[k] = s.round().clamp(0.0, 255.0) as u8;
        }
        *px = Rgb(out);
    }
    img
}

fn gaussian_blur(buf: &mut [[f32; 3]], w: usize, h: usize, sigma: f64) {
    let r = (sigma * 3.0).ceil() as isize;
    let k: Vec<f32> = (-r..=r)
        .map(|i| (-(i * i) as f64 / (2.0 * sigma * sigma)).exp() as f32)
        .collect();
    let s: f32 = k.iter().sum();
    let k: Vec<f32> = k.iter().map(|v| v / s).collect();
    let mut tmp = vec![[0f32; 3]; w * h];
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0f32; 3];
            for (j, kv) in k.iter().enumerate() {
                let xx = (x as isize + j as isize - r).clamp(0, w as isize - 1) as usize;
                let p = buf[y * w + xx];
                for c in 0..3 {
                    acc[c] += kv * p[c];
                }
            }
            tmp[y * w + x] = acc;
        }
    }
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0f32; 3];
            for (j, kv) in k.iter().enumerate() {
                let yy = (y as isize + j as isize - r).clamp(0, h as isize - 1) as usize;
                let p = tmp[yy * w + x];
                for c in 0..3 {
                    acc[c] += kv * p[c];
                }
            }
            buf[y * w + x] = acc;
        }
    }
}

fn srgb_to_linear_exact(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn linear_to_srgb_exact(c: f64) -> f64 {
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

const SRGB_LUT_SIZE: usize = 16384;

/// Linear → sRGB (0–1) through a table: `powf` per channel per pixel dominated the render time.
fn linear_to_srgb(c: f32) -> f32 {
    static LUT: OnceLock<Vec<f32>> = OnceLock::new();
    let lut = LUT.get_or_init(|| {
        (0..=SRGB_LUT_SIZE)
            .map(|i| linear_to_srgb_exact(i as f64 / SRGB_LUT_SIZE as f64) as f32)
            .collect()
    });
    let x = c.clamp(0.0, 1.0) * SRGB_LUT_SIZE as f32;
    let i = (x as usize).min(SRGB_LUT_SIZE - 1);
    let f = x - i as f32;
    lut[i] * (1.0 - f) + lut[i + 1] * f
}

fn lin(c: [u8; 3]) -> V3 {
    static LUT: OnceLock<[f64; 256]> = OnceLock::new();
    let lut = LUT.get_or_init(|| std::array::from_fn(|i| srgb_to_linear_exact(i as f64 / 255.0)));
    V3::new(lut[c[0] as usize], lut[c[1] as usize], lut[c[2] as usize])
}

/// Smooth value noise in [−1, 1] on a 2-D lattice of unit spacing.
fn value_noise(seed: u64, x: f64, y: f64) -> f64 {
    let (xi, yi) = (x.floor(), y.floor());
    let (fx, fy) = (x - xi, y - yi);
    let (sx, sy) = (fx * fx * (3.0 - 2.0 * fx), fy * fy * (3.0 - 2.0 * fy));
    let h = |i: f64, j: f64| -> f64 {
        let mut z = seed
            ^ ((i as i64 as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
            ^ ((j as i64 as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F));
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let a = h(xi, yi) + (h(xi + 1.0, yi) - h(xi, yi)) * sx;
    let b = h(xi, yi + 1.0) + (h(xi + 1.0, yi + 1.0) - h(xi, yi + 1.0)) * sx;
    a + (b - a) * sy
}

/// What a ray hit first.
enum Hit {
    Ground(CourtPoint),
    Surround(V3),
    Colour(V3),
}

/// A primitive of a player's body.
#[derive(Clone, Copy)]
struct Capsule {
    a: V3,
    b: V3,
    r: f64,
    part: Part,
}

#[derive(Clone, Copy, PartialEq)]
enum Part {
    Leg,
    Shoe,
    Torso,
    Arm,
    Head,
}

struct Body {
    caps: Vec<Capsule>,
    player: Player,
    centre: V3,
    radius: f64,
}

fn body(p: &Player) -> Body {
    let h = p.height_m;
    let s = h / 1.8;
    let (sf, cf) = p.facing_deg.to_radians().sin_cos();
    let fwd = V3::new(cf, sf, 0.0);
    let lat = V3::new(-sf, cf, 0.0);
    let base = V3::new(p.feet_m.x, p.feet_m.y, 0.0);
    let at = |f: f64, l: f64, z: f64| base + fwd * f + lat * l + V3::new(0.0, 0.0, z);
    let mut caps = Vec::new();
    for side in [-1.0, 1.0] {
        let foot = 0.12 * s * side;
        caps.push(Capsule {
            a: at(0.0, foot, 0.07 * h),
            b: at(0.0, 0.09 * s * side, 0.50 * h),
            r: 0.068 * s,
            part: Part::Leg,
        });
        caps.push(Capsule {
            a: at(-0.05 * s, foot, 0.035 * h),
            b: at(0.13 * s, foot, 0.035 * h),
            r: 0.04 * s,
            part: Part::Shoe,
        });
        caps.push(Capsule {
            a: at(0.0, 0.075 * s * side, 0.54 * h),
            b: at(0.0, 0.085 * s * side, 0.77 * h),
            r: 0.10 * s,
            part: Part::Torso,
        });
        caps.push(Capsule {
            a: at(0.0, 0.20 * s * side, 0.80 * h),
            b: at(0.06 * s, 0.25 * s * side, 0.47 * h),
            r: 0.042 * s,
            part: Part::Arm,
        });
    }
    caps.push(Capsule {
        a: at(0.0, 0.0, 0.80 * h),
        b: at(0.0, 0.0, 0.86 * h),
        r: 0.05 * s,
        part: Part::Arm,
    });
    caps.push(Capsule {
        a: at(0.0, 0.0, 0.925 * h),
        b: at(0.0, 0.0, 0.94 * h),
        r: 0.10 * s,
        part: Part::Head,
    });
    Body {
        caps,
        player: *p,
        centre: base + V3::new(0.0, 0.0, 0.5 * h),
        radius: 0.5 * h + 0.15,
    }
}

/// Ray–capsule intersection (nearest positive distance) and the surface normal.
fn hit_capsule(o: &V3, d: &V3, c: &Capsule) -> Option<(f64, V3)> {
    let ba = c.b - c.a;
    let oa = o - c.a;
    let baba = ba.dot(&ba);
    let bard = ba.dot(d);
    let baoa = ba.dot(&oa);
    let rdoa = d.dot(&oa);
    let oaoa = oa.dot(&oa);
    let a = baba - bard * bard;
    let b = baba * rdoa - baoa * bard;
    let cc = baba * oaoa - baoa * baoa - c.r * c.r * baba;
    let h = b * b - a * cc;
    if h < 0.0 {
        return None;
    }
    let t = (-b - h.sqrt()) / a;
    let y = baoa + t * bard;
    let t = if y > 0.0 && y < baba && a.abs() > 1e-12 {
        t
    } else {
        let oc = if y <= 0.0 { oa } else { o - c.b };
        let b = d.dot(&oc);
        let cc = oc.dot(&oc) - c.r * c.r;
        let h = b * b - cc;
        if h <= 0.0 {
            return None;
        }
        -b - h.sqrt()
    };
    if t <= 1e-6 {
        return None;
    }
    let p = o + d * t;
    let k = ((p - c.a).dot(&ba) / baba).clamp(0.0, 1.0);
    let n = (p - (c.a + ba * k)).normalize();
    Some((t, n))
}

fn hit_sphere(o: &V3, d: &V3, c: &V3, r: f64) -> Option<(f64, V3)> {
    let oc = o - c;
    let b = oc.dot(d);
    let cc = oc.dot(&oc) - r * r;
    let h = b * b - cc;
    if h < 0.0 {
        return None;
    }
    let t = -b - h.sqrt();
    (t > 1e-6).then(|| (t, (o + d * t - c) / r))
}

/// Ray against the robot's box; returns distance, normal and the hit point in the box frame.
fn hit_robot(o: &V3, d: &V3, r: &RobotPose) -> Option<(f64, V3, V3)> {
    let (s, c) = r.heading_deg.to_radians().sin_cos();
    let to_local = Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0);
    let lo = to_local * (o - V3::new(r.position_m.x, r.position_m.y, 0.0));
    let ld = to_local * d;
    let half = V3::new(
        ROBOT_SIZE_M[0] / 2.0,
        ROBOT_SIZE_M[1] / 2.0,
        ROBOT_SIZE_M[2] / 2.0,
    );
    let lo = lo - V3::new(0.0, 0.0, half.z);
    let (mut tmin, mut tmax) = (f64::MIN, f64::MAX);
    let mut axis = 0;
    for k in 0..3 {
        if ld[k].abs() < 1e-12 {
            if lo[k].abs() > half[k] {
                return None;
            }
            continue;
        }
        let t1 = (-half[k] - lo[k]) / ld[k];
        let t2 = (half[k] - lo[k]) / ld[k];
        let (a, b) = if t1 < t2 { (t1, t2) } else { (t2, t1) };
        if a > tmin {
            tmin = a;
            axis = k;
        }
        tmax = tmax.min(b);
    }
    if tmin > tmax || tmin <= 1e-6 {
        return None;
    }
    let mut n_local = V3::zeros();
    n_local[axis] = -ld[axis].signum();
    let n = to_local.transpose() * n_local;
    Some((tmin, n, lo + ld * tmin))
}

struct Ctx<'a> {
    scene: &'a Scene,
    world_from_cam: Matrix3<f64>,
    centre: V3,
    court_from_image: Matrix3<f64>,
    lines: Vec<CourtLine>,
    bodies: Vec<Body>,
    sun: V3,
    wall: [f64; 2],
    court_rgb: V3,
    runoff_rgb: V3,
    line_rgb: V3,
}

impl<'a> Ctx<'a> {
    fn new(scene: &'a Scene) -> Self {
        let cam = &scene.camera;
        let (sa, ca) = scene.sun_azimuth_deg.to_radians().sin_cos();
        let (se, ce) = scene.sun_elevation_deg.to_radians().sin_cos();
        let (court_rgb, runoff_rgb, line_rgb) = match scene.surface {
            Surface::HardBlue => ([38, 88, 150], [46, 112, 78], [238, 240, 240]),
            Surface::HardGreen => ([62, 122, 84], [44, 86, 66], [240, 240, 236]),
            Surface::Clay => ([184, 92, 52], [176, 88, 50], [236, 232, 222]),
            Surface::Grass => ([78, 140, 62], [70, 128, 56], [242, 244, 238]),
        };
        let inv = cam
            .image_from_court()
            .matrix()
            .try_inverse()
            .unwrap_or_else(Matrix3::identity);
        Self {
            scene,
            world_from_cam: cam.world_from_camera(),
            centre: cam.centre(),
            court_from_image: inv,
            lines: scene.court.lines(),
            bodies: scene.players.iter().map(body).collect(),
            sun: V3::new(ce * ca, ce * sa, se),
            wall: [
                (court::HALF_LENGTH_M + 6.5).max(cam.position_m[0].abs() + 1.5),
                (court::HALF_WIDTH_DOUBLES_M + 4.0).max(cam.position_m[1].abs() + 1.5),
            ],
            court_rgb: lin(court_rgb),
            runoff_rgb: lin(runoff_rgb),
            line_rgb: lin(line_rgb),
        }
    }

    /// Image boxes `[u0, v0, u1, v1]` of everything that is super-sampled, with the number of
    /// samples per pixel side.
    fn object_boxes(&self) -> Vec<([f64; 4], u32)> {
        let cam = &self.scene.camera;
        let mut out = Vec::new();
        let mut add = |pts: &[[f64; 3]], n: u32| {
            let mut b = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
            for p in pts {
                if let Some(q) = cam.project(*p) {
                    b = [b[0].min(q.u), b[1].min(q.v), b[2].max(q.u), b[3].max(q.v)];
                } else {
                    return;
                }
            }
            out.push(([b[0] - 2.0, b[1] - 2.0, b[2] + 2.0, b[3] + 2.0], n));
        };
        let cube = |c: [f64; 3], r: f64, zr: f64| -> Vec<[f64; 3]> {
            let mut v = Vec::new();
            for dx in [-r, r] {
                for dy in [-r, r] {
                    for dz in [-zr, zr] {
                        v.push([c[0] + dx, c[1] + dy, (c[2] + dz).max(0.0)]);
                    }
                }
            }
            v
        };
        for b in &self.scene.balls {
            add(
                &cube(
                    [b.x, b.y, BALL_RADIUS_M],
                    BALL_RADIUS_M * 1.5,
                    BALL_RADIUS_M * 1.5,
                ),
                3,
            );
        }
        for b in &self.bodies {
            add(
                &cube(
                    [
                        b.player.feet_m.x,
                        b.player.feet_m.y,
                        b.player.height_m / 2.0,
                    ],
                    0.4,
                    b.player.height_m / 2.0 + 0.05,
                ),
                2,
            );
        }
        if let Some(r) = &self.scene.robot {
            add(
                &cube(
                    [r.position_m.x, r.position_m.y, ROBOT_SIZE_M[2] / 2.0],
                    0.2,
                    0.1,
                ),
                1,
            );
        }
        if self.scene.net {
            // The net band in slices along y, so a wide net does not super-sample the sky.
            let n = 12;
            for i in 0..n {
                let y0 = -court::NET_POST_Y_M - 0.1
                    + 2.0 * (court::NET_POST_Y_M + 0.1) * f64::from(i) / f64::from(n);
                let y1 = y0 + 2.0 * (court::NET_POST_Y_M + 0.1) / f64::from(n);
                let mut pts = Vec::new();
                for y in [y0, y1] {
                    for z in [0.0, court::NET_HEIGHT_POST_M + 0.02] {
                        pts.push([0.0, y, z]);
                    }
                }
                add(&pts, 2);
            }
        }
        out
    }

    /// The colour (linear RGB) seen through pixel position `(u, v)`; `scale` is the size of the
    /// sample footprint in pixels (1 for a whole pixel).
    fn trace(&self, u: f64, v: f64, scale: f64) -> V3 {
        let cam = &self.scene.camera;
        let xd = (u - cam.principal_px[0]) / cam.focal_px;
        let yd = (v - cam.principal_px[1]) / cam.focal_px;
        let (xn, yn) = cam.undistort(xd, yd);
        let d = (self.world_from_cam * V3::new(xn, yn, 1.0)).normalize();
        let o = self.centre;
        let hit = self.first_hit(&o, &d);
        match hit {
            Hit::Ground(g) => {
                // Undistorted pixel coordinates for the footprint derivative.
                let uu = cam.principal_px[0] + cam.focal_px * xn;
                let vu = cam.principal_px[1] + cam.focal_px * yn;
                let base = self.ground_colour(g, uu, vu, scale);
                base * self.shadow(&V3::new(g.x, g.y, 0.0))
            }
            Hit::Surround(c) | Hit::Colour(c) => c,
        }
    }

    fn first_hit(&self, o: &V3, d: &V3) -> Hit {
        let mut best_t;
        let mut best: Option<Hit>;
        // Ground.
        let t_ground = if d.z < -1e-12 { -o.z / d.z } else { f64::MAX };
        // Enclosure walls.
        let mut t_wall = f64::MAX;
        for k in 0..2 {
            if d[k].abs() > 1e-12 {
                let lim = if d[k] > 0.0 {
                    self.wall[k]
                } else {
                    -self.wall[k]
                };
                t_wall = t_wall.min((lim - o[k]) / d[k]);
            }
        }
        if t_ground < t_wall {
            best_t = t_ground;
            let g = o + d * t_ground;
            best = Some(Hit::Ground(CourtPoint::new(g.x, g.y)));
        } else {
            best_t = t_wall;
            let p = o + d * t_wall;
            best = Some(Hit::Surround(self.surround_colour(&p, d)));
        }
        // Balls.
        for b in &self.scene.balls {
            let c = V3::new(b.x, b.y, BALL_RADIUS_M);
            if let Some((t, n)) = hit_sphere(o, d, &c, BALL_RADIUS_M) {
                if t < best_t {
                    best_t = t;
                    let p = o + d * t;
                    let fuzz = 1.0
                        + 0.05
                            * value_noise(self.scene.seed, p.x * 900.0, p.y * 900.0 + p.z * 700.0);
                    let col = lin([214, 255, 28]) * fuzz;
                    best = Some(Hit::Colour(self.shade(col, &n, &p)));
                }
            }
        }
        // Players.
        for body in &self.bodies {
            if hit_sphere(o, d, &body.centre, body.radius).is_none()
                && (o - body.centre).norm() > body.radius
            {
                continue;
            }
            for c in &body.caps {
                if let Some((t, n)) = hit_capsule(o, d, c) {
                    if t < best_t {
                        best_t = t;
                        let p = o + d * t;
                        let col = self.body_colour(&body.player, c.part, &p, &n);
                        best = Some(Hit::Colour(self.shade(col, &n, &p)));
                    }
                }
            }
        }
        // Robot.
        if let Some(r) = self.scene.robot.as_ref().filter(|r| {
            hit_sphere(o, d, &V3::new(r.position_m.x, r.position_m.y, 0.07), 0.2).is_some()
        }) {
            if let Some((t, n, local)) = hit_robot(o, d, r) {
                if t < best_t {
                    best_t = t;
                    let p = o + d * t;
                    let col = if n.z > 0.5 {
                        let edge = ROBOT_SIZE_M[0] / 2.0 - 0.015;
                        if local.x.abs() > edge || local.y.abs() > ROBOT_SIZE_M[1] / 2.0 - 0.015 {
                            lin([60, 60, 64])
                        } else if local.x > 0.0 {
                            lin(MARKER_FRONT_RGB)
                        } else {
                            lin(MARKER_REAR_RGB)
                        }
                    } else {
                        lin([70, 70, 76])
                    };
                    best = Some(Hit::Colour(self.shade(col, &n, &p)));
                }
            }
        }
        // Net and posts.
        if self.scene.net {
            for post_y in [-court::NET_POST_Y_M, court::NET_POST_Y_M] {
                let cap = Capsule {
                    a: V3::new(0.0, post_y, 0.0),
                    b: V3::new(0.0, post_y, court::NET_HEIGHT_POST_M + 0.03),
                    r: 0.04,
                    part: Part::Leg,
                };
                if let Some((t, n)) = hit_capsule(o, d, &cap) {
                    if t < best_t {
                        best_t = t;
                        let p = o + d * t;
                        best = Some(Hit::Colour(self.shade(lin([40, 70, 55]), &n, &p)));
                    }
                }
            }
            if d.x.abs() > 1e-12 {
                let t = -o.x / d.x;
                if t > 1e-6 && t < best_t {
                    let p = o + d * t;
                    if let Some(top) = Court::net_height_m(p.y) {
                        if p.z >= 0.0 && p.z <= top {
                            let tape = p.z > top - 0.06;
                            let strap = p.y.abs() < 0.025;
                            let white = self.shade(
                                lin([235, 235, 232]),
                                &V3::new(-d.x.signum(), 0.0, 0.2).normalize(),
                                &p,
                            );
                            if tape || strap {
                                best = Some(Hit::Colour(white));
                            } else {
                                // Mesh: dark and partly see-through.
                                let behind = match best.take() {
                                    Some(Hit::Ground(g)) => self.ground_colour_far(g),
                                    Some(Hit::Surround(c) | Hit::Colour(c)) => c,
                                    None => V3::zeros(),
                                };
                                let mesh = lin([18, 20, 22]);
                                best = Some(Hit::Colour(behind * 0.45 + mesh * 0.55));
                            }
                        }
                    }
                }
            }
        }
        best.unwrap_or(Hit::Colour(V3::zeros()))
    }

    fn body_colour(&self, p: &Player, part: Part, pt: &V3, n: &V3) -> V3 {
        let z = pt.z / p.height_m;
        let c = match part {
            Part::Shoe => [235, 235, 235],
            Part::Leg => {
                if z > 0.36 {
                    p.shorts
                } else if z < 0.12 {
                    [240, 240, 240]
                } else {
                    p.skin
                }
            }
            Part::Torso => p.shirt,
            Part::Arm => {
                if z > 0.70 && z < 0.85 {
                    p.shirt
                } else {
                    p.skin
                }
            }
            Part::Head => {
                if n.z > 0.25 {
                    p.hair
                } else {
                    p.skin
                }
            }
        };
        lin(c)
    }

    /// Lambert plus sky light, with cast shadows.
    fn shade(&self, albedo: V3, n: &V3, p: &V3) -> V3 {
        let direct = n.dot(&self.sun).max(0.0) * self.shadow(p);
        albedo * (0.38 + 0.85 * direct)
    }

    /// 1 in the sun, darker in the shadow of a player, the robot or a ball.
    fn shadow(&self, p: &V3) -> f64 {
        let o = p + self.sun * 1e-4;
        for body in &self.bodies {
            // Quick reject: distance from the body's axis line along the sun ray.
            let oc = body.centre - o;
            let along = oc.dot(&self.sun);
            if along < -body.radius || (oc - self.sun * along).norm() > body.radius {
                continue;
            }
            for c in &body.caps {
                if hit_capsule(&o, &self.sun, c).is_some() {
                    return 0.42;
                }
            }
        }
        // Balls and robot cast shadows only within a metre of themselves.
        for b in &self.scene.balls {
            if (p.x - b.x).abs() < 1.0
                && (p.y - b.y).abs() < 1.0
                && hit_sphere(
                    &o,
                    &self.sun,
                    &V3::new(b.x, b.y, BALL_RADIUS_M),
                    BALL_RADIUS_M,
                )
                .is_some()
            {
                return 0.42;
            }
        }
        if let Some(r) = &self.scene.robot {
            if (p.x - r.position_m.x).abs() < 1.0
                && (p.y - r.position_m.y).abs() < 1.0
                && hit_robot(&o, &self.sun, r).is_some()
            {
                return 0.42;
            }
        }
        1.0
    }

    fn surround_colour(&self, p: &V3, d: &V3) -> V3 {
        let seed = self.scene.seed;
        let az = p.y.atan2(p.x);
        let tree_top = 6.0
            + 2.5 * value_noise(seed ^ 7, az * 6.0, 0.0)
            + 0.3 * value_noise(seed ^ 9, az * 25.0, 0.0);
        if p.z < 3.2 {
            let along = if p.x.abs() > p.y.abs() { p.y } else { p.x };
            let n = 0.08 * value_noise(seed ^ 3, along * 2.0, p.z * 2.0)
                + 0.05 * value_noise(seed ^ 4, along * 15.0, p.z * 15.0);
            let post = ((along / 3.0).fract().abs() < 0.02) as u8 as f64;
            lin([26, 66, 46]) * (1.0 + n) * (1.0 - 0.4 * post)
        } else if p.z < tree_top {
            let n = 0.25 * value_noise(seed ^ 5, az * 80.0, p.z * 3.0);
            lin([38, 70, 34]) * (1.0 + n)
        } else {
            let el = d.z.max(0.0);
            lin([205, 222, 240]) * (1.0 - el) + lin([105, 155, 220]) * el
        }
    }

    fn surface_colour(&self, g: CourtPoint) -> V3 {
        let inside = g.x.abs() <= court::HALF_LENGTH_M && g.y.abs() <= court::HALF_WIDTH_DOUBLES_M;
        let mut c = if inside {
            self.court_rgb
        } else {
            self.runoff_rgb
        };
        let seed = self.scene.seed;
        let n = 0.05 * value_noise(seed, g.x * 0.4, g.y * 0.4)
            + 0.03 * value_noise(seed ^ 1, g.x * 3.0, g.y * 3.0)
            + 0.02 * value_noise(seed ^ 2, g.x * 25.0, g.y * 25.0);
        if self.scene.surface == Surface::Grass {
            let stripe = ((g.x / 1.6).floor() as i64).rem_euclid(2) as f64;
            c *= 0.93 + 0.1 * stripe;
        }
        c * (1.0 + n)
    }

    fn ground_colour_far(&self, g: CourtPoint) -> V3 {
        let mut c = self.surface_colour(g);
        if self.scene.court.on_line(g) {
            c = self.line_rgb;
        }
        c * self.shadow(&V3::new(g.x, g.y, 0.0))
    }

    /// Ground colour with analytically anti-aliased lines; `(u, v)` are undistorted pixel
    /// coordinates of the sample, `scale` its footprint in pixels.
    fn ground_colour(&self, g: CourtPoint, u: f64, v: f64, scale: f64) -> V3 {
        let m = &self.court_from_image;
        let p = m * V3::new(u, v, 1.0);
        let p2 = p.z * p.z;
        let dxdu = (m[(0, 0)] * p.z - p.x * m[(2, 0)]) / p2;
        let dxdv = (m[(0, 1)] * p.z - p.x * m[(2, 1)]) / p2;
        let dydu = (m[(1, 0)] * p.z - p.y * m[(2, 0)]) / p2;
        let dydv = (m[(1, 1)] * p.z - p.y * m[(2, 1)]) / p2;
        let gx = dxdu.hypot(dxdv) * scale;
        let gy = dydu.hypot(dydv) * scale;
        let mut cover_none = 1.0;
        for l in &self.lines {
            if g.x < l.min.x - gx || g.x > l.max.x + gx || g.y < l.min.y - gy || g.y > l.max.y + gy
            {
                continue;
            }
            let cx = overlap((l.min.x - g.x) / gx, (l.max.x - g.x) / gx);
            let cy = overlap((l.min.y - g.y) / gy, (l.max.y - g.y) / gy);
            cover_none *= 1.0 - (cx * cy).clamp(0.0, 1.0);
        }
        let cover = 1.0 - cover_none;
        let base = self.surface_colour(g);
        let seed = self.scene.seed;
        let line = self.line_rgb * (1.0 + 0.03 * value_noise(seed ^ 11, g.x * 6.0, g.y * 6.0));
        base * (1.0 - cover) + line * cover
    }
}

/// Overlap of `[a, b]` (pixel units, relative to the sample centre) with `[−0.5, 0.5]`.
fn overlap(a: f64, b: f64) -> f64 {
    (b.min(0.5) - a.max(-0.5)).max(0.0)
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
