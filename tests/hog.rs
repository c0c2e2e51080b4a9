//! The HOG descriptor and OpenCV's default people detector against OpenCV's own outputs on the
//! patches in `../shared/fixtures/hog` (descriptor max abs difference ≤ 1e-3, score within 0.01).

use ballboy::vision::hog::{descriptor, LinearSvm, DESCRIPTOR_LEN};
use std::path::Path;

#[test]
fn matches_opencv_on_the_reference_patches() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/fixtures/hog");
    let Ok(text) = std::fs::read_to_string(dir.join("hog_reference.json")) else {
        eprintln!("../shared/fixtures/hog not present: skipped");
        return;
    };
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
