//! Players: the HOG people detector ([`super::hog`]) searched where the court's geometry says a
//! person can stand, the feet found below the window, and the feet placed on the court.
//!
//! With a calibrated camera only windows whose foot point lies on the court or its run-off and
//! whose height fits a 1.5–2.1 m person standing there are scored: at each pyramid scale this is a
//! band of rows, and only that band is resized and its gradients computed. That is what makes the
//! search fast, and it rejects people-shaped clutter in the stands, on fences and in the sky.
//! Two more cuts make it faster still: a window is scored only when something stands in it (a
//! quarter-resolution figure mask of what is neither ground, shadow nor line paint must reach down
//! half of its middle), and windows far apart are resized on their own. Where a high camera makes
//! standing people lean in the image, their windows are scored on a copy of the image rotated to
//! stand them upright (the pedestrian model only knows upright people).
//! Without a camera the whole image is scanned (the pixels are still reported).
//!
//! The people detector's window has a margin round the person (the training crops put a 96-pixel
//! person in a 128-pixel window); the feet are refined from the image: the legs are followed down
//! as the pixels that differ from their row's ground colour, a shadow (the ground colour, only
//! darker) not counting, and the ground contact is between the bottoms of the two feet.

mod band;
mod feet;
mod figure;
mod lean;

use band::*;
use feet::*;
use figure::*;
use lean::*;

use super::colour::{channel_median, differs_from_ground, is_line_paint, is_paint};
use super::hog::{non_max_suppression, scan_windows_with, Detection, LinearSvm, WIN_H, WIN_W};
use crate::camera::{Camera, ImagePoint};
use crate::court::{self, CourtPoint};
use image::RgbImage;
use serde::{Deserialize, Serialize};

/// Where the person's top lies in the detector window, as a fraction of its height.
pub const HEAD_FRAC: f64 = 0.125;
/// Where the person's feet lie in the detector window, as a fraction of its height.
pub const FEET_FRAC: f64 = 0.875;

/// Knobs of [`detect_players`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PlayerOptions {
    /// Range of standing heights searched, metres.
    pub height_m: [f64; 2],
    /// Slack on the window's height beyond the height range (pyramid steps, posture), factor.
    pub height_slack: f64,
    /// Scale factor between pyramid levels.
    pub scale_step: f64,
    /// Window stride, pixels of each level (a multiple of 8).
    pub stride: usize,
    /// Smallest SVM score of a window counted at all.
    pub threshold: f32,
    /// A detection scoring below this…
    pub confident_score: f32,
    /// …needs at least this many overlapping windows above `threshold` (a person fires the
    /// detector over several shifts and scales; clutter mostly once).
    pub min_support: usize,
    /// Boxes overlapping more than this (intersection over union) merge into the best.
    pub nms_iou: f64,
    /// Smallest pyramid scale (below 1 the image is enlarged, for people under 96 px tall); the
    /// levels are `min_scale × scale_step^k`.
    pub min_scale: f64,
    /// How far beyond the run-off's edge a foot point may lie, metres (negative: inside it; the
    /// back and side fences stand on that edge and nobody stands in a fence).
    pub area_margin_m: f64,
    /// Most players returned.
    pub max_players: usize,
    /// With a calibration, a window is scored only when at least this fraction of its person's
    /// rows holds a figure pixel (not ground, shadow or line paint) in the middle of the window
    /// (0: every window).
    pub min_figure_rows: f64,
}

impl Default for PlayerOptions {
    fn default() -> Self {
        Self {
            height_m: [1.5, 2.1],
            height_slack: 1.12,
            scale_step: 1.05,
            stride: 8,
            threshold: -1.6,
            confident_score: 0.0,
            min_support: 8,
            nms_iou: 0.3,
            // Four levels below 0.5 (people down to about 40 px), on the same levels as before.
            min_scale: 0.5 / 1.05f64.powi(4),
            area_margin_m: -0.3,
            max_players: 8,
            min_figure_rows: 0.5,
        }
    }
}

