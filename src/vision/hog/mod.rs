//! Histograms of oriented gradients (Dalal & Triggs) computed exactly as OpenCV's
//! `HOGDescriptor` does with its defaults, so OpenCV's trained people detector can be used as is:
//! 64×128 window, 16×16 blocks with stride 8, 8×8 cells, 9 unsigned orientation bins, a Gaussian
//! block window (σ = 4), L2-Hys normalisation (clip 0.2), gamma correction (square root of the
//! pixel values), and per pixel the gradient of the colour channel with the largest magnitude.
//!
//! Layout (as OpenCV's): blocks column by column (x outer, y inner), in each block the four cells
//! column by column, in each cell the 9 bins.

mod cells;

use image::RgbImage;

/// Window width, pixels.
pub const WIN_W: usize = 64;
/// Window height, pixels.
pub const WIN_H: usize = 128;
/// Orientation bins.
pub const NBINS: usize = 9;
/// Blocks across and down a window.
pub const BLOCKS: (usize, usize) = (7, 15);
/// Values per block.
pub const BLOCK_LEN: usize = 4 * NBINS;
/// Descriptor length.
pub const DESCRIPTOR_LEN: usize = BLOCKS.0 * BLOCKS.1 * BLOCK_LEN;

/// OpenCV's `fastAtan2`-style polynomial arctangent (degrees, 0–360), which its `cartToPolar`
/// uses; matching it keeps the bin weights identical. Written with selects, not branches, so
/// that the loop calling it vectorises.
#[inline(always)]
fn atan2_deg(y: f32, x: f32) -> f32 {
    const P1: f32 = 0.999_787_84 * (180.0 / std::f32::consts::PI);
    const P3: f32 = -0.325_808_4 * (180.0 / std::f32::consts::PI);
    const P5: f32 = 0.155_578_65 * (180.0 / std::f32::consts::PI);
    const P7: f32 = -0.044_326_556 * (180.0 / std::f32::consts::PI);
    let (ax, ay) = (x.abs(), y.abs());
    let eps = f64::EPSILON as f32;
    let steep = ax < ay;
    let (num, den) = if steep { (ax, ay) } else { (ay, ax) };
    let c = num / (den + eps);
    let c2 = c * c;
    let poly = (((P7 * c2 + P5) * c2 + P3) * c2 + P1) * c;
    let a = if steep { 90.0 - poly } else { poly };
    let a = if x < 0.0 { 180.0 - a } else { a };
    if y < 0.0 {
        360.0 - a
    } else {
        a
    }
}

/// Per-pixel gradient of an image: magnitude split between two orientation bins.
#[derive(Debug, Clone)]
pub struct Gradients {
    /// Width.
    pub width: usize,
    /// Height.
    pub height: usize,
    /// Per pixel the two weights (magnitude × (1 − f), magnitude × f).
    pub weights: Vec<[f32; 2]>,
    /// Per pixel the two bins.
    pub bins: Vec<[u8; 2]>,
}

/// Reflect-101 index (…, 2, 1, | 0, 1, …, n−1, | n−2, …).
fn reflect101(i: isize, n: usize) -> usize {
    let n = n as isize;
    if n == 1 {
        return 0;
    }
    let mut i = i;
    while i < 0 || i >= n {
        if i < 0 {
            i = -i;
        }
        if i >= n {
            i = 2 * n - 2 - i;
        }
    }
    i as usize
}

/// Gradients of the whole image (borders reflected as OpenCV's `BORDER_REFLECT_101`).
pub fn gradients(img: &RgbImage) -> Gradients {
    let (w, h) = (img.width() as usize, img.height() as usize);
    let mut weights = vec![[0f32; 2]; w * h];
    let mut bins = vec![[0u8; 2]; w * h];
    let mut scratch = Scratch::default();
    crate::simd::fast(
        #[inline(always)]
        || gradients_of(img, 0..h, 0..w, &mut weights, &mut bins, &mut scratch),
    );
    Gradients {
        width: w,
        height: h,
        weights,
        bins,
    }
}

