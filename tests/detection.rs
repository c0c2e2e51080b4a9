//! Ball detection on rendered scenes, placed on the court with the *fitted* calibration.

mod common;

use ballboy::calibration::{analyze, CalibrationOptions};
use ballboy::sim::{render, RandomSceneOptions, Scene};
use ballboy::vision::ball::{detect_balls, BallOptions};
use ballboy::vision::hog::LinearSvm;
use ballboy::vision::people::{detect_players, PlayerOptions};

fn pct(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() as f64 - 1.0) * p).round() as usize]
}

/// 60 rendered scenes: the ball is found in ≥ 95 % of the scenes where it is ≥ 4 px across, with a
/// ground error median ≤ 3 cm and 90th percentile ≤ 8 cm.
#[test]
fn ball_on_rendered_scenes_60() {
    let sizes = [(1280, 720), (1600, 900), (1920, 1080), (2304, 1536)];
    let (mut eligible, mut found, mut errs) = (0, 0, Vec::new());
    for k in 0..60u32 {
        let (w, h) = sizes[(k % 4) as usize];
        let scene = Scene::random(u64::from(k) + 301, w, h, RandomSceneOptions::default());
        let truth = scene.truth();
        let Some(tb) = truth.balls.first() else {
            continue;
        };
        if tb.radius_px < 2.0 {
            continue;
        }
        eligible += 1;
        let img = render(&scene);
        let a = analyze(&img, &CalibrationOptions::default());
        let cam = a.calibration.as_ref().ok().map(|c| c.camera);
        let balls = detect_balls(&img, cam.as_ref(), &BallOptions::default());
        let Some(b) = balls.first() else {
            let none = detect_balls(&img, None, &BallOptions::default());
            let near = none
                .iter()
                .find(|b| (b.pixel[0] - tb.pixel[0]).hypot(b.pixel[1] - tb.pixel[1]) < 4.0);
            let c = img
                .get_pixel(tb.pixel[0].round() as u32, tb.pixel[1].round() as u32)
                .0;
            eprintln!("scene {k}: ball (r {:.1} px) not found; without camera {near:?}; centre {:?} hsv {:?}; cal {}", tb.radius_px, c, ballboy::vision::ball::hsv(c), cam.is_some());
            continue;
        };
        let dp = (b.pixel[0] - tb.pixel[0]).hypot(b.pixel[1] - tb.pixel[1]);
        if dp > 3.0 * tb.radius_px.max(1.0) {
            eprintln!("scene {k}: best region {dp:.1} px from the ball");
            continue;
        }
        found += 1;
        if let Some(g) = b.court_m {
            errs.push((g[0] - tb.court_m[0]).hypot(g[1] - tb.court_m[1]));
        }
    }
    let (e50, e90) = (pct(&mut errs, 0.5), pct(&mut errs, 0.9));
    eprintln!(
        "ball: found {found}/{eligible}; ground error median {:.2} cm, 90th {:.2} cm",
        e50 * 100.0,
        e90 * 100.0
    );
    assert!(found * 100 >= eligible * 95, "found {found}/{eligible}");
    assert!(e50 <= 0.03 && e90 <= 0.08, "ground errors {e50} / {e90}");
}

/// The independent renderer's scenes: the ball per image where it is ≥ 4 px across.
#[test]
fn ball_on_shared_scenes() {
    let Some(names) = common::synthetic_scenes() else {
        return;
    };
    let (mut eligible, mut found, mut errs) = (0, 0, Vec::new());
    for p in &names {
        let t: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(p.with_extension("json")).unwrap())
                .unwrap();
        let (Some(bpx), Some(bm)) = (t["ball_px"].as_array(), t["ball_court_m"].as_array()) else {
            continue;
        };
        let bpx = [bpx[0].as_f64().unwrap(), bpx[1].as_f64().unwrap()];
        let bm = [bm[0].as_f64().unwrap(), bm[1].as_f64().unwrap()];
        let pos: Vec<f64> = serde_json::from_value(t["camera"]["position_m"].clone()).unwrap();
        let f = t["camera"]["focal_px"].as_f64().unwrap();
        let d = ((pos[0] - bm[0]).powi(2) + (pos[1] - bm[1]).powi(2) + (pos[2] - 0.0335).powi(2))
            .sqrt();
        let r_px = f * 0.0335 / d;
        let img = image::open(p).unwrap().to_rgb8();
        let a = analyze(&img, &CalibrationOptions::default());
        let cam = a.calibration.as_ref().ok().map(|c| c.camera);
        let balls = detect_balls(&img, cam.as_ref(), &BallOptions::default());
        let best = balls
            .first()
            .filter(|b| (b.pixel[0] - bpx[0]).hypot(b.pixel[1] - bpx[1]) < 3.0 * r_px.max(1.0));
        let name = p.file_name().unwrap().to_string_lossy();
        match best.and_then(|b| b.court_m) {
            Some(g) => {
                let e = (g[0] - bm[0]).hypot(g[1] - bm[1]);
                eprintln!(
                    "{name}: ball r {r_px:.1} px found, ground error {:.2} cm",
                    e * 100.0
                );
                if r_px >= 2.0 {
                    found += 1;
                    errs.push(e);
                }
            }
            None => eprintln!("{name}: ball r {r_px:.1} px not found"),
        }
        if r_px >= 2.0 {
            eligible += 1;
        }
    }
    eprintln!("shared: ball found {found}/{eligible} (≥ 4 px across)");
    // 13/13 measured (the four smallest through the contrast stage).
    assert!(found * 100 >= eligible * 95, "found {found}/{eligible}");
    if !errs.is_empty() {
        let e50 = pct(&mut errs, 0.5);
        assert!(e50 <= 0.03, "ground error median {e50}");
    }
}

