//! Plane-to-plane homographies.

use nalgebra::{DMatrix, Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// A 3×3 homography acting on 2-D points in homogeneous form: `q ∝ H · [p, 1]`.
///
/// Name instances after what they map, e.g. `image_from_court`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(from = "[[f64; 3]; 3]", into = "[[f64; 3]; 3]")]
pub struct Homography {
    m: Matrix3<f64>,
}

impl From<[[f64; 3]; 3]> for Homography {
    fn from(rows: [[f64; 3]; 3]) -> Self {
        Self::new(Matrix3::from_fn(|r, c| rows[r][c]))
    }
}

impl From<Homography> for [[f64; 3]; 3] {
    fn from(h: Homography) -> Self {
        h.rows()
    }
}

impl Homography {
    /// Wrap a matrix.
    pub fn new(m: Matrix3<f64>) -> Self {
        Self { m }
    }

    /// The matrix.
    pub fn matrix(&self) -> Matrix3<f64> {
        self.m
    }

    /// Row-major array, scaled so that `H[2][2] = 1` when possible.
    pub fn rows(&self) -> [[f64; 3]; 3] {
        let s = if self.m[(2, 2)].abs() > 1e-15 {
            self.m[(2, 2)]
        } else {
            1.0
        };
        let mut out = [[0.0; 3]; 3];
        for (r, row) in out.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v = self.m[(r, c)] / s;
            }
        }
        out
    }

    /// Map a point; `None` when it maps to infinity.
    pub fn apply(&self, p: [f64; 2]) -> Option<[f64; 2]> {
        let q = self.m * Vector3::new(p[0], p[1], 1.0);
        (q.z.abs() > 1e-15).then(|| [q.x / q.z, q.y / q.z])
    }

    /// The inverse mapping, `None` when singular.
    pub fn inverse(&self) -> Option<Self> {
        self.m.try_inverse().map(Self::new)
    }

    /// Direct linear transform from at least four point correspondences `dst ∝ H · src`
    /// (Hartley normalisation, SVD). `None` when degenerate.
    pub fn from_points(src: &[[f64; 2]], dst: &[[f64; 2]]) -> Option<Self> {
        if src.len() != dst.len() || src.len() < 4 {
            return None;
        }
        let (ts, s_n) = normalise(src);
        let (td, d_n) = normalise(dst);
        let mut a = DMatrix::<f64>::zeros(2 * src.len(), 9);
        for (i, (p, q)) in s_n.iter().zip(&d_n).enumerate() {
            let (x, y, u, v) = (p[0], p[1], q[0], q[1]);
            let r0 = [-x, -y, -1.0, 0.0, 0.0, 0.0, u * x, u * y, u];
            let r1 = [0.0, 0.0, 0.0, -x, -y, -1.0, v * x, v * y, v];
            for c in 0..9 {
                a[(2 * i, c)] = r0[c];
                a[(2 * i + 1, c)] = r1[c];
            }
        }
        // Null vector of A: eigenvector of AᵀA with the smallest eigenvalue.
        let ata = a.transpose() * &a;
        let eig = nalgebra::SymmetricEigen::new(ata);
        let (imin, _) = eig
            .eigenvalues
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))?;
        let h = eig.eigenvectors.column(imin);
        let hn = Matrix3::from_fn(|r, c| h[3 * r + c]);
        let full = td.try_inverse()? * hn * ts;
        if !full.iter().all(|v| v.is_finite()) || full.determinant().abs() < 1e-300 {
            return None;
        }
        let s = if full[(2, 2)].abs() > 1e-15 {
            full[(2, 2)]
        } else {
            1.0
        };
        Some(Self::new(full / s))
    }
}

/// Translate to the centroid and scale to mean distance √2.
fn normalise(pts: &[[f64; 2]]) -> (Matrix3<f64>, Vec<[f64; 2]>) {
    let n = pts.len() as f64;
    let cx = pts.iter().map(|p| p[0]).sum::<f64>() / n;
    let cy = pts.iter().map(|p| p[1]).sum::<f64>() / n;
    let md = pts
        .iter()
        .map(|p| (p[0] - cx).hypot(p[1] - cy))
        .sum::<f64>()
        / n;
    let s = if md > 1e-12 { 2f64.sqrt() / md } else { 1.0 };
    let t = Matrix3::new(s, 0.0, -s * cx, 0.0, s, -s * cy, 0.0, 0.0, 1.0);
    let out = pts
        .iter()
        .map(|p| [(p[0] - cx) * s, (p[1] - cy) * s])
        .collect();
    (t, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// DLT on four exact points reproduces the homography.
    #[test]
    fn dlt_reproduces_exact_homography() {
        let h = Homography::new(Matrix3::new(
            -107.1, 36.5, 1516.3, -17.2, -12.3, 641.4, -0.0465, -0.0333, 1.0,
        ));
        let src = [
            [11.885, 5.485],
            [11.885, -5.485],
            [0.0, 5.485],
            [0.0, -5.485],
            [6.4, 0.0],
        ];
        let dst: Vec<[f64; 2]> = src.iter().map(|p| h.apply(*p).unwrap()).collect();
        let fit = Homography::from_points(&src, &dst).unwrap();
        for p in src {
            let a = h.apply(p).unwrap();
            let b = fit.apply(p).unwrap();
            assert!(
                (a[0] - b[0]).abs() < 1e-6 && (a[1] - b[1]).abs() < 1e-6,
                "{a:?} {b:?}"
            );
        }
    }

    /// Collinear points are degenerate.
    #[test]
    fn dlt_rejects_too_few_points() {
        assert!(Homography::from_points(&[[0.0, 0.0]; 3], &[[0.0, 0.0]; 3]).is_none());
    }

    /// JSON form is row-major nested arrays.
    #[test]
    fn serde_row_major() {
        let h = Homography::new(Matrix3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 1.0));
        let s = serde_json::to_string(&h).unwrap();
        assert_eq!(s, "[[1.0,2.0,3.0],[4.0,5.0,6.0],[7.0,8.0,1.0]]");
        let back: Homography = serde_json::from_str(&s).unwrap();
        assert_eq!(back, h);
    }
}
