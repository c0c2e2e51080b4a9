//! The camera's last refinement, on the paint itself: across every court line the camera sees,
//! the centre of the painted stripe is measured in the image (the midpoint of its two edges, each
//! at half the stripe's height over the surface on its side, to a fraction of a pixel), and the
//! camera is fitted to those centres.
//!
//! The mask's centre points are the middles of runs of mask pixels: whole or half pixels, and
//! where the surface is textured the mask's speckle beside a thin far line falls in the same
//! band as the line and moves its points. Measured on real 07 (CourtCheck, from behind a
//! baseline), the far baseline's centre points lay 2.3 px above its paint's centre and the far
//! service line's 1.3 px, while the near lines' matched their paint within 0.2 px.

use super::*;
use crate::court::CourtLine;

/// Rounds of measuring the paint and refitting the camera.
const ROUNDS: usize = 3;

/// Least brightness (the largest channel, 0–255) by which a stripe stands above its
/// surroundings.
const MIN_CONTRAST: f64 = 20.0;

/// Widest reach of a profile either side of the projected line, pixels.
const MAX_REACH_PX: f64 = 16.0;

/// After the first round a stripe's centre further than this from the camera's line is not
/// the line's (a player's shoe, a shadow's edge, a line beside it), pixels.
const KEEP_PX: f64 = 2.5;

/// Steps along a line's length in which its samples in view are looked for.
const FINE_STEPS: usize = 1000;

/// Most samples across a line, spaced evenly along its image.
const MAX_SAMPLES: usize = 150;

/// Least spacing of the samples along a line's image, pixels.
const MIN_SPACING_PX: f64 = 3.0;

/// Narrowest image of a baseline whose width is measured, pixels (a thinner stripe's blur
/// widens it).
const MIN_WIDE_PX: f64 = 2.5;

/// Fewest widths for a baseline's width to be measured.
const MIN_WIDTHS: usize = 10;

/// Fewest measured centres for a line to count.
const MIN_PER_LINE: usize = 8;

/// The distance between two pixels (without `hypot`'s care for overflow, which costs).
fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// The brightness (largest channel) of `img` at `p`, bilinear; None outside.
fn brightness(img: &RgbImage, p: [f64; 2]) -> Option<f64> {
    let (w, h) = (img.width() as usize, img.height() as usize);
    if !(p[0] >= 0.0 && p[1] >= 0.0 && p[0] <= (w - 1) as f64 && p[1] <= (h - 1) as f64) {
        return None;
    }
    let (x0, y0) = (p[0] as usize, p[1] as usize);
    let (fx, fy) = (p[0] - x0 as f64, p[1] - y0 as f64);
    let (dx, dy) = (usize::from(x0 + 1 < w), usize::from(y0 + 1 < h));
    let raw = img.as_raw();
    let v = |x: usize, y: usize| {
        let i = 3 * (y * w + x);
        f64::from(raw[i].max(raw[i + 1]).max(raw[i + 2]))
    };
    let top = v(x0, y0) * (1.0 - fx) + v(x0 + dx, y0) * fx;
    let bottom = v(x0, y0 + dy) * (1.0 - fx) + v(x0 + dx, y0 + dy) * fx;
    Some(top * (1.0 - fy) + bottom * fy)
}

/// The centre of the bright stripe in `profile` (brightness at offsets −reach … reach in
/// half-pixel steps), offset from the middle: the midpoint of its two edges, each where the
/// profile crosses halfway between the stripe's peak and the surface on that side (the
/// outermost pixel and a half of the profile; a line often parts two surfaces, the court and its
/// run-off, and one threshold for both would move the centre towards the brighter one). None
/// without contrast against either side, when an edge is not found inside the profile (something
/// larger than a line), or when the stripe is wider than `max_width_px`.
fn stripe_centre(profile: &[f64], reach: f64, max_width_px: f64) -> Option<(f64, f64)> {
    let n = profile.len();
    // Each side's surface: the median of its outermost three samples (a pixel and a half).
    let side = 3;
    if n < 2 * side + 1 {
        return None;
    }
    let median3 = |v: &[f64]| v[0].min(v[1]).max(v[0].max(v[1]).min(v[2]));
    let (left, right) = (median3(&profile[..side]), median3(&profile[n - side..]));
    // The peak: the brightest sample between the sides.
    let (top, peak) = profile[side..n - side]
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(i, &v)| (i + side, v))?;
    if peak - left.max(right) < MIN_CONTRAST {
        return None;
    }
    // Each edge: the last sample above its level walking out from the peak, interpolated.
    let edge = |level: f64, step: isize| -> Option<f64> {
        let mut i = top as isize;
        loop {
            let j = i + step;
            if j < 0 || j >= n as isize {
                return None;
            }
            let (a, b) = (profile[i as usize], profile[j as usize]);
            if b < level {
                let f = (a - level) / (a - b);
                return Some(i as f64 + f * step as f64);
            }
            i = j;
        }
    };
    let lo = edge(0.5 * (peak + left), -1)?;
    let hi = edge(0.5 * (peak + right), 1)?;
    let width_px = 0.5 * (hi - lo);
    (width_px <= max_width_px).then(|| (-reach + 0.25 * (lo + hi), width_px))
}

