//! The paper's route (vanishing points, levelled horizon, eqs 3–8) from the identified lines.

use super::*;

/// The paper's route from the fitted lines: vanishing points of the sideline and baseline
/// families, levelled, then eqs 3–8.
pub(super) fn paper_route(a: &Analysis, cal: &Calibration) -> Option<PaperRoute> {
    let hm = cal.image_from_court.matrix();
    let pp = cal.camera.principal_px;
    // Families by court line identity.
    let mut along_x = Vec::new();
    let mut along_y = Vec::new();
    for (i, id) in a.court_lines.iter().enumerate() {
        match id {
            Some(id) if id.along_x() => along_x.push(a.lines[i]),
            Some(_) => along_y.push(a.lines[i]),
            None => {}
        }
    }
    let vx = least_squares_vp(&along_x)?;
    let vy = least_squares_vp(&along_y)?;
    if vx[2].abs() < 1e-12 || vy[2].abs() < 1e-12 {
        return None;
    }
    let px = paper_from_pixel(
        pp,
        crate::camera::ImagePoint::new(vx[0] / vx[2], vx[1] / vx[2]),
    );
    let py = paper_from_pixel(
        pp,
        crate::camera::ImagePoint::new(vy[0] / vy[2], vy[1] / vy[2]),
    );
    // Level: rotate by minus the tilt of the line through the two vanishing points.
    let phi = (py[1] - px[1]).atan2(py[0] - px[0]);
    let phi = if phi > std::f64::consts::FRAC_PI_2 {
        phi - std::f64::consts::PI
    } else if phi < -std::f64::consts::FRAC_PI_2 {
        phi + std::f64::consts::PI
    } else {
        phi
    };
    let rot = |p: [f64; 2]| {
        let (s, c) = (-phi).sin_cos();
        [c * p[0] - s * p[1], s * p[0] + c * p[1]]
    };
    let (lx, ly) = (rot(px), rot(py));
    let (d, alpha, theta) = angles_from_vanishing_points(lx, ly)?;
    // Slopes of the doubles sidelines and the near baseline in the levelled paper frame, from
    // the fitted homography (they are the detected lines, refined).
    let slope = |p0: CourtPoint, p1: CourtPoint| -> Option<f64> {
        let q0 = hm * Vector3::new(p0.x, p0.y, 1.0);
        let q1 = hm * Vector3::new(p1.x, p1.y, 1.0);
        let a = rot(paper_from_pixel(
            pp,
            crate::camera::ImagePoint::new(q0.x / q0.z, q0.y / q0.z),
        ));
        let b = rot(paper_from_pixel(
            pp,
            crate::camera::ImagePoint::new(q1.x / q1.z, q1.y / q1.z),
        ));
        let m = (b[1] - a[1]) / (b[0] - a[0]);
        m.is_finite().then_some(m)
    };
    let yd = HALF_WIDTH_DOUBLES_M;
    let s1 = LineSlope {
        m: slope(CourtPoint::new(11.0, yd), CourtPoint::new(3.0, yd))?,
        court_m: yd,
    };
    let s3 = LineSlope {
        m: slope(CourtPoint::new(11.0, -yd), CourtPoint::new(3.0, -yd))?,
        court_m: -yd,
    };
    let b2 = LineSlope {
        m: slope(
            CourtPoint::new(HALF_LENGTH_M, -4.0),
            CourtPoint::new(HALF_LENGTH_M, 4.0),
        )?,
        court_m: HALF_LENGTH_M,
    };
    let (pa, pb, ph) = position_from_lines(d, alpha, theta, s1, s3, b2)?;
    Some(PaperRoute {
        params: PaperParams {
            d_px: d,
            alpha_deg: alpha,
            theta_deg: theta,
            a_m: pa,
            b_m: pb,
            h_m: ph,
        },
        levelling_deg: phi.to_degrees(),
    })
}
