//! Shading one ray: the ground and its painted lines, the net, the surroundings and the
//! objects, with their shadows.

use super::*;

pub(super) struct Ctx<'a> {
    pub(super) scene: &'a Scene,
    pub(super) world_from_cam: Matrix3<f64>,
    pub(super) centre: V3,
    pub(super) court_from_image: Matrix3<f64>,
    pub(super) lines: Vec<CourtLine>,
    pub(super) bodies: Vec<Body>,
    pub(super) sun: V3,
    pub(super) wall: [f64; 2],
    pub(super) court_rgb: V3,
    pub(super) runoff_rgb: V3,
    pub(super) line_rgb: V3,
}

impl<'a> Ctx<'a> {
    pub(super) fn new(scene: &'a Scene) -> Self {
        let cam = &scene.camera;
        let (sa, ca) = scene.sun_azimuth_deg.to_radians().sin_cos();
        let (se, ce) = scene.sun_elevation_deg.to_radians().sin_cos();
        let (court_rgb, runoff_rgb, line_rgb) = match scene.surface {
            Surface::HardBlue => ([38, 88, 150], [46, 112, 78], [238, 240, 240]),
            Surface::HardGreen => ([62, 122, 84], [44, 86, 66], [240, 240, 236]),
            Surface::Clay => ([184, 92, 52], [176, 88, 50], [236, 232, 222]),
            Surface::Grass => ([78, 140, 62], [70, 128, 56], [242, 244, 238]),
        };
        let inv = cam
            .image_from_court()
            .matrix()
            .try_inverse()
            .unwrap_or_else(Matrix3::identity);
        Self {
            scene,
            world_from_cam: cam.world_from_camera(),
            centre: cam.centre(),
            court_from_image: inv,
            lines: scene.court.lines(),
            bodies: scene.players.iter().map(body).collect(),
            sun: V3::new(ce * ca, ce * sa, se),
            wall: [
                (court::HALF_LENGTH_M + 6.5).max(cam.position_m[0].abs() + 1.5),
                (court::HALF_WIDTH_DOUBLES_M + 4.0).max(cam.position_m[1].abs() + 1.5),
            ],
            court_rgb: lin(court_rgb),
            runoff_rgb: lin(runoff_rgb),
            line_rgb: lin(line_rgb),
        }
    }

    /// Image boxes `[u0, v0, u1, v1]` of everything that is super-sampled, with the number of
    /// samples per pixel side.
    pub(super) fn object_boxes(&self) -> Vec<([f64; 4], u32)> {
        let cam = &self.scene.camera;
        let mut out = Vec::new();
        let mut add = |pts: &[[f64; 3]], n: u32| {
            let mut b = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
            for p in pts {
                if let Some(q) = cam.project(*p) {
                    b = [b[0].min(q.u), b[1].min(q.v), b[2].max(q.u), b[3].max(q.v)];
                } else {
                    return;
                }
            }
            out.push(([b[0] - 2.0, b[1] - 2.0, b[2] + 2.0, b[3] + 2.0], n));
        };
        let cube = |c: [f64; 3], r: f64, zr: f64| -> Vec<[f64; 3]> {
            let mut v = Vec::new();
            for dx in [-r, r] {
                for dy in [-r, r] {
                    for dz in [-zr, zr] {
                        v.push([c[0] + dx, c[1] + dy, (c[2] + dz).max(0.0)]);
                    }
                }
            }
            v
        };
        for b in &self.scene.balls {
            add(
                &cube(
                    [b.x, b.y, BALL_RADIUS_M],
                    BALL_RADIUS_M * 1.5,
                    BALL_RADIUS_M * 1.5,
                ),
                3,
            );
        }
        for b in &self.bodies {
            add(
                &cube(
                    [
                        b.player.feet_m.x,
                        b.player.feet_m.y,
                        b.player.height_m / 2.0,
                    ],
                    0.4,
                    b.player.height_m / 2.0 + 0.05,
                ),
                2,
            );
        }
        if let Some(r) = &self.scene.robot {
            add(&cube([r.x_m, r.y_m, ROBOT_SIZE_M[2] / 2.0], 0.2, 0.1), 1);
        }
        if self.scene.net {
            // The net band in slices along y, so a wide net does not super-sample the sky.
            let n = 12;
            for i in 0..n {
                let y0 = -court::NET_POST_Y_M - 0.1
                    + 2.0 * (court::NET_POST_Y_M + 0.1) * f64::from(i) / f64::from(n);
                let y1 = y0 + 2.0 * (court::NET_POST_Y_M + 0.1) / f64::from(n);
                let mut pts = Vec::new();
                for y in [y0, y1] {
                    for z in [0.0, court::NET_HEIGHT_POST_M + 0.02] {
                        pts.push([0.0, y, z]);
                    }
                }
                add(&pts, 2);
            }
        }
        out
    }

