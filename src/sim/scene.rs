//! Scene descriptions with exact ground truth, and seeded random scenes.

use crate::camera::paper::PaperParams;
use crate::camera::{Camera, Homography, ImagePoint};
use crate::court::{self, Court, CourtPoint};
use crate::world::{Pose, BALL_RADIUS_M, ROBOT_SIZE_M};
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Court surface colours.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Surface {
    /// Blue hard court with green run-off.
    #[default]
    HardBlue,
    /// Green hard court with darker green run-off.
    HardGreen,
    /// Red clay.
    Clay,
    /// Mown grass.
    Grass,
}

impl Surface {
    /// All surfaces.
    pub const ALL: [Surface; 4] = [
        Surface::HardBlue,
        Surface::HardGreen,
        Surface::Clay,
        Surface::Grass,
    ];

    /// Parse a snake_case name (`hard_blue`, `hard_green`, `clay`, `grass`).
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "hard_blue" | "blue" | "hard" => Some(Self::HardBlue),
            "hard_green" | "green" => Some(Self::HardGreen),
            "clay" => Some(Self::Clay),
            "grass" => Some(Self::Grass),
            _ => None,
        }
    }
}

/// Where the camera stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Viewpoint {
    /// Behind the near baseline.
    Behind,
    /// Outside a corner of the near half.
    Corner,
    /// Beside a sideline, near the net.
    Side,
}

impl Viewpoint {
    /// All viewpoints.
    pub const ALL: [Viewpoint; 3] = [Viewpoint::Behind, Viewpoint::Corner, Viewpoint::Side];

    /// Parse `behind`, `corner` or `side`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "behind" => Some(Self::Behind),
            "corner" => Some(Self::Corner),
            "side" => Some(Self::Side),
            _ => None,
        }
    }
}

/// A standing player.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Player {
    /// The ground point between the feet, metres.
    pub feet_m: CourtPoint,
    /// Standing height, metres.
    pub height_m: f64,
    /// Direction the player faces, degrees from +x towards +y.
    pub facing_deg: f64,
    /// Shirt colour, sRGB.
    pub shirt: [u8; 3],
    /// Shorts colour, sRGB.
    pub shorts: [u8; 3],
    /// Skin colour, sRGB.
    pub skin: [u8; 3],
    /// Hair colour, sRGB.
    pub hair: [u8; 3],
}

/// Everything needed to render one image.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// Seed of the texture and sensor noise.
    pub seed: u64,
    /// The camera.
    pub camera: Camera,
    /// Court surface.
    pub surface: Surface,
    /// Line widths.
    pub court: Court,
    /// Where each ball touches the ground.
    pub balls: Vec<CourtPoint>,
    /// Standing players.
    pub players: Vec<Player>,
    /// The robot (a box with a two-colour marker on top, [`crate::world`]), if in the scene.
    pub robot: Option<Pose>,
    /// Whether the net (with posts) is drawn.
    pub net: bool,
    /// Sun azimuth, degrees from +x towards +y.
    pub sun_azimuth_deg: f64,
    /// Sun elevation above the horizon, degrees.
    pub sun_elevation_deg: f64,
    /// Overall exposure multiplier (about 1).
    pub exposure: f64,
    /// Gaussian blur sigma, pixels (0 = none).
    pub blur_sigma_px: f64,
    /// Sensor noise sigma, 0–255 units.
    pub noise_sigma: f64,
    /// JPEG compression quality applied in memory before returning the image (None = none).
    pub jpeg_quality: Option<u8>,
}

/// Knobs for [`Scene::random`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RandomSceneOptions {
    /// Force a surface.
    pub surface: Option<Surface>,
    /// Force a viewpoint.
    pub viewpoint: Option<Viewpoint>,
    /// Force the net and a player on (true) or off (false).
    pub net_and_player: Option<bool>,
    /// Number of balls (default 1).
    pub balls: Option<usize>,
    /// Put the robot in the scene.
    pub robot: Option<bool>,
}

