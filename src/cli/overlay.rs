//! Drawing analysis overlays onto an image (anti-aliasing is not needed for a check image).

use crate::calibration::Analysis;
use crate::camera::Camera;
use crate::court::Court;
use image::RgbImage;

fn blend(img: &mut RgbImage, x: i64, y: i64, c: [u8; 3], a: f32) {
    if x < 0 || y < 0 || x >= i64::from(img.width()) || y >= i64::from(img.height()) {
        return;
    }
    let p = img.get_pixel_mut(x as u32, y as u32);
    for (ch, cc) in p.0.iter_mut().zip(c) {
        *ch = (f32::from(*ch) * (1.0 - a) + f32::from(cc) * a).round() as u8;
    }
}

/// A line segment `thickness` pixels wide.
pub fn line(img: &mut RgbImage, a: [f64; 2], b: [f64; 2], c: [u8; 3], thickness: f64) {
    let len = (b[0] - a[0]).hypot(b[1] - a[1]);
    if !len.is_finite() || len > 1e6 {
        return;
    }
    let n = (len.ceil() as usize).max(1);
    let r = (thickness / 2.0).max(0.5);
    for i in 0..=n {
        let t = i as f64 / n as f64;
        let (x, y) = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]));
        let ri = r.ceil() as i64;
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                if ((dx * dx + dy * dy) as f64) <= r * r + 0.25 {
                    blend(img, x.round() as i64 + dx, y.round() as i64 + dy, c, 1.0);
                }
            }
        }
    }
}

/// A circle outline.
pub fn circle(img: &mut RgbImage, c: [f64; 2], radius: f64, col: [u8; 3], thickness: f64) {
    let n = ((radius * 6.3).ceil() as usize).max(12);
    for i in 0..n {
        let a0 = i as f64 / n as f64 * std::f64::consts::TAU;
        let a1 = (i + 1) as f64 / n as f64 * std::f64::consts::TAU;
        line(
            img,
            [c[0] + radius * a0.cos(), c[1] + radius * a0.sin()],
            [c[0] + radius * a1.cos(), c[1] + radius * a1.sin()],
            col,
            thickness,
        );
    }
}

const FAMILY: [[u8; 3]; 2] = [[255, 60, 60], [60, 140, 255]];
const OTHER: [u8; 3] = [160, 160, 160];
const MODEL: [u8; 3] = [255, 220, 0];

/// Draw the analysis: mask pixels tinted, lines by family, vanishing points (an arrow towards
/// each one outside the frame), the horizon and the reprojected court model.
pub fn draw_analysis(img: &mut RgbImage, a: &Analysis) {
    let (w, h) = (f64::from(img.width()), f64::from(img.height()));
    let th = (w / 800.0).max(1.0);
    for y in 0..a.mask.height {
        for x in 0..a.mask.width {
            if a.mask.get(i64::from(x), i64::from(y)) != 0 {
                blend(img, i64::from(x), i64::from(y), [0, 255, 255], 0.45);
            }
        }
    }
    for (i, l) in a.lines.iter().enumerate() {
        let c = a.families[i].map_or(OTHER, |f| FAMILY[f as usize]);
        line(img, l.p0, l.p1, c, th * 1.5);
    }
    let centre = [w / 2.0, h / 2.0];
    for (f, vp) in a.vanishing_points.iter().enumerate() {
        let Some(vp) = vp else { continue };
        if vp[0] >= 0.0 && vp[1] >= 0.0 && vp[0] < w && vp[1] < h {
            circle(img, *vp, 12.0 * th, FAMILY[f], th * 2.0);
        } else {
            // Arrow from the centre towards the point, ending at the frame's inner margin.
            let (dx, dy) = (vp[0] - centre[0], vp[1] - centre[1]);
            let n = dx.hypot(dy).max(1e-9);
            let (ux, uy) = (dx / n, dy / n);
            let reach =
                ((w / 2.0 - 20.0) / ux.abs().max(1e-9)).min((h / 2.0 - 20.0) / uy.abs().max(1e-9));
            let tip = [centre[0] + ux * reach, centre[1] + uy * reach];
            let tail = [
                centre[0] + ux * (reach - 120.0 * th),
                centre[1] + uy * (reach - 120.0 * th),
            ];
            line(img, tail, tip, FAMILY[f], th * 3.0);
            for s in [-1.0, 1.0] {
                let (bx, by) = (-ux * 0.94 - s * uy * 0.34, -uy * 0.94 + s * ux * 0.34);
                line(
                    img,
                    tip,
                    [tip[0] + bx * 30.0 * th, tip[1] + by * 30.0 * th],
                    FAMILY[f],
                    th * 3.0,
                );
            }
        }
    }
    if let Ok(cal) = &a.calibration {
        draw_court_model(img, &cal.camera, th);
        let hz = cal.camera.horizon();
        if hz[1].abs() > 1e-9 {
            let y0 = -(hz[2]) / hz[1];
            let y1 = -(hz[0] * w + hz[2]) / hz[1];
            line(img, [0.0, y0], [w, y1], [255, 0, 255], th);
        }
    }
}

