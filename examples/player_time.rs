//! Dev tool: time the geometry-aware player search on one 2304×1536 scene (for perf).
use ballboy::calibration::{analyze, CalibrationOptions};
use ballboy::sim::{render, RandomSceneOptions, Scene};
use ballboy::vision::hog::LinearSvm;
use ballboy::vision::people::{detect_players, PlayerOptions};
fn main() {
    let opts = RandomSceneOptions {
        net_and_player: Some(true),
        ..Default::default()
    };
    let img = render(&Scene::random(308, 2304, 1536, opts));
    let cam = analyze(&img, &CalibrationOptions::default())
        .calibration
        .ok()
        .map(|c| c.camera);
    let svm = LinearSvm::default_people();
    let t = std::time::Instant::now();
    let n = 5;
    let mut found = 0;
    for _ in 0..n {
        found += detect_players(&img, cam.as_ref(), &svm, &PlayerOptions::default()).len();
    }
    let scene = Scene::random(308, 2304, 1536, opts);
    for tp in scene.truth().players {
        println!("truth feet {:?}", tp.feet_px.map(|x| x.round()));
    }
    for p in detect_players(&img, cam.as_ref(), &svm, &PlayerOptions::default()) {
        println!(
            "found feet {:?} window {:?} score {:.2} support {}",
            p.feet_px.map(|x| x.round()),
            p.window_px.map(|x| x.round()),
            p.score,
            p.support
        );
    }
    println!(
        "{:.1} ms per search, {} players",
        t.elapsed().as_secs_f64() * 1e3 / f64::from(n),
        found / n as usize
    );
}