    /// The colour (linear RGB) seen through pixel position `(u, v)`; `scale` is the size of the
    /// sample footprint in pixels (1 for a whole pixel).
    pub(super) fn trace(&self, u: f64, v: f64, scale: f64) -> V3 {
        let cam = &self.scene.camera;
        let xd = (u - cam.principal_px[0]) / cam.focal_px;
        let yd = (v - cam.principal_px[1]) / cam.focal_px;
        let (xn, yn) = cam.undistort(xd, yd);
        let d = (self.world_from_cam * V3::new(xn, yn, 1.0)).normalize();
        let o = self.centre;
        let hit = self.first_hit(&o, &d);
        match hit {
            Hit::Ground(g) => {
                // Undistorted pixel coordinates for the footprint derivative.
                let uu = cam.principal_px[0] + cam.focal_px * xn;
                let vu = cam.principal_px[1] + cam.focal_px * yn;
                let base = self.ground_colour(g, uu, vu, scale);
                base * self.shadow(&V3::new(g.x, g.y, 0.0))
            }
            Hit::Surround(c) | Hit::Colour(c) => c,
        }
    }

    pub(super) fn first_hit(&self, o: &V3, d: &V3) -> Hit {
        let mut best_t;
        let mut best: Option<Hit>;
        // Ground.
        let t_ground = if d.z < -1e-12 { -o.z / d.z } else { f64::MAX };
        // Enclosure walls.
        let mut t_wall = f64::MAX;
        for k in 0..2 {
            if d[k].abs() > 1e-12 {
                let lim = if d[k] > 0.0 {
                    self.wall[k]
                } else {
                    -self.wall[k]
                };
                t_wall = t_wall.min((lim - o[k]) / d[k]);
            }
        }
        if t_ground < t_wall {
            best_t = t_ground;
            let g = o + d * t_ground;
            best = Some(Hit::Ground(CourtPoint::new(g.x, g.y)));
        } else {
            best_t = t_wall;
            let p = o + d * t_wall;
            best = Some(Hit::Surround(self.surround_colour(&p, d)));
        }
        // Balls.
        for b in &self.scene.balls {
            let c = V3::new(b.x, b.y, BALL_RADIUS_M);
            if let Some((t, n)) = hit_sphere(o, d, &c, BALL_RADIUS_M) {
                if t < best_t {
                    best_t = t;
                    let p = o + d * t;
                    let fuzz = 1.0
                        + 0.05
                            * value_noise(self.scene.seed, p.x * 900.0, p.y * 900.0 + p.z * 700.0);
                    let col = lin([214, 255, 28]) * fuzz;
                    best = Some(Hit::Colour(self.shade(col, &n, &p)));
                }
            }
        }
        // Players.
        for body in &self.bodies {
            if hit_sphere(o, d, &body.centre, body.radius).is_none()
                && (o - body.centre).norm() > body.radius
            {
                continue;
            }
            for c in &body.caps {
                if let Some((t, n)) = hit_capsule(o, d, c) {
                    if t < best_t {
                        best_t = t;
                        let p = o + d * t;
                        let col = self.body_colour(&body.player, c.part, &p, &n);
                        best = Some(Hit::Colour(self.shade(col, &n, &p)));
                    }
                }
            }
        }
        self.robot_hit(o, d, &mut best_t, &mut best);
        self.net_hit(o, d, &mut best_t, &mut best);
        best.unwrap_or(Hit::Colour(V3::zeros()))
    }

    /// The robot (a box with its marker on top), if it is nearer than `best_t`.
    fn robot_hit(&self, o: &V3, d: &V3, best_t: &mut f64, best: &mut Option<Hit>) {
        if let Some(r) = self
            .scene
            .robot
            .as_ref()
            .filter(|r| hit_sphere(o, d, &V3::new(r.x_m, r.y_m, 0.07), 0.2).is_some())
        {
            if let Some((t, n, local)) = hit_robot(o, d, r) {
                if t < *best_t {
                    *best_t = t;
                    let p = o + d * t;
                    let col = if n.z > 0.5 {
                        let edge = ROBOT_SIZE_M[0] / 2.0 - 0.015;
                        if local.x.abs() > edge || local.y.abs() > ROBOT_SIZE_M[1] / 2.0 - 0.015 {
                            lin([60, 60, 64])
                        } else if local.x > 0.0 {
                            lin(MARKER_FRONT_RGB)
                        } else {
                            lin(MARKER_REAR_RGB)
                        }
                    } else {
                        lin([70, 70, 76])
                    };
                    *best = Some(Hit::Colour(self.shade(col, &n, &p)));
                }
            }
        }
    }