/// The buffers [`gradients_of`] works in, kept from one call to the next on the same image (a
/// row's gamma planes are used again by a call that reads the same row over the same columns;
/// the planes do not say which image they came from).
#[derive(Default)]
struct Scratch {
    bdx: Vec<f32>,
    bdy: Vec<f32>,
    bmag: Vec<f32>,
    /// The gamma-corrected planes of three rows, each with its row and columns.
    slots: [(Option<RowKey>, [Vec<f32>; 3]); 3],
}

/// A row of gamma planes: the image row, and the first and one past the last column.
type RowKey = (usize, usize, usize);

/// The gradients of the pixels `cols` of the rows `rows` of an image (its borders reflected as
/// OpenCV's `BORDER_REFLECT_101`, so each pixel's gradient is the one [`gradients`] gives it),
/// row by row into `weights` and `bins` (`rows.len() × cols.len()` each).
#[inline(always)]
fn gradients_of(
    img: &RgbImage,
    rows: std::ops::Range<usize>,
    cols: std::ops::Range<usize>,
    weights: &mut [[f32; 2]],
    bins: &mut [[u8; 2]],
    scratch: &mut Scratch,
) {
    let (w, h) = (img.width() as usize, img.height() as usize);
    let raw = img.as_raw();
    let n = cols.len();
    if n == 0 {
        return;
    }
    // The gamma planes hold the columns `g0..g1`: `cols` and their neighbours in the image.
    let (g0, g1) = (cols.start.saturating_sub(1), (cols.end + 1).min(w));
    let off = cols.start - g0;
    // dx is 0 in the image's first and last columns (reflect-101 makes both neighbours of a
    // border pixel the same pixel); `lo..hi` are the output columns in between.
    let lo = usize::from(cols.start == 0);
    let hi = if cols.end == w { n - 1 } else { n }.max(lo);
    let mut taken = std::mem::take(scratch);
    let Scratch {
        bdx,
        bdy,
        bmag,
        slots,
    } = &mut taken;
    for v in [&mut *bdx, &mut *bdy, &mut *bmag] {
        v.resize(n, 0.0);
    }
    let (bdx, bdy, bmag) = (&mut bdx[..], &mut bdy[..], &mut bmag[..]);
    for (r, y) in rows.enumerate() {
        let (ym, yp) = (reflect101(y as isize - 1, h), reflect101(y as isize + 1, h));
        let needed = [ym, y, yp].map(|j| Some((j, g0, g1)));
        // Each row's planes computed once: a slot no longer needed takes the next row.
        for key in needed {
            if slots.iter().all(|s| s.0 != key) {
                if let Some(slot) = slots.iter_mut().find(|s| !needed.contains(&s.0)) {
                    let j = key.map_or(0, |k| k.0);
                    for p in &mut slot.1 {
                        p.resize(g1 - g0, 0.0);
                    }
                    gamma_row(&raw[(j * w + g0) * 3..(j * w + g1) * 3], &mut slot.1);
                    slot.0 = key;
                }
            }
        }
        let row_of = |k: Option<RowKey>| slots.iter().position(|s| s.0 == k).unwrap_or(0);
        let (sy, sm, sp) = (row_of(needed[1]), row_of(needed[0]), row_of(needed[2]));
        let planes = |slot: usize| -> [&[f32]; 3] {
            let [b, g, r] = &slots[slot].1;
            [b, g, r]
        };
        strongest_gradient(
            [&mut *bmag, &mut *bdx, &mut *bdy],
            [planes(sy), planes(sm), planes(sp)],
            off,
            lo..hi,
        );
        let (wrow, brow) = (
            &mut weights[r * n..(r + 1) * n],
            &mut bins[r * n..(r + 1) * n],
        );
        bin_row(wrow, brow, bmag, bdx, bdy);
    }
    *scratch = taken;
}

