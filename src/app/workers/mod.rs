//! The app's worker threads, each named, each talking to the UI through a typed command enum
//! and a typed event enum, each calling the [`Waker`] after every event it sends, and each joined
//! when its handle is dropped. STOP never waits in a queue: it is a flag the worker reads.
//!
//! - [`planner`]: the GA, generation by generation;
//! - [`vision`]: calibration, ball and players on a still;
//! - [`robot`]: the retrieval (simulated or with the connected EV3) and the held brick.

pub mod planner;
pub mod robot;
pub mod vision;

use std::sync::Arc;

/// Wakes the UI after an event is sent (wraps `egui::Context::request_repaint` in the app).
pub type Waker = Arc<dyn Fn() + Send + Sync>;
