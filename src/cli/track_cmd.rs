//! `ballboy track --source SPEC`: follow every person on a source's frames with a calibrated,
//! still camera, every ball with its state (on the ground, held, flying) and the robot's marker,
//! as the live loop does; one JSON line per frame, a summary line at the end, overlays on
//! request.

use super::overlay::{circle, draw_court_model, line, rect, text};
use super::{CliError, EXIT_BAD_INPUT};
use crate::calibration::file::calibration_from_json;
use crate::calibration::follow::{CameraFollower, Follow};
use crate::calibration::{analyze, CalibrationOptions};
use crate::camera::Camera;
use crate::court::Court;
use crate::source::{open, SourceError, SourceSpec};
use crate::vision::ball::{ball_states_in, detect_balls, Ball, BallOptions, BallState};
use crate::vision::hog::LinearSvm;
use crate::vision::player_tracker::{PlayerTracker, TrackedPerson, TrackerConfig};
use crate::vision::tracker::RobotTracker;
use crate::world::Pose;
use clap::Args;
use image::RgbImage;
use serde_json::json;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Exit code when no court is found on the first frame.
const EXIT_NO_COURT: u8 = 3;

/// Arguments of `ballboy track`.
#[derive(Debug, Args)]
pub struct TrackArgs {
    /// The frames: a folder (`frames/`, `frames/@15` to pace them), an http:// MJPEG stream, or
    /// webcam:N.
    #[arg(long)]
    pub source: String,
    /// A calibration saved by `analyze --json` or the app (else the first frame is calibrated).
    #[arg(long)]
    pub calibration: Option<PathBuf>,
    /// One JSON object per frame, then a summary.
    #[arg(long)]
    pub json: bool,
    /// Write each frame with the people, their ids and trails to this folder as PNG.
    #[arg(long)]
    pub overlay: Option<PathBuf>,
    /// Stop after this many frames (0: all).
    #[arg(long, default_value_t = 0)]
    pub max_frames: u64,
    /// The camera does not move: do not check it against each frame's court lines (by default
    /// a camera that turns or zooms is followed).
    #[arg(long)]
    pub fixed_camera: bool,
    /// Frames per second of the source, for the filters' time step (a folder has no clock).
    #[arg(long, default_value_t = 15.0)]
    pub fps: f64,
}