/// Real photos with a known ball: the iPhone corner photo 17 (ball near (856, 572), about 6 px
/// across, on a line in tree shade) and the Roboflow broadcast frames 28–31 (annotated boxes).
/// A ball counts as found when a reported ball's centre lies within 3 px of its box; its rank is
/// printed. 17, 29 and 31 are asserted (measured ranks 1, 2, 2: in 29 and 31 the score panel's
/// yellow serve dot, a perfect optic-yellow disc over the run-off, ranks first); 28 (a pale bump
/// on the baseline) and 30 (a faint streak) are reported only.
#[test]
fn ball_on_real_photos() {
    let Some(dir) = common::real_photos_dir() else {
        return;
    };
    let mut jobs: Vec<(String, [f64; 4])> = vec![(
        "17_courtcam_iphone_corner-standing_green-hard_ball-players.jpg".into(),
        [856.0, 572.0, 6.0, 6.0],
    )];
    for n in ["28", "29", "30", "31"] {
        let Some(img) = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(Result::ok)
            .map(|e| e.file_name().to_string_lossy().to_string())
            .find(|f| f.starts_with(n) && f.ends_with(".jpg"))
        else {
            panic!("no image {n}");
        };
        let yolo = std::fs::read_to_string(dir.join(img.replace(".jpg", ".yolo.txt"))).unwrap();
        let v: Vec<f64> = yolo
            .split_whitespace()
            .skip(1)
            .map(|x| x.parse().unwrap())
            .collect();
        jobs.push((
            img,
            [v[0] * 1280.0, v[1] * 720.0, v[2] * 1280.0, v[3] * 720.0],
        ));
    }
    let mut ranks = std::collections::BTreeMap::new();
    for (file, [cx, cy, bw, bh]) in jobs {
        let img = image::open(dir.join(&file)).unwrap().to_rgb8();
        let a = analyze(&img, &CalibrationOptions::default());
        let cam = a.calibration.as_ref().ok().map(|c| c.camera);
        let balls = detect_balls(&img, cam.as_ref(), &BallOptions::default());
        let off_box = |b: &ballboy::vision::ball::Ball| {
            let dx = ((b.pixel[0] - cx).abs() - bw / 2.0).max(0.0);
            let dy = ((b.pixel[1] - cy).abs() - bh / 2.0).max(0.0);
            dx.hypot(dy)
        };
        let rank = balls.iter().position(|b| off_box(b) <= 3.0);
        match rank {
            Some(r) => eprintln!(
                "{}: ball found, rank {} of {}, at ({:.1}, {:.1}), {:.1} px off the box",
                &file[..2],
                r + 1,
                balls.len(),
                balls[r].pixel[0],
                balls[r].pixel[1],
                off_box(&balls[r])
            ),
            None => eprintln!("{}: ball not found ({} others)", &file[..2], balls.len()),
        }
        ranks.insert(file[..2].to_string(), rank);
    }
    for n in ["17", "28", "29", "30", "31"] {
        let r = ranks[n];
        assert!(r.is_some_and(|r| r < 3), "image {n}: ball rank {r:?}");
    }
}

