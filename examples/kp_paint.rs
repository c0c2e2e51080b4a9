//! Dev tool: where CourtCheck's annotated keypoints (real 06 and 07) lie against the painted
//! lines, and where two cameras put the lines against the paint: the automatic calibration's,
//! and the camera of the same model (its lens held) fitted to the annotations themselves.
//! `kp_paint [DIR]` (DIR: `../shared/scenes/real` when omitted).
//!
//! The paint's centre is the intensity ridge across a line: the half-maximum centroid of the
//! run of bright pixels nearest the projected line, 3.5 px either side. An annotation's offset
//! is measured on the horizontal lines (baselines and service lines), in the columns 15–25 px
//! either side of it (clear of the crossing line).
use ballboy::calibration::uncertainty::{params_of, with_params};
use ballboy::calibration::{analyze, CalibrationOptions};
use ballboy::camera::Camera;
use ballboy::court::{Court, CourtLine, CourtPoint};
use image::GrayImage;
use nalgebra::{DMatrix, DVector};

#[path = "../tests/common/courtcheck.rs"]
mod courtcheck;
use courtcheck::COURTCHECK as NAMES;

/// The residuals (du, dv per keypoint) of `cam` against the annotations.
fn residuals(cam: &Camera, kps: &[(CourtPoint, [f64; 2])]) -> DVector<f64> {
    DVector::from_iterator(
        2 * kps.len(),
        kps.iter().flat_map(|(k, p)| {
            let q = cam.project_ground(*k).expect("in front");
            [q.u - p[0], q.v - p[1]]
        }),
    )
}

/// Levenberg–Marquardt on the seven camera parameters (the lens held) to the annotations.
fn fit_to_keypoints(start: &Camera, kps: &[(CourtPoint, [f64; 2])]) -> Camera {
    let mut p = params_of(start);
    let mut lambda = 1e-3;
    for _ in 0..200 {
        let cam = with_params(start, &p);
        let r = residuals(&cam, kps);
        let mut j = DMatrix::zeros(r.len(), 7);
        for a in 0..7 {
            let mut q = p;
            let h = 1e-6 * (1.0 + p[a].abs());
            q[a] += h;
            j.set_column(a, &((residuals(&with_params(start, &q), kps) - &r) / h));
        }
        let jt = j.transpose();
        let mut n = &jt * &j;
        for d in 0..7 {
            n[(d, d)] *= 1.0 + lambda;
        }
        let Some(dx) = n.lu().solve(&(-(&jt * &r))) else {
            break;
        };
        let q: [f64; 7] = std::array::from_fn(|i| p[i] + dx[i]);
        if residuals(&with_params(start, &q), kps).norm_squared() < r.norm_squared() {
            p = q;
            lambda *= 0.3;
        } else {
            lambda *= 10.0;
        }
    }
    with_params(start, &p)
}

/// The painted line's centre line at parameter `t` (0–1 along its length).
fn along(l: &CourtLine, t: f64) -> CourtPoint {
    let (dx, dy) = (l.max.x - l.min.x, l.max.y - l.min.y);
    if dx < dy {
        CourtPoint::new(0.5 * (l.min.x + l.max.x), l.min.y + t * dy)
    } else {
        CourtPoint::new(l.min.x + t * dx, 0.5 * (l.min.y + l.max.y))
    }
}

/// The ridge centre across a line in `profile` (offset, grey) nearest offset 0, within 3.5 px.
fn ridge(profile: &[(f64, f64)]) -> Option<f64> {
    let mut grey: Vec<f64> = profile.iter().map(|p| p.1).collect();
    grey.sort_by(f64::total_cmp);
    let (bg, peak) = (grey[grey.len() * 3 / 10], grey[grey.len() - 1]);
    if peak - bg < 40.0 {
        return None;
    }
    let thr = 0.5 * (bg + peak);
    let mut runs: Vec<(f64, f64)> = Vec::new();
    let (mut sw, mut ss) = (0.0, 0.0);
    for &(s, g) in profile.iter().chain([(f64::NAN, 0.0)].iter()) {
        if g > thr {
            sw += g - thr;
            ss += s * (g - thr);
        } else if sw > 0.0 {
            runs.push((ss / sw, sw));
            (sw, ss) = (0.0, 0.0);
        }
    }
    runs.into_iter()
        .map(|r| r.0)
        .filter(|c| c.abs() <= 3.5)
        .min_by(|a, b| a.abs().total_cmp(&b.abs()))
}

