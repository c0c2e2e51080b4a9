//! Frame sources: an MJPEG server on loopback serving rendered frames over real HTTP (with a
//! dropped connection that the client reports and survives), a folder in name order, a snapshot
//! URL, and a missing webcam.

use ballboy::sim::render::render;
use ballboy::sim::scene::{RandomSceneOptions, Scene};
use ballboy::source::mjpeg::MjpegSource;
use ballboy::source::{open, FrameGrabber, FrameSource, SourceError, SourceEvent, SourceSpec};
use image::RgbImage;
use std::io::{BufRead, BufReader, Write};
use std::net::{TcpListener, TcpStream};
use std::time::{Duration, Instant};

fn frames(n: u64) -> Vec<RgbImage> {
    (1..=n)
        .map(|seed| {
            let mut s = Scene::random(seed, 320, 180, RandomSceneOptions::default());
            s.jpeg_quality = None;
            render(&s)
        })
        .collect()
}

fn jpeg(img: &RgbImage) -> Vec<u8> {
    let mut out = Vec::new();
    img.write_with_encoder(image::codecs::jpeg::JpegEncoder::new_with_quality(
        &mut out, 92,
    ))
    .unwrap();
    out
}

/// A named thread (house rule).
fn spawn(name: &str, f: impl FnOnce() + Send + 'static) -> std::thread::JoinHandle<()> {
    std::thread::Builder::new()
        .name(name.into())
        .spawn(f)
        .unwrap()
}

fn read_request(s: &TcpStream) {
    let mut r = BufReader::new(s.try_clone().unwrap());
    let mut line = String::new();
    while r.read_line(&mut line).is_ok_and(|n| n > 0) {
        if line == "\r\n" {
            break;
        }
        line.clear();
    }
}

/// Serve `per_connection[i]` frames on the i-th connection as multipart/x-mixed-replace, then
/// drop it (every part but the ones marked without a length carries Content-Length).
fn serve(listener: TcpListener, jpegs: Vec<Vec<u8>>, per_connection: Vec<usize>) {
    let mut next = 0;
    for (i, count) in per_connection.into_iter().enumerate() {
        let Ok((mut s, _)) = listener.accept() else {
            return;
        };
        read_request(&s);
        let _ = write!(
            s,
            "HTTP/1.1 200 OK\r\nContent-Type: multipart/x-mixed-replace; boundary=ballboyframe\r\nCache-Control: no-cache\r\n\r\n"
        );
        for _ in 0..count {
            let j = &jpegs[next % jpegs.len()];
            next += 1;
            // Odd connections omit Content-Length: the client must find the JPEG's end.
            let len = if i % 2 == 0 {
                format!("Content-Length: {}\r\n", j.len())
            } else {
                String::new()
            };
            let _ = write!(s, "--ballboyframe\r\nContent-Type: image/jpeg\r\n{len}\r\n");
            let _ = s.write_all(j);
            let _ = s.write_all(b"\r\n");
            std::thread::sleep(Duration::from_millis(5));
        }
        // Dropped here, mid-stream (no closing boundary).
    }
}

fn close(a: &RgbImage, b: &RgbImage) -> bool {
    if a.dimensions() != b.dimensions() {
        return false;
    }
    let total: f64 = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| f64::from((i32::from(*x) - i32::from(*y)).abs()))
        .sum();
    total / (a.as_raw().len() as f64) < 4.0
}

/// Rendered frames come through real HTTP in order; when the server drops the stream the client
/// says so, reconnects, and carries on.
#[test]
fn mjpeg_over_loopback_with_a_dropped_stream() {
    let imgs = frames(4);
    let jpegs: Vec<Vec<u8>> = imgs.iter().map(jpeg).collect();
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}/video", listener.local_addr().unwrap());
    let server = spawn("mjpeg-server", move || {
        serve(listener, jpegs, vec![3, 3, 2]);
    });
    let mut src = MjpegSource::connect(&url).expect("connect");
    for k in 0..8 {
        let f = src
            .next_frame()
            .unwrap_or_else(|e| panic!("frame {k}: {e}"));
        assert!(
            close(&f, &imgs[k % imgs.len()]),
            "frame {k} is the served one"
        );
    }
    assert_eq!(src.reconnects, 2, "{}", src.describe());
    assert!(src
        .last_error
        .as_deref()
        .is_some_and(|e| e.contains("reconnecting")));
    // The server is gone now: the retries give up with a network error.
    server.join().unwrap();
    src.max_retries = 1;
    let e = src.next_frame().unwrap_err();
    assert!(matches!(e, SourceError::Network { .. }), "{e}");
}

/// A snapshot URL (one JPEG per request) works as a source too.
#[test]
fn snapshot_url() {
    let imgs = frames(1);
    let j = jpeg(&imgs[0]);
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}/shot.jpg", listener.local_addr().unwrap());
    spawn("snapshot-server", move || {
        for _ in 0..3 {
            let Ok((mut s, _)) = listener.accept() else {
                return;
            };
            read_request(&s);
            let _ = write!(
                s,
                "HTTP/1.1 200 OK\r\nContent-Type: image/jpeg\r\nContent-Length: {}\r\n\r\n",
                j.len()
            );
            let _ = s.write_all(&j);
        }
    });
    let mut src = open(&SourceSpec::parse(&url).unwrap()).unwrap();
    for _ in 0..2 {
        assert!(close(&src.next_frame().unwrap(), &imgs[0]));
    }
}

