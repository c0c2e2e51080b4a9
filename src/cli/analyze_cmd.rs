//! `ballboy analyze IMAGE`: calibrate the camera from the court lines; `ballboy map`: convert
//! points with a saved calibration.

use super::{parse_floats, CliError};
use crate::calibration::file::{calibration_value, CalibrationJson};
use crate::calibration::{analyze, Analysis, CalibrationOptions};
use crate::camera::ImagePoint;
use crate::court::{Court, CourtPoint};
use crate::vision::ball::{
    ball_states, ball_states_in, detect_balls, target_ball, Ball, BallOptions, BallState,
};
use crate::vision::hog::LinearSvm;
use crate::vision::people::{detect_players, Player, PlayerOptions};
use clap::Args;
use serde_json::{json, Value};
use std::path::PathBuf;
use std::time::Instant;

/// Exit code when no court is found.
pub const EXIT_NO_COURT: u8 = 3;

/// Arguments of `ballboy analyze`.
#[derive(Debug, Args)]
pub struct AnalyzeArgs {
    /// The image (PNG or JPEG).
    #[arg(required_unless_present = "source", conflicts_with = "source")]
    pub image: Option<PathBuf>,
    /// Grab one still from a source instead: a file, a folder (its first frame), an http://
    /// MJPEG or snapshot URL, or webcam:N.
    #[arg(long)]
    pub source: Option<String>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Write an overlay image: mask, lines by family, vanishing points, horizon, court model.
    #[arg(long)]
    pub overlay: Option<PathBuf>,
}

/// A ball as JSON.
fn ball_json(b: &Ball, state: BallState) -> Value {
    json!({"pixel": b.pixel, "court_m": b.court_m, "radius_px": b.radius_px, "score": b.score, "state": state})
}

/// A player as JSON.
fn player_json(p: &Player) -> Value {
    json!({
        "bbox_px": p.bbox_px, "window_px": p.window_px, "feet_px": p.feet_px,
        "feet_court_m": p.feet_court_m, "height_m": p.height_m, "score": p.score,
        "support": p.support,
    })
}

/// The analysis as the JSON object of the issue.
pub fn analysis_json(
    img: &image::RgbImage,
    a: &Analysis,
    balls: &[Ball],
    players: &[Player],
    timings: Value,
) -> Value {
    let boxes: Vec<[f64; 4]> = players.iter().map(|p| p.bbox_px).collect();
    let states = match a.calibration.as_ref() {
        Ok(c) => ball_states_in(img, &c.camera, balls, &boxes),
        Err(_) => ball_states(balls, &boxes),
    };
    let lines: Vec<Value> = a
        .lines
        .iter()
        .enumerate()
        .map(|(i, l)| {
            json!({
                "p0_px": l.p0, "p1_px": l.p1,
                "family": a.families[i],
                "court_line": a.court_lines[i].map(|c| c.name()),
            })
        })
        .collect();
    let calibration = a.calibration.as_ref().ok().map(|c| {
        calibration_value(
            &c.camera,
            c.image_from_court.rows(),
            c.reprojection_rms_px,
            c.lines_used,
            c.covariance,
        )
    });
    // Every court keypoint where the fit sees it, and how sure that is.
    let keypoints: Vec<Value> = a.calibration.as_ref().map_or(Vec::new(), |c| {
        Court::keypoints()
            .iter()
            .map(|k| {
                let cov = c.covariance.as_ref();
                json!({
                    "name": k.name,
                    "court_m": [k.court_m.x, k.court_m.y],
                    "pixel": c.camera.project_ground(k.court_m).map(|q| [q.u, q.v]),
                    "pixel_sigma_px": cov.and_then(|v| v.pixel_sigma_px(&c.camera, k.court_m)),
                    "ground_sigma_m": cov.and_then(|v| v.ground_sigma_m(&c.camera, k.court_m)),
                })
            })
            .collect()
    });
    json!({
        "image": {"width": a.mask.width, "height": a.mask.height},
        "lines": lines,
        "vanishing_points_px": a.vanishing_points.iter().flatten().collect::<Vec<_>>(),
        "paper": a.paper.map(|p| json!({
            "d_px": p.params.d_px, "alpha_deg": p.params.alpha_deg, "theta_deg": p.params.theta_deg,
            "a_m": p.params.a_m, "b_m": p.params.b_m, "h_m": p.params.h_m,
            "levelling_deg": p.levelling_deg,
        })),
        "calibration": calibration,
        "keypoints": keypoints,
        "error": a.calibration.as_ref().err().map(ToString::to_string),
        "ball": balls.first().map(|b| ball_json(b, states[0])),
        "balls": balls.iter().zip(&states).map(|(b, s)| ball_json(b, *s)).collect::<Vec<_>>(),
        "target_ball": target_ball(balls, &states).map(|b| ball_json(&b, BallState::Ground)),
        "player": players.first().map(player_json),
        "players": players.iter().map(player_json).collect::<Vec<_>>(),
        "timings_ms": timings,
    })
}

