//! Prints the detected lines of one rendered scene with the court line each one truly is.
use ballboy::calibration::{analyze, CalibrationOptions};
use ballboy::court::Court;
use ballboy::sim::{render, RandomSceneOptions, Scene};

fn main() {
    let seed: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let scene = Scene::random(seed, 1280, 720, RandomSceneOptions::default());
    let img = render(&scene);
    img.save("/tmp/calib_debug.png").ok();
    let a = analyze(&img, &CalibrationOptions::default());
    let cam = scene.camera;
    for (i, l) in a.lines.iter().enumerate() {
        let mut best = ("?", f64::MAX);
        for cl in scene.court.lines() {
            let (p, q) = cl.centre_segment();
            let (Some(pp), Some(qq)) = (cam.project_ground(p), cam.project_ground(q)) else {
                continue;
            };
            let d = l
                .distance([pp.u, pp.v])
                .abs()
                .max(l.distance([qq.u, qq.v]).abs());
            if d < best.1 {
                best = (cl.id.name(), d);
            }
        }
        println!(
            "{i:2} fam {:?} len {:6.0} support {:5} rms {:.2} p0 {:?} p1 {:?} truth {} ({:.1} px)",
            a.families[i],
            l.length(),
            l.support,
            l.rms_px,
            l.p0.map(|x| x.round()),
            l.p1.map(|x| x.round()),
            best.0,
            best.1
        );
    }
    println!("vps {:?}", a.vanishing_points);
    println!(
        "truth score {:?}",
        ballboy::calibration::placement_score(&cam.image_from_court(), &a.mask)
    );
    println!("{:?}", a.calibration.as_ref().map(|c| c.camera));
    let _ = Court::default();
}
