//! The net's top tape: a long white line beside the far service line in views from behind a
//! baseline; its points are kept out of the refinement.

use super::*;

/// The image of the net's top tape under the ground homography `h` (through the camera it
/// implies, no lens distortion): two segments, post to centre to post (1.07 m high at the posts,
/// 0.914 m at the centre); none when `h` gives no camera or the tape is behind it.
pub(super) fn net_tape_px(h: &Matrix3<f64>, width: u32, height: u32) -> Vec<[[f64; 2]; 2]> {
    let mirror = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0);
    // The tape is symmetric under the court's mirror: either camera sees it the same.
    let Some(cam) = camera_from_homography(h, width, height)
        .or_else(|| camera_from_homography(&(h * mirror), width, height))
    else {
        return Vec::new();
    };
    let at = |y: f64, z: f64| cam.project([0.0, y, z]).map(|p| [p.u, p.v]);
    let (Some(a), Some(c), Some(b)) = (
        at(-NET_POST_Y_M, NET_HEIGHT_POST_M),
        at(0.0, NET_HEIGHT_CENTRE_M),
        at(NET_POST_Y_M, NET_HEIGHT_POST_M),
    ) else {
        return Vec::new();
    };
    vec![[a, c], [c, b]]
}

/// The centre points not on the image of the net's top tape under `h` (see [`on_tape`]): seen
/// from behind a baseline the tape is a long white line just below the far service line and
/// baseline, and pulls the fit when its points are taken for theirs.
pub(super) fn off_net_tape(
    pts: &[[f64; 2]],
    h: &Matrix3<f64>,
    court: &Court,
    width: u32,
    height: u32,
    band_px: f64,
) -> Vec<[f64; 2]> {
    let tape = net_tape_px(h, width, height);
    let ground = image_lines(&(h / h[(2, 2)]), &all_model_lines(court));
    pts.iter()
        .copied()
        .filter(|&p| !on_tape(&tape, &ground, p, band_px))
        .collect()
}

/// Whether `p` lies within `band_px` of the net tape's image and nearer it than every court
/// line's (a court line the tape crosses or runs beside keeps its own points).
pub(super) fn on_tape(
    tape: &[[[f64; 2]; 2]],
    ground: &[[f64; 3]],
    p: [f64; 2],
    band_px: f64,
) -> bool {
    let d = tape
        .iter()
        .map(|s| crate::geometry::point_segment_distance(p, s[0], s[1]))
        .fold(f64::INFINITY, f64::min);
    d <= band_px && ground.iter().all(|&l| dist_line(l, p).abs() > d)
}
