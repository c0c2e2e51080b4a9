//! Image analysis: colour masks, court lines and the ball, and the robot's marker tracker (player detection comes later).

pub mod ball;
pub mod hog;
pub mod lines;
pub mod mask;
pub mod tracker;
