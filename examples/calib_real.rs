//! Keypoint error of the calibration on the annotated real photos in ../shared/scenes/real.
//! CourtCheck keypoints are matched by name; cv-sport-geometry points to the nearest projected
//! keypoint (their names are relative to the camera).
use ballboy::camera::calibrate::{analyze, CalibrationOptions};
use ballboy::court::Court;

const COURTCHECK: [&str; 14] = [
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

/// An image and its annotated points (with the keypoint name when known).
type Job<'a> = (String, Vec<(Option<&'a str>, [f64; 2])>);

fn main() {
    let dir = std::path::Path::new("../shared/scenes/real");
    let cc: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("courtcheck_court_calibration.json")).unwrap(),
    )
    .unwrap();
    let cv: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("cvsportgeometry_keypoints_px.json")).unwrap(),
    )
    .unwrap();
    let mut jobs: Vec<Job> = Vec::new();
    for (file, key) in [
        (
            "06_courtcheck_ucdavis-court4_behind-baseline-elevated_empty.png",
            "uc_davis_court4",
        ),
        (
            "07_courtcheck_ucdavis-court6_behind-baseline-elevated_empty.png",
            "uc_davis_court6",
        ),
    ] {
        let kps: Vec<[f64; 2]> = serde_json::from_value(cc[key]["keypoints"].clone()).unwrap();
        jobs.push((
            file.into(),
            kps.into_iter()
                .enumerate()
                .map(|(i, p)| (Some(COURTCHECK[i]), p))
                .collect(),
        ));
    }
    for im in cv["images"].as_array().unwrap() {
        let pts: Vec<(Option<&str>, [f64; 2])> = im["points_px"]
            .as_object()
            .unwrap()
            .values()
            .map(|v| (None, serde_json::from_value::<[f64; 2]>(v.clone()).unwrap()))
            .collect();
        jobs.push((im["file"].as_str().unwrap().to_string(), pts));
    }
    for (file, pts) in jobs {
        let img = image::open(dir.join(&file)).unwrap().to_rgb8();
        let a = analyze(&img, &CalibrationOptions::default());
        let Ok(cal) = &a.calibration else {
            println!("{file}: no court ({:?})", a.calibration.err());
            continue;
        };
        let mut e: Vec<f64> = pts
            .iter()
            .map(|(name, p)| {
                let cand: Vec<[f64; 2]> = Court::keypoints()
                    .iter()
                    .filter(|k| name.is_none_or(|n| n == k.name))
                    .filter_map(|k| cal.image_from_court.apply([k.court_m.x, k.court_m.y]))
                    .collect();
                cand.iter()
                    .map(|q| (q[0] - p[0]).hypot(q[1] - p[1]))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        e.sort_by(f64::total_cmp);
        println!(
            "{file}: {} points, median {:.1} px, max {:.1} px",
            e.len(),
            e[e.len() / 2],
            e[e.len() - 1]
        );
    }
}
