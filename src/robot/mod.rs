//! The robot: EV3 direct-command protocol and a typed brick over any byte stream, with a simulated
//! brick that speaks the same protocol (the PID follower, differential-drive model, serial
//! transport and closed loop come with the rest of the EV3 issue).

pub mod brick;
pub mod drive;
pub mod ev3;