/// The court model's centre lines projected with the camera (following lens distortion).
pub fn draw_court_model(img: &mut RgbImage, cam: &Camera, th: f64) {
    for l in Court::default().lines() {
        let (a, b) = l.centre_segment();
        let n = 40;
        let mut prev = None;
        for k in 0..=n {
            let t = f64::from(k) / f64::from(n);
            let p = crate::court::CourtPoint::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
            let q = cam.project_ground(p).map(|q| [q.u, q.v]);
            if let (Some(p0), Some(p1)) = (prev, q) {
                line(img, p0, p1, MODEL, th);
            }
            prev = q;
        }
    }
    for k in Court::keypoints() {
        if let Some(q) = cam.project_ground(k.court_m) {
            circle(img, [q.u, q.v], 4.0 * th, MODEL, th);
        }
    }
}

/// 3×5 glyphs for the labels (digits, sign, point, comma, space, `m`, brackets), one row per
/// 3-bit number, top first.
fn glyph(c: char) -> Option<[u8; 5]> {
    Some(match c {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 3, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 2, 2],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        '-' => [0, 0, 7, 0, 0],
        '.' => [0, 0, 0, 0, 2],
        ',' => [0, 0, 0, 2, 4],
        '(' => [1, 2, 2, 2, 1],
        ')' => [4, 2, 2, 2, 4],
        'm' => [0, 0, 7, 7, 5],
        ' ' => [0; 5],
        _ => return None,
    })
}

/// Text at `pos` (top-left), each glyph pixel a `scale`×`scale` square, on a dark backing so it
/// reads on any surface. Characters without a glyph are skipped.
pub fn text(img: &mut RgbImage, pos: [f64; 2], s: &str, col: [u8; 3], scale: u32) {
    let sc = i64::from(scale.max(1));
    let n = s.chars().filter(|c| glyph(*c).is_some()).count() as i64;
    let (x0, y0) = (pos[0].round() as i64, pos[1].round() as i64);
    for y in y0 - sc..y0 + 6 * sc {
        for x in x0 - sc..x0 + n * 4 * sc {
            blend(img, x, y, [0, 0, 0], 0.55);
        }
    }
    for (k, g) in s.chars().filter_map(glyph).enumerate() {
        for (r, bits) in g.iter().enumerate() {
            for cbit in 0..3 {
                if bits & (4 >> cbit) != 0 {
                    for dy in 0..sc {
                        for dx in 0..sc {
                            blend(
                                img,
                                x0 + (k as i64 * 4 + cbit) * sc + dx,
                                y0 + r as i64 * sc + dy,
                                col,
                                1.0,
                            );
                        }
                    }
                }
            }
        }
    }
}

/// A rectangle outline `[x, y, w, h]`.
pub fn rect(img: &mut RgbImage, b: [f64; 4], col: [u8; 3], thickness: f64) {
    let [x, y, w, h] = b;
    for (a, e) in [
        ([x, y], [x + w, y]),
        ([x + w, y], [x + w, y + h]),
        ([x + w, y + h], [x, y + h]),
        ([x, y + h], [x, y]),
    ] {
        line(img, a, e, col, thickness);
    }
}

fn court_label(p: Option<[f64; 2]>) -> Option<String> {
    p.map(|g| format!("({:.2}, {:.2}) m", g[0], g[1]))
}

/// Balls (circle, court position) and players (box, feet, court position).
pub fn draw_detections(
    img: &mut RgbImage,
    balls: &[crate::vision::ball::Ball],
    players: &[crate::vision::people::Player],
) {
    let scale = (img.width() / 640).max(2);
    for b in balls {
        circle(img, b.pixel, b.radius_px + 6.0, [255, 255, 0], 2.0);
        if let Some(t) = court_label(b.court_m) {
            text(
                img,
                [
                    b.pixel[0] + b.radius_px + 10.0,
                    b.pixel[1] - 3.0 * f64::from(scale),
                ],
                &t,
                [255, 255, 0],
                scale,
            );
        }
    }
    for p in players {
        rect(img, p.bbox_px, [255, 0, 255], 2.0);
        circle(img, p.feet_px, 4.0, [255, 0, 255], 2.0);
        if let Some(t) = court_label(p.feet_court_m) {
            text(
                img,
                [p.bbox_px[0], p.feet_px[1] + 8.0],
                &t,
                [255, 120, 255],
                scale,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_draws_its_glyphs_and_skips_unknown_characters() {
        let mut img = RgbImage::new(60, 20);
        text(&mut img, [2.0, 2.0], "1.5 m?", [255, 255, 255], 2);
        let lit = img.pixels().filter(|p| p.0 == [255, 255, 255]).count();
        // '1' 8 cells, '.' 1, '5' 11, ' ' 0, 'm' 8, '?' none: 28 cells of 2×2 pixels.
        assert_eq!(lit, 28 * 4);
    }
}