const SHIRTS: [[u8; 3]; 8] = [
    [240, 240, 235],
    [200, 30, 40],
    [30, 50, 120],
    [25, 25, 30],
    [40, 140, 70],
    [230, 120, 30],
    [120, 60, 150],
    [90, 160, 210],
];
const SHORTS: [[u8; 3]; 4] = [[30, 30, 35], [235, 235, 230], [30, 45, 100], [90, 90, 95]];
const SKINS: [[u8; 3]; 5] = [
    [236, 192, 160],
    [214, 160, 120],
    [180, 120, 85],
    [130, 85, 60],
    [90, 60, 42],
];
const HAIR: [[u8; 3]; 4] = [[40, 30, 25], [90, 60, 35], [170, 130, 70], [20, 20, 20]];

fn pick<T: Copy>(rng: &mut ChaCha8Rng, xs: &[T]) -> T {
    xs[rng.random_range(0..xs.len())]
}

/// Place a camera for a viewpoint and aim it so that the near half of the court fills the frame.
pub fn camera_for_viewpoint(
    rng: &mut impl Rng,
    viewpoint: Viewpoint,
    width: u32,
    height: u32,
) -> Camera {
    let side = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
    let z = rng.random_range(1.5..4.0);
    let pos = match viewpoint {
        Viewpoint::Behind => [
            court::HALF_LENGTH_M + rng.random_range(2.5..6.0),
            rng.random_range(-3.0..3.0),
            z,
        ],
        Viewpoint::Corner => [
            court::HALF_LENGTH_M + rng.random_range(1.0..4.5),
            side * (court::HALF_WIDTH_DOUBLES_M + rng.random_range(0.8..3.0)),
            z,
        ],
        Viewpoint::Side => [
            rng.random_range(0.5..4.0),
            side * (court::HALF_WIDTH_DOUBLES_M + rng.random_range(2.0..3.6)),
            z,
        ],
    };
    // Corners of the near half (plus the far side's net posts for side views).
    let pts = [
        CourtPoint::new(0.0, -court::HALF_WIDTH_DOUBLES_M),
        CourtPoint::new(0.0, court::HALF_WIDTH_DOUBLES_M),
        CourtPoint::new(court::HALF_LENGTH_M, -court::HALF_WIDTH_DOUBLES_M),
        CourtPoint::new(court::HALF_LENGTH_M, court::HALF_WIDTH_DOUBLES_M),
    ];
    aim_to_fit(
        pos,
        &pts,
        width,
        height,
        rng.random_range(0.82..0.97),
        rng.random_range(-2.0..2.0),
    )
}

/// A camera at `pos` whose pan and tilt centre the angular extent of `pts` and whose focal length
/// makes them fill `fill` of the frame, then rolled by `roll_deg`.
pub fn aim_to_fit(
    pos: [f64; 3],
    pts: &[CourtPoint],
    width: u32,
    height: u32,
    fill: f64,
    roll_deg: f64,
) -> Camera {
    let az: Vec<f64> = pts
        .iter()
        .map(|p| (p.y - pos[1]).atan2(p.x - pos[0]))
        .collect();
    // Unwrap azimuths around the first one.
    let a0 = az[0];
    let az: Vec<f64> = az
        .iter()
        .map(|a| {
            let mut d = a - a0;
            while d > std::f64::consts::PI {
                d -= std::f64::consts::TAU;
            }
            while d < -std::f64::consts::PI {
                d += std::f64::consts::TAU;
            }
            a0 + d
        })
        .collect();
    let (amin, amax) = az
        .iter()
        .fold((f64::MAX, f64::MIN), |(lo, hi), &a| (lo.min(a), hi.max(a)));
    let pan = 0.5 * (amin + amax);
    let el: Vec<f64> = pts
        .iter()
        .map(|p| pos[2].atan2((p.x - pos[0]).hypot(p.y - pos[1])))
        .collect();
    let (emin, emax) = el
        .iter()
        .fold((f64::MAX, f64::MIN), |(lo, hi), &a| (lo.min(a), hi.max(a)));
    let tilt = 0.5 * (emin + emax);
    let mut cam = Camera::new(
        width,
        height,
        pos,
        pan.to_degrees(),
        tilt.to_degrees(),
        1000.0,
    );
    cam.roll_deg = roll_deg;
    // Fit the focal length: every point within `fill` of the half-frame.
    let r = cam.world_from_camera().transpose();
    let c = cam.centre();
    let mut f = f64::MAX;
    for p in pts {
        let q = r * (nalgebra::Vector3::new(p.x, p.y, 0.0) - c);
        if q.z <= 0.0 {
            continue;
        }
        let (xn, yn) = ((q.x / q.z).abs(), (q.y / q.z).abs());
        if xn > 1e-9 {
            f = f.min(fill * f64::from(width) / 2.0 / xn);
        }
        if yn > 1e-9 {
            f = f.min(fill * f64::from(height) / 2.0 / yn);
        }
    }
    // Keep the horizontal field of view under 110°.
    let f_min = f64::from(width) / 2.0 / (55f64.to_radians().tan());
    cam.focal_px = f.clamp(f_min, 20.0 * f64::from(width));
    cam
}