/// The straight camera `h` and the lens: where court points land in the image.
#[derive(Clone, Copy)]
struct View<'a> {
    h: &'a Matrix3<f64>,
    lens: Lens,
    kappa: f64,
}

impl View<'_> {
    /// A court point's image pixel; None behind the camera or past a barrel lens's fold.
    fn px(&self, c: CourtPoint) -> Option<[f64; 2]> {
        let q = self.h * Vector3::new(c.x, c.y, 1.0);
        (q.z > 1e-12)
            .then(|| [q.x / q.z, q.y / q.z])
            .and_then(|p| self.lens.try_distort(self.kappa, p))
    }
}

/// A line's image at one of its points: the unit normal of the line's image there, and the
/// painted width along that normal, pixels.
struct Across {
    normal: [f64; 2],
    stripe_px: f64,
}

/// [`Across`] at court point `c` (its pixel `q`) of a line running along unit vector `dir`,
/// `half_w` metres either side of its centre.
fn across(
    view: View,
    (c, q): (CourtPoint, [f64; 2]),
    dir: [f64; 2],
    half_w: f64,
) -> Option<Across> {
    let side = [-dir[1] * half_w, dir[0] * half_w];
    let e0 = view.px(CourtPoint::new(c.x - side[0], c.y - side[1]))?;
    let e1 = view.px(CourtPoint::new(c.x + side[0], c.y + side[1]))?;
    // The normal comes from the tangent: the segment between the edges is only roughly across
    // the line's image.
    let f = view.px(CourtPoint::new(c.x + 0.01 * dir[0], c.y + 0.01 * dir[1]))?;
    let len = dist(f, q);
    if len < 1e-9 {
        return None;
    }
    let normal = [-(f[1] - q[1]) / len, (f[0] - q[0]) / len];
    let stripe_px = ((e1[0] - e0[0]) * normal[0] + (e1[1] - e0[1]) * normal[1])
        .abs()
        .max(1.0);
    Some(Across { normal, stripe_px })
}

/// Where a court line crosses the other lines (those across it), court metres.
fn crossings(line: &CourtLine, lines: &[CourtLine]) -> Vec<CourtPoint> {
    let (a, b) = line.centre_segment();
    let inside = |lo: f64, hi: f64, v: f64| v >= lo.min(hi) - 0.2 && v <= lo.max(hi) + 0.2;
    lines
        .iter()
        .filter(|o| o.id != line.id && o.id.along_x() != line.id.along_x())
        .filter_map(|o| {
            let (c, d) = o.centre_segment();
            let (x, y) = if line.id.along_x() {
                (c.x, a.y)
            } else {
                (a.x, c.y)
            };
            (inside(a.x, b.x, x)
                && inside(a.y, b.y, y)
                && inside(c.x, d.x, x)
                && inside(c.y, d.y, y))
            .then(|| CourtPoint::new(x, y))
        })
        .collect()
}

/// What [`measure`] found: the paint's centres, and the baselines' widths where they are wide
/// enough in the image to measure.
#[derive(Default)]
struct Measured {
    /// Image pixels, as the lens bends them, each with its model line's index.
    centres: Vec<Assigned>,
    baseline_widths_m: Vec<f64>,
}

