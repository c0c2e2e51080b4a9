//! People who lean in the image (a high camera's converging verticals) are scored on a copy
//! rotated to stand them upright.

use super::*;

/// Lean between the rotated copies of the image the search looks through, radians (HOG takes
/// a person leaning up to about half of it).
pub(super) const LEAN_STEP_RAD: f64 = 7.0 * std::f64::consts::PI / 180.0;

/// A person leaning less than this is scored upright, radians.
pub(super) const LEAN_UPRIGHT_RAD: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// Which rotated copy of the image a window whose person leans by `lean` radians is scored on
/// (0: the image itself; k: rotated by k steps of `LEAN_STEP_RAD`): upright up to
/// `LEAN_UPRIGHT_RAD`, then the nearest step, at least one.
pub(super) fn lean_bucket(lean: f64) -> i32 {
    if lean.abs() <= LEAN_UPRIGHT_RAD {
        return 0;
    }
    let k = (lean.abs() / LEAN_STEP_RAD).round().clamp(1.0, 20.0) as i32;
    if lean < 0.0 {
        -k
    } else {
        k
    }
}

/// Score the windows `group` of the level at `scale` (top-left corners, level pixels, on the
/// 8-pixel grid) where a standing person leans by `lean` radians: the level is sampled rotated
/// about the group's middle so that such a person stands upright in it, every window of that
/// rotated level whose centre falls on one of `group`'s windows is scored, and hits come back as
/// upright boxes round their centres in the image.
pub(super) fn scan_leaning(
    img: &RgbImage,
    svm: &LinearSvm,
    scale: f64,
    lean: f64,
    group: &[(usize, usize)],
    opts: &PlayerOptions,
) -> Vec<Detection> {
    let (hw, hh) = (WIN_W as f64 / 2.0, WIN_H as f64 / 2.0);
    let centres: Vec<[f64; 2]> = group
        .iter()
        .map(|&(x, y)| [(x as f64 + hw) * scale, (y as f64 + hh) * scale])
        .collect();
    let n = centres.len().max(1) as f64;
    let pivot = [
        centres.iter().map(|c| c[0]).sum::<f64>() / n,
        centres.iter().map(|c| c[1]).sum::<f64>() / n,
    ];
    let (cs, sn) = (lean.cos(), lean.sin());
    // Rotated level coordinates (relative to the pivot) ↔ image: p = pivot + scale·R·l.
    let to_image = |l: [f64; 2]| {
        [
            pivot[0] + scale * (cs * l[0] - sn * l[1]),
            pivot[1] + scale * (sn * l[0] + cs * l[1]),
        ]
    };
    let to_level = |p: [f64; 2]| {
        let d = [(p[0] - pivot[0]) / scale, (p[1] - pivot[1]) / scale];
        [cs * d[0] + sn * d[1], -sn * d[0] + cs * d[1]]
    };
    let ls: Vec<[f64; 2]> = centres.iter().map(|&c| to_level(c)).collect();
    let x0 = ls.iter().map(|l| l[0]).fold(f64::INFINITY, f64::min) - hw - 8.0;
    let y0 = ls.iter().map(|l| l[1]).fold(f64::INFINITY, f64::min) - hh - 8.0;
    let x1 = ls.iter().map(|l| l[0]).fold(f64::NEG_INFINITY, f64::max) + hw + 8.0;
    let y1 = ls.iter().map(|l| l[1]).fold(f64::NEG_INFINITY, f64::max) + hh + 8.0;
    let (w, h) = ((x1 - x0).ceil() as usize, (y1 - y0).ceil() as usize);
    let wanted = WindowGrid::new(group);
    let centre_of = |x: usize, y: usize| to_image([x0 + x as f64 + hw, y0 + y as f64 + hh]);
    let mut accept = |x: usize, y: usize| {
        let c = centre_of(x, y);
        let gx = ((c[0] / scale - hw) / 8.0).round() * 8.0;
        let gy = ((c[1] / scale - hh) / 8.0).round() * 8.0;
        gx >= 0.0 && gy >= 0.0 && wanted.contains(gx as usize, gy as usize)
    };
    // Only the pixels the scan reads are sampled.
    let mut make = |spans: &[std::ops::Range<usize>]| {
        std::borrow::Cow::Owned(sample_rotated(
            img,
            |i, j| to_image([x0 + i, y0 + j]),
            (w, h),
            Some(spans),
        ))
    };
    scan_windows_with((w, h), &mut make, svm, 8, opts.threshold, &mut accept)
        .into_iter()
        .map(|(x, y, score)| {
            let c = centre_of(x, y);
            Detection {
                bbox_px: [
                    c[0] - hw * scale,
                    c[1] - hh * scale,
                    WIN_W as f64 * scale,
                    WIN_H as f64 * scale,
                ],
                score,
            }
        })
        .collect()
}

