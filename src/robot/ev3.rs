//! EV3 direct commands (LEGO firmware), byte for byte.
//!
//! Frame (PC → brick): `LEN u16 LE` (bytes after itself) · `CNT u16 LE` · `TYPE` (`0x00` reply
//! wanted, `0x80` no reply) · `HDR u16 LE = locals << 10 | globals` · bytecode. Reply: `LEN` ·
//! `CNT` · `0x02` ok / `0x04` error · the command's global memory (an error reply may carry it or
//! not). Parameters: LC0 (6-bit two's complement), LC1/LC2/LC4 (`0x81`/`0x82`/`0x83` + LE bytes),
//! LCS (`0x84` + bytes + `0x00`), GV0 (`0x60 | i`), GV1/GV2 (`0xE1`/`0xE2` + index), LV0/LV1 alike.
//! Constants always take the shortest form. Sources: LEGO's firmware source (`c_com.h`,
//! `bytecodes.h`), cross-checked against ev3-python3 and BrianPeek/legoev3, as collected in
//! `shared/docs/EV3_PROTOCOL.md`. Not supported: system commands (file transfer), USB HID.

use thiserror::Error;

/// Message type: direct command, reply wanted.
pub const DIRECT_REPLY: u8 = 0x00;
/// Message type: direct command, no reply.
pub const DIRECT_NO_REPLY: u8 = 0x80;
/// Reply status: success.
pub const REPLY_OK: u8 = 0x02;
/// Reply status: the command ran but failed.
pub const REPLY_ERROR: u8 = 0x04;
/// Largest frame the firmware buffers, length field included.
pub const MAX_FRAME: usize = 1024;

/// Opcodes used here (names as in LEGO's `bytecodes.h`).
pub mod op {
    /// opNOP.
    pub const NOP: u8 = 0x01;
    /// opUI_READ.
    pub const UI_READ: u8 = 0x81;
    /// opKEEP_ALIVE.
    pub const KEEP_ALIVE: u8 = 0x90;
    /// opSOUND.
    pub const SOUND: u8 = 0x94;
    /// opOUTPUT_RESET.
    pub const OUTPUT_RESET: u8 = 0xA2;
    /// opOUTPUT_STOP.
    pub const OUTPUT_STOP: u8 = 0xA3;
    /// opOUTPUT_POWER.
    pub const OUTPUT_POWER: u8 = 0xA4;
    /// opOUTPUT_SPEED.
    pub const OUTPUT_SPEED: u8 = 0xA5;
    /// opOUTPUT_START.
    pub const OUTPUT_START: u8 = 0xA6;
    /// opOUTPUT_POLARITY.
    pub const OUTPUT_POLARITY: u8 = 0xA7;
    /// opOUTPUT_READ.
    pub const OUTPUT_READ: u8 = 0xA8;
    /// opOUTPUT_TEST.
    pub const OUTPUT_TEST: u8 = 0xA9;
    /// opOUTPUT_READY.
    pub const OUTPUT_READY: u8 = 0xAA;
    /// opOUTPUT_STEP_POWER.
    pub const OUTPUT_STEP_POWER: u8 = 0xAC;
    /// opOUTPUT_TIME_POWER.
    pub const OUTPUT_TIME_POWER: u8 = 0xAD;
    /// opOUTPUT_STEP_SPEED.
    pub const OUTPUT_STEP_SPEED: u8 = 0xAE;
    /// opOUTPUT_TIME_SPEED.
    pub const OUTPUT_TIME_SPEED: u8 = 0xAF;
    /// opOUTPUT_STEP_SYNC.
    pub const OUTPUT_STEP_SYNC: u8 = 0xB0;
    /// opOUTPUT_TIME_SYNC.
    pub const OUTPUT_TIME_SYNC: u8 = 0xB1;
    /// opOUTPUT_CLR_COUNT.
    pub const OUTPUT_CLR_COUNT: u8 = 0xB2;
    /// opOUTPUT_GET_COUNT.
    pub const OUTPUT_GET_COUNT: u8 = 0xB3;
    /// opINPUT_DEVICE_LIST.
    pub const INPUT_DEVICE_LIST: u8 = 0x98;
    /// opINPUT_DEVICE.
    pub const INPUT_DEVICE: u8 = 0x99;
    /// opINPUT_READ.
    pub const INPUT_READ: u8 = 0x9A;
    /// opMOVE32_32.
    pub const MOVE32_32: u8 = 0x3A;
}

