//! A typed EV3 brick over any byte stream, and a simulated brick that speaks the same protocol.
//!
//! [`Brick`] knows nothing of Bluetooth: it writes frames into a `Read + Write` stream, counts
//! messages, reassembles replies from the stream and matches them by counter. The serial port
//! (`/dev/rfcomm0`) or a pseudo-terminal is opened at the edge and passed in.

use super::ev3::{
    check_reply, decode_constant, decode_reply, port, DirectCommand, Ev3DecodeError,
    Ev3EncodeError, FrameReader, Reply, DIRECT_NO_REPLY, REPLY_ERROR, REPLY_OK,
};
use std::io::{ErrorKind, Read, Write};
use thiserror::Error;

/// What went wrong talking to a brick.
#[derive(Debug, Error)]
pub enum BrickError {
    /// The stream failed (link lost, port closed).
    #[error("link error: {0}")]
    Io(#[from] std::io::Error),
    /// No reply in time.
    #[error("no reply from the brick in time")]
    Timeout,
    /// A reply that does not decode or does not match.
    #[error("bad reply: {0}")]
    Decode(#[from] Ev3DecodeError),
    /// A command that cannot be encoded.
    #[error("bad command: {0}")]
    Encode(#[from] Ev3EncodeError),
}

/// Battery state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Battery {
    /// Volts.
    pub volts: f32,
    /// Percent.
    pub percent: i8,
}

/// An EV3 brick on a byte stream: left wheel on B, right wheel on C, gripper on A.
#[derive(Debug)]
pub struct Brick<T: Read + Write> {
    io: T,
    counter: u16,
    sent: u64,
    reader: FrameReader,
}

impl<T: Read + Write> Brick<T> {
    /// Wrap a stream.
    pub fn new(io: T) -> Self {
        Self {
            io,
            counter: 0,
            sent: 0,
            reader: FrameReader::default(),
        }
    }

    /// The stream.
    pub fn get_mut(&mut self) -> &mut T {
        &mut self.io
    }

    /// Frames written so far.
    pub fn sent(&self) -> u64 {
        self.sent
    }

    fn next_counter(&mut self) -> u16 {
        self.sent += 1;
        // Counts 1..=65535 and wraps to 1, as ev3-python3 does.
        self.counter = if self.counter == u16::MAX {
            1
        } else {
            self.counter + 1
        };
        self.counter
    }

    /// Send a command that wants no reply.
    ///
    /// # Errors
    /// Encoding or link errors.
    pub fn send(&mut self, cmd: &DirectCommand) -> Result<(), BrickError> {
        let c = self.next_counter();
        let frame = cmd.encode(c, false)?;
        self.io.write_all(&frame)?;
        self.io.flush()?;
        Ok(())
    }

    /// Send a command and wait for its reply (replies to older commands are skipped).
    ///
    /// # Errors
    /// Link errors, timeouts (the stream's read timeout), or a bad or error reply.
    pub fn request(&mut self, cmd: &DirectCommand) -> Result<Reply, BrickError> {
        let c = self.next_counter();
        let frame = cmd.encode(c, true)?;
        self.io.write_all(&frame)?;
        self.io.flush()?;
        let mut buf = [0u8; 256];
        loop {
            while let Some(f) = self.reader.next_frame()? {
                let r = decode_reply(&f)?;
                if r.counter == c {
                    check_reply(&r, c, cmd.globals)?;
                    return Ok(r);
                }
            }
            match self.io.read(&mut buf) {
                Ok(0) => {
                    return Err(BrickError::Io(std::io::Error::new(
                        ErrorKind::UnexpectedEof,
                        "the brick closed the link",
                    )))
                }
                Ok(n) => self.reader.extend(&buf[..n]),
                Err(e) if matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::WouldBlock) => {
                    return Err(BrickError::Timeout)
                }
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e) => return Err(BrickError::Io(e)),
            }
        }
    }

    /// Wheel powers −100..100: POWER B, POWER C, START B|C in one no-reply frame.
    ///
    /// # Errors
    /// Out-of-range powers or link errors.
    pub fn drive(&mut self, left: i32, right: i32) -> Result<(), BrickError> {
        let mut c = DirectCommand::new();
        c.power(port::B, left)?
            .power(port::C, right)?
            .start(port::B | port::C);
        self.send(&c)
    }

    /// Dead-man drive: each wheel runs at its power for `ms` and then stops by itself, so the
    /// robot stops even if the program dies. Refresh every control cycle.
    ///
    /// # Errors
    /// Out-of-range values or link errors.
    pub fn drive_for(&mut self, left: i32, right: i32, ms: i32) -> Result<(), BrickError> {
        let mut c = DirectCommand::new();
        c.time_power(port::B, left, [0, ms, 0], false)?.time_power(
            port::C,
            right,
            [0, ms, 0],
            false,
        )?;
        self.send(&c)
    }

