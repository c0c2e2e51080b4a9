//! Calibration alone on a 2304×1536 rendered scene (target in the issue: ≤ 60 ms), and its stages.

use ballboy::calibration::{analyze, CalibrationOptions};
use ballboy::sim::{render, RandomSceneOptions, Scene};
use ballboy::vision::lines::{detect_lines, LineOptions};
use ballboy::vision::mask::{white_line_mask, WhiteMaskOptions};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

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
    g.finish();
}

criterion_group!(benches, bench_calibration);
criterion_main!(benches);
