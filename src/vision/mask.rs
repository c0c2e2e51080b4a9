//! The white-line mask: the paper's HSV thresholds plus a local-contrast test.

use image::RgbImage;
use serde::{Deserialize, Serialize};

/// Knobs of [`white_line_mask`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct WhiteMaskOptions {
    /// Largest saturation of a line pixel (paper: 0.55).
    pub s_max: f32,
    /// Smallest value (brightness) of a line pixel (paper: 0.78).
    pub v_min: f32,
    /// How much brighter (in V, 0–1) than the surface on both sides a line pixel must be.
    pub contrast_min: f32,
    /// Widest painted line expected, as a fraction of the image width (sets the contrast radii).
    pub max_line_width_frac: f32,
    /// Thin far lines are blurred below `v_min`: a pixel with `S < s_max` and `V > ridge_v_min`
    /// is also a line pixel when it is brighter than both sides by `ridge_contrast_min`.
    pub ridge_v_min: f32,
    /// Contrast needed by the thin-line rule.
    pub ridge_contrast_min: f32,
}

impl Default for WhiteMaskOptions {
    fn default() -> Self {
        Self {
            s_max: 0.55,
            v_min: 0.78,
            contrast_min: 0.06,
            max_line_width_frac: 0.03,
            ridge_v_min: 0.5,
            ridge_contrast_min: 0.12,
        }
    }
}

/// A binary image: 1 = line pixel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mask {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Row-major 0/1 values.
    pub data: Vec<u8>,
}

impl Mask {
    /// The value at `(u, v)`, 0 outside.
    pub fn get(&self, u: i64, v: i64) -> u8 {
        if u < 0 || v < 0 || u >= i64::from(self.width) || v >= i64::from(self.height) {
            return 0;
        }
        self.data[(v as usize) * self.width as usize + u as usize]
    }

    /// Number of set pixels.
    pub fn count(&self) -> usize {
        self.data.iter().filter(|&&d| d != 0).count()
    }

    /// A copy grown by `r` pixels (square structuring element), for tolerant scoring.
    pub fn dilate(&self, r: usize) -> Mask {
        let (w, h) = (self.width as usize, self.height as usize);
        let mut tmp = vec![0u8; w * h];
        // Horizontally: the mask is sparse, so each line pixel paints its run (eight empty
        // pixels at a time are skipped).
        for y in 0..h {
            let row = &self.data[y * w..(y + 1) * w];
            let out = &mut tmp[y * w..(y + 1) * w];
            let mut x = 0;
            while x < w {
                if x + 8 <= w && row[x..x + 8].iter().all(|&b| b == 0) {
                    x += 8;
                    continue;
                }
                if row[x] != 0 {
                    out[x.saturating_sub(r)..=(x + r).min(w - 1)].fill(1);
                }
                x += 1;
            }
        }
        // Vertically, a running count per column, one row at a time (cache-friendly).
        let mut out = vec![0u8; w * h];
        let mut count = vec![0u16; w];
        for y in 0..(h + r) {
            if y < h {
                for (c, &t) in count.iter_mut().zip(&tmp[y * w..(y + 1) * w]) {
                    *c += u16::from(t);
                }
            }
            if y > 2 * r {
                let old = y - 2 * r - 1;
                for (c, &t) in count.iter_mut().zip(&tmp[old * w..(old + 1) * w]) {
                    *c -= u16::from(t);
                }
            }
            if y >= r && y - r < h {
                let row = &mut out[(y - r) * w..(y - r + 1) * w];
                for (o, &c) in row.iter_mut().zip(&count) {
                    *o = u8::from(c > 0);
                }
            }
        }
        Mask {
            width: self.width,
            height: self.height,
            data: out,
        }
    }
}