/// The gamma-corrected planes (square roots of the values) of one row of RGB pixels, blue
/// first (OpenCV's order decides ties between channels), looked up in a table of the 256 square
/// roots (each exactly the `sqrt` it replaces).
#[inline(always)]
fn gamma_row(px: &[u8], planes: &mut [Vec<f32>; 3]) {
    use std::sync::OnceLock;
    static ROOTS: OnceLock<[f32; 256]> = OnceLock::new();
    let roots = ROOTS.get_or_init(|| std::array::from_fn(|i| (i as f32).sqrt()));
    let [pb, pg, pr] = planes;
    for (((p, b), g), r) in px
        .chunks_exact(3)
        .zip(pb.iter_mut())
        .zip(pg.iter_mut())
        .zip(pr.iter_mut())
    {
        *b = roots[usize::from(p[2])];
        *g = roots[usize::from(p[1])];
        *r = roots[usize::from(p[0])];
    }
}

/// One row's bins and weights from the kept gradients `(bdx, bdy)` and their squared magnitudes
/// `bmag`, eight pixels at a time (on fixed-size arrays the arctangent, the bin arithmetic and
/// its integer selects vectorise).
#[inline(always)]
fn bin_row(wrow: &mut [[f32; 2]], brow: &mut [[u8; 2]], bmag: &[f32], bdx: &[f32], bdy: &[f32]) {
    // Floats only, no float-to-integer casts (Rust's saturating `as` stays scalar on SSE2):
    // 2²³ added to a float below it rounds it to an integer, and an integer below 2²³ plus 2²³
    // holds that integer in its low mantissa bits.
    const TWO_23: f32 = 8_388_608.0;
    #[inline(always)]
    fn run(wr: &mut [[f32; 2]], br: &mut [[u8; 2]], bm: &[f32], dx: &[f32], dy: &[f32]) {
        let angle_scale = NBINS as f32 / 180.0;
        let nbins = NBINS as f32;
        for k in 0..wr.len() {
            let mag = bm[k].max(0.0).sqrt();
            let a = atan2_deg(dy[k], dx[k]) * angle_scale - 0.5;
            // floor(a) for −0.5 ≤ a < 18: −1 below 0, else a rounded to the nearest integer (at
            // and above 2²³ floats are whole), less one where that rounded up.
            let r = (a + TWO_23) - TWO_23;
            let t = if a < 0.0 {
                -1.0
            } else if r > a {
                r - 1.0
            } else {
                r
            };
            let f = a - t;
            let h0 = if t < 0.0 {
                t + nbins
            } else if t >= nbins {
                t - nbins
            } else {
                t
            };
            let h1 = if h0 + 1.0 >= nbins { 0.0 } else { h0 + 1.0 };
            let bits = |h: f32| ((h + TWO_23).to_bits() & 0xff) as u8;
            wr[k] = [mag * (1.0 - f), mag * f];
            br[k] = [bits(h0), bits(h1)];
        }
    }
    let n = wrow.len() / 8 * 8;
    for ((((w8, b8), m8), x8), y8) in wrow[..n]
        .chunks_exact_mut(8)
        .zip(brow[..n].chunks_exact_mut(8))
        .zip(bmag[..n].chunks_exact(8))
        .zip(bdx[..n].chunks_exact(8))
        .zip(bdy[..n].chunks_exact(8))
    {
        let (mut w, mut b) = ([[0f32; 2]; 8], [[0u8; 2]; 8]);
        let (mut m, mut x, mut y) = ([0f32; 8], [0f32; 8], [0f32; 8]);
        m.copy_from_slice(m8);
        x.copy_from_slice(x8);
        y.copy_from_slice(y8);
        run(&mut w, &mut b, &m, &x, &y);
        w8.copy_from_slice(&w);
        b8.copy_from_slice(&b);
    }
    let (wt, bt) = (&mut wrow[n..], &mut brow[n..]);
    run(wt, bt, &bmag[n..], &bdx[n..], &bdy[n..]);
}

