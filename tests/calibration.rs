//! Calibration acceptance on ground truth: 60 rendered scenes, the independent renderer's scenes
//! in ../shared/scenes/synthetic, distorted lenses, and the annotated real photos in
//! ../shared/scenes/real.

mod common;

use ballboy::calibration::{analyze, Calibration, CalibrationOptions};
use ballboy::camera::{Homography, ImagePoint};
use ballboy::court::{Court, CourtPoint};
use ballboy::sim::{render, RandomSceneOptions, Scene};

fn pct(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() as f64 - 1.0) * p).round() as usize]
}

/// The median: the middle value, or the mean of the two middle values of an even count
/// (`pct(v, 0.5)` takes the upper of the two, which on a photo's 12 or 14 keypoints reads high).
fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Errors of one calibration against a truth homography: keypoint pixels, and ground metres of a
/// grid over the near half (points visible in the image).
fn errors(cal: &Calibration, truth: &Homography, w: u32, h: u32) -> (Vec<f64>, Vec<f64>) {
    let inside = |p: [f64; 2]| {
        p[0] >= 0.0 && p[1] >= 0.0 && p[0] <= f64::from(w) - 1.0 && p[1] <= f64::from(h) - 1.0
    };
    let kp: Vec<f64> = Court::keypoints()
        .iter()
        .filter_map(|k| {
            let t = truth
                .apply([k.court_m.x, k.court_m.y])
                .filter(|p| inside(*p))?;
            let q = cal.image_from_court.apply([k.court_m.x, k.court_m.y])?;
            Some((q[0] - t[0]).hypot(q[1] - t[1]))
        })
        .collect();
    let mut ground = Vec::new();
    for i in 0..=12 {
        for j in 0..=10 {
            let p = CourtPoint::new(
                11.885 * f64::from(i) / 12.0,
                -5.485 + 10.97 * f64::from(j) / 10.0,
            );
            let Some(px) = truth.apply([p.x, p.y]).filter(|q| inside(*q)) else {
                continue;
            };
            if let Some(g) = cal.camera.court_from_image(ImagePoint::new(px[0], px[1])) {
                ground.push(g.distance(p));
            }
        }
    }
    (kp, ground)
}

/// 60 rendered scenes (1280×720 to 2304×1536, every viewpoint and surface, half with net and
/// player): court found ≥ 98 % and right (its keypoints' median ≤ 5 px) in ≥ 58, keypoints
/// median ≤ 1 px and 95th percentile ≤ 3 px, camera position median ≤ 10 cm, ground error in the
/// near half median ≤ 3 cm.
#[test]
fn rendered_scenes_60() {
    let sizes = [(1280, 720), (1600, 900), (1920, 1080), (2304, 1536)];
    let (mut kp, mut ground, mut cam) = (Vec::new(), Vec::new(), Vec::new());
    let (mut found, mut right) = (0, 0);
    for k in 0..60u32 {
        let (w, h) = sizes[(k % 4) as usize];
        let scene = Scene::random(u64::from(k) + 101, w, h, RandomSceneOptions::default());
        let img = render(&scene);
        let a = analyze(&img, &CalibrationOptions::default());
        let Ok(cal) = &a.calibration else {
            eprintln!("scene {k}: no court: {:?}", a.calibration.as_ref().err());
            continue;
        };
        found += 1;
        let (e, g) = errors(cal, &scene.camera.image_from_court(), w, h);
        // A court found in the wrong place (its keypoints metres off) is found but not right.
        let mut own = e.clone();
        if !own.is_empty() && pct(&mut own, 0.5) <= 5.0 {
            right += 1;
        } else {
            eprintln!("scene {k}: found in the wrong place");
        }
        let p = cal.camera.position_m;
        let t = scene.camera.position_m;
        cam.push(((p[0] - t[0]).powi(2) + (p[1] - t[1]).powi(2) + (p[2] - t[2]).powi(2)).sqrt());
        kp.extend(e);
        ground.extend(g);
    }
    let (k50, k95) = (pct(&mut kp, 0.5), pct(&mut kp, 0.95));
    let (c50, g50) = (pct(&mut cam, 0.5), pct(&mut ground, 0.5));
    eprintln!("60 scenes: found {found}, right {right}; keypoints median {k50:.2} px, 95th {k95:.2} px; camera median {:.1} cm; ground median {:.2} cm", c50 * 100.0, g50 * 100.0);
    assert!(
        found >= 59 && right >= 58,
        "court found in {found}/60, right in {right}"
    );
    assert!(k50 <= 1.0 && k95 <= 3.0, "keypoints {k50} / {k95}");
    assert!(c50 <= 0.10, "camera {c50}");
    assert!(g50 <= 0.03, "ground {g50}");
}

