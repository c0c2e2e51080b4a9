//! Image analysis: colour masks, court lines and the ball (player and robot detection come later).

pub mod ball;
pub mod lines;
pub mod mask;
