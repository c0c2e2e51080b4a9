//! Dev tool: how well one homography explains CourtCheck's 14 annotated keypoints of an image
//! after undistorting them by κ (the line fit's radial model about the image centre, radii over
//! the half-diagonal), for a range of κ. `kp_kappa KEY W H` (KEY e.g. uc_davis_court6); with
//! a fourth argument IMAGE, the automatic calibration's error at each keypoint instead.
use ballboy::court::Court;
use nalgebra::{DMatrix, Matrix3, Vector3};

#[path = "../tests/common/courtcheck.rs"]
mod courtcheck;
use courtcheck::COURTCHECK as NAMES;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let (w, h): (f64, f64) = (a[2].parse().unwrap(), a[3].parse().unwrap());
    let d: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string("../shared/scenes/real/courtcheck_court_calibration.json")
            .unwrap(),
    )
    .unwrap();
    let kps: Vec<[f64; 2]> = serde_json::from_value(d[&a[1]]["keypoints"].clone()).unwrap();
    let court: Vec<[f64; 2]> = NAMES
        .iter()
        .map(|n| {
            let k = Court::keypoint(n).unwrap();
            [k.court_m.x, k.court_m.y]
        })
        .collect();
    if let Some(path) = a.get(4) {
        let img = image::open(path).unwrap().to_rgb8();
        let an = ballboy::calibration::analyze(&img, &Default::default());
        let cal = an.calibration.expect("a court");
        for (n, p) in NAMES.iter().zip(&kps) {
            // The court's 180° symmetry: the nearer of the keypoint and its rotation.
            let k = Court::keypoint(n).unwrap().court_m;
            let e = [k, ballboy::court::CourtPoint::new(-k.x, -k.y)]
                .iter()
                .filter_map(|c| cal.camera.project_ground(*c))
                .map(|q| (q.u - p[0]).hypot(q.v - p[1]))
                .fold(f64::INFINITY, f64::min);
            println!("{n}: {e:.1} px at {p:?}");
        }
        return;
    }
    let (cx, cy, r) = ((w - 1.0) / 2.0, (h - 1.0) / 2.0, 0.5 * w.hypot(h));
    for step in 0..=16 {
        let kappa = -0.2 + 0.0125 * f64::from(step);
        let up: Vec<[f64; 2]> = kps
            .iter()
            .map(|p| {
                let d = [(p[0] - cx) / r, (p[1] - cy) / r];
                let rd2 = d[0] * d[0] + d[1] * d[1];
                let mut s = 1.0;
                for _ in 0..50 {
                    s = 1.0 / (1.0 + kappa * rd2 * s * s);
                }
                [cx + d[0] * s * r, cy + d[1] * s * r]
            })
            .collect();
        // DLT.
        let mut m = DMatrix::<f64>::zeros(2 * up.len(), 9);
        for (i, (c, p)) in court.iter().zip(&up).enumerate() {
            let (x, y, u, v) = (c[0], c[1], p[0] / 1000.0, p[1] / 1000.0);
            m.row_mut(2 * i)
                .copy_from_slice(&[x, y, 1.0, 0.0, 0.0, 0.0, -u * x, -u * y, -u]);
            m.row_mut(2 * i + 1)
                .copy_from_slice(&[0.0, 0.0, 0.0, x, y, 1.0, -v * x, -v * y, -v]);
        }
        let svd = m.svd(false, true);
        let vt = svd.v_t.unwrap();
        let (imin, _) = svd
            .singular_values
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .unwrap();
        let hv = vt.row(imin);
        let hm = Matrix3::new(
            hv[0], hv[1], hv[2], hv[3], hv[4], hv[5], hv[6], hv[7], hv[8],
        );
        let mut ss = 0.0;
        for (c, p) in court.iter().zip(&up) {
            let q = hm * Vector3::new(c[0], c[1], 1.0);
            ss += (q.x / q.z * 1000.0 - p[0]).powi(2) + (q.y / q.z * 1000.0 - p[1]).powi(2);
        }
        println!("κ {kappa:.4}: rms {:.2} px", (ss / up.len() as f64).sqrt());
    }
}
