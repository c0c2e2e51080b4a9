//! The simulated EV3 on a pseudo-terminal: a thread owns the master side and speaks the EV3
//! protocol through [`SimBrick`]; the program under test opens the slave path with the same serial
//! code it uses for `/dev/rfcomm0`. The motor model and the clock belong to whoever drives the
//! simulation (it reads the brick's outputs and calls [`SimBrick::advance`]).

use crate::robot::brick::SimBrick;
use serialport::{SerialPort, TTYPort};
use std::io::{ErrorKind, Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// A simulated brick served on a pty.
#[derive(Debug)]
pub struct PtyBrick {
    path: String,
    state: Arc<Mutex<SimBrick>>,
    cut: Arc<AtomicBool>,
    quit: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl PtyBrick {
    /// Create the pty pair and start the brick thread (`ev3-sim`).
    ///
    /// # Errors
    /// The system has no free pseudo-terminal.
    pub fn spawn() -> std::io::Result<Self> {
        let (mut master, slave) =
            TTYPort::pair().map_err(|e| std::io::Error::other(e.description))?;
        let path = slave
            .name()
            .ok_or_else(|| std::io::Error::other("the pty slave has no name"))?;
        master
            .set_timeout(Duration::from_millis(2))
            .map_err(|e| std::io::Error::other(e.description))?;
        // The client opens the slave by name; until it does, reads of the master fail (EIO) and
        // the thread waits.
        drop(slave);
        let state = Arc::new(Mutex::new(SimBrick::default()));
        let cut = Arc::new(AtomicBool::new(false));
        let quit = Arc::new(AtomicBool::new(false));
        let (st, c, q) = (state.clone(), cut.clone(), quit.clone());
        let thread = std::thread::Builder::new()
            .name("ev3-sim".into())
            .spawn(move || serve(master, &st, &c, &q))?;
        Ok(Self {
            path,
            state,
            cut,
            quit,
            thread: Some(thread),
        })
    }

    /// The device path to open (`/dev/pts/N`).
    pub fn path(&self) -> &str {
        &self.path
    }

    /// The brick's state (motor outputs, timers, tacho counts).
    pub fn brick(&self) -> MutexGuard<'_, SimBrick> {
        self.state
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The shared state, for a model thread.
    pub fn shared(&self) -> Arc<Mutex<SimBrick>> {
        self.state.clone()
    }

    /// Cut the radio link (bytes are lost both ways) or restore it.
    pub fn set_cut(&self, cut: bool) {
        self.cut.store(cut, Ordering::SeqCst);
    }

    /// Whether the link is cut.
    pub fn is_cut(&self) -> bool {
        self.cut.load(Ordering::SeqCst)
    }

    /// Wait until the brick has executed `frames` frames in all; false after `timeout`.
    pub fn wait_frames(&self, frames: usize, timeout: Duration) -> bool {
        let t0 = Instant::now();
        loop {
            if self.brick().frames >= frames {
                return true;
            }
            if t0.elapsed() > timeout {
                return false;
            }
            std::thread::sleep(Duration::from_micros(50));
        }
    }
}

impl crate::robot::brick::BrickSide for PtyBrick {
    fn outputs(&self) -> [i32; 4] {
        let b = self.brick();
        [0, 1, 2, 3].map(|k| b.output_power(k))
    }

    fn advance(&self, ms: f64, tacho_deg: [i32; 4]) {
        let mut b = self.brick();
        b.advance(ms);
        b.tacho = tacho_deg;
    }

    fn frames(&self) -> usize {
        self.brick().frames
    }

    fn sync(&self, frames: usize) -> bool {
        self.wait_frames(frames, Duration::from_secs(2))
    }

    fn set_cut(&self, cut: bool) {
        PtyBrick::set_cut(self, cut);
    }
}

impl Drop for PtyBrick {
    fn drop(&mut self) {
        self.quit.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn serve(mut master: TTYPort, state: &Mutex<SimBrick>, cut: &AtomicBool, quit: &AtomicBool) {
    let mut buf = [0u8; 512];
    while !quit.load(Ordering::SeqCst) {
        match master.read(&mut buf) {
            Ok(0) => std::thread::sleep(Duration::from_millis(1)),
            Ok(n) => {
                if cut.load(Ordering::SeqCst) {
                    continue;
                }
                let out = {
                    let mut b = state
                        .lock()
                        .unwrap_or_else(std::sync::PoisonError::into_inner);
                    b.receive(&buf[..n]);
                    b.take_output()
                };
                if !out.is_empty() && master.write_all(&out).is_err() {
                    std::thread::sleep(Duration::from_millis(1));
                }
            }
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
                ) => {}
            // The client closed its side (EIO on Linux): wait for it to come back.
            Err(_) => std::thread::sleep(Duration::from_millis(2)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::link::serial::{open_serial, LinkError};
    use crate::robot::brick::{Brick, BrickError};

    /// A link whose device appears late (the brick switched on after the app) connects by itself
    /// once it is there, paced by the back-off.
    #[test]
    fn reconnecting_link_waits_for_the_device() {
        use crate::link::serial::ReconnectingLink;
        let sim = PtyBrick::spawn().unwrap();
        let dir = std::env::temp_dir().join(format!("ballboy-link-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let name = dir.join("rfcomm0");
        let _ = std::fs::remove_file(&name);
        let mut brick = Brick::new(ReconnectingLink::new(
            name.to_str().unwrap(),
            Duration::from_millis(200),
        ));
        assert!(brick.beep().is_err(), "no device yet");
        assert!(brick
            .get_mut()
            .last_error
            .as_deref()
            .is_some_and(|e| e.contains("no serial device")));
        std::os::unix::fs::symlink(sim.path(), &name).unwrap();
        let t0 = Instant::now();
        while brick.beep().is_err() {
            assert!(t0.elapsed() < Duration::from_secs(3), "reconnected");
            std::thread::sleep(Duration::from_millis(20));
        }
        assert!(brick.get_mut().is_open());
        assert_eq!(brick.get_mut().reconnects, 1);
        assert!(sim.wait_frames(1, Duration::from_secs(1)));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Over the pty with the serial code: tone, drive, battery, tacho; a second open is refused as
    /// busy; a cut link times out; the link comes back.
    #[test]
    fn brick_over_a_pty() {
        let sim = PtyBrick::spawn().unwrap();
        let link = open_serial(sim.path(), Duration::from_millis(200)).unwrap();
        let mut brick = Brick::new(link);
        brick.beep().unwrap();
        assert_eq!(sim.brick().tones, 1);
        brick.drive(40, -40).unwrap();
        assert!(sim.wait_frames(2, Duration::from_secs(2)));
        assert_eq!(sim.brick().output_power(1), 40);
        assert_eq!(sim.brick().output_power(2), -40);
        sim.brick().tacho[1] = 720;
        assert_eq!(brick.tacho().unwrap().0, 720);
        assert!(brick.battery().unwrap().percent > 0);
        let busy = open_serial(sim.path(), Duration::from_millis(50)).unwrap_err();
        assert_eq!(busy, LinkError::Busy(sim.path().to_string()), "{busy}");
        sim.set_cut(true);
        assert!(matches!(brick.battery(), Err(BrickError::Timeout)));
        sim.set_cut(false);
        // Stale bytes from the cut are gone; the next poll answers.
        assert!(brick.battery().is_ok());
        brick.stop(true).unwrap();
        // Six frames reached the brick (the one sent while cut was lost).
        assert!(sim.wait_frames(6, Duration::from_secs(2)));
        assert_eq!(sim.brick().frames, 6);
        assert_eq!(sim.brick().output_power(1), 0);
    }
}