/// Per pixel of one output row, the gradient `(dx, dy)` of the colour channel with the largest
/// squared magnitude (ties keep the earlier channel) and that magnitude, into `[mag, gx, gy]`:
/// from each channel's gamma planes of the row itself, the row above and the row below
/// (`[row, up, down]`, each holding the output's pixel `k` at `k + off`). dx is 0 outside
/// `inner` (reflect-101 makes a border pixel's neighbours across the same pixel). Eight pixels
/// at a time in registers, the three channels together (the selects vectorise on fixed-size
/// arrays).
#[inline(always)]
fn strongest_gradient(
    [mag, gx, gy]: [&mut [f32]; 3],
    [row, up, down]: [[&[f32]; 3]; 3],
    off: usize,
    inner: std::ops::Range<usize>,
) {
    let n = mag.len();
    let one = |k: usize| {
        let mut best = (-1.0f32, 0.0f32, 0.0f32);
        for c in 0..3 {
            let dx = if inner.contains(&k) {
                row[c][k + off + 1] - row[c][k + off - 1]
            } else {
                0.0
            };
            let dy = down[c][k + off] - up[c][k + off];
            let m = dx * dx + dy * dy;
            if best.0 < m {
                best = (m, dx, dy);
            }
        }
        best
    };
    let mut k = 0;
    while k < n && (k < inner.start || k + 8 > inner.end) {
        (mag[k], gx[k], gy[k]) = one(k);
        k += 1;
    }
    while k + 8 <= inner.end {
        let (mut m8, mut x8, mut y8) = ([-1f32; 8], [0f32; 8], [0f32; 8]);
        for c in 0..3 {
            let r = &row[c][k + off - 1..k + off + 9];
            let (u, d) = (&up[c][k + off..k + off + 8], &down[c][k + off..k + off + 8]);
            let (mut dx, mut dy) = ([0f32; 8], [0f32; 8]);
            for i in 0..8 {
                dx[i] = r[i + 2] - r[i];
                dy[i] = d[i] - u[i];
            }
            for i in 0..8 {
                let m = dx[i] * dx[i] + dy[i] * dy[i];
                let larger = m8[i] < m;
                m8[i] = if larger { m } else { m8[i] };
                x8[i] = if larger { dx[i] } else { x8[i] };
                y8[i] = if larger { dy[i] } else { y8[i] };
            }
        }
        mag[k..k + 8].copy_from_slice(&m8);
        gx[k..k + 8].copy_from_slice(&x8);
        gy[k..k + 8].copy_from_slice(&y8);
        k += 8;
    }
    while k < n {
        (mag[k], gx[k], gy[k]) = one(k);
        k += 1;
    }
}

/// The normalised histogram of the 16×16 block whose top-left pixel is `(bx, by)`.
fn block(g: &Gradients, bx: usize, by: usize, out: &mut [f32]) {
    let cell = |x: usize, y: usize| cells::cell_quarters(&g.weights, &g.bins, g.width, x, y);
    let (tl, tr) = (cell(bx, by), cell(bx + 8, by));
    let (bl, br) = (cell(bx, by + 8), cell(bx + 8, by + 8));
    cells::block_of([&tl, &tr, &bl, &br], out);
}

/// The 3780-value descriptor of the 64×128 window at `(x, y)` of precomputed gradients.
pub fn window_descriptor(g: &Gradients, x: usize, y: usize) -> Vec<f32> {
    let mut d = vec![0f32; DESCRIPTOR_LEN];
    for bxi in 0..BLOCKS.0 {
        for byi in 0..BLOCKS.1 {
            let k = (bxi * BLOCKS.1 + byi) * BLOCK_LEN;
            block(g, x + bxi * 8, y + byi * 8, &mut d[k..k + BLOCK_LEN]);
        }
    }
    d
}

/// The descriptor of a 64×128 image (OpenCV's `hog.compute(patch)`).
///
/// # Panics
/// Never; an image of another size gives the descriptor of its top-left 64×128 window, or an
/// empty vector when it is smaller.
pub fn descriptor(img: &RgbImage) -> Vec<f32> {
    if (img.width() as usize) < WIN_W || (img.height() as usize) < WIN_H {
        return Vec::new();
    }
    window_descriptor(&gradients(img), 0, 0)
}

