//! The EV3 direct-command encoder and decoder against every frame and reply worked in the
//! protocol notes (`../shared/docs/EV3_PROTOCOL.md`): golden bytes, built from the public API.

use ballboy::robot::ev3::*;

fn hex(s: &str) -> Vec<u8> {
    s.split_whitespace()
        .map(|b| u8::from_str_radix(b, 16).unwrap())
        .collect()
}

/// §2 and §9: headers, drives and stops.
#[test]
fn golden_frames() {
    // 2.1a start motor A at power 20, no reply (counter 0).
    let mut c = DirectCommand::new();
    c.power(port::A, 20).unwrap().start(port::A);
    assert_eq!(
        c.encode(0, false).unwrap(),
        hex("0C 00 00 00 80 00 00 A4 00 01 14 A6 00 01")
    );
    // 2.1b header with 3 locals and 6 globals, opNOP, counter 0x0014.
    let c = DirectCommand {
        ops: vec![op::NOP],
        globals: 6,
        locals: 3,
    };
    assert_eq!(
        c.encode(0x14, true).unwrap(),
        hex("06 00 14 00 00 06 0C 01")
    );
    // 2.2a opNOP with reply, counter 42.
    let c = DirectCommand {
        ops: vec![op::NOP],
        globals: 0,
        locals: 0,
    };
    assert_eq!(c.encode(42, true).unwrap(), hex("06 00 2A 00 00 00 00 01"));
    // 2.2b MOVE32_32 LC4(1) GV0(0), 4 globals.
    let mut c = DirectCommand {
        globals: 4,
        ..DirectCommand::default()
    };
    c.push(&[op::MOVE32_32, 0x83, 1, 0, 0, 0]).push(&gv(0));
    assert_eq!(
        c.encode(0, true).unwrap(),
        hex("0C 00 00 00 00 04 00 3A 83 01 00 00 00 60")
    );
    // 9.1 drive: left +50 on B, right −30 on C, start B|C, no reply, counter 3.
    let mut c = DirectCommand::new();
    c.power(port::B, 50)
        .unwrap()
        .power(port::C, -30)
        .unwrap()
        .start(port::B | port::C);
    assert_eq!(
        c.encode(3, false).unwrap(),
        hex("11 00 03 00 80 00 00 A4 00 02 81 32 A4 00 04 22 A6 00 06")
    );
    // 9.1 regulated variant.
    let mut c = DirectCommand::new();
    c.speed(port::B, 50)
        .unwrap()
        .speed(port::C, 50)
        .unwrap()
        .start(port::B | port::C);
    assert_eq!(
        c.encode(4, false).unwrap(),
        hex("12 00 04 00 80 00 00 A5 00 02 81 32 A5 00 04 81 32 A6 00 06")
    );
    // 9.2 STEP_SYNC speed 40, turn −50, until stopped, then START.
    let mut c = DirectCommand::new();
    c.step_sync(port::B | port::C, 40, -50, 0, false)
        .unwrap()
        .start(port::B | port::C);
    assert_eq!(
        c.encode(7, false).unwrap(),
        hex("11 00 07 00 80 00 00 B0 00 06 81 28 81 CE 00 00 A6 00 06")
    );
}