/// The paint's centres across every model line the view sees, evenly along its image (at most
/// [`MAX_SAMPLES`], at least [`MIN_SPACING_PX`] apart), clear of the lines it crosses and of the
/// net's tape. After the first round (`strict`) a centre further than [`KEEP_PX`] from the view's
/// line is left out.
fn measure(
    img: &RgbImage,
    view: View,
    court: &Court,
    models: &[ModelLine],
    strict: bool,
) -> Measured {
    let lines: Vec<CourtLine> = court
        .lines()
        .into_iter()
        .filter(|l| !matches!(l.id, LineId::NearCentreMark | LineId::FarCentreMark))
        .collect();
    let tape: Vec<[[f64; 2]; 2]> = net_tape_px(view.h, img.width(), img.height())
        .into_iter()
        .map(|s| s.map(|p| view.lens.distort(view.kappa, p)))
        .collect();
    let (iw, ih) = (f64::from(img.width()), f64::from(img.height()));
    let mut out = Measured::default();
    for line in &lines {
        let Some(k) = models.iter().position(|m| m.id == line.id) else {
            continue;
        };
        let cross: Vec<[f64; 2]> = crossings(line, &lines)
            .into_iter()
            .filter_map(|x| view.px(x))
            .collect();
        let (a, b) = line.centre_segment();
        let length_m = a.distance(b).max(1e-9);
        let dir = [(b.x - a.x) / length_m, (b.y - a.y) / length_m];
        let half_w = 0.5 * (line.max.x - line.min.x).min(line.max.y - line.min.y);
        let baseline = matches!(line.id, LineId::NearBaseline | LineId::FarBaseline);
        let (mut found, mut widths) = (Vec::new(), Vec::new());
        // The part of the line in view (a line may run behind the camera or out of the image),
        // its length in the image, and the samples' spacing along it.
        let in_view: Vec<(CourtPoint, [f64; 2])> = (0..=FINE_STEPS)
            .filter_map(|i| {
                let t = i as f64 / FINE_STEPS as f64;
                let c = CourtPoint::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
                view.px(c)
                    .filter(|q| q[0] >= 0.0 && q[1] >= 0.0 && q[0] <= iw - 1.0 && q[1] <= ih - 1.0)
                    .map(|q| (c, q))
            })
            .collect();
        let seen_px: f64 = in_view.windows(2).map(|w| dist(w[1].1, w[0].1)).sum();
        let spacing = (seen_px / MAX_SAMPLES as f64).max(MIN_SPACING_PX);
        let mut last: Option<[f64; 2]> = None;
        for &(c, q) in &in_view {
            if last.is_some_and(|l| dist(l, q) < spacing) {
                continue;
            }
            last = Some(q);
            let Some(at) = across(view, (c, q), dir, half_w) else {
                continue;
            };
            let reach = (at.stripe_px + 3.0).min(MAX_REACH_PX);
            let clear = reach + at.stripe_px + 3.0;
            if cross.iter().any(|&p| dist(p, q) < clear)
                || tape
                    .iter()
                    .any(|s| crate::geometry::point_segment_distance(q, s[0], s[1]) < reach + 3.0)
            {
                continue;
            }
            let steps = (2.0 * reach).round() as i32;
            let Some(profile) = (-steps..=steps)
                .map(|j| {
                    let s = 0.5 * f64::from(j);
                    brightness(img, [q[0] + s * at.normal[0], q[1] + s * at.normal[1]])
                })
                .collect::<Option<Vec<f64>>>()
            else {
                continue;
            };
            let reach = 0.5 * f64::from(steps);
            let Some((s, width_px)) = stripe_centre(&profile, reach, 2.0 * at.stripe_px + 2.0)
            else {
                continue;
            };
            if strict && s.abs() > KEEP_PX {
                continue;
            }
            found.push((k, [q[0] + s * at.normal[0], q[1] + s * at.normal[1]]));
            if baseline && at.stripe_px >= MIN_WIDE_PX {
                widths.push(2.0 * half_w * width_px / at.stripe_px);
            }
        }
        if found.len() >= MIN_PER_LINE {
            out.centres.extend(found);
            out.baseline_widths_m.extend(widths);
        }
    }
    out
}

/// The camera refitted to the paint (see [`refine_on_paint`]).
pub(super) struct PaintFit {
    /// The camera, straight (its lens held).
    pub(super) camera: Camera,
    /// RMS distance of the paint's centres to their lines, pixels.
    pub(super) rms_px: f64,
    /// The centres (straightened), for the covariance.
    pub(super) centres: Vec<Assigned>,
    /// The baselines' width, measured on their paint where they are wide enough in the image
    /// (else as given).
    pub(super) baseline_width_m: f64,
}

