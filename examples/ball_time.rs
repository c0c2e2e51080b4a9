//! Dev tool: the ball detector's time on the benchmark scene (2304×1536, calibration given), with
//! and without the contrast stage, median of 15 runs.
use ballboy::camera::calibrate::{analyze, CalibrationOptions};
use ballboy::sim::{render, RandomSceneOptions, Scene};
use ballboy::vision::ball::{detect_balls, BallOptions};
use std::time::Instant;

fn main() {
    let opts = RandomSceneOptions {
        net_and_player: Some(true),
        ..Default::default()
    };
    let scene = Scene::random(7 + 301, 2304, 1536, opts);
    let img = render(&scene);
    let cam = analyze(&img, &CalibrationOptions::default())
        .calibration
        .ok()
        .map(|c| c.camera);
    for contrast in [false, true] {
        let o = BallOptions {
            contrast,
            ..Default::default()
        };
        let mut t: Vec<f64> = (0..15)
            .map(|_| {
                let t0 = Instant::now();
                std::hint::black_box(detect_balls(&img, cam.as_ref(), &o));
                t0.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        t.sort_by(f64::total_cmp);
        let n = detect_balls(&img, cam.as_ref(), &o).len();
        println!("contrast {contrast}: {:.2} ms, {n} balls", t[7]);
    }
}
