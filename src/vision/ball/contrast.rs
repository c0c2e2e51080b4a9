//! The contrast stage: spots yellower or brighter than every sample of a ring round them, on
//! the court's own colours, not paint on a line, ball-sized (balls the camera pushed out of
//! every yellow band).

use super::*;

/// Ring radii of the contrast stage, half-resolution pixels (4–16 px at full resolution).
pub(super) const RING_RADII: [i32; 4] = [2, 3, 5, 8];

/// Offsets of 16 samples on a circle of radius `r` (deduplicated; the four axis samples first, as
/// they fail soonest on flat ground).
pub(super) fn ring_offsets(r: i32) -> Vec<(i32, i32)> {
    let mut out = vec![(r, 0), (-r, 0), (0, r), (0, -r)];
    for k in 0..16 {
        let a = f64::from(k) * std::f64::consts::PI / 8.0;
        let o = (
            (f64::from(r) * a.cos()).round() as i32,
            (f64::from(r) * a.sin()).round() as i32,
        );
        if !out.contains(&o) {
            out.push(o);
        }
    }
    out
}

/// [`ring_offsets`] of a radius up to 16 px, worked out once.
pub(super) fn ring_offsets_of(r: usize) -> std::borrow::Cow<'static, [(i32, i32)]> {
    use std::sync::OnceLock;
    static RINGS: OnceLock<Vec<Vec<(i32, i32)>>> = OnceLock::new();
    let rings = RINGS.get_or_init(|| (0..=16).map(ring_offsets).collect());
    match rings.get(r) {
        Some(ring) => std::borrow::Cow::Borrowed(ring),
        None => std::borrow::Cow::Owned(ring_offsets(r as i32)),
    }
}

/// Yellowness (min(R, G) − B) and brightness (R + G + B) of an sRGB pixel.
#[inline(always)]
pub(super) fn yellow_bright(p: &[u8]) -> (i32, i32) {
    let (r, g, b) = (i32::from(p[0]), i32::from(p[1]), i32::from(p[2]));
    (r.min(g) - b, r + g + b)
}

/// The contrast stage (see the module doc): spots yellower or brighter than every sample on a ring
/// around them, found on a half-resolution image, then measured at full resolution. Spots within
/// a ball's size of a ball in `found` are left out.
pub(super) fn contrast_balls(
    img: &RgbImage,
    camera: Option<&Posed>,
    opts: &BallOptions,
    found: &[Ball],
    spans: &[(usize, usize)],
    (grounds, lines): (&[[f64; 3]], &[Vec<ImagePoint>]),
) -> Vec<Ball> {
    let (w, h) = (img.width() as usize, img.height() as usize);
    let grid = HalfGrid {
        spans,
        hw: w / 2,
        hh: h / 2,
        margin: RING_RADII[RING_RADII.len() - 1] as usize + 1,
    };
    if grid.hw <= 2 * grid.margin || grid.hh <= 2 * grid.margin {
        return Vec::new();
    }
    let planes = grid.planes(img);
    let thresholds = [
        (4.0 * opts.contrast_yellow).round() as i16,
        (4.0 * opts.contrast_bright).round() as i16,
    ];
    // Fainter bright spots are looked for too, as streaks, when the camera says how big a ball is.
    let search = [
        thresholds[0],
        if camera.is_some() {
            thresholds[1].min((4.0 * opts.streak_bright).round() as i16)
        } else {
            thresholds[1]
        },
    ];
    let spots = grid.spots(&planes, search, thresholds);
    // Each spot measured with every ring that passed, the best measurement standing (on all
    // cores, in order), then kept unless a better one is near.
    let measured = crate::par::map_ordered(spots.len(), |i| {
        let (c, ks, which, faint) = &spots[i];
        let (u0, v0) = (2 * (c % grid.hw), 2 * (c / grid.hw));
        ks.iter()
            .filter_map(|&k| {
                let ring_px = 2 * RING_RADII[k] as usize;
                let spot = Spot {
                    u0,
                    v0,
                    ring_px,
                    which: *which,
                    streak_only: *faint,
                };
                measure_spot(img, camera, grounds, lines, spot)
            })
            .max_by(|a, b| a.score.total_cmp(&b.score))
    });
    let mut out: Vec<Ball> = Vec::new();
    for ball in measured.into_iter().flatten() {
        keep_best(&mut out, found, ball);
    }
    out
}

