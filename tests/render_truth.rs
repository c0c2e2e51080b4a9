//! The renderer's ground truth agrees with its pixels: keypoints land on line paint, balls and
//! players are where the truth says.

use ballboy::camera::ImagePoint;
use ballboy::court::{CourtPoint, LineId};
use ballboy::sim::{render, RandomSceneOptions, Scene};
use ballboy::world::BALL_RADIUS_M;
use image::RgbImage;

fn luma(img: &RgbImage, p: ImagePoint) -> Option<f64> {
    let (u, v) = (p.u.round(), p.v.round());
    if u < 0.0 || v < 0.0 || u >= f64::from(img.width()) || v >= f64::from(img.height()) {
        return None;
    }
    let c = img.get_pixel(u as u32, v as u32).0;
    Some(0.299 * f64::from(c[0]) + 0.587 * f64::from(c[1]) + 0.114 * f64::from(c[2]))
}

/// Pixel width of a painted line of `width_m` at ground point `p`, across direction `dir`.
fn px_per_m(scene: &Scene, p: CourtPoint, dir: (f64, f64)) -> f64 {
    let cam = &scene.camera;
    let a = cam.project_ground(p);
    let b = cam.project_ground(CourtPoint::new(p.x + dir.0 * 0.01, p.y + dir.1 * 0.01));
    match (a, b) {
        (Some(a), Some(b)) => a.distance(b) / 0.01,
        _ => 0.0,
    }
}

/// Check every visible keypoint: the paint at the keypoint (moved half a line width onto the
/// paint of both lines) is clearly brighter than the surface 40 cm further inside the court.
fn check_keypoints(scene: &Scene, img: &RgbImage) -> usize {
    let truth = scene.truth();
    let cam = &scene.camera;
    let mut checked = 0;
    for k in &truth.keypoints {
        let (x, y) = (k.court_m[0], k.court_m[1]);
        if x == 0.0 {
            // On the net line: no painted line there; checked through the sidelines below.
            continue;
        }
        let bw = scene.court.baseline_width_m;
        let lw = scene.court.line_width_m;
        let xw = if x.abs() > 11.0 { bw } else { lw };
        let p_on = CourtPoint::new(x - x.signum() * xw / 2.0, y - y.signum() * lw / 2.0);
        let p_off = CourtPoint::new(
            x - x.signum() * 0.4,
            y - if y == 0.0 { 0.4 } else { y.signum() * 0.4 },
        );
        let wide = px_per_m(scene, p_on, (1.0, 0.0)) * xw >= 2.5
            && px_per_m(scene, p_on, (0.0, 1.0)) * lw >= 2.5;
        let occluded = truth.players.iter().any(|pl| {
            let b = pl.bbox_px;
            k.pixel[0] > b[0] - 5.0
                && k.pixel[0] < b[0] + b[2] + 5.0
                && k.pixel[1] > b[1] - 5.0
                && k.pixel[1] < b[1] + b[3] + 5.0
        });
        if !wide || occluded {
            continue;
        }
        let (Some(on), Some(off)) = (
            cam.project_ground(p_on).and_then(|p| luma(img, p)),
            cam.project_ground(p_off).and_then(|p| luma(img, p)),
        ) else {
            continue;
        };
        assert!(
            on > off + 45.0,
            "seed {} {}x{}: keypoint {} at {:?}: paint {on:.0} vs surface {off:.0}",
            scene.seed,
            cam.width,
            cam.height,
            k.name,
            k.pixel
        );
        checked += 1;
    }
    checked
}

/// The ball's yellow pixels are centred on the truth pixel.
fn check_ball(scene: &Scene, img: &RgbImage) {
    let truth = scene.truth();
    for b in &truth.balls {
        if b.radius_px < 2.0 {
            continue;
        }
        let r = (b.radius_px * 2.0 + 3.0).ceil() as i64;
        let (cu, cv) = (b.pixel[0].round() as i64, b.pixel[1].round() as i64);
        let (mut n, mut su, mut sv) = (0.0, 0.0, 0.0);
        for v in cv - r..=cv + r {
            for u in cu - r..=cu + r {
                if u < 0 || v < 0 || u >= i64::from(img.width()) || v >= i64::from(img.height()) {
                    continue;
                }
                let c = img.get_pixel(u as u32, v as u32).0;
                let (r8, g8, b8) = (f64::from(c[0]), f64::from(c[1]), f64::from(c[2]));
                // Yellow: red and green high, blue low.
                if g8 > 90.0 && r8 > 0.6 * g8 && b8 < 0.45 * g8 {
                    n += 1.0;
                    su += u as f64;
                    sv += v as f64;
                }
            }
        }
        let area = std::f64::consts::PI * b.radius_px * b.radius_px;
        assert!(
            n >= (0.3 * area).max(3.0),
            "seed {}: ball has {n} yellow pixels, expected ~{area:.0}",
            scene.seed
        );
        let (mu, mv) = (su / n, sv / n);
        let err = (mu - b.pixel[0]).hypot(mv - b.pixel[1]);
        assert!(
            err < 0.5 + 0.25 * b.radius_px,
            "seed {}: ball centroid off by {err:.2} px",
            scene.seed
        );
        // And the truth pixel is the projection of a ground point below the ball.
        let g = scene
            .camera
            .back_project(ImagePoint::new(b.pixel[0], b.pixel[1]), BALL_RADIUS_M)
            .unwrap();
        assert!(
            (g[0] - b.court_m[0]).hypot(g[1] - b.court_m[1]) < 1e-6,
            "ball truth consistent"
        );
    }
}

