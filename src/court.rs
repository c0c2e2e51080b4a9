//! The ITF tennis court in metres.
//!
//! Court frame: origin on the ground below the centre of the net, `x` along the length of the
//! court, `y` across it, `z` up, metres, right-handed. The frame is chosen so that the camera
//! stands at `x ≥ 0`: the *near* half is `x > 0`, the *far* half `x < 0`. "Left" and "right" are
//! as seen by a person standing behind the near baseline looking at the net (towards −x), so
//! right is `y > 0`.
//!
//! Every dimension is measured to the outside edge of a line, as the ITF rules do: the painted
//! line lies inside the dimension (the baseline at `x = 11.885` covers
//! `11.885 − width ≤ x ≤ 11.885`). The centre service line and the centre marks are centred on
//! `y = 0`. Keypoints are the nominal (outer-edge) intersections, which is also what annotated
//! data sets click.

use serde::{Deserialize, Serialize};

/// Half the length of the court, centre of the net to the outside edge of a baseline.
pub const HALF_LENGTH_M: f64 = 11.885;
/// Half the width of the doubles court, to the outside edge of a doubles sideline.
pub const HALF_WIDTH_DOUBLES_M: f64 = 5.485;
/// Half the width of the singles court, to the outside edge of a singles sideline.
pub const HALF_WIDTH_SINGLES_M: f64 = 4.115;
/// Distance from the net to the outside edge of a service line.
pub const SERVICE_LINE_X_M: f64 = 6.40;
/// Width of every line but the baselines.
pub const LINE_WIDTH_M: f64 = 0.05;
/// Default baseline width (the rules allow up to 10 cm).
pub const BASELINE_WIDTH_M: f64 = 0.10;
/// Length of the centre marks, measured into the court from the inner edge of the baseline.
pub const CENTRE_MARK_LENGTH_M: f64 = 0.10;
/// Height of the net at its centre.
pub const NET_HEIGHT_CENTRE_M: f64 = 0.914;
/// Height of the net at the posts.
pub const NET_HEIGHT_POST_M: f64 = 1.07;
/// How far outside each doubles sideline the centre of a net post stands.
pub const NET_POST_OUTSIDE_M: f64 = 0.914;
/// `|y|` of the net posts.
pub const NET_POST_Y_M: f64 = HALF_WIDTH_DOUBLES_M + NET_POST_OUTSIDE_M;
/// Run-off behind each baseline on a typical club court (ITF recommends 6.40 m).
pub const RUNOFF_BEHIND_M: f64 = 6.40;
/// Run-off beside each doubles sideline on a typical club court (ITF recommends 3.66 m).
pub const RUNOFF_SIDE_M: f64 = 3.66;

/// A point on the ground in the court frame, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct CourtPoint {
    /// Along the length of the court, metres (camera side is `x ≥ 0`).
    pub x: f64,
    /// Across the court, metres.
    pub y: f64,
}

impl CourtPoint {
    /// A point at `(x, y)` metres.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }

    /// Euclidean distance to `other`, metres.
    pub fn distance(self, other: Self) -> f64 {
        (self.x - other.x).hypot(self.y - other.y)
    }

    /// True when the point lies inside the court plus its run-off, widened by `margin_m`
    /// (negative: narrowed).
    pub fn within_runoff(self, margin_m: f64) -> bool {
        self.x.abs() <= HALF_LENGTH_M + RUNOFF_BEHIND_M + margin_m
            && self.y.abs() <= HALF_WIDTH_DOUBLES_M + RUNOFF_SIDE_M + margin_m
    }
}

/// Which court line. The names are the ones used in every JSON output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LineId {
    /// Baseline at `x = +11.885` (camera side).
    NearBaseline,
    /// Baseline at `x = −11.885`.
    FarBaseline,
    /// Service line at `x = +6.40`.
    NearServiceLine,
    /// Service line at `x = −6.40`.
    FarServiceLine,
    /// Centre service line, `y = 0`, between the service lines.
    CentreServiceLine,
    /// Doubles sideline at `y = −5.485`.
    LeftDoublesSideline,
    /// Doubles sideline at `y = +5.485`.
    RightDoublesSideline,
    /// Singles sideline at `y = −4.115`.
    LeftSinglesSideline,
    /// Singles sideline at `y = +4.115`.
    RightSinglesSideline,
    /// Centre mark on the near baseline.
    NearCentreMark,
    /// Centre mark on the far baseline.
    FarCentreMark,
}

impl LineId {
    /// The snake_case name used in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Self::NearBaseline => "near_baseline",
            Self::FarBaseline => "far_baseline",
            Self::NearServiceLine => "near_service_line",
            Self::FarServiceLine => "far_service_line",
            Self::CentreServiceLine => "centre_service_line",
            Self::LeftDoublesSideline => "left_doubles_sideline",
            Self::RightDoublesSideline => "right_doubles_sideline",
            Self::LeftSinglesSideline => "left_singles_sideline",
            Self::RightSinglesSideline => "right_singles_sideline",
            Self::NearCentreMark => "near_centre_mark",
            Self::FarCentreMark => "far_centre_mark",
        }
    }

    /// True for lines parallel to the court's x axis (sidelines, centre line and marks).
    pub fn along_x(self) -> bool {
        matches!(
            self,
            Self::CentreServiceLine
                | Self::LeftDoublesSideline
                | Self::RightDoublesSideline
                | Self::LeftSinglesSideline
                | Self::RightSinglesSideline
                | Self::NearCentreMark
                | Self::FarCentreMark
        )
    }
}

