//! `ballboy render`: a synthetic scene and its ground truth.

use super::{parse_floats, CliError};
use crate::camera::Camera;
use crate::court::CourtPoint;
use crate::sim::scene::{aim_to_fit, Player};
use crate::sim::{render, RandomSceneOptions, Scene, Surface, Viewpoint};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `ballboy render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Scene seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Image width, pixels (64–8192).
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    /// Image height, pixels (64–8192).
    #[arg(long, default_value_t = 720)]
    pub height: u32,
    /// Court surface: hard_blue, hard_green, clay, grass (random when omitted).
    #[arg(long)]
    pub surface: Option<String>,
    /// Camera viewpoint: behind, corner, side (random when omitted).
    #[arg(long)]
    pub viewpoint: Option<String>,
    /// Explicit camera `X,Y,Z` in metres, aimed to fit the near half of the court.
    #[arg(long)]
    pub camera: Option<String>,
    /// Radial distortion k1 of the camera (normalised coordinates).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub k1: f64,
    /// Draw the net and a player (random when omitted).
    #[arg(long)]
    pub net_and_player: Option<bool>,
    /// Number of balls.
    #[arg(long, default_value_t = 1)]
    pub balls: usize,
    /// Put the robot in the scene.
    #[arg(long)]
    pub robot: bool,
    /// Output image (.png or .jpg).
    #[arg(long)]
    pub out: PathBuf,
    /// Output ground-truth JSON.
    #[arg(long)]
    pub truth: Option<PathBuf>,
}

/// Build the scene the arguments describe.
pub fn scene_from_args(a: &RenderArgs) -> Result<Scene, CliError> {
    if !(64..=8192).contains(&a.width) || !(64..=8192).contains(&a.height) {
        return Err(CliError::bad_input(format!(
            "image size {}x{} out of range (64 to 8192 pixels per side)",
            a.width, a.height
        )));
    }
    if !(-1.0..=1.0).contains(&a.k1) {
        return Err(CliError::bad_input(format!(
            "--k1 {} out of range (-1 to 1)",
            a.k1
        )));
    }
    if a.balls > 20 {
        return Err(CliError::bad_input("--balls: at most 20"));
    }
    let surface = a
        .surface
        .as_deref()
        .map(|s| {
            Surface::parse(s).ok_or_else(|| {
                CliError::bad_input(format!(
                    "unknown surface {s:?} (hard_blue, hard_green, clay, grass)"
                ))
            })
        })
        .transpose()?;
    let viewpoint = a
        .viewpoint
        .as_deref()
        .map(|s| {
            Viewpoint::parse(s).ok_or_else(|| {
                CliError::bad_input(format!("unknown viewpoint {s:?} (behind, corner, side)"))
            })
        })
        .transpose()?;
    let opts = RandomSceneOptions {
        surface,
        viewpoint,
        net_and_player: a.net_and_player,
        balls: Some(a.balls),
        robot: Some(a.robot),
    };
    let mut scene = Scene::random(a.seed, a.width, a.height, opts);
    if let Some(c) = &a.camera {
        let p = parse_floats(c, 3, "--camera")?;
        if p[0] < 0.0 || p[2] <= 0.2 || p[2] > 30.0 {
            return Err(CliError::bad_input(
                "--camera: the camera stands at x >= 0 and 0.2 m < z <= 30 m",
            ));
        }
        let pts = [
            CourtPoint::new(0.0, -5.485),
            CourtPoint::new(0.0, 5.485),
            CourtPoint::new(11.885, -5.485),
            CourtPoint::new(11.885, 5.485),
        ];
        let cam = aim_to_fit([p[0], p[1], p[2]], &pts, a.width, a.height, 0.92, 0.0);
        let rebuilt = Scene::random(a.seed, a.width, a.height, opts);
        scene = Scene {
            camera: cam,
            ..rebuilt
        };
        // Objects were placed for the random camera: keep only those still in view.
        let keep =
            |p: CourtPoint, cam: &Camera| cam.project_ground(p).is_some_and(|q| cam.contains(q));
        scene.balls.retain(|b| keep(*b, &cam));
        scene.players.retain(|pl: &Player| keep(pl.feet_m, &cam));
    }
    scene.camera.k1 = a.k1;
    Ok(scene)
}

/// Run `ballboy render`.
pub fn run(a: &RenderArgs) -> Result<(), CliError> {
    let scene = scene_from_args(a)?;
    let img = render(&scene);
    img.save(&a.out)
        .map_err(|e| CliError::bad_input(format!("cannot write {}: {e}", a.out.display())))?;
    if let Some(t) = &a.truth {
        let json = serde_json::to_string_pretty(&scene.truth())
            .map_err(|e| CliError::bad_input(format!("cannot serialise truth: {e}")))?;
        std::fs::write(t, json + "\n")
            .map_err(|e| CliError::bad_input(format!("cannot write {}: {e}", t.display())))?;
    }
    Ok(())
}