/// Output port bit field (NOS).
pub mod port {
    /// Port A (the gripper here).
    pub const A: u8 = 0x01;
    /// Port B (left wheel).
    pub const B: u8 = 0x02;
    /// Port C (right wheel).
    pub const C: u8 = 0x04;
    /// Port D.
    pub const D: u8 = 0x08;
}

/// Why a byte string is not a valid reply.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum Ev3DecodeError {
    /// Fewer bytes than the frame needs.
    #[error("reply truncated: expected {expected} bytes, got {actual}")]
    Truncated {
        /// Bytes needed.
        expected: usize,
        /// Bytes present.
        actual: usize,
    },
    /// The length field is impossible.
    #[error("reply length {0} out of range")]
    BadLength(usize),
    /// The counter is not the one sent.
    #[error("reply counter {received} does not match the command's {sent}")]
    CounterMismatch {
        /// Counter of the command.
        sent: u16,
        /// Counter in the reply.
        received: u16,
    },
    /// Unknown reply type byte.
    #[error("unknown reply type 0x{0:02X}")]
    UnknownType(u8),
    /// The brick answered with an error.
    #[error("the brick reported an error (reply type 0x04)")]
    ReplyError,
    /// The payload is not the size the command reserved.
    #[error("reply carries {actual} global bytes, expected {expected}")]
    WrongPayload {
        /// Globals reserved.
        expected: usize,
        /// Bytes carried.
        actual: usize,
    },
}

/// Why a command cannot be built.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum Ev3EncodeError {
    /// A value is out of its range.
    #[error("{what} = {value} out of range {min}..={max}")]
    OutOfRange {
        /// Which parameter.
        what: &'static str,
        /// Given value.
        value: i64,
        /// Smallest allowed.
        min: i64,
        /// Largest allowed.
        max: i64,
    },
    /// The frame would exceed the firmware's 1024-byte buffer.
    #[error("frame of {0} bytes exceeds 1024")]
    TooLong(usize),
}

/// A constant in the shortest form (LC0, LC1, LC2 or LC4).
pub fn lc(v: i32) -> Vec<u8> {
    if (-32..=31).contains(&v) {
        vec![(v as u8) & 0x3F]
    } else if (-128..=127).contains(&v) {
        vec![0x81, v as i8 as u8]
    } else if (-32768..=32767).contains(&v) {
        let b = (v as i16).to_le_bytes();
        vec![0x82, b[0], b[1]]
    } else {
        let b = v.to_le_bytes();
        vec![0x83, b[0], b[1], b[2], b[3]]
    }
}

/// A string constant (LCS).
pub fn lcs(s: &str) -> Vec<u8> {
    let mut v = vec![0x84];
    v.extend_from_slice(s.as_bytes());
    v.push(0);
    v
}

fn var(short: u8, long: u8, i: u16) -> Vec<u8> {
    if i < 32 {
        vec![short | i as u8]
    } else if i < 256 {
        vec![long | 0x01, i as u8]
    } else {
        let b = i.to_le_bytes();
        vec![long | 0x02, b[0], b[1]]
    }
}

/// A global variable reference (GV0, GV1 or GV2): reply byte `5 + i`.
pub fn gv(i: u16) -> Vec<u8> {
    var(0x60, 0xE0, i)
}

/// A local variable reference (LV0, LV1 or LV2).
pub fn lv(i: u16) -> Vec<u8> {
    var(0x40, 0xC0, i)
}

/// Decode one constant or variable operand: `(value, bytes used)` for constants.
pub fn decode_constant(b: &[u8]) -> Result<(i32, usize), Ev3DecodeError> {
    let first = *b.first().ok_or(Ev3DecodeError::Truncated {
        expected: 1,
        actual: 0,
    })?;
    if first & 0x80 == 0 {
        // Short constant: sign-extend 6 bits.
        let v = i32::from(((first << 2) as i8) >> 2);
        return Ok((v, 1));
    }
    let n = match first {
        0x81 => 1,
        0x82 => 2,
        0x83 => 4,
        _ => return Err(Ev3DecodeError::UnknownType(first)),
    };
    if b.len() < 1 + n {
        return Err(Ev3DecodeError::Truncated {
            expected: 1 + n,
            actual: b.len(),
        });
    }
    let v = match n {
        1 => i32::from(b[1] as i8),
        2 => i32::from(i16::from_le_bytes([b[1], b[2]])),
        _ => i32::from_le_bytes([b[1], b[2], b[3], b[4]]),
    };
    Ok((v, 1 + n))
}