/// §5.4 and §7: motor moves, counts, tone, battery, keep-alive.
#[test]
fn golden_frames_motors_and_system() {
    // 9.3 coast B|C with reply; brake B|C without.
    let mut c = DirectCommand::new();
    c.stop(port::B | port::C, false);
    assert_eq!(
        c.encode(5, true).unwrap(),
        hex("09 00 05 00 00 00 00 A3 00 06 00")
    );
    let mut c = DirectCommand::new();
    c.stop(port::B | port::C, true);
    assert_eq!(
        c.encode(6, false).unwrap(),
        hex("09 00 06 00 80 00 00 A3 00 06 01")
    );
    // 5.4 reset B with reply, counter 42.
    let mut c = DirectCommand::new();
    c.reset(port::B);
    assert_eq!(
        c.encode(42, true).unwrap(),
        hex("08 00 2A 00 00 00 00 A2 00 02")
    );
    // 5.4 TIME_SPEED B|C 60 %, 200/1000/200 ms, brake, then READY.
    let mut c = DirectCommand::new();
    c.time_speed(port::B | port::C, 60, [200, 1000, 200], true)
        .unwrap()
        .push(&[op::OUTPUT_READY, 0, 0x06]);
    assert_eq!(
        c.encode(0x12, true).unwrap(),
        hex("17 00 12 00 00 00 00 AF 00 06 81 3C 82 C8 00 82 E8 03 82 C8 00 01 AA 00 06")
    );
    // 5.4 GET_COUNT B → GV0(0), C → GV0(4), 8 globals.
    let mut c = DirectCommand {
        globals: 8,
        ..DirectCommand::default()
    };
    c.get_count(1, 0).get_count(2, 4);
    assert_eq!(
        c.encode(9, true).unwrap(),
        hex("0D 00 09 00 00 08 00 B3 00 01 60 B3 00 02 64")
    );
    // 7.1 tone: volume 1, 440 Hz, 1000 ms, no reply, counter 42.
    let mut c = DirectCommand::new();
    c.tone(1, 440, 1000).unwrap();
    assert_eq!(
        c.encode(42, false).unwrap(),
        hex("0E 00 2A 00 80 00 00 94 01 01 82 B8 01 82 E8 03")
    );
    // 7.1 connection test with reply.
    let mut c = DirectCommand::new();
    c.tone(2, 1000, 200).unwrap();
    assert_eq!(
        c.encode(1, true).unwrap(),
        hex("0E 00 01 00 00 00 00 94 01 02 82 E8 03 82 C8 00")
    );
    // 7.2 battery: voltage → GV0(0), level → GV0(4), 5 globals.
    let mut c = DirectCommand {
        globals: 5,
        ..DirectCommand::default()
    };
    c.battery_voltage(0).battery_level(4);
    assert_eq!(
        c.encode(2, true).unwrap(),
        hex("0B 00 02 00 00 05 00 81 01 60 81 12 64")
    );
    // 7.3 keep alive into GV0(0), 1 global, counter 14.
    let mut c = DirectCommand {
        globals: 1,
        ..DirectCommand::default()
    };
    c.keep_alive(0);
    assert_eq!(
        c.encode(14, true).unwrap(),
        hex("07 00 0E 00 00 01 00 90 60")
    );
}

/// The rest of the document's frames (§5.4, §6.3, §9.2), built from operands: steps, tests,
/// polarity, resets.
#[test]
fn golden_frames_low_level() {
    let frame = |ops: Vec<Vec<u8>>, globals: u16, cnt: u16, reply: bool| {
        let c = DirectCommand {
            ops: ops.concat(),
            globals,
            locals: 0,
        };
        c.encode(cnt, reply).unwrap()
    };
    // STEP_SPEED B speed 5, 15/60/15, brake, READY B; and backwards.
    for (spd, cnt, want) in [
        (
            5,
            0x2D,
            "11 00 2D 00 00 00 00 AE 00 02 05 0F 81 3C 0F 01 AA 00 02",
        ),
        (
            -5,
            0x2F,
            "11 00 2F 00 00 00 00 AE 00 02 3B 0F 81 3C 0F 01 AA 00 02",
        ),
    ] {
        let f = frame(
            vec![
                vec![op::OUTPUT_STEP_SPEED, 0],
                lc(2),
                lc(spd),
                lc(15),
                lc(60),
                lc(15),
                lc(1),
                vec![op::OUTPUT_READY, 0],
                lc(2),
            ],
            0,
            cnt,
            true,
        );
        assert_eq!(f, hex(want));
    }
    // TEST B into GV0(0).
    assert_eq!(
        frame(vec![vec![op::OUTPUT_TEST, 0], lc(2), gv(0)], 1, 0x2E, true),
        hex("09 00 2E 00 00 01 00 A9 00 02 60")
    );
    // Stop B coast, no reply.
    let mut c = DirectCommand::new();
    c.stop(port::B, false);
    assert_eq!(
        c.encode(0x43, false).unwrap(),
        hex("09 00 43 00 80 00 00 A3 00 02 00")
    );
    // Polarity C reversed.
    assert_eq!(
        frame(
            vec![vec![op::OUTPUT_POLARITY, 0], lc(4), lc(-1)],
            0,
            0x0F,
            false
        ),
        hex("09 00 0F 00 80 00 00 A7 00 04 3F")
    );
    // RESET + CLR_COUNT B|C.
    assert_eq!(
        frame(
            vec![
                vec![op::OUTPUT_RESET, 0],
                lc(6),
                vec![op::OUTPUT_CLR_COUNT, 0],
                lc(6)
            ],
            0,
            0x10,
            true
        ),
        hex("0B 00 10 00 00 00 00 A2 00 06 B2 00 06")
    );
    // STEP_POWER A 30 %, 0/360/0, coast, START.
    assert_eq!(
        frame(
            vec![
                vec![op::OUTPUT_STEP_POWER, 0],
                lc(1),
                lc(30),
                lc(0),
                lc(360),
                lc(0),
                lc(0),
                vec![op::OUTPUT_START, 0],
                lc(1)
            ],
            0,
            0x13,
            false
        ),
        hex("12 00 13 00 80 00 00 AC 00 01 1E 00 82 68 01 00 00 A6 00 01")
    );
}

