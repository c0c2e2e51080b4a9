//! Calibration alone on a 2304×1536 rendered scene (target in the issue: ≤ 60 ms), and its stages;
//! and on two real photos from `../shared/scenes/real` (skipped, with a message, when absent): 06,
//! whose lens is tried, and 27, a broadcast frame; and following a camera that turns.

use ballboy::calibration::follow::{line_support, refit_camera};
use ballboy::calibration::{analyze, CalibrationOptions};
use ballboy::court::Court;
use ballboy::sim::{render, RandomSceneOptions, Scene};
use ballboy::vision::lines::{detect_lines, LineOptions};
use ballboy::vision::mask::{white_line_mask, WhiteMaskOptions};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::Path;

/// The real photos benched, by the start of their file name.
const REAL: [&str; 2] = ["06_", "27_"];

fn bench_calibration(c: &mut Criterion) {
    let mut g = c.benchmark_group("calibration");
    g.sample_size(10);
    let scene = Scene::random(2, 2304, 1536, RandomSceneOptions::default());
    let img = render(&scene);
    g.bench_function("analyze_2304x1536", |b| {
        b.iter(|| analyze(black_box(&img), &CalibrationOptions::default()));
    });
    g.bench_function("white_mask_2304x1536", |b| {
        b.iter(|| white_line_mask(black_box(&img), &WhiteMaskOptions::default()));
    });
    let mask = white_line_mask(&img, &WhiteMaskOptions::default());
    g.bench_function("lines_2304x1536", |b| {
        b.iter(|| detect_lines(black_box(&mask), &LineOptions::default()));
    });
    // Following a camera on 1920×1080 frames: the check every frame makes, and the re-fit a
    // frame after a turn of 0.3° makes.
    let mut scene = Scene::random(2, 1920, 1080, RandomSceneOptions::default());
    let court = Court::default();
    let still = render(&scene);
    let camera = scene.camera;
    scene.camera.pan_deg += 0.3;
    let turned = render(&scene);
    g.bench_function("follow_check_1920x1080", |b| {
        b.iter(|| line_support(black_box(&still), &camera, &court));
    });
    g.bench_function("follow_refit_1920x1080", |b| {
        b.iter(|| {
            refit_camera(
                black_box(&turned),
                &camera,
                &court,
                &CalibrationOptions::default(),
            )
        });
    });
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/scenes/real");
    for prefix in REAL {
        let file = std::fs::read_dir(&dir).ok().and_then(|d| {
            d.flatten().map(|e| e.path()).find(|p| {
                p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with(prefix))
            })
        });
        let Some(img) = file.and_then(|f| image::open(f).ok()).map(|i| i.to_rgb8()) else {
            eprintln!(
                "real photo {prefix}* not found under {}: its benches skipped",
                dir.display()
            );
            continue;
        };
        let name = prefix.trim_end_matches('_');
        g.bench_function(format!("analyze_real_{name}"), |b| {
            b.iter(|| analyze(black_box(&img), &CalibrationOptions::default()));
        });
        let mask = white_line_mask(&img, &WhiteMaskOptions::default());
        g.bench_function(format!("lines_real_{name}"), |b| {
            b.iter(|| detect_lines(black_box(&mask), &LineOptions::default()));
        });
    }
    g.finish();
}

criterion_group!(benches, bench_calibration);
criterion_main!(benches);