/// A direct command under construction: bytecode plus its memory reservation.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct DirectCommand {
    /// Bytecode.
    pub ops: Vec<u8>,
    /// Global bytes reserved (the reply payload size).
    pub globals: u16,
    /// Local bytes reserved.
    pub locals: u8,
}

impl DirectCommand {
    /// Append raw operation bytes.
    pub fn push(&mut self, bytes: &[u8]) -> &mut Self {
        self.ops.extend_from_slice(bytes);
        self
    }

    /// Encode the whole frame with counter `cnt`.
    ///
    /// # Errors
    /// More than 1021 globals, 63 locals, or a frame over 1024 bytes.
    pub fn encode(&self, cnt: u16, reply: bool) -> Result<Vec<u8>, Ev3EncodeError> {
        if self.globals > 1019 {
            return Err(Ev3EncodeError::OutOfRange {
                what: "globals",
                value: i64::from(self.globals),
                min: 0,
                max: 1019,
            });
        }
        if self.locals > 63 {
            return Err(Ev3EncodeError::OutOfRange {
                what: "locals",
                value: i64::from(self.locals),
                min: 0,
                max: 63,
            });
        }
        let len = self.ops.len() + 5;
        if len + 2 > MAX_FRAME {
            return Err(Ev3EncodeError::TooLong(len + 2));
        }
        let hdr = (u16::from(self.locals) << 10) | self.globals;
        let mut f = Vec::with_capacity(len + 2);
        f.extend_from_slice(&(len as u16).to_le_bytes());
        f.extend_from_slice(&cnt.to_le_bytes());
        f.push(if reply { DIRECT_REPLY } else { DIRECT_NO_REPLY });
        f.extend_from_slice(&hdr.to_le_bytes());
        f.extend_from_slice(&self.ops);
        Ok(f)
    }
}

fn check(what: &'static str, v: i32, min: i32, max: i32) -> Result<i32, Ev3EncodeError> {
    if (min..=max).contains(&v) {
        Ok(v)
    } else {
        Err(Ev3EncodeError::OutOfRange {
            what,
            value: i64::from(v),
            min: i64::from(min),
            max: i64::from(max),
        })
    }
}

/// Typed builders for the operations the robot needs. LAYER is always 0 (one brick).
impl DirectCommand {
    /// A new empty command.
    pub fn new() -> Self {
        Self::default()
    }

    /// opOUTPUT_POWER: unregulated duty cycle −100..100 on the ports in `nos`.
    ///
    /// # Errors
    /// Power out of range.
    pub fn power(&mut self, nos: u8, power: i32) -> Result<&mut Self, Ev3EncodeError> {
        let p = check("power", power, -100, 100)?;
        self.push(&[op::OUTPUT_POWER, 0])
            .push(&lc(i32::from(nos)))
            .push(&lc(p));
        Ok(self)
    }

    /// opOUTPUT_SPEED: regulated speed −100..100.
    ///
    /// # Errors
    /// Speed out of range.
    pub fn speed(&mut self, nos: u8, speed: i32) -> Result<&mut Self, Ev3EncodeError> {
        let s = check("speed", speed, -100, 100)?;
        self.push(&[op::OUTPUT_SPEED, 0])
            .push(&lc(i32::from(nos)))
            .push(&lc(s));
        Ok(self)
    }

    /// opOUTPUT_START.
    pub fn start(&mut self, nos: u8) -> &mut Self {
        self.push(&[op::OUTPUT_START, 0]).push(&lc(i32::from(nos)))
    }

    /// opOUTPUT_STOP, braking (active hold) or coasting.
    pub fn stop(&mut self, nos: u8, brake: bool) -> &mut Self {
        self.push(&[op::OUTPUT_STOP, 0])
            .push(&lc(i32::from(nos)))
            .push(&lc(i32::from(brake)))
    }

