//! The paper's genetic algorithm (section II.D), generation by generation.
//!
//! An individual is a path from the start (SP) to the ball (TP) through `intermediate_points`
//! points. Cost `F = L + w_N·N + w_M·M` (eqs 9–12) with `L` the length, `M` the longest segment,
//! and `N` the nearness penalty:
//! - [`Penalty::Hinge`] (default): `N = max(0, 40·(1 − d/r))`, the largest over players of the
//!   penalty at the path's closest approach `d` (every point of every segment, not only the
//!   vertices), vanishing at the keep-out radius `r`;
//! - [`Penalty::Literal`]: eq 10 as printed, `N = max(40 − 10·d)` over the intermediate points,
//!   which only vanishes 4 m from the player. Its optimum keeps 4 m away (L ≈ 14.3 m on the
//!   paper's scene), so it cannot have produced the paper's 11.90 m; kept as an option.
//!
//! A path crossing the net scores the full penalty 40, and the net posts' clearance discs are
//! penalised like keep-outs (hinge form). Crossover is a linear combination of two
//! tournament-selected parents, `λ·a + (1 − λ)·b` with `λ` drawn per point from
//! `[−v, 1 + v]` (`v` = 20 %); mutation moves one coordinate of one point by up to 10 % of the
//! start–goal distance; the 2 best survive unchanged.
//!
//! [`Mode::Improved`] keeps the same cost and operators but seeds the population from the exact
//! optimum's route (its homotopy class), mutates with a Gaussian step that shrinks over the run,
//! and runs longer; see `BENCHMARKS.md` for what each change buys.

use super::{path_length, point_segment_distance, segment_crosses_net, Disc, Path, Problem};
use crate::court::{self, CourtPoint};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Nearness penalty form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Penalty {
    /// `max(0, 40·(1 − d/r))` at the closest approach: vanishes at the keep-out radius.
    #[default]
    Hinge,
    /// Eq 10 as printed: `max(40 − 10·d)` over the intermediate points.
    Literal,
}

/// GA variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// The paper's GA.
    #[default]
    Paper,
    /// Seeded from the optimum's route, adaptive Gaussian mutation, more generations.
    Improved,
}

/// Every knob of the GA. `Default` is the paper's configuration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct GaConfig {
    /// Individuals per generation (paper: 20).
    pub population: usize,
    /// Intermediate points per path (paper: 8).
    pub intermediate_points: usize,
    /// Generations (paper: 200; the improved mode uses `max(this, 400)`).
    pub generations: usize,
    /// Best individuals copied unchanged (paper: 2).
    pub elitism: usize,
    /// Crossover variation `v` (paper: 20 %).
    pub crossover_variation: f64,
    /// Mutation step as a fraction of the start–goal distance (paper: 10 %).
    pub mutation_variation: f64,
    /// Probability that a child is mutated.
    pub mutation_rate: f64,
    /// Weight of the nearness penalty N (paper: 20).
    pub weight_nearness: f64,
    /// Weight of the longest segment M (paper: 30).
    pub weight_longest: f64,
    /// Form of N.
    pub penalty: Penalty,
    /// Variant.
    pub mode: Mode,
    /// Random seed.
    pub seed: u64,
    /// Passes of the keep-out-preserving smoothing applied to the result.
    pub smoothing_passes: usize,
}

impl Default for GaConfig {
    fn default() -> Self {
        Self {
            population: 20,
            intermediate_points: 8,
            generations: 200,
            elitism: 2,
            crossover_variation: 0.2,
            mutation_variation: 0.1,
            mutation_rate: 0.7,
            weight_nearness: 20.0,
            weight_longest: 30.0,
            penalty: Penalty::Hinge,
            mode: Mode::Paper,
            seed: 1,
            smoothing_passes: 60,
        }
    }
}

impl GaConfig {
    /// The improved configuration with this seed.
    pub fn improved(seed: u64) -> Self {
        Self {
            mode: Mode::Improved,
            seed,
            ..Self::default()
        }
    }

