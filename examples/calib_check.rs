//! Calibrates rendered scenes and prints the keypoint error against their truth (a tuning aid).
//! `cargo run --release --no-default-features --example calib_check -- [N] [W] [H]`
use ballboy::calibration::{analyze, CalibrationOptions};
use ballboy::sim::{render, RandomSceneOptions, Scene};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10);
    let w: u32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1280);
    let h: u32 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(720);
    let mut errs = Vec::new();
    let mut fails = 0;
    for seed in 1..=n {
        let scene = Scene::random(seed, w, h, RandomSceneOptions::default());
        let img = render(&scene);
        let t = Instant::now();
        let a = analyze(&img, &CalibrationOptions::default());
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let truth = scene.truth();
        match &a.calibration {
            Ok(c) => {
                let mut e: Vec<f64> = truth
                    .keypoints
                    .iter()
                    .map(|k| {
                        let p = c.image_from_court.apply(k.court_m).unwrap_or([1e9, 1e9]);
                        (p[0] - k.pixel[0]).hypot(p[1] - k.pixel[1])
                    })
                    .collect();
                e.sort_by(f64::total_cmp);
                let med = e[e.len() / 2];
                let cam = &c.camera;
                let pos_err = ((cam.position_m[0] - truth.camera.position_m[0]).powi(2)
                    + (cam.position_m[1] - truth.camera.position_m[1]).powi(2)
                    + (cam.position_m[2] - truth.camera.position_m[2]).powi(2))
                .sqrt();
                println!(
                    "seed {seed:3}: {} lines, median kp err {med:7.2} px, max {:7.2}, cam err {pos_err:6.3} m, rms {:.2}, bw {:.3}/{:.3}, {ms:.0} ms",
                    a.lines.len(),
                    e[e.len() - 1],
                    c.reprojection_rms_px,
                    c.baseline_width_m,
                    scene.court.baseline_width_m
                );
                errs.push(med);
            }
            Err(e) => {
                fails += 1;
                println!(
                    "seed {seed:3}: FAIL {e} ({} lines, families {:?}), {ms:.0} ms",
                    a.lines.len(),
                    a.families
                );
            }
        }
    }
    errs.sort_by(f64::total_cmp);
    if !errs.is_empty() {
        println!(
            "found {}/{}, median of medians {:.2} px",
            errs.len(),
            n,
            errs[errs.len() / 2]
        );
    }
    println!("failures {fails}");
}
