//! The objects' shapes and their ray intersections: players as capsules, balls as spheres, the
//! robot as a box.

use super::*;

/// What a ray hit first.
pub(super) enum Hit {
    Ground(CourtPoint),
    Surround(V3),
    Colour(V3),
}

/// A primitive of a player's body.
#[derive(Clone, Copy)]
pub(super) struct Capsule {
    pub(super) a: V3,
    pub(super) b: V3,
    pub(super) r: f64,
    pub(super) part: Part,
}

#[derive(Clone, Copy, PartialEq)]
pub(super) enum Part {
    Leg,
    Shoe,
    Torso,
    Arm,
    Head,
}

pub(super) struct Body {
    pub(super) caps: Vec<Capsule>,
    pub(super) player: Player,
    pub(super) centre: V3,
    pub(super) radius: f64,
}

pub(super) fn body(p: &Player) -> Body {
    let h = p.height_m;
    let s = h / 1.8;
    let (sf, cf) = p.facing_deg.to_radians().sin_cos();
    let fwd = V3::new(cf, sf, 0.0);
    let lat = V3::new(-sf, cf, 0.0);
    let base = V3::new(p.feet_m.x, p.feet_m.y, 0.0);
    let at = |f: f64, l: f64, z: f64| base + fwd * f + lat * l + V3::new(0.0, 0.0, z);
    let mut caps = Vec::new();
    for side in [-1.0, 1.0] {
        let foot = 0.12 * s * side;
        caps.push(Capsule {
            a: at(0.0, foot, 0.07 * h),
            b: at(0.0, 0.09 * s * side, 0.50 * h),
            r: 0.068 * s,
            part: Part::Leg,
        });
        caps.push(Capsule {
            a: at(-0.05 * s, foot, 0.035 * h),
            b: at(0.13 * s, foot, 0.035 * h),
            r: 0.04 * s,
            part: Part::Shoe,
        });
        caps.push(Capsule {
            a: at(0.0, 0.075 * s * side, 0.54 * h),
            b: at(0.0, 0.085 * s * side, 0.77 * h),
            r: 0.10 * s,
            part: Part::Torso,
        });
        caps.push(Capsule {
            a: at(0.0, 0.20 * s * side, 0.80 * h),
            b: at(0.06 * s, 0.25 * s * side, 0.47 * h),
            r: 0.042 * s,
            part: Part::Arm,
        });
    }
    caps.push(Capsule {
        a: at(0.0, 0.0, 0.80 * h),
        b: at(0.0, 0.0, 0.86 * h),
        r: 0.05 * s,
        part: Part::Arm,
    });
    caps.push(Capsule {
        a: at(0.0, 0.0, 0.925 * h),
        b: at(0.0, 0.0, 0.94 * h),
        r: 0.10 * s,
        part: Part::Head,
    });
    Body {
        caps,
        player: *p,
        centre: base + V3::new(0.0, 0.0, 0.5 * h),
        radius: 0.5 * h + 0.15,
    }
}

/// Ray–capsule intersection (nearest positive distance) and the surface normal.
pub(super) fn hit_capsule(o: &V3, d: &V3, c: &Capsule) -> Option<(f64, V3)> {
    let ba = c.b - c.a;
    let oa = o - c.a;
    let baba = ba.dot(&ba);
    let bard = ba.dot(d);
    let baoa = ba.dot(&oa);
    let rdoa = d.dot(&oa);
    let oaoa = oa.dot(&oa);
    let a = baba - bard * bard;
    let b = baba * rdoa - baoa * bard;
    let cc = baba * oaoa - baoa * baoa - c.r * c.r * baba;
    let h = b * b - a * cc;
    if h < 0.0 {
        return None;
    }
    let t = (-b - h.sqrt()) / a;
    let y = baoa + t * bard;
    let t = if y > 0.0 && y < baba && a.abs() > 1e-12 {
        t
    } else {
        let oc = if y <= 0.0 { oa } else { o - c.b };
        let b = d.dot(&oc);
        let cc = oc.dot(&oc) - c.r * c.r;
        let h = b * b - cc;
        if h <= 0.0 {
            return None;
        }
        -b - h.sqrt()
    };
    if t <= 1e-6 {
        return None;
    }
    let p = o + d * t;
    let k = ((p - c.a).dot(&ba) / baba).clamp(0.0, 1.0);
    let n = (p - (c.a + ba * k)).normalize();
    Some((t, n))
}

pub(super) fn hit_sphere(o: &V3, d: &V3, c: &V3, r: f64) -> Option<(f64, V3)> {
    let oc = o - c;
    let b = oc.dot(d);
    let cc = oc.dot(&oc) - r * r;
    let h = b * b - cc;
    if h < 0.0 {
        return None;
    }
    let t = -b - h.sqrt();
    (t > 1e-6).then(|| (t, (o + d * t - c) / r))
}

/// Ray against the robot's box; returns distance, normal and the hit point in the box frame.
pub(super) fn hit_robot(o: &V3, d: &V3, r: &Pose) -> Option<(f64, V3, V3)> {
    let (s, c) = r.heading_rad.sin_cos();
    let to_local = Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0);
    let lo = to_local * (o - V3::new(r.x_m, r.y_m, 0.0));
    let ld = to_local * d;
    let half = V3::new(
        ROBOT_SIZE_M[0] / 2.0,
        ROBOT_SIZE_M[1] / 2.0,
        ROBOT_SIZE_M[2] / 2.0,
    );
    let lo = lo - V3::new(0.0, 0.0, half.z);
    let (mut tmin, mut tmax) = (f64::MIN, f64::MAX);
    let mut axis = 0;
    for k in 0..3 {
        if ld[k].abs() < 1e-12 {
            if lo[k].abs() > half[k] {
                return None;
            }
            continue;
        }
        let t1 = (-half[k] - lo[k]) / ld[k];
        let t2 = (half[k] - lo[k]) / ld[k];
        let (a, b) = if t1 < t2 { (t1, t2) } else { (t2, t1) };
        if a > tmin {
            tmin = a;
            axis = k;
        }
        tmax = tmax.min(b);
    }
    if tmin > tmax || tmin <= 1e-6 {
        return None;
    }
    let mut n_local = V3::zeros();
    n_local[axis] = -ld[axis].signum();
    let n = to_local.transpose() * n_local;
    Some((tmin, n, lo + ld * tmin))
}
