//! Dev tool: the placement score of a hand-made correspondence (court metres → pixels) against
//! the automatic fit's, on one image. `place_check IMAGE x,y=u,v ...`
use ballboy::calibration::{analyze, placement_score, CalibrationOptions};
use ballboy::camera::{camera_from_homography, Homography};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let img = image::open(&a[1]).unwrap().to_rgb8();
    let (mut src, mut dst) = (Vec::new(), Vec::new());
    for s in &a[2..] {
        let (c, p) = s.split_once('=').unwrap();
        let c: Vec<f64> = c.split(',').map(|x| x.parse().unwrap()).collect();
        let p: Vec<f64> = p.split(',').map(|x| x.parse().unwrap()).collect();
        src.push([c[0], c[1]]);
        dst.push([p[0], p[1]]);
    }
    let an = analyze(&img, &CalibrationOptions::default());
    for mirror in [1.0, -1.0] {
        let s: Vec<[f64; 2]> = src.iter().map(|p| [p[0], mirror * p[1]]).collect();
        let h = Homography::from_points(&s, &dst).unwrap();
        let cam = camera_from_homography(&h.matrix(), img.width(), img.height());
        println!(
            "hand (mirror {mirror}): score {:?} camera {:?}",
            placement_score(&h, &an.mask),
            cam.map(|c| (c.position_m, c.focal_px))
        );
    }
    if let Ok(c) = &an.calibration {
        println!(
            "auto: score {:?} camera {:?} f {}",
            placement_score(&c.image_from_court, &an.mask),
            c.camera.position_m,
            c.camera.focal_px
        );
    }
}
