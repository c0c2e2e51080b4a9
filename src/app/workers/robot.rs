//! The robot thread: runs a retrieval with the simulated EV3 on a pty (through the same serial
//! code as a real brick), the scene rendered and tracked in real time, and streams frames and the
//! robot's state to the UI. STOP is an atomic flag, bypassing the command queue; the thread stops
//! the wheels first, then reports. It also holds a connection to a real EV3 on a serial port
//! (Bluetooth `/dev/rfcomm0`, USB serial): connect, battery every two seconds (which also keeps
//! the brick awake and notices a lost link), a short motor check, stop, disconnect.

use super::Waker;
use crate::court::CourtPoint;
use crate::link::{open_serial, PtyBrick, SerialLink};
use crate::robot::brick::BrickSide;
use crate::robot::brick::{Battery, Brick};
use crate::sim::closed_loop::{run_with, FrameInfo, SimOptions, SimReport};
use crate::sim::scene::Scene;
use crate::world::Pose;
use image::RgbImage;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError, Sender};
use std::sync::Arc;
use std::thread::JoinHandle;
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
    /// Retrieve the ball with the connected EV3, tracked in live frames (the loop of
    /// [`crate::live::run_live_observed`]).
    StartLive {
        /// The frames (following the app's live source).
        frames: Box<crate::source::GrabbedFrames>,
        /// The camera, when calibrated (None: calibrate the first frame).
        camera: Option<crate::camera::Camera>,
        /// The ball, metres (None: find it in the first frame).
        ball_m: Option<CourtPoint>,
        /// PID gains and powers of the path follower.
        follower: crate::robot::drive::FollowerConfig,
    },
    /// Open a serial port to an EV3 (closing the one held).
    Connect {
        /// Device path, e.g. `/dev/rfcomm0`.
        port: String,
    },
    /// Stop the held brick's motors and close its port.
    Disconnect,
    /// Drive both wheels of the held brick at `power` for `ms` milliseconds (a motor check).
    TestDrive {
        /// Power, −100…100.
        power: i32,
        /// Duration, milliseconds (the brick stops by itself afterwards).
        ms: i32,
    },
    /// Stop the held brick's motors now.
    StopMotors,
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
        /// The true pose (known in a simulated run only).
        pose: Option<Pose>,
        /// The tracked pose.
        tracked: Option<Pose>,
        /// Phase in words.
        phase: String,
        /// The plan.
        path: Vec<CourtPoint>,
        /// The people tracked in the frame.
        people: Vec<crate::vision::player_tracker::TrackedPerson>,
    },
    /// STOP was obeyed: the wheel motors' powers on the brick afterwards.
    Stopped {
        /// Left and right output power (0 = stopped).
        motors: [i32; 2],
    },
    /// An EV3 answered on this port.
    BrickConnected {
        /// The port.
        port: String,
        /// Its battery.
        battery: Battery,
    },
    /// The held brick's battery (read every two seconds).
    BrickBattery(Battery),
    /// The held brick's motors were stopped (or the stop failed, in words).
    BrickStopped(Result<(), String>),
    /// The brick's port was closed, by Disconnect or because the link failed (the reason).
    BrickDisconnected {
        /// The port.
        port: String,
        /// Why, in words.
        reason: String,
    },
    /// The run ended.
    Finished(Box<SimReport>),
    /// A retrieval with the EV3 ended.
    LiveFinished(Box<crate::live::LiveReport>),
    /// The run could not start or failed.
    Error(String),
}

/// How often the held brick's battery is read.
const BATTERY_EVERY: Duration = Duration::from_secs(2);

/// Open `port` and ask the brick for its battery (which proves an EV3 answers there).
fn connect_brick(port: &str) -> Result<(Brick<SerialLink>, Battery), String> {
    let link = open_serial(port, Duration::from_millis(500)).map_err(|e| e.to_string())?;
    let mut b = Brick::new(link);
    let battery = b
        .battery()
        .map_err(|e| format!("no EV3 answers on {port}: {e}"))?;
    Ok((b, battery))
}

/// Handle to the robot thread (joined on drop: STOP first, then the queue closed, so the held
/// brick's motors are stopped before the thread ends).
pub struct RobotWorker {
    tx: Option<Sender<RobotCmd>>,
    /// Events.
    pub rx: Receiver<RobotEvent>,
    stop: Arc<AtomicBool>,
    running: Arc<AtomicBool>,
    join: Option<JoinHandle<()>>,
}

impl Drop for RobotWorker {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        drop(self.tx.take());
        if let Some(j) = self.join.take() {
            j.join().ok();
        }
    }
}

