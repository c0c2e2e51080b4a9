//! The app as a daily tool (egui_kittest, headless): one test for each defect a new user met —
//! files without a dialog, fragile calibration clicks, a bad command-line path, a layout that
//! hid the essentials at 1280×720, stale status, controls that did not explain themselves, two
//! starts and stale paths, and input that lost the plot and the image.
#![cfg(feature = "gui")]

use ballboy::app::BallboyApp;
use egui_kittest::kittest::{NodeT, Queryable};
use egui_kittest::Harness;

mod ui_common;
use ui_common::{frame_truth, harness_at, shown, step_until, wait_for};

type H = Harness<'static, BallboyApp>;

fn calibrated(h: &mut H) {
    wait_for(h, 120, "demo calibrated", |a| {
        a.analysis.as_ref().is_some_and(|x| x.calibration.is_ok())
    });
    h.step();
}

fn press(
    h: &mut H,
    pos: egui::Pos2,
    button: egui::PointerButton,
    pressed: bool,
    mods: egui::Modifiers,
) {
    h.input_mut().events.push(egui::Event::PointerButton {
        pos,
        button,
        pressed,
        modifiers: mods,
    });
    h.step();
}

fn click(h: &mut H, pos: egui::Pos2) {
    h.input_mut().events.push(egui::Event::PointerMoved(pos));
    h.step();
    press(
        h,
        pos,
        egui::PointerButton::Primary,
        true,
        egui::Modifiers::NONE,
    );
    press(
        h,
        pos,
        egui::PointerButton::Primary,
        false,
        egui::Modifiers::NONE,
    );
}

fn drag(h: &mut H, from: egui::Pos2, to: egui::Pos2) {
    h.input_mut().events.push(egui::Event::PointerMoved(from));
    h.step();
    press(
        h,
        from,
        egui::PointerButton::Primary,
        true,
        egui::Modifiers::NONE,
    );
    for k in 1..=4 {
        let p = from + (to - from) * (k as f32 / 4.0);
        h.input_mut().events.push(egui::Event::PointerMoved(p));
        h.step();
    }
    press(
        h,
        to,
        egui::PointerButton::Primary,
        false,
        egui::Modifiers::NONE,
    );
}

/// Let the double-click time pass (0.3 s at 0.02 s a step).
fn settle(h: &mut H) {
    for _ in 0..25 {
        h.step();
    }
}

fn points(h: &H) -> Vec<[f64; 2]> {
    h.state()
        .manual
        .as_ref()
        .map_or_else(Vec::new, |m| m.points.iter().map(|p| p.pixel).collect())
}

/// Defect 1: Where no file dialog opens, Save…, Load… and Open image… show a path field (with the
/// recent files) and every outcome is a message.
#[test]
fn files_without_a_dialog_use_the_path_field() {
    let mut h = harness_at(egui::vec2(1280.0, 720.0), 0.05);
    h.state_mut().dialogs = false;
    calibrated(&mut h);
    h.get_by_label("Save…").click();
    h.step();
    h.step();
    shown(&h, "Save calibration to (JSON)");
    shown(&h, "no file dialog on this desktop");
    let path = std::env::temp_dir().join(format!("ballboy-daily-{}.json", std::process::id()));
    h.state_mut().path_prompt.as_mut().unwrap().text = path.display().to_string();
    h.step();
    h.get_by_label("Save").click();
    h.step();
    h.step();
    assert!(path.exists(), "saved: {}", h.state().status);
    assert!(h.state().path_prompt.is_none(), "the field closes");
    shown(&h, "calibration saved to");
    assert_eq!(
        h.state().settings.recent_files[0],
        path.display().to_string()
    );
    // Load offers the recent file at once.
    h.get_by_label("Load…").click();
    h.step();
    h.step();
    assert_eq!(
        h.state().path_prompt.as_ref().unwrap().text,
        path.display().to_string()
    );
    h.get_by_label("Load").click();
    h.step();
    h.step();
    shown(&h, "calibration loaded from");
    // A path that is not an image: the field stays, the message says why.
    h.get_by_label("Open image…").click();
    h.step();
    h.state_mut().path_prompt.as_mut().unwrap().text = "/no/such/court.png".into();
    h.step();
    h.get_by_label("Open").click();
    h.step();
    h.step();
    assert!(h.state().path_prompt.is_some());
    assert!(
        h.state().status.contains("/no/such/court.png"),
        "{}",
        h.state().status
    );
    h.get_by_label("Cancel").click();
    h.step();
    h.step();
    assert!(h.state().path_prompt.is_none());
    shown(&h, "Open: cancelled");
    std::fs::remove_file(&path).ok();
}