impl Scene {
    /// A plain scene: this camera, one ball, no player, no net.
    pub fn with_camera(camera: Camera, seed: u64) -> Self {
        Self {
            seed,
            camera,
            surface: Surface::HardBlue,
            court: Court::default(),
            balls: vec![CourtPoint::new(8.0, 1.5)],
            players: Vec::new(),
            robot: None,
            net: false,
            sun_azimuth_deg: 40.0,
            sun_elevation_deg: 45.0,
            exposure: 1.0,
            blur_sigma_px: 0.6,
            noise_sigma: 2.0,
            jpeg_quality: None,
        }
    }

    /// Rebuild a scene from its truth file: camera, surface, net, balls, players (standing, in
    /// default colours) and robot; lighting and sensor settings are the defaults.
    pub fn from_truth(t: &Truth) -> Self {
        let mut s = Self::with_camera(t.camera, t.seed);
        s.surface = t.surface;
        s.net = t.net;
        s.balls = t
            .balls
            .iter()
            .map(|b| CourtPoint::new(b.court_m[0], b.court_m[1]))
            .collect();
        s.players = t
            .players
            .iter()
            .map(|p| Player {
                feet_m: CourtPoint::new(p.feet_court_m[0], p.feet_court_m[1]),
                height_m: p.height_m,
                facing_deg: 180.0,
                shirt: SHIRTS[1],
                shorts: SHORTS[0],
                skin: SKINS[1],
                hair: HAIR[0],
            })
            .collect();
        s.robot = t.robot.as_ref().map(|r| {
            Pose::at(
                CourtPoint::new(r.position_m[0], r.position_m[1]),
                r.heading_deg.to_radians(),
            )
        });
        s
    }