/// A detected player.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Player {
    /// The detector's window `[x, y, w, h]`, pixels.
    pub window_px: [f64; 4],
    /// The person's box `[x, y, w, h]`, pixels (top of the window's person to the refined feet).
    pub bbox_px: [f64; 4],
    /// The ground point between the feet, pixels.
    pub feet_px: [f64; 2],
    /// The feet on the court, metres (None without a calibration).
    pub feet_court_m: Option<[f64; 2]>,
    /// Standing height from the box and the calibration, metres.
    pub height_m: Option<f64>,
    /// SVM score.
    pub score: f32,
    /// Windows above the threshold that overlap this one (other scales and shifts).
    pub support: usize,
}

/// Limits of a search round one person whose place is known (the tracker's crops): the pyramid
/// levels where that person can be, and the one lean every window is scored at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Around {
    /// Pyramid scales searched, smallest and largest (on the grid of
    /// [`PlayerOptions::min_scale`] × [`PlayerOptions::scale_step`]^k).
    pub scales: [f64; 2],
    /// The lean of a person standing there, radians (head towards +u positive).
    pub lean_rad: f64,
}

/// Windows the geometry accepts at one scale, as a grid over the level (8-pixel steps), each with
/// the lean bucket ([`lean_bucket`]) of a person standing at its foot point (or `lean`'s, for
/// every window, when given).
fn accepted_windows(
    geo: &Geometry,
    figure: Option<&FigureMask>,
    scale: f64,
    (level_w, level_h): (usize, usize),
    lean: Option<i32>,
    opts: &PlayerOptions,
) -> Vec<(usize, usize, i32)> {
    let person_px = (FEET_FRAC - HEAD_FRAC) * WIN_H as f64 * scale;
    let step = opts.stride.max(8);
    let mut out = Vec::new();
    let mut y = 0;
    while y + WIN_H <= level_h {
        let fv = (y as f64 + FEET_FRAC * WIN_H as f64) * scale;
        if !geo.row_fits(fv, person_px, opts.height_slack) {
            y += step;
            continue;
        }
        let mut x = 0;
        while x + WIN_W <= level_w {
            let fu = (x as f64 + WIN_W as f64 / 2.0) * scale;
            if let Some(Cell {
                lo_px: lo,
                hi_px: hi,
                lean: cell_lean,
            }) = geo.at(fu, fv)
            {
                let fits =
                    person_px >= lo / opts.height_slack && person_px <= hi * opts.height_slack;
                // Something stands there: figure pixels down the middle of the window.
                let stands = || {
                    figure.is_none_or(|f| {
                        let (wx, wy) = (x as f64 * scale, y as f64 * scale);
                        let (ww, wh) = (WIN_W as f64 * scale, WIN_H as f64 * scale);
                        f.stands(
                            wx + 0.3 * ww,
                            wx + 0.7 * ww,
                            wy + HEAD_FRAC * wh,
                            wy + FEET_FRAC * wh,
                            opts.min_figure_rows,
                        )
                    })
                };
                if fits && stands() {
                    out.push((x, y, lean.unwrap_or_else(|| lean_bucket(cell_lean))));
                }
            }
            x += step;
        }
        y += step;
    }
    out
}

/// Split windows (level pixels) into groups whose column spans do not overlap.
fn column_groups(mut windows: Vec<(usize, usize)>) -> Vec<Vec<(usize, usize)>> {
    windows.sort_unstable();
    let mut groups: Vec<Vec<(usize, usize)>> = Vec::new();
    let mut right = 0;
    for wnd in windows {
        match groups.last_mut() {
            Some(g) if wnd.0 < right => g.push(wnd),
            _ => groups.push(vec![wnd]),
        }
        right = right.max(wnd.0 + WIN_W);
    }
    groups
}

