//! Differential-drive model and the PID path follower (pure step functions; time is the caller's).

use crate::court::CourtPoint;
use crate::world::{wrap, Pose};
use serde::{Deserialize, Serialize};

/// A differential-drive robot: each wheel's speed follows its motor power with a first-order lag.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DiffDrive {
    /// Distance between the wheels, metres.
    pub wheel_base_m: f64,
    /// Wheel speed at power 100, m/s.
    pub max_speed_mps: f64,
    /// Time constant of the motor response, seconds.
    pub lag_s: f64,
    /// Current wheel speeds (left, right), m/s.
    pub wheel_mps: [f64; 2],
    /// Pose.
    pub pose: Pose,
}

impl DiffDrive {
    /// An EV3 with large motors and 56 mm wheels: ~0.5 m/s at full power, 12 cm track.
    pub fn ev3(pose: Pose) -> Self {
        Self {
            wheel_base_m: 0.12,
            max_speed_mps: 0.5,
            lag_s: 0.08,
            wheel_mps: [0.0; 2],
            pose,
        }
    }

    /// Advance `dt_s` with motor powers (−100..100); `noise` (m/s) is added to each wheel.
    pub fn step(&mut self, power: [i32; 2], dt_s: f64, noise: [f64; 2]) {
        let a = (dt_s / self.lag_s.max(1e-6)).min(1.0);
        for (wheel, p) in self.wheel_mps.iter_mut().zip(power) {
            let target = f64::from(p.clamp(-100, 100)) / 100.0 * self.max_speed_mps;
            *wheel += a * (target - *wheel);
        }
        let (vl, vr) = (self.wheel_mps[0] + noise[0], self.wheel_mps[1] + noise[1]);
        let v = 0.5 * (vl + vr);
        let w = (vr - vl) / self.wheel_base_m;
        let h = self.pose.heading_rad + 0.5 * w * dt_s;
        self.pose.x_m += v * h.cos() * dt_s;
        self.pose.y_m += v * h.sin() * dt_s;
        self.pose.heading_rad = wrap(self.pose.heading_rad + w * dt_s);
    }
}

/// Gains and limits of [`PathFollower`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FollowerConfig {
    /// Proportional gain on the heading error, power per radian.
    pub kp: f64,
    /// Integral gain, power per radian-second.
    pub ki: f64,
    /// Derivative gain, power per radian/second.
    pub kd: f64,
    /// Forward power on straight stretches.
    pub cruise_power: f64,
    /// Forward power when arriving.
    pub approach_power: f64,
    /// Distance at which the approach slows down, metres.
    pub slow_radius_m: f64,
    /// Switch to the next waypoint within this distance, metres (paper: 30 px).
    pub waypoint_radius_m: f64,
    /// The goal counts as reached within this distance, metres.
    pub goal_radius_m: f64,
}

impl Default for FollowerConfig {
    fn default() -> Self {
        Self {
            kp: 60.0,
            ki: 2.0,
            kd: 4.0,
            cruise_power: 60.0,
            approach_power: 20.0,
            slow_radius_m: 0.6,
            waypoint_radius_m: 0.15,
            goal_radius_m: 0.05,
        }
    }
}

/// One control step's output and its terms (for plots and logs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveCommand {
    /// Left wheel power.
    pub left: i32,
    /// Right wheel power.
    pub right: i32,
    /// Heading error, radians.
    pub heading_error_rad: f64,
    /// Distance to the goal along the remaining path, metres.
    pub remaining_m: f64,
    /// True when the goal is reached (the command is then a stop).
    pub done: bool,
}

impl DriveCommand {
    /// Stopped at the goal.
    pub const ARRIVED: Self = Self {
        left: 0,
        right: 0,
        heading_error_rad: 0.0,
        remaining_m: 0.0,
        done: true,
    };
}

/// PID on the heading error towards the current waypoint → left/right powers, as the paper does.
#[derive(Debug, Clone)]
pub struct PathFollower {
    cfg: FollowerConfig,
    path: Vec<CourtPoint>,
    next: usize,
    integral: f64,
    last_error: Option<f64>,
}

impl PathFollower {
    /// Follow `path` (its first point is where the robot starts).
    pub fn new(path: Vec<CourtPoint>, cfg: FollowerConfig) -> Self {
        Self {
            cfg,
            next: usize::from(path.len() > 1),
            path,
            integral: 0.0,
            last_error: None,
        }
    }