/// One painted line: an axis-aligned rectangle on the ground.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CourtLine {
    /// Which line.
    pub id: LineId,
    /// Minimum corner of the painted rectangle, metres.
    pub min: CourtPoint,
    /// Maximum corner of the painted rectangle, metres.
    pub max: CourtPoint,
}

impl CourtLine {
    /// Width of the painted line, metres.
    pub fn width_m(&self) -> f64 {
        if self.id.along_x() {
            self.max.y - self.min.y
        } else {
            self.max.x - self.min.x
        }
    }

    /// The two ends of the line's centre line, metres.
    pub fn centre_segment(&self) -> (CourtPoint, CourtPoint) {
        if self.id.along_x() {
            let y = 0.5 * (self.min.y + self.max.y);
            (
                CourtPoint::new(self.min.x, y),
                CourtPoint::new(self.max.x, y),
            )
        } else {
            let x = 0.5 * (self.min.x + self.max.x);
            (
                CourtPoint::new(x, self.min.y),
                CourtPoint::new(x, self.max.y),
            )
        }
    }

    /// True when `p` lies on the painted rectangle.
    pub fn contains(&self, p: CourtPoint) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }
}

/// A named keypoint: a ground intersection of two lines, or where a line meets the net line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Keypoint {
    /// Stable snake_case name, e.g. `near_baseline_right_doubles`.
    pub name: &'static str,
    /// Nominal position (outside edges of the lines), metres.
    pub court_m: CourtPoint,
}

/// The court model: line widths and the lines they give.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Court {
    /// Width of the baselines, metres (5–10 cm).
    pub baseline_width_m: f64,
    /// Width of every other line, metres.
    pub line_width_m: f64,
}

impl Default for Court {
    fn default() -> Self {
        Self {
            baseline_width_m: BASELINE_WIDTH_M,
            line_width_m: LINE_WIDTH_M,
        }
    }
}

const KEYPOINTS: [Keypoint; 21] = {
    const fn k(name: &'static str, x: f64, y: f64) -> Keypoint {
        Keypoint {
            name,
            court_m: CourtPoint::new(x, y),
        }
    }
    const L: f64 = HALF_LENGTH_M;
    const D: f64 = HALF_WIDTH_DOUBLES_M;
    const S: f64 = HALF_WIDTH_SINGLES_M;
    const SV: f64 = SERVICE_LINE_X_M;
    [
        k("near_baseline_left_doubles", L, -D),
        k("near_baseline_left_singles", L, -S),
        k("near_baseline_centre", L, 0.0),
        k("near_baseline_right_singles", L, S),
        k("near_baseline_right_doubles", L, D),
        k("near_service_left_singles", SV, -S),
        k("near_service_centre", SV, 0.0),
        k("near_service_right_singles", SV, S),
        k("net_left_doubles", 0.0, -D),
        k("net_left_singles", 0.0, -S),
        k("net_centre", 0.0, 0.0),
        k("net_right_singles", 0.0, S),
        k("net_right_doubles", 0.0, D),
        k("far_service_left_singles", -SV, -S),
        k("far_service_centre", -SV, 0.0),
        k("far_service_right_singles", -SV, S),
        k("far_baseline_left_doubles", -L, -D),
        k("far_baseline_left_singles", -L, -S),
        k("far_baseline_centre", -L, 0.0),
        k("far_baseline_right_singles", -L, S),
        k("far_baseline_right_doubles", -L, D),
    ]
};

impl Court {
    /// The painted lines as rectangles on the ground.
    pub fn lines(&self) -> Vec<CourtLine> {
        let (l, d, s, sv) = (
            HALF_LENGTH_M,
            HALF_WIDTH_DOUBLES_M,
            HALF_WIDTH_SINGLES_M,
            SERVICE_LINE_X_M,
        );
        let (w, wb) = (self.line_width_m, self.baseline_width_m);
        let rect = |id, x0, y0, x1, y1| CourtLine {
            id,
            min: CourtPoint::new(x0, y0),
            max: CourtPoint::new(x1, y1),
        };
        vec![
            rect(LineId::NearBaseline, l - wb, -d, l, d),
            rect(LineId::FarBaseline, -l, -d, -l + wb, d),
            rect(LineId::NearServiceLine, sv - w, -s, sv, s),
            rect(LineId::FarServiceLine, -sv, -s, -sv + w, s),
            rect(
                LineId::CentreServiceLine,
                -sv + w,
                -w / 2.0,
                sv - w,
                w / 2.0,
            ),
            rect(LineId::LeftDoublesSideline, -l, -d, l, -d + w),
            rect(LineId::RightDoublesSideline, -l, d - w, l, d),
            rect(LineId::LeftSinglesSideline, -l, -s, l, -s + w),
            rect(LineId::RightSinglesSideline, -l, s - w, l, s),
            rect(
                LineId::NearCentreMark,
                l - wb - CENTRE_MARK_LENGTH_M,
                -w / 2.0,
                l - wb,
                w / 2.0,
            ),
            rect(
                LineId::FarCentreMark,
                -l + wb,
                -w / 2.0,
                -l + wb + CENTRE_MARK_LENGTH_M,
                w / 2.0,
            ),
        ]
    }