/// Add `ball` to `out` unless a ball of `found` is within its size; of two near each other in
/// `out`, the better stays.
fn keep_best(out: &mut Vec<Ball>, found: &[Ball], ball: Ball) {
    let near = |b: &Ball| {
        (b.pixel[0] - ball.pixel[0]).hypot(b.pixel[1] - ball.pixel[1])
            < (2.0 * b.radius_px.max(ball.radius_px)).max(3.0)
    };
    if found.iter().any(near) {
        return;
    }
    if let Some(i) = out.iter().position(near) {
        if out[i].score < ball.score {
            out[i] = ball;
        }
        return;
    }
    out.push(ball);
}

/// A contrast spot found on the half-resolution planes: its cell, the rings it passed, the plane
/// and whether it passed only the streak threshold.
type HalfSpot = (usize, Vec<usize>, Plane, bool);

/// The half-resolution grid the contrast stage searches: `spans` per full-resolution row, and
/// the ring's reach `margin`.
struct HalfGrid<'a> {
    spans: &'a [(usize, usize)],
    hw: usize,
    hh: usize,
    margin: usize,
}

impl HalfGrid<'_> {
    /// Spots are looked for where a ball could be seen (`spans`, per full-resolution row); their
    /// rings reach `grow` half-resolution pixels further, where the planes are computed too.
    fn span(&self, y2: usize, grow: usize) -> (usize, usize) {
        let (hw, hh) = (self.hw, self.hh);
        let (lo, hi) = (y2.saturating_sub(grow), (y2 + grow + 1).min(hh));
        let (a, b) = (lo * 2..hi * 2)
            .map(|y| self.spans[y])
            .filter(|&(a, b)| a < b)
            .fold((usize::MAX, 0), |(a0, b0), (a, b)| (a0.min(a), b0.max(b)));
        if a >= b {
            (0, 0)
        } else {
            ((a / 2).saturating_sub(grow), (b.div_ceil(2) + grow).min(hw))
        }
    }

    /// 2×2 sums of yellowness and brightness (bands of rows on all cores).
    fn planes(&self, img: &RgbImage) -> [Vec<i16>; 2] {
        let (w, hw, hh) = (img.width() as usize, self.hw, self.hh);
        let raw = img.as_raw();
        let parts = crate::par::map_row_bands(hh, |rows| {
            let (r0, r1) = (rows.start, rows.end);
            let mut part = [vec![0i16; hw * (r1 - r0)], vec![0i16; hw * (r1 - r0)]];
            crate::simd::fast(
                #[inline(always)]
                || {
                    for y in 2 * r0..2 * r1 {
                        let (x0, x1) = self.span(y / 2, self.margin);
                        let row = &raw[(y * w + 2 * x0) * 3..(y * w + 2 * x1) * 3];
                        let base = (y / 2 - r0) * hw + x0;
                        let [yel, lum] = &mut part;
                        for (x, px) in row.chunks_exact(6).enumerate() {
                            let (y0, l0) = yellow_bright(&px[..3]);
                            let (y1, l1) = yellow_bright(&px[3..]);
                            yel[base + x] += (y0 + y1) as i16;
                            lum[base + x] += (l0 + l1) as i16;
                        }
                    }
                },
            );
            part
        });
        let mut planes = [Vec::with_capacity(hw * hh), Vec::with_capacity(hw * hh)];
        for [yel, lum] in parts {
            planes[0].extend_from_slice(&yel);
            planes[1].extend_from_slice(&lum);
        }
        planes
    }

    /// Local maxima of each plane that stand above every sample of some ring by `search`, with
    /// the rings they pass (at the full `thresholds`, or, for a faint spot, at `search`): plane
    /// by plane, row by row, in bands of rows on all cores.
    fn spots(
        &self,
        planes: &[Vec<i16>; 2],
        search: [i16; 2],
        thresholds: [i16; 2],
    ) -> Vec<HalfSpot> {
        let (hw, hh, margin) = (self.hw, self.hh, self.margin);
        let rings: Vec<Vec<isize>> = RING_RADII
            .iter()
            .map(|&r| {
                ring_offsets(r)
                    .into_iter()
                    .map(|(dx, dy)| dy as isize * hw as isize + dx as isize)
                    .collect()
            })
            .collect();
        let rows = hh.saturating_sub(2 * margin);
        let band = rows.div_ceil(8).max(1);
        let nbands = rows.div_ceil(band);
        crate::par::map_ordered(2 * nbands, |job| {
            let (which, b) = (job / nbands, job % nbands);
            let (plane, t) = (&planes[which], search[which]);
            let mut spots = Vec::new();
            let mut best = vec![i16::MIN; hw];
            for y in margin + b * band..(margin + (b + 1) * band).min(hh - margin) {
                let (x0, x1) = self.span(y, 0);
                let (x0, x1) = (x0.max(margin), x1.min(hw - margin));
                if x0 >= x1 {
                    continue;
                }
                let row = &plane[y * hw..(y + 1) * hw];
                // A cheap necessary test, vectorised along the row: some ring's left and right
                // samples are both darker by the threshold.
                best.fill(i16::MIN);
                crate::simd::fast(
                    #[inline(always)]
                    || {
                        for &r in &RING_RADII {
                            let r = r as usize;
                            let n = hw - 2 * r;
                            let (left, mid, right) = (&row[..n], &row[r..r + n], &row[2 * r..]);
                            for (((b, &l), &m), &rr) in
                                best[r..r + n].iter_mut().zip(left).zip(mid).zip(right)
                            {
                                *b = (*b).max(m.saturating_sub(l.max(rr)));
                            }
                        }
                    },
                );
                for (x, &b) in best.iter().enumerate().take(x1).skip(x0) {
                    if b < t {
                        continue;
                    }
                    let c = y * hw + x;
                    if let Some((ks, faint)) = ring_test(plane, c, hw, &rings, t, thresholds[which])
                    {
                        spots.push((c, ks, Plane::ALL[which], faint));
                    }
                }
            }
            spots
        })
        .concat()
    }
}