/// Run `ballboy track`.
pub fn run(a: &TrackArgs) -> Result<(), CliError> {
    if !(a.fps.is_finite() && a.fps > 0.0 && a.fps <= 1000.0) {
        return Err(CliError::bad_input(format!(
            "--fps must be between 0 and 1000, got {}",
            a.fps
        )));
    }
    let spec = SourceSpec::parse(&a.source).map_err(|e| CliError::bad_input(e.to_string()))?;
    let mut source = open(&spec).map_err(|e| CliError::bad_input(e.to_string()))?;
    if let Some(dir) = &a.overlay {
        std::fs::create_dir_all(dir)
            .map_err(|e| CliError::bad_input(format!("cannot create {}: {e}", dir.display())))?;
    }
    let svm = LinearSvm::default_people();
    let mut camera: Option<Camera> = match &a.calibration {
        Some(p) => Some(read_calibration(p)?),
        None => None,
    };
    let mut tracker: Option<PlayerTracker> = None;
    let mut robot: Option<RobotTracker> = None;
    // The camera is followed as it turns and zooms (broadcast cameras do).
    let mut court = Court::default();
    let mut follower: Option<CameraFollower> = None;
    let mut trails: BTreeMap<u32, Vec<[f64; 2]>> = BTreeMap::new();
    let (mut times, mut n) = (Vec::new(), 0u64);
    let stdout = std::io::stdout();
    loop {
        if a.max_frames > 0 && n >= a.max_frames {
            break;
        }
        let t_decode = Instant::now();
        let frame = match source.next_frame() {
            Ok(f) => f,
            Err(SourceError::End) => break,
            Err(e) if n == 0 => return Err(CliError::bad_input(e.to_string())),
            Err(e) => {
                eprintln!("the source stopped: {e}");
                break;
            }
        };
        let decode_ms = t_decode.elapsed().as_secs_f64() * 1e3;
        let cam = match camera {
            Some(c) => c,
            None => {
                let cal = analyze(&frame, &CalibrationOptions::default())
                    .calibration
                    .map_err(|e| CliError {
                        code: EXIT_NO_COURT,
                        message: format!("no court found on the first frame: {e}"),
                    })?;
                court.baseline_width_m = cal.baseline_width_m;
                camera = Some(cal.camera);
                cal.camera
            }
        };
        let t0 = Instant::now();
        if n == 0 && !a.fixed_camera {
            follower = CameraFollower::new(&frame, cam, court, CalibrationOptions::default());
        }
        // The first frame is the follower's reference: it is checked from the next one.
        let follower_now = follower.as_mut().filter(|_| n > 0);
        let view = follow_camera(follower_now, &frame, &mut camera, tracker.as_mut());
        let cam = camera.unwrap_or(cam);
        let tr = tracker.get_or_insert_with(|| PlayerTracker::new(cam, TrackerConfig::default()));
        let rt = robot.get_or_insert_with(|| RobotTracker::new(cam));
        rt.camera = cam;
        // The balls and the robot beside the people, on the cores' pool (each side keeps a core
        // busy where the other waits on its last piece), the balls and the robot each a side of
        // their own (one after the other they made the people wait: Rome 31.8 against 29.8 ms).
        let (people, (balls, pose)) = rayon::join(
            || tr.step(&frame, 1.0 / a.fps, &svm),
            || {
                rayon::join(
                    || detect_balls(&frame, Some(&cam), &BallOptions::default()),
                    || rt.track(&frame, 1.0 / a.fps),
                )
            },
        );
        // The robot as the live loop sees it: while its marker is in view (a pose the filter
        // only predicts is not a sighting).
        let pose = pose.filter(|_| rt.lost_for_s() == 0.0);
        let boxes: Vec<[f64; 4]> = people.iter().map(|p| p.bbox_px).collect();
        let states = ball_states_in(&frame, &cam, &balls, &boxes);
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        times.push(ms);
        for p in &people {
            trails.entry(p.id).or_default().push(p.feet_px);
        }
        let name = source.frame_name().unwrap_or_else(|| format!("{n:06}"));
        if a.json {
            let mut line = frame_json(&people, (&balls, &states), pose.map(|p| robot_json(&p, rt)));
            for (key, value) in [
                ("frame", json!(n)),
                ("file", json!(name)),
                ("ms", json!(ms)),
                ("decode_ms", json!(decode_ms)),
                ("camera", json!(view)),
                ("crops", json!(tr.crops_searched())),
            ] {
                line[key] = value;
            }
            let _ = writeln!(stdout.lock(), "{line}");
        } else {
            eprint!("\rframe {n}: {} people, {ms:.0} ms   ", people.len());
        }
        if let Some(dir) = &a.overlay {
            let marks: Vec<(Ball, BallState)> = balls.iter().copied().zip(states).collect();
            let seen = (&people[..], &marks[..], pose);
            write_overlay(dir, &name, frame, &cam, seen, &trails)?;
        }
        n += 1;
    }
    if !a.json {
        eprintln!();
    }
    if n == 0 {
        return Err(CliError::bad_input("the source gave no frame"));
    }
    print_summary(&times, trails.len(), a.json);
    Ok(())
}

/// The summary after the last of the frames timed `times` (at least one): how many, the
/// processing time's median and 95th percentile, and how many people were followed.
fn print_summary(times: &[f64], tracks: usize, as_json: bool) {
    let mut sorted = times.to_vec();
    sorted.sort_by(f64::total_cmp);
    let pick =
        |q: f64| sorted[((q * (sorted.len() - 1) as f64).round() as usize).min(sorted.len() - 1)];
    let n = times.len();
    if as_json {
        let summary =
            json!({"frames": n, "median_ms": pick(0.5), "p95_ms": pick(0.95), "tracks": tracks});
        println!("{summary}");
    } else {
        println!(
            "{n} frames, {tracks} people followed, {:.1} ms median, {:.1} ms 95th percentile",
            pick(0.5),
            pick(0.95)
        );
    }
}

/// Check the camera against the frame and follow it when it moved: the tracker and `camera`
/// take the new one. What was found, for the JSON line.
fn follow_camera(
    follower: Option<&mut CameraFollower>,
    frame: &RgbImage,
    camera: &mut Option<Camera>,
    tracker: Option<&mut PlayerTracker>,
) -> &'static str {
    match follower.map_or(Follow::Still, |f| f.update(frame)) {
        Follow::Moved(c) => {
            *camera = Some(c);
            if let Some(tr) = tracker {
                tr.set_camera(c);
            }
            "moved"
        }
        Follow::Lost => "lost",
        Follow::Still => "still",
    }
}

fn person_json(p: &TrackedPerson) -> serde_json::Value {
    json!({
        "id": p.id, "feet_px": p.feet_px, "feet_court_m": p.feet_court_m,
        "bbox_px": p.bbox_px, "velocity_mps": p.velocity_mps, "sigma_m": p.sigma_m,
    })
}

