//! The robot's marker in a frame: its two colours' pixels (front magenta, rear cyan), their
//! blobs, the pair that is the marker, and the pose it gives through the calibration.

use crate::camera::{Camera, ImagePoint};
use crate::world::{Pose, ROBOT_SIZE_M};
use image::RgbImage;
use serde::{Deserialize, Serialize};

/// Colour thresholds and geometry of the marker.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MarkerConfig {
    /// Hue range of the front half, degrees (magenta).
    pub front_hue_deg: [f64; 2],
    /// Hue range of the rear half, degrees (cyan).
    pub rear_hue_deg: [f64; 2],
    /// Minimum saturation (0–1) of a front (magenta) pixel.
    pub front_min_saturation: f64,
    /// Minimum saturation (0–1) of a rear (cyan) pixel.
    pub rear_min_saturation: f64,
    /// Hue range of the rear half inside the window round the tracked robot, degrees: a far
    /// marker's cyan half is a strip a few pixels thick, its colour blurred with the magenta and
    /// the ground, bluer and paler (down to S ≈ 0.4) than a cyan anyone would wear.
    pub window_rear_hue_deg: [f64; 2],
    /// Minimum saturation of a rear pixel inside that window.
    pub window_rear_min_saturation: f64,
    /// Least ratio of the smaller half's pixels to the larger's for two blobs to pair.
    pub min_half_ratio: f64,
    /// The same with the window's pale rear colours: a blue court or shirt passes them too, but
    /// as a blob far larger than the marker's front half.
    pub window_min_half_ratio: f64,
    /// Minimum value (0–1) of a marker pixel.
    pub min_value: f64,
    /// Minimum pixels in each half.
    pub min_pixels: usize,
    /// Height of the marker plane above the ground, metres.
    pub marker_height_m: f64,
    /// Distance between the two halves' centres, metres.
    pub separation_m: f64,
}

impl Default for MarkerConfig {
    fn default() -> Self {
        Self {
            front_hue_deg: [295.0, 345.0],
            rear_hue_deg: [175.0, 200.0],
            // Lit magenta comes out of the camera at S ≈ 0.6; purple shirts sit below 295°.
            front_min_saturation: 0.45,
            rear_min_saturation: 0.6,
            window_rear_hue_deg: [175.0, 215.0],
            window_rear_min_saturation: 0.35,
            min_half_ratio: 0.12,
            window_min_half_ratio: 0.33,
            min_value: 0.35,
            min_pixels: 2,
            marker_height_m: ROBOT_SIZE_M[2],
            // Each half is 11.5 cm long inside the 1.5 cm rim: centres 11.5 cm apart.
            separation_m: ROBOT_SIZE_M[0] - 0.03,
        }
    }
}

impl MarkerConfig {
    /// The thresholds for a second look in the search window round the predicted robot, when
    /// the first finds no marker: the prediction vouches for a pale rear half
    /// ([`Self::window_rear_hue_deg`]) of about the front half's size.
    pub fn in_window(&self) -> Self {
        Self {
            rear_hue_deg: self.window_rear_hue_deg,
            rear_min_saturation: self.window_rear_min_saturation,
            min_half_ratio: self.window_min_half_ratio,
            ..*self
        }
    }
}

/// One marker found in a frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MarkerDetection {
    /// Centroid of the front half, pixels.
    pub front_px: ImagePoint,
    /// Centroid of the rear half, pixels.
    pub rear_px: ImagePoint,
    /// Pixels in the front and rear halves.
    pub pixels: [usize; 2],
    /// The pose in court metres (None without a camera or when a ray misses the marker plane).
    pub pose: Option<Pose>,
}

#[derive(Debug, Clone, Copy, Default)]
struct Blob {
    n: usize,
    su: f64,
    sv: f64,
}

impl Blob {
    fn centroid(&self) -> ImagePoint {
        ImagePoint {
            u: self.su / self.n as f64,
            v: self.sv / self.n as f64,
        }
    }
}

