//! The closed loop end to end: rendered frames at 30 fps of simulated time, calibration and ball
//! detection on the first frame, marker tracking, GA planning, and the EV3 protocol over a real
//! pseudo-terminal to the simulated brick through the serial code.

use ballboy::link::{open_serial, PtyBrick};
use ballboy::robot::brick::Brick;
use ballboy::sim::closed_loop::{run, Faults, SimOptions, SimReport};
use std::time::Duration;

fn try_simulate(opts: &SimOptions) -> Result<SimReport, String> {
    let sim = PtyBrick::spawn().expect("pty");
    let link = open_serial(sim.path(), Duration::from_millis(100)).expect("open the pty");
    let mut brick = Brick::new(link);
    run(opts, &mut brick, &sim).map_err(|e| e.to_string())
}

fn simulate(opts: &SimOptions) -> SimReport {
    try_simulate(opts).unwrap_or_else(|e| panic!("seed {}: {e}", opts.seed))
}

/// Run the 50 seeded scenes with `faults` on two threads and check them: at least 48 pick the
/// ball up within 10 cm and bring it back, no true keep-out is ever entered, the people are
/// tracked (players come from the tracker only; the truth scores), and every timed stop came
/// within 200 ms of its cause.
fn fifty_retrievals(faults: Faults) {
    let seeds: Vec<u64> = (1..=50).collect();
    let reports: Vec<(u64, Result<SimReport, String>)> = std::thread::scope(|s| {
        let handles: Vec<_> = seeds
            .chunks(25)
            .map(|chunk| {
                s.spawn(move || {
                    chunk
                        .iter()
                        .map(|&seed| {
                            let opts = SimOptions {
                                seed,
                                faults,
                                ..SimOptions::default()
                            };
                            (seed, try_simulate(&opts))
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("worker"))
            .collect()
    });
    let mut ok = 0;
    let (mut pickups, mut track, mut heading, mut durations) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut people, mut shares, mut stop_ms) = (Vec::new(), Vec::new(), Vec::new());
    for (seed, r) in &reports {
        let r = match r {
            Ok(r) => r,
            Err(e) => {
                println!("seed {seed:2}: failed to start: {e}");
                continue;
            }
        };
        let good = r.reached && r.returned && r.pickup_error_m.is_some_and(|e| e <= 0.10);
        ok += usize::from(good);
        let timed: Vec<(String, f64)> = r
            .stops
            .iter()
            .filter_map(|s| s.stopped_after_ms.map(|m| (s.reason.clone(), m.round())))
            .collect();
        println!(
            "seed {seed:2}: reached {} returned {} pickup {:?} clearance {:?} {:.1} s track {:?} heading {:?} people {:?} in {:?} stops {} timed {timed:?} {:?}",
            r.reached,
            r.returned,
            r.pickup_error_m.map(|e| (e * 1000.0).round() / 1000.0),
            r.min_clearance_m.map(|c| (c * 100.0).round() / 100.0),
            r.duration_s,
            r.tracking_error_median_m.map(|e| (e * 1000.0).round() / 1000.0),
            r.heading_error_median_deg.map(|e| (e * 10.0).round() / 10.0),
            r.player_tracking_error_median_m.map(|e| (e * 100.0).round() / 100.0),
            r.players_tracked_share.map(|e| (e * 1000.0).round() / 1000.0),
            r.stops.len(),
            r.failure
        );
        assert!(
            r.min_clearance_m.is_none_or(|c| c >= 0.0),
            "seed {seed}: keep-out entered ({:?})",
            r.min_clearance_m
        );
        pickups.extend(r.pickup_error_m);
        track.extend(r.tracking_error_median_m);
        heading.extend(r.heading_error_median_deg);
        people.extend(r.player_tracking_error_median_m);
        shares.extend(r.players_tracked_share);
        stop_ms.extend(timed.iter().map(|t| t.1));
        durations.push(r.duration_s);
    }
    let med = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let worst = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    println!(
        "{ok}/50 retrieved; pickup median {:.3} m; tracking median {:.3} m, heading {:.1}°; duration median {:.1} s; people: feet error median of the runs' medians {:.3} m, tracked in {:.1} % of player-frames at worst; slowest timed stop {:.0} ms of {}",
        med(&mut pickups),
        med(&mut track),
        med(&mut heading),
        med(&mut durations),
        med(&mut people),
        100.0 * shares.iter().copied().fold(1.0, f64::min),
        worst(&stop_ms),
        stop_ms.len()
    );
    assert!(ok >= 48, "only {ok}/50 retrievals");
    assert!(med(&mut track) <= 0.05, "tracking median");
    assert!(med(&mut heading) <= 5.0, "heading median");
    assert!(med(&mut people) <= 0.15, "people feet median");
    assert!(
        shares.iter().all(|&s| s >= 0.95),
        "a run's players tracked in under 95 % of the frames"
    );
    assert!(
        worst(&stop_ms) <= 200.0,
        "a stop after {} ms",
        worst(&stop_ms)
    );
}

/// 50 seeded scenes (random viewpoint, surface, standing players). The core is the same with
/// and without the GUI, so the README's test command runs these 50 retrievals (about ten
/// minutes on two cores, the longest test of `.ci/run`) once, in its default-feature half.
#[test]
#[cfg_attr(
    not(feature = "gui"),
    ignore = "run once, in the default-feature half of scripts/test.sh"
)]
fn fifty_seeded_retrievals() {
    fifty_retrievals(Faults::default());
}

/// A cut link, a one-second camera blackout and a player walking onto the path: each stops the
/// wheels within 200 ms of simulated time, and the retrieval still finishes.
#[test]
fn faults_stop_the_robot_in_time() {
    let opts = SimOptions {
        seed: 1,
        faults: Faults {
            link_cut: true,
            blackout: true,
            player_walks: true,
        },
        ..SimOptions::default()
    };
    let r = simulate(&opts);
    println!("{}", serde_json::to_string_pretty(&r).unwrap());
    for reason in ["link_lost", "tracking_lost", "player_in_path"] {
        let s = r
            .stops
            .iter()
            .find(|s| s.reason == reason && s.stopped_after_ms.is_some())
            .unwrap_or_else(|| panic!("no timed {reason} stop in {:?}", r.stops));
        let ms = s.stopped_after_ms.unwrap_or(f64::INFINITY);
        assert!(ms <= 200.0, "{reason}: stopped after {ms:.0} ms");
    }
    assert!(r.reached && r.returned, "{:?}", r.failure);
    assert!(
        r.min_clearance_m.is_none_or(|c| c >= 0.0),
        "keep-out entered"
    );
}

/// Live frames (a folder played at 30 fps) with the simulated brick: the mission drives, and when
/// the frames go black the wheels are stopped within 200 ms; the end of the frames stops them too.
#[test]
fn live_frames_from_a_folder() {
    use ballboy::live::{run_live, LiveOptions};
    use ballboy::sim::closed_loop::scenario;
    use ballboy::sim::render::render;
    use ballboy::source::{open, SourceSpec};
    let sc = scenario(4, 1280, 720, 2.0, 3.0).expect("scenario");
    let mut scene = sc.scene.clone();
    scene.robot = Some(sc.start);
    let img = render(&scene);
    let dir = std::env::temp_dir().join(format!("ballboy-live-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let black = image::RgbImage::new(1280, 720);
    for k in 0..24 {
        let f = if k < 15 { &img } else { &black };
        f.save(dir.join(format!("f{k:03}.png"))).unwrap();
    }
    let mut src = open(&SourceSpec::parse(&format!("{}@30", dir.display())).unwrap()).unwrap();
    let sim = PtyBrick::spawn().unwrap();
    let link = open_serial(sim.path(), Duration::from_millis(100)).unwrap();
    let mut brick = Brick::new(link);
    let r = run_live(src.as_mut(), &mut brick, &LiveOptions::default()).expect("live run");
    println!("{}", serde_json::to_string_pretty(&r).unwrap());
    assert!(r.frames >= 24, "every frame processed");
    assert!(r.commands_sent > 15, "drove");
    let lost = r
        .stops
        .iter()
        .find(|s| s.reason == "tracking_lost")
        .expect("a tracking stop");
    // Frame 16 is the first black one: the stop comes within three frames (90 ms at 30 fps).
    assert!(
        (16..=19).contains(&lost.frame),
        "stopped on frame {}",
        lost.frame
    );
    assert!(r
        .failure
        .as_deref()
        .is_some_and(|f| f.contains("end of the frames")));
    assert!(sim.wait_frames(r.commands_sent as usize - 1, Duration::from_secs(2)));
    assert_eq!(sim.brick().output_power(1), 0, "wheels stopped");
    assert_eq!(sim.brick().output_power(2), 0, "wheels stopped");
    std::fs::remove_dir_all(&dir).unwrap();
}
