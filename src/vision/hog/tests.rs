//! Tests of the gradients, the scan and the detector asset: against the whole image, each
//! window's own descriptor and the plain sums.

use super::*;

#[test]
fn atan_matches_std() {
    for k in 0..720 {
        let a = (k as f32 * 0.5).to_radians();
        let (y, x) = (a.sin() * 3.0, a.cos() * 3.0);
        let got = atan2_deg(y, x);
        let want = y.atan2(x).to_degrees().rem_euclid(360.0);
        let d = (got - want).abs().min(360.0 - (got - want).abs());
        assert!(d < 0.02, "{k}: {got} vs {want}");
    }
}

/// Four dot products at once are each exactly the one [`dot`] gives (bit for bit: the scan's
/// scores must not depend on which windows share a group), at every length's tail and over the
/// shortest of the slices.
#[test]
fn dot4_is_four_dots() {
    let v = |m: usize, k: usize, d: f32| -> Vec<f32> {
        (0..3780).map(|i| ((i * m % k) as f32 - 40.0) / d).collect()
    };
    let (a, b) = (
        v(37, 101, 7.0),
        [
            v(53, 89, 9.0),
            v(29, 97, 3.0),
            v(61, 83, 11.0),
            v(17, 79, 5.0),
        ],
    );
    for (na, nb) in [
        (540, 540),
        (3780, 3780),
        (13, 13),
        (7, 7),
        (0, 0),
        (540, 300),
        (9, 5),
    ] {
        let got = dot4(&a[..na], [&b[0][..nb], &b[1][..nb], &b[2][..], &b[3][..nb]]);
        let n = na.min(nb);
        for (i, g) in got.iter().enumerate() {
            let want = dot(&a[..n], &b[i][..n]);
            assert_eq!(
                g.to_bits(),
                want.to_bits(),
                "{na}, {nb}, slice {i}: {g} vs {want}"
            );
        }
    }
}

/// The interleaved dot product is the plain one (to rounding), at every length's tail and
/// over the shorter of two lengths.
#[test]
fn dot_is_the_plain_sum() {
    let a: Vec<f32> = (0..3780)
        .map(|i| ((i * 37 % 101) as f32 - 50.0) / 7.0)
        .collect();
    let b: Vec<f32> = (0..3780)
        .map(|i| ((i * 53 % 89) as f32 - 44.0) / 9.0)
        .collect();
    for (na, nb) in [
        (3780, 3780),
        (540, 540),
        (13, 13),
        (7, 7),
        (0, 0),
        (3780, 540),
        (5, 9),
    ] {
        let want: f64 = a[..na.min(nb)]
            .iter()
            .zip(&b)
            .map(|(x, y)| f64::from(*x) * f64::from(*y))
            .sum();
        let got = f64::from(dot(&a[..na], &b[..nb]));
        assert!(
            (got - want).abs() <= 1e-4 * want.abs().max(1.0),
            "{na}, {nb}: {got} vs {want}"
        );
    }
}

#[test]
fn reflect() {
    assert_eq!(reflect101(-1, 5), 1);
    assert_eq!(reflect101(5, 5), 3);
    assert_eq!(reflect101(2, 5), 2);
}

#[test]
fn gradients_of_degenerate_images() {
    for (w, h) in [(0, 0), (1, 1), (1, 5), (5, 1)] {
        let g = gradients(&RgbImage::from_pixel(w, h, image::Rgb([9, 200, 40])));
        assert_eq!(g.weights.len(), (w * h) as usize);
        assert!(g.weights.iter().all(|p| p[0] == 0.0 && p[1] == 0.0));
    }
}

/// A test image with texture and edges everywhere (no two rows or columns alike).
fn textured(w: u32, h: u32) -> RgbImage {
    RgbImage::from_fn(w, h, |x, y| {
        let v = |k: u32| (((x * 37 + y * 91 + k * 53) % 251) ^ ((x * y + k) % 7)) as u8;
        image::Rgb([v(0), v(1), v(2)])
    })
}

/// The gradients of part of an image are those of the whole image there, at its borders
/// too.
#[test]
fn gradients_of_a_part_are_the_whole_images() {
    let img = textured(45, 30);
    let whole = gradients(&img);
    let mut scratch = Scratch::default();
    for (rows, cols) in [
        (0..30, 0..45),
        (3..11, 8..24),
        (0..1, 0..1),
        (22..30, 40..45),
    ] {
        let n = rows.len() * cols.len();
        let (mut wts, mut bins) = (vec![[0f32; 2]; n], vec![[0u8; 2]; n]);
        gradients_of(
            &img,
            rows.clone(),
            cols.clone(),
            &mut wts,
            &mut bins,
            &mut scratch,
        );
        for (r, y) in rows.clone().enumerate() {
            for (c, x) in cols.clone().enumerate() {
                let (k, i) = (r * cols.len() + c, y * 45 + x);
                assert_eq!(wts[k], whole.weights[i], "({x}, {y})");
                assert_eq!(bins[k], whole.bins[i], "({x}, {y})");
            }
        }
    }
}

/// The scan's scores (blocks from shared cells, gradients only where windows need them)
/// are the scores of each window's own descriptor.
#[test]
fn scan_scores_are_the_descriptors_scores() {
    let img = textured(150, 190);
    let svm = LinearSvm::default_people();
    let g = gradients(&img);
    // Every second window on the grid, so that some cells are needed and some not.
    let hits = scan_windows(&img, &svm, 8, f32::NEG_INFINITY, &mut |x, y| {
        (x / 8 + y / 8) % 2 == 0
    });
    assert!(hits.len() > 20, "{} windows", hits.len());
    for (x, y, score) in hits {
        assert_eq!((x / 8 + y / 8) % 2, 0);
        let want = svm.score(&window_descriptor(&g, x, y));
        assert!((score - want).abs() < 1e-4, "({x}, {y}): {score} vs {want}");
    }
}

/// A level made black outside the pixels the scan says it reads scores as the whole level.
#[test]
fn the_scan_reads_only_its_spans() {
    let img = textured(170, 200);
    let svm = LinearSvm::default_people();
    // A diagonal band of windows, so that rows of cells have different spans.
    let mut accept = |x: usize, y: usize| x.abs_diff(y / 2) <= 24;
    let want = scan_windows(&img, &svm, 8, f32::NEG_INFINITY, &mut accept);
    let mut black = 0;
    let mut make = |spans: &[std::ops::Range<usize>]| {
        let mut level = img.clone();
        for (y, span) in spans.iter().enumerate() {
            for x in (0..170).filter(|x| !span.contains(x)) {
                level.put_pixel(x as u32, y as u32, image::Rgb([0, 0, 0]));
                black += 1;
            }
        }
        std::borrow::Cow::Owned(level)
    };
    let got = scan_windows_with(
        (170, 200),
        &mut make,
        &svm,
        8,
        f32::NEG_INFINITY,
        &mut accept,
    );
    assert!(black > 170 * 200 / 10, "{black} pixels left out");
    assert!(
        want.len() > 10 && got == want,
        "{} vs {} windows",
        got.len(),
        want.len()
    );
}

#[test]
fn detector_asset_parses() {
    let svm = LinearSvm::default_people();
    assert_eq!(svm.weights.len(), DESCRIPTOR_LEN);
    assert!(svm.bias != -1.0 && svm.weights.iter().any(|w| *w != 0.0));
}
