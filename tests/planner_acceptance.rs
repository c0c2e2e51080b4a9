//! The planner's acceptance figures: the paper's scene and 500 seeded random scenes.

use ballboy::planning::{check_path, plan, GaConfig, Mode, Problem};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Paper config, seeds 1–20: median ≤ 11.90 m (the paper's GA), never inside the disc; improved
/// mode within 0.5 % of the optimum.
#[test]
fn paper_scene_seeds_1_to_20() {
    let p = Problem::paper_example();
    let (mut ga, mut out, mut imp) = (Vec::new(), Vec::new(), Vec::new());
    for seed in 1..=20 {
        let r = plan(
            &p,
            &GaConfig {
                seed,
                ..GaConfig::default()
            },
        )
        .unwrap();
        assert!(check_path(&r.path_m, &p.discs()).ok(), "seed {seed} safe");
        assert!(
            r.min_clearance_m >= 2.0 - 1e-6,
            "seed {seed} clearance {}",
            r.min_clearance_m
        );
        assert!(
            (r.optimal_length_m - 11.80).abs() < 0.01,
            "optimum {}",
            r.optimal_length_m
        );
        ga.push(r.ga_length_m);
        out.push(r.length_m);
        let i = plan(&p, &GaConfig::improved(seed)).unwrap();
        assert!(
            check_path(&i.path_m, &p.discs()).ok(),
            "improved seed {seed} safe"
        );
        imp.push(i.ratio);
    }
    let (mg, mo, mi) = (median(&mut ga), median(&mut out), median(&mut imp));
    eprintln!("paper scene: GA median {mg:.3} m, after smoothing {mo:.3} m, improved median ratio {mi:.4}, worst {:.4}", imp[imp.len() - 1]);
    assert!(mo <= 11.90, "paper config median {mo}");
    assert!(
        imp[imp.len() - 1] <= 1.005,
        "improved worst ratio {}",
        imp[imp.len() - 1]
    );
}

/// 500 random scenes with 1–4 players: no keep-out violation, no net crossing; median ratios.
#[test]
fn random_scenes_500() {
    let mut rng = ChaCha8Rng::seed_from_u64(2015);
    let (mut paper, mut improved) = (Vec::new(), Vec::new());
    let mut repaired = 0;
    for k in 0..500u64 {
        let p = Problem::random(&mut rng);
        for mode in [Mode::Paper, Mode::Improved] {
            let cfg = GaConfig {
                seed: k + 1,
                mode,
                ..GaConfig::default()
            };
            let r = plan(&p, &cfg).unwrap_or_else(|e| panic!("scene {k}: {e}"));
            let s = check_path(&r.path_m, &p.discs());
            assert!(
                s.min_margin_m >= -1e-6,
                "scene {k} {mode:?}: keep-out entered by {}",
                -s.min_margin_m
            );
            assert_eq!(s.net_crossings, 0, "scene {k} {mode:?}: net crossed");
            assert!(s.in_area, "scene {k}: left the area");
            match mode {
                Mode::Paper => {
                    paper.push(r.ratio);
                    repaired += usize::from(r.repaired);
                }
                Mode::Improved => improved.push(r.ratio),
            }
        }
    }
    let (mp, mi) = (median(&mut paper), median(&mut improved));
    let worst = improved[improved.len() - 1];
    eprintln!("500 scenes: paper median ratio {mp:.4} (repaired {repaired}), improved median {mi:.4}, worst {worst:.4}");
    assert!(mp <= 1.02, "paper median ratio {mp}");
    assert!(mi <= 1.005, "improved median ratio {mi}");
    assert!(worst <= 1.02, "improved worst ratio {worst}");
}