/// The independent renderer's scenes, reported per image.
#[test]
fn shared_synthetic_scenes() {
    let Some(names) = common::synthetic_scenes() else {
        return;
    };
    assert!(!names.is_empty(), "scenes present");
    let (mut found, mut kp, mut cam) = (0, Vec::new(), Vec::new());
    for p in &names {
        let img = image::open(p).unwrap().to_rgb8();
        let t: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(p.with_extension("json")).unwrap())
                .unwrap();
        let rows: [[f64; 3]; 3] =
            serde_json::from_value(t["homography_court_to_px"].clone()).unwrap();
        let truth = Homography::from(rows);
        let pos: Vec<f64> = serde_json::from_value(t["camera"]["position_m"].clone()).unwrap();
        let a = analyze(&img, &CalibrationOptions::default());
        match &a.calibration {
            Ok(cal) => {
                found += 1;
                let (mut e, mut g) = errors(cal, &truth, img.width(), img.height());
                let c = cal.camera.position_m;
                let ce =
                    ((c[0] - pos[0]).powi(2) + (c[1] - pos[1]).powi(2) + (c[2] - pos[2]).powi(2))
                        .sqrt();
                eprintln!(
                    "{}: keypoints median {:.2} px, max {:.2} px; camera {:.1} cm; ground median {:.2} cm",
                    p.file_name().unwrap().to_string_lossy(),
                    pct(&mut e, 0.5),
                    pct(&mut e, 1.0),
                    ce * 100.0,
                    pct(&mut g, 0.5) * 100.0
                );
                kp.extend(e);
                cam.push(ce);
            }
            Err(err) => eprintln!(
                "{}: no court: {err}",
                p.file_name().unwrap().to_string_lossy()
            ),
        }
    }
    let n = names.len();
    let (k50, k95, c50) = (pct(&mut kp, 0.5), pct(&mut kp, 0.95), pct(&mut cam, 0.5));
    eprintln!("shared: found {found}/{n}; keypoints median {k50:.2} px, 95th {k95:.2} px; camera median {:.1} cm", c50 * 100.0);
    assert!(found * 100 >= n * 90, "court found in {found}/{n}");
    assert!(k50 <= 1.0 && k95 <= 3.0, "keypoints {k50} / {k95}");
    assert!(c50 <= 0.10, "camera {c50}");
}

/// No court in view (a plain surface) is a clean error, not a panic.
#[test]
fn no_court_is_an_error() {
    let img = image::RgbImage::from_pixel(640, 360, image::Rgb([40, 90, 160]));
    let a = analyze(&img, &CalibrationOptions::default());
    assert!(a.calibration.is_err(), "no court");
    assert!(
        a.calibration.unwrap_err().to_string().contains("need 4"),
        "reason says what is missing"
    );
}

/// Wide-angle lenses bend the lines: 16 rendered scenes with barrel distortion (k1 −0.02 to
/// −0.14 on normalised coordinates, as webcams have) and two with none. Where the court is found
/// right (keypoints, projected through the lens, median ≤ 1.5 px), the k1 estimated from the
/// lines' straightness is within 0.01 of the truth in the median; straight lenses keep k1 = 0.
/// A plumb-line estimate of κ before the line detection straightens the lines first; it still
/// misses 2 of the 16 (measured: one 1280×720 scene with no court, one fitted 5 px off): the
/// count of right fits is pinned at its measured 14 (9 before the plumb-line pass).
#[test]
fn distorted_lenses() {
    let sizes = [(1280, 720), (1600, 900), (1920, 1080), (2304, 1536)];
    let (mut right, mut k1_err) = (0, Vec::new());
    for k in 0..18u32 {
        let (w, h) = sizes[(k % 4) as usize];
        let mut scene = Scene::random(u64::from(k) + 701, w, h, RandomSceneOptions::default());
        let k1 = if k < 16 {
            -0.02 - 0.12 * f64::from(k) / 15.0
        } else {
            0.0
        };
        scene.camera.k1 = k1;
        let img = render(&scene);
        let a = analyze(&img, &CalibrationOptions::default());
        let Ok(cal) = &a.calibration else {
            eprintln!(
                "{w}×{h} k1 {k1:.3}: no court: {:?}",
                a.calibration.as_ref().err()
            );
            continue;
        };
        let inside = |p: ImagePoint| {
            p.u >= 0.0 && p.v >= 0.0 && p.u <= f64::from(w) - 1.0 && p.v <= f64::from(h) - 1.0
        };
        let mut e: Vec<f64> = Court::keypoints()
            .iter()
            .filter_map(|kp| {
                let t = scene
                    .camera
                    .project_ground(kp.court_m)
                    .filter(|p| inside(*p))?;
                let q = cal.camera.project_ground(kp.court_m)?;
                Some(q.distance(t))
            })
            .collect();
        let med = pct(&mut e, 0.5);
        eprintln!(
            "{w}×{h} k1 {k1:.3}: fitted {:.3}, keypoints median {med:.2} px",
            cal.camera.k1
        );
        if k1 == 0.0 {
            assert_eq!(cal.camera.k1, 0.0, "a straight lens keeps k1 = 0");
            assert!(med <= 1.0, "straight lens fit {med}");
        } else if med <= 1.5 {
            right += 1;
            k1_err.push((cal.camera.k1 - k1).abs());
        }
    }
    let kmed = pct(&mut k1_err, 0.5);
    eprintln!("distorted: right {right}/16; k1 error median {kmed:.4}");
    assert!(right >= 14, "right fits {right}/16");
    assert!(kmed <= 0.01, "k1 error {kmed}");
}

