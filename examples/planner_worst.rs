//! Lists the random scenes where a planner mode does worst (a tuning aid).
use ballboy::court::{self, CourtPoint};
use ballboy::planning::{plan, GaConfig, Mode, Problem};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn main() {
    let mode = if std::env::args().any(|a| a == "paper") {
        Mode::Paper
    } else {
        Mode::Improved
    };
    let mut rng = ChaCha8Rng::seed_from_u64(2015);
    let (xm, ym) = (court::HALF_LENGTH_M, court::HALF_WIDTH_DOUBLES_M);
    let mut rows = Vec::new();
    let mut k = 0u64;
    while k < 500 {
        let n = rng.random_range(1..=4);
        let players: Vec<CourtPoint> = (0..n)
            .map(|_| CourtPoint::new(rng.random_range(-xm..xm), rng.random_range(-ym..ym)))
            .collect();
        let start = CourtPoint::new(
            rng.random_range(-1.0..3.0),
            7.0 * if rng.random_bool(0.5) { 1.0 } else { -1.0 },
        );
        let goal = CourtPoint::new(rng.random_range(-xm..xm), rng.random_range(-ym..ym));
        let p = Problem {
            start,
            goal,
            players,
            radius_m: 2.0,
        };
        if p.validate().is_err() || goal.x.abs() <= 0.1 {
            continue;
        }
        let r = plan(
            &p,
            &GaConfig {
                seed: k + 1,
                mode,
                ..GaConfig::default()
            },
        )
        .unwrap();
        rows.push((
            r.ratio,
            k,
            p.players.len(),
            p.crosses_net(),
            r.repaired,
            r.optimal_path_m.len(),
            r.ga_length_m / r.optimal_length_m,
        ));
        k += 1;
    }
    let rep = rows.iter().filter(|r| r.4).count();
    let rep_net = rows.iter().filter(|r| r.4 && r.3).count();
    println!("repaired {rep} (of which across the net {rep_net})");
    rows.sort_by(|a, b| b.0.total_cmp(&a.0));
    for r in rows.iter().take(12) {
        println!("{r:?}");
    }
}
