//! The search band: where the calibration says a 1.5–2.1 m person can stand on the court or
//! run-off, the rows each pyramid level scans and the person height that fits each cell.

use super::*;
use crate::camera::Posed;

/// What the geometry says about one cell of [`Geometry`].
#[derive(Debug, Clone, Copy)]
pub(super) struct Cell {
    pub(super) lo_px: f64,
    pub(super) hi_px: f64,
    pub(super) lean: f64,
}

/// Coarse map of where a person's feet may be and how tall such a person looks there.
pub(super) struct Geometry {
    pub(super) cell_px: f64,
    pub(super) cols: usize,
    pub(super) rows: usize,
    /// Per cell: (smallest, largest) person height in pixels and the lean of a standing person
    /// there (radians, head towards +u positive), or None off the play area.
    pub(super) span: Vec<Option<Cell>>,
    /// Per row of cells: the smallest and largest person height of any cell in it, pixels.
    pub(super) row_span: Vec<(f64, f64)>,
}

impl Geometry {
    pub(super) fn new(camera: &Camera, opts: &PlayerOptions) -> Self {
        let cam = &camera.posed();
        let cell_px = 16.0;
        let (w, h) = (f64::from(camera.width), f64::from(camera.height));
        let cols = (w / cell_px).ceil() as usize + 1;
        let rows = (h / cell_px).ceil() as usize + 1;
        let mut span = Vec::with_capacity(cols * rows);
        for r in 0..rows {
            for c in 0..cols {
                let px = ImagePoint::new(c as f64 * cell_px, r as f64 * cell_px);
                span.push(cam.court_from_image(px).and_then(|g| {
                    if !g.within_runoff(opts.area_margin_m) {
                        return None;
                    }
                    let lo = pixel_height(cam, g, px, opts.height_m[0])?;
                    let hi = pixel_height(cam, g, px, opts.height_m[1])?;
                    let head = cam.project([g.x, g.y, opts.height_m[1]])?;
                    let lean = (head.u - px.u).atan2(px.v - head.v);
                    Some(Cell {
                        lo_px: lo.min(hi),
                        hi_px: lo.max(hi),
                        lean,
                    })
                }));
            }
        }
        let row_span = span
            .chunks(cols)
            .map(|row| {
                row.iter()
                    .flatten()
                    .fold((f64::INFINITY, 0.0), |(lo, hi), c| {
                        (lo.min(c.lo_px), f64::max(hi, c.hi_px))
                    })
            })
            .collect();
        Self {
            cell_px,
            cols,
            rows,
            span,
            row_span,
        }
    }

    /// Whether a person `person_px` tall (within `slack`) fits anywhere on image row `v`.
    pub(super) fn row_fits(&self, v: f64, person_px: f64, slack: f64) -> bool {
        let r = (v / self.cell_px).round();
        r >= 0.0
            && (r as usize) < self.rows
            && self.row_span[r as usize].0 / slack <= person_px
            && person_px <= self.row_span[r as usize].1 * slack
    }

    pub(super) fn at(&self, u: f64, v: f64) -> Option<Cell> {
        let c = (u / self.cell_px).round();
        let r = (v / self.cell_px).round();
        if c < 0.0 || r < 0.0 || c as usize >= self.cols || r as usize >= self.rows {
            return None;
        }
        self.span[r as usize * self.cols + c as usize]
    }
}

/// Image height in pixels of a person `height_m` tall standing at `g` (feet at pixel `feet`).
pub(super) fn pixel_height(
    cam: &Posed,
    g: CourtPoint,
    feet: ImagePoint,
    height_m: f64,
) -> Option<f64> {
    let head = cam.project([g.x, g.y, height_m])?;
    let d = head.distance(feet);
    (head.v < feet.v && d > 1.0).then_some(d)
}

