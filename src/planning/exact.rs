//! The exact shortest path among keep-out discs and the net.
//!
//! The shortest path in the plane around discs is made of tangent segments and arcs of the
//! discs' boundaries (tangent–arc–tangent for one disc). We build the visibility graph of the
//! start, the goal and every tangent point (point-to-disc tangents and the four bitangents of
//! each pair of discs), join consecutive tangent points on each circle by arcs, drop every
//! segment or arc that enters another disc or crosses the net wall, and run Dijkstra.

use super::{point_segment_distance, post_discs, segment_crosses_net, Disc, Path};
use crate::court::CourtPoint;
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::f64::consts::{PI, TAU};

const EPS: f64 = 1e-7;
/// Angular step of the polyline that circumscribes an arc, radians.
const ARC_STEP_RAD: f64 = 2.0 * PI / 180.0;

/// The optimum: its exact length and a polyline that follows it (arcs drawn as polylines that
/// circumscribe the circle, so they never cut into a disc).
#[derive(Debug, Clone, PartialEq)]
pub struct Optimum {
    /// Exact length (arcs as arcs), metres.
    pub length_m: f64,
    /// The path as a polyline, metres.
    pub path: Path,
}

#[derive(Clone, Copy)]
struct Node {
    p: CourtPoint,
    disc: Option<usize>,
    angle: f64,
}

#[derive(Clone, Copy)]
enum Edge {
    Line,
    Arc { disc: usize, from: f64, sweep: f64 },
}

fn on_circle(d: &Disc, a: f64) -> CourtPoint {
    CourtPoint::new(
        d.centre.x + d.radius_m * a.cos(),
        d.centre.y + d.radius_m * a.sin(),
    )
}

fn segment_free(a: CourtPoint, b: CourtPoint, discs: &[Disc]) -> bool {
    !segment_crosses_net(a, b)
        && discs
            .iter()
            .all(|d| point_segment_distance(d.centre, a, b) >= d.radius_m - EPS)
}

fn arc_free(disc_idx: usize, from: f64, sweep: f64, discs: &[Disc]) -> bool {
    let d = &discs[disc_idx];
    let n = ((sweep.abs() / ARC_STEP_RAD).ceil() as usize).max(4);
    let mut prev = on_circle(d, from);
    for i in 1..=n {
        let p = on_circle(d, from + sweep * i as f64 / n as f64);
        if segment_crosses_net(prev, p) {
            return false;
        }
        for (k, o) in discs.iter().enumerate() {
            if k != disc_idx && o.centre.distance(p) < o.radius_m - EPS {
                return false;
            }
        }
        prev = p;
    }
    true
}

#[derive(PartialEq)]
struct Item(f64, usize);
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0)
    }
}

/// Edges of the visibility graph, per node: (to, length, how).
type Edges = Vec<Vec<(usize, f64, Edge)>>;

