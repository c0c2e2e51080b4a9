//! World facts every layer shares: the ball, the robot's body and its marker, and a pose on the
//! court. Ground floor: it imports only [`crate::court`].

use crate::court::CourtPoint;
use serde::{Deserialize, Serialize};

/// Radius of a tennis ball, metres (6.7 cm diameter).
pub const BALL_RADIUS_M: f64 = 0.0335;

/// Robot body dimensions, metres: length (along the heading), width, height (the marker's
/// plane: the top face).
pub const ROBOT_SIZE_M: [f64; 3] = [0.26, 0.20, 0.14];
/// Colour of the front half of the robot's marker, sRGB.
pub const MARKER_FRONT_RGB: [u8; 3] = [235, 40, 190];
/// Colour of the rear half of the robot's marker, sRGB.
pub const MARKER_REAR_RGB: [u8; 3] = [20, 200, 235];

/// A robot's pose in the court frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Pose {
    /// Position, metres.
    pub x_m: f64,
    /// Position, metres.
    pub y_m: f64,
    /// Heading, radians from +x towards +y.
    pub heading_rad: f64,
}

impl Pose {
    /// A pose at `p` heading `heading_rad`.
    pub fn at(p: CourtPoint, heading_rad: f64) -> Self {
        Self {
            x_m: p.x,
            y_m: p.y,
            heading_rad,
        }
    }

    /// Position as a court point.
    pub fn point(&self) -> CourtPoint {
        CourtPoint::new(self.x_m, self.y_m)
    }
}

/// Wrap an angle to (−π, π].
pub fn wrap(a: f64) -> f64 {
    let mut x = a.rem_euclid(std::f64::consts::TAU);
    if x > std::f64::consts::PI {
        x -= std::f64::consts::TAU;
    }
    x
}

/// A person on the court as the controller sees them: where they stand, how they move and how
/// sure that is (from a tracker, or given).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Person {
    /// Stable id (0 for a person given by hand).
    pub id: u32,
    /// The ground point between the feet, metres.
    pub feet_m: CourtPoint,
    /// Velocity on the court, m/s.
    pub velocity_mps: [f64; 2],
    /// Position uncertainty (1 σ), metres.
    pub sigma_m: f64,
}

impl Person {
    /// A person known to stand at `feet_m` exactly.
    pub fn standing(feet_m: CourtPoint) -> Self {
        Self {
            id: 0,
            feet_m,
            velocity_mps: [0.0; 2],
            sigma_m: 0.0,
        }
    }
}
