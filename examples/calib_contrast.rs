//! Dev tool: the calibration of one image with the white mask's contrast set to each value given.
//! `calib_contrast IMAGE C1 C2 …`
use ballboy::calibration::{analyze, CalibrationOptions};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let img = image::open(&a[1]).unwrap().to_rgb8();
    for c in a[2..].iter().map(|s| s.parse::<f32>().unwrap()) {
        let mut o = CalibrationOptions::default();
        o.mask.contrast_min = c;
        o.mask.ridge_contrast_min = o.mask.ridge_contrast_min.max(c);
        let an = analyze(&img, &o);
        let frac = an.mask.count() as f64 / an.mask.data.len() as f64;
        match &an.calibration {
            Ok(cal) => println!(
                "{c}: mask {:.1} %, camera {:?} f {:.0} rms {:.2}",
                100.0 * frac,
                cal.camera.position_m.map(|x| (x * 100.0).round() / 100.0),
                cal.camera.focal_px,
                cal.reprojection_rms_px
            ),
            Err(e) => println!("{c}: mask {:.1} %, {e}", 100.0 * frac),
        }
    }
}
