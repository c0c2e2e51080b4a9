//! Scene rendering with ground truth, and the closed-loop simulator.

pub mod closed_loop;
mod frames;
pub mod render;
pub mod report;
pub mod scenario;
pub mod scene;

pub use render::render;
pub use scene::{RandomSceneOptions, Scene, Surface, Truth, Viewpoint};
