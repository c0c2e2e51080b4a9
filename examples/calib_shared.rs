//! Calibrates ../shared/scenes/synthetic and prints per-image errors against their truth.
use ballboy::calibration::{analyze, CalibrationOptions};
use ballboy::camera::Homography;
use ballboy::court::Court;
use std::time::Instant;

fn main() {
    let dir = std::path::Path::new("../shared/scenes/synthetic");
    let mut names: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "jpg"))
        .collect();
    names.sort();
    for p in names {
        let img = image::open(&p).unwrap().to_rgb8();
        let t: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(p.with_extension("json")).unwrap())
                .unwrap();
        let rows: [[f64; 3]; 3] =
            serde_json::from_value(t["homography_court_to_px"].clone()).unwrap();
        let th = Homography::from(rows);
        let cam_t: Vec<f64> = serde_json::from_value(t["camera"]["position_m"].clone()).unwrap();
        let t0 = Instant::now();
        let a = analyze(&img, &CalibrationOptions::default());
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        match &a.calibration {
            Ok(c) => {
                let (w, h) = (f64::from(img.width()), f64::from(img.height()));
                let mut e: Vec<f64> = Court::keypoints()
                    .iter()
                    .filter_map(|k| {
                        let tp = th.apply([k.court_m.x, k.court_m.y])?;
                        if tp[0] < 0.0 || tp[1] < 0.0 || tp[0] > w || tp[1] > h {
                            return None;
                        }
                        let q = c.image_from_court.apply([k.court_m.x, k.court_m.y])?;
                        Some((q[0] - tp[0]).hypot(q[1] - tp[1]))
                    })
                    .collect();
                e.sort_by(f64::total_cmp);
                let cp = c.camera.position_m;
                let ce = ((cp[0] - cam_t[0]).powi(2)
                    + (cp[1] - cam_t[1]).powi(2)
                    + (cp[2] - cam_t[2]).powi(2))
                .sqrt();
                println!("{}: {} lines, kp median {:.2} px max {:.2} px, camera err {:.3} m, bw {:.3}, {ms:.0} ms", p.file_name().unwrap().to_string_lossy(), a.lines.len(), e[e.len() / 2], e[e.len() - 1], ce, c.baseline_width_m);
            }
            Err(err) => println!(
                "{}: FAIL {err}, {ms:.0} ms",
                p.file_name().unwrap().to_string_lossy()
            ),
        }
    }
}
