//! The side panel's sections, each an `impl BallboyApp` of its own.

use super::*;

mod calibration;
mod controls;
mod parameters;
mod robot;
mod source;
