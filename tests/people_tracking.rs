//! People followed frame after frame on rendered sequences with exact truth: players walking
//! and running across the court (one crossing another), seen by the scene's camera at 15 fps.
//! Figures printed with `--nocapture`: feet error against the truth, the share of frames each
//! person is tracked in, id switches and false tracks.

use ballboy::court::CourtPoint;
use ballboy::sim::render::render;
use ballboy::sim::scene::Player;
use ballboy::sim::{RandomSceneOptions, Scene};
use ballboy::vision::hog::LinearSvm;
use ballboy::vision::player_tracker::{PlayerTracker, TrackerConfig};

/// A second player in other clothes.
fn other_player(feet_m: CourtPoint) -> Player {
    Player {
        feet_m,
        height_m: 1.75,
        facing_deg: 90.0,
        shirt: [30, 60, 200],
        shorts: [230, 230, 230],
        skin: [170, 120, 90],
        hair: [20, 20, 20],
    }
}

/// One sequence: the scene's player and a second one walk on straight lines (the second
/// crossing the first's path), `frames` frames at 15 fps.
fn sequence(seed: u64, frames: usize) -> (Scene, Vec<Vec<CourtPoint>>) {
    let mut scene = Scene::random(
        seed,
        1280,
        720,
        RandomSceneOptions {
            net_and_player: Some(true),
            balls: Some(0),
            ..RandomSceneOptions::default()
        },
    );
    let first = scene.players[0].feet_m;
    // Near the first player, across its way, both inside the near half.
    let second = CourtPoint::new(first.x, (first.y + 3.0).clamp(-5.0, 5.0));
    scene.players.push(other_player(second));
    // Velocities: the first walks along the baseline's direction, the second runs across it.
    let v = [(0.0, -1.2), (1.5, -1.0)];
    let path = (0..frames)
        .map(|k| {
            let t = k as f64 / 15.0;
            (0..2)
                .map(|i| {
                    let s = if i == 0 { first } else { second };
                    CourtPoint::new(s.x + v[i].0 * t, s.y + v[i].1 * t)
                })
                .collect()
        })
        .collect();
    (scene, path)
}

/// What one sequence gave: feet errors of the tracked person-frames, person-frames in view and
/// tracked, id switches, false tracks, frames scored.
#[derive(Default)]
struct Score {
    errors: Vec<f64>,
    in_view: usize,
    tracked: usize,
    switches: usize,
    false_tracks: usize,
    frames: usize,
}