/// Defect 2: Calibration clicks cannot go wrong: a double-click adds nothing, a click outside the
/// image adds nothing (and says so), a small or large drag on a clicked point moves it and adds
/// nothing, Ctrl+Z / Ctrl+Shift+Z undo and redo; the diagram names the next keypoint.
#[test]
fn calibration_clicks_that_cannot_go_wrong() {
    let mut h = harness_at(egui::vec2(1560.0, 900.0), 0.02);
    h.step();
    h.get_by_label("Click to calibrate").click();
    h.step();
    h.step();
    shown(&h, "near baseline, left doubles corner");
    shown(&h, "Left and right as seen from the camera");
    let at = |h: &H, px: [f64; 2]| h.state().image_point_on_screen(px).unwrap();
    // A double-click: no point.
    let p = at(&h, [400.0, 500.0]);
    click(&mut h, p);
    click(&mut h, p);
    settle(&mut h);
    assert!(points(&h).is_empty(), "a double-click adds no point");
    // A click below the image (inside the view): no point, and a message.
    let below = at(&h, [800.0, 905.0]);
    assert!(
        h.state().image_area().contains(below),
        "the view extends below the image"
    );
    click(&mut h, below);
    settle(&mut h);
    assert!(
        points(&h).is_empty(),
        "a click outside the image adds no point"
    );
    shown(&h, "outside the image");
    // One click: one point, where it was clicked.
    click(&mut h, p);
    settle(&mut h);
    let pts = points(&h);
    assert_eq!(pts.len(), 1, "one click, one point");
    assert!(
        (pts[0][0] - 400.0).abs() < 2.0 && (pts[0][1] - 500.0).abs() < 2.0,
        "{pts:?}"
    );
    // A 2-point drag on it moves it, adds none.
    let q = at(&h, pts[0]);
    drag(&mut h, q, q + egui::vec2(2.0, 0.0));
    settle(&mut h);
    let moved = points(&h);
    assert_eq!(moved.len(), 1, "a small drag adds no point");
    assert!(moved[0][0] > pts[0][0], "and moves it: {moved:?}");
    // A long drag moves it (never pans: the image stays where it was drawn).
    let before = at(&h, [0.0, 0.0]);
    let q = at(&h, moved[0]);
    drag(&mut h, q, q + egui::vec2(60.0, 30.0));
    settle(&mut h);
    let far = points(&h);
    assert_eq!(far.len(), 1);
    assert!(far[0][0] > moved[0][0] + 40.0, "dragged: {far:?}");
    assert_eq!(at(&h, [0.0, 0.0]), before, "dragging a point does not pan");
    // Ctrl+Z takes the drag back, Ctrl+Shift+Z gives it again.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.step();
    h.step();
    assert_eq!(points(&h)[0], moved[0], "undone");
    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Z,
    );
    h.step();
    h.step();
    assert_eq!(points(&h)[0], far[0], "redone");
    // Shift + drag pans in this mode.
    let p0 = at(&h, [0.0, 0.0]);
    let from = at(&h, [1200.0, 300.0]);
    h.input_mut().events.push(egui::Event::PointerMoved(from));
    h.step();
    let shift = egui::Modifiers::SHIFT;
    h.input_mut()
        .events
        .push(egui::Event::ModifiersChanged(shift));
    press(&mut h, from, egui::PointerButton::Primary, true, shift);
    for k in 1..=4 {
        h.input_mut().events.push(egui::Event::PointerMoved(
            from + egui::vec2(-10.0 * k as f32, 0.0),
        ));
        h.step();
    }
    press(
        &mut h,
        from + egui::vec2(-40.0, 0.0),
        egui::PointerButton::Primary,
        false,
        shift,
    );
    h.input_mut()
        .events
        .push(egui::Event::ModifiersChanged(egui::Modifiers::NONE));
    settle(&mut h);
    assert!(at(&h, [0.0, 0.0]).x < p0.x - 20.0, "Shift + drag pans");
    assert_eq!(points(&h).len(), 1, "and adds no point");
}