    /// A seeded random scene: viewpoint, camera height 1.5–4 m, surface, sun, ball(s), and — in
    /// about half of the scenes — the net and a player.
    pub fn random(seed: u64, width: u32, height: u32, opts: RandomSceneOptions) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let viewpoint = opts
            .viewpoint
            .unwrap_or_else(|| pick(&mut rng, &Viewpoint::ALL));
        let surface = opts
            .surface
            .unwrap_or_else(|| pick(&mut rng, &Surface::ALL));
        let camera = camera_for_viewpoint(&mut rng, viewpoint, width, height);
        let net_and_player = opts.net_and_player.unwrap_or_else(|| rng.random_bool(0.5));
        let mut scene = Self::with_camera(camera, seed);
        scene.surface = surface;
        scene.court.baseline_width_m = pick(&mut rng, &[0.05, 0.08, 0.10]);
        scene.net = net_and_player;
        scene.sun_azimuth_deg = rng.random_range(-180.0..180.0);
        scene.sun_elevation_deg = rng.random_range(25.0..65.0);
        scene.exposure = rng.random_range(0.95..1.05);
        scene.blur_sigma_px = rng.random_range(0.4..0.8);
        scene.noise_sigma = rng.random_range(1.0..3.0);
        scene.jpeg_quality = Some(rng.random_range(85..96));
        scene.players.clear();
        if net_and_player {
            if let Some(p) = scene.random_player(&mut rng) {
                scene.players.push(p);
            }
        }
        scene.balls.clear();
        for _ in 0..opts.balls.unwrap_or(1) {
            if let Some(b) = scene.random_ground_point(&mut rng, 0.04, 1.0) {
                scene.balls.push(b);
            }
        }
        if opts.robot.unwrap_or(false) {
            if let Some(p) = scene.random_ground_point(&mut rng, 0.08, 1.5) {
                let heading_deg: f64 = rng.random_range(-180.0..180.0);
                scene.robot = Some(Pose::at(p, heading_deg.to_radians()));
            }
        }
        scene
    }

    /// A random court point in the near half that projects inside the frame with a margin and
    /// keeps `clear_m` from every player.
    fn random_ground_point(
        &self,
        rng: &mut ChaCha8Rng,
        margin_frac: f64,
        clear_m: f64,
    ) -> Option<CourtPoint> {
        let cam = &self.camera;
        let (w, h) = (f64::from(cam.width), f64::from(cam.height));
        for _ in 0..200 {
            let p = CourtPoint::new(
                rng.random_range(0.8..court::HALF_LENGTH_M - 0.3),
                rng.random_range(
                    -court::HALF_WIDTH_DOUBLES_M + 0.3..court::HALF_WIDTH_DOUBLES_M - 0.3,
                ),
            );
            let Some(px) = cam.project_ground(p) else {
                continue;
            };
            let inside = px.u > margin_frac * w
                && px.u < (1.0 - margin_frac) * w
                && px.v > margin_frac * h
                && px.v < (1.0 - margin_frac) * h;
            let clear = self
                .players
                .iter()
                .all(|pl| pl.feet_m.distance(p) > clear_m)
                && self.balls.iter().all(|b| b.distance(p) > 0.5);
            if inside && clear {
                return Some(p);
            }
        }
        None
    }

    fn random_player(&self, rng: &mut ChaCha8Rng) -> Option<Player> {
        let cam = &self.camera;
        let (w, h) = (f64::from(cam.width), f64::from(cam.height));
        let height_m = rng.random_range(1.6..1.9);
        for _ in 0..200 {
            let feet = CourtPoint::new(
                rng.random_range(1.5..court::HALF_LENGTH_M + 1.0),
                rng.random_range(-court::HALF_WIDTH_DOUBLES_M..court::HALF_WIDTH_DOUBLES_M),
            );
            let (Some(pf), Some(ph)) = (
                cam.project_ground(feet),
                cam.project([feet.x, feet.y, height_m]),
            ) else {
                continue;
            };
            let ok = |p: ImagePoint| {
                p.u > 0.05 * w && p.u < 0.95 * w && p.v > 0.02 * h && p.v < 0.98 * h
            };
            if ok(pf)
                && ok(ph)
                && cam
                    .centre()
                    .xy()
                    .metric_distance(&nalgebra::Vector2::new(feet.x, feet.y))
                    > 3.0
            {
                return Some(Player {
                    feet_m: feet,
                    height_m,
                    facing_deg: rng.random_range(-180.0..180.0),
                    shirt: pick(rng, &SHIRTS),
                    shorts: pick(rng, &SHORTS),
                    skin: pick(rng, &SKINS),
                    hair: pick(rng, &HAIR),
                });
            }
        }
        None
    }

    /// The exact ground truth of this scene.
    pub fn truth(&self) -> Truth {
        let cam = &self.camera;
        let keypoints = Court::keypoints()
            .iter()
            .filter_map(|k| {
                let px = cam.project_ground(k.court_m)?;
                cam.contains(px).then(|| TruthKeypoint {
                    name: k.name.to_string(),
                    court_m: [k.court_m.x, k.court_m.y],
                    pixel: [px.u, px.v],
                })
            })
            .collect();
        let balls = self
            .balls
            .iter()
            .filter_map(|b| {
                let c = cam.project([b.x, b.y, BALL_RADIUS_M])?;
                let d = (cam.centre() - nalgebra::Vector3::new(b.x, b.y, BALL_RADIUS_M)).norm();
                Some(TruthBall {
                    court_m: [b.x, b.y],
                    pixel: [c.u, c.v],
                    radius_px: cam.focal_px * BALL_RADIUS_M / d,
                })
            })
            .collect();
        let players = self
            .players
            .iter()
            .filter_map(|p| {
                let feet = cam.project_ground(p.feet_m)?;
                let bbox = player_bbox_px(cam, p)?;
                Some(TruthPlayer {
                    feet_court_m: [p.feet_m.x, p.feet_m.y],
                    feet_px: [feet.u, feet.v],
                    height_m: p.height_m,
                    bbox_px: bbox,
                })
            })
            .collect();
        let robot = self.robot.and_then(|r| {
            let px = cam.project([r.x_m, r.y_m, ROBOT_SIZE_M[2]])?;
            Some(TruthRobot {
                position_m: [r.x_m, r.y_m],
                heading_deg: r.heading_rad.to_degrees(),
                marker_px: [px.u, px.v],
            })
        });
        Truth {
            width: cam.width,
            height: cam.height,
            seed: self.seed,
            surface: self.surface,
            net: self.net,
            camera: *cam,
            paper: PaperParams::from_camera(cam),
            image_from_court: cam.image_from_court(),
            keypoints,
            balls,
            players,
            robot,
        }
    }
}

