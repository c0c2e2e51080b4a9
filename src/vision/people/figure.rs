//! The figure mask: what is neither ground, shadow nor line paint, so windows are scored only
//! where something stands on the ground.

use super::*;
use crate::court::Court;

/// Where something stands on the ground: a quarter-resolution map of the pixels that differ from
/// the ground colour around them (as [`differs_from_ground`] judges, so shadows stay ground), with
/// per-row prefix sums for O(1) counts along a row. The ground colour at a pixel is judged three
/// ways, the median of the row over ±4 chunks of 64 pixels and over the 4 chunks to its left and
/// to its right (for a surface's edge); a pixel differing from all three is figure. A person
/// narrower than four chunks never sets the ground colour of its own pixels. With a camera, a
/// white pixel is line paint only where the camera sees a court line (a white shirt is figure).
pub(super) struct FigureMask {
    pub(super) w: usize,
    pub(super) h: usize,
    /// `prefix[r * (w + 1) + c]`: figure pixels in row r before column c.
    pub(super) prefix: Vec<u32>,
}

impl FigureMask {
    pub(super) fn new(img: &RgbImage, camera: Option<&Camera>) -> Self {
        let (w, h) = (
            img.width() as usize / FIGURE_STEP,
            img.height() as usize / FIGURE_STEP,
        );
        let lines = camera.map(|cam| line_cells(cam, w, h));
        let on_line = |r: usize, c: usize| lines.as_ref().is_none_or(|l| l[r * w + c]);
        // Where the camera sees a line, dusted paint is paint too; without a camera only white.
        let paint = if lines.is_some() {
            is_line_paint
        } else {
            is_paint
        };
        let nch = w.div_ceil(FIGURE_CHUNK).max(1);
        let mut prefix = vec![0u32; h * (w + 1)];
        let mut raw = vec![false; w * h];
        let mut row = vec![[0u8; 3]; w];
        let mut meds = vec![[0u8; 3]; nch];
        let mut buf: [Vec<u8>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        for r in 0..h {
            let v = (r * FIGURE_STEP + FIGURE_STEP / 2) as u32;
            for (c, px) in row.iter_mut().enumerate() {
                *px = img
                    .get_pixel((c * FIGURE_STEP + FIGURE_STEP / 2) as u32, v)
                    .0;
            }
            for (k, m) in meds.iter_mut().enumerate() {
                let a = k * FIGURE_CHUNK;
                let b = (a + FIGURE_CHUNK).min(w);
                let med = channel_median(row[a..b].iter().copied(), &mut buf);
                *m = med.map(|x| x as u8);
            }
            let mut grounds = [[0.0; 3]; 3];
            let mut chunk = usize::MAX;
            for c in 0..w {
                if c / FIGURE_CHUNK != chunk {
                    chunk = c / FIGURE_CHUNK;
                    let lo = chunk.saturating_sub(4);
                    let hi = (chunk + 4).min(nch - 1);
                    grounds[0] = channel_median(meds[lo..=hi].iter().copied(), &mut buf);
                    grounds[1] = if chunk > 0 {
                        channel_median(meds[lo..chunk].iter().copied(), &mut buf)
                    } else {
                        grounds[0]
                    };
                    grounds[2] = if chunk + 1 < nch {
                        channel_median(meds[chunk + 1..=hi].iter().copied(), &mut buf)
                    } else {
                        grounds[0]
                    };
                }
                raw[r * w + c] = !(on_line(r, c) && paint(row[c], grounds[0]))
                    && grounds.iter().all(|&g| differs_from_ground(row[c], g));
            }
        }
        // The blended edges of court lines are specks and single-pixel streaks: a figure pixel
        // has a figure neighbour across and one above or below.
        for r in 0..h {
            let pre = &mut prefix[r * (w + 1)..(r + 1) * (w + 1)];
            for c in 0..w {
                let at = |rr: usize, cc: usize| raw[rr * w + cc];
                let fig = at(r, c)
                    && ((c > 0 && at(r, c - 1)) || (c + 1 < w && at(r, c + 1)))
                    && ((r > 0 && at(r - 1, c)) || (r + 1 < h && at(r + 1, c)));
                pre[c + 1] = pre[c] + u32::from(fig);
            }
        }
        Self { w, h, prefix }
    }

    /// True when at least the fraction `min_frac` of the rows `v0..v1` (image pixels) holds a
    /// figure pixel in columns `u0..u1`.
    pub(super) fn stands(&self, u0: f64, u1: f64, v0: f64, v1: f64, min_frac: f64) -> bool {
        let q = FIGURE_STEP as f64;
        let c0 = ((u0 / q).floor().max(0.0) as usize).min(self.w);
        let c1 = ((u1 / q).ceil().max(0.0) as usize).min(self.w);
        let r0 = ((v0 / q).floor().max(0.0) as usize).min(self.h);
        let r1 = ((v1 / q).ceil().max(0.0) as usize).min(self.h);
        if c1 <= c0 || r1 <= r0 {
            return false;
        }
        let need = (min_frac * (r1 - r0) as f64).ceil() as usize;
        let mut hits = 0;
        for r in r0..r1 {
            if hits >= need {
                return true;
            }
            // Not enough rows left to get there.
            if hits + (r1 - r) < need {
                return false;
            }
            let row = &self.prefix[r * (self.w + 1)..];
            hits += usize::from(row[c1] > row[c0]);
        }
        hits >= need
    }
}

/// The cells of a `w` × `h` figure mask (quarter resolution) that lie on a court line as `cam`
/// sees it: within half the line's width in the image, and [`LINE_MARGIN_PX`] more, of its
/// centre line (followed a metre at a time, for the lens's bending).
fn line_cells(cam: &Camera, w: usize, h: usize) -> Vec<bool> {
    let mut cells = vec![false; w * h];
    let q = FIGURE_STEP as f64;
    let centre = |k: usize| k as f64 * q + (FIGURE_STEP / 2) as f64;
    for line in Court::default().lines() {
        let (a, b) = line.centre_segment();
        let n = (a.distance(b).ceil() as usize).max(1);
        let at = |t: f64| CourtPoint::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
        // Across the line on the ground, half its width.
        let (dx, dy) = ((b.y - a.y) / a.distance(b), (a.x - b.x) / a.distance(b));
        let half_m = 0.5 * line.width_m();
        for k in 0..n {
            let (t0, t1) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
            let mid = at(0.5 * (t0 + t1));
            let edge = CourtPoint::new(mid.x + dx * half_m, mid.y + dy * half_m);
            let (Some(p0), Some(p1), Some(pm), Some(pe)) = (
                cam.project_ground(at(t0)),
                cam.project_ground(at(t1)),
                cam.project_ground(mid),
                cam.project_ground(edge),
            ) else {
                continue;
            };
            let tol = pm.distance(pe) + LINE_MARGIN_PX;
            let (u0, u1) = (p0.u.min(p1.u) - tol, p0.u.max(p1.u) + tol);
            let (v0, v1) = (p0.v.min(p1.v) - tol, p0.v.max(p1.v) + tol);
            if !(u1 >= 0.0 && v1 >= 0.0 && u0 < w as f64 * q && v0 < h as f64 * q) {
                continue;
            }
            let cell = |x: f64, n: usize| ((x / q).max(0.0) as usize).min(n);
            for r in cell(v0, h)..cell(v1 + q, h) {
                for c in cell(u0, w)..cell(u1 + q, w) {
                    let d = crate::geometry::point_segment_distance(
                        [centre(c), centre(r)],
                        [p0.u, p0.v],
                        [p1.u, p1.v],
                    );
                    if d <= tol {
                        cells[r * w + c] = true;
                    }
                }
            }
        }
    }
    cells
}

/// How far off a court line's edge, pixels, white still counts as its paint: the calibration's
/// error, and the line's blur.
const LINE_MARGIN_PX: f64 = 6.0;

/// Quarter resolution of the figure mask.
pub(super) const FIGURE_STEP: usize = 4;
/// Chunk width of the figure mask's row medians, quarter-resolution pixels.
pub(super) const FIGURE_CHUNK: usize = 16;

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgb;

