//! Times the renderer with its stages switched off one by one (a tuning aid).
use ballboy::sim::{render, RandomSceneOptions, Scene};
use std::time::Instant;

fn main() {
    let opts = RandomSceneOptions {
        net_and_player: Some(true),
        robot: Some(true),
        ..Default::default()
    };
    let base = Scene::random(1, 2304, 1536, opts);
    let mut variants: Vec<(&str, Scene)> = vec![("full", base.clone())];
    let mut s = base.clone();
    s.jpeg_quality = None;
    variants.push(("no jpeg", s.clone()));
    s.blur_sigma_px = 0.0;
    variants.push(("no jpeg, no blur", s.clone()));
    s.net = false;
    variants.push(("… no net", s.clone()));
    s.players.clear();
    s.robot = None;
    variants.push(("… no objects", s));
    for (name, scene) in variants {
        let t = Instant::now();
        let img = render(&scene);
        println!(
            "{name:>20}: {:7.1} ms ({}x{})",
            t.elapsed().as_secs_f64() * 1e3,
            img.width(),
            img.height()
        );
    }
}