/// Paint a flying ball's motion streak into `img`: a bar `len_px` long and `width_px` wide (soft
/// edged) along `dir` through `c`, the ground blended with a pale broadcast ball by
/// `share` (about the ball's diameter over the bar's length: each pixel sees it that share of
/// the exposure).
fn paint_streak(
    img: &mut image::RgbImage,
    c: [f64; 2],
    dir: [f64; 2],
    len_px: f64,
    width_px: f64,
    share: f64,
) {
    let ball = [200.0, 235.0, 255.0];
    let (x0, x1) = ((c[0] - len_px) as u32, (c[0] + len_px) as u32);
    let (y0, y1) = ((c[1] - len_px) as u32, (c[1] + len_px) as u32);
    for y in y0..=y1 {
        for x in x0..=x1 {
            let (dx, dy) = (f64::from(x) - c[0], f64::from(y) - c[1]);
            let along = (dx * dir[0] + dy * dir[1]).abs();
            let across = (-dx * dir[1] + dy * dir[0]).abs();
            let cover = (0.5 + len_px / 2.0 - along).clamp(0.0, 1.0)
                * (0.5 + width_px / 2.0 - across).clamp(0.0, 1.0);
            if cover > 0.0 {
                let p = img.get_pixel_mut(x, y);
                for (c, b) in p.0.iter_mut().zip(ball) {
                    let g = f64::from(*c);
                    *c = (g + cover * share * (b - g)).round() as u8;
                }
            }
        }
    }
}

/// A rendered 1920×1080 blue hard court seen from behind a baseline, without balls (with the net
/// and a player when `net`): its true camera and image.
fn empty_hard_court_from_behind(
    seed: u64,
    net: bool,
) -> (ballboy::camera::Camera, image::RgbImage) {
    use ballboy::sim::{Surface, Viewpoint};
    let opts = RandomSceneOptions {
        surface: Some(Surface::HardBlue),
        viewpoint: Some(Viewpoint::Behind),
        net_and_player: Some(net),
        balls: Some(0),
        robot: Some(false),
    };
    let scene = Scene::random(seed, 1920, 1080, opts);
    (scene.camera, render(&scene))
}

/// A served ball's faint motion streak on an empty hard court (what broadcast frame 30 shows)
/// is found with the camera, at the streak's centre; not without a camera (nothing says how big
/// a ball is there), not with the streak threshold raised to the full one, and not when the same
/// streak lies along a court line.
#[test]
fn motion_streak_found() {
    use ballboy::court::CourtPoint;
    use ballboy::world::BALL_RADIUS_M;
    let (cam, clean) = empty_hard_court_from_behind(11, false);
    let streak_at = |p: CourtPoint| {
        let q = cam.project([p.x, p.y, BALL_RADIUS_M]).unwrap();
        let dist = ((p.x - cam.position_m[0]).powi(2)
            + (p.y - cam.position_m[1]).powi(2)
            + (BALL_RADIUS_M - cam.position_m[2]).powi(2))
        .sqrt();
        let diameter = 2.0 * cam.focal_px * BALL_RADIUS_M / dist;
        (q, diameter)
    };
    let found_near = |img: &image::RgbImage,
                      cam: Option<&ballboy::camera::Camera>,
                      o: &BallOptions,
                      c: [f64; 2]| {
        detect_balls(img, cam, o)
            .into_iter()
            .find(|b| (b.pixel[0] - c[0]).hypot(b.pixel[1] - c[1]) <= 2.0)
    };
    // Behind the near service line, away from every line, rising to the right.
    let (q, d) = streak_at(CourtPoint::new(9.0, 2.0));
    eprintln!(
        "streak at ({:.1}, {:.1}), ball diameter {d:.1} px",
        q.u, q.v
    );
    assert!((2.5..8.0).contains(&d), "ball diameter {d}");
    let dir = [0.3f64.cos(), -(0.3f64.sin())];
    // Faint: 85 levels of R + G + B over the ground, under the contrast stage's 100 (a ball
    // darker than white, three diameters long).
    let g = clean.get_pixel(q.u.round() as u32, q.v.round() as u32).0;
    let share = 85.0 / (690.0 - g.iter().map(|&c| f64::from(c)).sum::<f64>());
    let mut img = clean.clone();
    paint_streak(&mut img, [q.u, q.v], dir, 3.0 * d, d, share);
    let defaults = BallOptions::default();
    let b = found_near(&img, Some(&cam), &defaults, [q.u, q.v]).expect("streak found");
    eprintln!("found {b:?}");
    assert!(b.score > 0.05 && b.score < 0.5, "{b:?}");
    assert!(found_near(&img, None, &defaults, [q.u, q.v]).is_none());
    let no_streaks = BallOptions {
        streak_bright: defaults.contrast_bright,
        ..defaults
    };
    assert!(found_near(&img, Some(&cam), &no_streaks, [q.u, q.v]).is_none());
    // The same streak along the near service line (x = 6.4) is a piece of that line.
    let (a, _) = streak_at(CourtPoint::new(6.4, 1.5));
    let (b2, _) = streak_at(CourtPoint::new(6.4, 2.5));
    let (du, dv) = (b2.u - a.u, b2.v - a.v);
    let n = du.hypot(dv);
    let mut on_line = clean.clone();
    let (q2, d2) = streak_at(CourtPoint::new(6.4, 2.0));
    paint_streak(
        &mut on_line,
        [q2.u, q2.v],
        [du / n, dv / n],
        3.5 * d2,
        d2,
        1.0 / 3.5,
    );
    assert!(found_near(&on_line, Some(&cam), &defaults, [q2.u, q2.v]).is_none());
}