/// Find the players: the geometry-aware search with a camera, the whole image without.
pub fn detect_players(
    img: &RgbImage,
    camera: Option<&Camera>,
    svm: &LinearSvm,
    opts: &PlayerOptions,
) -> Vec<Player> {
    search(img, camera, svm, opts, None)
}

/// The geometry-aware search round people (each an image cropped round where they are, and its
/// camera): only the pyramid levels and the lean of each one's [`Around`]. Each crop's people
/// in its own list (the tracker's crops, one per person): the crops, their levels and each
/// level's groups of windows are all shared out over the cores (a core that is done with one
/// crop helps with another's levels, so a large crop does not leave a core idle).
pub fn detect_players_around_all(
    crops: &[(&RgbImage, &Camera, &Around)],
    svm: &LinearSvm,
    opts: &PlayerOptions,
) -> Vec<Vec<Player>> {
    crate::par::map_ordered(crops.len(), |i| {
        let (img, cam, around) = crops[i];
        run_search(&Search::new(img, Some(cam), opts, Some(around)), svm, opts)
    })
}

fn search(
    img: &RgbImage,
    camera: Option<&Camera>,
    svm: &LinearSvm,
    opts: &PlayerOptions,
    around: Option<&Around>,
) -> Vec<Player> {
    run_search(&Search::new(img, camera, opts, around), svm, opts)
}

/// One image's search, set up: its geometry and figure mask (with a camera), the pyramid scales
/// it covers and the one lean of its windows (round a person).
struct Search<'a> {
    img: &'a RgbImage,
    camera: Option<&'a Camera>,
    geo: Option<Geometry>,
    figure: Option<FigureMask>,
    scales: Vec<f64>,
    lean: Option<i32>,
}

impl<'a> Search<'a> {
    fn new(
        img: &'a RgbImage,
        camera: Option<&'a Camera>,
        opts: &PlayerOptions,
        around: Option<&Around>,
    ) -> Self {
        let (w, h) = (f64::from(img.width()), f64::from(img.height()));
        // An image smaller than a window has no level (no geometry, and no scale up to 1).
        let fits = w >= WIN_W as f64 && h >= WIN_H as f64;
        let geo = camera
            .filter(|c| fits && c.width == img.width() && c.height == img.height())
            .map(|c| Geometry::new(c, opts));
        let figure = geo
            .as_ref()
            .filter(|_| opts.min_figure_rows > 0.0)
            .map(|_| FigureMask::new(img, camera));
        let max_scale = (w / WIN_W as f64).min(h / WIN_H as f64);
        let mut scale = opts.min_scale.clamp(0.1, max_scale.max(1.0));
        if geo.is_none() {
            scale = 1.0;
        }
        // A hair of slack round `around`'s limits: they were computed on the same grid.
        let (lo, hi) = around.map_or((0.0, max_scale), |a| {
            (a.scales[0] * 0.999, (a.scales[1] * 1.001).min(max_scale))
        });
        let mut scales = Vec::new();
        while scale <= hi {
            if scale >= lo {
                scales.push(scale);
            }
            scale *= opts.scale_step;
        }
        Self {
            img,
            camera,
            geo,
            figure,
            scales,
            lean: around.map(|a| lean_bucket(a.lean_rad)),
        }
    }
}

/// A search's players: the windows of each level, in groups, scored on all cores (the levels
/// and each level's groups shared out), in order, then made players.
fn run_search(s: &Search, svm: &LinearSvm, opts: &PlayerOptions) -> Vec<Player> {
    let per_level: Vec<Vec<Detection>> = crate::par::map_ordered(s.scales.len(), |k| {
        let scale = s.scales[k];
        let passes = level_passes(
            s.img,
            s.geo.as_ref(),
            s.figure.as_ref(),
            scale,
            s.lean,
            opts,
        );
        crate::par::map_ordered(passes.len(), |j| {
            let p = &passes[j];
            match p.lean {
                0 => scan_upright(s.img, svm, p.scale, &p.windows, opts),
                k => scan_leaning(
                    s.img,
                    svm,
                    p.scale,
                    f64::from(k) * LEAN_STEP_RAD,
                    &p.windows,
                    opts,
                ),
            }
        })
        .into_iter()
        .flatten()
        .collect()
    });
    let found: Vec<Detection> = per_level.into_iter().flatten().collect();
    let cam = s.geo.as_ref().and(s.camera);
    let mut players = keep_players(s.img, cam, &found, opts);
    players.truncate(opts.max_players);
    players
}

