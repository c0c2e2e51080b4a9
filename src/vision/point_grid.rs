//! Points binned in square cells, to find those near a line without looking at every point.

/// Point indices by cell (compressed rows: the indices of cell `c` are
/// `idx[start[c]..start[c + 1]]`, ascending).
#[derive(Debug, Clone)]
pub(crate) struct PointGrid {
    origin: [f64; 2],
    cell_px: f64,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    idx: Vec<u32>,
}

impl PointGrid {
    /// Bin `pts` in cells of `cell_px` covering their bounding box.
    pub fn new(pts: &[[f64; 2]], cell_px: f64) -> Self {
        let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
        for p in pts {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if pts.is_empty() {
            lo = [0.0; 2];
            hi = [0.0; 2];
        }
        let nx = ((hi[0] - lo[0]) / cell_px) as usize + 1;
        let ny = ((hi[1] - lo[1]) / cell_px) as usize + 1;
        let mut grid = Self {
            origin: lo,
            cell_px,
            nx,
            ny,
            start: vec![0; nx * ny + 1],
            idx: vec![0; pts.len()],
        };
        let cells: Vec<usize> = pts.iter().map(|&p| grid.cell_of(p)).collect();
        for &c in &cells {
            grid.start[c + 1] += 1;
        }
        for c in 0..nx * ny {
            grid.start[c + 1] += grid.start[c];
        }
        let mut fill = grid.start.clone();
        for (i, &c) in cells.iter().enumerate() {
            grid.idx[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        grid
    }

    fn cell_of(&self, p: [f64; 2]) -> usize {
        let cx = (((p[0] - self.origin[0]) / self.cell_px) as usize).min(self.nx - 1);
        let cy = (((p[1] - self.origin[1]) / self.cell_px) as usize).min(self.ny - 1);
        cy * self.nx + cx
    }

    /// The indices, ascending, of the points for which `keep` holds among those that may lie
    /// within `tol` of the line `normal · p = offset` (`normal` a unit vector): `keep` is asked
    /// of every point that does, and of some near them.
    pub fn near_line(
        &self,
        normal: [f64; 2],
        offset: f64,
        tol: f64,
        keep: impl Fn(usize) -> bool,
    ) -> Vec<usize> {
        // A cell's points lie within half its diagonal of its centre (and a little: the
        // rounding of the cell arithmetic).
        let reach = tol + self.cell_px * std::f64::consts::FRAC_1_SQRT_2 + 1e-6 * self.cell_px;
        // The kept points are marked in a bit set, read back in index order (no sort).
        let mut bits = vec![0u64; self.idx.len().div_ceil(64)];
        let mut scan = |c: usize| {
            let (a, b) = (self.start[c] as usize, self.start[c + 1] as usize);
            for &i in &self.idx[a..b] {
                let i = i as usize;
                if keep(i) {
                    bits[i / 64] |= 1 << (i % 64);
                }
            }
        };
        // Walk the cells along the line's longer image direction: for each column (or row) of
        // cells, only the few the band crosses.
        let steep = normal[1].abs() < normal[0].abs();
        let (n_major, n_minor) = if steep {
            (self.ny, self.nx)
        } else {
            (self.nx, self.ny)
        };
        let (a_major, a_minor) = if steep {
            (normal[1], normal[0])
        } else {
            (normal[0], normal[1])
        };
        let (o_major, o_minor) = if steep {
            (self.origin[1], self.origin[0])
        } else {
            (self.origin[0], self.origin[1])
        };
        for j in 0..n_major {
            // Centre of this major cell; the band's minor coordinate solves
            // a_major·major + a_minor·minor = offset ± reach.
            let major = o_major + (j as f64 + 0.5) * self.cell_px;
            let mid = (offset - a_major * major) / a_minor;
            // |a_minor| ≥ 1/√2: the band is at most √2·(reach + half a cell slope) wide.
            let half = (reach + a_major.abs() * 0.5 * self.cell_px) / a_minor.abs();
            let lo = ((mid - half - o_minor) / self.cell_px).floor();
            let hi = ((mid + half - o_minor) / self.cell_px).floor();
            if hi < 0.0 || lo >= n_minor as f64 {
                continue;
            }
            let (lo, hi) = (lo.max(0.0) as usize, (hi as usize).min(n_minor - 1));
            for i in lo..=hi {
                scan(if steep {
                    j * self.nx + i
                } else {
                    i * self.nx + j
                });
            }
        }
        let mut out = Vec::new();
        for (w, &word) in bits.iter().enumerate() {
            let mut word = word;
            while word != 0 {
                out.push(w * 64 + word.trailing_zeros() as usize);
                word &= word - 1;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Every point within the tolerance of a line is among the candidates, at any angle.
    #[test]
    fn no_point_near_the_line_is_missed() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let pts: Vec<[f64; 2]> = (0..20_000)
            .map(|_| {
                [
                    rng.random_range(-50.0..700.0),
                    rng.random_range(-20.0..400.0),
                ]
            })
            .collect();
        let grid = PointGrid::new(&pts, 16.0);
        for _ in 0..300 {
            let t: f64 = rng.random_range(0.0..std::f64::consts::PI);
            let normal = [t.cos(), t.sin()];
            let offset = rng.random_range(-300.0..700.0);
            let tol = rng.random_range(0.5..6.0);
            let near = |i: usize| {
                (normal[0] * pts[i][0] + normal[1] * pts[i][1] - offset).abs() <= tol
                    && !i.is_multiple_of(3)
            };
            let want: Vec<usize> = (0..pts.len()).filter(|&i| near(i)).collect();
            assert_eq!(grid.near_line(normal, offset, tol, near), want);
        }
        assert!(PointGrid::new(&[], 16.0)
            .near_line([1.0, 0.0], 0.0, 1.0, |_| true)
            .is_empty());
    }
}