/// §6: reading motors and sensors.
#[test]
fn golden_frames_sensors() {
    let frame = |ops: Vec<Vec<u8>>, globals: u16, cnt: u16, reply: bool| {
        let c = DirectCommand {
            ops: ops.concat(),
            globals,
            locals: 0,
        };
        c.encode(cnt, reply).unwrap()
    };
    // OUTPUT_READ port B: speed → GV0(4), tacho → GV0(0).
    assert_eq!(
        frame(
            vec![vec![op::OUTPUT_READ, 0], lc(1), gv(4), gv(0)],
            5,
            0x0A,
            true
        ),
        hex("0A 00 0A 00 00 05 00 A8 00 01 64 60")
    );
    // Motor B as a sensor (port 17), READY_RAW, type 7, mode 0, one value.
    assert_eq!(
        frame(
            vec![
                vec![op::INPUT_DEVICE, 0x1C, 0],
                lc(17),
                lc(7),
                lc(0),
                lc(1),
                gv(0)
            ],
            4,
            0x0C,
            true
        ),
        hex("0D 00 0C 00 00 04 00 99 1C 00 11 07 00 01 60")
    );
    // Touch sensor port 1 READY_SI type 16 mode 0 and mode 1.
    assert_eq!(
        frame(
            vec![
                vec![op::INPUT_DEVICE, 0x1D, 0],
                lc(0),
                lc(16),
                lc(0),
                lc(1),
                gv(0)
            ],
            4,
            0x2A,
            true
        ),
        hex("0D 00 2A 00 00 04 00 99 1D 00 00 10 00 01 60")
    );
    assert_eq!(
        frame(
            vec![
                vec![op::INPUT_DEVICE, 0x1D, 0],
                lc(0),
                lc(16),
                lc(1),
                lc(1),
                gv(0)
            ],
            4,
            0x2B,
            true
        ),
        hex("0D 00 2B 00 00 04 00 99 1D 00 00 10 01 01 60")
    );
    // INPUT_READ port 1, keep type and mode; INPUT_READ port 2.
    assert_eq!(
        frame(
            vec![vec![op::INPUT_READ, 0], lc(0), lc(0), lc(0), gv(0)],
            1,
            0,
            true
        ),
        hex("0B 00 00 00 00 01 00 9A 00 00 00 00 60")
    );
    assert_eq!(
        frame(
            vec![vec![op::INPUT_READ, 0], lc(1), lc(0), lc(-1), gv(0)],
            1,
            0x0D,
            true
        ),
        hex("0B 00 0D 00 00 01 00 9A 00 01 00 3F 60")
    );
    // Device list of 4 ports, changed flag in GV0(4).
    assert_eq!(
        frame(
            vec![vec![op::INPUT_DEVICE_LIST], lc(4), gv(0), gv(4)],
            5,
            0,
            true
        ),
        hex("09 00 00 00 00 05 00 98 04 60 64")
    );
    // READY_SI port 1 keeping type and mode.
    assert_eq!(
        frame(
            vec![
                vec![op::INPUT_DEVICE, 0x1D, 0],
                lc(0),
                lc(0),
                lc(-1),
                lc(1),
                gv(0)
            ],
            4,
            0x0B,
            true
        ),
        hex("0D 00 0B 00 00 04 00 99 1D 00 00 00 3F 01 60")
    );
}

