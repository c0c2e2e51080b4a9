//! Dev tool: HSV of the pixels round a known ball in a real image, and what the detector finds.
//! `ball_real IMAGE U V`
use ballboy::vision::ball::{detect_balls, hsv, BallOptions};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let img = image::open(&a[1]).unwrap().to_rgb8();
    let (u, v): (i64, i64) = (a[2].parse().unwrap(), a[3].parse().unwrap());
    for dy in -6..=6 {
        let mut line = String::new();
        for dx in -6..=6 {
            let p = img.get_pixel((u + dx) as u32, (v + dy) as u32).0;
            let (h, s, vv) = hsv(p);
            line += &format!(
                "{:02}/{:02}/{:02} ",
                (h * 100.0) as i32,
                (s * 100.0) as i32,
                (vv * 100.0) as i32
            );
        }
        println!("{line}");
    }
    for b in detect_balls(&img, None, &BallOptions::default())
        .iter()
        .take(5)
    {
        println!("{:?} r {:.1} score {:.2}", b.pixel, b.radius_px, b.score);
    }
}
