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

/// True when pixel `p` is neither the ground colour `g` nor its shadow (darker, about the same
/// colour: the sky light in a shadow shifts the chromaticity a little).
pub fn differs_from_ground(p: [u8; 3], g: [f64; 3]) -> bool {
    let p = [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])];
    let (psum, gsum) = (p.iter().sum::<f64>(), g.iter().sum::<f64>().max(1.0));
    let chroma = (0..3)
        .map(|c| (p[c] / psum.max(1.0) - g[c] / gsum).abs())
        .sum::<f64>();
    let shadow = psum < 0.92 * gsum && psum > 0.2 * gsum && chroma < 0.16;
    !shadow && (chroma > 0.08 || psum - gsum > 60.0 || psum < 0.2 * gsum)
}

/// True when pixel `p` looks like the white paint of a court line on ground `g`: neutral and
/// brighter than the ground.
pub fn is_paint(p: [u8; 3], g: [f64; 3]) -> bool {
    let (lo, hi) = (p.iter().min().copied(), p.iter().max().copied());
    let spread = hi.unwrap_or(0) - lo.unwrap_or(0);
    let psum: f64 = p.iter().map(|&x| f64::from(x)).sum();
    spread < 40 && psum > g.iter().sum::<f64>() + 60.0
}

#[cfg(test)]
mod tests {
    use super::*;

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
