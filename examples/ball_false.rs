//! Dev tool: on rendered scenes (seeds from SEED0, default 301), the balls reported besides the
//! true one, with and without a ball in the scene: how many, and their best score. `DUMP_SCENE=K`
//! saves scene K's image to /tmp/ball_false_scene.png.
use ballboy::calibration::{analyze, CalibrationOptions};
use ballboy::sim::{render, RandomSceneOptions, Scene};
use ballboy::vision::ball::{detect_balls, BallOptions};

fn main() {
    let seed0: u64 = std::env::var("SEED0")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(301);
    let sizes = [(1280, 720), (1600, 900), (1920, 1080), (2304, 1536)];
    for balls in [1usize, 0] {
        let (mut false_n, mut images_with_false, mut true_scores, mut false_best) =
            (0, 0, Vec::new(), Vec::new());
        for k in 0..60u64 {
            let (w, h) = sizes[(k % 4) as usize];
            let opts = RandomSceneOptions {
                balls: Some(balls),
                ..Default::default()
            };
            let scene = Scene::random(k + seed0, w, h, opts);
            let truth = scene.truth();
            let img = render(&scene);
            if std::env::var("DUMP_SCENE").ok() == Some(format!("{k}")) {
                img.save("/tmp/ball_false_scene.png").unwrap();
            }
            let cam = analyze(&img, &CalibrationOptions::default())
                .calibration
                .ok()
                .map(|c| c.camera);
            let found = detect_balls(&img, cam.as_ref(), &BallOptions::default());
            let mut nf = 0;
            for b in &found {
                let is_true = truth.balls.iter().any(|t| {
                    (b.pixel[0] - t.pixel[0]).hypot(b.pixel[1] - t.pixel[1])
                        < 3.0 * t.radius_px.max(1.0)
                });
                if is_true {
                    true_scores.push(b.score);
                } else {
                    nf += 1;
                    false_best.push(b.score);
                    eprintln!(
                        "scene {k} balls {balls}: false ({:.0}, {:.0}) score {:.3}",
                        b.pixel[0], b.pixel[1], b.score
                    );
                }
            }
            false_n += nf;
            images_with_false += usize::from(nf > 0);
        }
        true_scores.sort_by(f64::total_cmp);
        false_best.sort_by(f64::total_cmp);
        println!(
            "balls {balls}: false {false_n} in {images_with_false}/60 images; true scores min {:?}; false scores max {:?}",
            true_scores.first(),
            false_best.last()
        );
    }
}