    /// Stop both wheels (brake = active hold, else coast).
    ///
    /// # Errors
    /// Link errors.
    pub fn stop(&mut self, brake: bool) -> Result<(), BrickError> {
        let mut c = DirectCommand::new();
        c.stop(port::B | port::C, brake);
        self.send(&c)
    }

    /// Close (positive power) or open the gripper on port A with a timed move.
    ///
    /// # Errors
    /// Out-of-range values or link errors.
    pub fn gripper(&mut self, close: bool, power: i32, ms: i32) -> Result<(), BrickError> {
        let mut c = DirectCommand::new();
        c.time_power(
            port::A,
            if close { power } else { -power },
            [0, ms, 0],
            true,
        )?;
        self.send(&c)
    }

    /// Battery voltage and level (replied: also supervises the link).
    ///
    /// # Errors
    /// Link errors or a bad reply.
    pub fn battery(&mut self) -> Result<Battery, BrickError> {
        let mut c = DirectCommand {
            globals: 5,
            ..DirectCommand::default()
        };
        c.battery_voltage(0).battery_level(4);
        let r = self.request(&c)?;
        Ok(Battery {
            volts: r.f32_at(0).unwrap_or(f32::NAN),
            percent: r.i8_at(4).unwrap_or(-1),
        })
    }

    /// Tacho counts (degrees) of the left (B) and right (C) wheels.
    ///
    /// # Errors
    /// Link errors or a bad reply.
    pub fn tacho(&mut self) -> Result<(i32, i32), BrickError> {
        let mut c = DirectCommand {
            globals: 8,
            ..DirectCommand::default()
        };
        c.get_count(1, 0).get_count(2, 4);
        let r = self.request(&c)?;
        Ok((r.i32_at(0).unwrap_or(0), r.i32_at(4).unwrap_or(0)))
    }

    /// A short tone with a reply: the connection test.
    ///
    /// # Errors
    /// Link errors or a bad reply.
    pub fn beep(&mut self) -> Result<(), BrickError> {
        let mut c = DirectCommand::new();
        c.tone(2, 1000, 200)?;
        self.request(&c).map(|_| ())
    }
}

/// A simulated EV3: decodes the frames it is sent, executes the motor, battery, tone and
/// keep-alive operations, and answers like the firmware. Time is the caller's: call
/// [`SimBrick::advance`] with the elapsed milliseconds.
#[derive(Debug, Clone, Default)]
pub struct SimBrick {
    reader: FrameReader,
    out: Vec<u8>,
    /// Power of each output A..D, −100..100, while running.
    pub power: [i32; 4],
    /// Whether each output is running.
    pub running: [bool; 4],
    /// Remaining time of a timed move per output, ms (None = until told otherwise).
    pub timer_ms: [Option<f64>; 4],
    /// Tacho counts per output, degrees (advanced by the owner's motor model).
    pub tacho: [i32; 4],
    /// Frames received.
    pub frames: usize,
    /// Tones played.
    pub tones: usize,
}

impl SimBrick {
    /// Feed bytes the PC wrote.
    pub fn receive(&mut self, bytes: &[u8]) {
        self.reader.extend(bytes);
        while let Ok(Some(f)) = self.reader.next_frame() {
            self.frames += 1;
            self.execute(&f);
        }
    }

    /// Take the bytes the brick has to send.
    pub fn take_output(&mut self) -> Vec<u8> {
        std::mem::take(&mut self.out)
    }

    /// Let `ms` pass: timed moves run out.
    pub fn advance(&mut self, ms: f64) {
        for k in 0..4 {
            if let Some(t) = self.timer_ms[k] {
                let left = t - ms;
                if left <= 0.0 {
                    self.timer_ms[k] = None;
                    self.running[k] = false;
                    self.power[k] = 0;
                } else {
                    self.timer_ms[k] = Some(left);
                }
            }
        }
    }

    /// Effective power of output `k` (0 when stopped).
    pub fn output_power(&self, k: usize) -> i32 {
        if self.running[k] {
            self.power[k]
        } else {
            0
        }
    }

    fn execute(&mut self, f: &[u8]) {
        if f.len() < 7 {
            return;
        }
        let cnt = [f[2], f[3]];
        let kind = f[4];
        let hdr = u16::from_le_bytes([f[5], f[6]]);
        let globals = usize::from(hdr & 0x3FF);
        let mut g = vec![0u8; globals];
        let ok = self.run_ops(&f[7..], &mut g).is_some();
        if kind & DIRECT_NO_REPLY != 0 {
            return;
        }
        let len = (3 + g.len()) as u16;
        self.out.extend_from_slice(&len.to_le_bytes());
        self.out.extend_from_slice(&cnt);
        self.out.push(if ok { REPLY_OK } else { REPLY_ERROR });
        self.out.extend_from_slice(&g);
    }

