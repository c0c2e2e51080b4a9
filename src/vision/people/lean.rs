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
    let region = sample_rotated(img, |i, j| to_image([x0 + i, y0 + j]), w, h);
    // The group's windows on the level's 8-pixel grid, as a dense grid over their extent.
    let gx0 = group.iter().map(|p| p.0).min().unwrap_or(0);
    let gy0 = group.iter().map(|p| p.1).min().unwrap_or(0);
    let cols = (group.iter().map(|p| p.0).max().unwrap_or(0) - gx0) / 8 + 1;
    let rows = (group.iter().map(|p| p.1).max().unwrap_or(0) - gy0) / 8 + 1;
    let mut grid = vec![false; cols * rows];
    for &(x, y) in group {
        grid[(y - gy0) / 8 * cols + (x - gx0) / 8] = true;
    }
    let wanted = |x: usize, y: usize| {
        x >= gx0
            && y >= gy0
            && (x - gx0).is_multiple_of(8)
            && (y - gy0).is_multiple_of(8)
            && (x - gx0) / 8 < cols
            && (y - gy0) / 8 < rows
            && grid[(y - gy0) / 8 * cols + (x - gx0) / 8]
    };
    let centre_of = |x: usize, y: usize| to_image([x0 + x as f64 + hw, y0 + y as f64 + hh]);
    let mut accept = |x: usize, y: usize| {
        let c = centre_of(x, y);
        let gx = ((c[0] / scale - hw) / 8.0).round() * 8.0;
        let gy = ((c[1] / scale - hh) / 8.0).round() * 8.0;
        gx >= 0.0 && gy >= 0.0 && wanted(gx as usize, gy as usize)
    };
    scan_windows(&region, svm, 8, opts.threshold, &mut accept)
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
/// map (image pixel centres at integer coordinates; clamped at the borders).
pub(super) fn sample_rotated(
    img: &RgbImage,
    at: impl Fn(f64, f64) -> [f64; 2],
    w: usize,
    h: usize,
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
    // Fixed point, 16 fractional bits: coordinates stepped along each row, 8-bit weights.
    const ONE: f64 = 65536.0;
    let (umax, vmax) = (((iw - 1) << 16) as i64, ((ih - 1) << 16) as i64);
    let (sxi, syi) = ((dxi * ONE).round() as i64, (dyi * ONE).round() as i64);
    for (j, row) in out.chunks_exact_mut(w * 3).enumerate() {
        let mut u = ((o[0] + dxj * j as f64) * ONE).round() as i64;
        let mut v = ((o[1] + dyj * j as f64) * ONE).round() as i64;
        for px in row.chunks_exact_mut(3) {
            let (fx, fy) = (u.clamp(0, umax), v.clamp(0, vmax));
            let (x, y) = ((fx >> 16) as usize, (fy >> 16) as usize);
            let (x1, y1) = ((x + 1).min(iw - 1), (y + 1).min(ih - 1));
            let (tx, ty) = (((fx >> 8) & 255) as u32, ((fy >> 8) & 255) as u32);
            let (i00, i10) = ((y * iw + x) * 3, (y * iw + x1) * 3);
            let (i01, i11) = ((y1 * iw + x) * 3, (y1 * iw + x1) * 3);
            for (c, out) in px.iter_mut().enumerate() {
                let a = u32::from(raw[i00 + c]) * (256 - tx) + u32::from(raw[i10 + c]) * tx;
                let b = u32::from(raw[i01 + c]) * (256 - tx) + u32::from(raw[i11 + c]) * tx;
                *out = ((a * (256 - ty) + b * ty + (1 << 15)) >> 16) as u8;
            }
            u += sxi;
            v += syi;
        }
    }
    RgbImage::from_raw(w as u32, h as u32, out).unwrap_or_default()
}