/// 0 = neither, 1 = front colour, 2 = rear colour.
#[inline]
fn classify(p: [u8; 3], cfg: &MarkerConfig) -> u8 {
    let (r, g, b) = (i32::from(p[0]), i32::from(p[1]), i32::from(p[2]));
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let chroma = max - min;
    // Cheap rejections first: most pixels are dull.
    let min_s = cfg.front_min_saturation.min(cfg.rear_min_saturation);
    if f64::from(max) < cfg.min_value * 255.0 || f64::from(chroma) < min_s * f64::from(max) {
        return 0;
    }
    let s = f64::from(chroma) / f64::from(max);
    let c = f64::from(chroma);
    let h = if max == r {
        60.0 * (f64::from(g - b) / c)
    } else if max == g {
        60.0 * (2.0 + f64::from(b - r) / c)
    } else {
        60.0 * (4.0 + f64::from(r - g) / c)
    };
    let h = h.rem_euclid(360.0);
    let inside = |rng: [f64; 2]| h >= rng[0] && h <= rng[1];
    if inside(cfg.front_hue_deg) && s >= cfg.front_min_saturation {
        1
    } else if inside(cfg.rear_hue_deg) && s >= cfg.rear_min_saturation {
        2
    } else {
        0
    }
}

/// Tests a pixel passes before [`classify`] looks at it, each one only ever turning away a
/// pixel that [`classify`] would: value and chroma, then the hue (60° × a whole number over the
/// chroma) more than half a degree outside both ranges. In floats that hold the whole numbers
/// exactly (below 2²⁴), without branches, so that eight pixels at a time vectorise; the half
/// degree is far more than the floats' rounding of the bounds.
struct PreTest {
    min_v: f32,
    min_s_q8: f32,
    /// The hue ranges widened by half a degree.
    ranges: [[f32; 2]; 2],
}

impl PreTest {
    fn new(cfg: &MarkerConfig) -> Self {
        let min_s = cfg.front_min_saturation.min(cfg.rear_min_saturation);
        Self {
            min_v: (cfg.min_value * 255.0).ceil() as f32,
            min_s_q8: (min_s * 256.0).floor() as f32,
            ranges: [cfg.front_hue_deg, cfg.rear_hue_deg]
                .map(|[lo, hi]| [(lo - 0.5) as f32, (hi + 0.5) as f32]),
        }
    }

    /// Whether each of the eight pixels `px` (RGB) passes.
    #[inline(always)]
    fn passes(&self, px: &[u8; 24]) -> [bool; 8] {
        let mut out = [false; 8];
        for (o, p) in out.iter_mut().zip(px.chunks_exact(3)) {
            let (r, g, b) = (f32::from(p[0]), f32::from(p[1]), f32::from(p[2]));
            let max = r.max(g).max(b);
            let chroma = max - r.min(g).min(b);
            // h = 60 k / chroma, with `classify`'s branches and its wrap below 0 at red.
            let k = if max == r {
                g - b + if g < b { 6.0 * chroma } else { 0.0 }
            } else if max == g {
                2.0 * chroma + b - r
            } else {
                4.0 * chroma + r - g
            };
            let k60 = 60.0 * k;
            let [[l0, h0], [l1, h1]] = self.ranges;
            let hue = (k60 >= l0 * chroma && k60 <= h0 * chroma)
                | (k60 >= l1 * chroma && k60 <= h1 * chroma);
            *o = (max >= self.min_v) & (chroma * 256.0 >= self.min_s_q8 * max) & hue;
        }
        out
    }
}

