//! Plane geometry shared by every layer (court metres or image pixels alike). Ground floor: it
//! imports nothing of the crate.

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
