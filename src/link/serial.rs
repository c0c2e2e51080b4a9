//! The serial transport: a device path (an EV3 bound with `rfcomm bind`, or a pseudo-terminal)
//! opened in raw mode with a read timeout, and reconnect with exponential back-off.

use crate::backoff::Backoff;
use crate::robot::brick::{Brick, BrickError};
use serialport::{SerialPort, TTYPort};
use std::io::{Read, Write};
use std::time::Duration;
use thiserror::Error;

/// EV3 Bluetooth serial runs at any nominal rate; 115 200 is what tools use.
pub const BAUD: u32 = 115_200;

/// Why a serial link could not be opened.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum LinkError {
    /// No such device.
    #[error("no serial device at {0} (is the EV3 paired and bound with `rfcomm bind`?)")]
    NotFound(String),
    /// Another program holds the port.
    #[error("serial port {0} is busy (another program has it open)")]
    Busy(String),
    /// No permission.
    #[error("no permission to open {0} (add yourself to the `dialout` group)")]
    Permission(String),
    /// Anything else.
    #[error("cannot open {path}: {why}")]
    Other {
        /// The device path.
        path: String,
        /// The system's words.
        why: String,
    },
}

/// An open serial device: `Read + Write` with the timeout it was opened with.
#[derive(Debug)]
pub struct SerialLink {
    port: TTYPort,
    path: String,
}

impl SerialLink {
    /// The device path.
    pub fn path(&self) -> &str {
        &self.path
    }

    /// Change the read timeout.
    ///
    /// # Errors
    /// The system refused.
    pub fn set_timeout(&mut self, t: Duration) -> Result<(), LinkError> {
        self.port.set_timeout(t).map_err(|e| LinkError::Other {
            path: self.path.clone(),
            why: e.to_string(),
        })
    }
}

impl Read for SerialLink {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        self.port.read(buf)
    }
}

impl Write for SerialLink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.port.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.port.flush()
    }
}

/// Open `path` raw (no echo, no line discipline: `cfmakeraw`), exclusively, 8N1, with `timeout`
/// on reads.
///
/// # Errors
/// A [`LinkError`] that says what is wrong in words.
pub fn open_serial(path: &str, timeout: Duration) -> Result<SerialLink, LinkError> {
    let p = std::path::Path::new(path);
    if !p.exists() {
        return Err(LinkError::NotFound(path.to_string()));
    }
    match serialport::new(path, BAUD).timeout(timeout).open_native() {
        Ok(port) => Ok(SerialLink {
            port,
            path: path.to_string(),
        }),
        Err(e) => Err(classify(path, &e)),
    }
}

fn classify(path: &str, e: &serialport::Error) -> LinkError {
    use std::io::ErrorKind as K;
    let d = e.description.to_lowercase();
    match e.kind {
        serialport::ErrorKind::Io(K::NotFound) => LinkError::NotFound(path.to_string()),
        serialport::ErrorKind::Io(K::PermissionDenied) => LinkError::Permission(path.to_string()),
        _ if d.contains("busy")
            || d.contains("would block")
            || d.contains("resource temporarily") =>
        {
            LinkError::Busy(path.to_string())
        }
        serialport::ErrorKind::NoDevice if d.contains("lock") => LinkError::Busy(path.to_string()),
        serialport::ErrorKind::NoDevice => LinkError::NotFound(path.to_string()),
        _ if d.contains("permission") => LinkError::Permission(path.to_string()),
        _ if d.contains("not a typewriter") || d.contains("inappropriate ioctl") => {
            LinkError::Other {
                path: path.to_string(),
                why: "not a serial device".into(),
            }
        }
        _ => LinkError::Other {
            path: path.to_string(),
            why: e.description.clone(),
        },
    }
}

