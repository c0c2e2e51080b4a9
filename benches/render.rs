//! Rendering a 2304×1536 scene (the paper's webcam resolution). Target: under 2 s.

use ballboy::sim::{render, RandomSceneOptions, Scene};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench_render(c: &mut Criterion) {
    let mut g = c.benchmark_group("render");
    g.sample_size(10);
    let opts = RandomSceneOptions {
        net_and_player: Some(true),
        robot: Some(true),
        ..RandomSceneOptions::default()
    };
    let scene = Scene::random(1, 2304, 1536, opts);
    g.bench_function("scene_2304x1536_net_player_robot", |b| {
        b.iter(|| render(black_box(&scene)));
    });
    let scene = Scene::random(2, 1280, 720, opts);
    g.bench_function("scene_1280x720_net_player_robot", |b| {
        b.iter(|| render(black_box(&scene)));
    });
    g.finish();
}

criterion_group!(benches, bench_render);
criterion_main!(benches);
