//! Image analysis: colour masks, court lines, the ball, the players (HOG), the people followed
//! frame after frame, and the robot's marker tracker.

pub mod background;
pub mod ball;
pub mod colour;
pub mod hog;
mod hough;
pub mod lines;
pub mod mask;
pub mod people;
pub mod player_tracker;
mod point_grid;
pub mod tracker;
