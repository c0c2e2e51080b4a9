//! Plane geometry shared by every layer (court metres or image pixels alike). Ground floor: it
//! imports nothing of the crate.

/// The cells round cell `i` of a row-major `w × h` grid, its 8-neighbours inside the grid (row
/// above first, left to right; not `i` itself).
pub fn neighbours8(i: usize, w: usize, h: usize) -> impl Iterator<Item = usize> {
    let (x, y) = (i % w.max(1), i / w.max(1));
    (-1i64..=1).flat_map(move |dy| {
        (-1i64..=1).filter_map(move |dx| {
            let (nx, ny) = (x as i64 + dx, y as i64 + dy);
            let inside = nx >= 0 && ny >= 0 && nx < w as i64 && ny < h as i64;
            (inside && (dx, dy) != (0, 0)).then(|| ny as usize * w + nx as usize)
        })
    })
}

/// Distance from `p` to the segment `a`–`b` (a point when `a == b`), in the points' units.
pub fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let (qx, qy) = (p[0] - a[0], p[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        ((qx * dx + qy * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (qx - t * dx).hypot(qy - t * dy)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Inside, a cell has 8 neighbours; on an edge 5, in a corner 3; each one step away.
    #[test]
    fn neighbours8_are_the_cells_round_a_cell() {
        let (w, h) = (5, 4);
        let count = |i| neighbours8(i, w, h).count();
        assert_eq!((count(7), count(2), count(0), count(19)), (8, 5, 3, 3));
        for i in 0..w * h {
            for j in neighbours8(i, w, h) {
                let (dx, dy) = ((i % w).abs_diff(j % w), (i / w).abs_diff(j / w));
                assert!(j != i && dx <= 1 && dy <= 1, "{i} -> {j}");
            }
        }
        assert_eq!(
            neighbours8(7, w, h).collect::<Vec<_>>(),
            vec![1, 2, 3, 6, 8, 11, 12, 13]
        );
    }

    #[test]
    fn distance_to_a_segment() {
        let (a, b) = ([0.0, 0.0], [4.0, 0.0]);
        assert!(
            (point_segment_distance([2.0, 3.0], a, b) - 3.0).abs() < 1e-12,
            "beside"
        );
        assert!(
            (point_segment_distance([7.0, 4.0], a, b) - 5.0).abs() < 1e-12,
            "past b"
        );
        assert!(
            (point_segment_distance([-3.0, 4.0], a, b) - 5.0).abs() < 1e-12,
            "before a"
        );
        assert!(
            (point_segment_distance([1.0, 1.0], a, a) - 2f64.sqrt()).abs() < 1e-12,
            "a point"
        );
    }
}
