//! Planning speed on the paper's scene (targets: paper config ≤ 5 ms, improved ≤ 20 ms), and a
//! retrieval's leg planned inside the walls round the ground the camera can follow the robot on
//! (the simulator's seed-1 scene) against the same leg without them.

use ballboy::court::CourtPoint;
use ballboy::planning::{plan, shortest_path, GaConfig, Problem};
use ballboy::robot::leg::{plan_leg, Margins, Sight};
use ballboy::robot::view::out_of_view_discs;
use ballboy::sim::closed_loop::scenario;
use ballboy::world::Person;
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

fn bench_leg_in_view(c: &mut Criterion) {
    let sc = scenario(1, 1280, 720, 2.0, 6.5).expect("seed 1 has a placement");
    let cam = sc.scene.camera;
    let walls = out_of_view_discs(&cam);
    let players: Vec<Person> = sc
        .scene
        .players
        .iter()
        .map(|p| Person::standing(p.feet_m))
        .collect();
    let m = Margins {
        keep_out_m: 2.0,
        plan_margin_m: 0.3,
        keep_out_sigmas: 2.0,
    };
    let (from, to) = (sc.start.point(), sc.scene.balls[0]);
    for (name, w) in [
        ("plan_leg_in_view_walls", &walls[..]),
        ("plan_leg_open", &[][..]),
    ] {
        let sight = Sight {
            camera_m: Some(cam.position_m),
            walls: w,
        };
        c.bench_function(name, |b| {
            b.iter(|| {
                plan_leg(
                    &m,
                    sight,
                    black_box(from),
                    to,
                    &players,
                    &GaConfig::default(),
                )
            });
        });
    }
    c.bench_function("view_walls_build", |b| {
        b.iter(|| out_of_view_discs(black_box(&cam)));
    });
}

criterion_group!(benches, bench_planning, bench_leg_in_view);
criterion_main!(benches);
