//! `ballboy plan`: the robot's path to the ball(s) around the players.

use super::{parse_floats, CliError};
use crate::court::CourtPoint;
use crate::planning::tour::plan_tour;
use crate::planning::{plan, GaConfig, Mode, Plan, Problem};
use clap::Args;
use serde::Serialize;
use std::time::Instant;

/// Arguments of `ballboy plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// Robot start `X,Y` in court metres.
    #[arg(long, allow_hyphen_values = true)]
    pub start: String,
    /// Ball `X,Y` (repeat for several balls, up to 8).
    #[arg(long, required = true, allow_hyphen_values = true)]
    pub ball: Vec<String>,
    /// Player `X,Y` (repeat, up to 4).
    #[arg(long, allow_hyphen_values = true)]
    pub player: Vec<String>,
    /// Keep-out radius around each player, metres.
    #[arg(long, default_value_t = 2.0)]
    pub radius: f64,
    /// Drop point `X,Y`: visit every ball, then go there.
    #[arg(long, allow_hyphen_values = true)]
    pub drop: Option<String>,
    /// GA seed.
    #[arg(long, default_value_t = 1, value_parser = super::non_negative)]
    pub seed: u64,
    /// `paper` (the paper's GA) or `improved`.
    #[arg(long, default_value = "paper")]
    pub mode: String,
    /// Generations (paper: 200).
    #[arg(long, default_value_t = 200)]
    pub generations: usize,
    /// Use eq 10 as printed instead of the hinge penalty.
    #[arg(long)]
    pub literal_penalty: bool,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Serialize)]
struct Output {
    path_m: Vec<[f64; 2]>,
    length_m: f64,
    ga_length_m: f64,
    optimal_length_m: f64,
    ratio: f64,
    min_clearance_m: f64,
    generations: usize,
    repaired: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    order: Option<Vec<usize>>,
    elapsed_ms: f64,
}

fn point(s: &str, what: &str) -> Result<CourtPoint, CliError> {
    let v = parse_floats(s, 2, what)?;
    Ok(CourtPoint::new(v[0], v[1]))
}

fn output(p: &Plan) -> Output {
    Output {
        path_m: p.path_m.iter().map(|q| [q.x, q.y]).collect(),
        length_m: p.length_m,
        ga_length_m: p.ga_length_m,
        optimal_length_m: p.optimal_length_m,
        ratio: p.ratio,
        min_clearance_m: p.min_clearance_m,
        generations: p.generations,
        repaired: p.repaired,
        order: None,
        elapsed_ms: 0.0,
    }
}

/// Run `ballboy plan`.
pub fn run(a: &PlanArgs) -> Result<(), CliError> {
    if !(a.radius.is_finite() && (0.0..=10.0).contains(&a.radius)) {
        return Err(CliError::bad_input(format!(
            "--radius is the keep-out radius round each player: between 0 and 10 m, got {}",
            a.radius
        )));
    }
    let start = point(&a.start, "--start")?;
    let balls = a
        .ball
        .iter()
        .map(|b| point(b, "--ball"))
        .collect::<Result<Vec<_>, _>>()?;
    let players = a
        .player
        .iter()
        .map(|b| point(b, "--player"))
        .collect::<Result<Vec<_>, _>>()?;
    let mode = match a.mode.as_str() {
        "paper" => Mode::Paper,
        "improved" => Mode::Improved,
        m => {
            return Err(CliError::bad_input(format!(
                "unknown --mode {m:?} (paper, improved)"
            )))
        }
    };
    if !(1..=100_000).contains(&a.generations) {
        return Err(CliError::bad_input("--generations: 1 to 100000"));
    }
    let cfg = GaConfig {
        seed: a.seed,
        mode,
        generations: a.generations,
        penalty: if a.literal_penalty {
            crate::planning::Penalty::Literal
        } else {
            crate::planning::Penalty::Hinge
        },
        ..GaConfig::default()
    };
    let t0 = Instant::now();
    let mut out = match (&a.drop, balls.len()) {
        (None, 1) => {
            let problem = Problem {
                start,
                goal: balls[0],
                players,
                radius_m: a.radius,
                obstacles: Vec::new(),
            };
            output(&plan(&problem, &cfg).map_err(|e| CliError::bad_input(e.to_string()))?)
        }
        (None, _) => {
            return Err(CliError::bad_input(
                "several --ball need a --drop point to return to",
            ))
        }
        (Some(d), _) => {
            let drop = point(d, "--drop")?;
            let t = plan_tour(start, &balls, drop, &players, a.radius, &cfg)
                .map_err(|e| CliError::bad_input(e.to_string()))?;
            let mut path: Vec<[f64; 2]> = Vec::new();
            for (k, leg) in t.legs.iter().enumerate() {
                let skip = usize::from(k > 0);
                path.extend(leg.path_m.iter().skip(skip).map(|q| [q.x, q.y]));
            }
            Output {
                path_m: path,
                length_m: t.length_m,
                ga_length_m: t.legs.iter().map(|l| l.ga_length_m).sum(),
                optimal_length_m: t.optimal_length_m,
                ratio: t.length_m / t.optimal_length_m.max(1e-9),
                min_clearance_m: t
                    .legs
                    .iter()
                    .map(|l| l.min_clearance_m)
                    .fold(f64::INFINITY, f64::min),
                generations: t.legs.iter().map(|l| l.generations).sum(),
                repaired: t.legs.iter().any(|l| l.repaired),
                order: Some(t.order),
                elapsed_ms: 0.0,
            }
        }
    };
    out.elapsed_ms = t0.elapsed().as_secs_f64() * 1e3;
    if a.json {
        let s = serde_json::to_string(&out).map_err(|e| CliError::bad_input(e.to_string()))?;
        println!("{s}");
    } else {
        println!(
            "length {:.3} m (optimum {:.3} m, ratio {:.4}), closest approach to a player {:.2} m, {} generations, {:.1} ms",
            out.length_m, out.optimal_length_m, out.ratio, out.min_clearance_m, out.generations, out.elapsed_ms
        );
        for p in &out.path_m {
            println!("{:8.3} {:8.3}", p[0], p[1]);
        }
    }
    Ok(())
}
