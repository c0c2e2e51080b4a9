//! The vision worker thread: calibrates each new frame and finds the ball and the players, off
//! the UI thread.

use super::Waker;
use crate::calibration::{analyze, Analysis, CalibrationOptions};
use crate::vision::ball::{detect_balls, Ball, BallOptions};
use crate::vision::hog::LinearSvm;
use crate::vision::people::{detect_players, Player, PlayerOptions};
use image::RgbImage;
use std::sync::mpsc::{self, Receiver, Sender};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Instant;

/// Commands to the vision thread.
#[derive(Debug, Clone)]
// One command per analysed frame; boxing it would buy nothing.
#[allow(clippy::large_enum_variant)]
pub enum VisionCmd {
    /// Analyse this frame (the newest request wins: older queued ones are skipped).
    Analyze {
        /// Frame id, echoed in the event.
        id: u64,
        /// Pixels.
        image: Arc<RgbImage>,
        /// Mask and line options.
        opts: CalibrationOptions,
        /// Ball detector options.
        ball: BallOptions,
        /// A camera set by hand (clicked or loaded): detections are placed with it instead of
        /// the automatic fit.
        camera: Option<crate::camera::Camera>,
    },
    /// End the thread.
    Shutdown,
}

/// Events from the vision thread.
#[derive(Debug, Clone)]
pub enum VisionEvent {
    /// A frame was analysed.
    FrameAnalyzed {
        /// Frame id from the command.
        id: u64,
        /// The analysis.
        analysis: Arc<Analysis>,
        /// Balls found, best first, placed with the fitted camera when there is one.
        balls: Vec<Ball>,
        /// Players found (the geometry-aware search when the court was found).
        players: Vec<Player>,
        /// Time taken, milliseconds.
        elapsed_ms: f64,
    },
}

/// Handle to the vision thread.
pub struct VisionWorker {
    tx: Sender<VisionCmd>,
    /// Events for the UI.
    pub rx: Receiver<VisionEvent>,
    join: Option<JoinHandle<()>>,
}

impl VisionWorker {
    /// Start the thread.
    ///
    /// # Errors
    /// When the OS cannot start a thread.
    pub fn spawn(waker: Waker) -> std::io::Result<Self> {
        let (tx, cmd_rx) = mpsc::channel::<VisionCmd>();
        let (ev_tx, rx) = mpsc::channel::<VisionEvent>();
        let join = std::thread::Builder::new()
            .name("vision".into())
            .spawn(move || run(&cmd_rx, &ev_tx, &waker))?;
        Ok(Self {
            tx,
            rx,
            join: Some(join),
        })
    }

    /// Queue a command. A closed channel means the thread is gone; the UI then shows no analysis,
    /// which is the visible symptom, so the error is dropped here on purpose.
    pub fn send(&self, cmd: VisionCmd) {
        self.tx.send(cmd).ok();
    }
}

impl Drop for VisionWorker {
    fn drop(&mut self) {
        self.tx.send(VisionCmd::Shutdown).ok();
        if let Some(j) = self.join.take() {
            j.join().ok();
        }
    }
}

fn run(rx: &Receiver<VisionCmd>, tx: &Sender<VisionEvent>, wake: &Waker) {
    let svm = LinearSvm::default_people();
    while let Ok(mut cmd) = rx.recv() {
        // Skip to the newest queued command.
        while let Ok(next) = rx.try_recv() {
            cmd = next;
        }
        let VisionCmd::Analyze {
            id,
            image,
            opts,
            ball,
            camera: given,
        } = cmd
        else {
            return;
        };
        let t0 = Instant::now();
        let analysis = Arc::new(analyze(&image, &opts));
        let camera = given.or_else(|| analysis.calibration.as_ref().ok().map(|c| c.camera));
        let balls = detect_balls(&image, camera.as_ref(), &ball);
        let players = detect_players(&image, camera.as_ref(), &svm, &PlayerOptions::default());
        let elapsed_ms = t0.elapsed().as_secs_f64() * 1e3;
        if tx
            .send(VisionEvent::FrameAnalyzed {
                id,
                analysis,
                balls,
                players,
                elapsed_ms,
            })
            .is_err()
        {
            return;
        }
        wake();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{render, RandomSceneOptions, Scene};
    use std::time::Duration;

    /// The worker calibrates a rendered frame and reports it.
    #[test]
    fn analyzes_a_frame() {
        let w = VisionWorker::spawn(Arc::new(|| {})).unwrap();
        let scene = Scene::random(5, 640, 360, RandomSceneOptions::default());
        w.send(VisionCmd::Analyze {
            id: 7,
            image: Arc::new(render(&scene)),
            opts: CalibrationOptions::default(),
            ball: BallOptions::default(),
            camera: None,
        });
        let VisionEvent::FrameAnalyzed { id, analysis, .. } =
            w.rx.recv_timeout(Duration::from_secs(60)).unwrap();
        assert_eq!(id, 7);
        assert!(!analysis.lines.is_empty(), "lines found");
    }
}
