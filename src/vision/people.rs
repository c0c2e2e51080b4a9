//! Players: the HOG people detector ([`super::hog`]) searched where the court's geometry says a
//! person can stand, the feet found below the window, and the feet placed on the court.
//!
//! With a calibrated camera only windows whose foot point lies on the court or its run-off and
//! whose height fits a 1.5–2.1 m person standing there are scored: at each pyramid scale this is a
//! band of rows, and only that band is resized and its gradients computed. That is what makes the
//! search fast, and it rejects people-shaped clutter in the stands, on fences and in the sky.
//! Two more cuts make it faster still: a window is scored only when something stands in it (a
//! quarter-resolution figure mask of what is neither ground, shadow nor line paint must reach down
//! half of its middle), and windows far apart are resized on their own. Where a high camera makes
//! standing people lean in the image, their windows are scored on a copy of the image rotated to
//! stand them upright (the pedestrian model only knows upright people).
//! Without a camera the whole image is scanned (the pixels are still reported).
//!
//! The people detector's window has a margin round the person (the training crops put a 96-pixel
//! person in a 128-pixel window); the feet are refined from the image: the legs are followed down
//! as the pixels that differ from their row's ground colour, a shadow (the ground colour, only
//! darker) not counting, and the ground contact is between the bottoms of the two feet.

use super::hog::{non_max_suppression, scan_windows, Detection, LinearSvm, WIN_H, WIN_W};
use crate::camera::{Camera, ImagePoint};
use crate::court::{self, CourtPoint};
use image::RgbImage;
use serde::{Deserialize, Serialize};

/// Where the person's top lies in the detector window, as a fraction of its height.
pub const HEAD_FRAC: f64 = 0.125;
/// Where the person's feet lie in the detector window, as a fraction of its height.
pub const FEET_FRAC: f64 = 0.875;

/// Knobs of [`detect_players`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PlayerOptions {
    /// Range of standing heights searched, metres.
    pub height_m: [f64; 2],
    /// Slack on the window's height beyond the height range (pyramid steps, posture), factor.
    pub height_slack: f64,
    /// Scale factor between pyramid levels.
    pub scale_step: f64,
    /// Window stride, pixels of each level (a multiple of 8).
    pub stride: usize,
    /// Smallest SVM score of a window counted at all.
    pub threshold: f32,
    /// A detection scoring below this…
    pub confident_score: f32,
    /// …needs at least this many overlapping windows above `threshold` (a person fires the
    /// detector over several shifts and scales; clutter mostly once).
    pub min_support: usize,
    /// Boxes overlapping more than this (intersection over union) merge into the best.
    pub nms_iou: f64,
    /// Smallest pyramid scale (below 1 the image is enlarged, for people under 96 px tall); the
    /// levels are `min_scale × scale_step^k`.
    pub min_scale: f64,
    /// How far beyond the run-off's edge a foot point may lie, metres (negative: inside it; the
    /// back and side fences stand on that edge and nobody stands in a fence).
    pub area_margin_m: f64,
    /// Most players returned.
    pub max_players: usize,
    /// With a calibration, a window is scored only when at least this fraction of its person's
    /// rows holds a figure pixel (not ground, shadow or line paint) in the middle of the window
    /// (0: every window).
    pub min_figure_rows: f64,
}

impl Default for PlayerOptions {
    fn default() -> Self {
        Self {
            height_m: [1.5, 2.1],
            height_slack: 1.12,
            scale_step: 1.05,
            stride: 8,
            threshold: -1.6,
            confident_score: 0.0,
            min_support: 8,
            nms_iou: 0.3,
            // Four levels below 0.5 (people down to about 40 px), on the same levels as before.
            min_scale: 0.5 / 1.05f64.powi(4),
            area_margin_m: -0.3,
            max_players: 8,
            min_figure_rows: 0.5,
        }
    }
}

/// A detected player.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Player {
    /// The detector's window `[x, y, w, h]`, pixels.
    pub window_px: [f64; 4],
    /// The person's box `[x, y, w, h]`, pixels (top of the window's person to the refined feet).
    pub bbox_px: [f64; 4],
    /// The ground point between the feet, pixels.
    pub feet_px: [f64; 2],
    /// The feet on the court, metres (None without a calibration).
    pub feet_court_m: Option<[f64; 2]>,
    /// Standing height from the box and the calibration, metres.
    pub height_m: Option<f64>,
    /// SVM score.
    pub score: f32,
    /// Windows above the threshold that overlap this one (other scales and shifts).
    pub support: usize,
}

/// What the geometry says about one cell of [`Geometry`].
#[derive(Debug, Clone, Copy)]
struct Cell {
    lo_px: f64,
    hi_px: f64,
    lean: f64,
}

