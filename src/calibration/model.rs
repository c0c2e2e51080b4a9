//! The court model as the fit sees it: its lines (as homogeneous court lines) and samples along
//! them.

use super::*;

/// A model line: constant x (`along_y` true) or constant y, at `value` metres (its centre).
#[derive(Clone, Copy, Debug)]
pub(super) struct ModelLine {
    pub(super) id: LineId,
    pub(super) const_x: bool,
    pub(super) value: f64,
}

impl ModelLine {
    /// The line in court coordinates, homogeneous: `x = value` or `y = value`.
    pub(super) fn court_line(&self) -> Vector3<f64> {
        if self.const_x {
            Vector3::new(1.0, 0.0, -self.value)
        } else {
            Vector3::new(0.0, 1.0, -self.value)
        }
    }
}

/// Every model line, the constant-x ones first.
pub(super) fn all_model_lines(court: &Court) -> Vec<ModelLine> {
    let (xs, ys) = model_lines(court);
    xs.into_iter().chain(ys).collect()
}

pub(super) fn model_lines(court: &Court) -> (Vec<ModelLine>, Vec<ModelLine>) {
    let wb = court.baseline_width_m;
    let w = court.line_width_m;
    let xs = vec![
        ModelLine {
            id: LineId::FarBaseline,
            const_x: true,
            value: -HALF_LENGTH_M + wb / 2.0,
        },
        ModelLine {
            id: LineId::FarServiceLine,
            const_x: true,
            value: -SERVICE_LINE_X_M + w / 2.0,
        },
        ModelLine {
            id: LineId::NearServiceLine,
            const_x: true,
            value: SERVICE_LINE_X_M - w / 2.0,
        },
        ModelLine {
            id: LineId::NearBaseline,
            const_x: true,
            value: HALF_LENGTH_M - wb / 2.0,
        },
    ];
    let ys = vec![
        ModelLine {
            id: LineId::LeftDoublesSideline,
            const_x: false,
            value: -HALF_WIDTH_DOUBLES_M + w / 2.0,
        },
        ModelLine {
            id: LineId::LeftSinglesSideline,
            const_x: false,
            value: -HALF_WIDTH_SINGLES_M + w / 2.0,
        },
        ModelLine {
            id: LineId::CentreServiceLine,
            const_x: false,
            value: 0.0,
        },
        ModelLine {
            id: LineId::RightSinglesSideline,
            const_x: false,
            value: HALF_WIDTH_SINGLES_M - w / 2.0,
        },
        ModelLine {
            id: LineId::RightDoublesSideline,
            const_x: false,
            value: HALF_WIDTH_DOUBLES_M - w / 2.0,
        },
    ];
    (xs, ys)
}

/// Samples along every model line (centre lines of the painted rectangles), metres.
pub(super) fn model_samples(court: &Court, step_m: f64) -> Vec<(LineId, CourtPoint)> {
    let mut out = Vec::new();
    for l in court.lines() {
        if matches!(l.id, LineId::NearCentreMark | LineId::FarCentreMark) {
            continue;
        }
        let (a, b) = l.centre_segment();
        let n = ((a.distance(b) / step_m).ceil() as usize).max(2);
        for k in 0..=n {
            let t = k as f64 / n as f64;
            out.push((
                l.id,
                CourtPoint::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)),
            ));
        }
    }
    out
}

/// Image lines of the model lines under `h` (lines map by H⁻ᵀ: one inverse for all of them),
/// normalised so that `l · (u, v, 1)` is a distance in pixels; zeros when `h` is singular.
pub(super) fn image_lines(h: &Matrix3<f64>, models: &[ModelLine]) -> Vec<[f64; 3]> {
    let inv_t = h
        .try_inverse()
        .map(|i| i.transpose())
        .unwrap_or_else(Matrix3::zeros);
    models
        .iter()
        .map(|m| {
            let li = inv_t * m.court_line();
            let n = li.x.hypot(li.y).max(1e-300);
            [li.x / n, li.y / n, li.z / n]
        })
        .collect()
}

/// How many of `models` have at least `min_points` of the `assigned` points, in each direction:
/// `[constant x, constant y]` (a fit from lines needs two of each).
pub(super) fn lines_per_direction(
    models: &[ModelLine],
    assigned: &[Assigned],
    min_points: usize,
) -> [usize; 2] {
    let mut counts = vec![0usize; models.len()];
    for (k, _) in assigned {
        counts[*k] += 1;
    }
    let mut per = [0, 0];
    for (m, &c) in models.iter().zip(&counts) {
        if c >= min_points {
            per[usize::from(!m.const_x)] += 1;
        }
    }
    per
}

pub(super) fn dist_line(l: [f64; 3], p: [f64; 2]) -> f64 {
    l[0] * p[0] + l[1] * p[1] + l[2]
}
