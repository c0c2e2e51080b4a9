//! CourtCheck's annotation order (`../shared/scenes/real/courtcheck_court_calibration.json`,
//! legend in `courtcheck_keypoints_legend_DOC.png`), shared by the calibration test and the dev
//! tools that read those annotations.

/// CourtCheck keypoint names, in their annotation order.
pub const COURTCHECK: [&str; 14] = [
    "far_baseline_left_doubles",
    "far_baseline_right_doubles",
    "near_baseline_left_doubles",
    "near_baseline_right_doubles",
    "far_baseline_left_singles",
    "near_baseline_left_singles",
    "far_baseline_right_singles",
    "near_baseline_right_singles",
    "far_service_left_singles",
    "far_service_right_singles",
    "near_service_left_singles",
    "near_service_right_singles",
    "far_service_centre",
    "near_service_centre",
];