/// Defect 3: A bad path on the command line opens the app on the demo court with the error in view.
#[test]
fn a_bad_path_opens_the_demo_with_the_error() {
    let (frame, error) = ballboy::app::startup(Some(std::path::Path::new("/etc/hostname")));
    assert!(frame.is_none());
    let error = error.expect("an error");
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 720.0))
        .build_eframe(move |cc| {
            let mut a = BallboyApp::new(cc, frame);
            a.show_startup_error(&error);
            a
        });
    h.step();
    h.step();
    assert!(h
        .state()
        .frame
        .as_ref()
        .is_some_and(|f| f.name.contains("demo")));
    shown(&h, "Could not open the image");
    shown(&h, "/etc/hostname");
    h.get_by_label("dismiss").click();
    h.step();
    h.step();
    assert!(h
        .query_by_label_contains("Could not open the image")
        .is_none());
    let (_, missing) = ballboy::app::startup(Some(std::path::Path::new("/no/such.png")));
    assert!(missing.unwrap().contains("/no/such.png"));
}

/// Defect 4: At 1280×720 and 1920×1080 the essentials and the plot are in the window without
/// scrolling, the status never overlaps the frame time, opening a section does not widen the
/// side panel, and the image fills its area.
#[test]
fn layout_fits_a_laptop() {
    for size in [egui::vec2(1280.0, 720.0), egui::vec2(1920.0, 1080.0)] {
        let mut h = harness_at(size, 0.05);
        calibrated(&mut h);
        let window = egui::Rect::from_min_size(egui::Pos2::ZERO, size);
        for label in [
            "Open image…",
            "Click to calibrate",
            "Open source",
            "Grab still",
            "Plan path",
            "Start retrieval",
            "STOP",
            "Fit",
        ] {
            let r = h.get_by_label(label).rect();
            assert!(window.contains_rect(r), "{label} at {r:?} in {size:?}");
        }
        let plot = h.get_by_label_contains("GA cost per generation").rect();
        assert!(
            window.contains_rect(plot),
            "the plot's title at {plot:?} in {size:?}"
        );
        // The bottom bar's message (the vision worker's line in the status area says it too).
        let status = h
            .query_all_by_label_contains("calibrated in")
            .map(|n| n.rect())
            .max_by(|a, b| a.min.y.total_cmp(&b.min.y))
            .unwrap();
        let times = h.get_by_label_contains("ms/frame").rect();
        assert!(!status.intersects(times), "{status:?} overlaps {times:?}");
        // The image takes its area's width or height.
        let area = h.state().image_area();
        let a = h.state().image_point_on_screen([-0.5, -0.5]).unwrap();
        let b = h.state().image_point_on_screen([1599.5, 899.5]).unwrap();
        let fills = (b.x - a.x) / area.width() > 0.99 || (b.y - a.y) / area.height() > 0.99;
        assert!(fills, "image {a:?}–{b:?} in {area:?}");
        // Opening every section keeps the panels' widths.
        let map_x = h.get_by_label_contains("Court map").rect().min.x;
        for s in [
            "Planner settings",
            "Overlays",
            "EV3 connection",
            "Vision parameters",
            "PID follower",
        ] {
            h.get_by_label(s).click_accesskit();
            h.step();
        }
        h.step();
        let after = h.get_by_label_contains("Court map").rect().min.x;
        assert!(
            (after - map_x).abs() < 0.5,
            "the map moved from {map_x} to {after}"
        );
    }
}