/// The marker's pixels in the columns `cols` (`[u0, u1)`) of the rows `rows`, row by row: each
/// pixel's column, row and class ([`classify`]), the [`PreTest`] first, eight pixels at a time
/// straight from the image (a copy would be read back before its bytes had been stored).
fn marker_pixels(
    img: &RgbImage,
    cols: [u32; 2],
    rows: impl Iterator<Item = u32>,
    cfg: &MarkerConfig,
) -> Vec<(u32, u32, u8)> {
    let w = img.width() as usize;
    let raw = img.as_raw();
    let pre = PreTest::new(cfg);
    let mut out = Vec::new();
    let n = (cols[1] - cols[0]) as usize;
    let mut keep = |x: usize, y: u32, p: &[u8]| {
        let cl = classify([p[0], p[1], p[2]], cfg);
        if cl != 0 {
            out.push((cols[0] + x as u32, y, cl));
        }
    };
    for y in rows {
        let row = (y as usize * w + cols[0] as usize) * 3;
        let px = &raw[row..row + n * 3];
        let whole = px.chunks_exact(24);
        let tail = whole.remainder();
        for (i, eight) in whole.enumerate() {
            let pass = pre.passes(eight.try_into().unwrap_or(&[0; 24]));
            if pass.contains(&true) {
                for (j, p) in eight.chunks_exact(3).enumerate() {
                    if pass[j] {
                        keep(i * 8 + j, y, p);
                    }
                }
            }
        }
        // The last pixels of a row, fewer than eight, padded.
        let mut block = [0u8; 24];
        block[..tail.len()].copy_from_slice(tail);
        let pass = pre.passes(&block);
        for (j, p) in tail.chunks_exact(3).enumerate() {
            if pass[j] {
                keep(n / 8 * 8 + j, y, p);
            }
        }
    }
    out
}

/// Find the marker in `img`, searching `roi = [u0, v0, u1, v1)` (the whole frame when None).
/// Connected blobs of each colour are paired (touching or nearly so, of similar size) and the
/// pair with the most pixels wins. With a camera, the pose is filled in.
pub fn find_marker(
    img: &RgbImage,
    roi: Option<[u32; 4]>,
    camera: Option<&Camera>,
    cfg: &MarkerConfig,
) -> Option<MarkerDetection> {
    let (w, h) = img.dimensions();
    let r = roi.unwrap_or([0, 0, w, h]);
    let r = [r[0].min(w), r[1].min(h), r[2].min(w), r[3].min(h)];
    if r[2] <= r[0] || r[3] <= r[1] {
        return None;
    }
    // Where to start the blobs: the marker's pixels, row by row in bands on the cores (most
    // pixels are dull or of another hue and stop at the pre-test). Over the whole frame, every
    // second row: each blob two rows high or more (a marker's half the robot is followed at,
    // `robot::view::MIN_MARKER_PX`, is far larger) has one.
    let step = if roi.is_some() { 1 } else { 2 };
    let (rw, rh) = ((r[2] - r[0]) as usize, (r[3] - r[1]) as usize);
    let seeds: Vec<(u32, u32, u8)> = crate::par::map_row_bands(rh.div_ceil(step), |rows| {
        let ys = rows.map(|k| r[1] + (k * step) as u32);
        marker_pixels(img, [r[0], r[2]], ys, cfg)
    })
    .concat();
    if seeds.is_empty() {
        return None;
    }
    // Each colour's 8-connected blobs from the seeds, the pixels round them classified as the
    // blobs reach them: per pixel of the region, 0 not yet looked at, else 1 + its class, plus
    // `SEEN` once in a blob.
    const SEEN: u8 = 0x10;
    let raw = img.as_raw();
    let class_at = |i: usize| {
        let (x, y) = (i % rw + r[0] as usize, i / rw + r[1] as usize);
        let o = (y * w as usize + x) * 3;
        1 + classify([raw[o], raw[o + 1], raw[o + 2]], cfg)
    };
    let mut state = vec![0u8; rw * rh];
    let mut blobs: [Vec<Blob>; 2] = [Vec::new(), Vec::new()];
    let mut stack = Vec::new();
    for (sx, sy, c) in seeds {
        let start = (sy - r[1]) as usize * rw + (sx - r[0]) as usize;
        if state[start] & SEEN != 0 {
            continue;
        }
        state[start] = (1 + c) | SEEN;
        stack.push(start);
        let mut b = Blob::default();
        while let Some(i) = stack.pop() {
            let (x, y) = (i % rw, i / rw);
            b.n += 1;
            let (gu, gv) = ((x + r[0] as usize) as u32, (y + r[1] as usize) as u32);
            b.su += f64::from(gu);
            b.sv += f64::from(gv);
            for j in crate::geometry::neighbours8(i, rw, rh) {
                if state[j] == 0 {
                    state[j] = class_at(j);
                }
                if state[j] == 1 + c {
                    state[j] |= SEEN;
                    stack.push(j);
                }
            }
        }
        if b.n >= cfg.min_pixels {
            blobs[usize::from(c - 1)].push(b);
        }
    }
    let mut best: Option<(usize, Blob, Blob, Option<Pose>)> = None;
    for f in &blobs[0] {
        for b in &blobs[1] {
            let (cf, cb) = (f.centroid(), b.centroid());
            let d = ((cf.u - cb.u).powi(2) + (cf.v - cb.v).powi(2)).sqrt();
            // Two halves of one square: centres about one half-size apart, similar areas.
            let size = (f.n.max(b.n) as f64).sqrt();
            let ratio = f.n.min(b.n) as f64 / f.n.max(b.n) as f64;
            if d > 2.5 * size + 2.0 || ratio < cfg.min_half_ratio {
                continue;
            }
            let score = f.n + b.n;
            if best.as_ref().is_some_and(|(s, ..)| score <= *s) {
                continue;
            }
            // With a camera, only where a robot can be: on the marker's plane its halves lie
            // about their separation apart, inside the court and its run-off (a broadcast's
            // score panel or a logo in two colours is neither).
            let pose = match camera {
                Some(cam) => match plausible_pose(cam, cf, cb, cfg) {
                    Some(p) => Some(p),
                    None => continue,
                },
                None => None,
            };
            best = Some((score, *f, *b, pose));
        }
    }
    let (_, f, b, pose) = best?;
    let (front_px, rear_px) = (f.centroid(), b.centroid());
    Some(MarkerDetection {
        front_px,
        rear_px,
        pixels: [f.n, b.n],
        pose,
    })
}