/// Median signed offset (along the projected line's normal) of the paint from `cam`'s line.
fn paint_offset(grey: &GrayImage, cam: &Camera, l: &CourtLine) -> Option<f64> {
    let at = |u: f64, v: f64| {
        let (x, y) = (u.round(), v.round());
        (x >= 0.0 && y >= 0.0 && x < f64::from(grey.width()) && y < f64::from(grey.height()))
            .then(|| f64::from(grey.get_pixel(x as u32, y as u32)[0]))
    };
    let mut offs: Vec<f64> = (1..60)
        .filter_map(|i| {
            let t = f64::from(i) / 60.0;
            let (a, b) = (
                cam.project_ground(along(l, t - 0.005))?,
                cam.project_ground(along(l, t + 0.005))?,
            );
            let q = cam.project_ground(along(l, t))?;
            let len = (b.u - a.u).hypot(b.v - a.v);
            let n = [-(b.v - a.v) / len, (b.u - a.u) / len];
            let profile: Vec<(f64, f64)> = (-14..=14)
                .map(|k| {
                    let s = f64::from(k) * 0.5;
                    at(q.u + s * n[0], q.v + s * n[1]).map(|g| (s, g))
                })
                .collect::<Option<_>>()?;
            ridge(&profile)
        })
        .collect();
    offs.sort_by(f64::total_cmp);
    (offs.len() >= 10).then(|| offs[offs.len() / 2])
}

/// The annotation's v minus the paint's centre in the columns beside it (horizontal lines).
fn annotation_offset(grey: &GrayImage, p: [f64; 2]) -> Option<f64> {
    let mut c: Vec<f64> = [-25.0, -20.0, -15.0, 15.0, 20.0, 25.0]
        .iter()
        .filter_map(|du| {
            let x = (p[0] + du).round() as u32;
            let profile: Vec<(f64, f64)> = (-14..=14)
                .map(|k| {
                    let v = (p[1] + f64::from(k) * 0.5).round();
                    (v - p[1], f64::from(grey.get_pixel(x, v as u32)[0]))
                })
                .collect();
            ridge(&profile)
        })
        .collect();
    c.sort_by(f64::total_cmp);
    (!c.is_empty()).then(|| -c[c.len() / 2])
}

fn main() {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "../shared/scenes/real".into());
    let dir = std::path::Path::new(&dir);
    let cc: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("courtcheck_court_calibration.json")).expect("json"),
    )
    .expect("json");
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
        let ann: Vec<[f64; 2]> = serde_json::from_value(cc[key]["keypoints"].clone()).expect("kps");
        let kps: Vec<(CourtPoint, [f64; 2])> = NAMES
            .iter()
            .zip(&ann)
            .map(|(n, p)| (Court::keypoint(n).expect("name").court_m, *p))
            .collect();
        let img = image::open(dir.join(file)).expect("image").to_rgb8();
        let grey = image::imageops::grayscale(&img);
        let ours = analyze(&img, &CalibrationOptions::default())
            .calibration
            .expect("a court")
            .camera;
        let fitted = fit_to_keypoints(&ours, &kps);
        println!("{file}");
        for (name, cam) in [("automatic", &ours), ("fitted to the annotations", &fitted)] {
            let r = residuals(cam, &kps);
            let mut e: Vec<f64> = (0..kps.len())
                .map(|i| r[2 * i].hypot(r[2 * i + 1]))
                .collect();
            e.sort_by(f64::total_cmp);
            let far_dv: Vec<f64> = (0..kps.len())
                .filter(|&i| NAMES[i].starts_with("far"))
                .map(|i| r[2 * i + 1])
                .collect();
            println!(
                "  {name}: keypoint error median {:.2} px, far keypoints' dv mean {:+.2} px; tilt {:.2}°",
                e[e.len() / 2],
                far_dv.iter().sum::<f64>() / far_dv.len() as f64,
                cam.tilt_deg
            );
        }
        println!("  paint's centre from each camera's line (px, along the line's normal):");
        for l in Court::default().lines() {
            let [a, b] = [&ours, &fitted].map(|c| paint_offset(&grey, c, &l));
            if let (Some(a), Some(b)) = (a, b) {
                println!("    {:24} automatic {a:+.2}   fitted {b:+.2}", l.id.name());
            }
        }
        println!("  annotation minus the paint's centre, down the image (px):");
        for (n, p) in NAMES.iter().zip(&ann) {
            if let Some(d) = annotation_offset(&grey, *p) {
                println!("    {n:28} {d:+.1}");
            }
        }
    }
}
