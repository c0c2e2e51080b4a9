//! What moves against a still camera's view: a background model of the static scene on a coarse
//! grid (robust to slow light changes, not learnt where a person stands), the foreground cells
//! that are neither the background nor its shadow, and the person-sized blobs they form, each
//! with its ground point (the silhouette's bottom) through the camera.

use super::colour::differs_from_ground;
use crate::camera::{Camera, ImagePoint};
use crate::court::CourtPoint;
use image::RgbImage;

/// Grid step, pixels: the model keeps one colour per `STEP × STEP` cell.
pub const STEP: u32 = 4;

/// A foreground cell differs from the background by at least this much (R + G + B).
const MIN_DIFFERENCE: f32 = 45.0;

/// Learning rate of the background where nothing moves (per frame).
const LEARN: f32 = 0.05;

/// Learning rate where something moved but no person is followed there (ghosts of people who
/// stood in the first frame fade in a few seconds).
const LEARN_FOREGROUND: f32 = 0.01;

/// [`Background::reproject`] maps every this many cells exactly, the cells between bilinearly.
const NODE: usize = 8;

/// The background model.
#[derive(Debug, Clone)]
pub struct Background {
    cols: usize,
    rows: usize,
    mean: Vec<[f32; 3]>,
    /// Whether a cell's colour is the static view's (not a person who stood there when it was
    /// seen: such a cell is learnt afresh the first time nobody covers it, so the person leaves
    /// no ghost behind when they walk off).
    known: Vec<bool>,
    started: bool,
}

/// A person-sized region that differs from the background.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blob {
    /// Its box `[x, y, w, h]`, pixels.
    pub bbox_px: [f64; 4],
    /// The silhouette's bottom centre, pixels.
    pub feet_px: [f64; 2],
    /// That point on the court, metres.
    pub feet_court_m: CourtPoint,
    /// The standing height its box implies there, metres.
    pub height_m: f64,
    /// Foreground cells.
    pub cells: usize,
}

impl Background {
    /// A model for frames of `width × height`.
    pub fn new(width: u32, height: u32) -> Self {
        let (cols, rows) = ((width / STEP) as usize, (height / STEP) as usize);
        Self {
            cols,
            rows,
            mean: vec![[0.0; 3]; cols * rows],
            known: vec![true; cols * rows],
            started: false,
        }
    }

    fn sample(img: &RgbImage, c: usize, r: usize) -> [f32; 3] {
        let (x, y) = (c as u32 * STEP + STEP / 2, r as u32 * STEP + STEP / 2);
        let p = img
            .get_pixel(x.min(img.width() - 1), y.min(img.height() - 1))
            .0;
        [f32::from(p[0]), f32::from(p[1]), f32::from(p[2])]
    }

    /// The foreground cells of `img` (row-major, `cols × rows`): different from the background by
    /// `MIN_DIFFERENCE` and not its shadow. The first frame starts the model and has none.
    pub fn foreground(&mut self, img: &RgbImage) -> Vec<bool> {
        let n = self.cols * self.rows;
        if !self.started {
            for r in 0..self.rows {
                for c in 0..self.cols {
                    self.mean[r * self.cols + c] = Self::sample(img, c, r);
                }
            }
            self.started = true;
            return vec![false; n];
        }
        let mut fg = vec![false; n];
        for r in 0..self.rows {
            for c in 0..self.cols {
                let i = r * self.cols + c;
                if !self.known[i] {
                    continue;
                }
                let p = Self::sample(img, c, r);
                let m = self.mean[i];
                let diff: f32 = (0..3).map(|k| (p[k] - m[k]).abs()).sum();
                if diff >= MIN_DIFFERENCE {
                    let px = [p[0] as u8, p[1] as u8, p[2] as u8];
                    let g = [f64::from(m[0]), f64::from(m[1]), f64::from(m[2])];
                    fg[i] = differs_from_ground(px, g);
                }
            }
        }
        fg
    }

    /// Learn `img` into the model: fast where nothing moved, slowly where something did, not at
    /// all inside `protect` (the boxes of the people followed, `[x, y, w, h]` pixels).
    pub fn learn(&mut self, img: &RgbImage, fg: &[bool], protect: &[[f64; 4]]) {
        let mut covered = vec![false; self.cols];
        for r in 0..self.rows {
            centres_in_row(r, protect, &mut covered);
            for c in (0..self.cols).filter(|&c| !covered[c]) {
                let i = r * self.cols + c;
                let p = Self::sample(img, c, r);
                if !self.known[i] {
                    self.mean[i] = p;
                    self.known[i] = true;
                    continue;
                }
                let a = if fg[i] { LEARN_FOREGROUND } else { LEARN };
                for (m, q) in self.mean[i].iter_mut().zip(p) {
                    *m += a * (q - *m);
                }
            }
        }
    }

