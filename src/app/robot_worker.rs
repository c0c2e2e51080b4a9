//! The robot thread: runs a retrieval with the simulated EV3 on a pty (through the same serial
//! code as a real brick), the scene rendered and tracked in real time, and streams frames and the
//! robot's state to the UI. STOP is an atomic flag, bypassing the command queue; the thread stops
//! the wheels first, then reports.

use crate::court::CourtPoint;
use crate::link::{open_serial, PtyBrick};
use crate::robot::brick::Brick;
use crate::robot::drive::Pose;
use crate::sim::closed_loop::{run_with, BrickSide, FrameInfo, SimOptions, SimReport};
use crate::sim::scene::Scene;
use image::RgbImage;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Commands to the robot thread.
#[derive(Debug)]
pub enum RobotCmd {
    /// Retrieve the ball in `scene` (its robot is the start pose and the drop point).
    Start {
        /// The scene.
        scene: Box<Scene>,
        /// Seed of the noise and the GA.
        seed: u64,
        /// Play at this many times real time (1 = real time).
        speed: f64,
        /// PID gains and powers of the path follower.
        follower: crate::robot::drive::FollowerConfig,
    },
}

/// What the robot thread reports.
#[derive(Debug, Clone)]
pub enum RobotEvent {
    /// The simulated brick is up on this pty.
    Connected(String),
    /// A frame of the run (sent at most ~20 times a second).
    Frame {
        /// Simulated time, seconds.
        t_s: f64,
        /// The camera frame.
        image: Arc<RgbImage>,
        /// The true pose.
        pose: Pose,
        /// The tracked pose.
        tracked: Option<Pose>,
        /// Phase in words.
        phase: String,
        /// The plan.
        path: Vec<CourtPoint>,
    },
    /// STOP was obeyed: the wheel motors' powers on the brick afterwards.
    Stopped {
        /// Left and right output power (0 = stopped).
        motors: [i32; 2],
    },
    /// The run ended.
    Finished(Box<SimReport>),
    /// The run could not start or failed.
    Error(String),
}

/// Handle to the robot thread.
pub struct RobotWorker {
    tx: Sender<RobotCmd>,
    /// Events.
    pub rx: Receiver<RobotEvent>,
    stop: Arc<AtomicBool>,
    running: Arc<AtomicBool>,
}

impl RobotWorker {
    /// Start the `robot` thread; `wake` is called after each event.
    ///
    /// # Errors
    /// The thread could not be created.
    pub fn spawn(wake: Arc<dyn Fn() + Send + Sync>) -> std::io::Result<Self> {
        let (tx, cmd_rx) = channel::<RobotCmd>();
        let (ev_tx, rx) = channel();
        let stop = Arc::new(AtomicBool::new(false));
        let running = Arc::new(AtomicBool::new(false));
        let (st, rn) = (stop.clone(), running.clone());
        std::thread::Builder::new()
            .name("robot".into())
            .spawn(move || {
                while let Ok(cmd) = cmd_rx.recv() {
                    match cmd {
                        RobotCmd::Start {
                            scene,
                            seed,
                            speed,
                            follower,
                        } => {
                            st.store(false, Ordering::SeqCst);
                            rn.store(true, Ordering::SeqCst);
                            retrieve(&scene, seed, speed, follower, &st, &ev_tx, &*wake);
                            rn.store(false, Ordering::SeqCst);
                            wake();
                        }
                    }
                }
            })?;
        Ok(Self {
            tx,
            rx,
            stop,
            running,
        })
    }

    /// Send a command.
    pub fn send(&self, cmd: RobotCmd) {
        let _ = self.tx.send(cmd);
    }

    /// STOP: takes effect on the next frame, whatever is queued.
    pub fn stop(&self) {
        self.stop.store(true, Ordering::SeqCst);
    }

    /// Whether a retrieval is running.
    pub fn running(&self) -> bool {
        self.running.load(Ordering::SeqCst)
    }
}

fn retrieve(
    scene: &Scene,
    seed: u64,
    speed: f64,
    follower: crate::robot::drive::FollowerConfig,
    stop: &AtomicBool,
    tx: &Sender<RobotEvent>,
    wake: &(dyn Fn() + Send + Sync),
) {
    let send = |e: RobotEvent| {
        let _ = tx.send(e);
        wake();
    };
    let sim = match PtyBrick::spawn() {
        Ok(s) => s,
        Err(e) => {
            return send(RobotEvent::Error(format!(
                "cannot create a pseudo-terminal: {e}"
            )))
        }
    };
    let link = match open_serial(sim.path(), Duration::from_millis(100)) {
        Ok(l) => l,
        Err(e) => return send(RobotEvent::Error(e.to_string())),
    };
    send(RobotEvent::Connected(sim.path().to_string()));
    let mut brick = Brick::new(link);
    let mut opts = SimOptions {
        seed,
        scene: Some(scene.clone()),
        ..SimOptions::default()
    };
    opts.mission.follower = follower;
    let t0 = Instant::now();
    let mut last_sent = f64::NEG_INFINITY;
    let mut observer = |f: &FrameInfo<'_>| -> bool {
        if stop.load(Ordering::SeqCst) {
            return false;
        }
        // Real time (or faster): wait for the frame's moment.
        let due = Duration::from_secs_f64(f.t_s / speed.max(0.01));
        let el = t0.elapsed();
        if due > el {
            std::thread::sleep((due - el).min(Duration::from_millis(100)));
        }
        if f.t_s - last_sent >= 0.05 {
            last_sent = f.t_s;
            send(RobotEvent::Frame {
                t_s: f.t_s,
                image: Arc::new(f.image.clone()),
                pose: f.true_pose,
                tracked: f.tracked,
                phase: format!("{:?}", f.phase),
                path: f.path.to_vec(),
            });
        }
        !stop.load(Ordering::SeqCst)
    };
    let r = run_with(&opts, &mut brick, &sim, None, Some(&mut observer));
    if stop.load(Ordering::SeqCst) {
        let out = sim.outputs();
        send(RobotEvent::Stopped {
            motors: [out[1], out[2]],
        });
    }
    match r {
        Ok(rep) => send(RobotEvent::Finished(Box::new(rep))),
        Err(e) => send(RobotEvent::Error(e.to_string())),
    }
}
