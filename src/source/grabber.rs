//! A named thread that pulls frames from a source as fast as it gives them and keeps the newest,
//! so the UI thread never blocks on a camera: it takes a still on demand or the latest frame for
//! tracking. Errors and reconnects are sent as events.

use super::{open, FrameSource, SourceError, SourceSpec};
use image::RgbImage;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, Receiver};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// What the grabber reports.
#[derive(Debug, Clone, PartialEq)]
pub enum SourceEvent {
    /// The source opened.
    Opened(String),
    /// A frame failed (the source keeps trying when it can).
    Error(String),
    /// The source ended or failed for good.
    Finished(String),
}

/// The newest frame and its number.
#[derive(Debug, Clone)]
pub struct Latest {
    /// Frames received so far (this one's number).
    pub number: u64,
    /// The frame.
    pub frame: Arc<RgbImage>,
    /// When it arrived.
    pub at: Instant,
}

/// A running grabber.
#[derive(Debug)]
pub struct FrameGrabber {
    latest: Arc<Mutex<Option<Latest>>>,
    events: Receiver<SourceEvent>,
    quit: Arc<AtomicBool>,
    ended: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

/// A [`FrameSource`] that follows a grabber from another thread: each call waits for a frame
/// newer than the last one it gave (the robot loop uses it while the UI keeps showing the same
/// frames). It ends when the grabber's source ends, and fails when no new frame comes for
/// `stall`.
#[derive(Debug, Clone)]
pub struct GrabbedFrames {
    latest: Arc<Mutex<Option<Latest>>>,
    ended: Arc<AtomicBool>,
    last: u64,
    stall: Duration,
    name: String,
}

impl FrameSource for GrabbedFrames {
    fn next_frame(&mut self) -> Result<RgbImage, SourceError> {
        let t0 = Instant::now();
        loop {
            let newest = self
                .latest
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .as_ref()
                .filter(|l| l.number > self.last)
                .map(|l| (l.number, Arc::clone(&l.frame)));
            if let Some((n, f)) = newest {
                self.last = n;
                return Ok(Arc::unwrap_or_clone(f));
            }
            if self.ended.load(Ordering::SeqCst) {
                return Err(SourceError::End);
            }
            if t0.elapsed() >= self.stall {
                return Err(SourceError::Stalled(self.stall.as_millis() as u64));
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }

    fn describe(&self) -> String {
        self.name.clone()
    }
}

impl FrameGrabber {
    /// Open `spec` on a thread named `source`; `wake` is called after every frame and event (the
    /// app passes `request_repaint`).
    pub fn spawn(spec: SourceSpec, wake: impl Fn() + Send + 'static) -> Self {
        let latest: Arc<Mutex<Option<Latest>>> = Arc::new(Mutex::new(None));
        let quit = Arc::new(AtomicBool::new(false));
        let ended = Arc::new(AtomicBool::new(false));
        let (tx, events) = channel();
        let (l, q, end) = (latest.clone(), quit.clone(), ended.clone());
        let thread = std::thread::Builder::new()
            .name("source".into())
            .spawn(move || {
                // Whatever way the thread leaves, followers learn that no frame will come.
                struct Ended(Arc<AtomicBool>);
                impl Drop for Ended {
                    fn drop(&mut self) {
                        self.0.store(true, Ordering::SeqCst);
                    }
                }
                let _ended = Ended(end);
                let mut src = match open(&spec) {
                    Ok(s) => s,
                    Err(e) => {
                        let _ = tx.send(SourceEvent::Finished(e.to_string()));
                        wake();
                        return;
                    }
                };
                let _ = tx.send(SourceEvent::Opened(src.describe()));
                wake();
                let mut n = 0u64;
                while !q.load(Ordering::SeqCst) {
                    match src.next_frame() {
                        Ok(f) => {
                            n += 1;
                            *l.lock().unwrap_or_else(std::sync::PoisonError::into_inner) =
                                Some(Latest {
                                    number: n,
                                    frame: Arc::new(f),
                                    at: Instant::now(),
                                });
                        }
                        Err(SourceError::Decode { what, why }) => {
                            let _ =
                                tx.send(SourceEvent::Error(format!("cannot decode {what}: {why}")));
                        }
                        Err(e) => {
                            let _ = tx.send(SourceEvent::Finished(e.to_string()));
                            wake();
                            return;
                        }
                    }
                    wake();
                }
            })
            .ok();
        Self {
            latest,
            events,
            quit,
            ended,
            thread,
        }
    }

    /// A source that follows this grabber's frames from its newest one on (older frames are
    /// skipped), called `name`; it fails when no new frame comes for `stall`.
    pub fn follow(&self, name: &str, stall: Duration) -> GrabbedFrames {
        GrabbedFrames {
            latest: Arc::clone(&self.latest),
            ended: Arc::clone(&self.ended),
            last: self.latest().map_or(0, |l| l.number.saturating_sub(1)),
            stall,
            name: name.to_string(),
        }
    }

    /// The newest frame.
    pub fn latest(&self) -> Option<Latest> {
        self.latest
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .clone()
    }

    /// Events since the last call.
    pub fn events(&self) -> Vec<SourceEvent> {
        self.events.try_iter().collect()
    }
}

impl Drop for FrameGrabber {
    fn drop(&mut self) {
        self.quit.store(true, Ordering::SeqCst);
        // A blocking read may take a while to return; do not wait for it on the UI thread.
        if let Some(t) = self.thread.take() {
            if t.is_finished() {
                let _ = t.join();
            }
        }
    }
}
