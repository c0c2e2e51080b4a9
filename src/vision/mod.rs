//! Image analysis: colour masks and court lines (ball, player and robot detection come later).

pub mod lines;
pub mod mask;