/// §6.4, §7 and the decoder's long forms.
#[test]
fn golden_frames_names_battery_long_forms() {
    let frame = |ops: Vec<Vec<u8>>, globals: u16, cnt: u16, reply: bool| {
        let c = DirectCommand {
            ops: ops.concat(),
            globals,
            locals: 0,
        };
        c.encode(cnt, reply).unwrap()
    };
    // GET_NAME, corrected (§6.4), 16 globals.
    assert_eq!(
        frame(
            vec![vec![op::INPUT_DEVICE, 0x15, 0], lc(0), lc(16), gv(0)],
            16,
            0,
            true
        ),
        hex("0B 00 00 00 00 10 00 99 15 00 00 10 60")
    );
    // Battery V, I and level, 9 globals.
    assert_eq!(
        frame(
            vec![
                vec![op::UI_READ, 0x01],
                gv(0),
                vec![op::UI_READ, 0x02],
                gv(4),
                vec![op::UI_READ, 0x12],
                gv(8)
            ],
            9,
            0x2A,
            true
        ),
        hex("0E 00 2A 00 00 09 00 81 01 60 81 02 64 81 12 68")
    );
    // SE tone in long forms (LC1/LC2 everywhere) is accepted by the decoder.
    let se = hex("0F 00 00 00 80 00 00 94 01 81 01 82 0B 02 82 F4 01");
    assert_eq!(decode_constant(&se[9..]).unwrap(), (1, 2));
    assert_eq!(decode_constant(&se[11..]).unwrap(), (523, 3));
    assert_eq!(decode_constant(&se[14..]).unwrap(), (500, 3));
    // TIME_SYNC spin 1 s then brake; STEP_SYNC with TURN as explicit i16 decodes the same.
    assert_eq!(
        frame(
            vec![
                vec![op::OUTPUT_TIME_SYNC, 0],
                lc(6),
                lc(50),
                lc(200),
                lc(1000),
                lc(1)
            ],
            0,
            8,
            false
        ),
        hex("11 00 08 00 80 00 00 B1 00 06 81 32 82 C8 00 82 E8 03 01")
    );
    let bp = hex("12 00 07 00 80 00 00 B0 00 06 81 28 82 CE FF 00 00 A6 00 06");
    assert_eq!(decode_constant(&bp[12..]).unwrap(), (-50, 3));
}

/// §2.2 and §7: published replies decode to the documented values.
#[test]
fn golden_replies() {
    let r = decode_reply(&hex("03 00 2A 00 02")).unwrap();
    assert!(r.ok && r.counter == 42 && r.globals.is_empty());
    check_reply(&r, 42, 0).unwrap();
    let r = decode_reply(&hex("07 00 00 00 02 01 00 00 00")).unwrap();
    assert_eq!(r.i32_at(0), Some(1));
    let r = decode_reply(&hex("0C 00 2A 00 02 7C 03 F1 40 40 07 3B 3E 64")).unwrap();
    assert!((r.f32_at(0).unwrap() - 7.532).abs() < 1e-3, "volts");
    assert!((r.f32_at(4).unwrap() - 0.183).abs() < 1e-3, "amps");
    assert_eq!(r.i8_at(8), Some(100));
    let r = decode_reply(&hex("0B 00 09 00 02 D2 04 00 00 C8 FF FF FF")).unwrap();
    assert_eq!((r.i32_at(0), r.i32_at(4)), (Some(1234), Some(-56)));
    let r = decode_reply(&hex("04 00 0E 00 02 1E")).unwrap();
    assert_eq!(r.i8_at(0), Some(30));
    // Error replies with and without globals.
    let e = decode_reply(&hex("03 00 05 00 04")).unwrap();
    assert_eq!(check_reply(&e, 5, 0), Err(Ev3DecodeError::ReplyError));
    let e = decode_reply(&hex("07 00 05 00 04 00 00 00 00")).unwrap();
    assert!(!e.ok && e.globals.len() == 4);
    // Wrong counter.
    let r = decode_reply(&hex("03 00 2B 00 02")).unwrap();
    assert_eq!(
        check_reply(&r, 42, 0),
        Err(Ev3DecodeError::CounterMismatch {
            sent: 42,
            received: 43
        })
    );
}
