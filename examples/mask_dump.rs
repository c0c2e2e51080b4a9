//! Dev tool: the white-line mask of an image, and its centre points, as a PNG.
//! `mask_dump IMAGE OUT.png`
use ballboy::vision::lines::{centre_points, LineOptions};
use ballboy::vision::mask::{white_line_mask, WhiteMaskOptions};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let img = image::open(&a[1]).unwrap().to_rgb8();
    let mut o = WhiteMaskOptions::default();
    if let Some(c) = std::env::var("CONTRAST").ok().and_then(|s| s.parse().ok()) {
        o.contrast_min = c;
        o.ridge_contrast_min = o.ridge_contrast_min.max(c);
    }
    let m = white_line_mask(&img, &o);
    let mut out = image::RgbImage::new(m.width, m.height);
    for (i, &d) in m.data.iter().enumerate() {
        if d != 0 {
            out.put_pixel(
                i as u32 % m.width,
                i as u32 / m.width,
                image::Rgb([120, 120, 120]),
            );
        }
    }
    let max_run = (LineOptions::default().max_run_frac * f64::from(m.width)).round() as usize;
    let pts = centre_points(&m, max_run);
    for p in &pts {
        out.put_pixel(p[0] as u32, p[1] as u32, image::Rgb([255, 0, 0]));
    }
    println!("mask {} px, {} centre points", m.count(), pts.len());
    out.save(&a[2]).unwrap();
}
