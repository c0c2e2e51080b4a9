//! Headless UI tests of the real app (egui_kittest, no GPU, no display).
#![cfg(feature = "gui")]

use ballboy::app::BallboyApp;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use std::time::{Duration, Instant};

mod ui_common;
use ui_common::{frame_truth, harness, open_ev3_section, shown, step_until, wait_for};

/// The app opens on the demo court with its ball and player labelled.
#[test]
fn opens_on_demo_with_ball_and_player() {
    let mut h = harness();
    h.step();
    assert!(h.state().frame.is_some(), "demo loaded");
    shown(&h, "demo court: 1600×900");
    h.get_by_label("Plan path");
    h.get_by_label("STOP");
    assert_eq!(
        h.state().frame.as_ref().unwrap().balls().len(),
        1,
        "one ball"
    );
}

/// The vision thread calibrates the demo court without blocking the UI, and the calibrated camera
/// replaces the truth camera; the status bar reports it.
#[test]
fn demo_is_calibrated_in_the_background() {
    let mut h = harness();
    h.step();
    assert!(
        step_until(&mut h, 120, |a| a
            .analysis
            .as_ref()
            .is_some_and(|x| x.calibration.is_ok())),
        "calibrated"
    );
    h.step();
    shown(&h, "calibrated in");
    let app = h.state();
    let frame = app.frame.as_ref().unwrap();
    let truth = frame.truth.as_ref().unwrap().camera;
    let cam = frame.camera.unwrap();
    let d: f64 = (0..3)
        .map(|k| (cam.position_m[k] - truth.position_m[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(
        d < 0.1,
        "calibrated camera within 10 cm of the truth, got {d}"
    );
    // The player is now the detected one, placed with the fitted camera.
    let want = frame.truth.as_ref().unwrap().players[0].feet_court_m;
    let got = frame.players();
    assert_eq!(got.len(), 1, "one player detected");
    assert!(
        (got[0].x - want[0]).hypot(got[0].y - want[1]) < 0.5,
        "player at {:?}, truth {want:?}",
        got[0]
    );
    assert!(frame.detected_players.is_some());
    shown(&h, "1 player(s)");
    // The map is shaded by the calibration's expected ground error: on this render a few
    // centimetres at most near the camera, more at the far baseline.
    let grid = &h
        .state()
        .ground_error
        .as_ref()
        .expect("ground error computed")
        .1;
    assert!(grid.len() > 100, "{} squares", grid.len());
    let near = grid.iter().filter(|(g, _)| g.x > 8.0).map(|(_, s)| *s);
    let near_max = near.fold(0.0, f64::max);
    let far_max = grid.iter().map(|(_, s)| *s).fold(0.0, f64::max);
    assert!(near_max > 0.0 && near_max < 0.05, "near {near_max}");
    assert!(far_max > near_max, "far {far_max}");
    h.get_by_label("Overlays").click();
    h.step();
    h.get_by_label("White-line mask").click();
    h.step();
    assert!(h.state().settings.show_mask, "mask overlay toggles");
    h.get_by_label("Ground error on the map").click();
    h.step();
    assert!(
        !h.state().settings.show_ground_error,
        "ground error shading toggles"
    );
}

/// Plan path starts the GA on its thread; the generation counter advances and the plan arrives.
#[test]
fn plan_advances_generations() {
    let mut h = harness();
    h.state_mut().settings.pace_ms = 0;
    h.step();
    h.get_by_label("Plan path").click();
    h.step();
    assert!(h.state().plan.running, "planning started");
    assert!(
        step_until(&mut h, 30, |a| a
            .plan
            .latest
            .as_ref()
            .is_some_and(|r| r.generation > 10)),
        "generations advance"
    );
    assert!(
        step_until(&mut h, 60, |a| a.plan.plan.is_some()),
        "plan finished"
    );
    h.step();
    shown(&h, "generation 200 / 200");
    let p = h.state().plan.plan.clone().unwrap();
    assert!(p.ratio < 1.05, "ratio {}", p.ratio);
}

/// STOP cancels a running GA at once.
#[test]
fn stop_cancels_planning() {
    let mut h = harness();
    h.state_mut().settings.pace_ms = 30;
    h.step();
    h.get_by_label("Plan path").click();
    assert!(
        step_until(&mut h, 10, |a| a.plan.latest.is_some()),
        "started"
    );
    h.get_by_label("STOP").click();
    assert!(step_until(&mut h, 10, |a| !a.plan.running), "stopped");
    let g = h.state().plan.latest.as_ref().unwrap().generation;
    assert!(g < 100, "stopped at generation {g}");
    assert!(h.state().plan.plan.is_none(), "no plan after STOP");
}

/// A live source (a folder of frames here; a webcam or a phone stream the same way) opens on its
/// own thread, the frame counter runs, and "Grab still" takes the newest frame for calibration.
#[test]
fn live_source_and_grab_still() {
    let dir = std::env::temp_dir().join(format!("ballboy-ui-live-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let demo = image::load_from_memory(include_bytes!("../assets/demo_court.jpg"))
        .unwrap()
        .to_rgb8();
    for k in 0..5 {
        demo.save(dir.join(format!("f{k}.png"))).unwrap();
    }
    let mut h = harness();
    h.step();
    h.state_mut().settings.source_spec = format!("{}@20", dir.display());
    h.get_by_label("Open source").click();
    assert!(
        step_until(&mut h, 30, |a| a.status.contains("live")),
        "opened: {}",
        h.state().status
    );
    // The counter in the panel shows frames arriving.
    let t0 = Instant::now();
    let mut seen = false;
    while t0.elapsed() < Duration::from_secs(30) && !seen {
        h.step();
        seen = (2..=5).any(|n| h.query_by_label_contains(&format!("frame {n} ·")).is_some());
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(seen, "frames arrive");
    h.get_by_label("Grab still").click();
    h.step();
    let name = h
        .state()
        .frame
        .as_ref()
        .map(|f| f.name.clone())
        .unwrap_or_default();
    assert!(name.contains("(frame "), "still taken: {name}");
    assert!(
        step_until(&mut h, 120, |a| a
            .analysis
            .as_ref()
            .is_some_and(|x| x.calibration.is_ok())),
        "the still is calibrated"
    );
    h.get_by_label("Close source").click();
    h.step();
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Start a retrieval on the demo court with the simulated EV3 (over a pty), watch it drive, press
/// STOP: the robot thread stops the wheel motors and reports them off.
#[test]
fn retrieval_then_stop_stops_the_motors() {
    let mut h = harness();
    h.step();
    h.get_by_label("Start retrieval").click();
    assert!(
        step_until(&mut h, 120, |a| a.robot_status.starts_with("t ")),
        "frames from the robot thread: {}",
        h.state().robot_status
    );
    assert!(h.state().retrieval_running());
    // Let it drive a little, then STOP. How far it gets in a given time depends on how loaded the
    // machine is, so wait for the trail to grow (a busy CI runner had 1 point after 700 ms).
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_millis(700) {
        h.step();
        std::thread::sleep(Duration::from_millis(10));
    }
    step_until(&mut h, 60, |a| a.robot_track.trail.len() >= 2);
    // The tracked robot leaves a trail along the path it follows (drawn on image and map).
    let track = &h.state().robot_track;
    assert!(track.tracked.is_some(), "robot tracked");
    assert!(
        track.trail.len() >= 2,
        "trail of {} points",
        track.trail.len()
    );
    assert!(track.path.len() >= 2, "path shown");
    // The status says where the retrieval is, in words.
    assert!(
        h.state().robot_status.contains("· driving to the ball"),
        "{}",
        h.state().robot_status
    );
    h.get_by_label("STOP").click();
    assert_wheels_stopped(&mut h);
    assert!(
        h.state().robot_status.contains("stopped by the operator"),
        "{}",
        h.state().robot_status
    );
}

/// The keyboard: Enter starts a retrieval (the simulated EV3 on the demo court), Space is STOP.
#[test]
fn enter_starts_a_retrieval_and_space_stops_it() {
    let mut h = harness();
    h.step();
    h.key_press(egui::Key::Enter);
    assert!(
        step_until(&mut h, 120, |a| a.robot_status.starts_with("t ")),
        "Enter started a retrieval: {}",
        h.state().robot_status
    );
    assert!(h.state().retrieval_running());
    h.key_press(egui::Key::Space);
    assert_wheels_stopped(&mut h);
}

/// After STOP: the robot thread reports the simulated brick's wheel motors off and the
/// retrieval ends.
fn assert_wheels_stopped(h: &mut Harness<'static, BallboyApp>) {
    assert!(
        step_until(h, 30, |a| a.motors_after_stop.is_some()),
        "STOP obeyed: {}",
        h.state().status
    );
    assert_eq!(
        h.state().motors_after_stop,
        Some([0, 0]),
        "wheel motors off"
    );
    assert!(step_until(h, 30, |a| !a.retrieval_running()));
}

/// Calibrating by clicking on the demo court: the app names each keypoint, the clicks (the true
/// projections here, and one real pointer click on the image) re-fit the camera live, Undo takes a
/// click back, and the calibration saves to JSON and loads again.
#[test]
fn click_to_calibrate_undo_save_and_load() {
    let mut h = harness();
    h.step();
    h.get_by_label("Click to calibrate").click();
    h.step();
    assert!(h.state().manual.is_some(), "manual mode on");
    // A command is applied after the frame that asked for it; the next frame shows it.
    h.step();
    shown(&h, "near baseline, left doubles corner");
    let truth = frame_truth(&h).camera;
    let mut clicked = 0;
    while clicked < 6 {
        let Some(k) = h.state().manual.as_ref().unwrap().next() else {
            break;
        };
        match truth
            .project_ground(k.court_m)
            .filter(|q| truth.contains(*q))
        {
            Some(q) => {
                h.state_mut().manual_click([q.u, q.v]);
                clicked += 1;
            }
            None => {
                h.get_by_label("Skip").click();
                h.step();
            }
        }
    }
    h.step();
    shown(&h, "fitted to 6 clicks");
    let cam = h.state().frame.as_ref().unwrap().camera.unwrap();
    let d: f64 = (0..3)
        .map(|k| (cam.position_m[k] - truth.position_m[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(d < 0.01, "clicked camera {d} m from the truth");
    assert!(h.state().camera_by_hand);
    // A real click on the image adds the next keypoint (wherever it lands, the fit still runs).
    let pos = egui::pos2(750.0, 200.0);
    h.input_mut().events.push(egui::Event::PointerMoved(pos));
    h.step();
    for pressed in [true, false] {
        h.input_mut().events.push(egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
        h.step();
    }
    // It counts once the double-click time has passed with no second click.
    for _ in 0..3 {
        h.step();
    }
    assert_eq!(
        h.state().manual.as_ref().unwrap().points.len(),
        7,
        "the click became point 7"
    );
    h.get_by_label("Undo").click();
    h.step();
    assert_eq!(h.state().manual.as_ref().unwrap().points.len(), 6, "undone");
    let path = std::env::temp_dir().join(format!("ballboy-ui-cal-{}.json", std::process::id()));
    h.state().save_calibration(&path).unwrap();
    let saved =
        ballboy::calibration::file::camera_from_json(&std::fs::read_to_string(&path).unwrap())
            .unwrap();
    assert!((saved.focal_px - cam.focal_px).abs() < 1e-6);
    h.get_by_label("Done clicking").click();
    h.step();
    assert!(h.state().manual.is_none());
    h.state_mut().load_calibration(&path).unwrap();
    h.step();
    shown(&h, "calibration loaded from");
    let wrong =
        std::env::temp_dir().join(format!("ballboy-ui-cal-bad-{}.json", std::process::id()));
    std::fs::write(&wrong, "{\"calibration\": 3}").unwrap();
    let e = h.state_mut().load_calibration(&wrong).unwrap_err();
    assert!(e.contains("holds no calibration"), "{e}");
    std::fs::remove_file(&path).ok();
    std::fs::remove_file(&wrong).ok();
}

/// The vision parameters act at once: restoring the paper's thresholds from changed ones
/// re-analyses the frame and shows the mask they give.
#[test]
fn vision_parameters_reanalyse_at_once() {
    // Tall enough for the parameter panels at the end of the side panel to be on screen.
    let mut h = Harness::builder()
        .with_size(egui::vec2(1560.0, 2000.0))
        .with_max_steps(10_000)
        .build_eframe(|cc| BallboyApp::new(cc, None));
    h.step();
    assert!(
        step_until(&mut h, 120, |a| a.analysis.is_some()),
        "first analysis"
    );
    h.state_mut().settings.vision.mask.s_max = 0.2;
    h.state_mut().settings.show_mask = false;
    h.get_by_label("Vision parameters").click_accesskit();
    h.step();
    h.get_by_label("Paper defaults").click_accesskit();
    assert!(
        step_until(&mut h, 5, |a| a.settings.vision.mask.s_max == 0.55),
        "defaults restored"
    );
    h.step();
    assert!(h.state().settings.show_mask, "mask preview shown");
    shown(&h, "re-analysing with the new parameters");
    assert!(
        step_until(&mut h, 120, |a| a.status.starts_with("calibrated in")),
        "re-analysed: {}",
        h.state().status
    );
    h.get_by_label("PID follower").click_accesskit();
    h.step();
    shown(&h, "Used by the next retrieval");
}

/// The simulated brick's wheel powers (B, C), read under one lock.
fn wheels(sim: &ballboy::link::PtyBrick) -> [i32; 2] {
    let b = sim.brick();
    [b.output_power(1), b.output_power(2)]
}

/// A brick on a serial port (the simulated EV3 on a pty, opened like /dev/rfcomm0): a port with
/// nothing there is an error in words; then connect, battery shown, motor check, STOP stops the
/// motors, disconnect.
#[test]
fn connect_a_brick_check_motors_stop_and_disconnect() {
    let sim = ballboy::link::PtyBrick::spawn().unwrap();
    let mut h = harness();
    h.step();
    h.state_mut().settings.brick_port = "/dev/ballboy-no-such-ev3".into();
    open_ev3_section(&mut h);
    h.get_by_label("Connect EV3").click();
    assert!(
        step_until(&mut h, 10, |a| a
            .status
            .contains("/dev/ballboy-no-such-ev3")
            && a.status.starts_with("robot:")),
        "error in words: {}",
        h.state().status
    );
    assert!(h.state().brick_link.is_none());
    h.state_mut().settings.brick_port = sim.path().to_string();
    open_ev3_section(&mut h);
    h.get_by_label("Connect EV3").click();
    assert!(
        step_until(&mut h, 10, |a| a
            .brick_link
            .as_ref()
            .is_some_and(|l| l.battery.is_some())),
        "connected: {}",
        h.state().status
    );
    h.step();
    shown(&h, " · battery ");
    h.get_by_label("Test motors").click();
    let t0 = Instant::now();
    while sim.brick().output_power(1) == 0 && t0.elapsed() < Duration::from_secs(10) {
        h.step();
        std::thread::sleep(Duration::from_millis(5));
    }
    assert_eq!(wheels(&sim), [30, 30], "motor check drives both wheels");
    h.get_by_label("STOP").click();
    assert!(
        step_until(&mut h, 10, |a| a.status == "STOP: EV3 motors stopped"),
        "{}",
        h.state().status
    );
    assert_eq!(wheels(&sim), [0, 0], "STOP reached the brick");
    h.get_by_label("Disconnect").click();
    assert!(step_until(&mut h, 10, |a| a.brick_link.is_none()));
    h.step();
    shown(&h, "EV3: not connected");
}

/// The real-brick retrieval: the EV3 (the simulated one on a pty, opened like `/dev/rfcomm0`)
/// connected, a live source open (a folder of frames of the demo court), a still grabbed and
/// calibrated, "connected EV3" chosen: Start retrieval tracks the robot in the live frames and
/// drives the brick's wheels; STOP stops them and the run reports it.
#[test]
fn retrieval_with_the_connected_ev3_on_live_frames_then_stop() {
    let dir = std::env::temp_dir().join(format!("ballboy-ui-ev3-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("demo.jpg"),
        include_bytes!("../assets/demo_court.jpg"),
    )
    .unwrap();
    // 400 frames at 20 fps: 20 s of a camera that sees the robot standing at its start.
    for k in 0..400 {
        std::os::unix::fs::symlink(dir.join("demo.jpg"), dir.join(format!("f{k:03}.jpg"))).unwrap();
    }
    let sim = ballboy::link::PtyBrick::spawn().unwrap();
    let mut h = harness();
    h.step();
    // Without an EV3 the choice is greyed out and a forced start explains itself.
    h.state_mut().drive_ev3 = true;
    h.state_mut().start_retrieval();
    assert!(
        h.state().status.starts_with("connect the EV3 first"),
        "{}",
        h.state().status
    );
    h.state_mut().drive_ev3 = false;
    h.state_mut().settings.brick_port = sim.path().to_string();
    open_ev3_section(&mut h);
    h.get_by_label("Connect EV3").click();
    wait_for(&mut h, 10, "connected", |a| a.brick_link.is_some());
    h.step();
    h.get_by_label("connected EV3").click();
    h.step();
    assert!(h.state().drive_ev3);
    h.get_by_label("Start retrieval").click();
    h.step();
    assert!(
        h.state().status.contains("needs a live source"),
        "{}",
        h.state().status
    );
    h.state_mut().settings.source_spec = format!("{}@20", dir.display());
    h.get_by_label("Open source").click();
    wait_for(&mut h, 30, "opened", |a| a.status.contains("live"));
    h.get_by_label("Start retrieval").click();
    h.step();
    assert!(
        h.state().status.starts_with("grab a still"),
        "{}",
        h.state().status
    );
    let t0 = Instant::now();
    while !h.state().live_still && t0.elapsed() < Duration::from_secs(30) {
        h.get_by_label("Grab still").click();
        h.step();
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(
        h.state().live_still,
        "a still grabbed: {}",
        h.state().status
    );
    wait_for(&mut h, 120, "the still is calibrated and analysed", |a| {
        a.frame
            .as_ref()
            .is_some_and(|f| f.camera.is_some() && f.detected_balls.is_some())
    });
    h.get_by_label("Start retrieval").click();
    h.step();
    assert!(
        h.state()
            .status
            .starts_with("retrieval started with the EV3"),
        "{}",
        h.state().status
    );
    let t0 = Instant::now();
    while wheels(&sim) == [0, 0] && t0.elapsed() < Duration::from_secs(60) {
        h.step();
        std::thread::sleep(Duration::from_millis(5));
    }
    assert_ne!(
        wheels(&sim),
        [0, 0],
        "the EV3 drives: {}",
        h.state().robot_status
    );
    assert!(h.state().retrieval_running());
    assert!(
        step_until(&mut h, 10, |a| a.robot_track.tracked.is_some()),
        "robot tracked in the live frames: {}",
        h.state().robot_status
    );
    h.get_by_label("STOP").click();
    assert!(
        step_until(&mut h, 10, |a| a
            .robot_status
            .contains("stopped by the operator")),
        "{}",
        h.state().robot_status
    );
    assert_eq!(wheels(&sim), [0, 0], "STOP reached the brick");
    assert!(!h.state().retrieval_running());
    h.get_by_label("Close source").click();
    h.step();
    std::fs::remove_dir_all(&dir).unwrap();
}

/// On a live source whose still calibrated the camera, every person is followed on the live
/// frames (id, trail, keep-out on the map and the image), and a plan made while someone walks
/// is made again once they moved.
#[test]
fn people_followed_live_and_the_plan_follows_them() {
    use ballboy::court::CourtPoint;
    use ballboy::sim::{render::render, RandomSceneOptions, Scene};
    let dir = std::env::temp_dir().join(format!("ballboy-ui-people-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut scene = Scene::random(
        3,
        1280,
        720,
        RandomSceneOptions {
            net_and_player: Some(true),
            balls: Some(1),
            ..RandomSceneOptions::default()
        },
    );
    // The player walks 0.6 m/s along the baseline's direction, 60 frames played at 6 fps (the
    // folder ends after 10 s: time for the still to be calibrated and the walk followed).
    let start = scene.players[0].feet_m;
    for k in 0..60 {
        let t = f64::from(k) / 6.0;
        scene.players[0].feet_m = CourtPoint::new(start.x, start.y - 0.6 * t);
        render(&scene)
            .save(dir.join(format!("f{k:02}.png")))
            .unwrap();
    }
    let mut h = harness();
    h.step();
    h.state_mut().settings.source_spec = format!("{}@6", dir.display());
    h.get_by_label("Open source").click();
    wait_for(&mut h, 30, "opened", |a| a.status.contains("live"));
    let t0 = Instant::now();
    while !h.state().live_still && t0.elapsed() < Duration::from_secs(30) {
        h.get_by_label("Grab still").click();
        h.step();
        std::thread::sleep(Duration::from_millis(20));
    }
    wait_for(&mut h, 120, "the still is calibrated and analysed", |a| {
        a.frame
            .as_ref()
            .is_some_and(|f| f.camera.is_some() && f.detected_balls.is_some())
    });
    h.get_by_label("Plan path").click();
    wait_for(&mut h, 120, "a person followed over several frames", |a| {
        a.people.trails.values().any(|t| t.len() >= 4)
    });
    shown(&h, "people followed in");
    let walking = h
        .state()
        .people
        .people
        .iter()
        .any(|p| p.velocity_mps[0].hypot(p.velocity_mps[1]) > 0.3);
    assert!(walking, "someone walks: {:?}", h.state().people.people);
    wait_for(&mut h, 120, "planned again after the person moved", |a| {
        a.status.contains("someone moved")
    });
    h.get_by_label("Close source").click();
    h.step();
    assert!(h.state().people.people.is_empty(), "closing forgets them");
    std::fs::remove_dir_all(&dir).unwrap();
}
