//! Colour tests shared by the ball and people detectors: robust ground colours, and whether a
//! pixel is ground, its shadow, or a court line's paint.

/// Per-channel median of some pixels (`buf` is scratch space).
pub fn channel_median(pixels: impl Iterator<Item = [u8; 3]>, buf: &mut [Vec<u8>; 3]) -> [f64; 3] {
    for b in buf.iter_mut() {
        b.clear();
    }
    for p in pixels {
        for c in 0..3 {
            buf[c].push(p[c]);
        }
    }
    let mut out = [0.0; 3];
    for c in 0..3 {
        // The middle of the sorted values, without sorting the rest.
        let mid = buf[c].len() / 2;
        if mid < buf[c].len() {
            out[c] = f64::from(*buf[c].select_nth_unstable(mid).1);
        }
    }
    out
}

/// A ground at least this saturated (`(max − min) / sum` of its channels)…
const GREYER_GROUND_SAT: f64 = 0.08;
/// …has no shadow with less than this share of its saturation.
const GREYER_SHARE: f64 = 0.5;

/// True when pixel `p` is neither the ground colour `g` nor its shadow (darker, about the same
/// colour: the sky light in a shadow shifts the chromaticity a little, and a shadow keeps the
/// ground's saturation: dark grey shorts on a blue court are not its shadow).
pub fn differs_from_ground(p: [u8; 3], g: [f64; 3]) -> bool {
    let p = [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])];
    let (psum, gsum) = (p.iter().sum::<f64>(), g.iter().sum::<f64>().max(1.0));
    let chroma = (0..3)
        .map(|c| (p[c] / psum.max(1.0) - g[c] / gsum).abs())
        .sum::<f64>();
    // The saturations last: most pixels are settled before them.
    let shadow =
        psum < 0.92 * gsum && psum > 0.2 * gsum && chroma < 0.16 && !greyer_than(p, psum, g, gsum);
    !shadow && (chroma > 0.08 || psum - gsum > 60.0 || psum < 0.2 * gsum)
}

/// Whether `p` (its channels summing to `psum`) is far less saturated than a saturated ground
/// `g` (summing to `gsum`): see [`GREYER_SHARE`].
fn greyer_than(p: [f64; 3], psum: f64, g: [f64; 3], gsum: f64) -> bool {
    let saturation = |v: [f64; 3], sum: f64| {
        (v.iter().copied().fold(f64::MIN, f64::max) - v.iter().copied().fold(f64::MAX, f64::min))
            / sum.max(1.0)
    };
    let g_sat = saturation(g, gsum);
    g_sat > GREYER_GROUND_SAT && saturation(p, psum) < GREYER_SHARE * g_sat
}

/// True when pixel `p` looks like the white paint of a court line on ground `g`: neutral and
/// brighter than the ground.
pub fn is_paint(p: [u8; 3], g: [f64; 3]) -> bool {
    paint(p, g, false)
}

/// True when pixel `p`, where the camera sees a court line, is its paint on ground `g`: as
/// [`is_paint`], or brighter than the ground and far less saturated than it (clay dusts its
/// lines pink: Rome's read 255, 216, 193 on a clay of 187, 100, 72).
pub fn is_line_paint(p: [u8; 3], g: [f64; 3]) -> bool {
    paint(p, g, true)
}

/// Paint: brighter than the ground by 60 (R + G + B), and neutral or, when `dusted`, far less
/// saturated than the ground.
fn paint(p: [u8; 3], g: [f64; 3], dusted: bool) -> bool {
    let pf = [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])];
    let (psum, gsum) = (pf.iter().sum::<f64>(), g.iter().sum::<f64>());
    if psum <= gsum + 60.0 {
        return false;
    }
    let spread = p.iter().max().copied().unwrap_or(0) - p.iter().min().copied().unwrap_or(0);
    spread < 40 || (dusted && greyer_than(pf, psum, g, gsum))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A shadow darkens the ground and keeps its colour; dark grey clothing on a coloured court
    /// is not its shadow (pixels read off Miami's blue court and Rome's clay). On a grey court
    /// the two cannot be told apart, and dark grey stays shadow.
    #[test]
    fn dark_grey_on_a_coloured_court_is_no_shadow() {
        let blue = [95.0, 121.0, 152.0];
        assert!(
            !differs_from_ground([48, 62, 80], blue),
            "the court's shadow"
        );
        assert!(
            !differs_from_ground([81, 119, 128], [98.0, 146.0, 161.0]),
            "a soft shadow"
        );
        assert!(differs_from_ground([46, 46, 54], blue), "dark grey shorts");
        let clay = [180.0, 100.0, 70.0];
        assert!(
            !differs_from_ground([90, 50, 36], clay),
            "the clay's shadow"
        );
        assert!(differs_from_ground([60, 58, 58], clay), "dark grey on clay");
        let grey = [120.0, 120.0, 126.0];
        assert!(
            !differs_from_ground([60, 60, 64], grey),
            "on a grey court, a shadow"
        );
    }

    /// Where a court line runs, its paint is brighter than the ground and neutral, or far less
    /// saturated than it: clay dusts its lines pink (Rome's centre service line, read off the
    /// clip). Elsewhere only neutral white is paint.
    #[test]
    fn a_clay_dusted_line_is_paint() {
        let clay = [187.0, 100.0, 72.0];
        assert!(is_line_paint([255, 216, 193], clay), "the pink line");
        assert!(!is_paint([255, 216, 193], clay), "pink off a line");
        assert!(is_line_paint([240, 238, 236], clay), "white paint");
        assert!(!is_line_paint([235, 150, 110], clay), "lit clay");
        assert!(!is_line_paint([220, 230, 60], clay), "a ball");
        let grey = [160.0, 160.0, 165.0];
        assert!(!is_line_paint([180, 178, 176], grey), "not bright enough");
        let blue = [95.0, 121.0, 152.0];
        assert!(
            !is_line_paint([250, 200, 180], blue),
            "a pink shirt on a blue court"
        );
    }

    /// The median is the middle of the sorted values (the upper one of an even count), per
    /// channel, whatever the order the pixels come in.
    #[test]
    fn channel_median_is_the_middle_of_the_sorted_values() {
        let mut buf: [Vec<u8>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        assert_eq!(channel_median(std::iter::empty(), &mut buf), [0.0; 3]);
        let mut seed = 7u32;
        for n in [1usize, 2, 3, 10, 57, 200] {
            let px: Vec<[u8; 3]> = (0..n)
                .map(|_| {
                    std::array::from_fn(|_| {
                        seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                        (seed >> 24) as u8
                    })
                })
                .collect();
            let want: [f64; 3] = std::array::from_fn(|c| {
                let mut v: Vec<u8> = px.iter().map(|p| p[c]).collect();
                v.sort_unstable();
                f64::from(v[n / 2])
            });
            assert_eq!(
                channel_median(px.iter().copied(), &mut buf),
                want,
                "{n} pixels"
            );
        }
    }
}