/// The camera (straight, its lens `kappa` of `lens` held) refitted to the paint's centres, and
/// the baselines' width measured on their paint; None when the paint shows fewer than two lines
/// in each direction.
pub(super) fn refine_on_paint(
    img: &RgbImage,
    camera: &Camera,
    court: &Court,
    lens: Lens,
    kappa: f64,
) -> Option<PaintFit> {
    let mut court = *court;
    let mut cam = *camera;
    let mut last = None;
    for round in 0..ROUNDS {
        let models = all_model_lines(&court);
        let h = cam.image_from_court().matrix();
        let view = View { h: &h, lens, kappa };
        let found = measure(img, view, &court, &models, round > 0);
        if lines_per_direction(&models, &found.centres, 1)
            .iter()
            .any(|&n| n < 2)
        {
            return last;
        }
        // The baselines' paint centres do not depend on their width; the model's do.
        let mut widths = found.baseline_widths_m;
        if widths.len() >= MIN_WIDTHS {
            widths.sort_by(f64::total_cmp);
            court.baseline_width_m = widths[widths.len() / 2].clamp(0.04, 0.11);
        }
        let centres: Vec<Assigned> = found
            .centres
            .iter()
            .filter_map(|&(k, p)| lens.try_undistort(kappa, p).map(|q| (k, q)))
            .collect();
        let (c, rms_px) = fit_camera(&cam, &centres, &court);
        cam = c;
        last = Some(PaintFit {
            camera: cam,
            rms_px,
            centres,
            baseline_width_m: court.baseline_width_m,
        });
    }
    last
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A line of width `w` centred at `c` (pixels) between two surfaces, seen through pixels
    /// (each sample the mean over its pixel), sampled every half pixel out to `reach`.
    fn profile(c: f64, w: f64, [left, line, right]: [f64; 3], reach: f64) -> Vec<f64> {
        let overlap = |a: f64, b: f64, s: f64| ((s + 0.5).min(b) - (s - 0.5).max(a)).max(0.0);
        let steps = (2.0 * reach).round() as i32;
        (-steps..=steps)
            .map(|j| {
                let s = 0.5 * f64::from(j);
                let (a, b) = (c - w / 2.0, c + w / 2.0);
                left * overlap(f64::NEG_INFINITY, a, s)
                    + line * overlap(a, b, s)
                    + right * overlap(b, f64::INFINITY, s)
            })
            .collect()
    }

    /// The stripe's centre is where the line is, to a few hundredths of a pixel, also between
    /// surfaces of different brightness (one threshold for both sides would move it towards the
    /// brighter); its width is the line's.
    #[test]
    fn stripe_centre_between_two_surfaces() {
        for &w in &[1.5, 3.0, 6.0] {
            for &c in &[-0.7, 0.0, 0.35, 1.2] {
                for sides in [[90.0, 160.0], [160.0, 90.0], [120.0, 120.0]] {
                    let reach = w + 3.0;
                    let p = profile(c, w, [sides[0], 240.0, sides[1]], reach);
                    let (got, width) = stripe_centre(&p, reach, 2.0 * w + 2.0).expect("a stripe");
                    assert!(
                        (got - c).abs() < 0.05,
                        "w {w} c {c} {sides:?}: centre {got}"
                    );
                    if w >= 3.0 {
                        assert!(
                            (width - w).abs() < 0.3,
                            "w {w} c {c} {sides:?}: width {width}"
                        );
                    }
                }
            }
        }
    }

    /// No stripe: a step between two surfaces, a flat profile, or a bright area wider than the
    /// profile.
    #[test]
    fn stripe_centre_needs_a_stripe() {
        let step: Vec<f64> = (0..=16).map(|i| if i < 8 { 90.0 } else { 200.0 }).collect();
        assert_eq!(stripe_centre(&step, 4.0, 6.0), None);
        assert_eq!(stripe_centre(&[150.0; 17], 4.0, 6.0), None);
        let wide = profile(0.0, 12.0, [90.0, 240.0, 90.0], 4.0);
        assert_eq!(stripe_centre(&wide, 4.0, 30.0), None);
        let too_wide = profile(0.0, 6.0, [90.0, 240.0, 90.0], 9.0);
        assert_eq!(stripe_centre(&too_wide, 9.0, 4.0), None);
    }
}