/// Pale speckled surfaces (real 19: the contrast test passes on the speckle almost everywhere):
/// 12 rendered scenes, every channel lifted and per-pixel noise added, at three strengths. The
/// speckle pass (the line contrast raised above the surface's own) must find the right camera
/// (within 10 cm) on most and almost never a wrong one (measured: 24 right, 0 wrong, 12 no
/// court); without it (measured by hand with the pass disabled) none is right, 6 are wrong and 30
/// have no court.
#[test]
fn speckled_surfaces() {
    use rand::{RngExt, SeedableRng};
    let (mut right, mut wrong, mut none) = (0, 0, 0);
    for (lift, amp) in [(60, 30), (40, 30), (70, 25)] {
        for seed in 301..313u64 {
            let scene = Scene::random(seed, 1280, 720, RandomSceneOptions::default());
            let mut img = render(&scene);
            let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
            for p in img.pixels_mut() {
                let n: i32 = rng.random_range(-amp..=amp);
                for c in p.0.iter_mut() {
                    *c = (i32::from(*c) + lift + n).clamp(0, 255) as u8;
                }
            }
            let a = analyze(&img, &CalibrationOptions::default());
            let t = scene.camera.position_m;
            match &a.calibration {
                Ok(c) => {
                    let p = c.camera.position_m;
                    let e = ((p[0] - t[0]).powi(2) + (p[1] - t[1]).powi(2) + (p[2] - t[2]).powi(2))
                        .sqrt();
                    if e <= 0.1 {
                        right += 1;
                    } else {
                        wrong += 1;
                        eprintln!("lift {lift} noise {amp} seed {seed}: camera {e:.2} m off");
                    }
                }
                Err(_) => none += 1,
            }
        }
    }
    eprintln!("speckled: right {right}, wrong {wrong}, no court {none} of 36");
    assert!(right >= 20 && wrong <= 1, "right {right}, wrong {wrong}");
}

/// A real photo and its annotated points (with the keypoint name when known).
type Job<'a> = (String, Vec<(Option<&'a str>, [f64; 2])>);