    /// opOUTPUT_RESET.
    pub fn reset(&mut self, nos: u8) -> &mut Self {
        self.push(&[op::OUTPUT_RESET, 0]).push(&lc(i32::from(nos)))
    }

    /// opOUTPUT_TIME_POWER: ramp-up, constant and ramp-down times in ms, then brake or coast. The
    /// motor stops by itself when the time is over (used as a dead-man drive command).
    ///
    /// # Errors
    /// Power out of range or negative times.
    pub fn time_power(
        &mut self,
        nos: u8,
        power: i32,
        ms: [i32; 3],
        brake: bool,
    ) -> Result<&mut Self, Ev3EncodeError> {
        self.timed(op::OUTPUT_TIME_POWER, "power", nos, power, ms, brake)
    }

    /// opOUTPUT_TIME_SPEED (as [`Self::time_power`], regulated).
    ///
    /// # Errors
    /// Speed out of range or negative times.
    pub fn time_speed(
        &mut self,
        nos: u8,
        speed: i32,
        ms: [i32; 3],
        brake: bool,
    ) -> Result<&mut Self, Ev3EncodeError> {
        self.timed(op::OUTPUT_TIME_SPEED, "speed", nos, speed, ms, brake)
    }

    /// The shared layout of the TIME_* operations: LAYER, NOS, value, three times, BRAKE.
    fn timed(
        &mut self,
        opcode: u8,
        what: &'static str,
        nos: u8,
        value: i32,
        ms: [i32; 3],
        brake: bool,
    ) -> Result<&mut Self, Ev3EncodeError> {
        let v = check(what, value, -100, 100)?;
        for t in ms {
            check("time_ms", t, 0, i32::MAX)?;
        }
        self.push(&[opcode, 0])
            .push(&lc(i32::from(nos)))
            .push(&lc(v));
        for t in ms {
            self.push(&lc(t));
        }
        self.push(&lc(i32::from(brake)));
        Ok(self)
    }

    /// opOUTPUT_STEP_SYNC of two motors: speed, turn −200..200, steps (0 = until stopped).
    ///
    /// # Errors
    /// Speed or turn out of range.
    pub fn step_sync(
        &mut self,
        nos: u8,
        speed: i32,
        turn: i32,
        steps: i32,
        brake: bool,
    ) -> Result<&mut Self, Ev3EncodeError> {
        let s = check("speed", speed, -100, 100)?;
        let t = check("turn", turn, -200, 200)?;
        self.push(&[op::OUTPUT_STEP_SYNC, 0])
            .push(&lc(i32::from(nos)))
            .push(&lc(s))
            .push(&lc(t))
            .push(&lc(steps))
            .push(&lc(i32::from(brake)));
        Ok(self)
    }

    /// opOUTPUT_GET_COUNT of port number `no` (0 = A … 3 = D) into global `gvi` (i32).
    pub fn get_count(&mut self, no: u8, gvi: u16) -> &mut Self {
        self.push(&[op::OUTPUT_GET_COUNT, 0])
            .push(&lc(i32::from(no)))
            .push(&gv(gvi))
    }

    /// opUI_READ GET_VBATT (f32 volts) into global `gvi`.
    pub fn battery_voltage(&mut self, gvi: u16) -> &mut Self {
        self.push(&[op::UI_READ, 0x01]).push(&gv(gvi))
    }

    /// opUI_READ GET_LBATT (i8 percent) into global `gvi`.
    pub fn battery_level(&mut self, gvi: u16) -> &mut Self {
        self.push(&[op::UI_READ, 0x12]).push(&gv(gvi))
    }

    /// opSOUND TONE: volume 0..100, frequency Hz, duration ms.
    ///
    /// # Errors
    /// Values out of range.
    pub fn tone(
        &mut self,
        volume: i32,
        freq_hz: i32,
        ms: i32,
    ) -> Result<&mut Self, Ev3EncodeError> {
        let v = check("volume", volume, 0, 100)?;
        let f = check("frequency", freq_hz, 250, 10_000)?;
        let d = check("duration", ms, 0, 32_767)?;
        self.push(&[op::SOUND, 0x01])
            .push(&lc(v))
            .push(&lc(f))
            .push(&lc(d));
        Ok(self)
    }