    /// Carry the model over from the view of camera `old` to that of `new` (the same camera
    /// turned or zoomed): each cell takes the colour the old view saw in its direction
    /// (bilinear between the old cells, through the ground where its ray meets it, else 60 m
    /// out); a cell the old view did not see, or saw only partly known, is learnt afresh.
    pub fn reproject(&mut self, old: &Camera, new: &Camera) {
        let (cols, rows) = (self.cols, self.rows);
        let step = f64::from(STEP);
        let centre = new.centre();
        // Where the old view saw the direction of new cell (c, r)'s sample.
        let exact = |c: usize, r: usize| -> Option<[f64; 2]> {
            let px = ImagePoint::new(c as f64 * step + step / 2.0, r as f64 * step + step / 2.0);
            let d = new.ray(px);
            let s = if d.z < -1e-9 {
                (-centre.z / d.z).min(60.0)
            } else {
                60.0
            };
            let p = centre + d * s;
            old.project([p.x, p.y, p.z]).map(|q| [q.u, q.v])
        };
        // The map is smooth: exact on a coarse grid of nodes, bilinear between them.
        let (ncols, nrows) = ((cols - 1) / NODE + 2, (rows - 1) / NODE + 2);
        let nodes: Vec<Option<[f64; 2]>> = (0..ncols * nrows)
            .map(|k| {
                exact(
                    ((k % ncols) * NODE).min(cols - 1),
                    ((k / ncols) * NODE).min(rows - 1),
                )
            })
            .collect();
        let mapped = |c: usize, r: usize| -> Option<[f64; 2]> {
            let (nc, nr) = (c / NODE, r / NODE);
            let (c0, r0) = (nc * NODE, nr * NODE);
            let (c1, r1) = (
                ((nc + 1) * NODE).min(cols - 1),
                ((nr + 1) * NODE).min(rows - 1),
            );
            let at = |i: usize, j: usize| nodes[(nr + j) * ncols + nc + i];
            let (Some(a), Some(b), Some(d), Some(e)) = (at(0, 0), at(1, 0), at(0, 1), at(1, 1))
            else {
                return exact(c, r);
            };
            let tx = if c1 > c0 {
                (c - c0) as f64 / (c1 - c0) as f64
            } else {
                0.0
            };
            let ty = if r1 > r0 {
                (r - r0) as f64 / (r1 - r0) as f64
            } else {
                0.0
            };
            Some(std::array::from_fn(|k| {
                (a[k] * (1.0 - tx) + b[k] * tx) * (1.0 - ty) + (d[k] * (1.0 - tx) + e[k] * tx) * ty
            }))
        };
        // Each cell from the old model's four round where the old view saw it, in bands of
        // rows on all cores.
        let parts = crate::par::map_row_bands(rows, |band| {
            let mut mean = vec![[0.0f32; 3]; band.len() * cols];
            let mut known = vec![false; band.len() * cols];
            for r in band.clone() {
                for c in 0..cols {
                    let Some([qu, qv]) = mapped(c, r) else {
                        continue;
                    };
                    // Old cell coordinates of q (cell k's sample sits at k·STEP + STEP/2).
                    let (fx, fy) = (qu / step - 0.5, qv / step - 0.5);
                    if fx < 0.0 || fy < 0.0 || fx > (cols - 1) as f64 || fy > (rows - 1) as f64 {
                        continue;
                    }
                    let (c0, r0) = (fx as usize, fy as usize);
                    let (c1, r1) = ((c0 + 1).min(cols - 1), (r0 + 1).min(rows - 1));
                    let (ax, ay) = ((fx - c0 as f64) as f32, (fy - r0 as f64) as f32);
                    let idx = [
                        r0 * cols + c0,
                        r0 * cols + c1,
                        r1 * cols + c0,
                        r1 * cols + c1,
                    ];
                    if !idx.iter().all(|&i| self.known[i]) {
                        continue;
                    }
                    let wts = [
                        (1.0 - ax) * (1.0 - ay),
                        ax * (1.0 - ay),
                        (1.0 - ax) * ay,
                        ax * ay,
                    ];
                    let i = (r - band.start) * cols + c;
                    for (k, m) in mean[i].iter_mut().enumerate() {
                        *m = idx.iter().zip(wts).map(|(&j, w)| self.mean[j][k] * w).sum();
                    }
                    known[i] = true;
                }
            }
            (mean, known)
        });
        let (mut mean, mut known) = (
            Vec::with_capacity(cols * rows),
            Vec::with_capacity(cols * rows),
        );
        for (m, k) in parts {
            mean.extend_from_slice(&m);
            known.extend_from_slice(&k);
        }
        // Where the view is textured (a line's edge, a board's letters) the new camera's small
        // error alone makes a difference: those cells are learnt afresh from the next frame.
        let differs = |a: [f32; 3], b: [f32; 3]| (0..3).map(|k| (a[k] - b[k]).abs()).sum::<f32>();
        let edge: Vec<bool> = (0..cols * rows)
            .map(|i| {
                let (c, r) = (i % cols, i / cols);
                let near = [
                    (c > 0).then(|| i - 1),
                    (c + 1 < cols).then(|| i + 1),
                    (r > 0).then(|| i - cols),
                    (r + 1 < rows).then(|| i + cols),
                ];
                near.into_iter()
                    .flatten()
                    .any(|j| known[j] && differs(mean[i], mean[j]) >= MIN_DIFFERENCE)
            })
            .collect();
        for (k, e) in known.iter_mut().zip(edge) {
            *k &= !e;
        }
        self.mean = mean;
        self.known = known;
    }