/// Standing height of a person whose feet are at `g` and whose top is at image row `top_v`,
/// metres (the height whose projection reaches that row).
pub(super) fn standing_height(cam: &Posed, g: CourtPoint, top_v: f64) -> Option<f64> {
    let feet = cam.project_ground(g)?;
    let (mut lo, mut hi) = (0.2, 4.0);
    let v_at = |h: f64| cam.project([g.x, g.y, h]).map(|p| p.v);
    let (vlo, vhi) = (v_at(lo)?, v_at(hi)?);
    if !(vhi < top_v && top_v < vlo) || feet.v <= top_v {
        return None;
    }
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if v_at(mid)? > top_v {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// Each byte as a float (a table lookup is cheaper than the conversion, which waits on the
/// register it writes).
static BYTE_F32: [f32; 256] = {
    let mut t = [0f32; 256];
    let mut i = 0;
    while i < 256 {
        t[i] = i as f32;
        i += 1;
    }
    t
};

/// Resize the part `[x0, y0, x0 + w·s, y0 + h·s]` of `img` to `w × h` bilinearly (OpenCV's
/// `INTER_LINEAR` convention: output pixel centres map to `(x + 0.5)·s − 0.5`). With `spans`,
/// only the columns `spans[y]` of each row `y` are computed (the rest left black).
pub(super) fn resize_region(
    img: &RgbImage,
    x0: f64,
    y0: f64,
    s: f64,
    (w, h): (usize, usize),
    spans: Option<&[std::ops::Range<usize>]>,
) -> RgbImage {
    let (iw, ih) = (img.width() as usize, img.height() as usize);
    let raw = img.as_raw();
    let mut out = vec![0u8; w * h * 3];
    // Per output column: the two source pixels' byte offsets and their weights.
    let xs: Vec<(usize, usize, f32, f32)> = (0..w)
        .map(|x| {
            let fx = (x0 + (x as f64 + 0.5) * s - 0.5).clamp(0.0, (iw - 1) as f64);
            let i = (fx.floor() as usize).min(iw - 1);
            let tx = (fx - i as f64) as f32;
            (i * 3, (i + 1).min(iw - 1) * 3, 1.0 - tx, tx)
        })
        .collect();
    // Each source row interpolated along x once (output rows share source rows), then the two
    // rows round each output row blended: the same arithmetic as pixel by pixel. A row's
    // interpolation is kept with its source row and columns.
    let across = |j: usize, cols: &std::ops::Range<usize>, buf: &mut [f32]| {
        let r = &raw[j * iw * 3..(j + 1) * iw * 3];
        let span = &mut buf[cols.start * 3..cols.end * 3];
        for (o, &(i, i1, ux, tx)) in span.chunks_exact_mut(3).zip(&xs[cols.clone()]) {
            let (a, b) = (&r[i..i + 3], &r[i1..i1 + 3]);
            for c in 0..3 {
                o[c] = BYTE_F32[usize::from(a[c])] * ux + BYTE_F32[usize::from(b[c])] * tx;
            }
        }
    };
    let mut top = ((usize::MAX, 0, 0), vec![0f32; w * 3]);
    let mut bottom = ((usize::MAX, 0, 0), vec![0f32; w * 3]);
    crate::simd::fast(
        #[inline(always)]
        || {
            for y in 0..h {
                let cols = spans.map_or(0..w, |sp| sp[y].start..sp[y].end.min(w));
                if cols.start >= cols.end {
                    continue;
                }
                let fy = (y0 + (y as f64 + 0.5) * s - 0.5).clamp(0.0, (ih - 1) as f64);
                let j = (fy.floor() as usize).min(ih - 1);
                let (j1, ty) = ((j + 1).min(ih - 1), (fy - j as f64) as f32);
                let (kt, kb) = ((j, cols.start, cols.end), (j1, cols.start, cols.end));
                if top.0 != kt {
                    if bottom.0 == kt {
                        std::mem::swap(&mut top, &mut bottom);
                    } else {
                        across(j, &cols, &mut top.1);
                        top.0 = kt;
                    }
                }
                if bottom.0 != kb {
                    across(j1, &cols, &mut bottom.1);
                    bottom.0 = kb;
                }
                let (a, b) = (cols.start * 3, cols.end * 3);
                let row = &mut out[y * w * 3..(y + 1) * w * 3];
                blend_rows(&mut row[a..b], &top.1[a..b], &bottom.1[a..b], ty);
            }
        },
    );
    RgbImage::from_raw(w as u32, h as u32, out).unwrap_or_default()
}

/// `out = round(top·(1 − t) + bottom·t)`, eight values at a time (on fixed-size arrays the
/// conversion to bytes vectorises).
#[inline(always)]
fn blend_rows(out: &mut [u8], top: &[f32], bottom: &[f32], t: f32) {
    let u = 1.0 - t;
    // The blend of two values in 0–255 plus a half lies in [0, 256), where `as i32` then `as
    // u8` is the floor, as `as u8` is; the saturating cast to i32 vectorises on SSE2, the one to
    // u8 does not.
    let blend = |o: &mut [u8], a: &[f32], b: &[f32]| {
        for ((o, &a), &b) in o.iter_mut().zip(a).zip(b) {
            *o = (a * u + b * t + 0.5) as i32 as u8;
        }
    };
    let n = out.len() / 8 * 8;
    for ((o8, a8), b8) in out[..n]
        .chunks_exact_mut(8)
        .zip(top[..n].chunks_exact(8))
        .zip(bottom[..n].chunks_exact(8))
    {
        let (mut o, mut a, mut b) = ([0u8; 8], [0f32; 8], [0f32; 8]);
        a.copy_from_slice(a8);
        b.copy_from_slice(b8);
        blend(&mut o, &a, &b);
        o8.copy_from_slice(&o);
    }
    blend(&mut out[n..], &top[n..], &bottom[n..]);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rows' blend rounds as `as u8` of it does, value for value, across bytes and weights
    /// (the extremes and the halves included).
    #[test]
    fn blended_rows_round_as_the_cast_to_bytes_does() {
        let vals: Vec<f32> = (0..=255u8).map(f32::from).collect();
        let rev: Vec<f32> = vals.iter().rev().copied().collect();
        for t in [0.0f32, 1e-6, 0.25, 0.5, 0.499_999_97, 0.75, 0.999_999, 1.0] {
            let mut out = vec![0u8; vals.len()];
            blend_rows(&mut out, &vals, &rev, t);
            for (k, &o) in out.iter().enumerate() {
                let want = (vals[k] * (1.0 - t) + rev[k] * t + 0.5) as u8;
                assert_eq!(o, want, "value {k}, t {t}");
            }
            blend_rows(&mut out, &vals, &vals, t);
            assert!(out.iter().zip(&vals).all(|(&o, &v)| f32::from(o) == v));
        }
    }
}
