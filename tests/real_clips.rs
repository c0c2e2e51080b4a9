//! The players of the three broadcast clips in `../shared/scenes/real_video` (15 fps, 1920×1080),
//! followed by `ballboy track --json` as a user runs it (the first frame calibrated, the camera
//! followed as it pans). Nothing is annotated: each half of the court has one player, so the
//! test asks that one id follows the player of each half from the clip's first frames to its
//! last, and that no other id stands in that half for long (a second track on a player, or one
//! that took over their id, would). Where the feet are is checked by eye on the overlays
//! (BENCHMARKS.md).

mod common;

use std::collections::BTreeMap;
use std::process::Command;

/// A player's half: the near one (x > 0, the camera's side) or the far one, at most 7 m across
/// (the chair umpire, the line judges and the ball kids on the sides stand further out).
fn half(x: f64, y: f64) -> Option<usize> {
    (y.abs() <= 7.0).then_some(usize::from(x < 0.0))
}

/// A followed person on one frame: `(frame, id, x, y)`, the feet in court metres.
type Sighting = (u64, u64, f64, f64);

/// Every reported frame's sightings, and the number of frames.
fn tracked(clip: &str) -> Option<(Vec<Sighting>, u64)> {
    let dir = common::shared(&format!("scenes/real_video/{clip}"))?;
    let out = Command::new(env!("CARGO_BIN_EXE_ballboy"))
        .args(["track", "--json", "--source"])
        .arg(&dir)
        .output()
        .expect("run ballboy track");
    assert!(
        out.status.success(),
        "{clip}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut rows = Vec::new();
    let mut frames = 0;
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let v: serde_json::Value = serde_json::from_str(line).expect("a JSON line");
        let Some(n) = v["frame"].as_u64() else {
            continue;
        };
        frames = frames.max(n + 1);
        for p in v["players"].as_array().expect("players") {
            let id = p["id"].as_u64().expect("id");
            let g = &p["feet_court_m"];
            let (x, y) = (g[0].as_f64().expect("x"), g[1].as_f64().expect("y"));
            rows.push((n, id, x, y));
        }
    }
    Some((rows, frames))
}

/// The clip's player of each half: an id in that half on every frame from at most `by` to the
/// last, and no other id in that half on more than 15 frames (1 s).
fn both_players_followed(clip: &str, by: [u64; 2]) {
    let Some((rows, frames)) = tracked(clip) else {
        return;
    };
    for (h, name) in ["near", "far"].into_iter().enumerate() {
        // Each id's frames in this half.
        let mut seen: BTreeMap<u64, Vec<u64>> = BTreeMap::new();
        for &(n, id, x, y) in &rows {
            if half(x, y) == Some(h) {
                seen.entry(id).or_default().push(n);
            }
        }
        let player = seen.iter().find(|(_, f)| {
            let from = f.first().copied().unwrap_or(u64::MAX);
            from <= by[h] && f.len() as u64 == frames - from
        });
        let Some((&id, f)) = player else {
            panic!(
                "{clip}: nobody followed on the {name} half from frame {} to the end: {seen:?}",
                by[h]
            );
        };
        println!(
            "{clip}: {name} player id {id}, frames {}–{}",
            f[0],
            frames - 1
        );
        for (other, f) in seen.iter().filter(|(o, _)| **o != id) {
            assert!(
                f.len() <= 15,
                "{clip}: id {other} stands on the {name} half on {} frames besides the player",
                f.len()
            );
        }
    }
}

/// Miami (54 frames): the near player lunges and runs along the sideline in a white shirt and
/// dark grey shorts from the first frame.
#[test]
fn miami_players_followed() {
    both_players_followed("artlabss_broadcast_miami-hard-blue", [1, 3]);
}

/// Rome (62 frames, the camera pans and zooms over frames 42–60): the near player runs out of
/// the frame's bottom and back (his track coasts meanwhile).
#[test]
fn rome_players_followed() {
    both_players_followed("artlabss_broadcast_rome-clay", [3, 1]);
}

/// Shanghai (47 frames): the far player's wide stance gives a window on each leg.
#[test]
fn shanghai_players_followed() {
    both_players_followed("artlabss_broadcast_shanghai-hard-purple", [1, 1]);
}