/// A pale ball just over the net's top tape (what broadcast frame 28 shows: a ball crossing the
/// net, seen from behind a baseline) is found there; the same scene without it reports nothing
/// on the tape.
#[test]
fn ball_over_the_net_found() {
    use ballboy::court::{NET_HEIGHT_CENTRE_M, NET_HEIGHT_POST_M, NET_POST_Y_M};
    use ballboy::world::BALL_RADIUS_M;
    let (cam, clean) = empty_hard_court_from_behind(5, true);
    let y: f64 = -1.7;
    let z =
        NET_HEIGHT_CENTRE_M + (NET_HEIGHT_POST_M - NET_HEIGHT_CENTRE_M) * y.abs() / NET_POST_Y_M;
    // The ball's centre a radius above the tape.
    let q = cam.project([0.0, y, z + BALL_RADIUS_M]).unwrap();
    let dist = (cam.position_m[0].powi(2)
        + (y - cam.position_m[1]).powi(2)
        + (z - cam.position_m[2]).powi(2))
    .sqrt();
    let r = cam.focal_px * BALL_RADIUS_M / dist;
    eprintln!(
        "ball over the net at ({:.1}, {:.1}), radius {r:.1} px",
        q.u, q.v
    );
    let mut img = clean.clone();
    let ball = [200.0, 235.0, 255.0];
    for v in (q.v - r - 2.0) as u32..=(q.v + r + 2.0) as u32 {
        for u in (q.u - r - 2.0) as u32..=(q.u + r + 2.0) as u32 {
            let d = (f64::from(u) - q.u).hypot(f64::from(v) - q.v);
            let cover = (r + 0.5 - d).clamp(0.0, 1.0);
            let p = img.get_pixel_mut(u, v);
            for (c, b) in p.0.iter_mut().zip(ball) {
                *c = (f64::from(*c) + cover * (b - f64::from(*c))).round() as u8;
            }
        }
    }
    let near = |img: &image::RgbImage| {
        detect_balls(img, Some(&cam), &BallOptions::default())
            .into_iter()
            .find(|b| (b.pixel[0] - q.u).hypot(b.pixel[1] - q.v) <= 2.0 + r)
    };
    let b = near(&img).expect("ball over the net found");
    eprintln!("found {b:?}");
    assert!(b.score < 0.5, "{b:?}");
    assert!(near(&clean).is_none());
}

/// One rendered scene with a player: (players in truth, found, false detections, feet errors).
fn players_in_scene(k: u32, svm: &LinearSvm) -> (usize, usize, usize, Vec<f64>) {
    let sizes = [(1280, 720), (1600, 900), (1920, 1080), (2304, 1536)];
    let (w, h) = sizes[(k % 4) as usize];
    let opts = RandomSceneOptions {
        net_and_player: Some(true),
        ..Default::default()
    };
    let scene = Scene::random(u64::from(k) + 301, w, h, opts);
    let truth = scene.truth();
    let img = render(&scene);
    let a = analyze(&img, &CalibrationOptions::default());
    let cam = a.calibration.as_ref().ok().map(|c| c.camera);
    let ps = detect_players(&img, cam.as_ref(), svm, &PlayerOptions::default());
    let near = |p: &ballboy::vision::people::Player, t: &ballboy::sim::scene::TruthPlayer| {
        (p.feet_px[0] - t.feet_px[0]).abs() < t.bbox_px[2].max(10.0)
            && (p.feet_px[1] - t.feet_px[1]).abs() < t.bbox_px[3] * 0.3
    };
    let (mut found, mut errs) = (0, Vec::new());
    for t in &truth.players {
        if let Some(p) = ps.iter().find(|p| near(p, t)) {
            found += 1;
            if let Some(g) = p.feet_court_m {
                errs.push((g[0] - t.feet_court_m[0]).hypot(g[1] - t.feet_court_m[1]));
            }
        }
    }
    let falses = ps
        .iter()
        .filter(|p| !truth.players.iter().any(|t| near(p, t)))
        .count();
    (truth.players.len(), found, falses, errs)
}

