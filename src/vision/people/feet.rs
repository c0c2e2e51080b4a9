//! The feet: the legs followed down below the window, and the ground point between the feet
//! placed on the court.

use super::*;
use crate::camera::Posed;

/// Refine the feet of a detection and place it on the court.
///
/// None when no legs are found below the window's person.
pub(super) fn place(img: &RgbImage, camera: Option<&Posed>, d: Detection) -> Option<Player> {
    let [x, y, bw, bh] = d.bbox_px;
    let top_v = y + HEAD_FRAC * bh;
    let (fu, fv) = refine_feet(img, [x, y, bw, bh], camera)?;
    let feet_court = camera.and_then(|c| c.court_from_image(ImagePoint::new(fu, fv)));
    let height_m = camera
        .zip(feet_court)
        .and_then(|(c, g)| standing_height(c, g, top_v));
    let ph = (fv - top_v).max(1.0);
    let pw = ph * 0.35;
    Some(Player {
        window_px: d.bbox_px,
        bbox_px: [fu - pw / 2.0, top_v, pw, ph],
        feet_px: [fu, fv],
        feet_court_m: feet_court.map(|g| [g.x, g.y]),
        height_m,
        score: d.score,
        support: 0,
    })
}

/// Per-channel median of a row segment of `img` (every second pixel).
pub(super) fn row_median(
    img: &RgbImage,
    v: u32,
    u0: u32,
    u1: u32,
    buf: &mut [Vec<u8>; 3],
) -> [f64; 3] {
    channel_median((u0..=u1).step_by(2).map(|u| img.get_pixel(u, v).0), buf)
}