/// One group of windows of one pyramid level, scored together (on a copy of the image turned
/// by `lean` steps when it is not 0).
struct Pass {
    scale: f64,
    lean: i32,
    windows: Vec<(usize, usize)>,
}

/// Every window of pyramid level `scale` worth scoring (those the geometry accepts, or all on
/// the stride's grid without a camera), in groups: by lean (where a standing person leans in the
/// image, as a high camera's verticals converge, the windows are scored on a rotated copy that
/// stands them upright), then side by side (neighbours share their gradients; a wide group is
/// cut into column bands, so that the cores share a large level).
fn level_passes(
    img: &RgbImage,
    geo: Option<&Geometry>,
    figure: Option<&FigureMask>,
    scale: f64,
    lean: Option<i32>,
    opts: &PlayerOptions,
) -> Vec<Pass> {
    let (w, h) = (f64::from(img.width()), f64::from(img.height()));
    let step = opts.stride.max(8);
    let (lw, lh) = ((w / scale).floor() as usize, (h / scale).floor() as usize);
    let windows = match geo {
        Some(g) => accepted_windows(g, figure, scale, (lw, lh), lean, opts),
        None => {
            let mut all = Vec::new();
            for y in (0..=lh.saturating_sub(WIN_H)).step_by(step) {
                for x in (0..=lw.saturating_sub(WIN_W)).step_by(step) {
                    all.push((x, y, 0));
                }
            }
            all
        }
    };
    let mut leaning: std::collections::BTreeMap<i32, Vec<(usize, usize)>> =
        std::collections::BTreeMap::new();
    let mut upright = Vec::with_capacity(windows.len());
    for (x, y, k) in windows {
        if k == 0 {
            upright.push((x, y));
        } else {
            leaning.entry(k).or_default().push((x, y));
        }
    }
    let mut passes = Vec::new();
    for (lean, windows) in leaning {
        for group in column_groups(windows) {
            passes.push(Pass {
                scale,
                lean,
                windows: group,
            });
        }
    }
    for group in column_groups(upright) {
        // Without a camera every level is scanned whole: the many levels balance the cores, and
        // bands would compute their overlaps twice.
        let bands = if geo.is_some() {
            column_bands(group)
        } else {
            vec![group]
        };
        for band in bands {
            passes.push(Pass {
                scale,
                lean: 0,
                windows: band,
            });
        }
    }
    passes
}

/// Level pixels of window positions per column band of a wide group.
const BAND_PX: usize = 384;

/// A group of upright windows (sorted by x) cut into bands of window positions about
/// [`BAND_PX`] wide (each band is resized with a window's width more, so bands cost little extra).
fn column_bands(group: Vec<(usize, usize)>) -> Vec<Vec<(usize, usize)>> {
    let (Some(first), Some(last)) = (group.first().copied(), group.last().copied()) else {
        return Vec::new();
    };
    let n = ((last.0 - first.0) / BAND_PX + 1).min(8);
    if n <= 1 {
        return vec![group];
    }
    let width = (last.0 - first.0) / n + 1;
    let mut bands: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
    for wnd in group {
        bands[((wnd.0 - first.0) / width).min(n - 1)].push(wnd);
    }
    bands.retain(|b| !b.is_empty());
    bands
}