/// Whether cell `c` of `plane` is a local maximum that stands above every sample of some ring
/// by `t`: the rings it passes at the full threshold `full`, or, for a faint spot (a streak or
/// nothing), the rings it passes at `t`, and whether it is faint.
fn ring_test(
    plane: &[i16],
    c: usize,
    hw: usize,
    rings: &[Vec<isize>],
    t: i16,
    full: i16,
) -> Option<(Vec<usize>, bool)> {
    let s = hw as isize;
    let neighbours: [isize; 8] = [-s - 1, -s, -s + 1, -1, 1, s - 1, s, s + 1];
    let v = plane[c];
    if neighbours
        .iter()
        .any(|&o| plane[(c as isize + o) as usize] > v)
    {
        return None;
    }
    // Each passing ring's contrast: how much darker its brightest sample is (a ring is left as
    // soon as one sample fails).
    let margins: Vec<(usize, i16)> = rings
        .iter()
        .enumerate()
        .filter_map(|(k, ring)| {
            let mut m = i16::MAX;
            for &o in ring {
                m = m.min(v - plane[(c as isize + o) as usize]);
                if m < t {
                    return None;
                }
            }
            Some((k, m))
        })
        .collect();
    if margins.is_empty() {
        return None;
    }
    let strong = margins.iter().any(|&(_, m)| m >= full);
    let ks: Vec<usize> = margins
        .into_iter()
        .filter(|&(_, m)| !strong || m >= full)
        .map(|(k, _)| k)
        .collect();
    Some((ks, !strong))
}

/// The colours of the court's surface and of its run-off (medians of a grid of ground points
/// seen by `cam`; the few that land on lines do not move a median).
pub(super) fn ground_colours(img: &RgbImage, cam: &Posed) -> Vec<[f64; 3]> {
    let (w, h) = (f64::from(img.width()), f64::from(img.height()));
    let mut inside = Vec::new();
    let mut around = Vec::new();
    let step = 0.7;
    let (xmax, ymax) = (
        crate::court::HALF_LENGTH_M + crate::court::RUNOFF_BEHIND_M,
        crate::court::HALF_WIDTH_DOUBLES_M + crate::court::RUNOFF_SIDE_M,
    );
    let mut x = -xmax + step / 2.0;
    while x < xmax {
        let mut y = -ymax + step / 2.0;
        while y < ymax {
            if let Some(q) = cam.project_ground(crate::court::CourtPoint::new(x, y)) {
                if q.u >= 0.0 && q.v >= 0.0 && q.u <= w - 1.0 && q.v <= h - 1.0 {
                    let p = img.get_pixel(q.u.round() as u32, q.v.round() as u32).0;
                    if x.abs() < crate::court::HALF_LENGTH_M
                        && y.abs() < crate::court::HALF_WIDTH_DOUBLES_M
                    {
                        inside.push(p);
                    } else {
                        around.push(p);
                    }
                }
            }
            y += step;
        }
        x += step;
    }
    let mut buf = [Vec::new(), Vec::new(), Vec::new()];
    [inside, around]
        .into_iter()
        .filter(|v| v.len() >= 5)
        .map(|v| channel_median(v.into_iter(), &mut buf))
        .collect()
}

