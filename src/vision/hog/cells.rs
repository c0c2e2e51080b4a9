//! The blocks' histograms, built from the 8×8 cells they share.
//!
//! A block's weight at one of its pixels, the Gaussian window times the bilinear weights of its
//! four cells, is a product of a weight along the rows and one along the columns. And a block is
//! four 8×8 cells of pixels, each the top-left, top-right, bottom-left or bottom-right quarter
//! of it; each cell is that quarter of four blocks. So each cell's pixels are visited once, their
//! votes summed along each row with the column weights of both its places across a block, then
//! down the cell with the row weights of both its places down one: four quarters, one for each
//! place, and a block is the sum of its four cells' quarters. (OpenCV sums each block's 256
//! pixels with their 2D weights, which visits every pixel four times; the sums are the same to
//! rounding.)

use super::{gradients_of, Scratch, BLOCK_LEN, NBINS};
use image::RgbImage;

/// Values of one cell's four quarters: `[place down · 2 + cell down][bin][place across · 2 +
/// cell across]`, where a place is 0 for the block's first half (top or left) and 1 for its
/// second, and a cell is the block's cell (0 or 1) that the value goes to.
pub(super) const QUARTERS_LEN: usize = 4 * NBINS * 4;

/// One cell's four quarters (see [`QUARTERS_LEN`]).
pub(super) type Quarters = [f32; QUARTERS_LEN];

/// Along one axis of a block, position `p` (0–15): the weight of each of the block's two cells,
/// the Gaussian window (σ = 4) times the bilinear weight of the cell.
fn axis_weights() -> &'static [[f32; 2]; 16] {
    use std::sync::OnceLock;
    static W: OnceLock<[[f32; 2]; 16]> = OnceLock::new();
    W.get_or_init(|| {
        let sigma = 4.0f32;
        let scale = 1.0 / (sigma * sigma * 2.0);
        std::array::from_fn(|p| {
            let d = p as f32 - 8.0;
            let g = (-(d * d) * scale).exp();
            let c = (p as f32 + 0.5) / 8.0 - 0.5;
            let c0 = c.floor() as i32;
            let f = c - c0 as f32;
            let mut out = [0f32; 2];
            for (ci, wc) in [(c0, 1.0 - f), (c0 + 1, f)] {
                if (0..2).contains(&ci) {
                    out[ci as usize] = g * wc;
                }
            }
            out
        })
    })
}

/// For position `i` (0–7) within a cell, its weights in both places: `[place 0 cell 0, place 0
/// cell 1, place 1 cell 0, place 1 cell 1]` (the same along either axis).
fn place_weights() -> &'static [[f32; 4]; 8] {
    use std::sync::OnceLock;
    static W: OnceLock<[[f32; 4]; 8]> = OnceLock::new();
    W.get_or_init(|| {
        let a = axis_weights();
        std::array::from_fn(|i| [a[i][0], a[i][1], a[i + 8][0], a[i + 8][1]])
    })
}

/// The four quarters of the 8×8 cell whose top-left pixel is `(x0, y0)` in gradients stored row
/// by row, `stride` pixels a row (on the CPU's widest instructions: a function of its own on
/// baseline ones, where inlined into a loop over cells it spilled its sums and ran at half the
/// speed).
pub(super) fn cell_quarters(
    weights: &[[f32; 2]],
    bins: &[[u8; 2]],
    stride: usize,
    x0: usize,
    y0: usize,
) -> Quarters {
    crate::simd::fast(
        #[inline(always)]
        || quarters_of(weights, bins, stride, x0, y0),
    )
}