/// A group's windows (top-left corners, level pixels, on the 8-pixel grid) as a dense grid over
/// their extent, for the scan to look each window up in.
struct WindowGrid {
    x0: usize,
    y0: usize,
    cols: usize,
    rows: usize,
    on: Vec<bool>,
}

impl WindowGrid {
    fn new(group: &[(usize, usize)]) -> Self {
        let x0 = group.iter().map(|p| p.0).min().unwrap_or(0);
        let y0 = group.iter().map(|p| p.1).min().unwrap_or(0);
        let cols = (group.iter().map(|p| p.0).max().unwrap_or(0) - x0) / 8 + 1;
        let rows = (group.iter().map(|p| p.1).max().unwrap_or(0) - y0) / 8 + 1;
        let mut on = vec![false; cols * rows];
        for &(x, y) in group {
            on[(y - y0) / 8 * cols + (x - x0) / 8] = true;
        }
        Self {
            x0,
            y0,
            cols,
            rows,
            on,
        }
    }

    /// Whether the window at `(x, y)` is one of the group's.
    fn contains(&self, x: usize, y: usize) -> bool {
        let (Some(dx), Some(dy)) = (x.checked_sub(self.x0), y.checked_sub(self.y0)) else {
            return false;
        };
        dx.is_multiple_of(8)
            && dy.is_multiple_of(8)
            && dx / 8 < self.cols
            && dy / 8 < self.rows
            && self.on[dy / 8 * self.cols + dx / 8]
    }
}

/// One group of upright windows at pyramid level `scale`: the part of the level they cover,
/// resized on its own and scanned at the stride's grid.
fn scan_upright(
    img: &RgbImage,
    svm: &LinearSvm,
    scale: f64,
    group: &[(usize, usize)],
    opts: &PlayerOptions,
) -> Vec<Detection> {
    // The part of the level these windows cover, resized on its own.
    let grid = WindowGrid::new(group);
    let (x0, y0) = (grid.x0, grid.y0);
    let (x1, y1) = (
        x0 + (grid.cols - 1) * 8 + WIN_W,
        y0 + (grid.rows - 1) * 8 + WIN_H,
    );
    // Only the pixels the scan reads are resized.
    let mut make = |spans: &[std::ops::Range<usize>]| {
        std::borrow::Cow::Owned(resize_region(
            img,
            x0 as f64 * scale,
            y0 as f64 * scale,
            scale,
            (x1 - x0, y1 - y0),
            Some(spans),
        ))
    };
    let hits = scan_windows_with(
        (x1 - x0, y1 - y0),
        &mut make,
        svm,
        8,
        opts.threshold,
        &mut |x, y| grid.contains(x0 + x, y0 + y),
    );
    hits.into_iter()
        .map(|(x, y, score)| Detection {
            bbox_px: [
                (x0 + x) as f64 * scale,
                (y0 + y) as f64 * scale,
                WIN_W as f64 * scale,
                WIN_H as f64 * scale,
            ],
            score,
        })
        .collect()
}

