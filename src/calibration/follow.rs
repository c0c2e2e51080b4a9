//! Following a calibrated camera that turns or zooms: broadcast and phone cameras are seldom
//! quite still. Each frame the court model is checked against the image where the camera says
//! its lines are (a few hundred pixel probes); when too few of them are on a line any more, the
//! camera's seven parameters are fitted again to the frame's line centre points, starting from
//! the last camera (no search: the court was identified on the first frame and the camera only
//! moved a little since). The lens stays as calibrated.

use super::*;

/// Model samples step along the lines, metres.
const SAMPLE_STEP_M: f64 = 0.25;

/// A probe is on a line when the whitest pixel across it is this much (0–255, the darkest
/// channel) whiter than the surface on both sides.
const ON_LINE_CONTRAST: i32 = 25;

/// Fewest probes in the image for a support to be judged.
const MIN_PROBES: usize = 40;

/// The camera is re-fitted when the support falls below this share of the first frame's.
const REFIT_BELOW: f64 = 0.8;

/// A re-fit is kept when its RMS distance of the points to their lines is at most this, pixels…
const MAX_REFIT_RMS_PX: f64 = 3.0;

/// …it rests on at least this many points on each of two lines of each direction…
const MIN_LINE_POINTS: usize = 20;

/// …and the support it gives is at least this share of the first frame's.
const KEEP_ABOVE: f64 = 0.7;

/// After a failed re-fit the next is tried this many frames later, doubling up to the last.
const RETRY_FRAMES: [u32; 5] = [1, 2, 4, 8, 15];

/// The share of the court model's probes in view of `cam` that lie on a painted line in `img`
/// (None when fewer than `MIN_PROBES` are in view): about 0.9 for a camera that fits the
/// frame (players and the net hide some), a few tenths once it is off by a line's width.
pub fn line_support(img: &RgbImage, cam: &Camera, court: &Court) -> Option<f64> {
    let (w, h) = (f64::from(img.width()), f64::from(img.height()));
    let white = |u: f64, v: f64| -> Option<i32> {
        let (x, y) = (u.round(), v.round());
        if x < 0.0 || y < 0.0 || x > w - 1.0 || y > h - 1.0 {
            return None;
        }
        let p = img.get_pixel(x as u32, y as u32).0;
        Some(i32::from(p[0].min(p[1]).min(p[2])))
    };
    let (mut seen, mut on) = (0usize, 0usize);
    for (id, p) in model_samples(court, SAMPLE_STEP_M) {
        let half_w = court.line_width_m / 2.0;
        let (along, across) = if id.along_x() {
            (
                CourtPoint::new(p.x + 0.1, p.y),
                CourtPoint::new(p.x, p.y + half_w),
            )
        } else {
            (
                CourtPoint::new(p.x, p.y + 0.1),
                CourtPoint::new(p.x + half_w, p.y),
            )
        };
        let (Some(q), Some(qa), Some(qc)) = (
            cam.project_ground(p),
            cam.project_ground(along),
            cam.project_ground(across),
        ) else {
            continue;
        };
        let (du, dv) = (qa.u - q.u, qa.v - q.v);
        let len = du.hypot(dv);
        if len < 1e-9 {
            continue;
        }
        let n = [-dv / len, du / len];
        // Half the line's width across its image, pixels: a line under a pixel wide is not seen.
        let half_px = ((qc.u - q.u) * n[0] + (qc.v - q.v) * n[1]).abs();
        if half_px < 0.5 {
            continue;
        }
        let at = |t: f64| white(q.u + t * n[0], q.v + t * n[1]);
        let side = half_px + 3.0;
        let (Some(a), Some(b)) = (at(-side), at(side)) else {
            continue;
        };
        let reach = half_px.max(1.0).ceil() as i32;
        let Some(mid) = (-reach..=reach).filter_map(|t| at(f64::from(t))).max() else {
            continue;
        };
        seen += 1;
        if mid >= a.max(b) + ON_LINE_CONTRAST {
            on += 1;
        }
    }
    (seen >= MIN_PROBES).then(|| on as f64 / seen as f64)
}

