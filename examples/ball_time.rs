//! Dev tool: the ball detector's time on the benchmark scene (2304×1536, calibration given), with
//! the colour stage alone, without the streak search and with everything: median and fastest of
//! 31 interleaved runs.
use ballboy::calibration::{analyze, CalibrationOptions};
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
    // The configurations are run interleaved, so a busy machine slows them alike.
    let configs = [
        (
            "colour stage only",
            BallOptions {
                contrast: false,
                ..Default::default()
            },
        ),
        (
            "contrast stage without streaks",
            BallOptions {
                streak_bright: BallOptions::default().contrast_bright,
                ..Default::default()
            },
        ),
        ("all stages (default)", BallOptions::default()),
    ];
    let mut times = vec![Vec::new(); configs.len()];
    for _ in 0..31 {
        for (t, (_, o)) in times.iter_mut().zip(&configs) {
            let t0 = Instant::now();
            std::hint::black_box(detect_balls(&img, cam.as_ref(), o));
            t.push(t0.elapsed().as_secs_f64() * 1e3);
        }
    }
    for (t, (name, o)) in times.iter_mut().zip(&configs) {
        t.sort_by(f64::total_cmp);
        let n = detect_balls(&img, cam.as_ref(), o).len();
        println!(
            "{name}: median {:.2} ms, fastest {:.2} ms, {n} balls",
            t[t.len() / 2],
            t[0]
        );
    }
}
