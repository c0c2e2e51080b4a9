//! Benchmark: the app's UI frame time while the GA and detection run in their threads.
//!
//! Runs the real app headless (egui_kittest, no GPU: the UI code and tessellation, not the GPU
//! upload), keeps the planner busy (Plan path again whenever a plan ends) and the vision thread
//! busy (the demo court reloaded every 0.5 s: calibration, ball and player detection), and
//! reports the app's own frame-time log.
//! `cargo run --release --example ui_frame_times [SECONDS]`
use ballboy::app::BallboyApp;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use std::time::{Duration, Instant};

fn main() {
    let secs: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10);
    let mut h = Harness::builder()
        .with_size(egui::vec2(1560.0, 900.0))
        .with_max_steps(1_000_000)
        .build_eframe(|cc| BallboyApp::new(cc, None));
    h.step();
    let mut all = Vec::new();
    let (mut plans, mut reloads) = (0, 0);
    let t0 = Instant::now();
    let mut last_reload = Instant::now();
    while t0.elapsed() < Duration::from_secs(secs) {
        if !h.state().plan.running {
            h.get_by_label("Plan path").click();
            plans += 1;
        }
        if last_reload.elapsed() > Duration::from_millis(500) {
            h.get_by_label("Demo court").click();
            reloads += 1;
            last_reload = Instant::now();
        }
        h.step();
        if let Some(ms) = h.state().frame_times.ms.back() {
            all.push(*ms);
        }
        std::thread::sleep(Duration::from_millis(16));
    }
    all.sort_by(f64::total_cmp);
    let p = |q: f64| all[((all.len() - 1) as f64 * q).round() as usize];
    println!(
        "{} frames in {secs} s, {plans} plans, {reloads} reloads (each: calibration + ball + players): \
         UI frame median {:.2} ms, 95th {:.2} ms, 99th {:.2} ms, worst {:.2} ms",
        all.len(),
        p(0.5),
        p(0.95),
        p(0.99),
        p(1.0)
    );
}
