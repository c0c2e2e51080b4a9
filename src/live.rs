//! The retrieval on live frames, in real time: frames from a [`FrameSource`] (a webcam, a phone's
//! stream, a folder), the camera calibrated and the ball found in the first one, the robot tracked
//! in every frame, and the mission driving a [`Brick`] — a real EV3 on `/dev/rfcomm0`, or the
//! simulated one. The loop is [`crate::retrieval::Retrieval`], the same one the simulator
//! ([`crate::sim::closed_loop`]) drives; this edge owns the wall clock and the frame source.

use crate::camera::Camera;
use crate::court::CourtPoint;
use crate::retrieval::{first_frame, NoHooks, Retrieval, RetrievalConfig, SetupError};
use crate::robot::brick::{Brick, BrickError};
use crate::robot::mission::{Mission, MissionConfig, Phase};
use crate::source::{FrameSource, SourceError};
use crate::world::Pose;
use serde::Serialize;
use std::io::{Read, Write};
use std::time::{Duration, Instant};

/// Settings of a live retrieval.
#[derive(Debug, Clone)]
pub struct LiveOptions {
    /// Controller settings.
    pub mission: MissionConfig,
    /// Dead-man time of each drive command, ms.
    pub dead_man_ms: i32,
    /// Poll the brick every this many frames.
    pub poll_every: u32,
    /// Give up after this long.
    pub max_time: Duration,
    /// Where to bring the ball (None: where the robot was first seen).
    pub drop_m: Option<CourtPoint>,
    /// The camera, when already calibrated (by hand or on a still); None: calibrate the first
    /// frame.
    pub camera: Option<Camera>,
    /// The ball, metres, when already found; None: find it in the first frame.
    pub ball_m: Option<CourtPoint>,
}

impl Default for LiveOptions {
    fn default() -> Self {
        Self {
            mission: MissionConfig::default(),
            dead_man_ms: 120,
            poll_every: 3,
            max_time: Duration::from_secs(300),
            drop_m: None,
            camera: None,
            ball_m: None,
        }
    }
}

/// A halt as it happened in a live run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LiveStop {
    /// Why.
    pub reason: String,
    /// Seconds since the start.
    pub at_s: f64,
    /// The frame (1 = the first) on which it was noticed.
    pub frame: u64,
}

/// The outcome of a live retrieval.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LiveReport {
    /// Whether the ball was delivered.
    pub done: bool,
    /// Frames processed.
    pub frames: u64,
    /// Frames sent to the brick.
    pub commands_sent: u64,
    /// Seconds.
    pub duration_s: f64,
    /// The ball found in the first frame, metres.
    pub ball_m: [f64; 2],
    /// Every halt.
    pub stops: Vec<LiveStop>,
    /// Why it did not finish.
    pub failure: Option<String>,
}

