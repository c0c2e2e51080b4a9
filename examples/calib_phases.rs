//! Times each calibration stage on a 2304×1536 rendered scene (a tuning aid).
use ballboy::calibration::{analyze, line_families, CalibrationOptions};
use ballboy::sim::{render, RandomSceneOptions, Scene};
use ballboy::vision::lines::{centre_points, detect_lines, LineOptions};
use ballboy::vision::mask::{white_line_mask, WhiteMaskOptions};
use std::time::Instant;

fn main() {
    let seed: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(2);
    let scene = Scene::random(seed, 2304, 1536, RandomSceneOptions::default());
    let img = render(&scene);
    let t = Instant::now();
    let mask = white_line_mask(&img, &WhiteMaskOptions::default());
    println!(
        "mask {:.1} ms ({} px)",
        t.elapsed().as_secs_f64() * 1e3,
        mask.count()
    );
    let t = Instant::now();
    let pts = centre_points(&mask, 92);
    println!(
        "centre points {:.1} ms ({})",
        t.elapsed().as_secs_f64() * 1e3,
        pts.len()
    );
    let t = Instant::now();
    let lines = detect_lines(&mask, &LineOptions::default());
    println!(
        "lines (incl. points) {:.1} ms ({})",
        t.elapsed().as_secs_f64() * 1e3,
        lines.len()
    );
    let t = Instant::now();
    let _ = line_families(&lines);
    println!("families {:.1} ms", t.elapsed().as_secs_f64() * 1e3);
    let t = Instant::now();
    let a = analyze(&img, &CalibrationOptions::default());
    println!(
        "whole analyze {:.1} ms, ok {}",
        t.elapsed().as_secs_f64() * 1e3,
        a.calibration.is_ok()
    );
    // A second argument repeats the whole analysis that many times (for a profiler).
    let repeat: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let t = Instant::now();
    for _ in 0..repeat {
        std::hint::black_box(analyze(&img, &CalibrationOptions::default()));
    }
    if repeat > 0 {
        println!(
            "analyze ×{repeat}: {:.1} ms each",
            t.elapsed().as_secs_f64() * 1e3 / repeat as f64
        );
    }
}