/// Measure a contrast spot found near full-resolution pixel (`u0`, `v0`) (the top-left of its 2×2
/// cell) whose ring of radius `ring_px` was darker (`which` 1) or less yellow (`which` 0): the
/// ground colour is the per-channel median of the ring, the spot is every pixel connected to the
/// peak whose excess over the ground is at least half the peak's. With `grounds` (the court's
/// colours) a ball lies on them: most of the ring must look like the ground or its shadow, nearly
/// all of it like those or line paint. None when that fails, when the spot reaches past the ring
/// (part of something bigger) or is too small, or with a camera when it lies off the court and
/// its run-off, is not ball-sized for a ball lying there, or is a spot on a court line that is
/// not yellow itself (far lines break up into dashes of paint).
///
/// A spot may also be a flying ball's motion streak (see [`streak_score`]): then it scores as
/// one, if that is more. A spot found only as a streak (`streak_only`) is None unless it is one.
pub(super) fn measure_spot(
    img: &RgbImage,
    camera: Option<&Posed>,
    grounds: &[[f64; 3]],
    lines: &[Vec<ImagePoint>],
    spot: Spot,
) -> Option<Ball> {
    let Spot {
        u0,
        v0,
        ring_px,
        which,
        streak_only,
    } = spot;
    let (w, h) = (img.width() as usize, img.height() as usize);
    // The spot may reach a little past the ring between its samples: measured out to 1.5 rings.
    let r = (3 * ring_px / 2) as i64 + 1;
    let (cu, cv) = (u0 as i64 + 1, v0 as i64 + 1);
    if cu - r - 1 < 0 || cv - r - 1 < 0 || cu + r + 1 >= w as i64 || cv + r + 1 >= h as i64 {
        return None;
    }
    if camera.is_some_and(|cam| ball_point(cam, cu as f64, cv as f64).is_none()) {
        return None;
    }
    let px = |u: i64, v: i64| img.get_pixel(u as u32, v as u32).0;
    let ring: Vec<[u8; 3]> = ring_offsets_of(ring_px)
        .iter()
        .map(|&(dx, dy)| px(cu + i64::from(dx), cv + i64::from(dy)))
        .collect();
    let on_court = ring_on_court(&ring, grounds)?;
    let mut buf = [Vec::new(), Vec::new(), Vec::new()];
    let ground = channel_median(ring.iter().copied(), &mut buf).map(|c| c as u8);
    // A ball lies on even ground: the spread of the ring (less its two extremes at each end: a
    // line or the ball's own blur may cross it) says how cluttered the spot's surroundings are
    // (letters, people, chairs).
    let mut qs: Vec<i32> = ring.iter().map(|&p| which.of(p)).collect();
    qs.sort_unstable();
    let spread = qs[qs.len() - 3] - qs[2];
    let blob = grow_blob(img, (cu, cv), r, which, ground)?;
    let BlobMeasure {
        centre: [cx, cy],
        moments: m,
        colour,
        peak,
    } = blob;
    let n = m[0];
    let (mx, my) = (m[1] / n, m[2] / n);
    let ecc = eccentricity(m[3] / n - mx * mx, m[4] / n - my * my, m[5] / n - mx * my);
    let radius_px = (n / std::f64::consts::PI).sqrt();
    // How much of the excess is yellow (1: all of it, 0: neutral or blue).
    let [dr, dg, db] = colour.map(|c| c / n);
    let yellow = ((dr.min(dg) - db) / dr.max(dg).max(db).max(1.0)).clamp(0.0, 1.0);
    let contrast = f64::from(peak) / which.full_scale();
    let even = (-2.0 * f64::from(spread) / f64::from(peak)).exp();
    let mut score = 0.5
        * (1.0 - 0.5 * ecc)
        * (0.25 + 0.75 * yellow)
        * (1.0 - (-contrast).exp())
        * even
        * on_court;
    let mut court_m = None;
    let mut flying = false;
    if let Some(cam) = camera {
        let p = ball_point(cam, cx, cy)?;
        // Paint is neutral (on a blue court it is yellower than the ground, but not yellow).
        let [sr, sg, sb] = [0, 1, 2].map(|c| f64::from(ground[c]) + colour[c] / n);
        if sr.min(sg) - sb < PAINT_YELLOW_MAX && on_line_paint(lines, [cx, cy], radius_px) {
            return None;
        }
        let expected = cam.focal_px * BALL_RADIUS_M / distance_m(cam, p);
        let ratio = n / (std::f64::consts::PI * expected * expected).max(1.0);
        if !(SPOT_AREA_RATIO[0]..=SPOT_AREA_RATIO[1]).contains(&ratio) {
            return None;
        }
        score *= (-(ratio.ln()).powi(2) / 4.0).exp();
        court_m = Some([p[0], p[1]]);
        let streak = (which == Plane::Bright)
            .then(|| {
                let headroom = 765 - ground.iter().map(|&c| i32::from(c)).sum::<i32>();
                let bar = Bar {
                    moments: m,
                    centre: [cx, cy],
                    peak,
                    headroom,
                };
                streak_score(img, grounds, lines, bar, 2.0 * expected, contrast, even)
            })
            .flatten();
        match streak {
            Some(s) => {
                flying = s >= score;
                score = score.max(s);
            }
            None if streak_only => return None,
            None => {}
        }
    } else if streak_only {
        return None;
    }
    Some(Ball {
        pixel: [cx, cy],
        court_m,
        radius_px,
        score,
        flying,
    })
}