    /// The line with this id.
    pub fn line(&self, id: LineId) -> CourtLine {
        // Every id is in `lines()`, so the search cannot fail.
        self.lines()
            .into_iter()
            .find(|l| l.id == id)
            .unwrap_or(CourtLine {
                id,
                min: CourtPoint::default(),
                max: CourtPoint::default(),
            })
    }

    /// True when `p` is on any painted line.
    pub fn on_line(&self, p: CourtPoint) -> bool {
        self.lines().iter().any(|l| l.contains(p))
    }

    /// All 21 named keypoints: every ground intersection of two lines on both halves, plus where
    /// the sidelines and the centre line meet the net line.
    pub fn keypoints() -> &'static [Keypoint] {
        &KEYPOINTS
    }

    /// The keypoint with this name.
    pub fn keypoint(name: &str) -> Option<Keypoint> {
        KEYPOINTS.iter().copied().find(|k| k.name == name)
    }

    /// The centre of the point where each net post stands.
    pub fn net_posts() -> [CourtPoint; 2] {
        [
            CourtPoint::new(0.0, -NET_POST_Y_M),
            CourtPoint::new(0.0, NET_POST_Y_M),
        ]
    }

    /// Height of the top of the net at `y`, metres (straight from post to centre on each side),
    /// or `None` outside the posts.
    pub fn net_height_m(y: f64) -> Option<f64> {
        let a = y.abs();
        (a <= NET_POST_Y_M).then(|| {
            NET_HEIGHT_CENTRE_M + (NET_HEIGHT_POST_M - NET_HEIGHT_CENTRE_M) * a / NET_POST_Y_M
        })
    }

    /// True when `p` lies inside the doubles court (lines included).
    pub fn in_court(p: CourtPoint) -> bool {
        p.x.abs() <= HALF_LENGTH_M && p.y.abs() <= HALF_WIDTH_DOUBLES_M
    }

    /// True when `p` lies inside the court plus its run-off, the area a robot may drive in.
    pub fn in_play_area(p: CourtPoint) -> bool {
        p.within_runoff(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lines lie inside the ITF dimensions and have the stated widths.
    #[test]
    fn lines_lie_inside_dimensions() {
        let court = Court::default();
        for line in court.lines() {
            assert!(line.max.x <= HALF_LENGTH_M + 1e-12, "{line:?}");
            assert!(line.min.x >= -HALF_LENGTH_M - 1e-12, "{line:?}");
            assert!(line.max.y.abs() <= HALF_WIDTH_DOUBLES_M + 1e-12, "{line:?}");
            let expected = match line.id {
                LineId::NearBaseline | LineId::FarBaseline => court.baseline_width_m,
                _ => court.line_width_m,
            };
            assert!((line.width_m() - expected).abs() < 1e-12, "{line:?}");
        }
        let sl = court.line(LineId::NearServiceLine);
        assert!(
            (sl.max.x - 6.40).abs() < 1e-12,
            "service line outer edge at 6.40"
        );
    }

    /// Every keypoint touches at least two painted lines (one where a line meets the net line).
    #[test]
    fn keypoints_are_on_lines() {
        let court = Court::default();
        assert_eq!(Court::keypoints().len(), 21, "21 keypoints");
        let dist = |l: &CourtLine, p: CourtPoint| {
            let dx = (l.min.x - p.x).max(p.x - l.max.x).max(0.0);
            let dy = (l.min.y - p.y).max(p.y - l.max.y).max(0.0);
            dx.hypot(dy)
        };
        for k in Court::keypoints() {
            let n = court
                .lines()
                .iter()
                .filter(|l| {
                    dist(l, k.court_m) < 1e-9
                        || (k.name.ends_with("centre")
                            && dist(l, k.court_m) <= court.baseline_width_m + 1e-9)
                })
                .count();
            let needed = if k.court_m.x == 0.0 { 1 } else { 2 };
            assert!(n >= needed, "{} on {n} lines", k.name);
        }
        assert!(Court::keypoint("net_centre").is_some(), "lookup by name");
    }

    /// The net is 0.914 m at the centre and 1.07 m at the posts.
    #[test]
    fn net_profile() {
        assert!((Court::net_height_m(0.0).unwrap() - 0.914).abs() < 1e-12);
        assert!((Court::net_height_m(NET_POST_Y_M).unwrap() - 1.07).abs() < 1e-12);
        assert!(Court::net_height_m(7.0).is_none());
        assert!((NET_POST_Y_M - 6.399).abs() < 1e-9);
    }
}