/// How far (metres) beyond the run-off a marker may be placed: a robot at the edge of the play
/// area, and the calibration's error far from the camera.
const PLACE_MARGIN_M: f64 = 2.0;

/// The pose of a pair of halves if a robot could show them so: back-projected onto the marker's
/// plane, their centres 0.35–2.5 times the halves' separation apart (a far marker's halves are
/// blurred strips whose centres shift) and the robot within the play area.
fn plausible_pose(
    cam: &Camera,
    front_px: ImagePoint,
    rear_px: ImagePoint,
    cfg: &MarkerConfig,
) -> Option<Pose> {
    let (f, r) = on_marker_plane(cam, front_px, rear_px, cfg)?;
    let apart_m = (f[0] - r[0]).hypot(f[1] - r[1]);
    let pose = pose_of(f, r);
    let at = crate::court::CourtPoint::new(pose.x_m, pose.y_m);
    ((0.35..=2.5).contains(&(apart_m / cfg.separation_m)) && at.within_runoff(PLACE_MARGIN_M))
        .then_some(pose)
}

/// The two centroids back-projected onto the marker's plane.
fn on_marker_plane(
    cam: &Camera,
    front_px: ImagePoint,
    rear_px: ImagePoint,
    cfg: &MarkerConfig,
) -> Option<([f64; 3], [f64; 3])> {
    Some((
        cam.back_project(front_px, cfg.marker_height_m)?,
        cam.back_project(rear_px, cfg.marker_height_m)?,
    ))
}

/// The robot's pose from its halves' centres on the marker's plane: between them, heading
/// from the rear one to the front one.
fn pose_of(f: [f64; 3], r: [f64; 3]) -> Pose {
    Pose {
        x_m: 0.5 * (f[0] + r[0]),
        y_m: 0.5 * (f[1] + r[1]),
        heading_rad: (f[1] - r[1]).atan2(f[0] - r[0]),
    }
}

/// The robot's pose from the two centroids: both back-projected onto the marker plane.
pub fn pose_from_marker(
    cam: &Camera,
    front_px: ImagePoint,
    rear_px: ImagePoint,
    cfg: &MarkerConfig,
) -> Option<Pose> {
    on_marker_plane(cam, front_px, rear_px, cfg).map(|(f, r)| pose_of(f, r))
}