/// A linear SVM over descriptors: `score = w · d + bias` (positive: a person).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearSvm {
    /// Weights, one per descriptor value.
    pub weights: Vec<f32>,
    /// Bias.
    pub bias: f32,
}

/// OpenCV's default people detector (Dalal–Triggs, INRIA), shipped in `assets/` (Apache-2.0).
const PEOPLE_DETECTOR: &str = include_str!("../../../assets/opencv_default_people_detector.txt");

impl LinearSvm {
    /// Parse one coefficient per line: the weights, then the bias.
    ///
    /// # Errors
    /// A line that is not a number, or the wrong count.
    pub fn parse(text: &str, len: usize) -> Result<Self, String> {
        let v: Result<Vec<f32>, _> = text
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .map(str::parse::<f32>)
            .collect();
        let mut v = v.map_err(|e| format!("bad coefficient: {e}"))?;
        if v.len() != len + 1 {
            return Err(format!("{} coefficients, expected {}", v.len(), len + 1));
        }
        let bias = v.pop().unwrap_or(0.0);
        Ok(Self { weights: v, bias })
    }

    /// OpenCV's default people detector.
    pub fn default_people() -> Self {
        // The asset is checked by a test; an unparsable one would be a build problem.
        Self::parse(PEOPLE_DETECTOR, DESCRIPTOR_LEN).unwrap_or(Self {
            weights: vec![0.0; DESCRIPTOR_LEN],
            bias: -1.0,
        })
    }

    /// The score of a descriptor.
    pub fn score(&self, d: &[f32]) -> f32 {
        dot(&self.weights, d) + self.bias
    }
}

#[cfg(test)]
mod tests;

/// A window the detector scored as a person, in image pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    /// Box `[x, y, w, h]`, pixels.
    pub bbox_px: [f64; 4],
    /// SVM score.
    pub score: f32,
}

/// Settings of the sliding-window search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectOptions {
    /// Window step at each scale, pixels of that scale (a multiple of the 8-pixel block stride).
    pub stride: usize,
    /// Scale factor between pyramid levels.
    pub scale_step: f64,
    /// Smallest score kept.
    pub threshold: f32,
    /// Boxes overlapping more than this (intersection over union) are merged into the best.
    pub nms_iou: f64,
    /// Largest scale tried (window height 128 × this), or None for the whole image.
    pub max_scale: Option<f64>,
    /// Smallest scale tried (1 = the image as it is).
    pub min_scale: f64,
}

impl Default for DetectOptions {
    fn default() -> Self {
        Self {
            stride: 8,
            scale_step: 1.05,
            threshold: 0.0,
            nms_iou: 0.3,
            max_scale: None,
            min_scale: 1.0,
        }
    }
}

/// Intersection over union of two `[x, y, w, h]` boxes.
pub fn iou(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    let x0 = a[0].max(b[0]);
    let y0 = a[1].max(b[1]);
    let x1 = (a[0] + a[2]).min(b[0] + b[2]);
    let y1 = (a[1] + a[3]).min(b[1] + b[3]);
    let inter = (x1 - x0).max(0.0) * (y1 - y0).max(0.0);
    inter / (a[2] * a[3] + b[2] * b[3] - inter).max(1e-9)
}

/// Greedy non-maximum suppression: best first, drop boxes overlapping a kept one.
pub fn non_max_suppression(mut d: Vec<Detection>, iou_max: f64) -> Vec<Detection> {
    d.sort_by(|a, b| b.score.total_cmp(&a.score));
    let mut keep: Vec<Detection> = Vec::new();
    for x in d {
        if keep.iter().all(|k| iou(&k.bbox_px, &x.bbox_px) <= iou_max) {
            keep.push(x);
        }
    }
    keep
}