/// The share of a spot's ring on the court: on the ground or its shadow, or on line paint (1
/// without the court's colours); None when too little of it is (the spot is not on the court).
fn ring_on_court(ring: &[[u8; 3]], grounds: &[[f64; 3]]) -> Option<f64> {
    if grounds.is_empty() {
        return Some(1.0);
    }
    let (mut bare, mut painted) = (0usize, 0usize);
    for &p in ring {
        if grounds.iter().any(|&g| !differs_from_ground(p, g)) {
            bare += 1;
        } else if grounds.iter().any(|&g| is_paint(p, g)) {
            painted += 1;
        }
    }
    let n = ring.len() as f64;
    if (bare as f64) < RING_BARE_MIN * n || ((bare + painted) as f64) < RING_COURT_MIN * n {
        return None;
    }
    Some((bare + painted) as f64 / n)
}

/// Within 2 px of a court line's paint, widened by the spot's radius.
fn on_line_paint(lines: &[Vec<ImagePoint>], [cx, cy]: [f64; 2], radius_px: f64) -> bool {
    lines.iter().any(|l| {
        l.windows(2)
            .any(|ab| segment_distance_px(ImagePoint::new(cx, cy), ab[0], ab[1]) <= 2.0 + radius_px)
    })
}

/// What [`grow_blob`] measures of a spot.
struct BlobMeasure {
    /// Excess-weighted centre, pixels.
    centre: [f64; 2],
    /// Plain moments for the shape: n, Σx, Σy, Σxx, Σyy, Σxy (disc coordinates).
    moments: [f64; 6],
    /// Summed colour excess over the ground, per channel.
    colour: [f64; 3],
    /// The peak excess.
    peak: i32,
}

