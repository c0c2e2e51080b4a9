//! Post-processing: the lighting gradient, the blur, sensor noise, sRGB conversion and the
//! seeded value noise of the textures.

use super::*;

/// Lighting gradient, blur, noise and quantisation of the pixels in `rect` (image coordinates of
/// the full frame, so the gradient and vignette match across patches).
pub(super) fn finish(
    scene: &Scene,
    mut buf: Vec<[f32; 3]>,
    rect: [u32; 4],
    rng: &mut ChaCha8Rng,
) -> RgbImage {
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

pub(super) fn gaussian_blur(buf: &mut [[f32; 3]], w: usize, h: usize, sigma: f64) {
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

pub(super) fn srgb_to_linear_exact(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

pub(super) fn linear_to_srgb_exact(c: f64) -> f64 {
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

pub(super) const SRGB_LUT_SIZE: usize = 16384;

/// Linear → sRGB (0–1) through a table: `powf` per channel per pixel dominated the render time.
pub(super) fn linear_to_srgb(c: f32) -> f32 {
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

pub(super) fn lin(c: [u8; 3]) -> V3 {
    static LUT: OnceLock<[f64; 256]> = OnceLock::new();
    let lut = LUT.get_or_init(|| std::array::from_fn(|i| srgb_to_linear_exact(i as f64 / 255.0)));
    V3::new(lut[c[0] as usize], lut[c[1] as usize], lut[c[2] as usize])
}

/// Smooth value noise in [−1, 1] on a 2-D lattice of unit spacing.
pub(super) fn value_noise(seed: u64, x: f64, y: f64) -> f64 {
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