/// `h` refined to the least squares of its pixel errors `dst − h(src)` (Gauss–Newton with
/// Levenberg damping on its eight free entries, the ninth held at 1; numeric derivatives): the
/// direct linear transform minimises an algebraic error, which one stray point pulls further.
fn refined_homography(h: Homography, src: &[[f64; 2]], dst: &[[f64; 2]]) -> Homography {
    use nalgebra::{DMatrix, DVector, Matrix3};
    let unpack = |x: &DVector<f64>| {
        Homography::new(Matrix3::new(
            x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], 1.0,
        ))
    };
    let residuals = |x: &DVector<f64>| {
        let h = unpack(x);
        let mut r = DVector::zeros(2 * src.len());
        for (i, (p, q)) in src.iter().zip(dst).enumerate() {
            let a = h.apply(*p).unwrap_or([f64::INFINITY; 2]);
            r[2 * i] = a[0] - q[0];
            r[2 * i + 1] = a[1] - q[1];
        }
        r
    };
    let m = h.rows();
    let mut x = DVector::from_iterator(8, (0..8).map(|k| m[k / 3][k % 3]));
    let (mut r, mut lambda) = (residuals(&x), 1e-3);
    for _ in 0..50 {
        let mut jac = DMatrix::zeros(r.len(), 8);
        for k in 0..8 {
            let step = 1e-7 * x[k].abs().max(1e-6);
            let mut y = x.clone();
            y[k] += step;
            jac.set_column(k, &((residuals(&y) - &r) / step));
        }
        let jtj = jac.transpose() * &jac;
        let g = jac.transpose() * &r;
        let damped = &jtj + DMatrix::from_diagonal(&(jtj.diagonal() * lambda));
        let Some(dx) = damped.lu().solve(&(-g)) else {
            break;
        };
        let y = &x + &dx;
        let ry = residuals(&y);
        if ry.norm_squared() < r.norm_squared() {
            let done = r.norm_squared() - ry.norm_squared() < 1e-12 * r.norm_squared();
            (x, r, lambda) = (y, ry, lambda * 0.3);
            if done {
                break;
            }
        } else {
            lambda *= 10.0;
        }
    }
    unpack(&x)
}

/// How well a photo's annotations agree with one another: each annotated pixel predicted from
/// the others by the ground-plane homography fitted to them (through the fitted camera's lens:
/// the annotations are straightened by it, the prediction bent back), the median error over
/// the annotations, pixels; `None` with fewer than six (a homography needs four, and one more
/// leaves it no check). The most a plane-to-image mapping can learn from the annotations
/// themselves, with no line in the image: a floor for a camera fitted to the paint.
fn annotations_held_out_px(
    cam: &ballboy::camera::Camera,
    courts: &[CourtPoint],
    pixels: &[[f64; 2]],
) -> Option<f64> {
    if courts.len() < 6 {
        return None;
    }
    let plane = cam.image_from_court();
    let back = plane.inverse()?;
    let straight: Vec<[f64; 2]> = pixels
        .iter()
        .map(|p| {
            let g = cam.court_from_image(ImagePoint::new(p[0], p[1]))?;
            plane.apply([g.x, g.y])
        })
        .collect::<Option<_>>()?;
    let mut e = Vec::new();
    for i in 0..courts.len() {
        let (src, dst): (Vec<[f64; 2]>, Vec<[f64; 2]>) = (0..courts.len())
            .filter(|&j| j != i)
            .map(|j| ([courts[j].x, courts[j].y], straight[j]))
            .unzip();
        let h = refined_homography(Homography::from_points(&src, &dst)?, &src, &dst);
        let q = back.apply(h.apply([courts[i].x, courts[i].y])?)?;
        let px = cam.project_ground(CourtPoint::new(q[0], q[1]))?;
        e.push((px.u - pixels[i][0]).hypot(px.v - pixels[i][1]));
    }
    Some(median(&mut e))
}