    /// The net (white tape and strap, see-through dark mesh) and its posts, if nearer than
    /// `best_t`.
    fn net_hit(&self, o: &V3, d: &V3, best_t: &mut f64, best: &mut Option<Hit>) {
        if self.scene.net {
            for post_y in [-court::NET_POST_Y_M, court::NET_POST_Y_M] {
                let cap = Capsule {
                    a: V3::new(0.0, post_y, 0.0),
                    b: V3::new(0.0, post_y, court::NET_HEIGHT_POST_M + 0.03),
                    r: 0.04,
                    part: Part::Leg,
                };
                if let Some((t, n)) = hit_capsule(o, d, &cap) {
                    if t < *best_t {
                        *best_t = t;
                        let p = o + d * t;
                        *best = Some(Hit::Colour(self.shade(lin([40, 70, 55]), &n, &p)));
                    }
                }
            }
            if d.x.abs() > 1e-12 {
                let t = -o.x / d.x;
                if t > 1e-6 && t < *best_t {
                    let p = o + d * t;
                    if let Some(top) = Court::net_height_m(p.y) {
                        if p.z >= 0.0 && p.z <= top {
                            let tape = p.z > top - 0.06;
                            let strap = p.y.abs() < 0.025;
                            let white = self.shade(
                                lin([235, 235, 232]),
                                &V3::new(-d.x.signum(), 0.0, 0.2).normalize(),
                                &p,
                            );
                            if tape || strap {
                                *best = Some(Hit::Colour(white));
                            } else {
                                // Mesh: dark and partly see-through.
                                let behind = match best.take() {
                                    Some(Hit::Ground(g)) => self.ground_colour_far(g),
                                    Some(Hit::Surround(c) | Hit::Colour(c)) => c,
                                    None => V3::zeros(),
                                };
                                let mesh = lin([18, 20, 22]);
                                *best = Some(Hit::Colour(behind * 0.45 + mesh * 0.55));
                            }
                        }
                    }
                }
            }
        }
    }

    pub(super) fn body_colour(&self, p: &Player, part: Part, pt: &V3, n: &V3) -> V3 {
        let z = pt.z / p.height_m;
        let c = match part {
            Part::Shoe => [235, 235, 235],
            Part::Leg => {
                if z > 0.36 {
                    p.shorts
                } else if z < 0.12 {
                    [240, 240, 240]
                } else {
                    p.skin
                }
            }
            Part::Torso => p.shirt,
            Part::Arm => {
                if z > 0.70 && z < 0.85 {
                    p.shirt
                } else {
                    p.skin
                }
            }
            Part::Head => {
                if n.z > 0.25 {
                    p.hair
                } else {
                    p.skin
                }
            }
        };
        lin(c)
    }

    /// Lambert plus sky light, with cast shadows.
    pub(super) fn shade(&self, albedo: V3, n: &V3, p: &V3) -> V3 {
        let direct = n.dot(&self.sun).max(0.0) * self.shadow(p);
        albedo * (0.38 + 0.85 * direct)
    }

    /// 1 in the sun, darker in the shadow of a player, the robot or a ball.
    pub(super) fn shadow(&self, p: &V3) -> f64 {
        let o = p + self.sun * 1e-4;
        for body in &self.bodies {
            // Quick reject: distance from the body's axis line along the sun ray.
            let oc = body.centre - o;
            let along = oc.dot(&self.sun);
            if along < -body.radius || (oc - self.sun * along).norm() > body.radius {
                continue;
            }
            for c in &body.caps {
                if hit_capsule(&o, &self.sun, c).is_some() {
                    return 0.42;
                }
            }
        }
        // Balls and robot cast shadows only within a metre of themselves.
        for b in &self.scene.balls {
            if (p.x - b.x).abs() < 1.0
                && (p.y - b.y).abs() < 1.0
                && hit_sphere(
                    &o,
                    &self.sun,
                    &V3::new(b.x, b.y, BALL_RADIUS_M),
                    BALL_RADIUS_M,
                )
                .is_some()
            {
                return 0.42;
            }
        }
        if let Some(r) = &self.scene.robot {
            if (p.x - r.x_m).abs() < 1.0
                && (p.y - r.y_m).abs() < 1.0
                && hit_robot(&o, &self.sun, r).is_some()
            {
                return 0.42;
            }
        }
        1.0
    }