/// What one frame shows: the people followed, the balls with their states, the robot.
fn frame_json(
    people: &[TrackedPerson],
    (balls, states): (&[Ball], &[BallState]),
    robot: Option<serde_json::Value>,
) -> serde_json::Value {
    let players: Vec<_> = people.iter().map(person_json).collect();
    let balls: Vec<_> = balls
        .iter()
        .zip(states)
        .map(|(b, s)| json!({"pixel": b.pixel, "court_m": b.court_m, "state": s}))
        .collect();
    json!({"players": players, "balls": balls, "robot": robot})
}

/// The robot's pose on the court, its marker's pixel and the filter's 1 σ.
fn robot_json(p: &Pose, rt: &RobotTracker) -> serde_json::Value {
    let pixel = rt.last_detection.map(|d| {
        [
            0.5 * (d.front_px.u + d.rear_px.u),
            0.5 * (d.front_px.v + d.rear_px.v),
        ]
    });
    let sigma = rt
        .filter()
        .map(crate::vision::tracker::PoseFilter::position_sigma_m);
    json!({
        "court_m": [p.x_m, p.y_m], "heading_deg": p.heading_rad.to_degrees(),
        "marker_px": pixel, "sigma_m": sigma,
    })
}

fn read_calibration(p: &Path) -> Result<Camera, CliError> {
    let text = std::fs::read_to_string(p)
        .map_err(|e| CliError::bad_input(format!("cannot read {}: {e}", p.display())))?;
    calibration_from_json(&text)
        .map(|c| c.camera())
        .map_err(|e| CliError {
            code: EXIT_BAD_INPUT,
            message: format!("{}: {e}", p.display()),
        })
}

/// A colour per id.
fn id_colour(id: u32) -> [u8; 3] {
    const C: [[u8; 3]; 6] = [
        [255, 60, 60],
        [60, 200, 255],
        [255, 220, 40],
        [120, 255, 120],
        [255, 120, 255],
        [255, 160, 60],
    ];
    C[id as usize % C.len()]
}

fn write_overlay(
    dir: &Path,
    name: &str,
    mut img: RgbImage,
    cam: &Camera,
    (people, balls, robot): (&[TrackedPerson], &[(Ball, BallState)], Option<Pose>),
    trails: &BTreeMap<u32, Vec<[f64; 2]>>,
) -> Result<(), CliError> {
    draw_court_model(&mut img, cam, 1.0);
    if let Some(r) = robot {
        // The robot: a white ring on its ground point, a stroke along its heading.
        let at = crate::court::CourtPoint::new(r.x_m, r.y_m);
        let ahead = crate::court::CourtPoint::new(
            r.x_m + 0.3 * r.heading_rad.cos(),
            r.y_m + 0.3 * r.heading_rad.sin(),
        );
        if let (Some(p), Some(q)) = (cam.project_ground(at), cam.project_ground(ahead)) {
            circle(&mut img, [p.u, p.v], 10.0, [255, 255, 255], 2.0);
            line(&mut img, [p.u, p.v], [q.u, q.v], [255, 255, 255], 2.0);
        }
    }
    for (b, s) in balls {
        // Green: on the ground (a target); orange: held; sky blue: flying.
        let c = match s {
            BallState::Ground => [60, 255, 60],
            BallState::Held => [255, 150, 0],
            BallState::Flight => [120, 200, 255],
            BallState::Elsewhere => [160, 160, 160],
        };
        circle(&mut img, b.pixel, b.radius_px.max(4.0) + 3.0, c, 2.0);
    }
    for p in people {
        let c = id_colour(p.id);
        rect(&mut img, p.bbox_px, c, 2.0);
        circle(&mut img, p.feet_px, 6.0, c, 2.0);
        if let Some(t) = trails.get(&p.id) {
            for w in t.windows(2) {
                line(&mut img, w[0], w[1], c, 2.0);
            }
        }
        let label = format!(
            "{} ({:.1},{:.1})",
            p.id, p.feet_court_m[0], p.feet_court_m[1]
        );
        text(&mut img, [p.bbox_px[0], p.bbox_px[1] - 18.0], &label, c, 2);
    }
    let stem = Path::new(name)
        .file_stem()
        .map_or_else(|| name.to_string(), |s| s.to_string_lossy().to_string());
    let out = dir.join(format!("{stem}.png"));
    img.save(&out)
        .map_err(|e| CliError::bad_input(format!("cannot write {}: {e}", out.display())))
}
