//! Dev tool: the lines detected in an image (optionally with the mask's contrast raised), with
//! their family, support and length. `lines_dump IMAGE [CONTRAST]`
use ballboy::calibration::{line_families, CalibrationOptions};
use ballboy::vision::lines::{centre_points, detect_lines_in_points};
use ballboy::vision::mask::white_line_mask;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let img = image::open(&a[1]).unwrap().to_rgb8();
    let mut o = CalibrationOptions::default();
    if let Some(c) = a.get(2).and_then(|s| s.parse().ok()) {
        o.mask.contrast_min = c;
        o.mask.ridge_contrast_min = o.mask.ridge_contrast_min.max(c);
    }
    let mask = white_line_mask(&img, &o.mask);
    let (w, h) = (f64::from(mask.width), f64::from(mask.height));
    let max_run = ((o.lines.max_run_frac * w).ceil() as usize).max(3);
    let pts = centre_points(&mask, max_run);
    let lines = detect_lines_in_points(&pts, w, h, &o.lines);
    let (fam, vps) = line_families(&lines);
    for (l, f) in lines.iter().zip(&fam) {
        println!(
            "{:?} -> {:?} family {f:?} support {} length {:.0}",
            l.p0.map(|x| x.round()),
            l.p1.map(|x| x.round()),
            l.support,
            l.length()
        );
    }
    println!("{} points, vps {vps:?}", pts.len());
}