/// The camera `prev` fitted again to the line centre points of `img` (its lens kept): None when
/// the fit does not rest on two lines of each direction or leaves the points far from them.
pub fn refit_camera(
    img: &RgbImage,
    prev: &Camera,
    court: &Court,
    opts: &CalibrationOptions,
) -> Option<Camera> {
    let mask = white_line_mask(img, &opts.mask);
    let lens = Lens::centred(mask.width, mask.height);
    let kappa = kappa_of_k1(prev.k1, prev.focal_px, lens);
    let straight: Vec<[f64; 2]> = thinned(&line_centre_points(&mask, &opts.lines))
        .into_iter()
        .filter_map(|p| lens.try_undistort(kappa, p))
        .collect();
    let mut cam = *prev;
    cam.k1 = 0.0;
    let hm = cam.image_from_court().matrix();
    let pts = off_net_tape(&straight, &hm, court, mask.width, mask.height, 8.0);
    let mut fit = None;
    for tol in [24.0, 12.0, 6.0, 3.0, 2.0] {
        if let Some((c, rms, assigned)) = refine_camera(&cam, &pts, court, tol) {
            cam = c;
            fit = Some((rms, assigned));
        }
    }
    let (rms, assigned) = fit?;
    let per_direction = lines_per_direction(&all_model_lines(court), &assigned, MIN_LINE_POINTS);
    if rms > MAX_REFIT_RMS_PX || per_direction.iter().any(|&n| n < 2) {
        return None;
    }
    cam.k1 = k1_of_kappa(kappa, cam.focal_px, lens);
    Some(cam)
}

/// What [`CameraFollower::update`] found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Follow {
    /// The camera still fits the frame.
    Still,
    /// The camera moved: this is where it looks now.
    Moved(Camera),
    /// The camera no longer fits the frame and no re-fit explains it (a cut, a close-up, the
    /// court covered): the last camera is kept.
    Lost,
}

/// Keeps a calibrated camera fitted to the frames as it turns and zooms.
#[derive(Debug, Clone)]
pub struct CameraFollower {
    camera: Camera,
    court: Court,
    opts: CalibrationOptions,
    /// The line support on the frame the camera was calibrated on.
    reference: f64,
    /// Frames to wait before the next re-fit after failed ones, and how many failed in a row.
    wait: u32,
    failures: usize,
}

impl CameraFollower {
    /// A follower of `camera`, calibrated on `img` with `court` (its measured baseline width);
    /// None when too little of the court is in view to judge the camera by its lines.
    pub fn new(
        img: &RgbImage,
        camera: Camera,
        court: Court,
        opts: CalibrationOptions,
    ) -> Option<Self> {
        let reference = line_support(img, &camera, &court)?;
        Some(Self {
            camera,
            court,
            opts,
            reference,
            wait: 0,
            failures: 0,
        })
    }

    /// The camera as it looks now.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The line support on the calibrated frame.
    pub fn reference_support(&self) -> f64 {
        self.reference
    }

    /// Check the camera against the next frame and fit it again if it moved.
    pub fn update(&mut self, img: &RgbImage) -> Follow {
        let support = line_support(img, &self.camera, &self.court).unwrap_or(0.0);
        if support >= REFIT_BELOW * self.reference {
            self.failures = 0;
            self.wait = 0;
            return Follow::Still;
        }
        if self.wait > 0 {
            self.wait -= 1;
            return Follow::Lost;
        }
        let refit = refit_camera(img, &self.camera, &self.court, &self.opts).filter(|c| {
            line_support(img, c, &self.court).is_some_and(|s| s >= KEEP_ABOVE * self.reference)
        });
        match refit {
            Some(c) => {
                self.camera = c;
                self.failures = 0;
                Follow::Moved(c)
            }
            None => {
                self.wait = RETRY_FRAMES[self.failures.min(RETRY_FRAMES.len() - 1)];
                self.failures += 1;
                Follow::Lost
            }
        }
    }
}