/// [`cell_quarters`], inlined where it is called.
#[inline(always)]
fn quarters_of(
    weights: &[[f32; 2]],
    bins: &[[u8; 2]],
    stride: usize,
    x0: usize,
    y0: usize,
) -> Quarters {
    let pw = place_weights();
    // Per bin, the cell's four quarters' sums down the rows with the row weights, a row at a
    // time (each value adds its rows in order, top to bottom).
    let mut acc = [[[0f32; 4]; 4]; NBINS];
    for (i, vw) in pw.iter().enumerate() {
        // This row's votes per bin, summed along it with the column weights: in two sets, the
        // even columns' and the odd columns' (neighbours often vote for the same bin: one set
        // would make each vote wait for the one before). A bin taken at most NBINS − 1 needs no
        // bounds check.
        let mut row = [[[0f32; 4]; NBINS]; 2];
        let p0 = (y0 + i) * stride + x0;
        let (wrow, brow) = (&weights[p0..p0 + 8], &bins[p0..p0 + 8]);
        for j in 0..8 {
            let [a0, a1] = wrow[j];
            let cw = &pw[j];
            let bin = |k: usize| usize::from(brow[j][k]).min(NBINS - 1);
            let (r0, r1) = (bin(0), bin(1));
            let set = &mut row[j & 1];
            for (h, &w) in set[r0].iter_mut().zip(cw) {
                *h += a0 * w;
            }
            for (h, &w) in set[r1].iter_mut().zip(cw) {
                *h += a1 * w;
            }
        }
        for (bin, ab) in acc.iter_mut().enumerate() {
            let mut r = row[0][bin];
            for (a, b) in r.iter_mut().zip(&row[1][bin]) {
                *a += b;
            }
            for (ak, &v) in ab.iter_mut().zip(vw) {
                for (a, &x) in ak.iter_mut().zip(&r) {
                    *a += v * x;
                }
            }
        }
    }
    let mut out = [0f32; QUARTERS_LEN];
    for (bin, ab) in acc.iter().enumerate() {
        for (k, ak) in ab.iter().enumerate() {
            let i = (k * NBINS + bin) * 4;
            out[i..i + 4].copy_from_slice(ak);
        }
    }
    out
}

/// The normalised histogram of a block from its four cells' quarters, top-left, top-right,
/// bottom-left, bottom-right: in the block's layout (cells column by column, each cell's bins).
pub(super) fn block_of(cells: [&Quarters; 4], out: &mut [f32]) {
    let mut hist = [0f32; BLOCK_LEN];
    for (q, quarters) in cells.iter().enumerate() {
        let (across, down) = (q & 1, q >> 1);
        for cy in 0..2 {
            for bin in 0..NBINS {
                let i = ((down * 2 + cy) * NBINS + bin) * 4 + across * 2;
                for cx in 0..2 {
                    hist[(cx * 2 + cy) * NBINS + bin] += quarters[i + cx];
                }
            }
        }
    }
    out.copy_from_slice(&hist);
    // L2-Hys: normalise, clip at 0.2, normalise again (OpenCV's epsilons).
    let sum: f32 = out.iter().map(|v| v * v).sum();
    let s = 1.0 / (sum.sqrt() + 0.1 * out.len() as f32);
    let mut sum2 = 0.0;
    for v in out.iter_mut() {
        *v = (*v * s).min(0.2);
        sum2 += *v * *v;
    }
    let s2 = 1.0 / (sum2.sqrt() + 1e-3);
    for v in out.iter_mut() {
        *v *= s2;
    }
}

/// Each row of cells with a needed one in `need` (a grid `cols` wide): its index, its marks, and
/// the cells from its first needed one to its last. [`Cells::new`] works out each such row's
/// gradients over those cells, and [`pixel_spans`] says which pixels that reads.
fn needed_rows(
    need: &[bool],
    cols: usize,
) -> impl Iterator<Item = (usize, &[bool], std::ops::Range<usize>)> {
    need.chunks(cols.max(1))
        .enumerate()
        .filter_map(|(cy, row)| {
            let first = row.iter().position(|&n| n)?;
            let last = row.iter().rposition(|&n| n)?;
            Some((cy, row, first..last + 1))
        })
}