/// Run `ballboy analyze`.
pub fn run(args: &AnalyzeArgs) -> Result<(), CliError> {
    let t0 = Instant::now();
    let img = match (&args.image, &args.source) {
        (Some(path), _) => image::open(path)
            .map_err(|e| CliError::bad_input(format!("cannot read image {}: {e}", path.display())))?
            .to_rgb8(),
        (None, Some(spec)) => {
            use crate::source::{open, SourceSpec};
            let spec = SourceSpec::parse(spec).map_err(|e| CliError::bad_input(e.to_string()))?;
            let mut src = open(&spec).map_err(|e| CliError::bad_input(e.to_string()))?;
            src.next_frame()
                .map_err(|e| CliError::bad_input(e.to_string()))?
        }
        (None, None) => return Err(CliError::bad_input("give an IMAGE or --source")),
    };
    let t_decode = t0.elapsed().as_secs_f64() * 1e3;
    let t1 = Instant::now();
    let a = analyze(&img, &CalibrationOptions::default());
    let t_cal = t1.elapsed().as_secs_f64() * 1e3;
    let t2 = Instant::now();
    let camera = a.calibration.as_ref().ok().map(|c| c.camera);
    let balls = detect_balls(&img, camera.as_ref(), &BallOptions::default());
    let t_ball = t2.elapsed().as_secs_f64() * 1e3;
    let t3 = Instant::now();
    let players = detect_players(
        &img,
        camera.as_ref(),
        &LinearSvm::default_people(),
        &PlayerOptions::default(),
    );
    let t_players = t3.elapsed().as_secs_f64() * 1e3;
    if let Some(out) = &args.overlay {
        let mut o = img.clone();
        super::overlay::draw_analysis(&mut o, &a);
        super::overlay::draw_detections(&mut o, &balls, &players);
        o.save(out)
            .map_err(|e| CliError::bad_input(format!("cannot write {}: {e}", out.display())))?;
    }
    let v = analysis_json(
        &img,
        &a,
        &balls,
        &players,
        json!({"decode": t_decode, "calibration": t_cal, "ball": t_ball, "players": t_players}),
    );
    if args.json {
        println!("{v}");
    } else if let Ok(c) = &a.calibration {
        let p = c.camera.position_m;
        println!(
            "camera at ({:.2}, {:.2}, {:.2}) m, pan {:.1}°, tilt {:.1}°, roll {:.1}°, focal {:.0} px, rms {:.2} px, {} lines",
            p[0], p[1], p[2], c.camera.pan_deg, c.camera.tilt_deg, c.camera.roll_deg, c.camera.focal_px, c.reprojection_rms_px, c.lines_used
        );
    }
    match &a.calibration {
        Ok(_) => Ok(()),
        Err(e) => Err(CliError {
            code: EXIT_NO_COURT,
            message: format!("no court found: {e}"),
        }),
    }
}

/// Arguments of `ballboy map`.
#[derive(Debug, Args)]
pub struct MapArgs {
    /// A JSON file written by `ballboy analyze --json`.
    #[arg(long)]
    pub calibration: PathBuf,
    /// Court points `x,y` (metres) to map to pixels (negative numbers welcome: `-5,2`).
    #[arg(long, num_args = 1..)]
    pub to_image: Vec<String>,
    /// Pixels `u,v` to map to court metres.
    #[arg(long, num_args = 1..)]
    pub to_court: Vec<String>,
}

/// Run `ballboy map`.
pub fn run_map(args: &MapArgs) -> Result<(), CliError> {
    let text = std::fs::read_to_string(&args.calibration).map_err(|e| {
        CliError::bad_input(format!("cannot read {}: {e}", args.calibration.display()))
    })?;
    let v: Value = serde_json::from_str(&text).map_err(|e| {
        CliError::bad_input(format!("{} is not JSON: {e}", args.calibration.display()))
    })?;
    let cal: CalibrationJson = serde_json::from_value(
        v.get("calibration").cloned().unwrap_or(Value::Null),
    )
    .map_err(|_| {
        CliError::bad_input(format!(
            "{} holds no calibration",
            args.calibration.display()
        ))
    })?;
    let cam = cal.camera();
    if args.to_image.is_empty() && args.to_court.is_empty() {
        return Err(CliError::bad_input(
            "give --to-image x,y … or --to-court u,v …",
        ));
    }
    let mut to_image = Vec::new();
    for s in &args.to_image {
        let p = parse_floats(s, 2, "--to-image")?;
        let q = cam.project_ground(CourtPoint::new(p[0], p[1]));
        to_image.push(json!({"court_m": p, "pixel": q.map(|q| [q.u, q.v])}));
    }
    let mut to_court = Vec::new();
    for s in &args.to_court {
        let p = parse_floats(s, 2, "--to-court")?;
        let g = cam.court_from_image(ImagePoint::new(p[0], p[1]));
        to_court.push(json!({"pixel": p, "court_m": g.map(|g| [g.x, g.y])}));
    }
    println!("{}", json!({"to_image": to_image, "to_court": to_court}));
    Ok(())
}