/// White-line mask: HSV `S < s_max`, `V > v_min` (the paper's 0.55 and 0.78), and brighter by
/// `contrast_min` than the pixels `r` away on both sides horizontally or vertically, for some `r`
/// up to the widest line; or, for thin far lines that blur below `v_min`, `V > ridge_v_min` with
/// the stronger contrast `ridge_contrast_min`.
/// The contrast test rejects sky, walls and the inside of white clothing, which pass the colour
/// test but have no darker surface on both sides.
pub fn white_line_mask(img: &RgbImage, opts: &WhiteMaskOptions) -> Mask {
    let (w, h) = (img.width() as usize, img.height() as usize);
    let raw = img.as_raw();
    // V is the largest channel over 255: work on that byte. A threshold t on V is "channel > the
    // largest m with m / 255 ≤ t"; a contrast c in V is a difference of more than ⌊255 c⌋.
    let level = |t: f32| (0..=255u8).rev().find(|&m| f32::from(m) / 255.0 <= t);
    let above = |t: f32| level(t).map_or(-1, i16::from);
    let (v_line, v_floor) = (above(opts.v_min), above(opts.ridge_v_min.min(opts.v_min)));
    let steps = |c: f32| ((c * 255.0).floor() as i16).clamp(0, 255) as u8;
    let (c_line, c_ridge) = (
        steps(opts.contrast_min),
        steps(opts.ridge_contrast_min.max(opts.contrast_min)),
    );
    // Per pixel, V's byte and the limit a neighbour must stay below for the contrast test
    // (V − c; 0 for pixels that fail the colour test, so nothing passes there). Both passes in
    // bands of rows on all cores.
    let parts = crate::par::map_row_bands(h, |rows| {
        let n = rows.len();
        let (mut val, mut lim, mut row_has) = (vec![0u8; n * w], vec![0u8; n * w], vec![false; n]);
        for (y, ((vrow, lrow), has)) in val
            .chunks_exact_mut(w)
            .zip(lim.chunks_exact_mut(w))
            .zip(&mut row_has)
            .enumerate()
        {
            let y = rows.start + y;
            let prow = &raw[3 * y * w..3 * (y + 1) * w];
            for ((px, v), l) in prow.chunks_exact(3).zip(vrow).zip(lrow.iter_mut()) {
                let mx = px[0].max(px[1]).max(px[2]);
                let mn = px[0].min(px[1]).min(px[2]);
                *v = mx;
                // S = (max − min) / max < s_max, without the division.
                if i16::from(mx) > v_floor && f32::from(mx - mn) < opts.s_max * f32::from(mx) {
                    let c = if i16::from(mx) > v_line {
                        c_line
                    } else {
                        c_ridge
                    };
                    *l = mx.saturating_sub(c);
                    *has = true;
                }
            }
        }
        (val, lim, row_has)
    });
    let (mut val, mut lim, mut row_has) = (
        Vec::with_capacity(w * h),
        Vec::with_capacity(w * h),
        Vec::with_capacity(h),
    );
    for (v, l, r) in parts {
        val.extend_from_slice(&v);
        lim.extend_from_slice(&l);
        row_has.extend_from_slice(&r);
    }
    let max_r = ((opts.max_line_width_frac * w as f32).ceil() as usize).max(3);
    let mut radii = Vec::new();
    let mut r = 2usize;
    while r < max_r {
        radii.push(r);
        r = (r * 3).div_ceil(2);
    }
    radii.push(max_r);
    // A pixel passes at radius r when both neighbours r away, left and right or above and
    // below, are darker than its limit: whole rows at a time, which the compiler vectorises.
    let parts = crate::par::map_row_bands(h, |rows| {
        let mut data = vec![0u8; rows.len() * w];
        for y in rows.clone().filter(|&y| row_has[y]) {
            let (vrow, lrow) = (&val[y * w..(y + 1) * w], &lim[y * w..(y + 1) * w]);
            let out = &mut data[(y - rows.start) * w..(y - rows.start + 1) * w];
            for &r in &radii {
                if 2 * r < w {
                    let inner = r..w - r;
                    for (((o, &l), &a), &b) in out[inner.clone()]
                        .iter_mut()
                        .zip(&lrow[inner])
                        .zip(&vrow[..w - 2 * r])
                        .zip(&vrow[2 * r..])
                    {
                        *o |= u8::from(a < l) & u8::from(b < l);
                    }
                }
                if y >= r && y + r < h {
                    let up = &val[(y - r) * w..(y - r + 1) * w];
                    let down = &val[(y + r) * w..(y + r + 1) * w];
                    for (((o, &l), &a), &b) in out.iter_mut().zip(lrow).zip(up).zip(down) {
                        *o |= u8::from(a < l) & u8::from(b < l);
                    }
                }
            }
        }
        data
    });
    let mut data = Vec::with_capacity(w * h);
    for d in parts {
        data.extend_from_slice(&d);
    }
    Mask {
        width: w as u32,
        height: h as u32,
        data,
    }
}