    fn total_generations(&self) -> usize {
        match self.mode {
            Mode::Paper => self.generations,
            Mode::Improved => self.generations.max(400),
        }
    }
}

/// What one generation produced; cheap to clone (the population is shared).
#[derive(Debug, Clone, PartialEq)]
pub struct GenerationReport {
    /// 1-based generation number.
    pub generation: usize,
    /// Total generations of the run.
    pub generations: usize,
    /// Best cost F.
    pub best_cost: f64,
    /// Mean cost F of the population.
    pub mean_cost: f64,
    /// Length of the best path, metres.
    pub best_length_m: f64,
    /// The best path (start and goal included).
    pub best_path: Arc<Path>,
    /// Every individual of this generation, best first.
    pub population: Arc<Vec<Path>>,
}

/// A running GA: call [`GaRun::step`] until it returns `None`.
#[derive(Debug, Clone)]
pub struct GaRun {
    cfg: GaConfig,
    start: CourtPoint,
    goal: CourtPoint,
    discs: Vec<Disc>,
    scale_m: f64,
    rng: ChaCha8Rng,
    /// Intermediate points of each individual, sorted best first after each step.
    pop: Vec<Vec<CourtPoint>>,
    costs: Vec<f64>,
    generation: usize,
}

fn clamp_area(p: CourtPoint) -> CourtPoint {
    let xm = court::HALF_LENGTH_M + court::RUNOFF_BEHIND_M;
    let ym = court::HALF_WIDTH_DOUBLES_M + court::RUNOFF_SIDE_M;
    CourtPoint::new(p.x.clamp(-xm, xm), p.y.clamp(-ym, ym))
}

/// Points at equal arc length along a polyline, excluding its ends.
pub fn resample(poly: &[CourtPoint], n_inner: usize) -> Vec<CourtPoint> {
    let total = path_length(poly);
    let mut out = Vec::with_capacity(n_inner);
    let mut seg = 0;
    let mut acc = 0.0;
    for k in 1..=n_inner {
        let target = total * k as f64 / (n_inner + 1) as f64;
        while seg + 1 < poly.len() - 1 && acc + poly[seg].distance(poly[seg + 1]) < target {
            acc += poly[seg].distance(poly[seg + 1]);
            seg += 1;
        }
        let l = poly[seg].distance(poly[seg + 1]).max(1e-12);
        let t = ((target - acc) / l).clamp(0.0, 1.0);
        out.push(CourtPoint::new(
            poly[seg].x + t * (poly[seg + 1].x - poly[seg].x),
            poly[seg].y + t * (poly[seg + 1].y - poly[seg].y),
        ));
    }
    out
}

impl GaRun {
    /// Start a run. `optimum` (the exact shortest path) seeds the improved mode, and in the
    /// paper mode gives the route round a net post when the ball is on the other half.
    pub fn new(problem: &Problem, cfg: &GaConfig, optimum: Option<&Path>) -> Self {
        let cfg = *cfg;
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
        let (start, goal) = (problem.start, problem.goal);
        let scale_m = start.distance(goal).max(0.5);
        // The improved mode gives a winding optimum (several arcs) more points to follow it.
        let n = match (cfg.mode, optimum) {
            (Mode::Improved, Some(o)) => cfg.intermediate_points.max(o.len() / 3).min(24),
            _ => cfg.intermediate_points,
        }
        .max(1);
        let pop_size = cfg.population.max(cfg.elitism + 2).max(2);
        // The route the initial population is spread around.
        let route: Vec<CourtPoint> = match (cfg.mode, optimum) {
            (Mode::Improved, Some(o)) => o.clone(),
            (Mode::Paper, Some(o)) if problem.crosses_net() => {
                // Only the post the optimum goes round: start → post → goal.
                let post = o
                    .iter()
                    .min_by(|a, b| a.x.abs().total_cmp(&b.x.abs()))
                    .copied()
                    .unwrap_or(goal);
                vec![start, post, goal]
            }
            _ => vec![start, goal],
        };
        let base = resample(&route, n);
        let (dx, dy) = ((goal.x - start.x) / scale_m, (goal.y - start.y) / scale_m);
        let normal = CourtPoint::new(-dy, dx);
        let pop = (0..pop_size)
            .map(|i| {
                let spread = match cfg.mode {
                    Mode::Paper => 0.25 * scale_m,
                    Mode::Improved => 0.02 * scale_m,
                };
                base.iter()
                    .enumerate()
                    .map(|(k, p)| {
                        if cfg.mode == Mode::Improved && i == 0 {
                            return *p;
                        }
                        // A smooth random bump across the route plus a little jitter.
                        let s = (k + 1) as f64 / (n + 1) as f64;
                        let bump = (std::f64::consts::PI * s).sin();
                        let a: f64 = rng.random_range(-1.0..1.0);
                        let off = spread * (0.7 * a * bump + 0.3 * rng.random_range(-1.0..1.0));
                        let along = 0.05 * spread * rng.random_range(-1.0..1.0);
                        clamp_area(CourtPoint::new(
                            p.x + normal.x * off + dx * along,
                            p.y + normal.y * off + dy * along,
                        ))
                    })
                    .collect()
            })
            .collect();
        let mut run = Self {
            cfg,
            start,
            goal,
            discs: problem.discs(),
            scale_m,
            rng,
            pop,
            costs: Vec::new(),
            generation: 0,
        };
        run.evaluate_and_sort();
        run
    }