/// The feet of the person found by window `b`: from the knees down, the pixels of the window's
/// middle that differ from their row's ground colour (the median of a row segment twice the
/// window's width) and are not its shadow belong to the legs; they are followed down as long as
/// they stay connected, through short gaps, past the window's bottom if the legs go on (the
/// detector often frames head to knees). Returns the ground point between the feet: across, the
/// middle of the legs' extent over the last rows; down, the mean bottom row of the columns that
/// end near the lowest one (both feet of a stride). With a camera, paint that lies on a court
/// line is ground, not legs (a line running through the feet would lead the legs down it).
pub(super) fn refine_feet(
    img: &RgbImage,
    b: [f64; 4],
    camera: Option<&Posed>,
) -> Option<(f64, f64)> {
    let court = crate::court::Court::default();
    let court_lines = court.lines();
    let on_court_line = |u: i64, v: i64| {
        camera.is_some_and(|cam| {
            // The pixel's footprint: its centre and its four neighbours' on the ground.
            [(0, 0), (-1, 0), (1, 0), (0, -1), (0, 1)]
                .iter()
                .any(|&(du, dv)| {
                    cam.court_from_image(ImagePoint::new((u + du) as f64, (v + dv) as f64))
                        .is_some_and(|g| court_lines.iter().any(|l| l.contains(g)))
                })
        })
    };
    let (iw, ih) = (i64::from(img.width()), i64::from(img.height()));
    let [x, y, bw, bh] = b;
    let c0 = (x + bw * 0.15).round().max(0.0) as i64;
    let c1 = ((x + bw * 0.85).round() as i64).min(iw - 1);
    let (g0, g1) = (
        (x - bw * 0.5).round().max(0.0) as u32,
        ((x + bw * 1.5).round() as i64).min(iw - 1) as u32,
    );
    let knee = (y + bh * 0.62).round().max(0.0) as i64;
    let end = ((y + bh * 1.6).round() as i64).min(ih - 1);
    if c1 <= c0 || knee >= end {
        return None;
    }
    let width = (c1 - c0 + 1) as usize;
    let min_px = ((bw * 0.02).round() as usize).max(1);
    let max_gap = ((bh * 0.03).round() as i64).max(2);
    let grow = ((bw * 0.01).round() as usize).max(1);
    let mut buf: [Vec<u8>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    let mut prev: Option<Vec<bool>> = None;
    let mut lowest: Option<i64> = None;
    let mut spans: Vec<(i64, usize, usize)> = Vec::new();
    // Per column of the legs, the lowest row where it is still a leg pixel.
    let mut col_low: Vec<Option<i64>> = vec![None; width];
    let mut gap = 0;
    let grounds: Vec<[f64; 3]> = (knee..=end)
        .map(|v| row_median(img, v as u32, g0, g1, &mut buf))
        .collect();
    // The paint's own colour, from the lines beside the legs (the brightest tenth).
    let line_rgb = camera.and_then(|_| {
        let mut paint: Vec<[u8; 3]> = Vec::new();
        for (k, v) in (knee..=end).enumerate().step_by(2) {
            for u in (i64::from(g0)..=i64::from(g1)).step_by(2) {
                let p = img.get_pixel(u as u32, v as u32).0;
                if (u < c0 || u > c1) && is_paint(p, grounds[k]) && on_court_line(u, v) {
                    paint.push(p);
                }
            }
        }
        paint.sort_by_key(|p| p.iter().map(|&c| u32::from(c)).sum::<u32>());
        paint.get(paint.len() * 9 / 10).copied()
    });
    for (k, v) in (knee..=end).enumerate() {
        let ground = grounds[k];
        let row = leg_pixels(img, v, [c0, c1], ground, line_rgb, &on_court_line);
        // Legs only narrow or widen slowly downwards; a court line or a shadow leaving the feet
        // sideways is cut off where it leaves the legs' span.
        let row: Vec<bool> = match &prev {
            None => row,
            Some(p) => {
                let lo = p.iter().position(|b| *b).unwrap_or(0).saturating_sub(grow);
                let hi = (p.iter().rposition(|b| *b).unwrap_or(width - 1) + grow).min(width - 1);
                (0..width)
                    .map(|i| {
                        row[i]
                            && i >= lo
                            && i <= hi
                            && (i.saturating_sub(2)..=(i + 2).min(width - 1)).any(|j| p[j])
                    })
                    .collect()
            }
        };
        let cols: Vec<usize> = (0..width).filter(|i| row[*i]).collect();
        // A row lit almost all across is a court line or a ground edge, not legs: step over it.
        if cols.len() * 10 > width * 7 {
            continue;
        }
        if cols.len() < min_px {
            if prev.is_some() {
                gap += 1;
                if gap > max_gap {
                    break;
                }
            }
            continue;
        }
        gap = 0;
        for &c in &cols {
            col_low[c] = Some(v);
        }
        spans.push((v, cols[0], cols[cols.len() - 1]));

        lowest = Some(v);
        prev = Some(row);
    }
    let lowest = lowest?;
    // Between the feet: the middle of the legs' extent over the last few rows.
    let foot_rows = ((bh * 0.04).round() as i64).max(2);
    let (mut lo, mut hi) = (usize::MAX, 0);
    for &(v, a, b) in &spans {
        if v > lowest - foot_rows {
            lo = lo.min(a);
            hi = hi.max(b);
        }
    }
    // A walking player's front foot is lower in the image than the back one, and the ground
    // point under the body lies between them: the mean of the columns' lowest rows near the
    // bottom (both feet; not the columns between the legs, which end far higher).
    let near: Vec<f64> = col_low
        .iter()
        .flatten()
        .filter(|&&v| v >= lowest - FEET_BAND * bh.round() as i64 / 100)
        .map(|&v| v as f64)
        .collect();
    let v_feet = if near.is_empty() {
        lowest as f64
    } else {
        near.iter().sum::<f64>() / near.len() as f64
    };
    Some((c0 as f64 + 0.5 * (lo + hi) as f64, v_feet + 0.5))
}

/// Row `v`'s pixels in columns `c0..=c1` (`cols`) that may be legs: not the row's `ground` colour
/// and not court-line paint (`line` its colour; `on_court_line` tells the line's footprint);
/// nor the line's fringe (a pixel beside its paint: a blend the paint test misses), which would
/// lead the legs down a thin far line one pixel wide.
fn leg_pixels(
    img: &RgbImage,
    v: i64,
    cols: [i64; 2],
    ground: [f64; 3],
    line: Option<[u8; 3]>,
    on_court_line: &impl Fn(i64, i64) -> bool,
) -> Vec<bool> {
    let [c0, c1] = cols;
    let iw = i64::from(img.width());
    // The paint on this row, one pixel beyond the columns on each side.
    let paint: Vec<bool> = (c0 - 1..=c1 + 1)
        .map(|u| {
            (0..iw).contains(&u) && {
                let p = img.get_pixel(u as u32, v as u32).0;
                is_line_or_its_blend(p, ground, line) && on_court_line(u, v)
            }
        })
        .collect();
    (c0..=c1)
        .zip(0..)
        .map(|(u, i)| {
            let p = img.get_pixel(u as u32, v as u32).0;
            differs_from_ground(p, ground) && !paint[i] && !paint[i + 1] && !paint[i + 2]
        })
        .collect()
}

/// How far above the lowest leg pixel a foot's bottom may be, percent of the window height.
pub(super) const FEET_BAND: i64 = 8;

/// Whether pixel `p` on a court line's footprint is the line (its paint `line`, or a blend of
/// the paint and the ground `g` at the line's edge) rather than something on it (a shoe).
/// Without the paint's colour, any paint-like pixel is the line.
fn is_line_or_its_blend(p: [u8; 3], g: [f64; 3], line: Option<[u8; 3]>) -> bool {
    let Some(l) = line else {
        return is_paint(p, g);
    };
    let p = p.map(f64::from);
    let l = l.map(f64::from);
    let (ps, gs, ls) = (
        p.iter().sum::<f64>(),
        g.iter().sum::<f64>(),
        l.iter().sum::<f64>(),
    );
    if ls - gs < 30.0 {
        return is_paint(p.map(|c| c as u8), g);
    }
    let a = ((ps - gs) / (ls - gs)).clamp(0.0, 1.0);
    let r2: f64 = (0..3)
        .map(|c| (p[c] - (g[c] + a * (l[c] - g[c]))).powi(2))
        .sum();
    a > 0.15 && r2.sqrt() < LINE_BLEND_TOL
}

/// How far (RGB distance) a pixel may be from the blend of ground and paint its brightness
/// predicts and still be the line.
const LINE_BLEND_TOL: f64 = 18.0;

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether pixel (`u`, `v`) of `cam` lies on one of `lines`.
    fn on_line(cam: &Camera, lines: &[crate::court::CourtLine], u: i64, v: i64) -> bool {
        cam.court_from_image(ImagePoint::new(u as f64, v as f64))
            .is_some_and(|g| lines.iter().any(|l| l.contains(g)))
    }

    /// A camera behind the near baseline, a court drawn as it sees it (green, white lines), two
    /// dark legs whose left foot stands just left of the left sideline at row 300, and, if
    /// `fringe`, the line's left edge below the feet one pixel wide in grey (a blend of paint
    /// and ground that is neither). The image, the camera and the window round the person.
    fn legs_beside_a_line(fringe: bool) -> (RgbImage, Camera, [f64; 4]) {
        let cam = Camera::new(640, 480, [16.0, 0.0, 4.0], 180.0, 18.0, 900.0);
        let lines = crate::court::Court::default().lines();
        // The line's leftmost pixel on rows 300 to 329 (the feet's row and those below).
        let left_edge: Vec<i64> = (300..330)
            .map(|v| (0..640).find(|&u| on_line(&cam, &lines, u, v)).unwrap_or(0))
            .collect();
        let a = left_edge[0];
        let img = RgbImage::from_fn(640, 480, |u, v| {
            let (u, v) = (i64::from(u), i64::from(v));
            let leg = (250..=300).contains(&v)
                && ((a - 4..=a - 2).contains(&u) || (a - 12..=a - 10).contains(&u));
            if leg {
                image::Rgb([30, 25, 20])
            } else if on_line(&cam, &lines, u, v) {
                image::Rgb([235, 243, 230])
            } else if fringe && (301..330).contains(&v) && u == left_edge[(v - 300) as usize] - 1 {
                image::Rgb([110, 110, 110])
            } else {
                image::Rgb([70, 140, 80])
            }
        });
        (img, cam, [(a - 30) as f64, 200.0, 36.0, 100.0])
    }

    #[test]
    fn the_fringe_of_a_line_below_the_feet_is_not_a_leg() {
        for fringe in [false, true] {
            let (img, cam, b) = legs_beside_a_line(fringe);
            let (_, v) = refine_feet(&img, b, Some(&cam.posed())).expect("legs found");
            assert!((v - 300.5).abs() < 1.5, "fringe {fringe}: feet at row {v}");
        }
    }
}
