//! Several balls: the visiting order and the return to the drop point.
//!
//! Leg lengths come from the exact optimum with the keep-out (each leg's discs shrink for its own
//! ends); the order is found by trying every permutation (exact for ≤ 8 balls: 8! = 40 320 tours),
//! then each leg is planned with the GA.

use super::{plan, shortest_path, GaConfig, Plan, PlanError, Problem};
use crate::court::CourtPoint;
use serde::{Deserialize, Serialize};

/// Most balls ordered exactly.
pub const MAX_BALLS: usize = 8;

/// A tour: start → balls in `order` → drop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tour {
    /// Indices into the ball list, in visiting order.
    pub order: Vec<usize>,
    /// One plan per leg (the last one ends at the drop point).
    pub legs: Vec<Plan>,
    /// Sum of the legs' lengths, metres.
    pub length_m: f64,
    /// Sum of the legs' optimal lengths, metres.
    pub optimal_length_m: f64,
}

fn leg(start: CourtPoint, goal: CourtPoint, players: &[CourtPoint], radius_m: f64) -> Problem {
    Problem {
        start,
        goal,
        players: players.to_vec(),
        radius_m,
        obstacles: Vec::new(),
    }
}

/// Plan a tour over `balls` from `start` to `drop`.
///
/// # Errors
/// More than [`MAX_BALLS`] balls, or any leg that cannot be planned.
pub fn plan_tour(
    start: CourtPoint,
    balls: &[CourtPoint],
    drop: CourtPoint,
    players: &[CourtPoint],
    radius_m: f64,
    cfg: &GaConfig,
) -> Result<Tour, PlanError> {
    if balls.is_empty() || balls.len() > MAX_BALLS {
        return Err(PlanError::BadArgument(format!(
            "{} balls: between 1 and {MAX_BALLS}",
            balls.len()
        )));
    }
    leg(start, balls[0], players, radius_m).validate()?;
    // Points: 0 = start, 1..=n balls, n+1 = drop. Pairwise optimal lengths.
    let mut pts = vec![start];
    pts.extend_from_slice(balls);
    pts.push(drop);
    let n = balls.len();
    let m = pts.len();
    let mut dist = vec![vec![f64::INFINITY; m]; m];
    for i in 0..m {
        for j in 0..m {
            if i != j {
                let p = leg(pts[i], pts[j], players, radius_m);
                if let Some(o) = shortest_path(p.start, p.goal, &p.discs()) {
                    dist[i][j] = o.length_m;
                }
            }
        }
    }
    // Every permutation (Heap's algorithm).
    let mut perm: Vec<usize> = (1..=n).collect();
    let tour_len = |perm: &[usize]| {
        let mut l = dist[0][perm[0]];
        for w in perm.windows(2) {
            l += dist[w[0]][w[1]];
        }
        l + dist[perm[n - 1]][n + 1]
    };
    let mut best = (tour_len(&perm), perm.clone());
    let mut c = vec![0usize; n];
    let mut i = 0;
    while i < n {
        if c[i] < i {
            if i % 2 == 0 {
                perm.swap(0, i);
            } else {
                perm.swap(c[i], i);
            }
            let l = tour_len(&perm);
            if l < best.0 {
                best = (l, perm.clone());
            }
            c[i] += 1;
            i = 0;
        } else {
            c[i] = 0;
            i += 1;
        }
    }
    if !best.0.is_finite() {
        return Err(PlanError::NoPath);
    }
    let order: Vec<usize> = best.1.iter().map(|k| k - 1).collect();
    let mut legs = Vec::new();
    let mut from = start;
    let stops: Vec<CourtPoint> = order.iter().map(|&k| balls[k]).chain([drop]).collect();
    for (k, to) in stops.into_iter().enumerate() {
        let cfg_k = GaConfig {
            seed: cfg.seed.wrapping_add(k as u64),
            ..*cfg
        };
        let problem = leg(from, to, players, radius_m);
        // Later legs start at a ball, which may lie inside a (shrunk) keep-out.
        let p = if k == 0 {
            plan(&problem, &cfg_k)?
        } else {
            plan_leg_unchecked(&problem, &cfg_k)?
        };
        legs.push(p);
        from = to;
    }
    Ok(Tour {
        order,
        length_m: legs.iter().map(|l| l.length_m).sum(),
        optimal_length_m: legs.iter().map(|l| l.optimal_length_m).sum(),
        legs,
    })
}

/// Plan a leg whose start may lie inside a full-size keep-out (its disc shrinks).
fn plan_leg_unchecked(problem: &Problem, cfg: &GaConfig) -> Result<Plan, PlanError> {
    let relaxed = Problem {
        radius_m: problem
            .players
            .iter()
            .map(|p| p.distance(problem.start) - super::SHRINK_MARGIN_M)
            .fold(problem.radius_m, f64::min)
            .max(0.0),
        ..problem.clone()
    };
    // Validate everything but the start-in-keep-out rule, which `relaxed` satisfies.
    plan(&relaxed, cfg)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three balls on a line are visited in order along it.
    #[test]
    fn order_along_a_line() {
        let balls = [
            CourtPoint::new(9.0, 0.0),
            CourtPoint::new(3.0, 0.0),
            CourtPoint::new(6.0, 0.0),
        ];
        let t = plan_tour(
            CourtPoint::new(1.0, 0.0),
            &balls,
            CourtPoint::new(12.0, 0.0),
            &[],
            2.0,
            &GaConfig::default(),
        )
        .unwrap();
        assert_eq!(t.order, vec![1, 2, 0]);
        assert!((t.optimal_length_m - 11.0).abs() < 1e-9);
        assert_eq!(t.legs.len(), 4);
    }
}