/// Defect 5: Status that is true: STOP says what it stopped or that nothing ran; a source that sent
/// no frame before it failed offers Open source again and no Grab still.
#[test]
fn status_is_true() {
    let mut h = harness_at(egui::vec2(1280.0, 720.0), 0.05);
    h.step();
    h.get_by_label("STOP").click();
    h.step();
    shown(&h, "STOP: nothing was running");
    h.state_mut().settings.pace_ms = 20;
    h.get_by_label("Plan path").click();
    h.step();
    h.step();
    h.get_by_label("STOP").click();
    h.step();
    assert!(
        h.state().status.starts_with("STOP: stopped the planner"),
        "{}",
        h.state().status
    );
    // A folder whose only frame does not decode.
    let dir = std::env::temp_dir().join(format!("ballboy-daily-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("0001.jpg"), b"not a jpeg").unwrap();
    h.state_mut().settings.source_spec = dir.display().to_string();
    h.step();
    h.get_by_label("Open source").click();
    h.step();
    wait_for(&mut h, 20, "the source gave up", |a| {
        a.status.contains("live source stopped")
    });
    h.step();
    h.step();
    assert!(
        h.query_by_label("Close source").is_none(),
        "no source to close"
    );
    assert!(
        h.get_by_label("Grab still").accesskit_node().is_disabled(),
        "nothing to grab"
    );
    assert!(!h.get_by_label("Open source").accesskit_node().is_disabled());
    std::fs::remove_dir_all(&dir).ok();
}

/// Defect 6: Every control explains itself: tooltips (with units and the paper's values), the map's
/// legend, the plot's title, F1 for the shortcuts.
#[test]
fn controls_explain_themselves() {
    let mut h = harness_at(egui::vec2(1560.0, 900.0), 0.05);
    h.step();
    for (control, tip) in [
        ("Plan path", "the paper's GA"),
        ("Start retrieval", "grab it and bring it back"),
        ("Grab still", "no frame from a live source yet"),
    ] {
        h.get_by_label(control).hover();
        for _ in 0..15 {
            h.step();
        }
        shown(&h, tip);
    }
    h.get_by_label("Planner settings").click_accesskit();
    h.step();
    h.step();
    h.query_all_by_label_contains("keep-out m")
        .next()
        .unwrap()
        .hover();
    for _ in 0..15 {
        h.step();
    }
    shown(&h, "paper: 2 m");
    for entry in [
        "camera",
        "robot start",
        "ball",
        "keep-out disc",
        "optimum (dashed)",
    ] {
        shown(&h, entry);
    }
    shown(&h, "GA cost per generation");
    h.key_press(egui::Key::F1);
    h.step();
    h.step();
    shown(&h, "Keyboard and mouse");
    shown(&h, "undo the last click");
}

/// Defect 7: The plan starts where the robot is; a retrieval clears the old paths; the time factor
/// shown is the one measured.
#[test]
fn one_start_and_no_stale_paths() {
    let mut h = harness_at(egui::vec2(1560.0, 900.0), 0.05);
    h.state_mut().settings.pace_ms = 0;
    calibrated(&mut h);
    let robot = frame_truth(&h).robot.expect("the demo's robot").position_m;
    let (start, _) = h.state().plan_start();
    assert!((start.x - robot[0]).abs() < 1e-9 && (start.y - robot[1]).abs() < 1e-9);
    shown(&h, &format!("from ({:.1}, {:.1}) m", robot[0], robot[1]));
    h.get_by_label("Plan path").click();
    wait_for(&mut h, 60, "plan", |a| a.plan.plan.is_some());
    let p = h.state().plan.plan.clone().unwrap();
    assert!(
        p.path_m[0].distance(start) < 1e-6,
        "the plan starts at the robot"
    );
    h.get_by_label("Start retrieval").click();
    h.step();
    h.step();
    assert!(
        h.state().plan.plan.is_none() && h.state().plan.history.is_empty(),
        "old GA path cleared"
    );
    let ok = step_until(&mut h, 30, |a| {
        a.time_factor.is_some() && a.robot_status.contains("× real time")
    });
    assert!(ok, "{}", h.state().robot_status);
    let f = h.state().time_factor.unwrap();
    // Never faster than the pace it is said to run at (it ran at 3× while saying 2×). How much
    // slower depends on the machine's load (a busy CI machine measured 0.24× in its first
    // simulated 0.1 s, the tracker's first whole-frame search): only that it runs is asserted.
    assert!(
        f > 0.0 && f < ballboy::app::SIM_SPEED + 0.25,
        "measured {f}× real time: {}",
        h.state().robot_status
    );
    assert!(h
        .state()
        .status
        .contains(&format!("paced at {}× real time", ballboy::app::SIM_SPEED)));
    h.get_by_label("STOP").click();
    wait_for(&mut h, 20, "stopped", |a| a.motors_after_stop.is_some());
}

/// Defect 8: The wheel over the plot leaves it alone; the wheel over the image cannot zoom it out of
/// view, and Fit brings it back whole.
#[test]
fn wheel_and_fit() {
    let mut h = harness_at(egui::vec2(1280.0, 720.0), 0.05);
    h.state_mut().settings.pace_ms = 0;
    calibrated(&mut h);
    h.get_by_label("Plan path").click();
    wait_for(&mut h, 60, "plan", |a| a.plan.plan.is_some());
    h.step();
    let plot = h.get_by_label_contains("GA cost per generation").rect();
    let inside = plot.center_bottom() + egui::vec2(0.0, 60.0);
    let before = h.state().image_point_on_screen([0.0, 0.0]);
    for _ in 0..10 {
        h.input_mut().events.push(egui::Event::PointerMoved(inside));
        h.input_mut().events.push(egui::Event::MouseWheel {
            unit: egui::MouseWheelUnit::Point,
            delta: egui::vec2(0.0, -200.0),
            modifiers: egui::Modifiers::NONE,
            phase: egui::TouchPhase::Move,
            source: egui::MouseWheelSource::Wheel,
        });
        h.step();
    }
    assert_eq!(
        h.state().image_point_on_screen([0.0, 0.0]),
        before,
        "the plot's wheel is not the image's"
    );
    // Zoom far out and in over the image: some of it stays in the view.
    let area = h.state().image_area();
    for dy in [-3000.0, 6000.0] {
        for _ in 0..10 {
            h.input_mut().events.push(egui::Event::PointerMoved(
                area.left_top() + egui::vec2(5.0, 5.0),
            ));
            h.input_mut().events.push(egui::Event::MouseWheel {
                unit: egui::MouseWheelUnit::Point,
                delta: egui::vec2(0.0, dy),
                modifiers: egui::Modifiers::NONE,
                phase: egui::TouchPhase::Move,
                source: egui::MouseWheelSource::Wheel,
            });
            h.step();
        }
        let a = h.state().image_point_on_screen([-0.5, -0.5]).unwrap();
        let b = h.state().image_point_on_screen([1599.5, 899.5]).unwrap();
        let shown_part = egui::Rect::from_min_max(a, b).intersect(area);
        assert!(
            shown_part.width() >= 30.0 && shown_part.height() >= 30.0,
            "the image left the view: {a:?}–{b:?} in {area:?}"
        );
    }
    h.get_by_label("Fit").click();
    h.step();
    h.step();
    let a = h.state().image_point_on_screen([-0.5, -0.5]).unwrap();
    assert!(
        (a - area.min).length() < 1.0,
        "fitted: {a:?} vs {:?}",
        area.min
    );
}
