//! The robot: EV3 direct-command protocol, a typed brick over any byte stream with a simulated
//! brick that speaks the same protocol, the differential-drive model and PID follower, and the
//! retrieval state machine with its safety rules. Transports live in [`crate::link`].

pub mod brick;
pub mod drive;
pub mod ev3;
pub mod leg;
pub mod mission;
pub mod view;