/// The visibility graph round `all` discs: the start (node 0) and the goal (node 1), their
/// tangent points on each disc, the discs' bitangents, and the free arcs between consecutive
/// tangent points on each circle.
fn visibility_graph(start: CourtPoint, goal: CourtPoint, all: &[Disc]) -> (Vec<Node>, Edges) {
    let mut nodes = vec![
        Node {
            p: start,
            disc: None,
            angle: 0.0,
        },
        Node {
            p: goal,
            disc: None,
            angle: 0.0,
        },
    ];
    let mut edges: Edges = vec![Vec::new(), Vec::new()];
    let add_node = |nodes: &mut Vec<Node>, edges: &mut Edges, disc: usize, angle: f64| {
        let a = angle.rem_euclid(TAU);
        nodes.push(Node {
            p: on_circle(&all[disc], a),
            disc: Some(disc),
            angle: a,
        });
        edges.push(Vec::new());
        nodes.len() - 1
    };
    let link = |edges: &mut Edges, nodes: &[Node], i: usize, j: usize| {
        if segment_free(nodes[i].p, nodes[j].p, all) {
            let c = nodes[i].p.distance(nodes[j].p);
            edges[i].push((j, c, Edge::Line));
            edges[j].push((i, c, Edge::Line));
        }
    };
    // Tangents from the start and the goal to each disc.
    for (pi, p) in [(0usize, start), (1usize, goal)] {
        for (k, d) in all.iter().enumerate() {
            let dist = p.distance(d.centre);
            if dist <= d.radius_m + EPS {
                continue;
            }
            let phi = (p.y - d.centre.y).atan2(p.x - d.centre.x);
            let beta = (d.radius_m / dist).acos();
            for s in [-1.0, 1.0] {
                let n = add_node(&mut nodes, &mut edges, k, phi + s * beta);
                link(&mut edges, &nodes, pi, n);
            }
        }
    }
    // Bitangents between each pair of discs.
    for i in 0..all.len() {
        for j in i + 1..all.len() {
            let (a, b) = (all[i], all[j]);
            let dd = a.centre.distance(b.centre);
            let theta = (b.centre.y - a.centre.y).atan2(b.centre.x - a.centre.x);
            if dd > (a.radius_m - b.radius_m).abs() + EPS {
                let beta = ((a.radius_m - b.radius_m) / dd).acos();
                for s in [-1.0, 1.0] {
                    let na = add_node(&mut nodes, &mut edges, i, theta + s * beta);
                    let nb = add_node(&mut nodes, &mut edges, j, theta + s * beta);
                    link(&mut edges, &nodes, na, nb);
                }
            }
            if dd > a.radius_m + b.radius_m + EPS {
                let beta = ((a.radius_m + b.radius_m) / dd).acos();
                for s in [-1.0, 1.0] {
                    let na = add_node(&mut nodes, &mut edges, i, theta + s * beta);
                    let nb = add_node(&mut nodes, &mut edges, j, theta + s * beta + PI);
                    link(&mut edges, &nodes, na, nb);
                }
            }
        }
    }
    add_arcs(&nodes, &mut edges, all);
    (nodes, edges)
}

/// Arcs between angularly consecutive tangent points on each circle, where free.
fn add_arcs(nodes: &[Node], edges: &mut Edges, all: &[Disc]) {
    for (k, d) in all.iter().enumerate() {
        let mut on: Vec<usize> = (0..nodes.len())
            .filter(|&n| nodes[n].disc == Some(k))
            .collect();
        if on.len() < 2 {
            continue;
        }
        on.sort_by(|&x, &y| nodes[x].angle.total_cmp(&nodes[y].angle));
        for w in 0..on.len() {
            let (i, j) = (on[w], on[(w + 1) % on.len()]);
            let sweep = (nodes[j].angle - nodes[i].angle).rem_euclid(TAU);
            if arc_free(k, nodes[i].angle, sweep, all) {
                let c = d.radius_m * sweep;
                edges[i].push((
                    j,
                    c,
                    Edge::Arc {
                        disc: k,
                        from: nodes[i].angle,
                        sweep,
                    },
                ));
                edges[j].push((
                    i,
                    c,
                    Edge::Arc {
                        disc: k,
                        from: nodes[j].angle,
                        sweep: -sweep,
                    },
                ));
            }
        }
    }
}

/// Dijkstra from node 0 until node 1 is settled: distances and each node's predecessor.
#[allow(clippy::type_complexity)]
fn dijkstra(edges: &Edges) -> (Vec<f64>, Vec<Option<(usize, Edge)>>) {
    let n = edges.len();
    let mut dist = vec![f64::INFINITY; n];
    let mut prev: Vec<Option<(usize, Edge)>> = vec![None; n];
    let mut heap = BinaryHeap::new();
    dist[0] = 0.0;
    heap.push(Item(0.0, 0));
    while let Some(Item(d, u)) = heap.pop() {
        if d > dist[u] {
            continue;
        }
        if u == 1 {
            break;
        }
        for &(v, c, e) in &edges[u] {
            let nd = d + c;
            if nd < dist[v] {
                dist[v] = nd;
                prev[v] = Some((u, e));
                heap.push(Item(nd, v));
            }
        }
    }
    (dist, prev)
}

