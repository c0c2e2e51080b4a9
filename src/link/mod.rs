//! Device edges for the robot: the serial transport to a real EV3 (`/dev/rfcomm0`), the simulated
//! brick served on a pseudo-terminal. The protocol itself lives in
//! [`crate::robot`]; this module only opens byte streams and runs the threads behind them.

pub mod pty_brick;
pub mod serial;

pub use pty_brick::PtyBrick;
pub use serial::{open_serial, LinkError, ReconnectingLink, SerialLink};