    /// The full path of an individual.
    fn full(&self, inner: &[CourtPoint]) -> Path {
        let mut p = Vec::with_capacity(inner.len() + 2);
        p.push(self.start);
        p.extend_from_slice(inner);
        p.push(self.goal);
        p
    }

    /// Cost F of a full path.
    pub fn cost(&self, path: &[CourtPoint]) -> f64 {
        cost(path, &self.discs, &self.cfg)
    }

    fn evaluate_and_sort(&mut self) {
        let mut scored: Vec<(f64, Vec<CourtPoint>)> = self
            .pop
            .drain(..)
            .map(|ind| {
                let mut full = Vec::with_capacity(ind.len() + 2);
                full.push(self.start);
                full.extend_from_slice(&ind);
                full.push(self.goal);
                (cost(&full, &self.discs, &self.cfg), ind)
            })
            .collect();
        scored.sort_by(|a, b| a.0.total_cmp(&b.0));
        self.costs = scored.iter().map(|s| s.0).collect();
        self.pop = scored.into_iter().map(|s| s.1).collect();
    }

    fn tournament(&mut self) -> usize {
        let a = self.rng.random_range(0..self.pop.len());
        let b = self.rng.random_range(0..self.pop.len());
        // The population is sorted, so the smaller index is the fitter.
        a.min(b)
    }

    /// Run one generation; `None` when the run is over.
    pub fn step(&mut self) -> Option<GenerationReport> {
        let total = self.cfg.total_generations();
        if self.generation >= total {
            return None;
        }
        self.generation += 1;
        let progress = self.generation as f64 / total as f64;
        let mut next: Vec<Vec<CourtPoint>> =
            self.pop.iter().take(self.cfg.elitism).cloned().collect();
        let v = self.cfg.crossover_variation;
        while next.len() < self.pop.len() {
            let (ia, ib) = (self.tournament(), self.tournament());
            let mut child: Vec<CourtPoint> = self.pop[ia]
                .iter()
                .zip(&self.pop[ib])
                .map(|(a, b)| {
                    let l: f64 = self.rng.random_range(-v..1.0 + v);
                    CourtPoint::new(l * a.x + (1.0 - l) * b.x, l * a.y + (1.0 - l) * b.y)
                })
                .collect();
            if self.rng.random_bool(self.cfg.mutation_rate.clamp(0.0, 1.0)) {
                let k = self.rng.random_range(0..child.len());
                let step = match self.cfg.mode {
                    Mode::Paper => {
                        self.cfg.mutation_variation
                            * self.scale_m
                            * self.rng.random_range(-1.0..1.0)
                    }
                    Mode::Improved => {
                        // Gaussian, shrinking from 2 % to 0.05 % of the distance.
                        let sigma = self.scale_m * (0.02 * (1.0 - progress) + 0.0005);
                        let (u1, u2): (f64, f64) =
                            (self.rng.random_range(1e-12..1.0), self.rng.random());
                        sigma * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
                    }
                };
                if self.rng.random_bool(0.5) {
                    child[k].x += step;
                } else {
                    child[k].y += step;
                }
            }
            next.push(child.into_iter().map(clamp_area).collect());
        }
        self.pop = next;
        self.evaluate_and_sort();
        let population: Vec<Path> = self.pop.iter().map(|i| self.full(i)).collect();
        let best_path = Arc::new(population[0].clone());
        Some(GenerationReport {
            generation: self.generation,
            generations: total,
            best_cost: self.costs[0],
            mean_cost: self.costs.iter().sum::<f64>() / self.costs.len() as f64,
            best_length_m: path_length(&best_path),
            best_path,
            population: Arc::new(population),
        })
    }