/// With the sun overhead, every pixel a player changes lies in the truth box, and the changes
/// reach down to the truth feet.
fn check_player(scene: &Scene) {
    let mut with = scene.clone();
    with.sun_elevation_deg = 89.9;
    with.noise_sigma = 0.0;
    with.jpeg_quality = None;
    let mut without = with.clone();
    without.players.clear();
    let (a, b) = (render(&with), render(&without));
    let truth = with.truth();
    for p in &truth.players {
        let bb = p.bbox_px;
        let mut vmax = f64::MIN;
        let mut outside = 0;
        let mut changed = 0;
        for (x, y, pa) in a.enumerate_pixels() {
            let pb = b.get_pixel(x, y);
            let d: i32 = (0..3)
                .map(|k| (i32::from(pa.0[k]) - i32::from(pb.0[k])).abs())
                .sum();
            if d > 40 {
                changed += 1;
                let (u, v) = (f64::from(x), f64::from(y));
                if u < bb[0] - 3.0
                    || u > bb[0] + bb[2] + 3.0
                    || v < bb[1] - 3.0
                    || v > bb[1] + bb[3] + 3.0
                {
                    outside += 1;
                }
                vmax = vmax.max(v);
            }
        }
        assert!(
            changed > 50,
            "seed {}: player changed {changed} pixels",
            scene.seed
        );
        assert!(
            outside * 100 <= changed,
            "seed {}: {outside} of {changed} changed pixels outside the box",
            scene.seed
        );
        // The player reaches the ground: the lowest changed pixel lies between the truth feet
        // point and the bottom of the truth box (the shoes stand around the feet point).
        assert!(
            vmax >= p.feet_px[1] - 3.0 && vmax <= bb[1] + bb[3] + 3.0,
            "seed {}: lowest player pixel {vmax} vs feet {} and box bottom {}",
            scene.seed,
            p.feet_px[1],
            bb[1] + bb[3]
        );
    }
}

/// Seeds 1–20 at 1280×720 and 2304×1536: keypoints on paint, balls and players where the truth
/// says.
#[test]
fn truth_matches_pixels_seeds_1_to_20() {
    let mut keypoints_checked = 0;
    for (w, h) in [(1280, 720), (2304, 1536)] {
        for seed in 1..=20 {
            let scene = Scene::random(seed, w, h, RandomSceneOptions::default());
            let img = render(&scene);
            keypoints_checked += check_keypoints(&scene, &img);
            check_ball(&scene, &img);
            if w == 1280 {
                check_player(&scene);
            }
        }
    }
    assert!(
        keypoints_checked > 150,
        "checked {keypoints_checked} keypoints"
    );
}

/// A keypoint's truth pixel is the projection of its court point, and visible lines exist.
#[test]
fn truth_keypoints_are_projections() {
    let scene = Scene::random(3, 1280, 720, RandomSceneOptions::default());
    let t = scene.truth();
    assert!(
        t.keypoints.len() >= 6,
        "{} keypoints visible",
        t.keypoints.len()
    );
    for k in &t.keypoints {
        let p = scene
            .camera
            .project_ground(CourtPoint::new(k.court_m[0], k.court_m[1]))
            .unwrap();
        assert!((p.u - k.pixel[0]).abs() < 1e-9 && (p.v - k.pixel[1]).abs() < 1e-9);
        let h = t.image_from_court.apply(k.court_m).unwrap();
        assert!((h[0] - k.pixel[0]).abs() < 1e-6, "homography agrees");
    }
    assert!(scene.court.line(LineId::NearBaseline).width_m() > 0.0);
}