/// Why a live run could not start.
#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    /// The source failed before the first frame.
    #[error("{0}")]
    Source(#[from] SourceError),
    /// No court or no ball in the first frame.
    #[error("{0}")]
    Setup(#[from] SetupError),
    /// The brick does not answer.
    #[error("the brick does not answer: {0}")]
    Brick(#[from] BrickError),
}

/// What a live run shows of each frame to its observer.
#[derive(Debug)]
pub struct LiveFrame<'a> {
    /// Seconds since the start.
    pub t_s: f64,
    /// The frame (1 = the first).
    pub number: u64,
    /// The camera frame.
    pub image: &'a image::RgbImage,
    /// The robot as tracked in it.
    pub tracked: Option<Pose>,
    /// Where the retrieval is, in words.
    pub phase: String,
    /// The path being followed, metres.
    pub path: &'a [CourtPoint],
    /// The people tracked on court.
    pub people: &'a [crate::vision::player_tracker::TrackedPerson],
}

/// Run one retrieval on live frames. Any fault stops the wheels first; when the source ends or
/// fails, or time runs out, the wheels are stopped and the report says why.
///
/// # Errors
/// No first frame, no court, no ball, or a brick that does not answer.
pub fn run_live<T: Read + Write>(
    source: &mut dyn FrameSource,
    brick: &mut Brick<T>,
    opts: &LiveOptions,
) -> Result<LiveReport, LiveError> {
    run_live_observed(source, brick, opts, &mut |_| true)
}

/// [`run_live`], showing every frame to `observer` after its commands were sent; when the
/// observer returns false (the operator pressed STOP) the wheels are stopped at once and the
/// run ends with the failure "stopped by the operator".
///
/// # Errors
/// As [`run_live`].
pub fn run_live_observed<T: Read + Write>(
    source: &mut dyn FrameSource,
    brick: &mut Brick<T>,
    opts: &LiveOptions,
    observer: &mut dyn FnMut(&LiveFrame<'_>) -> bool,
) -> Result<LiveReport, LiveError> {
    let first = source.next_frame()?;
    let (camera, ball) = first_frame(&first, opts.camera, opts.ball_m)?;
    brick.beep()?;
    let cfg = RetrievalConfig {
        mission: opts.mission,
        dead_man_ms: opts.dead_man_ms,
        poll_every: opts.poll_every,
        ..RetrievalConfig::default()
    };
    let mut run = Retrieval::waiting(camera, ball, opts.drop_m, cfg);
    let t0 = Instant::now();
    let mut last = t0;
    let mut frame = Some(first);
    let mut failure = None;
    let mut frame_times: Vec<f64> = Vec::new();
    while t0.elapsed() < opts.max_time {
        let img = match frame.take() {
            Some(f) => f,
            None => match source.next_frame() {
                Ok(f) => f,
                Err(e) => {
                    let _ = brick.stop(true);
                    failure = Some(format!("the source stopped: {e}"));
                    break;
                }
            },
        };
        let now = Instant::now();
        let dt = (now - last).as_secs_f64().max(1e-3);
        last = now;
        let t = (now - t0).as_secs_f64();
        frame_times.push(t);
        let est = run.track(&img, dt);
        run.supervise_link(brick, t, &mut NoHooks);
        run.control(t, est, brick, &mut NoHooks);
        let shown = LiveFrame {
            t_s: t,
            number: run.frames(),
            image: &img,
            tracked: est,
            phase: if run.camera_moved() {
                "the camera moved off its calibration: the robot is stopped until it sees the court as calibrated again".into()
            } else {
                run.mission()
                    .map_or("waiting to see the robot".into(), Mission::status)
            },
            path: run.mission().map_or(&[], |m| m.path()),
            people: run.people(),
        };
        if !observer(&shown) {
            run.stop(t, brick, &mut NoHooks);
            failure = Some("stopped by the operator".into());
            break;
        }
        if run.finished() {
            break;
        }
    }
    let frames = run.frames();
    let mission = run.mission();
    let _ = brick.stop(true);
    let (done, stops) = match mission {
        Some(m) => {
            if let Phase::Failed(w) = &m.phase {
                failure.get_or_insert_with(|| w.clone());
            }
            (
                m.phase == Phase::Done,
                m.halts
                    .iter()
                    .map(|h| LiveStop {
                        reason: h.reason.name().into(),
                        at_s: h.at_s,
                        frame: frame_times
                            .iter()
                            .position(|&x| x >= h.at_s)
                            .map_or(0, |i| i as u64 + 1),
                    })
                    .collect(),
            )
        }
        None => {
            failure.get_or_insert_with(|| "the robot was never seen".into());
            (false, Vec::new())
        }
    };
    if !done && failure.is_none() {
        failure = Some(format!(
            "not finished after {:.0} s",
            opts.max_time.as_secs_f64()
        ));
    }
    Ok(LiveReport {
        done,
        frames,
        commands_sent: brick.sent(),
        duration_s: t0.elapsed().as_secs_f64(),
        ball_m: [ball.x, ball.y],
        stops,
        failure,
    })
}
