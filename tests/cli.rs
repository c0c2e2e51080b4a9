//! The command line: outputs, and one-line errors with exit code 2 on bad input.

use std::process::Command;

fn ballboy(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_ballboy"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// `render` writes an image and a truth JSON that describes it.
#[test]
fn render_writes_image_and_truth() {
    let (img, truth) = (tmp("s.png"), tmp("s.json"));
    let (code, _, err) = ballboy(&[
        "render",
        "--seed",
        "4",
        "--width",
        "320",
        "--height",
        "180",
        "--surface",
        "clay",
        "--out",
        img.to_str().unwrap(),
        "--truth",
        truth.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let im = image::open(&img).unwrap();
    assert_eq!((im.width(), im.height()), (320, 180));
    let t: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&truth).unwrap()).unwrap();
    assert_eq!(t["surface"], "clay");
    assert_eq!(t["image_from_court"].as_array().unwrap().len(), 3);
    assert!(
        t["paper"]["d_px"].as_f64().is_some() || t["camera"]["roll_deg"].as_f64().unwrap() != 0.0
    );
}

/// Bad render arguments: one line on stderr, exit 2.
#[test]
fn render_bad_input_exits_2() {
    for args in [
        vec!["render", "--surface", "lava", "--out", "/tmp/x.png"],
        vec!["render", "--width", "10", "--out", "/tmp/x.png"],
        vec!["render", "--seed", "abc", "--out", "/tmp/x.png"],
        vec![
            "render",
            "--width",
            "64",
            "--height",
            "64",
            "--out",
            "/nonexistent-dir/x.png",
        ],
        vec!["render", "--camera", "1,2", "--out", "/tmp/x.png"],
    ] {
        let (code, _, err) = ballboy(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert_eq!(
            err.trim().lines().count(),
            1,
            "{args:?}: one line, got {err:?}"
        );
    }
}

/// `plan --json` on the paper's scene gives the documented fields.
#[test]
fn plan_json_paper_scene() {
    let (code, out, err) = ballboy(&[
        "plan",
        "--start",
        "0,7",
        "--ball",
        "10.38,1.85",
        "--player",
        "7.64,1.98",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in [
        "path_m",
        "length_m",
        "optimal_length_m",
        "ratio",
        "min_clearance_m",
        "generations",
        "elapsed_ms",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert!((v["optimal_length_m"].as_f64().unwrap() - 11.80).abs() < 0.01);
    assert!(v["min_clearance_m"].as_f64().unwrap() >= 2.0 - 1e-6);
    assert_eq!(v["generations"], 200);
}

/// Bad plan input: outside the area, start in a keep-out, malformed number, unknown mode.
#[test]
fn plan_bad_input_exits_2() {
    for args in [
        vec!["plan", "--start", "0,7", "--ball", "40,1"],
        vec![
            "plan",
            "--start",
            "7.5,2",
            "--ball",
            "1,1",
            "--player",
            "7.64,1.98",
        ],
        vec!["plan", "--start", "0,7", "--ball", "1,x"],
        vec!["plan", "--start", "0,7", "--ball", "1,1", "--mode", "fast"],
        vec!["plan", "--start", "0,7", "--ball", "1,1", "--ball", "2,2"],
    ] {
        let (code, _, err) = ballboy(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert_eq!(
            err.trim().lines().count(),
            1,
            "{args:?}: one line, got {err:?}"
        );
    }
}

/// Several balls with a drop point: a tour visiting every ball.
#[test]
fn plan_tour_json() {
    let (code, out, err) = ballboy(&[
        "plan", "--start", "0,7", "--ball", "10,1", "--ball", "-5,2", "--ball", "4,-3", "--drop",
        "0,7", "--player", "7,0", "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let mut order: Vec<u64> = v["order"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap())
        .collect();
    order.sort_unstable();
    assert_eq!(order, vec![0, 1, 2]);
    assert!(v["ratio"].as_f64().unwrap() < 1.05);
}

/// An unreadable image for the app where no window can open (no display here): one line that
/// names both, exit 2. (With a display the app opens on the demo court with the error shown:
/// tests/ui_daily.rs.)
#[test]
fn app_bad_image_without_a_display_exits_2() {
    let bad = tmp("corrupt.png");
    std::fs::write(&bad, b"not a png").unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ballboy"))
        .arg(&bad)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err:?}");
    #[cfg(feature = "gui")]
    assert!(
        err.contains("cannot open the window") && err.contains("corrupt.png"),
        "{err}"
    );
}

/// Render scene `seed` at 1280×720 with its truth file.
fn render_1280(seed: u32, img: &std::path::Path, truth: &std::path::Path) {
    let seed = seed.to_string();
    let (code, _, err) = ballboy(&[
        "render",
        "--seed",
        &seed,
        "--width",
        "1280",
        "--height",
        "720",
        "--out",
        img.to_str().unwrap(),
        "--truth",
        truth.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
}

/// `analyze --json` on a rendered scene: calibration fields, lines with families, an overlay.
#[test]
fn analyze_json_and_overlay() {
    let (img, truth, ov) = (tmp("a.png"), tmp("a.json"), tmp("a_overlay.png"));
    render_1280(5, &img, &truth);
    let (code, out, err) = ballboy(&[
        "analyze",
        img.to_str().unwrap(),
        "--json",
        "--overlay",
        ov.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in [
        "image",
        "lines",
        "vanishing_points_px",
        "paper",
        "calibration",
        "ball",
        "balls",
        "player",
        "players",
        "timings_ms",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    let c = &v["calibration"];
    for k in [
        "image_from_court",
        "focal_px",
        "principal_px",
        "distortion_k1",
        "position_m",
        "pan_deg",
        "tilt_deg",
        "roll_deg",
        "reprojection_rms_px",
        "lines_used",
    ] {
        assert!(c.get(k).is_some(), "calibration missing {k}");
    }
    let t: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&truth).unwrap()).unwrap();
    for k in 0..3 {
        let e =
            c["position_m"][k].as_f64().unwrap() - t["camera"]["position_m"][k].as_f64().unwrap();
        assert!(e.abs() < 0.1, "camera position axis {k} off by {e}");
    }
    assert!(
        v["lines"]
            .as_array()
            .unwrap()
            .iter()
            .any(|l| l["court_line"] == "near_baseline"),
        "baseline named"
    );
    assert!(image::open(&ov).is_ok(), "overlay written");
    // map: the near right doubles corner lands where the truth camera puts it.
    let analysis = tmp("a_analysis.json");
    std::fs::write(&analysis, &out).unwrap();
    let (code, out, err) = ballboy(&[
        "map",
        "--calibration",
        analysis.to_str().unwrap(),
        "--to-image",
        "11.885,5.485",
    ]);
    assert_eq!(code, 0, "{err}");
    let m: serde_json::Value = serde_json::from_str(&out).unwrap();
    let kp = t["keypoints"]
        .as_array()
        .unwrap()
        .iter()
        .find(|k| k["name"] == "near_baseline_right_doubles");
    if let Some(kp) = kp {
        let du = m["to_image"][0]["pixel"][0].as_f64().unwrap() - kp["pixel"][0].as_f64().unwrap();
        let dv = m["to_image"][0]["pixel"][1].as_f64().unwrap() - kp["pixel"][1].as_f64().unwrap();
        assert!(du.hypot(dv) < 3.0, "map off by {du},{dv}");
    }
}

/// `analyze`: a corrupt image exits 2; an image with no court exits 3 with the reason.
/// A rendered scene with a player: `analyze --json` places the player's feet on the court.
#[test]
fn analyze_reports_the_player() {
    let (img, truth) = (tmp("p.png"), tmp("p.json"));
    render_1280(3, &img, &truth);
    let (code, out, err) = ballboy(&["analyze", img.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let t: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&truth).unwrap()).unwrap();
    let want = &t["players"][0]["feet_court_m"];
    let got = &v["player"]["feet_court_m"];
    let e = (got[0].as_f64().unwrap() - want[0].as_f64().unwrap())
        .hypot(got[1].as_f64().unwrap() - want[1].as_f64().unwrap());
    assert!(e < 0.5, "player feet {got} vs truth {want}");
    for k in ["bbox_px", "feet_px", "score"] {
        assert!(v["player"].get(k).is_some(), "player missing {k}");
    }
    assert!(v["timings_ms"]["players"].as_f64().is_some());
}

#[test]
fn analyze_exit_codes() {
    let bad = tmp("bad.jpg");
    std::fs::write(&bad, b"\xff\xd8 nope").unwrap();
    let (code, _, err) = ballboy(&["analyze", bad.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.trim().lines().count(), 1);
    let blank = tmp("blank.png");
    image::RgbImage::from_pixel(320, 200, image::Rgb([40, 90, 160]))
        .save(&blank)
        .unwrap();
    let (code, _, err) = ballboy(&["analyze", blank.to_str().unwrap()]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("need 4"), "{err}");
    assert_eq!(err.trim().lines().count(), 1);
}

/// `simulate --json` prints the report; bad faults, sizes and serial paths exit 2 in one line.
#[test]
fn simulate_json_and_bad_input() {
    let (code, out, err) = ballboy(&["simulate", "--seed", "2", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    for key in [
        "reached",
        "pickup_error_m",
        "returned",
        "min_clearance_m",
        "duration_s",
        "frames",
        "commands_sent",
        "stops",
    ] {
        assert!(v.get(key).is_some(), "{key} in {out}");
    }
    assert_eq!(v["reached"], true);
    assert_eq!(v["returned"], true);
    for args in [
        &["simulate", "--faults", "meteor"][..],
        &["simulate", "--width", "10"][..],
        &["simulate", "--port", "/dev/ev3-not-here"][..],
        &["simulate", "--scene", "/no/such.json"][..],
        &["simulate", "--source", "webcam:9"][..],
    ] {
        let (code, _, err) = ballboy(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
    }
    let (_, _, err) = ballboy(&["simulate", "--port", "/dev/ev3-not-here"]);
    assert!(
        err.contains("no serial device at /dev/ev3-not-here"),
        "{err}"
    );
}

/// `track` on a folder of rendered frames: one JSON line per frame with the people followed and
/// the robot, then the summary; the camera turns by 0.6° before the third frame and is followed
/// (unless `--fixed-camera`); a source that does not exist is exit 2 with one line.
#[test]
fn track_follows_people_on_a_folder() {
    let dir = tmp("track-frames");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut scene = ballboy::sim::Scene::random(
        3,
        1280,
        720,
        ballboy::sim::RandomSceneOptions {
            net_and_player: Some(true),
            robot: Some(true),
            ..Default::default()
        },
    );
    for k in 0..4 {
        scene.players[0].feet_m.y -= 0.08;
        if k == 2 {
            scene.camera.pan_deg += 0.6;
        }
        ballboy::sim::render(&scene)
            .save(dir.join(format!("{k:04}.png")))
            .unwrap();
    }
    let (code, out, err) = ballboy(&["track", "--source", dir.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).expect("JSON lines"))
        .collect();
    assert_eq!(lines.len(), 5, "four frames and the summary");
    assert_eq!(lines[0]["file"], "0000.png");
    assert_eq!(lines[4]["frames"], 4);
    let truth = scene.players[0].feet_m;
    let last = lines[3]["players"].as_array().expect("players");
    assert!(
        last.iter().any(|p| {
            let g = &p["feet_court_m"];
            let (x, y) = (g[0].as_f64().unwrap(), g[1].as_f64().unwrap());
            (x - truth.x).hypot(y - truth.y) < 0.5 && p["id"].as_u64().is_some()
        }),
        "the player is followed: {last:?}"
    );
    // The robot stands still: its marker placed on every frame, where it stands.
    let robot = scene.robot.expect("a robot in the scene");
    for l in &lines[..4] {
        let g = &l["robot"]["court_m"];
        let (x, y) = (g[0].as_f64().expect("robot"), g[1].as_f64().unwrap());
        assert!(
            (x - robot.x_m).hypot(y - robot.y_m) < 0.15,
            "robot at ({x:.2}, {y:.2}), truth ({:.2}, {:.2})",
            robot.x_m,
            robot.y_m
        );
    }
    let views: Vec<&str> = lines[..4]
        .iter()
        .map(|l| l["camera"].as_str().unwrap())
        .collect();
    assert_eq!(views, ["still", "still", "moved", "still"]);
    let (code, out, err) = ballboy(&[
        "track",
        "--source",
        dir.to_str().unwrap(),
        "--json",
        "--fixed-camera",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(!out.contains("moved"), "{out}");
    let (code, _, err) = ballboy(&["track", "--source", "/no/such/frames/"]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
}

/// Negative numbers wherever a coordinate or a number is expected (half of all court points have
/// one), and ranges said in words.
#[test]
fn negative_numbers_and_ranges() {
    let dir = tmp("negatives");
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("scene.png");
    let truth = dir.join("scene.json");
    let (code, _, err) = ballboy(&[
        "render",
        "--seed",
        "5",
        "--out",
        png.to_str().unwrap(),
        "--truth",
        truth.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = ballboy(&["analyze", png.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let cal = dir.join("analysis.json");
    std::fs::write(&cal, out).unwrap();
    let (code, out, err) = ballboy(&[
        "map",
        "--calibration",
        cal.to_str().unwrap(),
        "--to-image",
        "-5,2",
        "3,-4",
        "--to-court",
        "640,500",
    ]);
    assert_eq!(code, 0, "{err}");
    let m: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(m["to_image"][0]["court_m"][0], -5.0);
    assert_eq!(m["to_image"][1]["court_m"][1], -4.0);
    assert_eq!(m["to_court"].as_array().map(Vec::len), Some(1));
    let (code, out, err) = ballboy(&[
        "plan", "--start", "-1,7", "--ball", "-10,1", "--player", "-5,2", "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let p: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(p["path_m"][0][0], -1.0);
    let (code, _, err) = ballboy(&["plan", "--start", "0,7", "--ball", "10,1", "--radius", "-1"]);
    assert_eq!(code, 2);
    assert!(err.contains("between 0 and 10 m, got -1"), "{err}");
    let (code, _, err) = ballboy(&["simulate", "--seed", "-1"]);
    assert_eq!(code, 2);
    assert!(err.contains("must be 0 or more, got -1"), "{err}");
}