/// The shortest path from `start` to `goal` that keeps out of every disc in `discs`, keeps clear
/// of the net posts and does not cross the net. `None` when there is none.
pub fn shortest_path(start: CourtPoint, goal: CourtPoint, discs: &[Disc]) -> Option<Optimum> {
    let mut all: Vec<Disc> = discs
        .iter()
        .copied()
        .filter(|d| d.radius_m > 1e-9)
        .collect();
    all.extend(post_discs());
    if segment_free(start, goal, &all) {
        return Some(Optimum {
            length_m: start.distance(goal),
            path: vec![start, goal],
        });
    }
    let (nodes, edges) = visibility_graph(start, goal, &all);
    let (dist, prev) = dijkstra(&edges);
    if !dist[1].is_finite() {
        return None;
    }
    // Walk back and draw.
    let mut chain = Vec::new();
    let mut cur = 1;
    while let Some((p, e)) = prev[cur] {
        chain.push((p, cur, e));
        cur = p;
    }
    chain.reverse();
    let mut path = vec![start];
    for (_, to, e) in chain {
        if let Edge::Arc { disc, from, sweep } = e {
            let d = all[disc];
            let steps = ((sweep.abs() / ARC_STEP_RAD).ceil() as usize).max(1);
            let half = sweep.abs() / steps as f64 / 2.0;
            // Vertices on a slightly larger circle, so each chord is tangent to the disc.
            let big = Disc {
                centre: d.centre,
                radius_m: d.radius_m / half.cos(),
            };
            for s in 0..steps {
                let a = from + sweep * (s as f64 + 0.5) / steps as f64;
                path.push(on_circle(&big, a));
            }
        }
        path.push(nodes[to].p);
    }
    Some(Optimum {
        length_m: dist[1],
        path,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::{check_path, path_length};

    /// The paper's scene: straight line 11.59 m, optimum ≈ 11.80 m around the 2 m disc.
    #[test]
    fn paper_scene_optimum() {
        let start = CourtPoint::new(0.0, 7.0);
        let goal = CourtPoint::new(10.38, 1.85);
        let disc = Disc {
            centre: CourtPoint::new(7.64, 1.98),
            radius_m: 2.0,
        };
        assert!((start.distance(goal) - 11.59).abs() < 0.01, "straight line");
        let o = shortest_path(start, goal, &[disc]).unwrap();
        assert!((o.length_m - 11.80).abs() < 0.01, "optimum {}", o.length_m);
        assert!(check_path(&o.path, &[disc]).ok(), "polyline stays outside");
        assert!(
            (path_length(&o.path) - o.length_m).abs() < 0.01,
            "polyline length"
        );
    }

    /// A free straight line is the optimum.
    #[test]
    fn straight_when_free() {
        let o = shortest_path(CourtPoint::new(1.0, 1.0), CourtPoint::new(5.0, 4.0), &[]).unwrap();
        assert!((o.length_m - 5.0).abs() < 1e-12);
    }

    /// Across the net the path goes round a post.
    #[test]
    fn around_the_net() {
        let o = shortest_path(CourtPoint::new(5.0, 0.0), CourtPoint::new(-5.0, 0.0), &[]).unwrap();
        let via = 2.0 * (5f64.powi(2) + 6.399f64.powi(2)).sqrt();
        // Round the 0.30 m post clearance: the path turns ~104° on it (+0.55 m).
        assert!(
            o.length_m > via && o.length_m < via + 0.7,
            "length {}",
            o.length_m
        );
        assert!(check_path(&o.path, &[]).ok(), "no net crossing");
    }

    /// Two overlapping discs are passed around together.
    #[test]
    fn overlapping_discs() {
        let discs = [
            Disc {
                centre: CourtPoint::new(5.0, -0.8),
                radius_m: 1.5,
            },
            Disc {
                centre: CourtPoint::new(5.0, 0.8),
                radius_m: 1.5,
            },
        ];
        let o =
            shortest_path(CourtPoint::new(1.0, 0.0), CourtPoint::new(9.0, 0.0), &discs).unwrap();
        assert!(check_path(&o.path, &discs).ok(), "clear of both");
        assert!(o.length_m > 8.0 + 0.5, "detour {}", o.length_m);
    }
}
