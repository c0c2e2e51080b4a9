//! The Hough accumulator of [`super::lines`]: θ rows of ρ bins, voted once by the centre points,
//! with the votes of each line's points taken back after it is found, and the strongest peak
//! left found again and again.
//!
//! Finding the peak is most of the work of a naive loop: after a line's votes are taken back,
//! the maximum of nearly every row may have dropped. Here a row is brought up to date only when
//! it is next looked at (most never are again), and it keeps the maximum of each block of
//! [`BLOCK`] bins, so bringing it up to date rescans only the blocks its taken-back votes fell
//! in. The peaks are exactly those of taking every vote back at once and scanning every bin.

/// Bins per block whose maximum a row keeps.
const BLOCK: usize = 64;

/// How many stretches [`striped`] interleaves a list of points from.
const STRIPES: usize = 4;

/// Coefficients of one angle: the bin of point p is `p.x c + p.y s + o`, truncated.
pub(super) type AngleCoef = (f32, f32, f32);

/// The accumulator and what is needed to keep its peaks up to date.
pub(super) struct Accumulator {
    coef: Vec<AngleCoef>,
    n_rho: usize,
    /// `coef.len()` rows of `n_rho` votes.
    votes: Vec<i32>,
    /// Per row, the maximum of each block of its bins (as of the row's last update).
    block_max: Vec<i32>,
    /// Blocks per row.
    n_blocks: usize,
    /// Per row, an upper bound of its maximum: exact when the row is up to date.
    row_bound: Vec<i32>,
    /// The voters whose votes are taken back, in the order they were given to lines.
    taken: Vec<[f32; 2]>,
    /// How many of them each row has had taken back.
    settled: Vec<usize>,
}

/// 1.5 × 2²³: adding it to a float in [0, 2²²) rounds that to an integer, kept in the low bits.
const MAGIC: f32 = 12_582_912.0;

/// The bin of point (x, y) at an angle of coefficients `(c, s, o)`, `last` the highest: the value
/// clamped to [0, last] (NaN to 0) and truncated. That is `as i32` then a clamp of the integer,
/// but without a float-to-integer conversion, which does not vectorise: the magic sum rounds,
/// and one is taken off where it rounded up.
fn bin(x: f32, y: f32, (c, s, o): AngleCoef, last: f32) -> u32 {
    let v = (x * c + y * s + o).max(0.0).min(last);
    let m = v + MAGIC;
    let rounded_up = m - MAGIC > v;
    m.to_bits()
        .wrapping_sub(MAGIC.to_bits())
        .wrapping_sub(u32::from(rounded_up))
}

impl Accumulator {
    /// The accumulator of `n_rho` bins per angle of `coef`, one vote per point of `voters`.
    pub(super) fn new(coef: Vec<AngleCoef>, n_rho: usize, voters: &[[f32; 2]]) -> Self {
        let n_theta = coef.len();
        let mut votes = vec![0i32; n_theta * n_rho];
        vote(&mut votes, voters, &coef, n_rho);
        let n_blocks = n_rho.div_ceil(BLOCK);
        let mut block_max = vec![0; n_theta * n_blocks];
        for (row, maxima) in votes
            .chunks_exact(n_rho)
            .zip(block_max.chunks_exact_mut(n_blocks))
        {
            for (block, m) in row.chunks(BLOCK).zip(maxima) {
                *m = block.iter().copied().max().unwrap_or(0);
            }
        }
        let row_bound = block_max
            .chunks_exact(n_blocks)
            .map(|m| m.iter().copied().max().unwrap_or(0))
            .collect();
        Self {
            coef,
            n_rho,
            votes,
            block_max,
            n_blocks,
            row_bound,
            taken: Vec::new(),
            settled: vec![0; n_theta],
        }
    }

    /// Take back the votes of `points` (each of which voted once).
    pub(super) fn take_back(&mut self, points: impl IntoIterator<Item = [f32; 2]>) {
        self.taken.extend(points);
    }

    /// Set bin `index` (of the row [`Self::strongest_peak`] last returned) to 0.
    pub(super) fn clear(&mut self, index: usize) {
        let (k, r) = (index / self.n_rho, index % self.n_rho);
        self.settle(k);
        self.votes[index] = 0;
        let b = r / BLOCK;
        self.block_max[k * self.n_blocks + b] = self.block_maximum(k, b);
    }