/// Coarse map of where a person's feet may be and how tall such a person looks there.
struct Geometry {
    cell_px: f64,
    cols: usize,
    rows: usize,
    /// Per cell: (smallest, largest) person height in pixels and the lean of a standing person
    /// there (radians, head towards +u positive), or None off the play area.
    span: Vec<Option<Cell>>,
    /// Per row of cells: the smallest and largest person height of any cell in it, pixels.
    row_span: Vec<(f64, f64)>,
}

impl Geometry {
    fn new(cam: &Camera, opts: &PlayerOptions) -> Self {
        let cell_px = 16.0;
        let (w, h) = (f64::from(cam.width), f64::from(cam.height));
        let cols = (w / cell_px).ceil() as usize + 1;
        let rows = (h / cell_px).ceil() as usize + 1;
        let mut span = Vec::with_capacity(cols * rows);
        for r in 0..rows {
            for c in 0..cols {
                let px = ImagePoint::new(c as f64 * cell_px, r as f64 * cell_px);
                span.push(cam.court_from_image(px).and_then(|g| {
                    if !g.within_runoff(opts.area_margin_m) {
                        return None;
                    }
                    let lo = pixel_height(cam, g, px, opts.height_m[0])?;
                    let hi = pixel_height(cam, g, px, opts.height_m[1])?;
                    let head = cam.project([g.x, g.y, opts.height_m[1]])?;
                    let lean = (head.u - px.u).atan2(px.v - head.v);
                    Some(Cell {
                        lo_px: lo.min(hi),
                        hi_px: lo.max(hi),
                        lean,
                    })
                }));
            }
        }
        let row_span = span
            .chunks(cols)
            .map(|row| {
                row.iter()
                    .flatten()
                    .fold((f64::INFINITY, 0.0), |(lo, hi), c| {
                        (lo.min(c.lo_px), f64::max(hi, c.hi_px))
                    })
            })
            .collect();
        Self {
            cell_px,
            cols,
            rows,
            span,
            row_span,
        }
    }

    /// Whether a person `person_px` tall (within `slack`) fits anywhere on image row `v`.
    fn row_fits(&self, v: f64, person_px: f64, slack: f64) -> bool {
        let r = (v / self.cell_px).round();
        r >= 0.0
            && (r as usize) < self.rows
            && self.row_span[r as usize].0 / slack <= person_px
            && person_px <= self.row_span[r as usize].1 * slack
    }

    fn at(&self, u: f64, v: f64) -> Option<Cell> {
        let c = (u / self.cell_px).round();
        let r = (v / self.cell_px).round();
        if c < 0.0 || r < 0.0 || c as usize >= self.cols || r as usize >= self.rows {
            return None;
        }
        self.span[r as usize * self.cols + c as usize]
    }
}

/// Image height in pixels of a person `height_m` tall standing at `g` (feet at pixel `feet`).
fn pixel_height(cam: &Camera, g: CourtPoint, feet: ImagePoint, height_m: f64) -> Option<f64> {
    let head = cam.project([g.x, g.y, height_m])?;
    let d = head.distance(feet);
    (head.v < feet.v && d > 1.0).then_some(d)
}

