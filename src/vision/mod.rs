//! Image analysis: colour masks, court lines, the ball, the players (HOG) and the robot's marker tracker.

pub mod ball;
pub mod colour;
pub mod hog;
pub mod lines;
pub mod mask;
pub mod people;
pub mod tracker;