    /// Maximum of block `b` of row `k`.
    fn block_maximum(&self, k: usize, b: usize) -> i32 {
        let row = &self.votes[k * self.n_rho..(k + 1) * self.n_rho];
        let end = ((b + 1) * BLOCK).min(self.n_rho);
        row[b * BLOCK..end].iter().copied().max().unwrap_or(0)
    }

    /// Take back from row `k` the votes it still holds of taken-back points, and refresh the
    /// maxima of the blocks they were in.
    fn settle(&mut self, k: usize) {
        let pending = &self.taken[self.settled[k]..];
        if pending.is_empty() {
            return;
        }
        let row = &mut self.votes[k * self.n_rho..(k + 1) * self.n_rho];
        let last = (self.n_rho - 1) as f32;
        let coef = self.coef[k];
        // The points of one line follow each other, and mostly share a bin: striped, each
        // decrement need not wait for the one before.
        let bins: Vec<u32> = pending
            .iter()
            .map(|p| bin(p[0], p[1], coef, last))
            .collect();
        let mut dirty = vec![false; self.n_blocks];
        for b in striped(&bins) {
            row[b as usize] -= 1;
            dirty[b as usize / BLOCK] = true;
        }
        self.settled[k] = self.taken.len();
        for (b, _) in dirty.iter().enumerate().filter(|(_, &d)| d) {
            self.block_max[k * self.n_blocks + b] = self.block_maximum(k, b);
        }
    }

    /// The strongest peak `(votes, index)` (on ties, the last row with the highest bound and the
    /// last bin of its maximum). Votes only ever decrease, so a row's bound stays an upper bound
    /// of its maximum; only the row with the highest bound is brought up to date and looked at.
    pub(super) fn strongest_peak(&mut self) -> (i32, usize) {
        loop {
            let (k, bound) = self
                .row_bound
                .iter()
                .copied()
                .enumerate()
                .max_by_key(|&(_, b)| b)
                .unwrap_or((0, 0));
            self.settle(k);
            let maxima = &self.block_max[k * self.n_blocks..(k + 1) * self.n_blocks];
            let (b, m) = maxima
                .iter()
                .copied()
                .enumerate()
                .max_by_key(|&(_, v)| v)
                .unwrap_or((0, 0));
            let row = &self.votes[k * self.n_rho..(k + 1) * self.n_rho];
            let start = b * BLOCK;
            let end = (start + BLOCK).min(self.n_rho);
            let r = start + row[start..end].iter().rposition(|&v| v == m).unwrap_or(0);
            self.row_bound[k] = m;
            if m >= bound || self.row_bound.iter().all(|&v| v <= m) {
                return (m, k * self.n_rho + r);
            }
        }
    }
}

/// `items` interleaved from [`STRIPES`] equal stretches of the list (the first of each, the
/// second of each, …), then the few left over: neighbours in the list are apart in the result.
fn striped<T: Copy>(items: &[T]) -> Vec<T> {
    let q = items.len() / STRIPES;
    let mut order = Vec::with_capacity(items.len());
    for i in 0..q {
        order.extend((0..STRIPES).map(|j| items[j * q + i]));
    }
    order.extend_from_slice(&items[STRIPES * q..]);
    order
}