/// The tracker over seed `seed`'s sequence, scored against its truth.
fn score_sequence(seed: u64, svm: &LinearSvm) -> Score {
    let mut sc = Score::default();
    let (mut scene, path) = sequence(seed, 30);
    let mut tracker = PlayerTracker::new(scene.camera, TrackerConfig::default());
    let mut last_id: [Option<u32>; 2] = [None, None];
    for (k, truth) in path.iter().enumerate() {
        for (i, p) in truth.iter().enumerate() {
            scene.players[i].feet_m = *p;
        }
        let img = render(&scene);
        if let Some(dir) = std::env::var_os("TRACK_FRAMES") {
            let _ = img.save(std::path::Path::new(&dir).join(format!("{seed}_{k:02}.png")));
        }
        let people = tracker.step(&img, 1.0 / 15.0, svm);
        if k < 2 {
            continue; // a track is reported from its second confirmation
        }
        sc.frames += 1;
        // One track per person and one person per track, nearest pairs first. A person
        // whose feet are just out of the frame may still be in view to the knees: a track
        // on them is not false, but they count as in view only with their feet in it.
        let visible: Vec<bool> = truth
            .iter()
            .map(|p| {
                scene
                    .camera
                    .project_ground(*p)
                    .is_some_and(|q| scene.camera.contains(q))
            })
            .collect();
        sc.in_view += visible.iter().filter(|v| **v).count();
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (i, p) in truth.iter().enumerate() {
            for (j, t) in people.iter().enumerate() {
                let d = CourtPoint::new(t.feet_court_m[0], t.feet_court_m[1]).distance(*p);
                if d < 1.0 {
                    pairs.push((d, i, j));
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut claimed = vec![false; people.len()];
        let mut matched = vec![false; truth.len()];
        for (d, i, j) in pairs {
            if matched[i] || claimed[j] {
                continue;
            }
            matched[i] = true;
            claimed[j] = true;
            if !visible[i] {
                continue;
            }
            sc.tracked += 1;
            sc.errors.push(d);
            let id = people[j].id;
            if last_id[i].is_some_and(|l| l != id) {
                sc.switches += 1;
            }
            last_id[i] = Some(id);
        }
        if std::env::var_os("TRACK_DEBUG").is_some() {
            let tr: Vec<String> = people
                .iter()
                .map(|t| {
                    format!(
                        "id {} px ({:.0}, {:.0}) ({:.2}, {:.2}) v ({:.1}, {:.1}) unseen {:.2} box {:?}",
                        t.id,
                        t.feet_px[0],
                        t.feet_px[1],
                        t.feet_court_m[0],
                        t.feet_court_m[1],
                        t.velocity_mps[0],
                        t.velocity_mps[1],
                        t.unseen_s,
                        t.bbox_px.map(|v| v.round())
                    )
                })
                .collect();
            let tt: Vec<String> = truth
                .iter()
                .map(|p| {
                    let q = scene.camera.project_ground(*p);
                    format!(
                        "({:.2}, {:.2}) px {:?}",
                        p.x,
                        p.y,
                        q.map(|q| (q.u.round(), q.v.round()))
                    )
                })
                .collect();
            eprintln!("seed {seed} frame {k}: truth {tt:?} tracks {tr:?}");
            for (i, p) in truth
                .iter()
                .enumerate()
                .filter(|(i, _)| visible[*i] && !matched[*i])
            {
                eprintln!("seed {seed} frame {k}: player {i} at {p:?} missed");
            }
        }
        sc.false_tracks += claimed.iter().filter(|c| !**c).count();
        if std::env::var_os("TRACK_DEBUG").is_some() {
            for (j, t) in people.iter().enumerate().filter(|(j, _)| !claimed[*j]) {
                let g = CourtPoint::new(t.feet_court_m[0], t.feet_court_m[1]);
                let d = truth.iter().map(|p| p.distance(g)).fold(f64::MAX, f64::min);
                eprintln!("seed {seed} frame {k}: false track {j} id {} at {:?}, {d:.2} m from a player, hits {}, box {:?}", t.id, t.feet_court_m, t.hits, t.bbox_px);
            }
        }
    }
    println!(
        "seed {seed}: tracked {}/{}, {} id switches, {} false tracks in {} frames",
        sc.tracked, sc.in_view, sc.switches, sc.false_tracks, sc.frames
    );
    sc
}

/// Seeds 1–13 and 17 on both cores, scored together (`TRACK_SEEDS=3,11` picks others).
#[test]
fn players_followed_on_rendered_sequences() {
    let svm = LinearSvm::default_people();
    let seeds: Vec<u64> = std::env::var("TRACK_SEEDS")
        .map_or((1..=13).chain([17]).collect(), |s| {
            s.split(',').filter_map(|x| x.parse().ok()).collect()
        });
    let half = seeds.len().div_ceil(2).max(1);
    let scores: Vec<Score> = std::thread::scope(|s| {
        let handles: Vec<_> = seeds
            .chunks(half)
            .map(|chunk| {
                let svm = &svm;
                s.spawn(move || {
                    chunk
                        .iter()
                        .map(|&seed| score_sequence(seed, svm))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("worker"))
            .collect()
    });
    let mut errors: Vec<f64> = scores.iter().flat_map(|s| s.errors.clone()).collect();
    let sum = |f: fn(&Score) -> usize| scores.iter().map(f).sum::<usize>();
    let (in_view, tracked, switches, false_tracks, n_frames) = (
        sum(|s| s.in_view),
        sum(|s| s.tracked),
        sum(|s| s.switches),
        sum(|s| s.false_tracks),
        sum(|s| s.frames),
    );
    errors.sort_by(f64::total_cmp);
    let q = |f: f64| errors[((errors.len() - 1) as f64 * f).round() as usize];
    let share = tracked as f64 / in_view as f64;
    println!(
        "tracked {tracked}/{in_view} person-frames ({:.1} %), feet error median {:.1} cm, 90th {:.1} cm, {switches} id switches, {false_tracks} false tracks in {n_frames} frames",
        100.0 * share,
        100.0 * q(0.5),
        100.0 * q(0.9)
    );
    // Bounds a little above today's figures (which BENCHMARKS.md sets against the issue's
    // targets): a regression fails.
    assert!(share >= 0.98, "tracked {share}");
    assert!(q(0.5) <= 0.10, "feet median {}", q(0.5));
    assert!(q(0.9) <= 0.22, "feet 90th {}", q(0.9));
    assert!(switches <= 2, "{switches} id switches");
    assert!(
        false_tracks as f64 <= 0.02 * n_frames as f64,
        "{false_tracks} false tracks in {n_frames} frames"
    );
}

/// A person standing still (there since the first frame, so part of the background model) is
/// looked at by the detector only on its turn, every `detector_every` frames, between the
/// whole-frame searches; it keeps one id and stays where it stands, at rest.
#[test]
fn people_at_rest_are_looked_at_on_their_turn() {
    let svm = LinearSvm::default_people();
    let (mut scene, path) = sequence(3, 30);
    let cfg = TrackerConfig::default();
    let mut tracker = PlayerTracker::new(scene.camera, cfg);
    // Both players stand where the sequence starts them.
    for (i, p) in path[0].iter().enumerate() {
        scene.players[i].feet_m = *p;
    }
    let img = render(&scene);
    let (mut crops, mut crop_frames) = (0usize, 0usize);
    let mut ids = std::collections::BTreeSet::new();
    for k in 0..30u64 {
        let people = tracker.step(&img, 1.0 / 15.0, &svm);
        if k >= 2 {
            assert_eq!(people.len(), 2, "frame {k}: {people:?}");
            for truth in &path[0] {
                let d = people
                    .iter()
                    .map(|p| CourtPoint::new(p.feet_court_m[0], p.feet_court_m[1]).distance(*truth))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    d < 0.3,
                    "frame {k}: nobody within 0.3 m of {truth:?} ({d} m)"
                );
            }
            ids.extend(people.iter().map(|p| p.id));
            // Between the detector's turns they stay put: the filter does not run on.
            for p in people.iter().filter(|_| k >= 5) {
                let v = p.velocity_mps[0].hypot(p.velocity_mps[1]);
                assert!(v < 0.3, "frame {k}: id {} moves at {v:.2} m/s", p.id);
            }
        }
        if k >= 3 && !k.is_multiple_of(cfg.full_search_every) {
            crops += tracker.crops_searched();
            crop_frames += 1;
        }
    }
    assert_eq!(ids.len(), 2, "ids {ids:?}");
    let per_track = crops as f64 / (2 * crop_frames) as f64;
    println!("at rest: {crops} crops searched over {crop_frames} frames for 2 people ({per_track:.2} per person-frame)");
    assert!(
        per_track <= 1.0 / cfg.detector_every as f64 + 0.05,
        "{per_track} crops per person-frame"
    );
}
