//! Robot tracking on rendered frames: the two-colour marker found in the whole frame and placed on
//! the court with the camera, against the renderer's truth.

use ballboy::court::CourtPoint;
use ballboy::sim::closed_loop::{marker_area_px, scenario, MIN_MARKER_PX};
use ballboy::sim::render::render;
use ballboy::sim::scene::{RandomSceneOptions, Scene};
use ballboy::vision::tracker::{find_marker, MarkerConfig, RobotTracker};
use ballboy::world::wrap;
use ballboy::world::Pose;

/// Random scenes at 1280×720 with the robot anywhere in view, the first 25 whose marker covers at
/// least `MIN_MARKER_PX` pixels (the smaller ones are counted, not rendered): the marker is found
/// in every frame, position error median ≤ 5 cm, heading ≤ 5°.
#[test]
fn marker_pose_on_rendered_frames() {
    let mut pos = Vec::new();
    let mut head = Vec::new();
    let (mut eligible, mut found, mut small) = (0, 0, 0);
    for seed in 1..=300u64 {
        if eligible >= 25 {
            break;
        }
        let scene = Scene::random(
            seed,
            1280,
            720,
            RandomSceneOptions {
                robot: Some(true),
                ..RandomSceneOptions::default()
            },
        );
        let Some(r) = scene.robot else { continue };
        let area = marker_area_px(&scene.camera, r.point());
        if area < MIN_MARKER_PX {
            small += 1;
            continue;
        }
        let img = render(&scene);
        let det = find_marker(&img, None, Some(&scene.camera), &MarkerConfig::default());
        eligible += 1;
        let Some(pose) = det.and_then(|d| d.pose) else {
            println!("seed {seed}: marker of {area:.0} px not found");
            continue;
        };
        found += 1;
        let e = pose.point().distance(r.point());
        let h = wrap(pose.heading_rad - r.heading_rad).abs().to_degrees();
        println!(
            "seed {seed}: area {area:.0} px, error {:.1} cm, heading {h:.1}°",
            e * 100.0
        );
        pos.push(e);
        head.push(h);
    }
    pos.sort_by(f64::total_cmp);
    head.sort_by(f64::total_cmp);
    let (pm, hm) = (pos[pos.len() / 2], head[head.len() / 2]);
    println!(
        "found {found}/{eligible} ({small} scenes with smaller markers skipped); position median {:.1} cm, 90th {:.1} cm; heading median {hm:.1}°, 90th {:.1}°",
        pm * 100.0,
        pos[pos.len() * 9 / 10] * 100.0,
        head[head.len() * 9 / 10]
    );
    assert!(
        eligible >= 20,
        "only {eligible} scenes with a visible marker"
    );
    assert_eq!(found, eligible, "marker missed");
    assert!(pm <= 0.05, "position median {pm:.3} m");
    assert!(hm <= 5.0, "heading median {hm:.1}°");
}

/// The tracker follows frames where the robot moves, searching a window around its prediction,
/// and reacquires it from the whole frame after it was hidden.
#[test]
fn tracker_follows_and_reacquires() {
    let sc = scenario(2, 1280, 720, 2.0, 3.0).expect("scenario");
    let mut tracker = RobotTracker::new(sc.scene.camera);
    let dt = 1.0 / 30.0;
    let h = sc.start.heading_rad;
    for k in 0..9 {
        let d = 0.01 * f64::from(k);
        let mut s = sc.scene.clone();
        let truth = CourtPoint::new(sc.start.x_m + d * h.cos(), sc.start.y_m + d * h.sin());
        s.robot = Some(Pose::at(truth, h));
        let hidden = (4..7).contains(&k);
        let img = if hidden {
            image::RgbImage::new(1280, 720)
        } else {
            render(&s)
        };
        let est = tracker.track(&img, dt);
        if hidden {
            assert!(tracker.lost_for_s() > 0.0, "frame {k} is black");
        } else {
            let e = est.expect("tracked").point().distance(truth);
            assert!(e < 0.05, "frame {k}: error {e:.3} m");
            assert_eq!(tracker.lost_for_s(), 0.0, "frame {k}: seen");
        }
    }
}

/// A far marker seen at a glancing angle (the simulator's seed-17 start: 9.8 m from a camera
/// 2.9 m high, a 448 px lens) is followed frame after frame while the robot turns on the spot:
/// its cyan half, a strip two or three pixels thick, pales and turns bluer where the blur mixes
/// it with the magenta and the clay.
#[test]
fn tracker_holds_a_far_marker_through_a_turn() {
    let sc = scenario(17, 1280, 720, 2.0, 6.5).expect("scenario");
    let mut tracker = RobotTracker::new(sc.scene.camera);
    let dt = 1.0 / 30.0;
    let mut worst = 0.0f64;
    for k in 0..36 {
        // 10° a frame: a whole turn in 1.2 s, as fast as the robot turns.
        let h = wrap(sc.start.heading_rad + f64::from(k).to_radians() * 10.0);
        let mut s = sc.scene.clone();
        s.robot = Some(Pose::at(sc.start.point(), h));
        let est = tracker.track(&render(&s), dt);
        assert_eq!(
            tracker.lost_for_s(),
            0.0,
            "frame {k} (heading {h:.2} rad): marker lost"
        );
        let e = est.expect("tracked").point().distance(sc.start.point());
        worst = worst.max(e);
    }
    println!(
        "far marker through a turn: worst position error {:.1} cm",
        worst * 100.0
    );
    assert!(worst < 0.05, "worst position error {worst:.3} m");
}
