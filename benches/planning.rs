//! Planning speed on the paper's scene. Targets: paper config ≤ 5 ms, improved ≤ 20 ms.

use ballboy::court::CourtPoint;
use ballboy::planning::{plan, shortest_path, GaConfig, Problem};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench_planning(c: &mut Criterion) {
    let p = Problem {
        start: CourtPoint::new(0.0, 7.0),
        goal: CourtPoint::new(10.38, 1.85),
        players: vec![CourtPoint::new(7.64, 1.98)],
        radius_m: 2.0,
        obstacles: Vec::new(),
    };
    let four = Problem {
        start: CourtPoint::new(1.0, 7.0),
        goal: CourtPoint::new(-9.0, -2.0),
        players: vec![
            CourtPoint::new(-5.0, 0.0),
            CourtPoint::new(-8.0, 3.0),
            CourtPoint::new(6.0, -2.0),
            CourtPoint::new(-2.0, -4.0),
        ],
        radius_m: 2.0,
        obstacles: Vec::new(),
    };
    c.bench_function("plan_paper_config", |b| {
        b.iter(|| plan(black_box(&p), &GaConfig::default()));
    });
    c.bench_function("plan_improved", |b| {
        b.iter(|| plan(black_box(&p), &GaConfig::improved(1)));
    });
    c.bench_function("plan_paper_config_4_players_across_net", |b| {
        b.iter(|| plan(black_box(&four), &GaConfig::default()));
    });
    c.bench_function("exact_optimum_4_players_across_net", |b| {
        b.iter(|| shortest_path(black_box(four.start), four.goal, &four.discs()));
    });
}

criterion_group!(benches, bench_planning);
criterion_main!(benches);