    fn run_ops(&mut self, mut ops: &[u8], g: &mut [u8]) -> Option<()> {
        fn konst(ops: &mut &[u8]) -> Option<i32> {
            let (v, n) = decode_constant(ops).ok()?;
            *ops = &ops[n..];
            Some(v)
        }
        fn global(ops: &mut &[u8]) -> Option<usize> {
            let b = *ops.first()?;
            let (i, n) = match b {
                0x60..=0x7F => (usize::from(b & 0x1F), 1),
                0xE1 => (usize::from(*ops.get(1)?), 2),
                0xE2 => (
                    usize::from(u16::from_le_bytes([*ops.get(1)?, *ops.get(2)?])),
                    3,
                ),
                _ => return None,
            };
            *ops = &ops[n..];
            Some(i)
        }
        fn put(g: &mut [u8], i: usize, bytes: &[u8]) -> Option<()> {
            g.get_mut(i..i + bytes.len())?.copy_from_slice(bytes);
            Some(())
        }
        while let Some((&opc, rest)) = ops.split_first() {
            ops = rest;
            match opc {
                0x01 => {}
                0xA3 => {
                    let (_, nos, _brake) = (konst(&mut ops)?, konst(&mut ops)?, konst(&mut ops)?);
                    for k in 0..4 {
                        if nos & (1 << k) != 0 {
                            self.running[k] = false;
                            self.power[k] = 0;
                            self.timer_ms[k] = None;
                        }
                    }
                }
                0xA4 | 0xA5 => {
                    let (_, nos, p) = (konst(&mut ops)?, konst(&mut ops)?, konst(&mut ops)?);
                    for k in 0..4 {
                        if nos & (1 << k) != 0 {
                            self.power[k] = p.clamp(-100, 100);
                            self.timer_ms[k] = None;
                        }
                    }
                }
                0xA6 => {
                    let (_, nos) = (konst(&mut ops)?, konst(&mut ops)?);
                    for k in 0..4 {
                        if nos & (1 << k) != 0 {
                            self.running[k] = true;
                        }
                    }
                }
                0xA2 | 0xB2 => {
                    let (_, _nos) = (konst(&mut ops)?, konst(&mut ops)?);
                }
                0xAD | 0xAF => {
                    let (_, nos, p) = (konst(&mut ops)?, konst(&mut ops)?, konst(&mut ops)?);
                    let (t1, t2, t3) = (konst(&mut ops)?, konst(&mut ops)?, konst(&mut ops)?);
                    let _brake = konst(&mut ops)?;
                    for k in 0..4 {
                        if nos & (1 << k) != 0 {
                            self.power[k] = p.clamp(-100, 100);
                            self.running[k] = true;
                            self.timer_ms[k] = Some(f64::from(t1 + t2 + t3));
                        }
                    }
                }
                0xB3 => {
                    let (_, no) = (konst(&mut ops)?, konst(&mut ops)?);
                    let i = global(&mut ops)?;
                    let v = *self.tacho.get(usize::try_from(no).ok()?)?;
                    put(g, i, &v.to_le_bytes())?;
                }
                0x81 => {
                    let sub = *ops.first()?;
                    ops = &ops[1..];
                    let i = global(&mut ops)?;
                    match sub {
                        0x01 => put(g, i, &7.9f32.to_le_bytes())?,
                        0x02 => put(g, i, &0.2f32.to_le_bytes())?,
                        0x12 => put(g, i, &[90])?,
                        _ => return None,
                    }
                }
                0x94 => {
                    let sub = *ops.first()?;
                    ops = &ops[1..];
                    if sub == 0x01 {
                        let (_v, _f, _d) = (konst(&mut ops)?, konst(&mut ops)?, konst(&mut ops)?);
                        self.tones += 1;
                    }
                }
                0x90 => {
                    let i = global(&mut ops)?;
                    put(g, i, &[30])?;
                }
                _ => return None,
            }
        }
        Some(())
    }
}

/// The far side of a brick link as the simulator needs it: the motor outputs, the clock, and a
/// switch that cuts the radio.
pub trait BrickSide {
    /// Effective power of outputs A–D (0 when stopped).
    fn outputs(&self) -> [i32; 4];
    /// Let `ms` of simulated time pass on the brick (timed moves run out) and set its tacho counts.
    fn advance(&self, ms: f64, tacho_deg: [i32; 4]);
    /// Frames the brick has executed.
    fn frames(&self) -> usize;
    /// Wait (in real time) until the brick has executed `frames` frames; false on timeout.
    fn sync(&self, frames: usize) -> bool;
    /// Cut or restore the radio link.
    fn set_cut(&self, cut: bool);
}