/// The annotated real photos (CourtCheck 06 and 07 by keypoint name, cv-sport-geometry 08–10 to
/// the nearest projected keypoint, whose names there are relative to the camera): keypoint error
/// per image, printed; every one within 5 px in the median (the figure), 07 and the
/// strongly distorted 02 included.
#[test]
fn real_photos_with_keypoints() {
    let Some(dir) = common::real_photos_dir() else {
        return;
    };
    let cc: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("courtcheck_court_calibration.json")).unwrap(),
    )
    .unwrap();
    let cv: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("cvsportgeometry_keypoints_px.json")).unwrap(),
    )
    .unwrap();
    let mut jobs: Vec<Job> = Vec::new();
    for (file, key) in [
        (
            "06_courtcheck_ucdavis-court4_behind-baseline-elevated_empty.png",
            "uc_davis_court4",
        ),
        (
            "07_courtcheck_ucdavis-court6_behind-baseline-elevated_empty.png",
            "uc_davis_court6",
        ),
    ] {
        let kps: Vec<[f64; 2]> = serde_json::from_value(cc[key]["keypoints"].clone()).unwrap();
        jobs.push((
            file.into(),
            kps.into_iter()
                .enumerate()
                .map(|(i, p)| (Some(common::courtcheck::COURTCHECK[i]), p))
                .collect(),
        ));
    }
    for im in cv["images"].as_array().unwrap() {
        let pts: Vec<(Option<&str>, [f64; 2])> = im["points_px"]
            .as_object()
            .unwrap()
            .values()
            .map(|v| (None, serde_json::from_value::<[f64; 2]>(v.clone()).unwrap()))
            .collect();
        jobs.push((im["file"].as_str().unwrap().to_string(), pts));
    }
    // nimashafiei cam2: four clicked court points (a wide lens with strong barrel distortion).
    let ns: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("nimashafiei_extrinsics.json")).unwrap(),
    )
    .unwrap();
    let clicked: Vec<[f64; 2]> =
        serde_json::from_value(ns["cam2"]["image_points_uv"].clone()).unwrap();
    jobs.push((
        "02_nimashafiei_cam2_side-at-net_3.4m_indoor_frame300_overlay.png".into(),
        clicked.into_iter().map(|p| (None, p)).collect(),
    ));
    let mut medians = std::collections::BTreeMap::new();
    let mut sigmas = std::collections::BTreeMap::new();
    let mut held_out = Vec::new();
    for (file, pts) in jobs {
        let img = image::open(dir.join(&file)).unwrap().to_rgb8();
        let a = analyze(&img, &CalibrationOptions::default());
        let Ok(cal) = &a.calibration else {
            eprintln!("{file}: no court ({:?})", a.calibration.err());
            continue;
        };
        // Each point's error to its keypoint, and the fit's own 1 σ for that keypoint's pixel.
        let Some(cov) = cal.covariance else {
            eprintln!("{file}: no covariance ({} lines)", cal.lines_used);
            medians.insert(file[..2].to_string(), f64::INFINITY);
            continue;
        };
        // Per annotation: its error, the fit's σ there, and the keypoint it is matched to.
        let matched: Vec<(f64, f64, CourtPoint)> = pts
            .iter()
            .map(|(name, p)| {
                Court::keypoints()
                    .iter()
                    .filter(|k| name.is_none_or(|n| n == k.name))
                    .filter_map(|k| {
                        let q = cal.camera.project_ground(k.court_m)?;
                        let s = cov.pixel_sigma_px(&cal.camera, k.court_m)?;
                        Some(((q.u - p[0]).hypot(q.v - p[1]), s, k.court_m))
                    })
                    .fold(
                        (f64::INFINITY, f64::NAN, CourtPoint::new(0.0, 0.0)),
                        |a, b| if b.0 < a.0 { b } else { a },
                    )
            })
            .collect();
        let mut e: Vec<f64> = matched.iter().map(|m| m.0).collect();
        let mut sig: Vec<f64> = matched.iter().map(|m| m.1).collect();
        let (med, max) = (median(&mut e), pct(&mut e, 1.0));
        let s50 = median(&mut sig);
        let courts: Vec<CourtPoint> = matched.iter().map(|m| m.2).collect();
        let pixels: Vec<[f64; 2]> = pts.iter().map(|p| p.1).collect();
        let own = annotations_held_out_px(&cal.camera, &courts, &pixels);
        eprintln!(
            "{file}: {} points, median {med:.1} px, max {max:.1} px; the fit's own σ median {s50:.2} px ({:.1}× under the error); each annotation from the others (held out): {}",
            e.len(),
            med / s50,
            own.map_or("n/a (too few)".into(), |m| format!("median {m:.1} px")),
        );
        if let Some(m) = own {
            held_out.push(m);
        }
        medians.insert(file[..2].to_string(), med);
        sigmas.insert(file[..2].to_string(), s50);
    }
    // Every photo with six annotations or more (all but 02) has its held-out figure.
    assert_eq!(held_out.len(), 5, "held-out figures: {held_out:?}");
    let mut ours: Vec<f64> = medians.values().copied().collect();
    eprintln!(
        "median of the medians {:.2} px; of the annotations held out from one another (no 02) {:.2} px",
        median(&mut ours),
        median(&mut held_out)
    );
    // Measured (BENCHMARKS.md): 06 2.3 px, 07 3.2, 08 2.7, 09 2.2, 10 3.5, 02 3.3.
    for k in ["06", "07", "08", "09", "10", "02"] {
        let limit = 4.0;
        let m = medians.get(k).copied().unwrap_or(f64::INFINITY);
        assert!(m <= limit, "image {k}: keypoint median {m:.1} px");
        // The fit's own σ sees only what the paint's centres show: measured 2.1-7.6× under the
        // annotated error (the annotations' conventions and the court's real size are not in
        // it). A σ far from that range means the propagation broke.
        let s = sigmas.get(k).copied().unwrap_or(f64::NAN);
        assert!(s > 0.1 && s < 5.0 && m / s < 12.0, "image {k}: σ {s:.2} px");
    }
}
