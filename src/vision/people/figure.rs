//! The figure mask: what is neither ground, shadow nor line paint, so windows are scored only
//! where something stands on the ground.

use super::*;

/// Where something stands on the ground: a quarter-resolution map of the pixels that differ from
/// the ground colour around them (as [`differs_from_ground`] judges, so shadows stay ground), with
/// per-row prefix sums for O(1) counts along a row. The ground colour at a pixel is judged three
/// ways, the median of the row over ±4 chunks of 64 pixels and over the 4 chunks to its left and
/// to its right (for a surface's edge); a pixel differing from all three is figure. A person
/// narrower than four chunks never sets the ground colour of its own pixels.
pub(super) struct FigureMask {
    pub(super) w: usize,
    pub(super) h: usize,
    /// `prefix[r * (w + 1) + c]`: figure pixels in row r before column c.
    pub(super) prefix: Vec<u32>,
}

impl FigureMask {
    pub(super) fn new(img: &RgbImage) -> Self {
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
    pub(super) fn stands(&self, u0: f64, u1: f64, v0: f64, v1: f64, min_frac: f64) -> bool {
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

/// Quarter resolution of the figure mask.
pub(super) const FIGURE_STEP: usize = 4;
/// Chunk width of the figure mask's row medians, quarter-resolution pixels.
pub(super) const FIGURE_CHUNK: usize = 16;