/// The pixel bounding box `[x, y, w, h]` of a standing player (projected body extent).
pub fn player_bbox_px(cam: &Camera, p: &Player) -> Option<[f64; 4]> {
    let r = 0.28 * p.height_m / 1.8;
    let mut lo = [f64::MAX; 2];
    let mut hi = [f64::MIN; 2];
    for k in 0..16 {
        let a = f64::from(k) * std::f64::consts::TAU / 16.0;
        for z in [0.0, p.height_m] {
            let q = cam.project([p.feet_m.x + r * a.cos(), p.feet_m.y + r * a.sin(), z])?;
            lo = [lo[0].min(q.u), lo[1].min(q.v)];
            hi = [hi[0].max(q.u), hi[1].max(q.v)];
        }
    }
    Some([lo[0], lo[1], hi[0] - lo[0], hi[1] - lo[1]])
}

/// Ground truth written beside a rendered image.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Scene seed.
    pub seed: u64,
    /// Court surface.
    pub surface: Surface,
    /// Whether the net is drawn.
    pub net: bool,
    /// The general camera.
    pub camera: Camera,
    /// The paper's parameters of the camera (None when rolled).
    pub paper: Option<PaperParams>,
    /// Ground-plane homography, `[u, v, 1] ∝ H [x, y, 1]` (ignores distortion).
    pub image_from_court: Homography,
    /// Every keypoint that projects inside the frame.
    pub keypoints: Vec<TruthKeypoint>,
    /// Balls.
    pub balls: Vec<TruthBall>,
    /// Players.
    pub players: Vec<TruthPlayer>,
    /// The robot.
    pub robot: Option<TruthRobot>,
}

/// A keypoint and where it is in the image.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthKeypoint {
    /// Name from [`Court::keypoints`].
    pub name: String,
    /// Court position, metres.
    pub court_m: [f64; 2],
    /// Pixel position.
    pub pixel: [f64; 2],
}

/// A ball's truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthBall {
    /// Where it touches the ground, metres.
    pub court_m: [f64; 2],
    /// Projection of its centre, pixels.
    pub pixel: [f64; 2],
    /// Apparent radius, pixels.
    pub radius_px: f64,
}

/// A player's truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthPlayer {
    /// Ground point between the feet, metres.
    pub feet_court_m: [f64; 2],
    /// Its pixel.
    pub feet_px: [f64; 2],
    /// Standing height, metres.
    pub height_m: f64,
    /// Bounding box `[x, y, w, h]`, pixels.
    pub bbox_px: [f64; 4],
}

/// The robot's truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthRobot {
    /// Centre of the footprint, metres.
    pub position_m: [f64; 2],
    /// Heading, degrees from +x towards +y.
    pub heading_deg: f64,
    /// Pixel of the centre of the top marker.
    pub marker_px: [f64; 2],
}