/// How textured the bright unsaturated pixels (those passing the colour test of `opts` at
/// `V > 0.5`) are: the median and the 75th percentile of |V(x) − V(x + 2)| along every eighth row,
/// in V's bytes (0–255). A smooth court surface gives a median of 0–3; a speckled pale one, where
/// the contrast test passes almost everywhere, 10 and more.
pub fn surface_texture(img: &RgbImage, opts: &WhiteMaskOptions) -> (u8, u8) {
    let (w, h) = (img.width() as usize, img.height() as usize);
    let raw = img.as_raw();
    let mut hist = [0usize; 256];
    let mut n = 0usize;
    let mut v = Vec::with_capacity(w);
    for y in (0..h).step_by(8) {
        v.clear();
        v.extend(raw[3 * y * w..3 * (y + 1) * w].chunks_exact(3).map(|p| {
            let mx = p[0].max(p[1]).max(p[2]);
            let mn = p[0].min(p[1]).min(p[2]);
            (
                mx,
                mx > 127 && f32::from(mx - mn) < opts.s_max * f32::from(mx),
            )
        }));
        for (a, b) in v.iter().zip(v.iter().skip(2)) {
            if a.1 {
                hist[usize::from(a.0.abs_diff(b.0))] += 1;
                n += 1;
            }
        }
    }
    let quantile = |f: f64| {
        let mut acc = 0;
        for (i, &c) in hist.iter().enumerate() {
            acc += c;
            if acc as f64 >= f * n as f64 {
                return i as u8;
            }
        }
        u8::MAX
    };
    if n == 0 {
        return (0, 0);
    }
    (quantile(0.5), quantile(0.75))
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgb;

    /// The mask computed in bands of rows is the mask pixel by pixel: colour test on V's byte,
    /// then both neighbours `r` away (left and right, or above and below) darker than V − c, on
    /// a noisy image with lines of several widths crossing the bands' edges.
    #[test]
    fn banded_mask_is_the_pixelwise_mask() {
        let (w, h) = (173usize, 131usize);
        let mut seed = 11u32;
        let mut rnd = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 24) as u8
        };
        let img = RgbImage::from_fn(w as u32, h as u32, |x, y| {
            let line = x % 37 < 2 + (y as usize % 3) as u32 || (y % 29) < 3;
            let base = if line { 200 } else { 90 };
            Rgb([base + rnd() / 8, base + rnd() / 8, base + rnd() / 9])
        });
        let opts = WhiteMaskOptions::default();
        let got = white_line_mask(&img, &opts);
        let on = got.data.iter().filter(|&&d| d == 1).count();
        assert!(on > 500 && on < w * h / 2, "{on} line pixels");
        let byte = |t: f32| {
            (0..=255u8)
                .rev()
                .find(|&m| f32::from(m) / 255.0 <= t)
                .map_or(-1, i16::from)
        };
        let (v_line, v_floor) = (byte(opts.v_min), byte(opts.ridge_v_min.min(opts.v_min)));
        let c_of = |c: f32| ((c * 255.0).floor() as i16).clamp(0, 255) as u8;
        let v = |x: usize, y: usize| {
            *img.get_pixel(x as u32, y as u32)
                .0
                .iter()
                .max()
                .unwrap_or(&0)
        };
        let max_r = ((opts.max_line_width_frac * w as f32).ceil() as usize).max(3);
        let mut radii = vec![];
        let mut r = 2usize;
        while r < max_r {
            radii.push(r);
            r = (r * 3).div_ceil(2);
        }
        radii.push(max_r);
        for y in 0..h {
            for x in 0..w {
                let p = img.get_pixel(x as u32, y as u32).0;
                let (mx, mn) = (v(x, y), *p.iter().min().unwrap_or(&0));
                let colour =
                    i16::from(mx) > v_floor && f32::from(mx - mn) < opts.s_max * f32::from(mx);
                let c = if i16::from(mx) > v_line {
                    c_of(opts.contrast_min)
                } else {
                    c_of(opts.ridge_contrast_min.max(opts.contrast_min))
                };
                let l = if colour { mx.saturating_sub(c) } else { 0 };
                let want = colour
                    && radii.iter().any(|&r| {
                        (x >= r && x + r < w && v(x - r, y) < l && v(x + r, y) < l)
                            || (y >= r && y + r < h && v(x, y - r) < l && v(x, y + r) < l)
                    });
                assert_eq!(got.data[y * w + x] == 1, want, "pixel ({x}, {y})");
            }
        }
    }

    /// A white stripe on a blue surface is in the mask; a white sky region is not.
    #[test]
    fn stripe_in_sky_out() {
        let mut img = RgbImage::from_pixel(100, 60, Rgb([40, 90, 160]));
        for y in 0..20 {
            for x in 0..100 {
                img.put_pixel(x, y, Rgb([210, 225, 240]));
            }
        }
        for y in 20..60 {
            for x in 48..52 {
                img.put_pixel(x, y, Rgb([240, 240, 240]));
            }
        }
        let m = white_line_mask(&img, &WhiteMaskOptions::default());
        assert_eq!(m.get(50, 40), 1, "stripe");
        assert_eq!(m.get(10, 5), 0, "sky");
        assert_eq!(m.get(10, 40), 0, "surface");
    }

    /// A smooth pale surface has no texture; the same surface with ±30 levels of speckle has a
    /// median neighbour difference well above the speckle threshold of the calibration (8).
    #[test]
    fn texture_of_smooth_and_speckled() {
        let smooth = RgbImage::from_pixel(200, 100, Rgb([190, 200, 185]));
        assert_eq!(
            surface_texture(&smooth, &WhiteMaskOptions::default()),
            (0, 0)
        );
        let mut speckled = smooth.clone();
        let mut state = 12345u32;
        for p in speckled.pixels_mut() {
            state = state.wrapping_mul(1_103_515_245).wrapping_add(12345);
            let n = ((state >> 16) % 61) as i32 - 30;
            for c in p.0.iter_mut() {
                *c = (i32::from(*c) + n).clamp(0, 255) as u8;
            }
        }
        let (median, p75) = surface_texture(&speckled, &WhiteMaskOptions::default());
        assert!(median >= 12 && p75 > median, "{median} {p75}");
    }

    /// Dilation grows a single pixel into a square.
    #[test]
    fn dilate_square() {
        let mut m = Mask {
            width: 9,
            height: 9,
            data: vec![0; 81],
        };
        m.data[4 * 9 + 4] = 1;
        let d = m.dilate(2);
        assert_eq!(d.count(), 25);
        assert_eq!(d.get(2, 2), 1);
        assert_eq!(d.get(1, 4), 0);
    }
}