/// `a · b` (over the shorter's length) in eight interleaved sums (which vectorise; one running
/// sum is a chain of dependent additions the compiler may not reorder).
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: f32 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x8, y8) in ca.zip(cb) {
        for k in 0..8 {
            acc[k] += x8[k] * y8[k];
        }
    }
    acc.iter().sum::<f32>() + tail
}

/// [`dot`] of `a` with each of four slices at once, each sum worked out exactly as [`dot`] works
/// it out (the same eight lanes, the same order): `a`'s values are loaded once for the four,
/// and the four sets of lanes are independent chains of additions.
#[inline(always)]
fn dot4(a: &[f32], bs: [&[f32]; 4]) -> [f32; 4] {
    let n = bs.iter().fold(a.len(), |n, b| n.min(b.len()));
    let whole = n / 8 * 8;
    let mut acc = [[0f32; 8]; 4];
    for (j, a8) in a[..whole].chunks_exact(8).enumerate() {
        for (acc, b) in acc.iter_mut().zip(bs) {
            let b8 = &b[j * 8..j * 8 + 8];
            for k in 0..8 {
                acc[k] += a8[k] * b8[k];
            }
        }
    }
    std::array::from_fn(|i| {
        let tail: f32 = a[whole..n]
            .iter()
            .zip(&bs[i][whole..n])
            .map(|(x, y)| x * y)
            .sum();
        acc[i].iter().sum::<f32>() + tail
    })
}

/// Score the 64×128 windows of one image at a stride of `stride` pixels (a multiple of 8), the
/// windows `accept(x, y)` lets through only, each block computed once however many windows share
/// it (OpenCV's block cache). Returns `(x, y, score)` of the windows scoring above `threshold`.
pub fn scan_windows(
    level: &RgbImage,
    svm: &LinearSvm,
    stride: usize,
    threshold: f32,
    accept: &mut dyn FnMut(usize, usize) -> bool,
) -> Vec<(usize, usize, f32)> {
    let size = (level.width() as usize, level.height() as usize);
    let mut make = |_: &[std::ops::Range<usize>]| std::borrow::Cow::Borrowed(level);
    scan_windows_with(size, &mut make, svm, stride, threshold, accept)
}

