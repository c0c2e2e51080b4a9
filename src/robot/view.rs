//! Where the camera can follow the robot: the robot is blind and is driven on the position the
//! camera sees, so it must stay on ground the camera shows (inside the frame, clear of its
//! edges) and near enough that its marker covers enough pixels to be found. Beyond that ground
//! the planner meets a wall of discs.

use crate::camera::Camera;
use crate::court::{self, CourtPoint};
use crate::planning::Disc;
use crate::world::ROBOT_SIZE_M;

/// Smallest image area of the robot's marker that is followed reliably, pixels.
pub const MIN_MARKER_PX: f64 = 60.0;

/// How far inside the frame the robot's centre must stay, as a share of the image height (the
/// marker's half-size and the tracker's window fit inside).
pub const VIEW_MARGIN_FRAC: f64 = 0.07;

/// Spacing of the grid on which the trackable ground is sampled, metres.
const GRID_M: f64 = 0.6;

/// Image area of the marker (the robot's top face inside its rim) at `p`, the smaller of the
/// headings along and across the view, pixels (0 when a corner is behind the camera).
pub fn marker_area_px(cam: &Camera, p: CourtPoint) -> f64 {
    let (hl, hw) = (ROBOT_SIZE_M[0] / 2.0 - 0.015, ROBOT_SIZE_M[1] / 2.0 - 0.015);
    let z = ROBOT_SIZE_M[2];
    let mut best = f64::MAX;
    for heading in [0.0f64, std::f64::consts::FRAC_PI_2, 0.8, 2.4] {
        let (s, c) = heading.sin_cos();
        let corners = [(hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw)]
            .map(|(a, b)| cam.project([p.x + a * c - b * s, p.y + a * s + b * c, z]));
        let mut area = 0.0;
        for i in 0..4 {
            let (Some(a), Some(b)) = (corners[i], corners[(i + 1) % 4]) else {
                return 0.0;
            };
            area += a.u * b.v - b.u * a.v;
        }
        best = best.min(0.5 * area.abs());
    }
    best
}

/// Whether the camera can follow the robot standing at `p`: its marker's centre at least
/// [`VIEW_MARGIN_FRAC`] of the height inside the frame, and the marker at least
/// [`MIN_MARKER_PX`] pixels.
pub fn trackable(cam: &Camera, p: CourtPoint) -> bool {
    let margin = VIEW_MARGIN_FRAC * f64::from(cam.height);
    let inside = cam.project([p.x, p.y, ROBOT_SIZE_M[2]]).is_some_and(|q| {
        q.u >= margin
            && q.v >= margin
            && q.u <= f64::from(cam.width) - margin
            && q.v <= f64::from(cam.height) - margin
    });
    inside && marker_area_px(cam, p) >= MIN_MARKER_PX
}

/// The walls round the ground where `cam` can follow the robot: one disc on each grid cell of
/// the play area that is not trackable but touches a trackable one (so the planner meets the
/// boundary wherever it tries to cross it). Cells wholly out of view need no disc.
pub fn out_of_view_discs(cam: &Camera) -> Vec<Disc> {
    let (xm, ym) = (
        court::HALF_LENGTH_M + court::RUNOFF_BEHIND_M,
        court::HALF_WIDTH_DOUBLES_M + court::RUNOFF_SIDE_M,
    );
    let (nx, ny) = (
        (2.0 * xm / GRID_M).ceil() as usize + 1,
        (2.0 * ym / GRID_M).ceil() as usize + 1,
    );
    let at = |i: usize, j: usize| {
        CourtPoint::new(
            (-xm + i as f64 * GRID_M).min(xm),
            (-ym + j as f64 * GRID_M).min(ym),
        )
    };
    let ok: Vec<bool> = (0..nx * ny)
        .map(|k| trackable(cam, at(k % nx, k / nx)))
        .collect();
    let mut out = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            if ok[j * nx + i] {
                continue;
            }
            let touches = (-1i64..=1).any(|dj| {
                (-1i64..=1).any(|di| {
                    let (ii, jj) = (i as i64 + di, j as i64 + dj);
                    ii >= 0
                        && jj >= 0
                        && (ii as usize) < nx
                        && (jj as usize) < ny
                        && ok[jj as usize * nx + ii as usize]
                })
            });
            if touches {
                out.push(Disc {
                    centre: at(i, j),
                    // Covers the cell (half its diagonal), so no path slips between two discs.
                    radius_m: GRID_M * 0.75,
                });
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A camera behind the near baseline, 4 m up, looking down the court.
    fn camera() -> Camera {
        Camera::new(1280, 720, [16.0, 0.0, 4.0], 180.0, 18.0, 1100.0)
    }

    #[test]
    fn the_near_court_is_trackable_and_the_far_end_and_the_sides_are_not() {
        let cam = camera();
        assert!(trackable(&cam, CourtPoint::new(8.0, 0.0)), "near half");
        assert!(
            !trackable(&cam, CourtPoint::new(-17.0, 0.0)),
            "far run-off: marker too small"
        );
        assert!(
            !trackable(&cam, CourtPoint::new(15.5, 0.0)),
            "at the camera's feet: below the frame"
        );
        assert!(
            !trackable(&cam, CourtPoint::new(8.0, 9.0)),
            "beside the frame"
        );
        assert!(
            marker_area_px(&cam, CourtPoint::new(8.0, 0.0))
                > marker_area_px(&cam, CourtPoint::new(0.0, 0.0))
        );
    }

    #[test]
    fn walls_stand_where_the_view_ends() {
        let cam = camera();
        let walls = out_of_view_discs(&cam);
        assert!(!walls.is_empty());
        // Every disc's centre is out of view, and a trackable point lies within reach of it.
        for d in &walls {
            assert!(!trackable(&cam, d.centre), "{:?}", d.centre);
        }
        // A straight run from the middle of the near half to the far run-off meets a wall; one
        // across the near half meets none.
        let hits = |a: CourtPoint, b: CourtPoint| {
            walls
                .iter()
                .any(|d| crate::planning::point_segment_distance(d.centre, a, b) < d.radius_m)
        };
        assert!(hits(CourtPoint::new(8.0, 0.0), CourtPoint::new(-17.0, 0.0)));
        assert!(!hits(CourtPoint::new(8.0, -2.0), CourtPoint::new(8.0, 2.0)));
    }
}