    pub(super) fn surround_colour(&self, p: &V3, d: &V3) -> V3 {
        let seed = self.scene.seed;
        let az = p.y.atan2(p.x);
        let tree_top = 6.0
            + 2.5 * value_noise(seed ^ 7, az * 6.0, 0.0)
            + 0.3 * value_noise(seed ^ 9, az * 25.0, 0.0);
        if p.z < 3.2 {
            let along = if p.x.abs() > p.y.abs() { p.y } else { p.x };
            let n = 0.08 * value_noise(seed ^ 3, along * 2.0, p.z * 2.0)
                + 0.05 * value_noise(seed ^ 4, along * 15.0, p.z * 15.0);
            let post = ((along / 3.0).fract().abs() < 0.02) as u8 as f64;
            lin([26, 66, 46]) * (1.0 + n) * (1.0 - 0.4 * post)
        } else if p.z < tree_top {
            let n = 0.25 * value_noise(seed ^ 5, az * 80.0, p.z * 3.0);
            lin([38, 70, 34]) * (1.0 + n)
        } else {
            let el = d.z.max(0.0);
            lin([205, 222, 240]) * (1.0 - el) + lin([105, 155, 220]) * el
        }
    }

    pub(super) fn surface_colour(&self, g: CourtPoint) -> V3 {
        let inside = g.x.abs() <= court::HALF_LENGTH_M && g.y.abs() <= court::HALF_WIDTH_DOUBLES_M;
        let mut c = if inside {
            self.court_rgb
        } else {
            self.runoff_rgb
        };
        let seed = self.scene.seed;
        let n = 0.05 * value_noise(seed, g.x * 0.4, g.y * 0.4)
            + 0.03 * value_noise(seed ^ 1, g.x * 3.0, g.y * 3.0)
            + 0.02 * value_noise(seed ^ 2, g.x * 25.0, g.y * 25.0);
        if self.scene.surface == Surface::Grass {
            let stripe = ((g.x / 1.6).floor() as i64).rem_euclid(2) as f64;
            c *= 0.93 + 0.1 * stripe;
        }
        c * (1.0 + n)
    }

    pub(super) fn ground_colour_far(&self, g: CourtPoint) -> V3 {
        let mut c = self.surface_colour(g);
        if self.scene.court.on_line(g) {
            c = self.line_rgb;
        }
        c * self.shadow(&V3::new(g.x, g.y, 0.0))
    }

    /// Ground colour with analytically anti-aliased lines; `(u, v)` are undistorted pixel
    /// coordinates of the sample, `scale` its footprint in pixels.
    pub(super) fn ground_colour(&self, g: CourtPoint, u: f64, v: f64, scale: f64) -> V3 {
        let m = &self.court_from_image;
        let p = m * V3::new(u, v, 1.0);
        let p2 = p.z * p.z;
        let dxdu = (m[(0, 0)] * p.z - p.x * m[(2, 0)]) / p2;
        let dxdv = (m[(0, 1)] * p.z - p.x * m[(2, 1)]) / p2;
        let dydu = (m[(1, 0)] * p.z - p.y * m[(2, 0)]) / p2;
        let dydv = (m[(1, 1)] * p.z - p.y * m[(2, 1)]) / p2;
        let gx = dxdu.hypot(dxdv) * scale;
        let gy = dydu.hypot(dydv) * scale;
        let mut cover_none = 1.0;
        for l in &self.lines {
            if g.x < l.min.x - gx || g.x > l.max.x + gx || g.y < l.min.y - gy || g.y > l.max.y + gy
            {
                continue;
            }
            let cx = overlap((l.min.x - g.x) / gx, (l.max.x - g.x) / gx);
            let cy = overlap((l.min.y - g.y) / gy, (l.max.y - g.y) / gy);
            cover_none *= 1.0 - (cx * cy).clamp(0.0, 1.0);
        }
        let cover = 1.0 - cover_none;
        let base = self.surface_colour(g);
        let seed = self.scene.seed;
        let line = self.line_rgb * (1.0 + 0.03 * value_noise(seed ^ 11, g.x * 6.0, g.y * 6.0));
        base * (1.0 - cover) + line * cover
    }
}

/// Overlap of `[a, b]` (pixel units, relative to the sample centre) with `[−0.5, 0.5]`.
pub(super) fn overlap(a: f64, b: f64) -> f64 {
    (b.min(0.5) - a.max(-0.5)).max(0.0)
}