/// [`scan_windows`] on a `w × h` level that is made only once the scan knows which of its pixels
/// it reads: `make(spans)` gives the level, right at least in the columns `spans[y]` of each row
/// `y` (its other pixels are not read, and a resampled level need not compute them).
pub fn scan_windows_with<'a>(
    (lw, lh): (usize, usize),
    make: &mut dyn FnMut(&[std::ops::Range<usize>]) -> std::borrow::Cow<'a, RgbImage>,
    svm: &LinearSvm,
    stride: usize,
    threshold: f32,
    accept: &mut dyn FnMut(usize, usize) -> bool,
) -> Vec<(usize, usize, f32)> {
    let mut out = Vec::new();
    if lw < WIN_W || lh < WIN_H {
        return out;
    }
    let (nbx, nby) = ((lw - 16) / 8 + 1, (lh - 16) / 8 + 1);
    let step = (stride / 8).max(1);
    // The windows to score (top-left blocks), then the cells their blocks need.
    let mut windows = Vec::new();
    let mut by0 = 0;
    while by0 * 8 + WIN_H <= lh {
        let mut bx0 = 0;
        while bx0 * 8 + WIN_W <= lw {
            if accept(bx0 * 8, by0 * 8) {
                windows.push((bx0, by0));
            }
            bx0 += step;
        }
        by0 += step;
    }
    let cols = nbx + 1;
    let mut need = vec![false; cols * (nby + 1)];
    for &(bx0, by0) in &windows {
        for cy in by0..=by0 + BLOCKS.1 {
            need[cy * cols + bx0..=cy * cols + bx0 + BLOCKS.0].fill(true);
        }
    }
    let level = make(&cells::pixel_spans(&need, cols, (lw, lh)));
    let cells = cells::Cells::new(&level, &need, cols);
    // The blocks the windows cover, in their bounding box of block columns and rows (the
    // geometry's band of rows, a crop's few columns: the rest of the level is never read).
    let (mut bx_lo, mut by_lo, mut bx_hi, mut by_hi) = (usize::MAX, usize::MAX, 0, 0);
    for &(bx0, by0) in &windows {
        (bx_lo, by_lo) = (bx_lo.min(bx0), by_lo.min(by0));
        (bx_hi, by_hi) = (bx_hi.max(bx0 + BLOCKS.0), by_hi.max(by0 + BLOCKS.1));
    }
    let (bw, bh) = (bx_hi.saturating_sub(bx_lo), by_hi.saturating_sub(by_lo));
    let mut blocks = vec![0f32; bw * bh * BLOCK_LEN];
    let mut computed = vec![false; bw * bh];
    // Four windows at a time, each column's weights loaded once for the four (a short last
    // group repeats its first window and drops the copies' scores), on the CPU's widest
    // instructions (eight lanes of a dot product are one AVX2 register).
    crate::simd::fast(
        #[inline(always)]
        || {
            for group in windows.chunks(4) {
                let four: [(usize, usize); 4] =
                    std::array::from_fn(|i| group[i.min(group.len() - 1)]);
                let mut sc = [svm.bias; 4];
                for bxi in 0..BLOCKS.0 {
                    // A window's blocks of one column are consecutive in `blocks`, as its
                    // weights are in the detector: one dot product of 15 blocks per column.
                    let b0 = four.map(|(bx0, by0)| (bx0 + bxi - bx_lo) * bh + (by0 - by_lo));
                    for (&(bx0, by0), &b0) in four.iter().zip(&b0).take(group.len()) {
                        for byi in 0..BLOCKS.1 {
                            let b = b0 + byi;
                            if !computed[b] {
                                cells.block(
                                    bx0 + bxi,
                                    by0 + byi,
                                    &mut blocks[b * BLOCK_LEN..(b + 1) * BLOCK_LEN],
                                );
                                computed[b] = true;
                            }
                        }
                    }
                    let k = bxi * BLOCKS.1 * BLOCK_LEN;
                    let n = BLOCKS.1 * BLOCK_LEN;
                    let dots = dot4(
                        &svm.weights[k..k + n],
                        b0.map(|b0| &blocks[b0 * BLOCK_LEN..b0 * BLOCK_LEN + n]),
                    );
                    for (s, d) in sc.iter_mut().zip(dots) {
                        *s += d;
                    }
                }
                for (&(bx0, by0), &s) in group.iter().zip(&sc) {
                    if s > threshold {
                        out.push((bx0 * 8, by0 * 8, s));
                    }
                }
            }
        },
    );
    out
}

/// Multi-scale sliding-window detection over the whole image (the image pyramid of
/// `detectMultiScale`; the geometry-aware search is `people::detect_players`).
pub fn detect_multiscale(img: &RgbImage, svm: &LinearSvm, opts: &DetectOptions) -> Vec<Detection> {
    let (w, h) = (f64::from(img.width()), f64::from(img.height()));
    let mut out = Vec::new();
    let mut scale = 1.0f64;
    let max_scale = opts
        .max_scale
        .unwrap_or(f64::INFINITY)
        .min((w / WIN_W as f64).min(h / WIN_H as f64));
    while scale < opts.min_scale {
        scale *= opts.scale_step;
    }
    while scale <= max_scale {
        let (sw, sh) = ((w / scale).round() as u32, (h / scale).round() as u32);
        let level = if (scale - 1.0).abs() < 1e-9 {
            img.clone()
        } else {
            image::imageops::resize(img, sw, sh, image::imageops::FilterType::Triangle)
        };
        let hits = scan_windows(&level, svm, opts.stride, opts.threshold, &mut |_, _| true);
        out.extend(hits.into_iter().map(|(x, y, score)| Detection {
            bbox_px: [
                x as f64 * scale,
                y as f64 * scale,
                WIN_W as f64 * scale,
                WIN_H as f64 * scale,
            ],
            score,
        }));
        scale *= opts.scale_step;
    }
    non_max_suppression(out, opts.nms_iou)
}