    /// With a camera, white is line paint only on a court line: a player in white standing off
    /// the lines is figure, the lines are not (without a camera all white is paint).
    #[test]
    fn a_white_shirt_is_figure_where_no_line_is() {
        let cam = Camera::looking_at(640, 480, [20.0, 0.0, 5.0], [3.0, 0.0, 0.0], 700.0);
        let court = Court::default();
        let (feet, head) = (
            cam.project_ground(CourtPoint::new(9.0, 2.0)).unwrap(),
            cam.project([9.0, 2.0, 1.8]).unwrap(),
        );
        let half_w = 0.2 * (feet.v - head.v);
        let in_figure = |u: f64, v: f64| (u - feet.u).abs() <= half_w && v >= head.v && v <= feet.v;
        let white = Rgb([235, 235, 235]);
        let img = RgbImage::from_fn(640, 480, |x, y| {
            let (u, v) = (f64::from(x), f64::from(y));
            let ground = cam.court_from_image(ImagePoint::new(u, v));
            if in_figure(u, v) {
                // No line's paint under the figure: what it covers is the test's.
                assert!(
                    !ground.is_some_and(|g| court.on_line(g)),
                    "a line at ({x}, {y})"
                );
                white
            } else if ground.is_some_and(|g| court.on_line(g)) {
                white
            } else {
                Rgb([70, 140, 80])
            }
        });
        let (u0, u1, v0, v1) = (feet.u - half_w, feet.u + half_w, head.v, feet.v);
        let with = FigureMask::new(&img, Some(&cam));
        // (The far service line passes behind the figure, thinner than a pixel there: the white
        // within a few pixels of it is paint.)
        assert!(with.stands(u0, u1, v0, v1, 0.8), "the white figure");
        let without = FigureMask::new(&img, None);
        assert!(!without.stands(u0, u1, v0, v1, 0.1), "all white is paint");
        // Every line, near and far, is paint with the camera too: nothing stands on a line
        // (the cells over a line, away from the figure).
        let mut on_lines = 0;
        for r in 0..with.h {
            for c in 0..with.w {
                let (u, v) = ((c * FIGURE_STEP + 2) as f64, (r * FIGURE_STEP + 2) as f64);
                let on = cam
                    .court_from_image(ImagePoint::new(u, v))
                    .is_some_and(|g| court.on_line(g));
                if on && !in_figure(u, v) && (u - feet.u).abs() > half_w + 8.0 {
                    on_lines += 1;
                    let q = FIGURE_STEP as f64;
                    assert!(!with.stands(u, u + q, v, v + q, 0.5), "line at ({u}, {v})");
                }
            }
        }
        assert!(on_lines > 100, "{on_lines} cells on lines");
    }
}