    /// opKEEP_ALIVE: resets the sleep timer; writes the configured minutes (i8) to global `gvi`.
    pub fn keep_alive(&mut self, gvi: u16) -> &mut Self {
        self.push(&[op::KEEP_ALIVE]).push(&gv(gvi))
    }
}

/// A parsed reply.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Reply {
    /// Counter copied from the command.
    pub counter: u16,
    /// True for `0x02`.
    pub ok: bool,
    /// The global memory (may be empty on an error reply).
    pub globals: Vec<u8>,
}

impl Reply {
    /// An `i32` at global offset `i`.
    pub fn i32_at(&self, i: usize) -> Option<i32> {
        self.globals
            .get(i..i + 4)
            .map(|b| i32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    /// An `f32` at global offset `i`.
    pub fn f32_at(&self, i: usize) -> Option<f32> {
        self.globals
            .get(i..i + 4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    /// An `i8` at global offset `i`.
    pub fn i8_at(&self, i: usize) -> Option<i8> {
        self.globals.get(i).map(|&b| b as i8)
    }
}

/// Parse one complete reply frame (length field included).
///
/// # Errors
/// Truncated or malformed bytes, an unknown type.
pub fn decode_reply(frame: &[u8]) -> Result<Reply, Ev3DecodeError> {
    if frame.len() < 2 {
        return Err(Ev3DecodeError::Truncated {
            expected: 2,
            actual: frame.len(),
        });
    }
    let len = usize::from(u16::from_le_bytes([frame[0], frame[1]]));
    if !(3..=MAX_FRAME - 2).contains(&len) {
        return Err(Ev3DecodeError::BadLength(len));
    }
    if frame.len() < len + 2 {
        return Err(Ev3DecodeError::Truncated {
            expected: len + 2,
            actual: frame.len(),
        });
    }
    let counter = u16::from_le_bytes([frame[2], frame[3]]);
    let ok = match frame[4] {
        REPLY_OK => true,
        REPLY_ERROR => false,
        t => return Err(Ev3DecodeError::UnknownType(t)),
    };
    Ok(Reply {
        counter,
        ok,
        globals: frame[5..len + 2].to_vec(),
    })
}

/// Check a reply against the command it answers: counter, status, payload size (an error reply
/// may carry the globals or none).
///
/// # Errors
/// Counter mismatch, an error reply, or the wrong payload size.
pub fn check_reply(reply: &Reply, sent: u16, globals: u16) -> Result<(), Ev3DecodeError> {
    if reply.counter != sent {
        return Err(Ev3DecodeError::CounterMismatch {
            sent,
            received: reply.counter,
        });
    }
    if !reply.ok {
        return Err(Ev3DecodeError::ReplyError);
    }
    if reply.globals.len() != usize::from(globals) {
        return Err(Ev3DecodeError::WrongPayload {
            expected: usize::from(globals),
            actual: reply.globals.len(),
        });
    }
    Ok(())
}

/// Reassembles frames from a byte stream: read 2 bytes, then LEN more.
#[derive(Debug, Clone, Default)]
pub struct FrameReader {
    buf: Vec<u8>,
}

impl FrameReader {
    /// Add received bytes.
    pub fn extend(&mut self, bytes: &[u8]) {
        self.buf.extend_from_slice(bytes);
    }

    /// The next complete frame, if one has arrived.
    ///
    /// # Errors
    /// An impossible length (the stream is out of step; the buffer is cleared).
    pub fn next_frame(&mut self) -> Result<Option<Vec<u8>>, Ev3DecodeError> {
        if self.buf.len() < 2 {
            return Ok(None);
        }
        let len = usize::from(u16::from_le_bytes([self.buf[0], self.buf[1]]));
        if !(3..=MAX_FRAME - 2).contains(&len) {
            self.buf.clear();
            return Err(Ev3DecodeError::BadLength(len));
        }
        if self.buf.len() < len + 2 {
            return Ok(None);
        }
        Ok(Some(self.buf.drain(..len + 2).collect()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hex(s: &str) -> Vec<u8> {
        s.split_whitespace()
            .map(|b| u8::from_str_radix(b, 16).unwrap())
            .collect()
    }

    /// §3.2: every worked encoding.
    #[test]
    fn parameter_encodings() {
        let cases: [(i32, &str); 20] = [
            (0, "00"),
            (20, "14"),
            (31, "1F"),
            (-1, "3F"),
            (-5, "3B"),
            (-30, "22"),
            (-32, "20"),
            (32, "81 20"),
            (50, "81 32"),
            (-50, "81 CE"),
            (127, "81 7F"),
            (200, "82 C8 00"),
            (-200, "82 38 FF"),
            (440, "82 B8 01"),
            (1000, "82 E8 03"),
            (100_000, "83 A0 86 01 00"),
            (-100_000, "83 60 79 FE FF"),
            (15, "0F"),
            (60, "81 3C"),
            (360, "82 68 01"),
        ];
        for (v, want) in cases {
            assert_eq!(lc(v), hex(want), "LC of {v}");
            assert_eq!(
                decode_constant(&lc(v)).unwrap(),
                (v, hex(want).len()),
                "round trip {v}"
            );
        }
        assert_eq!(lcs("myEV3"), hex("84 6D 79 45 56 33 00"));
        assert_eq!(gv(0), hex("60"));
        assert_eq!(gv(4), hex("64"));
        assert_eq!(gv(8), hex("68"));
        assert_eq!(gv(40), hex("E1 28"));
        assert_eq!(gv(300), hex("E2 2C 01"));
        assert_eq!(lv(0), hex("40"));
        assert_eq!(lv(40), hex("C1 28"));
    }

    /// Every constant round-trips through its shortest encoding.
    #[test]
    fn constant_round_trip_sweep() {
        for v in (-70_000..70_000)
            .step_by(7)
            .chain([i32::MIN, i32::MAX, -32769, 32768, -129, 128])
        {
            let b = lc(v);
            assert_eq!(decode_constant(&b).unwrap(), (v, b.len()), "{v}");
        }
    }

    /// Short, garbage and wrong-counter inputs give typed errors, never a panic.
    #[test]
    fn malformed_replies_never_panic() {
        let mut state = 0x1234_5678u64;
        for n in 0..20_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let len = (state % 12) as usize;
            let bytes: Vec<u8> = (0..len).map(|k| (state >> (k * 5 % 56)) as u8).collect();
            let _ = decode_reply(&bytes);
            let mut fr = FrameReader::default();
            fr.extend(&bytes);
            let _ = fr.next_frame();
            if n % 1000 == 0 {
                let _ = decode_constant(&bytes);
            }
        }
        assert!(matches!(
            decode_reply(&[0x03]),
            Err(Ev3DecodeError::Truncated { .. })
        ));
        assert!(matches!(
            decode_reply(&hex("05 00 01 00 02 00")),
            Err(Ev3DecodeError::Truncated { .. })
        ));
        assert!(matches!(
            decode_reply(&hex("03 00 01 00 07")),
            Err(Ev3DecodeError::UnknownType(7))
        ));
        assert!(matches!(
            decode_reply(&hex("00 00")),
            Err(Ev3DecodeError::BadLength(0))
        ));
    }

    /// The stream reader splits frames that arrive in pieces and back to back.
    #[test]
    fn stream_reassembly() {
        let mut fr = FrameReader::default();
        let a = hex("03 00 2A 00 02");
        let b = hex("07 00 2B 00 02 01 00 00 00");
        let mut stream = a.clone();
        stream.extend(&b);
        fr.extend(&stream[..1]);
        assert_eq!(fr.next_frame().unwrap(), None);
        fr.extend(&stream[1..7]);
        assert_eq!(fr.next_frame().unwrap(), Some(a));
        assert_eq!(fr.next_frame().unwrap(), None);
        fr.extend(&stream[7..]);
        assert_eq!(fr.next_frame().unwrap(), Some(b));
    }

    /// Out-of-range arguments are refused.
    #[test]
    fn out_of_range_refused() {
        assert!(DirectCommand::new().power(port::B, 101).is_err());
        assert!(DirectCommand::new()
            .step_sync(port::B | port::C, 10, 201, 0, false)
            .is_err());
        let big = DirectCommand {
            ops: vec![0; 1100],
            globals: 0,
            locals: 0,
        };
        assert!(matches!(
            big.encode(0, false),
            Err(Ev3EncodeError::TooLong(_))
        ));
    }
}