/// Per pixel row of a `w × h` image, the columns that [`Cells::new`] reads for the cells marked
/// in `need` (a grid `cols` wide): each row of cells from its first needed cell to its last, and
/// the pixels round them that their gradients read (a pixel either side, a row above and below).
pub(super) fn pixel_spans(
    need: &[bool],
    cols: usize,
    (w, h): (usize, usize),
) -> Vec<std::ops::Range<usize>> {
    let mut spans = vec![0..0; h];
    for (cy, _, cells) in needed_rows(need, cols) {
        let (x0, x1) = (
            (cells.start * 8).saturating_sub(1),
            (cells.end * 8 + 1).min(w),
        );
        for span in &mut spans[(cy * 8).saturating_sub(1)..(cy * 8 + 9).min(h)] {
            *span = if span.start >= span.end {
                x0..x1
            } else {
                span.start.min(x0)..span.end.max(x1)
            };
        }
    }
    spans
}

/// The quarters of the cells of an image that some blocks need, each computed from gradients
/// worked out only where those cells lie.
pub(super) struct Cells {
    cols: usize,
    /// Per cell of the grid, the index of its quarters in `quarters` (needed cells only).
    slot: Vec<u32>,
    quarters: Vec<Quarters>,
}

impl Cells {
    /// The cells of `level` (a grid `cols` wide, cell `(cx, cy)` at pixel `(8 cx, 8 cy)`) marked
    /// in `need`, row by row. Each row of cells has its gradients worked out once, over the
    /// columns from its first needed cell to its last (on the CPU's widest instructions).
    pub(super) fn new(level: &RgbImage, need: &[bool], cols: usize) -> Self {
        let mut slot = vec![0u32; need.len()];
        let mut quarters = Vec::with_capacity(need.iter().filter(|&&n| n).count());
        let (mut weights, mut bins) = (Vec::new(), Vec::new());
        let mut scratch = Scratch::default();
        crate::simd::fast(
            #[inline(always)]
            || {
                for (cy, row, cells) in needed_rows(need, cols) {
                    let span = cells.len() * 8;
                    weights.resize(8 * span, [0f32; 2]);
                    bins.resize(8 * span, [0u8; 2]);
                    gradients_of(
                        level,
                        cy * 8..cy * 8 + 8,
                        cells.start * 8..cells.end * 8,
                        &mut weights,
                        &mut bins,
                        &mut scratch,
                    );
                    for cx in cells.clone().filter(|&cx| row[cx]) {
                        slot[cy * cols + cx] = quarters.len() as u32;
                        quarters.push(cell_quarters(
                            &weights,
                            &bins,
                            span,
                            (cx - cells.start) * 8,
                            0,
                        ));
                    }
                }
            },
        );
        Self {
            cols,
            slot,
            quarters,
        }
    }

    /// The normalised histogram of the block whose top-left cell is `(cx, cy)` (its four cells
    /// must have been needed).
    pub(super) fn block(&self, cx: usize, cy: usize, out: &mut [f32]) {
        let at = |x: usize, y: usize| &self.quarters[self.slot[y * self.cols + x] as usize];
        block_of(
            [
                at(cx, cy),
                at(cx + 1, cy),
                at(cx, cy + 1),
                at(cx + 1, cy + 1),
            ],
            out,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The row and column weights multiply to OpenCV's 2D block weights: the Gaussian of the
    /// distance from the block's centre times the bilinear weight of each cell.
    #[test]
    fn separable_weights_are_the_block_weights() {
        let a = axis_weights();
        for i in 0..16 {
            for j in 0..16 {
                let (di, dj) = (i as f32 - 8.0, j as f32 - 8.0);
                let g = (-(di * di + dj * dj) / 32.0).exp();
                let bil = |p: usize, cell: usize| {
                    let c = (p as f32 + 0.5) / 8.0 - 0.5;
                    (1.0 - (c - cell as f32).abs()).max(0.0)
                };
                for (cx, cy) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                    let want = g * bil(j, cx) * bil(i, cy);
                    let got = a[j][cx] * a[i][cy];
                    assert!((got - want).abs() < 1e-6, "({i}, {j}) cell ({cx}, {cy})");
                }
            }
        }
    }
}