/// The image rectangle to search next: the predicted pose's marker box, padded by `pad_m` metres
/// (and at least 24 px).
pub fn search_window(cam: &Camera, pose: &Pose, pad_m: f64) -> Option<[u32; 4]> {
    let mut b = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
    for dx in [-pad_m, pad_m] {
        for dy in [-pad_m, pad_m] {
            for z in [0.0, 0.2] {
                let q = cam.project([pose.x_m + dx, pose.y_m + dy, z])?;
                b = [b[0].min(q.u), b[1].min(q.v), b[2].max(q.u), b[3].max(q.v)];
            }
        }
    }
    let (w, h) = (f64::from(cam.width), f64::from(cam.height));
    let grow = |lo: f64, hi: f64| {
        let m = ((24.0 - (hi - lo)) / 2.0).max(0.0);
        (lo - m, hi + m)
    };
    let (u0, u1) = grow(b[0], b[2]);
    let (v0, v1) = grow(b[1], b[3]);
    let clip = |x: f64, m: f64| x.clamp(0.0, m) as u32;
    let r = [
        clip(u0.floor(), w),
        clip(v0.floor(), h),
        clip(u1.ceil() + 1.0, w),
        clip(v1.ceil() + 1.0, h),
    ];
    (r[2] > r[0] && r[3] > r[1]).then_some(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The marker colours classify as front and rear; court colours and shirts do not.
    #[test]
    fn colours() {
        let cfg = MarkerConfig::default();
        assert_eq!(classify(crate::world::MARKER_FRONT_RGB, &cfg), 1);
        assert_eq!(classify(crate::world::MARKER_REAR_RGB, &cfg), 2);
        // As the camera sees them in the sun (from a rendered frame).
        assert_eq!(classify([0xb7, 0x44, 0x97], &cfg), 1);
        assert_eq!(classify([0x1b, 0xa4, 0xba], &cfg), 2);
        for c in [
            [38, 88, 150],
            [46, 112, 78],
            [184, 92, 52],
            [78, 140, 62],
            [238, 240, 240],
            [120, 60, 150],
            [200, 30, 40],
            [90, 160, 210],
            [230, 120, 30],
            [40, 140, 70],
        ] {
            assert_eq!(classify(c, &cfg), 0, "{c:?}");
        }
    }

    /// The integer pre-test turns away no colour that `classify` takes, for every one of the
    /// 2²⁴ colours, with the thresholds of the whole frame and of the window; and it turns away
    /// most of the court's colours, clay, green and blue.
    #[test]
    fn pre_test_keeps_every_marker_colour() {
        for cfg in [MarkerConfig::default(), MarkerConfig::default().in_window()] {
            let pre = PreTest::new(&cfg);
            let (mut kept, mut marker) = (0u64, 0u64);
            for rgb in 0u32..1 << 24 {
                let p = [(rgb >> 16) as u8, (rgb >> 8) as u8, rgb as u8];
                let mut block = [0u8; 24];
                block[..3].copy_from_slice(&p);
                let passes = pre.passes(&block)[0];
                let c = classify(p, &cfg);
                assert!(passes || c == 0, "{p:?} is class {c} but turned away");
                kept += u64::from(passes);
                marker += u64::from(c != 0);
            }
            // Only colours near the marker's hues reach `classify` (and those between the
            // two halves' least saturations): 1.10 times the marker's colours by default.
            assert!(
                kept < marker + marker / 7,
                "{kept} kept for {marker} marker colours"
            );
        }
        let pre = PreTest::new(&MarkerConfig::default());
        for c in [[184, 92, 52], [46, 112, 78], [38, 88, 150], [200, 30, 40]] {
            let mut block = [0u8; 24];
            block[..3].copy_from_slice(&c);
            assert!(!pre.passes(&block)[0], "{c:?}");
        }
    }

    /// A far marker's pale, bluish cyan (as the camera sees a strip a few pixels thick) is a rear
    /// pixel inside the tracking window only.
    #[test]
    fn pale_cyan_only_in_the_window() {
        let (cfg, window) = (MarkerConfig::default(), MarkerConfig::default().in_window());
        for c in [[90, 166, 196], [101, 146, 184], [123, 166, 212]] {
            assert_eq!(classify(c, &cfg), 0, "{c:?}");
            assert_eq!(classify(c, &window), 2, "{c:?}");
        }
        assert_eq!(classify(crate::world::MARKER_FRONT_RGB, &window), 1);
        // The court, the lines and a red shirt stay out.
        for c in [[46, 112, 78], [238, 240, 240], [200, 30, 40], [184, 92, 52]] {
            assert_eq!(classify(c, &window), 0, "{c:?}");
        }
    }

    /// In the window a pale rear half of the front half's size pairs with it; a pale blue court
    /// round the marker, a blob far larger than the front half, does not.
    #[test]
    fn pale_rear_half_pairs_only_at_its_size() {
        let paint = |img: &mut RgbImage, rows: std::ops::Range<u32>, rgb: [u8; 3]| {
            for (x, y) in (14..22).flat_map(|x| rows.clone().map(move |y| (x, y))) {
                img.put_pixel(x, y, image::Rgb(rgb));
            }
        };
        let (front, pale) = (crate::world::MARKER_FRONT_RGB, [101, 146, 184]);
        let mut img = RgbImage::from_pixel(40, 40, image::Rgb([46, 112, 78]));
        paint(&mut img, 20..24, front);
        paint(&mut img, 16..19, pale);
        let (cfg, window) = (MarkerConfig::default(), MarkerConfig::default().in_window());
        assert!(find_marker(&img, None, None, &cfg).is_none());
        let d = find_marker(&img, None, None, &window).expect("paired in the window");
        assert!((d.rear_px.v - 17.0).abs() < 1e-9 && (d.front_px.v - 21.5).abs() < 1e-9);
        // The same marker on a court of that pale blue.
        let mut court = RgbImage::from_pixel(40, 40, image::Rgb(pale));
        paint(&mut court, 20..24, front);
        assert!(find_marker(&court, None, None, &window).is_none());
    }

    /// With a camera, a pair of halves is the robot only where one could stand and at its size:
    /// the marker of a robot on the court is found and placed; the same two colours where they
    /// would put the robot 60 m away, or as halves a metre apart on the marker's plane (a banner
    /// or a score panel), are not a robot, though they are a marker without a camera.
    #[test]
    fn a_marker_only_where_a_robot_can_be() {
        let cam = Camera::new(640, 480, [16.0, 0.0, 4.0], 180.0, 18.0, 900.0);
        let cfg = MarkerConfig::default();
        let z = cfg.marker_height_m;
        let (front, rear) = (
            crate::world::MARKER_FRONT_RGB,
            crate::world::MARKER_REAR_RGB,
        );
        // Two square halves, front and rear, `half_px` pixels across, centred on two pixels.
        let draw = |f: ImagePoint, r: ImagePoint, half_px: i64| {
            let mut img = RgbImage::from_pixel(640, 480, image::Rgb([46, 112, 78]));
            for (c, rgb) in [(f, front), (r, rear)] {
                let (cu, cv) = (c.u.round() as i64, c.v.round() as i64);
                for v in cv - half_px / 2..cv + (half_px + 1) / 2 {
                    for u in cu - half_px / 2..cu + (half_px + 1) / 2 {
                        img.put_pixel(u as u32, v as u32, image::Rgb(rgb));
                    }
                }
            }
            img
        };
        let at = |x: f64, y: f64| cam.project([x, y, z]).expect("in front of the camera");
        let half = cfg.separation_m;
        // A robot at (2, 1) heading towards the net: its halves' centres `half` apart.
        let img = draw(at(2.0 - half / 2.0, 1.0), at(2.0 + half / 2.0, 1.0), 8);
        let d = find_marker(&img, None, Some(&cam), &cfg).expect("the robot");
        let p = d.pose.expect("placed");
        assert!((p.x_m - 2.0).hypot(p.y_m - 1.0) < 0.1, "{p:?}");
        // The same two colours, one above the other, at the pixel of a point 60 m down the court.
        let c = at(-44.0, 1.0);
        let below = ImagePoint {
            u: c.u,
            v: c.v + 4.0,
        };
        let far = draw(c, below, 4);
        assert!(find_marker(&far, None, None, &cfg).is_some());
        assert!(find_marker(&far, None, Some(&cam), &cfg).is_none());
        // Halves a metre apart on the marker's plane, drawn as large as they would look.
        let wide = draw(at(1.5, 1.0), at(2.5, 1.0), 30);
        assert!(find_marker(&wide, None, None, &cfg).is_some());
        assert!(find_marker(&wide, None, Some(&cam), &cfg).is_none());
    }
}
