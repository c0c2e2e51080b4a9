//! The HOG descriptor and OpenCV's default people detector against OpenCV's own outputs on the
//! patches in `../shared/fixtures/hog` (descriptor max abs difference ≤ 1e-3, score within 0.01).

mod common;

use ballboy::vision::hog::{descriptor, LinearSvm, DESCRIPTOR_LEN};

#[test]
fn matches_opencv_on_the_reference_patches() {
    let Some(dir) = common::shared("fixtures/hog") else {
        return;
    };
    let text = std::fs::read_to_string(dir.join("hog_reference.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let svm = LinearSvm::default_people();
    // The shipped asset is the fixture's model.
    let fixture = LinearSvm::parse(
        &std::fs::read_to_string(dir.join("opencv_default_people_detector.txt")).unwrap(),
        DESCRIPTOR_LEN,
    )
    .unwrap();
    assert_eq!(svm, fixture);
    let patches = v["patches"].as_object().unwrap();
    assert!(patches.len() >= 6);
    for (name, p) in patches {
        let img = image::open(dir.join("patches").join(format!("{name}.png")))
            .unwrap()
            .to_rgb8();
        let want: Vec<f32> = p["descriptor"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap() as f32)
            .collect();
        let got = descriptor(&img);
        assert_eq!(got.len(), want.len());
        let (mut worst, mut at) = (0f32, 0);
        for (i, (a, b)) in got.iter().zip(&want).enumerate() {
            if (a - b).abs() > worst {
                worst = (a - b).abs();
                at = i;
            }
        }
        let score = svm.score(&got);
        let want_score = p["svm_score"].as_f64().unwrap() as f32;
        println!("{name}: max |Δ| {worst:.2e} at {at}; score {score:.4} vs OpenCV {want_score:.4}");
        assert!(
            worst <= 1e-3,
            "{name}: descriptor differs by {worst} at {at}"
        );
        assert!(
            (score - want_score).abs() <= 0.01,
            "{name}: score {score} vs {want_score}"
        );
    }
}

/// The full multi-scale scan finds the player in the shared synthetic scenes where OpenCV's
/// `detectMultiScale` does (the best box overlaps OpenCV's with IoU ≥ 0.5).
#[test]
fn multiscale_matches_opencv_boxes() {
    use ballboy::vision::hog::{detect_multiscale, DetectOptions};
    let Some(dir) = common::shared("") else {
        return;
    };
    let text = std::fs::read_to_string(dir.join("fixtures/hog/hog_reference.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let svm = LinearSvm::default_people();
    for (name, boxes) in v["detectMultiScale"]["results"].as_object().unwrap() {
        let img = image::open(dir.join("scenes/synthetic").join(name))
            .unwrap()
            .to_rgb8();
        let b = &boxes[0];
        let want = [
            b["x"].as_f64().unwrap(),
            b["y"].as_f64().unwrap(),
            b["w"].as_f64().unwrap(),
            b["h"].as_f64().unwrap(),
        ];
        // Scan the scales around OpenCV's box only, to keep the test quick.
        let opts = DetectOptions {
            max_scale: Some(want[3] / 128.0 * 1.12),
            min_scale: want[3] / 128.0 / 1.12,
            ..DetectOptions::default()
        };
        let found = detect_multiscale(&img, &svm, &opts);
        let best = found.first().expect("a person");
        let x0 = best.bbox_px[0].max(want[0]);
        let y0 = best.bbox_px[1].max(want[1]);
        let x1 = (best.bbox_px[0] + best.bbox_px[2]).min(want[0] + want[2]);
        let y1 = (best.bbox_px[1] + best.bbox_px[3]).min(want[1] + want[3]);
        let inter = (x1 - x0).max(0.0) * (y1 - y0).max(0.0);
        let iou = inter / (best.bbox_px[2] * best.bbox_px[3] + want[2] * want[3] - inter);
        println!(
            "{name}: best {:?} score {:.2} vs OpenCV {want:?}: IoU {iou:.2}",
            best.bbox_px, best.score
        );
        assert!(iou >= 0.5, "{name}: IoU {iou:.2}");
    }
}