    /// Index of the waypoint being steered to.
    pub fn waypoint(&self) -> usize {
        self.next
    }

    /// One control step from the current pose, `dt_s` after the previous one.
    pub fn step(&mut self, pose: &Pose, dt_s: f64) -> DriveCommand {
        let p = pose.point();
        let Some(&goal) = self.path.last() else {
            return DriveCommand::ARRIVED;
        };
        while self.next + 1 < self.path.len()
            && p.distance(self.path[self.next]) < self.cfg.waypoint_radius_m
        {
            self.next += 1;
        }
        let target = self.path[self.next];
        let remaining = p.distance(target)
            + self.path[self.next..]
                .windows(2)
                .map(|w| w[0].distance(w[1]))
                .sum::<f64>();
        if p.distance(goal) < self.cfg.goal_radius_m {
            return DriveCommand::ARRIVED;
        }
        let want = (target.y - p.y).atan2(target.x - p.x);
        let e = wrap(want - pose.heading_rad);
        self.integral = (self.integral + e * dt_s).clamp(-0.5, 0.5);
        let de = self
            .last_error
            .map_or(0.0, |l| wrap(e - l) / dt_s.max(1e-6));
        self.last_error = Some(e);
        let turn = self.cfg.kp * e + self.cfg.ki * self.integral + self.cfg.kd * de;
        // Slow down near the goal and while the heading is far off.
        let near = (remaining / self.cfg.slow_radius_m).min(1.0);
        let fwd = (self.cfg.approach_power
            + (self.cfg.cruise_power - self.cfg.approach_power) * near)
            * e.cos().max(0.0);
        let clamp = |v: f64| v.round().clamp(-100.0, 100.0) as i32;
        DriveCommand {
            left: clamp(fwd - turn),
            right: clamp(fwd + turn),
            heading_error_rad: e,
            remaining_m: remaining,
            done: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::{check_path, plan, GaConfig, Problem};

    /// Straight ahead at equal power goes straight; opposite powers spin on the spot.
    #[test]
    fn kinematics() {
        let mut d = DiffDrive::ev3(Pose::default());
        for _ in 0..100 {
            d.step([50, 50], 0.01, [0.0; 2]);
        }
        assert!(d.pose.y_m.abs() < 1e-9 && d.pose.x_m > 0.2, "{:?}", d.pose);
        let mut s = DiffDrive::ev3(Pose::default());
        for _ in 0..100 {
            s.step([-30, 30], 0.01, [0.0; 2]);
        }
        assert!(
            s.pose.x_m.abs() < 1e-9 && s.pose.heading_rad > 0.5,
            "{:?}",
            s.pose
        );
    }

    /// The follower drives the paper's planned path to the ball within 5 cm, staying clear of the
    /// player's keep-out (with a margin for the tracking of a real path), at 30 Hz with wheel noise.
    #[test]
    fn follows_the_paper_plan() {
        let p = Problem::paper_example();
        let planned = plan(&p, &GaConfig::default()).unwrap();
        let start = planned.path_m[0];
        let first = planned.path_m[1];
        let mut robot = DiffDrive::ev3(Pose {
            x_m: start.x,
            y_m: start.y,
            heading_rad: (first.y - start.y).atan2(first.x - start.x),
        });
        let mut f = PathFollower::new(planned.path_m.clone(), FollowerConfig::default());
        let dt = 1.0 / 30.0;
        let mut trail = vec![robot.pose.point()];
        let mut state = 7u64;
        let mut t = 0.0;
        while t < 120.0 {
            let cmd = f.step(&robot.pose, dt);
            if cmd.done {
                break;
            }
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            let n = ((state >> 33) as f64 / (1u64 << 31) as f64 - 0.5) * 0.01;
            robot.step([cmd.left, cmd.right], dt, [n, -n]);
            trail.push(robot.pose.point());
            t += dt;
        }
        let end = robot.pose.point();
        assert!(
            end.distance(p.goal) < 0.05,
            "ended {:.3} m from the ball",
            end.distance(p.goal)
        );
        let s = check_path(&trail, &p.discs());
        assert!(
            s.min_clearance_m > 1.9,
            "closest approach {:.2} m",
            s.min_clearance_m
        );
        assert!(t < 60.0, "took {t:.1} s");
    }
}