/// 60 rendered scenes with a player, the geometry-aware search with the fitted calibration.
/// Issue targets: found ≥ 90 %, feet error median ≤ 15 cm and 90th ≤ 30 cm, false ≤ 0.1 per
/// image. Measured (BENCHMARKS.md): 53/60, 0.07 false per image, median 9.0 cm, 90th 28.0 cm:
/// the found rate is not met yet (88 %), and the test holds what is reached.
#[test]
fn players_on_rendered_scenes_60() {
    let svm = LinearSvm::default_people();
    let results: Vec<_> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..2u32)
            .map(|part| {
                let svm = &svm;
                s.spawn(move || {
                    (0..60u32)
                        .filter(|k| k % 2 == part)
                        .map(|k| players_in_scene(k, svm))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        hs.into_iter().flat_map(|h| h.join().unwrap()).collect()
    });
    let total: usize = results.iter().map(|r| r.0).sum();
    let found: usize = results.iter().map(|r| r.1).sum();
    let falses: usize = results.iter().map(|r| r.2).sum();
    let mut errs: Vec<f64> = results.into_iter().flat_map(|r| r.3).collect();
    let (e50, e90) = (pct(&mut errs, 0.5), pct(&mut errs, 0.9));
    eprintln!(
        "players: found {found}/{total}, {falses} false in 60 images, feet error median {:.1} cm, 90th {:.1} cm",
        e50 * 100.0,
        e90 * 100.0
    );
    // The acceptance figures: found ≥ 90 %, ≤ 0.1 false per image (measured 56/60, 1 false).
    assert!(found * 100 >= total * 90, "found {found}/{total}");
    assert!(falses <= 6, "{falses} false players in 60 images");
    assert!(e50 <= 0.15, "feet error median {e50}");
    assert!(e90 <= 0.30, "feet error 90th percentile {e90}");
}

/// The independent renderer's scenes: the player per image.
#[test]
fn players_on_shared_scenes() {
    let Some(dir) = common::shared("scenes/synthetic") else {
        return;
    };
    let svm = LinearSvm::default_people();
    let (mut n, mut found, mut falses, mut errs) = (0, 0, 0, Vec::new());
    for k in 0..13 {
        let p = dir.join(format!("dev{k:03}.jpg"));
        let Ok(text) = std::fs::read_to_string(p.with_extension("json")) else {
            continue;
        };
        let t: serde_json::Value = serde_json::from_str(&text).unwrap();
        let Some(want) = t["player_feet_court_m"].as_array() else {
            continue;
        };
        let want = [want[0].as_f64().unwrap(), want[1].as_f64().unwrap()];
        n += 1;
        let img = image::open(&p).unwrap().to_rgb8();
        let a = analyze(&img, &CalibrationOptions::default());
        let cam = a.calibration.as_ref().ok().map(|c| c.camera);
        let ps = detect_players(&img, cam.as_ref(), &svm, &PlayerOptions::default());
        let errs_here: Vec<f64> = ps
            .iter()
            .filter_map(|p| p.feet_court_m)
            .map(|g| (g[0] - want[0]).hypot(g[1] - want[1]))
            .collect();
        let best = errs_here.iter().copied().fold(f64::INFINITY, f64::min);
        if best < 1.0 {
            found += 1;
            errs.push(best);
            falses += ps.len() - 1;
            eprintln!("dev{k:03}: player found, feet error {:.1} cm", best * 100.0);
        } else {
            falses += ps.len();
            eprintln!(
                "dev{k:03}: player not found ({} other detections)",
                ps.len()
            );
        }
    }
    let e50 = pct(&mut errs, 0.5);
    eprintln!(
        "shared: players found {found}/{n}, {falses} false, feet error median {:.1} cm",
        e50 * 100.0
    );
    // Measured: 13/13, 0 false, median 10.3 cm (see BENCHMARKS.md).
    assert!(found >= 12, "found {found}/{n}");
    assert!(falses <= 1, "{falses} false");
    assert!(e50 <= 0.15, "median {e50}");
}