/// Standing height of a person whose feet are at `g` and whose top is at image row `top_v`,
/// metres (the height whose projection reaches that row).
fn standing_height(cam: &Camera, g: CourtPoint, top_v: f64) -> Option<f64> {
    let feet = cam.project_ground(g)?;
    let (mut lo, mut hi) = (0.2, 4.0);
    let v_at = |h: f64| cam.project([g.x, g.y, h]).map(|p| p.v);
    let (vlo, vhi) = (v_at(lo)?, v_at(hi)?);
    if !(vhi < top_v && top_v < vlo) || feet.v <= top_v {
        return None;
    }
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if v_at(mid)? > top_v {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// Resize the part `[x0, y0, x0 + w·s, y0 + h·s]` of `img` to `w × h` bilinearly (OpenCV's
/// `INTER_LINEAR` convention: output pixel centres map to `(x + 0.5)·s − 0.5`).
fn resize_region(img: &RgbImage, x0: f64, y0: f64, s: f64, w: usize, h: usize) -> RgbImage {
    let (iw, ih) = (img.width() as usize, img.height() as usize);
    let raw = img.as_raw();
    let mut out = vec![0u8; w * h * 3];
    let xs: Vec<(usize, usize, f32)> = (0..w)
        .map(|x| {
            let fx = (x0 + (x as f64 + 0.5) * s - 0.5).clamp(0.0, (iw - 1) as f64);
            let i = (fx.floor() as usize).min(iw - 1);
            (i, (i + 1).min(iw - 1), (fx - i as f64) as f32)
        })
        .collect();
    for y in 0..h {
        let fy = (y0 + (y as f64 + 0.5) * s - 0.5).clamp(0.0, (ih - 1) as f64);
        let j = (fy.floor() as usize).min(ih - 1);
        let (j1, ty) = ((j + 1).min(ih - 1), (fy - j as f64) as f32);
        let (r0, r1) = (
            &raw[j * iw * 3..(j + 1) * iw * 3],
            &raw[j1 * iw * 3..(j1 + 1) * iw * 3],
        );
        let row = &mut out[y * w * 3..(y + 1) * w * 3];
        for (x, &(i, i1, tx)) in xs.iter().enumerate() {
            for c in 0..3 {
                let a = f32::from(r0[i * 3 + c]) * (1.0 - tx) + f32::from(r0[i1 * 3 + c]) * tx;
                let b = f32::from(r1[i * 3 + c]) * (1.0 - tx) + f32::from(r1[i1 * 3 + c]) * tx;
                row[x * 3 + c] = (a * (1.0 - ty) + b * ty + 0.5) as u8;
            }
        }
    }
    RgbImage::from_raw(w as u32, h as u32, out).unwrap_or_default()
}

/// Where something stands on the ground: a quarter-resolution map of the pixels that differ from
/// the ground colour around them (as [`differs_from_ground`] judges, so shadows stay ground), with
/// per-row prefix sums for O(1) counts along a row. The ground colour at a pixel is judged three
/// ways, the median of the row over ±4 chunks of 64 pixels and over the 4 chunks to its left and
/// to its right (for a surface's edge); a pixel differing from all three is figure. A person
/// narrower than four chunks never sets the ground colour of its own pixels.
struct FigureMask {
    w: usize,
    h: usize,
    /// `prefix[r * (w + 1) + c]`: figure pixels in row r before column c.
    prefix: Vec<u32>,
}

/// Quarter resolution of the figure mask.
const FIGURE_STEP: usize = 4;
/// Chunk width of the figure mask's row medians, quarter-resolution pixels.
const FIGURE_CHUNK: usize = 16;

impl FigureMask {
    fn new(img: &RgbImage) -> Self {
        let (w, h) = (
            img.width() as usize / FIGURE_STEP,
            img.height() as usize / FIGURE_STEP,
        );
        let nch = w.div_ceil(FIGURE_CHUNK).max(1);
        let mut prefix = vec![0u32; h * (w + 1)];
        let mut raw = vec![false; w * h];
        let mut row = vec![[0u8; 3]; w];
        let mut meds = vec![[0u8; 3]; nch];
        let mut buf: [Vec<u8>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        for r in 0..h {
            let v = (r * FIGURE_STEP + FIGURE_STEP / 2) as u32;
            for (c, px) in row.iter_mut().enumerate() {
                *px = img
                    .get_pixel((c * FIGURE_STEP + FIGURE_STEP / 2) as u32, v)
                    .0;
            }
            for (k, m) in meds.iter_mut().enumerate() {
                let a = k * FIGURE_CHUNK;
                let b = (a + FIGURE_CHUNK).min(w);
                let med = channel_median(row[a..b].iter().copied(), &mut buf);
                *m = med.map(|x| x as u8);
            }
            let mut grounds = [[0.0; 3]; 3];
            let mut chunk = usize::MAX;
            for c in 0..w {
                if c / FIGURE_CHUNK != chunk {
                    chunk = c / FIGURE_CHUNK;
                    let lo = chunk.saturating_sub(4);
                    let hi = (chunk + 4).min(nch - 1);
                    grounds[0] = channel_median(meds[lo..=hi].iter().copied(), &mut buf);
                    grounds[1] = if chunk > 0 {
                        channel_median(meds[lo..chunk].iter().copied(), &mut buf)
                    } else {
                        grounds[0]
                    };
                    grounds[2] = if chunk + 1 < nch {
                        channel_median(meds[chunk + 1..=hi].iter().copied(), &mut buf)
                    } else {
                        grounds[0]
                    };
                }
                raw[r * w + c] = !is_paint(row[c], grounds[0])
                    && grounds.iter().all(|&g| differs_from_ground(row[c], g));
            }
        }
        // The blended edges of court lines are specks and single-pixel streaks: a figure pixel
        // has a figure neighbour across and one above or below.
        for r in 0..h {
            let pre = &mut prefix[r * (w + 1)..(r + 1) * (w + 1)];
            for c in 0..w {
                let at = |rr: usize, cc: usize| raw[rr * w + cc];
                let fig = at(r, c)
                    && ((c > 0 && at(r, c - 1)) || (c + 1 < w && at(r, c + 1)))
                    && ((r > 0 && at(r - 1, c)) || (r + 1 < h && at(r + 1, c)));
                pre[c + 1] = pre[c] + u32::from(fig);
            }
        }
        Self { w, h, prefix }
    }

    /// True when at least the fraction `min_frac` of the rows `v0..v1` (image pixels) holds a
    /// figure pixel in columns `u0..u1`.
    fn stands(&self, u0: f64, u1: f64, v0: f64, v1: f64, min_frac: f64) -> bool {
        let q = FIGURE_STEP as f64;
        let c0 = ((u0 / q).floor().max(0.0) as usize).min(self.w);
        let c1 = ((u1 / q).ceil().max(0.0) as usize).min(self.w);
        let r0 = ((v0 / q).floor().max(0.0) as usize).min(self.h);
        let r1 = ((v1 / q).ceil().max(0.0) as usize).min(self.h);
        if c1 <= c0 || r1 <= r0 {
            return false;
        }
        let need = (min_frac * (r1 - r0) as f64).ceil() as usize;
        let mut hits = 0;
        for r in r0..r1 {
            if hits >= need {
                return true;
            }
            // Not enough rows left to get there.
            if hits + (r1 - r) < need {
                return false;
            }
            let row = &self.prefix[r * (self.w + 1)..];
            hits += usize::from(row[c1] > row[c0]);
        }
        hits >= need
    }
}

/// Windows the geometry accepts at one scale, as a grid over the level (8-pixel steps), each with
/// the lean bucket ([`lean_bucket`]) of a person standing at its foot point.
fn accepted_windows(
    geo: &Geometry,
    figure: Option<&FigureMask>,
    scale: f64,
    level_w: usize,
    level_h: usize,
    opts: &PlayerOptions,
) -> Vec<(usize, usize, i32)> {
    let person_px = (FEET_FRAC - HEAD_FRAC) * WIN_H as f64 * scale;
    let step = opts.stride.max(8);
    let mut out = Vec::new();
    let mut y = 0;
    while y + WIN_H <= level_h {
        let fv = (y as f64 + FEET_FRAC * WIN_H as f64) * scale;
        if !geo.row_fits(fv, person_px, opts.height_slack) {
            y += step;
            continue;
        }
        let mut x = 0;
        while x + WIN_W <= level_w {
            let fu = (x as f64 + WIN_W as f64 / 2.0) * scale;
            if let Some(Cell {
                lo_px: lo,
                hi_px: hi,
                lean,
            }) = geo.at(fu, fv)
            {
                let fits =
                    person_px >= lo / opts.height_slack && person_px <= hi * opts.height_slack;
                // Something stands there: figure pixels down the middle of the window.
                let stands = || {
                    figure.is_none_or(|f| {
                        let (wx, wy) = (x as f64 * scale, y as f64 * scale);
                        let (ww, wh) = (WIN_W as f64 * scale, WIN_H as f64 * scale);
                        f.stands(
                            wx + 0.3 * ww,
                            wx + 0.7 * ww,
                            wy + HEAD_FRAC * wh,
                            wy + FEET_FRAC * wh,
                            opts.min_figure_rows,
                        )
                    })
                };
                if fits && stands() {
                    out.push((x, y, lean_bucket(lean)));
                }
            }
            x += step;
        }
        y += step;
    }
    out
}

/// Lean between the rotated copies of the image the search looks through, radians (HOG takes
/// a person leaning up to about half of it).
const LEAN_STEP_RAD: f64 = 7.0 * std::f64::consts::PI / 180.0;

/// A person leaning less than this is scored upright, radians.
const LEAN_UPRIGHT_RAD: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// Which rotated copy of the image a window whose person leans by `lean` radians is scored on
/// (0: the image itself; k: rotated by k steps of `LEAN_STEP_RAD`): upright up to
/// `LEAN_UPRIGHT_RAD`, then the nearest step, at least one.
fn lean_bucket(lean: f64) -> i32 {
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
fn scan_leaning(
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
    let wanted: std::collections::HashSet<(usize, usize)> = group.iter().copied().collect();
    let centre_of = |x: usize, y: usize| to_image([x0 + x as f64 + hw, y0 + y as f64 + hh]);
    let mut accept = |x: usize, y: usize| {
        let c = centre_of(x, y);
        let gx = ((c[0] / scale - hw) / 8.0).round() * 8.0;
        let gy = ((c[1] / scale - hh) / 8.0).round() * 8.0;
        gx >= 0.0 && gy >= 0.0 && wanted.contains(&(gx as usize, gy as usize))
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
fn sample_rotated(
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

/// Split windows (level pixels) into groups whose column spans do not overlap.
fn column_groups(mut windows: Vec<(usize, usize)>) -> Vec<Vec<(usize, usize)>> {
    windows.sort_unstable();
    let mut groups: Vec<Vec<(usize, usize)>> = Vec::new();
    let mut right = 0;
    for wnd in windows {
        match groups.last_mut() {
            Some(g) if wnd.0 < right => g.push(wnd),
            _ => groups.push(vec![wnd]),
        }
        right = right.max(wnd.0 + WIN_W);
    }
    groups
}

/// Find the players: the geometry-aware search with a camera, the whole image without.
pub fn detect_players(
    img: &RgbImage,
    camera: Option<&Camera>,
    svm: &LinearSvm,
    opts: &PlayerOptions,
) -> Vec<Player> {
    let (w, h) = (f64::from(img.width()), f64::from(img.height()));
    if w < WIN_W as f64 || h < WIN_H as f64 {
        return Vec::new();
    }
    let geo = camera
        .filter(|c| c.width == img.width() && c.height == img.height())
        .map(|c| Geometry::new(c, opts));
    let figure = geo
        .as_ref()
        .filter(|_| opts.min_figure_rows > 0.0)
        .map(|_| FigureMask::new(img));
    let max_scale = (w / WIN_W as f64).min(h / WIN_H as f64);
    let step = opts.stride.max(8);
    let mut found = Vec::new();
    let mut scale = opts.min_scale.clamp(0.1, 1.0);
    if geo.is_none() {
        scale = 1.0;
    }
    while scale <= max_scale {
        let (lw, lh) = ((w / scale).floor() as usize, (h / scale).floor() as usize);
        let windows = match &geo {
            Some(g) => accepted_windows(g, figure.as_ref(), scale, lw, lh, opts),
            None => {
                let mut all = Vec::new();
                for y in (0..=lh.saturating_sub(WIN_H)).step_by(step) {
                    for x in (0..=lw.saturating_sub(WIN_W)).step_by(step) {
                        all.push((x, y, 0));
                    }
                }
                all
            }
        };
        // Where a standing person leans in the image (a high camera's verticals converge), the
        // windows are scored on a rotated copy of the image that stands them upright.
        let mut leaning: std::collections::BTreeMap<i32, Vec<(usize, usize)>> =
            std::collections::BTreeMap::new();
        let mut upright = Vec::with_capacity(windows.len());
        for (x, y, k) in windows {
            if k == 0 {
                upright.push((x, y));
            } else {
                leaning.entry(k).or_default().push((x, y));
            }
        }
        for (k, windows) in leaning {
            for group in column_groups(windows) {
                let lean = f64::from(k) * LEAN_STEP_RAD;
                found.extend(scan_leaning(img, svm, scale, lean, &group, opts));
            }
        }
        // Windows side by side share their gradients; groups apart are resized on their own.
        for group in column_groups(upright) {
            // The part of the level these windows cover, resized on its own.
            let x0 = group.iter().map(|p| p.0).min().unwrap_or(0);
            let y0 = group.iter().map(|p| p.1).min().unwrap_or(0);
            let x1 = group.iter().map(|p| p.0).max().unwrap_or(0) + WIN_W;
            let y1 = group.iter().map(|p| p.1).max().unwrap_or(0) + WIN_H;
            let region = resize_region(
                img,
                x0 as f64 * scale,
                y0 as f64 * scale,
                scale,
                x1 - x0,
                y1 - y0,
            );
            let cols = (x1 - x0 - WIN_W) / 8 + 1;
            let rows = (y1 - y0 - WIN_H) / 8 + 1;
            let mut wanted = vec![false; cols * rows];
            for &(x, y) in &group {
                wanted[(y - y0) / 8 * cols + (x - x0) / 8] = true;
            }
            // `wanted` holds only the windows on the stride's grid.
            let hits = scan_windows(&region, svm, 8, opts.threshold, &mut |x, y| {
                wanted.get(y / 8 * cols + x / 8).copied().unwrap_or(false)
            });
            found.extend(hits.into_iter().map(|(x, y, score)| Detection {
                bbox_px: [
                    (x0 + x) as f64 * scale,
                    (y0 + y) as f64 * scale,
                    WIN_W as f64 * scale,
                    WIN_H as f64 * scale,
                ],
                score,
            }));
        }
        scale *= opts.scale_step;
    }
    let cam = geo.as_ref().and(camera);
    let mut players: Vec<Player> = Vec::new();
    let kept = non_max_suppression(found.clone(), opts.nms_iou);
    for d in kept {
        let Some(mut p) = place(img, cam, d) else {
            continue;
        };
        p.support = found
            .iter()
            .filter(|o| super::hog::iou(&o.bbox_px, &d.bbox_px) > 0.5)
            .count();
        if p.score < opts.confident_score && p.support < opts.min_support {
            continue;
        }
        // With a calibration, the refined feet must still stand in the search area.
        if cam.is_some()
            && !p
                .feet_court_m
                .is_some_and(|g| CourtPoint::new(g[0], g[1]).within_runoff(opts.area_margin_m))
        {
            continue;
        }
        // A net post with the net's tape running down from it is person-shaped to HOG.
        if let Some(c) = cam {
            // Its whole height inside the middle of the window.
            let [bx, by, bw, bh] = p.window_px;
            let on_post = court::Court::net_posts().iter().any(|post| {
                [0.0, court::NET_HEIGHT_POST_M].iter().all(|&z| {
                    c.project([post.x, post.y, z]).is_some_and(|q| {
                        (q.u - (bx + bw / 2.0)).abs() < 0.25 * bw && q.v >= by && q.v <= by + bh
                    })
                })
            });
            if on_post {
                continue;
            }
        }
        // …and stand 1.34–2.35 m tall (the search range with its slack for posture and the box).
        if cam.is_some()
            && !p.height_m.is_some_and(|h| {
                h >= opts.height_m[0] / opts.height_slack
                    && h <= opts.height_m[1] * opts.height_slack
            })
        {
            continue;
        }
        // Two windows on one person (head to knees, head to feet) share the refined feet.
        // A smaller window inside a found person is a part of that person.
        let dup = players.iter().any(|q| {
            let same_feet = (q.feet_px[0] - p.feet_px[0]).abs()
                < 0.5 * q.bbox_px[2].max(p.bbox_px[2])
                && (q.feet_px[1] - p.feet_px[1]).abs() < 0.1 * q.bbox_px[3].max(p.bbox_px[3]);
            let [x, y, w, h] = p.window_px;
            let (cu, cv) = (x + w / 2.0, y + h / 2.0);
            let [qx, qy, qw, qh] = q.bbox_px;
            let inside = cu >= qx && cu <= qx + qw && cv >= qy && cv <= qy + qh;
            // Most of this window lies in a better one's: a part of the same person.
            let [ax, ay, aw, ah] = q.window_px;
            let ix = (x + w).min(ax + aw) - x.max(ax);
            let iy = (y + h).min(ay + ah) - y.max(ay);
            let nested = ix > 0.0 && iy > 0.0 && ix * iy > 0.6 * w * h;
            same_feet || inside || nested
        });
        if !dup {
            players.push(p);
        }
    }
    players.truncate(opts.max_players);
    players
}

/// Refine the feet of a detection and place it on the court.
///
/// None when no legs are found below the window's person.
fn place(img: &RgbImage, camera: Option<&Camera>, d: Detection) -> Option<Player> {
    let [x, y, bw, bh] = d.bbox_px;
    let top_v = y + HEAD_FRAC * bh;
    let (fu, fv) = refine_feet(img, [x, y, bw, bh])?;
    let feet_court = camera.and_then(|c| c.court_from_image(ImagePoint::new(fu, fv)));
    let height_m = camera
        .zip(feet_court)
        .and_then(|(c, g)| standing_height(c, g, top_v));
    let ph = (fv - top_v).max(1.0);
    let pw = ph * 0.35;
    Some(Player {
        window_px: d.bbox_px,
        bbox_px: [fu - pw / 2.0, top_v, pw, ph],
        feet_px: [fu, fv],
        feet_court_m: feet_court.map(|g| [g.x, g.y]),
        height_m,
        score: d.score,
        support: 0,
    })
}

/// Per-channel median of a row segment of `img` (every second pixel).
fn row_median(img: &RgbImage, v: u32, u0: u32, u1: u32, buf: &mut [Vec<u8>; 3]) -> [f64; 3] {
    channel_median((u0..=u1).step_by(2).map(|u| img.get_pixel(u, v).0), buf)
}

/// Per-channel median of some pixels (`buf` is scratch space).
pub(crate) fn channel_median(
    pixels: impl Iterator<Item = [u8; 3]>,
    buf: &mut [Vec<u8>; 3],
) -> [f64; 3] {
    for b in buf.iter_mut() {
        b.clear();
    }
    for p in pixels {
        for c in 0..3 {
            buf[c].push(p[c]);
        }
    }
    let mut out = [0.0; 3];
    for c in 0..3 {
        buf[c].sort_unstable();
        out[c] = f64::from(buf[c].get(buf[c].len() / 2).copied().unwrap_or(0));
    }
    out
}

/// True when pixel `p` is neither the ground colour `g` nor its shadow (darker, about the same
/// colour: the sky light in a shadow shifts the chromaticity a little).
pub(crate) fn differs_from_ground(p: [u8; 3], g: [f64; 3]) -> bool {
    let p = [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])];
    let (psum, gsum) = (p.iter().sum::<f64>(), g.iter().sum::<f64>().max(1.0));
    let chroma = (0..3)
        .map(|c| (p[c] / psum.max(1.0) - g[c] / gsum).abs())
        .sum::<f64>();
    let shadow = psum < 0.92 * gsum && psum > 0.2 * gsum && chroma < 0.16;
    !shadow && (chroma > 0.08 || psum - gsum > 60.0 || psum < 0.2 * gsum)
}

/// True when pixel `p` looks like the white paint of a court line on ground `g`: neutral and
/// brighter than the ground.
pub(crate) fn is_paint(p: [u8; 3], g: [f64; 3]) -> bool {
    let (lo, hi) = (p.iter().min().copied(), p.iter().max().copied());
    let spread = hi.unwrap_or(0) - lo.unwrap_or(0);
    let psum: f64 = p.iter().map(|&x| f64::from(x)).sum();
    spread < 40 && psum > g.iter().sum::<f64>() + 60.0
}

/// The feet of the person found by window `b`: from the knees down, the pixels of the window's
/// middle that differ from their row's ground colour (the median of a row segment twice the
/// window's width) and are not its shadow belong to the legs; they are followed down as long as
/// they stay connected, through short gaps, past the window's bottom if the legs go on (the
/// detector often frames head to knees). Returns the ground point between the feet: across, the
/// middle of the legs' extent over the last rows; down, the mean bottom row of the columns that
/// end near the lowest one (both feet of a stride).
fn refine_feet(img: &RgbImage, b: [f64; 4]) -> Option<(f64, f64)> {
    let (iw, ih) = (i64::from(img.width()), i64::from(img.height()));
    let [x, y, bw, bh] = b;
    let c0 = (x + bw * 0.15).round().max(0.0) as i64;
    let c1 = ((x + bw * 0.85).round() as i64).min(iw - 1);
    let (g0, g1) = (
        (x - bw * 0.5).round().max(0.0) as u32,
        ((x + bw * 1.5).round() as i64).min(iw - 1) as u32,
    );
    let knee = (y + bh * 0.62).round().max(0.0) as i64;
    let end = ((y + bh * 1.6).round() as i64).min(ih - 1);
    if c1 <= c0 || knee >= end {
        return None;
    }
    let width = (c1 - c0 + 1) as usize;
    let min_px = ((bw * 0.02).round() as usize).max(1);
    let max_gap = ((bh * 0.03).round() as i64).max(2);
    let grow = ((bw * 0.01).round() as usize).max(1);
    let mut buf: [Vec<u8>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    let mut prev: Option<Vec<bool>> = None;
    let mut lowest: Option<i64> = None;
    let mut spans: Vec<(i64, usize, usize)> = Vec::new();
    // Per column of the legs, the lowest row where it is still a leg pixel.
    let mut col_low: Vec<Option<i64>> = vec![None; width];
    let mut gap = 0;
    for v in knee..=end {
        let ground = row_median(img, v as u32, g0, g1, &mut buf);
        let row: Vec<bool> = (c0..=c1)
            .map(|u| differs_from_ground(img.get_pixel(u as u32, v as u32).0, ground))
            .collect();
        // Legs only narrow or widen slowly downwards; a court line or a shadow leaving the feet
        // sideways is cut off where it leaves the legs' span.
        let row: Vec<bool> = match &prev {
            None => row,
            Some(p) => {
                let lo = p.iter().position(|b| *b).unwrap_or(0).saturating_sub(grow);
                let hi = (p.iter().rposition(|b| *b).unwrap_or(width - 1) + grow).min(width - 1);
                (0..width)
                    .map(|i| {
                        row[i]
                            && i >= lo
                            && i <= hi
                            && (i.saturating_sub(2)..=(i + 2).min(width - 1)).any(|j| p[j])
                    })
                    .collect()
            }
        };
        let cols: Vec<usize> = (0..width).filter(|i| row[*i]).collect();
        // A row lit almost all across is a court line or a ground edge, not legs: step over it.
        if cols.len() * 10 > width * 7 {
            continue;
        }
        if cols.len() < min_px {
            if prev.is_some() {
                gap += 1;
                if gap > max_gap {
                    break;
                }
            }
            continue;
        }
        gap = 0;
        for &c in &cols {
            col_low[c] = Some(v);
        }
        spans.push((v, cols[0], cols[cols.len() - 1]));
        lowest = Some(v);
        prev = Some(row);
    }
    let lowest = lowest?;
    // Between the feet: the middle of the legs' extent over the last few rows.
    let foot_rows = ((bh * 0.04).round() as i64).max(2);
    let (mut lo, mut hi) = (usize::MAX, 0);
    for &(v, a, b) in &spans {
        if v > lowest - foot_rows {
            lo = lo.min(a);
            hi = hi.max(b);
        }
    }
    // A walking player's front foot is lower in the image than the back one, and the ground
    // point under the body lies between them: the mean of the columns' lowest rows near the
    // bottom (both feet; not the columns between the legs, which end far higher).
    let near: Vec<f64> = col_low
        .iter()
        .flatten()
        .filter(|&&v| v >= lowest - FEET_BAND * bh.round() as i64 / 100)
        .map(|&v| v as f64)
        .collect();
    let v_feet = if near.is_empty() {
        lowest as f64
    } else {
        near.iter().sum::<f64>() / near.len() as f64
    };
    Some((c0 as f64 + 0.5 * (lo + hi) as f64, v_feet + 0.5))
}

/// How far above the lowest leg pixel a foot's bottom may be, percent of the window height.
const FEET_BAND: i64 = 8;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_region_of_scale_one_is_a_crop() {
        let img = RgbImage::from_fn(40, 30, |x, y| image::Rgb([x as u8, y as u8, (x + y) as u8]));
        let r = resize_region(&img, 5.0, 7.0, 1.0, 10, 8);
        for y in 0..8 {
            for x in 0..10 {
                assert_eq!(r.get_pixel(x, y), img.get_pixel(x + 5, y + 7));
            }
        }
    }

    #[test]
    fn rotated_sampling_turns_the_image() {
        let img = RgbImage::from_fn(40, 30, |x, y| image::Rgb([x as u8, y as u8, (x * y) as u8]));
        // The identity map is a crop.
        let r = sample_rotated(&img, |i, j| [i + 3.0, j + 4.0], 10, 8);
        for (x, y, p) in r.enumerate_pixels() {
            assert_eq!(p, img.get_pixel(x + 3, y + 4));
        }
        // A quarter turn about (20, 15): output (i, j) reads image (20 - (j - 4), 15 + (i - 5)).
        let r = sample_rotated(&img, |i, j| [20.0 - (j - 4.0), 15.0 + (i - 5.0)], 10, 8);
        for (i, j, p) in r.enumerate_pixels() {
            let (u, v) = (24 - j, 10 + i);
            assert_eq!(p, img.get_pixel(u, v), "({i}, {j})");
        }
        assert_eq!(sample_rotated(&img, |i, j| [i, j], 0, 5).width(), 0);
    }

    #[test]
    fn lean_buckets() {
        let deg = |d: f64| d.to_radians();
        assert_eq!(lean_bucket(deg(0.0)), 0);
        assert_eq!(lean_bucket(deg(4.9)), 0);
        assert_eq!(lean_bucket(deg(-4.9)), 0);
        assert_eq!(lean_bucket(deg(5.5)), 1);
        assert_eq!(lean_bucket(deg(-9.0)), -1);
        assert_eq!(lean_bucket(deg(14.0)), 2);
        assert_eq!(lean_bucket(deg(-20.0)), -3);
    }

    #[test]
    fn figure_mask_sees_a_figure_not_lines_or_shadow() {
        // Green ground; a white line across; a darker green shadow; a red-and-blue figure.
        let img = RgbImage::from_fn(640, 480, |x, y| {
            if (200..=211).contains(&y) {
                image::Rgb([235, 235, 235])
            } else if (100..=160).contains(&x) && (300..=340).contains(&y) {
                image::Rgb([40, 80, 45])
            } else if (400..=430).contains(&x) && (150..=390).contains(&y) {
                if y < 270 {
                    image::Rgb([200, 40, 40])
                } else {
                    image::Rgb([30, 40, 160])
                }
            } else {
                image::Rgb([70, 140, 80])
            }
        });
        let f = FigureMask::new(&img);
        assert!(f.stands(400.0, 432.0, 150.0, 390.0, 0.9), "the figure");
        assert!(!f.stands(40.0, 380.0, 190.0, 222.0, 0.1), "the line");
        assert!(!f.stands(100.0, 160.0, 300.0, 340.0, 0.1), "the shadow");
        assert!(!f.stands(500.0, 600.0, 0.0, 480.0, 0.05), "bare ground");
    }

    #[test]
    fn tiny_images_have_no_players() {
        let img = RgbImage::new(50, 60);
        assert!(detect_players(
            &img,
            None,
            &LinearSvm::default_people(),
            &PlayerOptions::default()
        )
        .is_empty());
    }
}
