//! The robot: EV3 direct-command protocol (the PID follower, differential-drive model and the
//! serial transport come with the EV3 issue).

pub mod ev3;