    /// Forget the model inside `boxes` (`[x, y, w, h]`, pixels): people found standing there
    /// are in it. Those cells are no foreground until they are learnt again, afresh, the first
    /// time [`Background::learn`] finds them uncovered.
    pub fn forget(&mut self, boxes: &[[f64; 4]]) {
        let mut covered = vec![false; self.cols];
        for r in 0..self.rows {
            centres_in_row(r, boxes, &mut covered);
            for (k, _) in self.known[r * self.cols..(r + 1) * self.cols]
                .iter_mut()
                .zip(&covered)
                .filter(|(_, c)| **c)
            {
                *k = false;
            }
        }
    }

    /// The share of `bbox`'s area (`[x, y, w, h]`, pixels; at least one cell) that is
    /// foreground in `fg`: how much moves where a person stands.
    pub fn moving_share(&self, fg: &[bool], bbox: [f64; 4]) -> f64 {
        let cells = (bbox[2] * bbox[3] / f64::from(STEP * STEP)).max(1.0);
        self.foreground_in(fg, bbox) as f64 / cells
    }

    /// How many cells of `fg` lie inside `bbox` (`[x, y, w, h]`, pixels).
    pub fn foreground_in(&self, fg: &[bool], bbox: [f64; 4]) -> usize {
        let step = f64::from(STEP);
        let cell = |v: f64, n: usize| ((v / step).floor().max(0.0) as usize).min(n);
        let (c0, c1) = (cell(bbox[0], self.cols), cell(bbox[0] + bbox[2], self.cols));
        let (r0, r1) = (cell(bbox[1], self.rows), cell(bbox[1] + bbox[3], self.rows));
        (r0..r1)
            .map(|r| {
                fg[r * self.cols + c0..r * self.cols + c1]
                    .iter()
                    .filter(|f| **f)
                    .count()
            })
            .sum()
    }

    /// The connected regions of `fg` that a standing person 1.0–2.4 m tall, seen by `cam`, could
    /// be, with their feet on the court or its run-off.
    pub fn blobs(&self, fg: &[bool], cam: &Camera) -> Vec<Blob> {
        let (cols, rows) = (self.cols, self.rows);
        let mut seen = vec![false; fg.len()];
        let mut out = Vec::new();
        let mut stack = Vec::new();
        for start in 0..fg.len() {
            if !fg[start] || seen[start] {
                continue;
            }
            seen[start] = true;
            stack.push(start);
            let (mut c0, mut c1, mut r0, mut r1, mut n) = (usize::MAX, 0, usize::MAX, 0, 0);
            let mut cells = Vec::new();
            while let Some(i) = stack.pop() {
                let (c, r) = (i % cols, i / cols);
                (c0, c1, r0, r1) = (c0.min(c), c1.max(c), r0.min(r), r1.max(r));
                n += 1;
                cells.push((c, r));
                for j in crate::geometry::neighbours8(i, cols, rows) {
                    if fg[j] && !seen[j] {
                        seen[j] = true;
                        stack.push(j);
                    }
                }
            }
            // Too small for a person, or cut off by the frame's bottom (its feet are not in
            // view, so where it stands is not known).
            if n < 12 || r1 + 1 >= rows {
                continue;
            }
            // The feet: the mean column of the silhouette's lowest rows, at its bottom edge.
            let low: Vec<f64> = cells
                .iter()
                .filter(|&&(_, r)| r + 2 >= r1)
                .map(|&(c, _)| c as f64)
                .collect();
            let step = f64::from(STEP);
            let foot_u = (low.iter().sum::<f64>() / low.len().max(1) as f64 + 0.5) * step;
            let foot_v = (r1 as f64 + 1.0) * step;
            let bbox = [
                c0 as f64 * step,
                r0 as f64 * step,
                (c1 - c0 + 1) as f64 * step,
                (r1 - r0 + 1) as f64 * step,
            ];
            if let Some(b) = person_blob(cam, bbox, [foot_u, foot_v], n) {
                out.push(b);
            }
        }
        out
    }
}

