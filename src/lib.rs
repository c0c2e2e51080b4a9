//! ballboy: one webcam and a LEGO MINDSTORMS EV3 as a tennis ball boy.
//!
//! The system of Eng & Scavino (2015), "Tennis Court Mapping and Trajectory Optimization for
//! Robotic Object Retrieval": calibrate the camera from the court lines, find the ball and the
//! player, plan a path around the player with a genetic algorithm, and drive a blind EV3 along
//! it while the camera tracks it.
//!
//! # Conventions
//! - Court frame: origin on the ground below the centre of the net, `x` along the length, `y`
//!   across, `z` up, metres, right-handed; the camera stands at `x ≥ 0`.
//! - Pixels: origin at the centre of the top-left pixel, `u` right, `v` down; the principal point
//!   defaults to `((W−1)/2, (H−1)/2)`.
//! - A ball's position is where it touches the ground; a player's is the ground point between the
//!   feet.
//! - Transforms are named `a_from_b`; bare numbers carry their unit in the name (`radius_m`).
//!
//! Layers (`docs/ARCHITECTURE.md` draws them; a module imports only from below):
//! - ground floor: [`court`], [`world`], [`geometry`], [`backoff`], [`par`] (a map over the
//!   cores), [`simd`] (the hot loops on the CPU's widest instructions), [`camera`];
//! - core: [`vision`], [`calibration`], [`planning`], [`robot`], and [`retrieval`], the one
//!   retrieval loop. They know nothing of egui, serial ports, threads or clocks;
//! - edges: [`sim`] (renderer and closed-loop simulator), [`link`] (serial transport, the
//!   simulated brick on a pty), [`source`] (frame sources), [`live`], [`cli`], and with the `gui`
//!   feature `app`.

#![warn(missing_docs)]

#[cfg(feature = "gui")]
pub mod app;
pub mod backoff;
pub mod calibration;
pub mod camera;
pub mod cli;
pub mod court;
pub mod geometry;
pub mod link;
pub mod live;
pub mod par;
pub mod planning;
pub mod retrieval;
pub mod robot;
pub mod sim;
pub mod simd;
pub mod source;
pub mod vision;
pub mod world;