/// A folder plays in file-name order at the asked pace, then ends; the grabber thread keeps the
/// newest frame and reports the end.
#[test]
fn folder_in_name_order_and_the_grabber() {
    let dir = std::env::temp_dir().join(format!("ballboy-frames-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let imgs = frames(3);
    // Written out of order; names decide.
    for (name, k) in [
        ("frame_002.png", 1),
        ("frame_000.png", 0),
        ("frame_001.jpg", 2),
    ] {
        imgs[k].save(dir.join(name)).unwrap();
    }
    std::fs::write(dir.join("notes.txt"), "not a frame").unwrap();
    let spec = SourceSpec::parse(&format!("{}@50", dir.display())).unwrap();
    let mut src = open(&spec).unwrap();
    let t0 = Instant::now();
    let order: Vec<RgbImage> = (0..3).map(|_| src.next_frame().unwrap()).collect();
    assert!(t0.elapsed() >= Duration::from_millis(38), "paced at 50 fps");
    assert_eq!(order[0].as_raw(), imgs[0].as_raw());
    assert!(close(&order[1], &imgs[2]), "frame_001.jpg second");
    assert_eq!(order[2].as_raw(), imgs[1].as_raw());
    assert_eq!(src.next_frame().unwrap_err(), SourceError::End);

    let g = FrameGrabber::spawn(
        SourceSpec::parse(&dir.display().to_string()).unwrap(),
        || {},
    );
    let t0 = Instant::now();
    let mut events = Vec::new();
    while !events.iter().any(|e| matches!(e, SourceEvent::Finished(_))) {
        events.extend(g.events());
        assert!(t0.elapsed() < Duration::from_secs(10), "grabber finished");
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(matches!(events[0], SourceEvent::Opened(_)));
    let latest = g.latest().expect("a frame");
    assert_eq!(latest.number, 3);
    assert_eq!(latest.frame.as_raw(), imgs[1].as_raw());
    // A follower (the robot loop's source) starts at the newest frame; the source has ended,
    // so then it ends too.
    let mut f = g.follow("frames", Duration::from_secs(5));
    assert_eq!(f.next_frame().unwrap().as_raw(), imgs[1].as_raw());
    assert_eq!(f.next_frame().unwrap_err(), SourceError::End);
    assert_eq!(f.describe(), "frames");

    // Following a source that is still running: every new frame, once; a stall is an error.
    let g = FrameGrabber::spawn(
        SourceSpec::parse(&format!("{}@20", dir.display())).unwrap(),
        || {},
    );
    let mut f = g.follow("paced", Duration::from_millis(300));
    let got: Vec<RgbImage> = (0..3).map(|_| f.next_frame().unwrap()).collect();
    assert_eq!(got[0].as_raw(), imgs[0].as_raw());
    assert_eq!(got[2].as_raw(), imgs[1].as_raw());
    assert_eq!(f.next_frame().unwrap_err(), SourceError::End);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A follower of a grabber whose source sends nothing new fails with a stall error in words.
#[test]
fn a_stalled_live_source_is_an_error() {
    let dir = std::env::temp_dir().join(format!("ballboy-stall-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (k, f) in frames(2).iter().enumerate() {
        f.save(dir.join(format!("f{k}.png"))).unwrap();
    }
    // Two frames half a second apart: after the first, nothing new for 500 ms.
    let g = FrameGrabber::spawn(
        SourceSpec::parse(&format!("{}@2", dir.display())).unwrap(),
        || {},
    );
    let t0 = Instant::now();
    while g.latest().is_none() {
        assert!(t0.elapsed() < Duration::from_secs(10), "first frame");
        std::thread::sleep(Duration::from_millis(5));
    }
    let mut f = g.follow("slow", Duration::from_millis(100));
    f.next_frame().expect("the newest frame");
    let e = f.next_frame().unwrap_err();
    assert_eq!(e, SourceError::Stalled(100), "{e}");
    assert_eq!(e.to_string(), "no new frame for 100 ms");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// No camera here: a clean error, exit 2 from the CLI.
#[test]
fn missing_webcam() {
    let e = open(&SourceSpec::parse("webcam:9").unwrap()).err().unwrap();
    assert_eq!(e.to_string(), "no camera found at /dev/video9");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ballboy"))
        .args(["analyze", "--source", "webcam:9", "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no camera found"), "{err}");
    assert_eq!(err.lines().count(), 1);
}

/// `analyze --source http://…` grabs a still from the stream and calibrates it.
#[test]
fn analyze_from_a_stream() {
    let mut s = Scene::random(5, 1280, 720, RandomSceneOptions::default());
    s.jpeg_quality = None;
    let img = render(&s);
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}/video", listener.local_addr().unwrap());
    let j = jpeg(&img);
    spawn("mjpeg-server", move || serve(listener, vec![j], vec![50]));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ballboy"))
        .args(["analyze", "--source", &url, "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["image"]["width"], 1280);
    assert!(v["calibration"].is_object(), "calibrated from the stream");
}
