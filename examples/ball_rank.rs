//! Dev tool: every ball candidate on a real photo with an annotated ball, ranked, and where the
//! annotated ball is among them. `ball_rank IMAGE CX CY W H` (the box in pixels); env
//! `CONTRAST_BRIGHT` and `MAX_BALLS` override the options.
use ballboy::calibration::{analyze, CalibrationOptions};
use ballboy::vision::ball::{detect_balls, BallOptions};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let img = image::open(&a[1]).unwrap().to_rgb8();
    let f = |i: usize| -> f64 { a[i].parse().unwrap() };
    let (cx, cy, bw, bh) = (f(2), f(3), f(4), f(5));
    let mut opts = BallOptions::default();
    if let Some(v) = std::env::var("CONTRAST_BRIGHT")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        opts.contrast_bright = v;
    }
    opts.max_balls = std::env::var("MAX_BALLS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(40);
    let cam = analyze(&img, &CalibrationOptions::default())
        .calibration
        .ok()
        .map(|c| c.camera);
    let balls = detect_balls(&img, cam.as_ref(), &opts);
    for (k, b) in balls.iter().enumerate() {
        let dx = ((b.pixel[0] - cx).abs() - bw / 2.0).max(0.0);
        let dy = ((b.pixel[1] - cy).abs() - bh / 2.0).max(0.0);
        let off = dx.hypot(dy);
        println!(
            "{:2} ({:7.1}, {:6.1}) r {:4.1} score {:.4}{}",
            k + 1,
            b.pixel[0],
            b.pixel[1],
            b.radius_px,
            b.score,
            if off <= 3.0 { "   <== the ball" } else { "" }
        );
    }
}
