//! Dev tool: players on the shared synthetic scenes, with and without the calibration.
use ballboy::calibration::{analyze, CalibrationOptions};
use ballboy::vision::hog::LinearSvm;
use ballboy::vision::people::{detect_players, PlayerOptions};
fn main() {
    let svm = LinearSvm::default_people();
    for k in 0..13 {
        let p = format!("../shared/scenes/synthetic/dev{k:03}.jpg");
        let t: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(p.replace(".jpg", ".json")).unwrap())
                .unwrap();
        let img = image::open(&p).unwrap().to_rgb8();
        let a = analyze(&img, &CalibrationOptions::default());
        let cam = a.calibration.as_ref().ok().map(|c| c.camera);
        let o = PlayerOptions {
            min_support: 0,
            confident_score: -10.0,
            ..Default::default()
        };
        let ps = detect_players(&img, cam.as_ref(), &svm, &o);
        println!("dev{k:03} truth {:?}", t["player_feet_court_m"]);
        for p in ps {
            println!(
                "   {:?} h {:?} score {:.2} support {} win {:?}",
                p.feet_court_m,
                p.height_m,
                p.score,
                p.support,
                p.window_px.map(|x| x.round())
            );
        }
    }
}
