//! Ball and player detection on a 2304×1536 rendered scene with a player, the calibration given
//! (issue targets: ball ≤ 15 ms, geometry-aware player detection ≤ 100 ms), and the whole-image
//! HOG scan it replaces.

use ballboy::calibration::{analyze, CalibrationOptions};
use ballboy::sim::{render, RandomSceneOptions, Scene};
use ballboy::simd::baseline;
use ballboy::vision::ball::{detect_balls, BallOptions};
use ballboy::vision::hog::LinearSvm;
use ballboy::vision::people::{detect_players, PlayerOptions};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench_detection(c: &mut Criterion) {
    let mut g = c.benchmark_group("detection");
    g.sample_size(10);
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
    let svm = LinearSvm::default_people();
    g.bench_function("ball_2304x1536", |b| {
        b.iter(|| detect_balls(black_box(&img), cam.as_ref(), &BallOptions::default()));
    });
    // The colour stage alone (the paper's HSV band), without the contrast, streak and net stages.
    let colour_only = BallOptions {
        contrast: false,
        ..BallOptions::default()
    };
    g.bench_function("ball_colour_stage_2304x1536", |b| {
        b.iter(|| detect_balls(black_box(&img), cam.as_ref(), &colour_only));
    });
    g.bench_function("players_geometry_2304x1536", |b| {
        b.iter(|| {
            detect_players(
                black_box(&img),
                cam.as_ref(),
                &svm,
                &PlayerOptions::default(),
            )
        });
    });
    g.bench_function("players_whole_image_2304x1536", |b| {
        b.iter(|| detect_players(black_box(&img), None, &svm, &PlayerOptions::default()));
    });
    // The HOG stages on a crop the size the tracker scans round a person (a 256×256 patch of
    // the scene's player).
    let patch = image::imageops::crop_imm(&img, 1024, 640, 256, 256).to_image();
    g.bench_function("hog_gradients_256x256", |b| {
        b.iter(|| ballboy::vision::hog::gradients(black_box(&patch)));
    });
    let scan =
        || ballboy::vision::hog::scan_windows(black_box(&patch), &svm, 8, 0.0, &mut |_, _| true);
    g.bench_function("hog_scan_256x256", |b| b.iter(scan));
    // The same two on baseline x86-64 instructions (SSE2), as on a CPU without AVX2.
    g.bench_function("hog_gradients_256x256_baseline", |b| {
        b.iter(|| baseline(|| ballboy::vision::hog::gradients(black_box(&patch))));
    });
    g.bench_function("hog_scan_256x256_baseline", |b| b.iter(|| baseline(scan)));
    // The balls on a real broadcast frame (Rome's clay, its first frame calibrated), when the
    // clips are there.
    let rome = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/scenes/real_video/artlabss_broadcast_rome-clay");
    let frame = |name: &str| image::open(rome.join(name)).ok().map(|i| i.to_rgb8());
    match (frame("0000.jpg"), frame("0060.jpg")) {
        (Some(first), Some(later)) => {
            let cam = analyze(&first, &CalibrationOptions::default())
                .calibration
                .ok()
                .map(|c| c.camera);
            g.bench_function("ball_real_rome_1920x1080", |b| {
                b.iter(|| detect_balls(black_box(&later), cam.as_ref(), &BallOptions::default()));
            });
        }
        _ => eprintln!(
            "Rome's frames not found under {}: its bench skipped",
            rome.display()
        ),
    }
    g.finish();
}

/// The people tracker's step on rendered frames with two players (the camera's truth), warmed up:
/// crops round the predictions, motion, and every 15th frame the whole-frame search, as in a run.
fn bench_people_tracker(c: &mut Criterion) {
    use ballboy::vision::player_tracker::{PlayerTracker, TrackerConfig};
    let mut g = c.benchmark_group("people_tracker");
    g.sample_size(30);
    let svm = LinearSvm::default_people();
    for (w, h) in [(1280u32, 720u32), (1920, 1080)] {
        let mut scene = Scene::random(
            3,
            w,
            h,
            RandomSceneOptions {
                net_and_player: Some(true),
                balls: Some(0),
                ..Default::default()
            },
        );
        let mut second = scene.players[0];
        second.feet_m.y = (second.feet_m.y + 3.0).clamp(-5.0, 5.0);
        scene.players.push(second);
        let frames: Vec<_> = (0..4)
            .map(|k| {
                scene.players[0].feet_m.y -= 0.08 * f64::from(k);
                render(&scene)
            })
            .collect();
        let mut tracker = PlayerTracker::new(scene.camera, TrackerConfig::default());
        for f in &frames {
            tracker.step(f, 1.0 / 15.0, &svm);
        }
        let mut k = 0;
        g.bench_function(format!("step_{w}x{h}"), |b| {
            b.iter(|| {
                k += 1;
                tracker.step(black_box(&frames[k % 4]), 1.0 / 15.0, &svm)
            });
        });
    }
    g.finish();
}

criterion_group!(benches, bench_detection, bench_people_tracker);
criterion_main!(benches);