/// An in-memory byte link to a [`SimBrick`], with fault switches for tests.
#[derive(Debug, Default)]
pub struct SimLink {
    /// The brick at the other end.
    pub brick: SimBrick,
    /// Bytes the brick has sent that the PC has not read yet.
    pub pending: Vec<u8>,
    /// When true, writes fail as a dropped link does.
    pub cut: bool,
    /// When true, a stale reply with another counter arrives before the next real one.
    pub garbage_first: bool,
}

impl Write for SimLink {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        if self.cut {
            return Err(std::io::Error::new(ErrorKind::BrokenPipe, "link cut"));
        }
        self.brick.receive(b);
        if self.garbage_first {
            self.pending.extend_from_slice(&[3, 0, 0xEE, 0xEE, 2]);
            self.garbage_first = false;
        }
        self.pending.extend(self.brick.take_output());
        Ok(b.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Read for SimLink {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        if self.pending.is_empty() {
            return Err(std::io::Error::new(ErrorKind::TimedOut, "no data"));
        }
        // Deliver in small pieces, as a serial line may.
        let n = out.len().min(self.pending.len()).min(3);
        out[..n].copy_from_slice(&self.pending[..n]);
        self.pending.drain(..n);
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn link() -> SimLink {
        SimLink::default()
    }

    /// Drive, stop, battery, tacho and beep through the simulated brick.
    #[test]
    fn typed_api_round_trip() {
        let mut b = Brick::new(link());
        b.drive(40, -20).unwrap();
        assert_eq!(b.get_mut().brick.output_power(1), 40);
        assert_eq!(b.get_mut().brick.output_power(2), -20);
        b.stop(false).unwrap();
        assert_eq!(b.get_mut().brick.output_power(1), 0);
        let bat = b.battery().unwrap();
        assert!((bat.volts - 7.9).abs() < 1e-6 && bat.percent == 90);
        b.get_mut().brick.tacho = [0, 1234, -56, 0];
        assert_eq!(b.tacho().unwrap(), (1234, -56));
        b.beep().unwrap();
        assert_eq!(b.get_mut().brick.tones, 1);
    }

    /// The dead-man drive stops the wheels by itself when it is not refreshed.
    #[test]
    fn dead_man_drive_times_out() {
        let mut b = Brick::new(link());
        b.drive_for(50, 50, 150).unwrap();
        b.get_mut().brick.advance(100.0);
        assert_eq!(
            b.get_mut().brick.output_power(1),
            50,
            "still running at 100 ms"
        );
        b.drive_for(50, 50, 150).unwrap();
        b.get_mut().brick.advance(140.0);
        assert_eq!(b.get_mut().brick.output_power(2), 50, "refreshed");
        b.get_mut().brick.advance(20.0);
        assert_eq!(
            b.get_mut().brick.output_power(1),
            0,
            "stopped 150 ms after the last refresh"
        );
        assert_eq!(b.get_mut().brick.output_power(2), 0);
    }

    /// Stale replies are skipped; a cut link and a silent brick are typed errors.
    #[test]
    fn link_faults() {
        let mut l = link();
        l.garbage_first = true;
        let mut b = Brick::new(l);
        assert!(b.battery().is_ok(), "stale reply skipped");
        b.get_mut().cut = true;
        assert!(matches!(b.drive(10, 10), Err(BrickError::Io(_))));
        let mut silent = Brick::new(link());
        // An unknown opcode makes the simulated brick answer with an error reply.
        let c = DirectCommand {
            ops: vec![0xFF],
            globals: 0,
            locals: 0,
        };
        assert!(matches!(
            silent.request(&c),
            Err(BrickError::Decode(Ev3DecodeError::ReplyError))
        ));
        silent.get_mut().pending.clear();
        // No-reply command then a read with nothing pending: timeout.
        let mut b2 = Brick::new(link());
        b2.send(&DirectCommand {
            ops: vec![0x01],
            globals: 0,
            locals: 0,
        })
        .unwrap();
        let mut buf = [0u8; 4];
        assert!(
            b2.get_mut().read(&mut buf).is_err(),
            "no reply to a no-reply command"
        );
    }

    /// The counter wraps from 65535 to 1.
    #[test]
    fn counter_wraps() {
        let mut b = Brick::new(link());
        b.counter = u16::MAX - 1;
        assert_eq!(b.next_counter(), u16::MAX);
        assert_eq!(b.next_counter(), 1);
    }
}
