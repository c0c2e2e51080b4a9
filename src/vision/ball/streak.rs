//! Motion streaks: a flying ball's faint bright bar, a ball wide and a few long, on bare and
//! even ground.

use super::*;

/// A bright region of the contrast stage, as a candidate streak: its moments (n, Σx, Σy, Σxx,
/// Σyy, Σxy), centre (pixels), peak excess brightness over the ground (R + G + B) and the most
/// any object could have there (white less the ground).
#[derive(Debug, Clone, Copy)]
pub(super) struct Bar {
    pub(super) moments: [f64; 6],
    pub(super) centre: [f64; 2],
    pub(super) peak: i32,
    pub(super) headroom: i32,
}

/// A flying ball's motion streak (beyond the paper): a broadcast camera's exposure smears a
/// served or struck ball into a faint straight bar, a ball wide and several long. Each pixel in
/// it sees the ball for about a diameter's share of the bar's length, so the bar is paler than
/// the ball by that share. The bar is a streak when
/// - it is at least 2.5 times as long as wide, two ball diameters (`diameter_px`, for a ball at
///   that spot) long and at most 30, and 0.55–1.5 diameters (and 1 px) wide (the slide marks of
///   a clay court and line pieces are thinner than the ball there);
/// - it is no brighter than a white ball diluted by its length allows, with 20 % to spare
///   (sunlit stripes between shadows and white shoes are far brighter);
/// - it does not run along a court line of `lines` (within 15° and 3 px plus its width: a far
///   line seen through the net's mesh breaks into such bars);
/// - the frame around it is bare ground (≥ 90 % of its samples): shoes, chairs and posts touch
///   something else;
/// - its surroundings are even: a faint bar can only be told from a surface's marks on an even
///   surface, so the ring's spread must be within about 8 % of the bar's peak (`even` ≥ 0.85;
///   clay courts' slide marks measured 0.66–0.85, a served ball's streak on a hard court 0.94, a
///   rendered one with sensor noise 0.86).
///
/// Its score, under 0.5 like every contrast ball, then rests on its `contrast`, evenness and
/// bare frame, not on roundness, yellowness or area (a streak has none of a ball's).
/// Least evenness of a streak's surroundings (see [`streak_score`]).
const STREAK_EVEN_MIN: f64 = 0.85;
/// Least share of bare ground in the frame round a streak.
const STREAK_BARE_MIN: f64 = 0.9;
/// A streak is at least this many times as long as wide…
const STREAK_ELONGATION_MIN: f64 = 2.5;
/// …this many ball diameters long…
const STREAK_LENGTH_DIAMETERS: [f64; 2] = [2.0, 30.0];
/// …and this many wide.
const STREAK_WIDTH_DIAMETERS: [f64; 2] = [0.55, 1.5];
/// A streak is at most this much brighter than a white ball diluted by its length allows.
const STREAK_BRIGHTNESS_SPARE: f64 = 1.2;

pub(super) fn streak_score(
    img: &RgbImage,
    grounds: &[[f64; 3]],
    lines: &[Vec<ImagePoint>],
    bar: Bar,
    diameter_px: f64,
    contrast: f64,
    even: f64,
) -> Option<f64> {
    if grounds.is_empty() || even < STREAK_EVEN_MIN {
        return None;
    }
    let (len, wid, axis) = principal_axes(&bar.moments);
    if len < STREAK_ELONGATION_MIN * wid
        || len < STREAK_LENGTH_DIAMETERS[0] * diameter_px
        || len > STREAK_LENGTH_DIAMETERS[1] * diameter_px
        || wid > STREAK_WIDTH_DIAMETERS[1] * diameter_px + 1.0
        || wid < STREAK_WIDTH_DIAMETERS[0] * diameter_px
        || f64::from(bar.peak) * len / diameter_px
            > STREAK_BRIGHTNESS_SPARE * f64::from(bar.headroom)
    {
        return None;
    }
    let c = ImagePoint::new(bar.centre[0], bar.centre[1]);
    let along_line = lines.iter().any(|l| {
        l.windows(2).any(|ab| {
            let (du, dv) = (ab[1].u - ab[0].u, ab[1].v - ab[0].v);
            let sin = (axis[0] * dv - axis[1] * du).abs() / du.hypot(dv).max(1e-9);
            sin < 0.26 && segment_distance_px(c, ab[0], ab[1]) <= 3.0 + wid
        })
    });
    if along_line {
        return None;
    }
    let gap = (wid / 2.0).max(2.0);
    let bare = frame_bare(img, grounds, bar.centre, axis, len / 2.0, wid / 2.0, gap);
    (bare >= STREAK_BARE_MIN).then(|| 0.5 * (1.0 - (-contrast).exp()) * even * bare)
}

/// Length and width (pixels) of the rectangle with the region moments `m` (n, Σx, Σy, Σxx, Σyy,
/// Σxy), and the unit direction of its length.
pub(super) fn principal_axes(m: &[f64; 6]) -> (f64, f64, [f64; 2]) {
    let n = m[0].max(1.0);
    let (mx, my) = (m[1] / n, m[2] / n);
    let (vxx, vyy, vxy) = (m[3] / n - mx * mx, m[4] / n - my * my, m[5] / n - mx * my);
    let tr = vxx + vyy;
    let disc = ((vxx - vyy).powi(2) / 4.0 + vxy * vxy).sqrt();
    let (l1, l2) = (tr / 2.0 + disc, (tr / 2.0 - disc).max(0.0));
    let phi = 0.5 * (2.0 * vxy).atan2(vxx - vyy);
    // A uniform bar of length L has variance L²/12 along it (pixels are 1 wide: +1).
    (
        (12.0 * l1).sqrt().max(1.0),
        (12.0 * l2).sqrt().max(1.0),
        [phi.cos(), phi.sin()],
    )
}

/// Share of samples on the frame `gap` px outside the rectangle centred at `c` with half-length
/// `half_len` along `axis` and half-width `half_wid` that look like bare ground (one of
/// `grounds` or its shadow).
pub(super) fn frame_bare(
    img: &RgbImage,
    grounds: &[[f64; 3]],
    c: [f64; 2],
    axis: [f64; 2],
    half_len: f64,
    half_wid: f64,
    gap: f64,
) -> f64 {
    let (w, h) = (f64::from(img.width()), f64::from(img.height()));
    let normal = [-axis[1], axis[0]];
    let (a, b) = (half_len + gap, half_wid + gap);
    let mut samples = Vec::new();
    // A sample about every 2 px along each side (extent is half the side).
    let steps = |extent: f64| (extent.ceil() as usize).max(2);
    let nl = steps(a);
    for k in 0..=nl {
        let t = -a + 2.0 * a * k as f64 / nl as f64;
        samples.push((t, b));
        samples.push((t, -b));
    }
    let nw = steps(b);
    for k in 1..nw {
        let s = -b + 2.0 * b * k as f64 / nw as f64;
        samples.push((a, s));
        samples.push((-a, s));
    }
    let (mut bare, mut seen) = (0usize, 0usize);
    for (t, s) in samples {
        let (u, v) = (
            c[0] + t * axis[0] + s * normal[0],
            c[1] + t * axis[1] + s * normal[1],
        );
        if u < 0.0 || v < 0.0 || u > w - 1.0 || v > h - 1.0 {
            continue;
        }
        seen += 1;
        let p = img.get_pixel(u.round() as u32, v.round() as u32).0;
        bare += usize::from(grounds.iter().any(|&g| !differs_from_ground(p, g)));
    }
    if seen == 0 {
        0.0
    } else {
        bare as f64 / seen as f64
    }
}