/// The spot round (`cu`, `cv`) in the disc of radius `r`: every pixel connected to the peak
/// whose excess over `ground` (in `which`) is at least half the peak's. None when there is no
/// peak, when the spot reaches the disc's edge (part of something bigger), or when it is under 3
/// pixels.
fn grow_blob(
    img: &RgbImage,
    (cu, cv): (i64, i64),
    r: i64,
    which: Plane,
    ground: [u8; 3],
) -> Option<BlobMeasure> {
    let px = |u: i64, v: i64| img.get_pixel(u as u32, v as u32).0;
    let q_ground = which.of(ground);
    // Excess over the ground inside the ring's disc (side 2r − 1).
    let side = (2 * r - 1) as usize;
    let (u_lo, v_lo) = (cu - r + 1, cv - r + 1);
    let mut excess = vec![0i32; side * side];
    let (mut peak, mut at) = (0, 0);
    for (j, row) in excess.chunks_exact_mut(side).enumerate() {
        for (i, e) in row.iter_mut().enumerate() {
            *e = which.of(px(u_lo + i as i64, v_lo + j as i64)) - q_ground;
            if *e > peak {
                (peak, at) = (*e, j * side + i);
            }
        }
    }
    if peak <= 0 {
        return None;
    }
    let half = (peak + 1) / 2;
    let mut inside = vec![false; side * side];
    let mut stack = vec![at];
    inside[at] = true;
    // Excess-weighted sums for the centre, plain ones for the shape, and the colour excess.
    let (mut sw, mut sx, mut sy) = (0.0f64, 0.0f64, 0.0f64);
    let mut m = [0.0f64; 6]; // n, Σx, Σy, Σxx, Σyy, Σxy
    let mut colour = [0.0f64; 3];
    while let Some(k) = stack.pop() {
        let (i, j) = (k % side, k / side);
        if i == 0 || j == 0 || i == side - 1 || j == side - 1 {
            return None;
        }
        let (x, y) = (i as f64, j as f64);
        let e = f64::from(excess[k]);
        sw += e;
        sx += e * x;
        sy += e * y;
        for (acc, add) in m.iter_mut().zip([1.0, x, y, x * x, y * y, x * y]) {
            *acc += add;
        }
        let p = px(u_lo + i as i64, v_lo + j as i64);
        for ch in 0..3 {
            colour[ch] += f64::from(p[ch]) - f64::from(ground[ch]);
        }
        for kk in [
            k - side - 1,
            k - side,
            k - side + 1,
            k - 1,
            k + 1,
            k + side - 1,
            k + side,
            k + side + 1,
        ] {
            if !inside[kk] && excess[kk] >= half {
                inside[kk] = true;
                stack.push(kk);
            }
        }
    }
    if m[0] < 3.0 {
        return None;
    }
    Some(BlobMeasure {
        centre: [u_lo as f64 + sx / sw, v_lo as f64 + sy / sw],
        moments: m,
        colour,
        peak,
    })
}

/// The quantity a contrast spot stands out in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Plane {
    /// Yellowness: min(R, G) − B.
    Yellow,
    /// Brightness: R + G + B.
    Bright,
}

impl Plane {
    /// Both, in the order of the planes' arrays.
    const ALL: [Self; 2] = [Self::Yellow, Self::Bright];

    /// The plane's value of pixel `p`.
    fn of(self, p: [u8; 3]) -> i32 {
        let (y, l) = yellow_bright(&p);
        match self {
            Self::Yellow => y,
            Self::Bright => l,
        }
    }

    /// A peak this high is a clear contrast (the score's contrast term saturates above it).
    fn full_scale(self) -> f64 {
        match self {
            Self::Yellow => CONTRAST_FULL_YELLOW,
            Self::Bright => CONTRAST_FULL_BRIGHT,
        }
    }
}

/// A yellowness peak this far above the ground is a clear contrast.
const CONTRAST_FULL_YELLOW: f64 = 60.0;
/// A brightness peak this far above the ground is a clear contrast.
const CONTRAST_FULL_BRIGHT: f64 = 300.0;
/// A spot's ring must be at least this share of bare ground (or its shadow)...
const RING_BARE_MIN: f64 = 0.6;
/// ...and at least this share of ground or line paint.
const RING_COURT_MIN: f64 = 0.8;
/// A contrast spot's area against a lying ball's: motion blur smears a flying ball over several
/// of its own sizes.
const SPOT_AREA_RATIO: [f64; 2] = [0.2, 8.0];
/// A spot that is not yellow (min(R, G) − B of its mean colour below this) is paint when it lies
/// within 2 px (plus its radius) of a court line.
const PAINT_YELLOW_MAX: f64 = 20.0;

/// A spot of the contrast stage: the top-left full-resolution pixel (`u0`, `v0`) of its 2×2
/// cell, the radius of the ring it passed (full-resolution pixels), the plane it stands out in,
/// and whether it passed only the fainter streak threshold.
#[derive(Debug, Clone, Copy)]
pub(super) struct Spot {
    pub(super) u0: usize,
    pub(super) v0: usize,
    pub(super) ring_px: usize,
    pub(super) which: Plane,
    pub(super) streak_only: bool,
}