/// Open the brick on `path` and check it answers (a battery poll).
///
/// # Errors
/// Open errors in words, or the brick not answering.
pub fn connect(path: &str, timeout: Duration) -> Result<Brick<SerialLink>, String> {
    let link = open_serial(path, timeout).map_err(|e| e.to_string())?;
    let mut brick = Brick::new(link);
    match brick.battery() {
        Ok(_) => Ok(brick),
        Err(BrickError::Timeout) => Err(format!(
            "{path} opened but no EV3 answered within {} ms (is the brick on and paired?)",
            timeout.as_millis()
        )),
        Err(e) => Err(format!("{path}: {e}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_device_is_named() {
        let e = open_serial("/dev/ev3-not-here", Duration::from_millis(10)).unwrap_err();
        assert_eq!(e, LinkError::NotFound("/dev/ev3-not-here".into()));
        assert!(e.to_string().contains("rfcomm"));
        let e = open_serial("/etc/hostname", Duration::from_millis(10)).unwrap_err();
        assert!(
            matches!(e, LinkError::Other { .. } | LinkError::Permission(_)),
            "{e}"
        );
    }
}

/// A serial link that reopens its device after a failure: a write or read error drops the port,
/// and later calls try to reopen it, paced by [`Backoff`] (a Bluetooth link that went out of range
/// comes back as the same `/dev/rfcomm0`). Until then calls fail with `NotConnected`.
#[derive(Debug)]
pub struct ReconnectingLink {
    path: String,
    timeout: Duration,
    port: Option<SerialLink>,
    backoff: Backoff,
    epoch: std::time::Instant,
    /// Times the device was reopened after a failure.
    pub reconnects: u32,
    /// The last failure, in words.
    pub last_error: Option<String>,
}

impl ReconnectingLink {
    /// A link to `path` (opened on first use).
    pub fn new(path: &str, timeout: Duration) -> Self {
        Self {
            path: path.to_string(),
            timeout,
            port: None,
            backoff: Backoff::new(0.25, 4.0),
            epoch: std::time::Instant::now(),
            reconnects: 0,
            last_error: None,
        }
    }

    /// Whether the device is open now.
    pub fn is_open(&self) -> bool {
        self.port.is_some()
    }

    fn port(&mut self) -> std::io::Result<&mut SerialLink> {
        if self.port.is_none() {
            let now = self.epoch.elapsed().as_secs_f64();
            if !self.backoff.due(now) {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::NotConnected,
                    format!("{} is down; retrying", self.path),
                ));
            }
            match open_serial(&self.path, self.timeout) {
                Ok(p) => {
                    if self.backoff.failures > 0 || self.last_error.is_some() {
                        self.reconnects += 1;
                    }
                    self.backoff.succeeded();
                    self.port = Some(p);
                }
                Err(e) => {
                    self.backoff.failed(now);
                    self.last_error = Some(e.to_string());
                    return Err(std::io::Error::new(
                        std::io::ErrorKind::NotConnected,
                        e.to_string(),
                    ));
                }
            }
        }
        self.port
            .as_mut()
            .ok_or_else(|| std::io::Error::from(std::io::ErrorKind::NotConnected))
    }

    fn failed(&mut self, e: &std::io::Error) {
        // Timeouts are the protocol's business; anything else means the device is gone.
        if !matches!(
            e.kind(),
            std::io::ErrorKind::TimedOut
                | std::io::ErrorKind::WouldBlock
                | std::io::ErrorKind::Interrupted
        ) {
            self.port = None;
            self.last_error = Some(e.to_string());
        }
    }
}

impl Read for ReconnectingLink {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let r = self.port()?.read(buf);
        if let Err(e) = &r {
            self.failed(e);
        }
        r
    }
}

impl Write for ReconnectingLink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let r = self.port()?.write(buf);
        if let Err(e) = &r {
            self.failed(e);
        }
        r
    }
    fn flush(&mut self) -> std::io::Result<()> {
        let r = self.port()?.flush();
        if let Err(e) = &r {
            self.failed(e);
        }
        r
    }
}
