//! Robot tracking speed on a 1280×720 frame: the marker search over the whole frame, the tracker's
//! windowed search once locked on, and JPEG decoding plus tracking (a camera or stream frame).

use ballboy::sim::render::render;
use ballboy::sim::scene::{RandomSceneOptions, Scene};
use ballboy::vision::tracker::{find_marker, MarkerConfig, RobotTracker};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench_tracking(c: &mut Criterion) {
    let scene = Scene::random(
        2,
        1280,
        720,
        RandomSceneOptions {
            robot: Some(true),
            ..RandomSceneOptions::default()
        },
    );
    let img = render(&scene);
    let cfg = MarkerConfig::default();
    assert!(find_marker(&img, None, Some(&scene.camera), &cfg).is_some());
    c.bench_function("marker whole frame 1280x720", |b| {
        b.iter(|| find_marker(black_box(&img), None, Some(&scene.camera), &cfg));
    });
    let mut tracker = RobotTracker::new(scene.camera);
    tracker.track(&img, 1.0 / 30.0);
    c.bench_function("tracker step 1280x720 (window)", |b| {
        b.iter(|| tracker.track(black_box(&img), 1.0 / 30.0));
    });
    let mut jpeg = Vec::new();
    img.write_with_encoder(image::codecs::jpeg::JpegEncoder::new_with_quality(
        &mut jpeg, 85,
    ))
    .expect("encode");
    let mut tracker = RobotTracker::new(scene.camera);
    c.bench_function("jpeg decode + tracker step 1280x720", |b| {
        b.iter(|| {
            let frame =
                image::load_from_memory_with_format(black_box(&jpeg), image::ImageFormat::Jpeg)
                    .expect("decode")
                    .to_rgb8();
            tracker.track(&frame, 1.0 / 30.0)
        });
    });
}

criterion_group!(benches, bench_tracking);
criterion_main!(benches);
