//! Scene rendering with ground truth (and, later, the closed-loop simulator).

pub mod render;
pub mod scene;

pub use render::render;
pub use scene::{RandomSceneOptions, Scene, Surface, Truth, Viewpoint};