/// The players among the windows `found`: the strongest of overlapping windows, placed on the
/// court, supported, standing in the search area at a person's height, not a net post, and not
/// a part of a player already kept.
fn keep_players(
    img: &RgbImage,
    cam: Option<&Camera>,
    found: &[Detection],
    opts: &PlayerOptions,
) -> Vec<Player> {
    let mut players: Vec<Player> = Vec::new();
    let posed = cam.map(Camera::posed);
    let cam = posed.as_ref();
    let kept = non_max_suppression(found.to_vec(), opts.nms_iou);
    for d in kept {
        // Support first: it needs only the windows, and placing the feet costs far more.
        let support = found
            .iter()
            .filter(|o| super::hog::iou(&o.bbox_px, &d.bbox_px) > 0.5)
            .count();
        if d.score < opts.confident_score && support < opts.min_support {
            continue;
        }
        let Some(mut p) = place(img, cam, d) else {
            continue;
        };
        p.support = support;
        // With a calibration, the refined feet must still stand in the search area.
        if cam.is_some()
            && !p
                .feet_court_m
                .is_some_and(|g| CourtPoint::new(g[0], g[1]).within_runoff(opts.area_margin_m))
        {
            continue;
        }
        // A net post with the net's tape running down from it is person-shaped to HOG.
        if let Some(c) = cam {
            // Its whole height inside the middle of the window.
            let [bx, by, bw, bh] = p.window_px;
            let on_post = court::Court::net_posts().iter().any(|post| {
                [0.0, court::NET_HEIGHT_POST_M].iter().all(|&z| {
                    c.project([post.x, post.y, z]).is_some_and(|q| {
                        (q.u - (bx + bw / 2.0)).abs() < 0.25 * bw && q.v >= by && q.v <= by + bh
                    })
                })
            });
            if on_post {
                continue;
            }
        }
        // …and stand 1.34–2.35 m tall (the search range with its slack for posture and the box).
        if cam.is_some()
            && !p.height_m.is_some_and(|h| {
                h >= opts.height_m[0] / opts.height_slack
                    && h <= opts.height_m[1] * opts.height_slack
            })
        {
            continue;
        }
        // Two windows on one person (head to knees, head to feet) share the refined feet.
        // A smaller window inside a found person is a part of that person.
        let dup = players.iter().any(|q| {
            let same_feet = (q.feet_px[0] - p.feet_px[0]).abs()
                < 0.5 * q.bbox_px[2].max(p.bbox_px[2])
                && (q.feet_px[1] - p.feet_px[1]).abs() < 0.1 * q.bbox_px[3].max(p.bbox_px[3]);
            let [x, y, w, h] = p.window_px;
            let (cu, cv) = (x + w / 2.0, y + h / 2.0);
            let [qx, qy, qw, qh] = q.bbox_px;
            let inside = cu >= qx && cu <= qx + qw && cv >= qy && cv <= qy + qh;
            // Most of this window lies in a better one's: a part of the same person.
            let [ax, ay, aw, ah] = q.window_px;
            let ix = (x + w).min(ax + aw) - x.max(ax);
            let iy = (y + h).min(ay + ah) - y.max(ay);
            let nested = ix > 0.0 && iy > 0.0 && ix * iy > 0.6 * w * h;
            same_feet || inside || nested
        });
        if !dup {
            players.push(p);
        }
    }
    players
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Resized or sampled rotated with spans, the pixels in the spans are those of the whole
    /// region, and the others are left black.
    #[test]
    fn regions_with_spans_are_the_whole_regions_there() {
        let img = RgbImage::from_fn(60, 50, |x, y| {
            image::Rgb([(x * 4) as u8, (y * 5) as u8, ((x * y) % 256) as u8])
        });
        let spans: Vec<std::ops::Range<usize>> =
            (0..40).map(|y| (y % 7)..(10 + y % 13).min(30)).collect();
        let at = |i: f64, j: f64| [5.0 + 0.9 * i - 0.3 * j, -2.0 + 0.3 * i + 0.9 * j];
        let pairs = [
            (
                resize_region(&img, 3.5, 4.0, 1.3, (30, 40), None),
                resize_region(&img, 3.5, 4.0, 1.3, (30, 40), Some(&spans)),
            ),
            (
                sample_rotated(&img, at, (30, 40), None),
                sample_rotated(&img, at, (30, 40), Some(&spans)),
            ),
        ];
        for (whole, part) in pairs {
            for (x, y, p) in part.enumerate_pixels() {
                if spans[y as usize].contains(&(x as usize)) {
                    assert_eq!(p, whole.get_pixel(x, y), "({x}, {y})");
                } else {
                    assert_eq!(p.0, [0, 0, 0], "({x}, {y})");
                }
            }
        }
    }

    #[test]
    fn bilinear_region_of_scale_one_is_a_crop() {
        let img = RgbImage::from_fn(40, 30, |x, y| image::Rgb([x as u8, y as u8, (x + y) as u8]));
        let r = resize_region(&img, 5.0, 7.0, 1.0, (10, 8), None);
        for y in 0..8 {
            for x in 0..10 {
                assert_eq!(r.get_pixel(x, y), img.get_pixel(x + 5, y + 7));
            }
        }
    }

    #[test]
    fn rotated_sampling_turns_the_image() {
        let img = RgbImage::from_fn(40, 30, |x, y| image::Rgb([x as u8, y as u8, (x * y) as u8]));
        // The identity map is a crop.
        let r = sample_rotated(&img, |i, j| [i + 3.0, j + 4.0], (10, 8), None);
        for (x, y, p) in r.enumerate_pixels() {
            assert_eq!(p, img.get_pixel(x + 3, y + 4));
        }
        // A quarter turn about (20, 15): output (i, j) reads image (20 - (j - 4), 15 + (i - 5)).
        let r = sample_rotated(
            &img,
            |i, j| [20.0 - (j - 4.0), 15.0 + (i - 5.0)],
            (10, 8),
            None,
        );
        for (i, j, p) in r.enumerate_pixels() {
            let (u, v) = (24 - j, 10 + i);
            assert_eq!(p, img.get_pixel(u, v), "({i}, {j})");
        }
        assert_eq!(sample_rotated(&img, |i, j| [i, j], (0, 5), None).width(), 0);
    }

    /// The grid holds the group's windows and no other position, on or off the 8-pixel grid.
    #[test]
    fn window_grid_holds_the_group() {
        let group = [(16, 40), (24, 40), (40, 56), (16, 72)];
        let grid = WindowGrid::new(&group);
        for x in 0..80 {
            for y in 0..100 {
                assert_eq!(grid.contains(x, y), group.contains(&(x, y)), "({x}, {y})");
            }
        }
    }

    #[test]
    fn lean_buckets() {
        let deg = |d: f64| d.to_radians();
        assert_eq!(lean_bucket(deg(0.0)), 0);
        assert_eq!(lean_bucket(deg(4.9)), 0);
        assert_eq!(lean_bucket(deg(-4.9)), 0);
        assert_eq!(lean_bucket(deg(5.5)), 1);
        assert_eq!(lean_bucket(deg(-9.0)), -1);
        assert_eq!(lean_bucket(deg(14.0)), 2);
        assert_eq!(lean_bucket(deg(-20.0)), -3);
    }

    #[test]
    fn figure_mask_sees_a_figure_not_lines_or_shadow() {
        // Green ground; a white line across; a darker green shadow; a red-and-blue figure.
        let img = RgbImage::from_fn(640, 480, |x, y| {
            if (200..=211).contains(&y) {
                image::Rgb([235, 235, 235])
            } else if (100..=160).contains(&x) && (300..=340).contains(&y) {
                image::Rgb([40, 80, 45])
            } else if (400..=430).contains(&x) && (150..=390).contains(&y) {
                if y < 270 {
                    image::Rgb([200, 40, 40])
                } else {
                    image::Rgb([30, 40, 160])
                }
            } else {
                image::Rgb([70, 140, 80])
            }
        });
        let f = FigureMask::new(&img, None);
        assert!(f.stands(400.0, 432.0, 150.0, 390.0, 0.9), "the figure");
        assert!(!f.stands(40.0, 380.0, 190.0, 222.0, 0.1), "the line");
        assert!(!f.stands(100.0, 160.0, 300.0, 340.0, 0.1), "the shadow");
        assert!(!f.stands(500.0, 600.0, 0.0, 480.0, 0.05), "bare ground");
    }

    #[test]
    fn tiny_images_have_no_players() {
        let img = RgbImage::new(50, 60);
        assert!(detect_players(
            &img,
            None,
            &LinearSvm::default_people(),
            &PlayerOptions::default()
        )
        .is_empty());
    }
}
