//! Dev tool: cut a window out of an image and enlarge it (nearest neighbour) to a PNG, to look at
//! a ball or a line by eye. `crop IMAGE CX CY HALF SCALE OUT.png`
fn main() {
    let a: Vec<String> = std::env::args().collect();
    if a.len() != 7 {
        eprintln!("usage: crop IMAGE CX CY HALF SCALE OUT.png");
        std::process::exit(2);
    }
    let img = image::open(&a[1]).unwrap_or_else(|e| {
        eprintln!("{}: {e}", a[1]);
        std::process::exit(1)
    });
    let img = img.to_rgb8();
    let p = |i: usize| -> i64 { a[i].parse().expect("an integer") };
    let (cx, cy, half, scale) = (p(2), p(3), p(4), p(5));
    let side = (2 * half + 1) as u32;
    let out = image::RgbImage::from_fn(side * scale as u32, side * scale as u32, |x, y| {
        let u = cx - half + (x as i64) / scale;
        let v = cy - half + (y as i64) / scale;
        if u < 0 || v < 0 || u >= img.width() as i64 || v >= img.height() as i64 {
            image::Rgb([255, 0, 255])
        } else {
            *img.get_pixel(u as u32, v as u32)
        }
    });
    out.save(&a[6]).unwrap();
}