/// A `w × h` image whose pixel `(i, j)` is `img` sampled bilinearly at `at(i, j)`, an affine
/// map (image pixel centres at integer coordinates; clamped at the borders). With `spans`, only
/// the columns `spans[j]` of each row `j` are sampled (the rest left black).
pub(super) fn sample_rotated(
    img: &RgbImage,
    at: impl Fn(f64, f64) -> [f64; 2],
    (w, h): (usize, usize),
    spans: Option<&[std::ops::Range<usize>]>,
) -> RgbImage {
    let (iw, ih) = (img.width() as usize, img.height() as usize);
    if w == 0 || h == 0 || iw == 0 || ih == 0 {
        return RgbImage::new(w as u32, h as u32);
    }
    let raw = img.as_raw();
    let mut out = vec![0u8; w * h * 3];
    let (o, ex, ey) = (at(0.0, 0.0), at(1.0, 0.0), at(0.0, 1.0));
    let (dxi, dyi) = (ex[0] - o[0], ex[1] - o[1]);
    let (dxj, dyj) = (ey[0] - o[0], ey[1] - o[1]);
    let (umax, vmax) = (((iw - 1) << 16) as i64, ((ih - 1) << 16) as i64);
    let (sxi, syi) = ((dxi * ONE).round() as i64, (dyi * ONE).round() as i64);
    for (j, row) in out.chunks_exact_mut(w * 3).enumerate() {
        let cols = spans.map_or(0..w, |sp| sp[j].start..sp[j].end.min(w));
        if cols.start >= cols.end {
            continue;
        }
        let u = ((o[0] + dxj * j as f64) * ONE).round() as i64;
        let v = ((o[1] + dyj * j as f64) * ONE).round() as i64;
        // The samples of a row that have a right and a lower neighbour inside the image (one
        // run: the coordinates are linear along it) need no clamping.
        let (lo, hi) = inside_run([u, v], [sxi, syi], [umax, vmax], w);
        let sample = |i: usize| [u + sxi * i as i64, v + syi * i as i64];
        // Each part of the row (clamped, inside, clamped) where it meets `cols`.
        let part = |a: usize, b: usize| (a.max(cols.start), b.min(cols.end));
        let (a, b) = part(0, lo);
        if a < b {
            sample_row_clamped(raw, [iw, ih], &mut row[a * 3..b * 3], sample(a), [sxi, syi]);
        }
        let (a, b) = part(lo, hi);
        if a < b {
            sample_row_inside(raw, iw, &mut row[a * 3..b * 3], sample(a), [sxi, syi]);
        }
        let (a, b) = part(hi, w);
        if a < b {
            sample_row_clamped(raw, [iw, ih], &mut row[a * 3..b * 3], sample(a), [sxi, syi]);
        }
    }
    RgbImage::from_raw(w as u32, h as u32, out).unwrap_or_default()
}