/// Which cells of row `r` have their centre in any of `boxes` (`[x, y, w, h]`, pixels), into
/// `covered` (one flag a column): each box crossing the row tests the columns round its own span
/// only.
fn centres_in_row(r: usize, boxes: &[[f64; 4]], covered: &mut [bool]) {
    covered.fill(false);
    let n = covered.len();
    if n == 0 {
        return;
    }
    let step = f64::from(STEP);
    let v = (r as f64 + 0.5) * step;
    for b in boxes.iter().filter(|b| v >= b[1] && v <= b[1] + b[3]) {
        // A column of slack each side (centres lie half a cell in): the exact test decides.
        let lo = ((b[0] / step - 1.5).floor().max(0.0) as usize).min(n);
        let hi = (((b[0] + b[2]) / step + 0.5).ceil().max(0.0) as usize).min(n - 1);
        for (c, cov) in covered.iter_mut().enumerate().take(hi + 1).skip(lo) {
            let u = (c as f64 + 0.5) * step;
            if u >= b[0] && u <= b[0] + b[2] {
                *cov = true;
            }
        }
    }
}

/// The blob `bbox` with its feet at `feet`, if a standing person could be it.
fn person_blob(cam: &Camera, bbox: [f64; 4], feet: [f64; 2], cells: usize) -> Option<Blob> {
    let g = cam.court_from_image(ImagePoint::new(feet[0], feet[1]))?;
    if !g.within_runoff(0.5) {
        return None;
    }
    let foot = cam.project([g.x, g.y, 0.0])?;
    let head = cam.project([g.x, g.y, 1.8])?;
    let px_per_18 = (foot.v - head.v).abs().max(1.0);
    let height_m = 1.8 * bbox[3] / px_per_18;
    let aspect = bbox[2] / bbox[3].max(1.0);
    ((1.0..=2.4).contains(&height_m) && (0.15..=1.3).contains(&aspect)).then_some(Blob {
        bbox_px: bbox,
        feet_px: feet,
        feet_court_m: g,
        height_m,
        cells,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgb;

    #[test]
    fn a_row_s_covered_cells_are_those_whose_centre_a_box_holds() {
        // Boxes on, between and beyond the cell centres (2, 6, 10, … px), and off the grid.
        let boxes = [
            [2.0, 2.0, 8.0, 8.0],
            [13.9, 0.0, 0.2, 40.0],
            [-30.0, 5.0, 40.5, 3.0],
            [70.0, 1.0, 50.0, 20.0],
            [22.0, 30.0, 0.0, 0.0],
            [f64::NAN, 0.0, 5.0, 5.0],
        ];
        let cols = 20;
        let mut covered = vec![false; cols];
        let mut seen = 0;
        for r in 0..12 {
            centres_in_row(r, &boxes, &mut covered);
            seen += covered.iter().filter(|c| **c).count();
            let step = f64::from(STEP);
            let v = (r as f64 + 0.5) * step;
            for (c, &got) in covered.iter().enumerate() {
                let u = (c as f64 + 0.5) * step;
                let want = boxes
                    .iter()
                    .any(|b| u >= b[0] && u <= b[0] + b[2] && v >= b[1] && v <= b[1] + b[3]);
                assert_eq!(got, want, "row {r}, column {c}");
            }
        }
        // Some cells are covered, and far from all.
        assert!(seen > 10 && seen < 12 * cols / 2, "{seen} covered");
    }

    /// A green view with a dark `[x, y, w, h]` rectangle.
    fn view(person: Option<[u32; 4]>) -> RgbImage {
        let mut img = RgbImage::from_pixel(320, 240, Rgb([40, 120, 60]));
        if let Some([x, y, w, h]) = person {
            for v in y..(y + h).min(240) {
                for u in x..(x + w).min(320) {
                    img.put_pixel(u, v, Rgb([200, 30, 40]));
                }
            }
        }
        img
    }

    /// A person standing in the first frame is in the model: where they stood shows as
    /// foreground (a ghost) once they walk off, unless the model forgot them there, in which
    /// case it learns the view afresh the first time the spot is uncovered.
    #[test]
    fn a_forgotten_person_leaves_no_ghost() {
        let first = view(Some([100, 60, 24, 80]));
        let walked = view(Some([200, 60, 24, 80]));
        let stood = [96.0, 56.0, 32.0, 88.0];
        for forget in [false, true] {
            let mut bg = Background::new(320, 240);
            let fg = bg.foreground(&first);
            if forget {
                bg.forget(&[stood]);
            }
            bg.learn(&first, &fg, &[stood]);
            let fg = bg.foreground(&walked);
            let ghost = bg.foreground_in(&fg, stood);
            assert_eq!(ghost > 50, !forget, "forget {forget}: {ghost} cells");
            bg.learn(&walked, &fg, &[[196.0, 56.0, 32.0, 88.0]]);
            let fg = bg.foreground(&walked);
            assert_eq!(bg.foreground_in(&fg, stood) > 50, !forget);
        }
    }

    /// A silhouette cut off by the frame's bottom has no feet in view: no blob.
    #[test]
    fn a_blob_cut_by_the_bottom_has_no_feet() {
        let cam = Camera::looking_at(320, 240, [20.0, 0.0, 3.0], [0.0, 0.0, 0.0], 250.0);
        let mut bg = Background::new(320, 240);
        let empty = view(None);
        let fg = bg.foreground(&empty);
        bg.learn(&empty, &fg, &[]);
        // A person whose feet stand on the court in view, then one running out of the bottom
        // (whose box, with its feet at the bottom edge, would pass for a person standing there).
        let f = cam.project_ground(CourtPoint::new(15.0, 0.0)).unwrap();
        let h = (f.v - cam.project([15.0, 0.0, 1.8]).unwrap().v).round() as u32;
        let (u, v) = (f.u.round() as u32, f.v.round() as u32);
        let standing = view(Some([u - h / 8, v - h, h / 4, h]));
        let fg = bg.foreground(&standing);
        assert_eq!(bg.blobs(&fg, &cam).len(), 1, "the person in view");
        let cut = view(Some([u - h / 8, 240 - h, h / 4, h + 40]));
        let fg = bg.foreground(&cut);
        let n = fg.iter().filter(|f| **f).count();
        let (x, w) = (f64::from((u - h / 8) / STEP * STEP), f64::from(h / 4));
        let as_box = [x, f64::from(240 - h), w, f64::from(h)];
        assert!(
            person_blob(&cam, as_box, [f64::from(u), 240.0], n).is_some(),
            "a person's shape"
        );
        assert!(bg.blobs(&fg, &cam).is_empty(), "cut off by the bottom");
    }

    /// A rendered court seen again by the camera turned 0.5° and zoomed 1 %: the model carried
    /// over to the new view finds (next to) nothing moving in it, the old model finds the lines
    /// and the surroundings moving (measured: 70 cells against 1,530).
    #[test]
    fn a_reprojected_model_follows_the_turn() {
        use crate::sim::{render, RandomSceneOptions, Scene};
        let mut scene = Scene::random(4, 960, 540, RandomSceneOptions::default());
        let first = render(&scene);
        let old = scene.camera;
        scene.camera.pan_deg += 0.5;
        scene.camera.focal_px *= 1.01;
        let turned = render(&scene);
        let moving = |reproject: bool| {
            let mut bg = Background::new(960, 540);
            bg.foreground(&first);
            if reproject {
                bg.reproject(&old, &scene.camera);
            }
            bg.foreground(&turned).iter().filter(|f| **f).count()
        };
        let (stale, carried) = (moving(false), moving(true));
        assert!(stale > 300, "the turn moves {stale} cells in the old model");
        assert!(
            carried * 10 < stale,
            "{carried} cells move in the carried model, {stale} in the old"
        );
    }
}