    /// The best path so far.
    pub fn best_path(&self) -> Path {
        self.full(&self.pop[0])
    }

    /// Generations run so far.
    pub fn generation(&self) -> usize {
        self.generation
    }
}

/// Cost F = L + w_N·N + w_M·M of a full path (eqs 9–12, with the chosen N).
pub fn cost(path: &[CourtPoint], discs: &[Disc], cfg: &GaConfig) -> f64 {
    let mut l = 0.0;
    let mut m: f64 = 0.0;
    let mut crosses = false;
    for w in path.windows(2) {
        let s = w[0].distance(w[1]);
        l += s;
        m = m.max(s);
        crosses |= segment_crosses_net(w[0], w[1]);
    }
    let mut n: f64 = if crosses { 40.0 } else { 0.0 };
    // The net posts' clearance is always a hinge on the closest approach.
    for d in super::post_discs() {
        let closest = path
            .windows(2)
            .map(|w| point_segment_distance(d.centre, w[0], w[1]))
            .fold(f64::INFINITY, f64::min);
        n = n.max(40.0 * (1.0 - closest / d.radius_m));
    }
    // A segment whose bounding box lies a disc's radius from its centre cannot bring the path
    // inside it: only the segments near a disc are measured (the same closest approach whenever
    // it is under the radius, the only case that counts; the walls round the view are a hundred
    // discs, most far from any one path).
    for d in discs {
        match cfg.penalty {
            Penalty::Hinge => {
                if d.radius_m <= 0.0 {
                    continue;
                }
                // Squared reach with a relative slack far above rounding, so no segment within
                // the radius is ever skipped.
                let reach2 = d.radius_m * d.radius_m * (1.0 + 1e-9);
                let (cx, cy) = (d.centre.x, d.centre.y);
                let closest = path
                    .windows(2)
                    .filter(|w| {
                        let (a, b) = (w[0], w[1]);
                        let dx = (a.x.min(b.x) - cx).max(cx - a.x.max(b.x)).max(0.0);
                        let dy = (a.y.min(b.y) - cy).max(cy - a.y.max(b.y)).max(0.0);
                        dx * dx + dy * dy < reach2
                    })
                    .map(|w| point_segment_distance(d.centre, w[0], w[1]))
                    .fold(f64::INFINITY, f64::min);
                if closest < d.radius_m {
                    n = n.max(40.0 * (1.0 - closest / d.radius_m));
                }
            }
            Penalty::Literal => {
                for p in &path[1..path.len().saturating_sub(1)] {
                    n = n.max(40.0 - 10.0 * p.distance(d.centre));
                }
            }
        }
    }
    l + cfg.weight_nearness * n + cfg.weight_longest * m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_problem() -> Problem {
        Problem::paper_example()
    }

    /// With elitism the best cost never gets worse.
    #[test]
    fn elitism_never_worsens() {
        let mut run = GaRun::new(&paper_problem(), &GaConfig::default(), None);
        let mut last = f64::INFINITY;
        while let Some(r) = run.step() {
            assert!(r.best_cost <= last + 1e-12, "generation {}", r.generation);
            assert_eq!(r.population.len(), 20);
            assert_eq!(r.best_path.len(), 10, "SP + 8 points + TP");
            last = r.best_cost;
        }
        assert_eq!(run.generation(), 200);
    }

    /// Same seed, same run.
    #[test]
    fn deterministic() {
        let a: Vec<f64> = {
            let mut r = GaRun::new(&paper_problem(), &GaConfig::default(), None);
            std::iter::from_fn(|| r.step().map(|g| g.best_cost)).collect()
        };
        let b: Vec<f64> = {
            let mut r = GaRun::new(&paper_problem(), &GaConfig::default(), None);
            std::iter::from_fn(|| r.step().map(|g| g.best_cost)).collect()
        };
        assert_eq!(a, b);
    }

    /// Measuring only the segments near each disc gives the very cost of measuring them all,
    /// bit for bit, on random paths and discs (some the paths cross, some they miss).
    #[test]
    fn near_segments_only_is_the_same_cost() {
        let every = |path: &[CourtPoint], discs: &[Disc]| {
            let mut n: f64 = 0.0;
            for d in discs {
                let closest = path
                    .windows(2)
                    .map(|w| point_segment_distance(d.centre, w[0], w[1]))
                    .fold(f64::INFINITY, f64::min);
                n = n.max(40.0 * (1.0 - closest / d.radius_m)).max(0.0);
            }
            n
        };
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let pt = |rng: &mut ChaCha8Rng| {
            CourtPoint::new(rng.random_range(0.5..12.0), rng.random_range(-6.0..6.0))
        };
        let cfg = GaConfig::default();
        let mut crossed = 0;
        for _ in 0..2000 {
            let path: Vec<CourtPoint> = (0..10).map(|_| pt(&mut rng)).collect();
            // One disc at a time, so each one's term decides the cost.
            let discs = [Disc {
                centre: pt(&mut rng),
                radius_m: rng.random_range(0.05..3.0),
            }];
            // Away from the net and its posts, the cost is L + 20 N + 30 M: N alone differs.
            let (l, m) = path.windows(2).fold((0.0, 0.0f64), |(l, m), w| {
                let s = w[0].distance(w[1]);
                (l + s, m.max(s))
            });
            let n = every(&path, &discs);
            crossed += usize::from(n > 0.0);
            let want = l + cfg.weight_nearness * n + cfg.weight_longest * m;
            assert_eq!(cost(&path, &discs, &cfg).to_bits(), want.to_bits());
        }
        assert!(
            crossed > 500 && crossed < 1900,
            "{crossed} paths cross their disc"
        );
    }

    /// Each cost term on a hand-computed path.
    #[test]
    fn cost_terms() {
        // Away from the net (x = 0), which would add its own penalty.
        let d = [Disc {
            centre: CourtPoint::new(5.0, 1.0),
            radius_m: 2.0,
        }];
        let path = vec![
            CourtPoint::new(2.0, 0.0),
            CourtPoint::new(5.0, 0.0),
            CourtPoint::new(9.0, 0.0),
        ];
        let cfg = GaConfig {
            weight_nearness: 0.0,
            ..GaConfig::default()
        };
        assert!(
            (cost(&path, &d, &cfg) - (7.0 + 30.0 * 4.0)).abs() < 1e-12,
            "L + 30 M"
        );
        let only_n = GaConfig {
            weight_longest: 0.0,
            weight_nearness: 1.0,
            ..GaConfig::default()
        };
        // Closest approach 1 m of a 2 m radius: 40 · (1 − 1/2) = 20.
        assert!(
            (cost(&path, &d, &only_n) - (7.0 + 20.0)).abs() < 1e-12,
            "hinge N"
        );
        let lit = GaConfig {
            penalty: Penalty::Literal,
            ..only_n
        };
        // Literal eq 10 on the one intermediate point at distance 1: 40 − 10 = 30.
        assert!(
            (cost(&path, &d, &lit) - (7.0 + 30.0)).abs() < 1e-12,
            "literal N"
        );
    }
}