/// The run `lo..hi` of a row's `n` samples, from `(u, v)` in steps of `(su, sv)` (fixed point),
/// whose coordinates lie in `[0, umax) × [0, vmax)`; empty (`lo == hi`) when none do. Estimated
/// in floating point, then trimmed until both ends are inside (so the whole run is, the
/// coordinates being linear); a sample the estimate leaves out is sampled clamped, which is
/// the same inside the image.
fn inside_run(
    [u, v]: [i64; 2],
    [su, sv]: [i64; 2],
    [umax, vmax]: [i64; 2],
    n: usize,
) -> (usize, usize) {
    let inside = |i: usize| {
        let (x, y) = (u + su * i as i64, v + sv * i as i64);
        x >= 0 && x < umax && y >= 0 && y < vmax
    };
    // Where `c + s·i` lies in [0, max): an interval of reals, intersected for both coordinates.
    let (mut a, mut b) = (0.0f64, n as f64);
    for (c, s, max) in [(u, su, umax), (v, sv, vmax)] {
        let (c, s, max) = (c as f64, s as f64, max as f64);
        if s == 0.0 {
            if c < 0.0 || c >= max {
                return (0, 0);
            }
        } else {
            let (t0, t1) = ((0.0 - c) / s, (max - c) / s);
            a = a.max(t0.min(t1));
            b = b.min(t0.max(t1));
        }
    }
    if a.partial_cmp(&b) != Some(std::cmp::Ordering::Less) {
        return (0, 0);
    }
    let mut lo = (a.ceil().max(0.0) as usize).min(n);
    let mut hi = (b.floor().max(0.0) as usize + 1).min(n);
    while lo < hi && !inside(lo) {
        lo += 1;
    }
    while hi > lo && !inside(hi - 1) {
        hi -= 1;
    }
    (lo, hi)
}

/// Fixed point of [`sample_rotated`]'s coordinates: 16 fractional bits (8-bit weights).
const ONE: f64 = 65536.0;

/// The bilinear blend of two pixels' rows: `top` and `bottom` each hold a pixel and its right
/// neighbour (6 bytes); `tx`, `ty` are 8-bit weights.
fn blend(top: &[u8], bottom: &[u8], tx: u32, ty: u32, out: &mut [u8]) {
    for (c, o) in out.iter_mut().enumerate().take(3) {
        let a = u32::from(top[c]) * (256 - tx) + u32::from(top[c + 3]) * tx;
        let b = u32::from(bottom[c]) * (256 - tx) + u32::from(bottom[c + 3]) * tx;
        *o = ((a * (256 - ty) + b * ty + (1 << 15)) >> 16) as u8;
    }
}

/// One output row of [`sample_rotated`] whose samples all lie inside the image, their right and
/// lower neighbours too: from `(u, v)` (fixed point) in steps of `(su, sv)`.
fn sample_row_inside(
    raw: &[u8],
    iw: usize,
    row: &mut [u8],
    [mut u, mut v]: [i64; 2],
    [su, sv]: [i64; 2],
) {
    let stride = iw * 3;
    for px in row.chunks_exact_mut(3) {
        let (x, y) = ((u >> 16) as usize, (v >> 16) as usize);
        let (tx, ty) = (((u >> 8) & 255) as u32, ((v >> 8) & 255) as u32);
        let i = (y * iw + x) * 3;
        blend(&raw[i..i + 6], &raw[i + stride..i + stride + 6], tx, ty, px);
        u += su;
        v += sv;
    }
}