/// The robot thread's state: the brick it holds between retrievals.
struct RobotThread {
    events: Sender<RobotEvent>,
    wake: Waker,
    stop: Arc<AtomicBool>,
    running: Arc<AtomicBool>,
    held: Option<(String, Brick<SerialLink>)>,
}

/// The robot thread's body: commands until the queue closes, the held brick's battery read
/// every [`BATTERY_EVERY`] in between (which keeps it awake and notices a lost link).
fn run(commands: &Receiver<RobotCmd>, mut thread: RobotThread) {
    loop {
        match commands.recv_timeout(BATTERY_EVERY) {
            Ok(cmd) => thread.handle(cmd),
            Err(RecvTimeoutError::Timeout) => thread.poll_battery(),
            Err(RecvTimeoutError::Disconnected) => {
                if let Some((_, b)) = &mut thread.held {
                    let _ = b.stop(true);
                }
                return;
            }
        }
    }
}

impl RobotThread {
    fn send(&self, e: RobotEvent) {
        let _ = self.events.send(e);
        (self.wake)();
    }

    fn poll_battery(&mut self) {
        let Some((port, b)) = &mut self.held else {
            return;
        };
        match b.battery() {
            Ok(bat) => self.send(RobotEvent::BrickBattery(bat)),
            Err(e) => {
                let port = port.clone();
                self.held = None;
                self.send(RobotEvent::BrickDisconnected {
                    port,
                    reason: format!("link lost: {e}"),
                });
            }
        }
    }

    fn handle(&mut self, cmd: RobotCmd) {
        let (stop, running, wake) = (&self.stop, &self.running, &*self.wake);
        match cmd {
            RobotCmd::Start {
                scene,
                seed,
                speed,
                follower,
            } => {
                run_retrieval(stop, running, &self.events, wake, |out| {
                    retrieve(&scene, seed, speed, follower, out);
                });
            }
            RobotCmd::StartLive {
                mut frames,
                camera,
                ball_m,
                follower,
            } => {
                let Some((_, b)) = &mut self.held else {
                    self.send(RobotEvent::Error("no EV3 connected".into()));
                    return;
                };
                let mut opts = crate::live::LiveOptions {
                    camera,
                    ball_m,
                    ..crate::live::LiveOptions::default()
                };
                opts.mission.follower = follower;
                run_retrieval(stop, running, &self.events, wake, |out| {
                    retrieve_live(frames.as_mut(), b, &opts, out);
                });
            }
            RobotCmd::Connect { port } => self.connect(port),
            RobotCmd::Disconnect => {
                if let Some((port, mut b)) = self.held.take() {
                    let reason = match b.stop(true) {
                        Ok(()) => "disconnected (motors stopped)".to_string(),
                        Err(e) => format!("disconnected (the stop failed: {e})"),
                    };
                    self.send(RobotEvent::BrickDisconnected { port, reason });
                }
            }
            RobotCmd::TestDrive { power, ms } => {
                let r = match &mut self.held {
                    Some((_, b)) => b
                        .drive_for(power, power, ms)
                        .map_err(|e| format!("motor check failed: {e}")),
                    None => Err("no EV3 connected".into()),
                };
                if let Err(e) = r {
                    self.send(RobotEvent::Error(e));
                }
            }
            RobotCmd::StopMotors => {
                if let Some((_, b)) = &mut self.held {
                    let r = b.stop(true).map_err(|e| e.to_string());
                    self.send(RobotEvent::BrickStopped(r));
                }
            }
        }
    }

    fn connect(&mut self, port: String) {
        if let Some((old, mut b)) = self.held.take() {
            let _ = b.stop(true);
            self.send(RobotEvent::BrickDisconnected {
                port: old,
                reason: "another port chosen".into(),
            });
        }
        match connect_brick(&port) {
            Ok((b, battery)) => {
                self.held = Some((port.clone(), b));
                self.send(RobotEvent::BrickConnected { port, battery });
            }
            Err(e) => self.send(RobotEvent::Error(e)),
        }
    }
}

impl RobotWorker {
    /// Start the `robot` thread; `wake` is called after each event.
    ///
    /// # Errors
    /// The thread could not be created.
    pub fn spawn(wake: Waker) -> std::io::Result<Self> {
        let (tx, cmd_rx) = channel::<RobotCmd>();
        let (events, rx) = channel();
        let stop = Arc::new(AtomicBool::new(false));
        let running = Arc::new(AtomicBool::new(false));
        let thread = RobotThread {
            events,
            wake,
            stop: Arc::clone(&stop),
            running: Arc::clone(&running),
            held: None,
        };
        let join = std::thread::Builder::new()
            .name("robot".into())
            .spawn(move || run(&cmd_rx, thread))?;
        Ok(Self {
            tx: Some(tx),
            rx,
            stop,
            running,
            join: Some(join),
        })
    }

