//! Lists the random scenes where a planner mode does worst (a tuning aid).
//! `cargo run --release --no-default-features --example planner_worst [paper]`
use ballboy::planning::{plan, GaConfig, Mode, Problem};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn main() {
    let mode = if std::env::args().any(|a| a == "paper") {
        Mode::Paper
    } else {
        Mode::Improved
    };
    // The same scenes as tests/planner_acceptance.rs.
    let mut rng = ChaCha8Rng::seed_from_u64(2015);
    let mut rows = Vec::new();
    for k in 0..500u64 {
        let p = Problem::random(&mut rng);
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
    }
    let rep = rows.iter().filter(|r| r.4).count();
    let rep_net = rows.iter().filter(|r| r.4 && r.3).count();
    println!("repaired {rep} (of which across the net {rep_net})");
    println!("(ratio, scene, players, across net, repaired, optimum vertices, GA ratio before smoothing)");
    rows.sort_by(|a, b| b.0.total_cmp(&a.0));
    for r in rows.iter().take(12) {
        println!("{r:?}");
    }
}
