//! Helpers shared by the app's kittest tests.

#![allow(dead_code)]

use ballboy::app::BallboyApp;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use std::time::{Duration, Instant};

/// The app at `size` points, stepping `step_dt` seconds a frame, on the demo court.
pub fn harness_at(size: egui::Vec2, step_dt: f32) -> Harness<'static, BallboyApp> {
    Harness::builder()
        .with_size(size)
        .with_step_dt(step_dt)
        .with_max_steps(10_000)
        .build_eframe(|cc| BallboyApp::new(cc, None))
}

pub fn harness() -> Harness<'static, BallboyApp> {
    Harness::builder()
        .with_size(egui::vec2(1560.0, 900.0))
        .with_max_steps(10_000)
        .build_eframe(|cc| BallboyApp::new(cc, None))
}

/// Some label on screen contains `text` (the status bar's message may also be a worker's line
/// in the status area).
pub fn shown(h: &Harness<'static, BallboyApp>, text: &str) {
    assert!(
        h.query_all_by_label_contains(text).next().is_some(),
        "no label shows {text:?}; status: {}",
        h.state().status
    );
}

/// Open the EV3 connection section.
pub fn open_ev3_section(h: &mut Harness<'static, BallboyApp>) {
    if h.query_by_label("Connect EV3").is_none() {
        h.get_by_label("EV3 connection").click();
        h.step();
        h.step();
    }
}

/// Step the app until `done` holds or the time runs out.
pub fn step_until(
    h: &mut Harness<'static, BallboyApp>,
    secs: u64,
    done: impl Fn(&BallboyApp) -> bool,
) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(secs) {
        h.step();
        if done(h.state()) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    false
}

/// Step until `done` holds, failing with `what` and the status bar when it never does.
pub fn wait_for(
    h: &mut Harness<'static, BallboyApp>,
    secs: u64,
    what: &str,
    done: impl Fn(&BallboyApp) -> bool,
) {
    let ok = step_until(h, secs, done);
    assert!(ok, "{what}: {}", h.state().status);
}

/// The ground truth of the frame on show (the demo court's).
pub fn frame_truth(h: &Harness<'static, BallboyApp>) -> ballboy::sim::Truth {
    h.state()
        .frame
        .as_ref()
        .and_then(|f| f.truth.clone())
        .expect("a frame with its truth")
}