/// One output row of [`sample_rotated`] with its coordinates clamped to the image (a border
/// pixel's missing neighbour is itself).
fn sample_row_clamped(
    raw: &[u8],
    [iw, ih]: [usize; 2],
    row: &mut [u8],
    [mut u, mut v]: [i64; 2],
    [su, sv]: [i64; 2],
) {
    let (umax, vmax) = (((iw - 1) << 16) as i64, ((ih - 1) << 16) as i64);
    for px in row.chunks_exact_mut(3) {
        let (fx, fy) = (u.clamp(0, umax), v.clamp(0, vmax));
        let (x, y) = ((fx >> 16) as usize, (fy >> 16) as usize);
        let (x1, y1) = ((x + 1).min(iw - 1), (y + 1).min(ih - 1));
        let (tx, ty) = (((fx >> 8) & 255) as u32, ((fy >> 8) & 255) as u32);
        let pixel = |x: usize, y: usize| {
            let i = (y * iw + x) * 3;
            [raw[i], raw[i + 1], raw[i + 2]]
        };
        let (p00, p10, p01, p11) = (pixel(x, y), pixel(x1, y), pixel(x, y1), pixel(x1, y1));
        let top = [p00[0], p00[1], p00[2], p10[0], p10[1], p10[2]];
        let bottom = [p01[0], p01[1], p01[2], p11[0], p11[1], p11[2]];
        blend(&top, &bottom, tx, ty, px);
        u += su;
        v += sv;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each row sampled clamped where it leaves the image and unclamped inside is the row
    /// sampled clamped throughout, at several leans and scales across the borders, and the
    /// unclamped runs are most of the samples.
    #[test]
    fn inside_runs_sample_as_clamping_does() {
        let img = RgbImage::from_fn(53, 41, |x, y| {
            image::Rgb([(x * 7 + y) as u8, ((y * 13) ^ x) as u8, (x * y + 5) as u8])
        });
        let (iw, ih) = (53usize, 41usize);
        let (umax, vmax) = (((iw - 1) << 16) as i64, ((ih - 1) << 16) as i64);
        let (mut inside, mut all) = (0, 0);
        for (angle, scale) in [
            (0.0f64, 1.0f64),
            (0.12, 0.7),
            (-0.3, 0.8),
            (1.57, 0.5),
            (2.9, 0.9),
        ] {
            let (c, s) = (angle.cos() * scale, angle.sin() * scale);
            let at = |i: f64, j: f64| [-9.3 + c * i - s * j, -6.1 + s * i + c * j];
            let (w, h) = (61, 47);
            let got = sample_rotated(&img, at, (w, h), None);
            let (o, ex, ey) = (at(0.0, 0.0), at(1.0, 0.0), at(0.0, 1.0));
            let step = [
                ((ex[0] - o[0]) * ONE).round() as i64,
                ((ex[1] - o[1]) * ONE).round() as i64,
            ];
            for j in 0..h {
                let start = [
                    ((o[0] + (ey[0] - o[0]) * j as f64) * ONE).round() as i64,
                    ((o[1] + (ey[1] - o[1]) * j as f64) * ONE).round() as i64,
                ];
                let mut want = vec![0u8; w * 3];
                sample_row_clamped(img.as_raw(), [iw, ih], &mut want, start, step);
                let row = &got.as_raw()[j * w * 3..(j + 1) * w * 3];
                assert_eq!(row, &want[..], "angle {angle}, row {j}");
                let (lo, hi) = inside_run(start, step, [umax, vmax], w);
                inside += hi - lo;
                all += w;
            }
        }
        assert!(inside * 3 > all, "{inside} of {all} samples inside");
    }

    /// The run is exactly the samples inside, and empty when none are.
    #[test]
    fn inside_run_is_the_samples_inside() {
        let max = [10 << 16, 8 << 16];
        let cases = [
            ([-3 << 16, 2 << 16], [1 << 15, 0]),
            ([12 << 16, 1 << 16], [-(1 << 16), 1 << 13]),
            ([0, 0], [0, 0]),
            ([-1, 0], [0, 0]),
            ([5 << 16, 20 << 16], [1 << 14, 0]),
            ([2 << 16, -(1 << 16)], [3 << 12, 5 << 13]),
        ];
        for (start, step) in cases {
            let n = 40;
            let (lo, hi) = inside_run(start, step, max, n);
            let inside = |i: usize| {
                let (x, y) = (start[0] + step[0] * i as i64, start[1] + step[1] * i as i64);
                x >= 0 && x < max[0] && y >= 0 && y < max[1]
            };
            let want: Vec<usize> = (0..n).filter(|&i| inside(i)).collect();
            assert_eq!((lo..hi).collect::<Vec<_>>(), want, "{start:?} {step:?}");
        }
    }
}
