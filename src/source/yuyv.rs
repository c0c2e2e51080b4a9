//! YUYV 4:2:2 frames (what UVC webcams send when not MJPEG) to RGB. Pure, so it is built and
//! tested without the `webcam` feature that reads the frames.

use image::RgbImage;

/// YUYV 4:2:2 to RGB (BT.601, limited range); None when `data` is shorter than `w`×`h` pixels.
pub fn yuyv_to_rgb(data: &[u8], w: u32, h: u32) -> Option<RgbImage> {
    let (w, h) = (w as usize, h as usize);
    if data.len() < w * h * 2 {
        return None;
    }
    let mut out = vec![0u8; w * h * 3];
    for (i, px) in data[..w * h * 2].chunks_exact(4).enumerate() {
        let (y0, u, y1, v) = (
            f32::from(px[0]),
            f32::from(px[1]) - 128.0,
            f32::from(px[2]),
            f32::from(px[3]) - 128.0,
        );
        for (k, y) in [y0, y1].into_iter().enumerate() {
            let c = 1.164 * (y - 16.0);
            let rgb = [c + 1.596 * v, c - 0.392 * u - 0.813 * v, c + 2.017 * u];
            for (j, x) in rgb.into_iter().enumerate() {
                out[(2 * i + k) * 3 + j] = x.round().clamp(0.0, 255.0) as u8;
            }
        }
    }
    RgbImage::from_raw(w as u32, h as u32, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yuyv_grey_and_colour() {
        // Two pixels of mid grey, two of pure-ish red.
        let grey = yuyv_to_rgb(&[126, 128, 126, 128], 2, 1).unwrap();
        assert!(grey
            .pixels()
            .all(|p| (i32::from(p[0]) - 128).abs() <= 2 && p[0] == p[1]));
        let red = yuyv_to_rgb(&[81, 90, 81, 240], 2, 1).unwrap();
        let p = red.get_pixel(0, 0);
        assert!(p[0] > 230 && p[1] < 20 && p[2] < 20, "{p:?}");
        // Three bytes short of a 2×2 frame.
        assert!(yuyv_to_rgb(&[128; 5], 2, 2).is_none());
    }
}