    /// Send a command.
    pub fn send(&self, cmd: RobotCmd) {
        if let Some(tx) = &self.tx {
            let _ = tx.send(cmd);
        }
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

/// Where a retrieval reports: the STOP flag it obeys, the event channel, the UI's wake-up.
struct Outlet<'a> {
    stop: &'a AtomicBool,
    tx: &'a Sender<RobotEvent>,
    wake: &'a (dyn Fn() + Send + Sync),
}

impl Outlet<'_> {
    /// Send an event and wake the UI.
    fn send(&self, e: RobotEvent) {
        let _ = self.tx.send(e);
        (self.wake)();
    }

    /// STOP was pressed.
    fn stopped(&self) -> bool {
        self.stop.load(Ordering::SeqCst)
    }
}

/// Run one retrieval `f`: STOP cleared and the running flag set before, the flag cleared and the UI
/// woken after.
fn run_retrieval(
    stop: &AtomicBool,
    running: &AtomicBool,
    tx: &Sender<RobotEvent>,
    wake: &(dyn Fn() + Send + Sync),
    f: impl FnOnce(&Outlet<'_>),
) {
    stop.store(false, Ordering::SeqCst);
    running.store(true, Ordering::SeqCst);
    f(&Outlet { stop, tx, wake });
    running.store(false, Ordering::SeqCst);
    wake();
}

fn retrieve(
    scene: &Scene,
    seed: u64,
    speed: f64,
    follower: crate::robot::drive::FollowerConfig,
    out: &Outlet<'_>,
) {
    let send = |e: RobotEvent| out.send(e);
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
    // The clock starts at the first frame (the setup before it — the first render and the
    // plan — would otherwise be caught up by running faster than `speed`).
    let mut t0: Option<(Instant, f64)> = None;
    let mut last_sent = f64::NEG_INFINITY;
    let mut observer = |f: &FrameInfo<'_>| -> bool {
        if out.stopped() {
            return false;
        }
        // Real time (or faster): wait for the frame's moment.
        let (wall0, sim0) = *t0.get_or_insert((Instant::now(), f.t_s));
        let due = Duration::from_secs_f64((f.t_s - sim0).max(0.0) / speed.max(0.01));
        let el = wall0.elapsed();
        if due > el {
            std::thread::sleep((due - el).min(Duration::from_millis(100)));
        }
        if f.t_s - last_sent >= 0.05 {
            last_sent = f.t_s;
            send(RobotEvent::Frame {
                t_s: f.t_s,
                image: Arc::new(f.image.clone()),
                pose: Some(f.true_pose),
                tracked: f.tracked,
                phase: f.status.clone(),
                path: f.path.to_vec(),
                people: f.people.to_vec(),
            });
        }
        !out.stopped()
    };
    let r = run_with(&opts, &mut brick, &sim, None, Some(&mut observer));
    if out.stopped() {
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

/// A retrieval with the connected EV3 on live frames; STOP (the flag, checked after every frame's
/// commands) stops the wheels first, then reports.
fn retrieve_live(
    frames: &mut dyn crate::source::FrameSource,
    brick: &mut Brick<SerialLink>,
    opts: &crate::live::LiveOptions,
    out: &Outlet<'_>,
) {
    let send = |e: RobotEvent| out.send(e);
    let mut last_sent = f64::NEG_INFINITY;
    let mut observer = |f: &crate::live::LiveFrame<'_>| -> bool {
        if f.t_s - last_sent >= 0.05 {
            last_sent = f.t_s;
            send(RobotEvent::Frame {
                t_s: f.t_s,
                image: Arc::new(f.image.clone()),
                pose: None,
                tracked: f.tracked,
                phase: f.phase.clone(),
                path: f.path.to_vec(),
                people: f.people.to_vec(),
            });
        }
        !out.stopped()
    };
    let r = crate::live::run_live_observed(frames, brick, opts, &mut observer);
    if out.stopped() {
        // run_live_observed stopped the wheels before returning; say so, then the report.
        send(RobotEvent::BrickStopped(
            brick.stop(true).map_err(|e| e.to_string()),
        ));
    }
    match r {
        Ok(rep) => send(RobotEvent::LiveFinished(Box::new(rep))),
        Err(e) => {
            let _ = brick.stop(true);
            send(RobotEvent::Error(e.to_string()));
        }
    }
}