/// Add one to the bins of the points `voters` at every angle. θ-major loops keep one row in
/// cache while every point votes in it. Per row, the bins of all the points are computed first
/// (a loop without stores into the row, which vectorises), then added. Points next to each other
/// in the list (it runs along rows and columns) land in the same bin at most angles, and each
/// increment would wait for the last: the list is first [`striped`], from stretches whose bins
/// differ. Large batches are split by angle over the cores. Integer votes: the same
/// sums in any order.
fn vote(votes: &mut [i32], voters: &[[f32; 2]], coef: &[AngleCoef], n_rho: usize) {
    let order = striped(voters);
    let xs: Vec<f32> = order.iter().map(|p| p[0]).collect();
    let ys: Vec<f32> = order.iter().map(|p| p[1]).collect();
    let (xs, ys) = (&xs, &ys);
    let last = (n_rho - 1) as f32;
    let vote_rows = |rows: &mut [i32], k0: usize| {
        let mut bins = vec![0u32; xs.len()];
        for (dk, row) in rows.chunks_exact_mut(n_rho).enumerate() {
            let c = coef[k0 + dk];
            for ((b, &x), &y) in bins.iter_mut().zip(xs).zip(ys) {
                *b = bin(x, y, c, last);
            }
            for &b in &bins {
                row[b as usize] += 1;
            }
        }
    };
    let n_theta = coef.len();
    let threads = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
    if threads < 2 || voters.len() * n_theta < 1_000_000 {
        vote_rows(votes, 0);
        return;
    }
    let per = n_theta.div_ceil(threads);
    std::thread::scope(|sc| {
        for (t, rows) in votes.chunks_mut(per * n_rho).enumerate() {
            let vote_rows = &vote_rows;
            sc.spawn(move || vote_rows(rows, t * per));
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The bin is the truncation of the clamped value, for values round every boundary.
    #[test]
    fn bin_truncates() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let last = 4400.0;
        let mut values: Vec<f32> = (0..200_000)
            .map(|_| rng.random_range(-20.0..4420.0f32))
            .collect();
        for n in 0..4402 {
            let f = n as f32;
            values.extend([
                f,
                f + 0.5,
                f.next_up(),
                f.next_down(),
                (f + 0.5).next_down(),
            ]);
        }
        values.extend([
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            -0.0,
            1e30,
            -1e30,
        ]);
        for v in values {
            let want = (v as i32).clamp(0, last as i32) as u32;
            assert_eq!(bin(v, 0.0, (1.0, 0.0, 0.0), last), want, "{v}");
        }
    }

    /// The peaks, with votes taken back and bins cleared along the way, are those of the plain
    /// accumulator: every vote taken back at once and every bin scanned (the last maximum).
    #[test]
    fn peaks_are_the_plain_scans() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let n_rho = 300;
        let coef: Vec<AngleCoef> = (0..90)
            .map(|k| {
                let t = (k as f32 * 2.0).to_radians();
                (
                    t.cos() / 2.0,
                    t.sin() / 2.0,
                    150.5 - 50.0 * t.cos() - 40.0 * t.sin(),
                )
            })
            .collect();
        // Points on a few lines and some clutter, in a 100 × 80 image.
        let mut pts: Vec<[f32; 2]> = Vec::new();
        for l in 0..5 {
            let (a, b) = (
                rng.random_range(0.0..80.0f32),
                rng.random_range(-0.5..0.5f32),
            );
            for x in 0..100 {
                if rng.random_range(0..4) > 0 {
                    pts.push([x as f32, a + b * x as f32 + (l % 2) as f32 * 0.5]);
                }
            }
        }
        for _ in 0..400 {
            pts.push([rng.random_range(0.0..100.0), rng.random_range(0.0..80.0)]);
        }
        let mut acc = Accumulator::new(coef.clone(), n_rho, &pts);
        let mut plain = vec![0i32; coef.len() * n_rho];
        let last = (n_rho - 1) as f32;
        let add = |plain: &mut [i32], p: &[f32; 2], d: i32| {
            for (k, &c) in coef.iter().enumerate() {
                plain[k * n_rho + bin(p[0], p[1], c, last) as usize] += d;
            }
        };
        for p in &pts {
            add(&mut plain, p, 1);
        }
        let mut left: Vec<usize> = (0..pts.len()).collect();
        for round in 0..40 {
            let (m, i) = acc.strongest_peak();
            let want = plain.iter().copied().max().unwrap_or(0);
            let wi = plain.iter().rposition(|&v| v == want).unwrap_or(0);
            assert_eq!(m, want, "round {round}");
            // Ties between rows go to the highest bound's last row, which need not be the last
            // bin of the whole accumulator: the peak holds the maximum, and when only one bin
            // does, it is that one.
            assert_eq!(plain[i], want, "round {round}");
            if plain.iter().filter(|&&v| v == want).count() == 1 {
                assert_eq!(i, wi, "round {round}");
            }
            if round % 7 == 3 {
                acc.clear(i);
                plain[i] = 0;
                continue;
            }
            let take: Vec<usize> = (0..rng.random_range(1..30).min(left.len()))
                .map(|_| left.swap_remove(rng.random_range(0..left.len())))
                .collect();
            for &t in &take {
                add(&mut plain, &pts[t], -1);
            }
            acc.take_back(take.iter().map(|&t| pts[t]));
            if left.is_empty() {
                break;
            }
        }
    }
}
