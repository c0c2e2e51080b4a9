//! The vision worker thread: calibrates each new frame and finds the ball and the players, and
//! follows the people on the live source's frames with a [`PlayerTracker`], off the UI thread.

use super::Waker;
use crate::calibration::follow::{CameraFollower, Follow};
use crate::calibration::{analyze, Analysis, CalibrationOptions};
use crate::vision::ball::{detect_balls, Ball, BallOptions};
use crate::vision::hog::LinearSvm;
use crate::vision::people::{detect_players, Player, PlayerOptions};
use crate::vision::player_tracker::{PlayerTracker, TrackedPerson, TrackerConfig};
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
    /// Follow the people on a live frame seen by `camera` (a new camera starts a new tracker;
    /// the newest queued frame wins).
    Track {
        /// The live frame's number, echoed in the event.
        number: u64,
        /// Pixels.
        image: Arc<RgbImage>,
        /// When it arrived.
        at: Instant,
        /// The calibrated camera the frames come from.
        camera: crate::camera::Camera,
    },
    /// Forget the people followed (the source was closed).
    ResetTracking,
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
    /// The people on a live frame.
    People {
        /// The live frame's number.
        number: u64,
        /// The people followed, by id.
        people: Vec<TrackedPerson>,
        /// Time taken, milliseconds.
        elapsed_ms: f64,
        /// Whether the camera still fits the court lines, and where it looks now.
        view: Follow,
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

/// The people tracker of the live frames: its camera and the last frame's arrival.
struct Following {
    camera: crate::camera::Camera,
    tracker: PlayerTracker,
    /// The camera followed from the court lines (None when too few are in view).
    follower: Option<CameraFollower>,
    last: Instant,
}

fn run(rx: &Receiver<VisionCmd>, tx: &Sender<VisionEvent>, wake: &Waker) {
    let svm = LinearSvm::default_people();
    let mut following: Option<Following> = None;
    while let Ok(first) = rx.recv() {
        // Skip to the newest queued analysis and the newest live frame.
        let (mut analyze, mut track) = (None, None);
        for cmd in std::iter::once(first).chain(rx.try_iter()) {
            match cmd {
                VisionCmd::Shutdown => return,
                VisionCmd::ResetTracking => {
                    following = None;
                    track = None;
                }
                c @ VisionCmd::Analyze { .. } => analyze = Some(c),
                c @ VisionCmd::Track { .. } => track = Some(c),
            }
        }
        if let Some(VisionCmd::Analyze {
            id,
            image,
            opts,
            ball,
            camera,
        }) = analyze
        {
            let ev = analyze_frame(id, &image, &opts, &ball, camera, &svm);
            if tx.send(ev).is_err() {
                return;
            }
            wake();
        }
        if let Some(VisionCmd::Track {
            number,
            image,
            at,
            camera,
        }) = track
        {
            let t0 = Instant::now();
            // The app adopts a followed camera and sends it back with the next frames.
            let (mut f, view) = match following.take() {
                Some(mut f) if f.camera == camera || *f.tracker.camera() == camera => {
                    let view = f
                        .follower
                        .as_mut()
                        .map_or(Follow::Still, |c| c.update(&image));
                    if let Follow::Moved(c) = view {
                        f.tracker.set_camera(c);
                    }
                    (f, view)
                }
                _ => {
                    let court = crate::court::Court::default();
                    let follower =
                        CameraFollower::new(&image, camera, court, CalibrationOptions::default());
                    let f = Following {
                        camera,
                        tracker: PlayerTracker::new(camera, TrackerConfig::default()),
                        follower,
                        last: at,
                    };
                    (f, Follow::Still)
                }
            };
            let dt = at.saturating_duration_since(f.last).as_secs_f64();
            f.last = at;
            let people = f.tracker.step(&image, dt.max(1e-3), &svm);
            following = Some(f);
            let elapsed_ms = t0.elapsed().as_secs_f64() * 1e3;
            let ev = VisionEvent::People {
                number,
                people,
                elapsed_ms,
                view,
            };
            if tx.send(ev).is_err() {
                return;
            }
            wake();
        }
    }
}

/// Calibrate one frame (unless a camera is given) and find its balls and players.
fn analyze_frame(
    id: u64,
    image: &RgbImage,
    opts: &CalibrationOptions,
    ball: &BallOptions,
    given: Option<crate::camera::Camera>,
    svm: &LinearSvm,
) -> VisionEvent {
    let t0 = Instant::now();
    let analysis = Arc::new(analyze(image, opts));
    let camera = given.or_else(|| analysis.calibration.as_ref().ok().map(|c| c.camera));
    let balls = detect_balls(image, camera.as_ref(), ball);
    let players = detect_players(image, camera.as_ref(), svm, &PlayerOptions::default());
    VisionEvent::FrameAnalyzed {
        id,
        analysis,
        balls,
        players,
        elapsed_ms: t0.elapsed().as_secs_f64() * 1e3,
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
            w.rx.recv_timeout(Duration::from_secs(60)).unwrap()
        else {
            panic!("an analysis was asked for");
        };
        assert_eq!(id, 7);
        assert!(!analysis.lines.is_empty(), "lines found");
    }

    /// Live frames from a camera that turns: the worker follows it and says so, then tracks on
    /// with the camera it found (which the app sends back).
    #[test]
    fn follows_a_camera_that_turns() {
        let w = VisionWorker::spawn(Arc::new(|| {})).unwrap();
        let mut scene = Scene::random(2, 1280, 720, RandomSceneOptions::default());
        let t0 = Instant::now();
        let track = |image: RgbImage, number: u64, camera| VisionCmd::Track {
            number,
            image: Arc::new(image),
            at: t0 + Duration::from_millis(67 * number),
            camera,
        };
        let truth = scene.camera;
        let mut views = Vec::new();
        let mut camera = truth;
        for number in 0..3 {
            if number == 1 {
                scene.camera.pan_deg += 0.4;
            }
            w.send(track(render(&scene), number, camera));
            let VisionEvent::People { view, .. } =
                w.rx.recv_timeout(Duration::from_secs(60)).unwrap()
            else {
                panic!("people were asked for");
            };
            if let Follow::Moved(c) = view {
                camera = c;
            }
            views.push(view);
        }
        assert_eq!(views[0], Follow::Still);
        let Follow::Moved(c) = views[1] else {
            panic!("the turn was not followed: {views:?}");
        };
        assert!(
            (c.pan_deg - scene.camera.pan_deg).abs() < 0.05,
            "pan {}",
            c.pan_deg
        );
        assert_eq!(
            views[2],
            Follow::Still,
            "the followed camera fits the next frame"
        );
    }
}
