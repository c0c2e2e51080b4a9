//! MJPEG streams as real servers send them: ffmpeg's `-f mpjpeg -listen 1` (chunked transfer,
//! and `application/octet-stream` unless `-content_type` is given), a camera that asks for a
//! password, and a redirect to the stream. Each server is a thread on loopback that writes the
//! bytes those servers write (ffmpeg 5.1's framing: one chunk per write, the boundary line
//! first, the part's headers and its JPEG in chunks of at most 0x8000 bytes).

use ballboy::sim::render::render;
use ballboy::sim::scene::{RandomSceneOptions, Scene};
use ballboy::source::mjpeg::MjpegSource;
use ballboy::source::{FrameSource, SourceError};
use image::RgbImage;
use std::io::{BufRead, BufReader, Write};
use std::net::{TcpListener, TcpStream};

fn frame(seed: u64, width: u32, height: u32) -> (RgbImage, Vec<u8>) {
    let mut s = Scene::random(seed, width, height, RandomSceneOptions::default());
    s.jpeg_quality = None;
    let img = render(&s);
    let mut out = Vec::new();
    img.write_with_encoder(image::codecs::jpeg::JpegEncoder::new_with_quality(
        &mut out, 92,
    ))
    .unwrap();
    (img, out)
}

fn close(a: &RgbImage, b: &RgbImage) -> bool {
    a.dimensions() == b.dimensions()
        && a.as_raw()
            .iter()
            .zip(b.as_raw())
            .map(|(x, y)| f64::from(x.abs_diff(*y)))
            .sum::<f64>()
            / (a.as_raw().len() as f64)
            < 4.0
}

/// The request line and the headers (names lower-cased).
fn read_request(s: &TcpStream) -> (String, Vec<(String, String)>) {
    let mut r = BufReader::new(s.try_clone().unwrap());
    let mut first = String::new();
    r.read_line(&mut first).unwrap();
    let mut headers = Vec::new();
    let mut line = String::new();
    while r.read_line(&mut line).is_ok_and(|n| n > 0) {
        if line == "\r\n" {
            break;
        }
        if let Some((k, v)) = line.trim_end().split_once(':') {
            headers.push((k.trim().to_ascii_lowercase(), v.trim().to_string()));
        }
        line.clear();
    }
    (first.trim_end().to_string(), headers)
}

fn chunk(s: &mut TcpStream, bytes: &[u8]) -> std::io::Result<()> {
    write!(s, "{:x}\r\n", bytes.len())?;
    s.write_all(bytes)?;
    s.write_all(b"\r\n")
}

/// What ffmpeg's HTTP server writes for `-f mpjpeg`, `parts` times the same JPEG.
fn serve_like_ffmpeg(mut s: TcpStream, content_type: Option<&str>, jpeg: &[u8], parts: usize) {
    let ctype = content_type.unwrap_or("application/octet-stream");
    let head =
        format!("HTTP/1.1 200 OK\r\nContent-Type: {ctype}\r\nTransfer-Encoding: chunked\r\n\r\n");
    if s.write_all(head.as_bytes()).is_err() {
        return;
    }
    for _ in 0..parts {
        let mut body = format!(
            "Content-type: image/jpeg\r\nContent-length: {}\r\n\r\n",
            jpeg.len()
        )
        .into_bytes();
        body.extend_from_slice(jpeg);
        body.extend_from_slice(b"\r\n");
        let sent = chunk(&mut s, b"--ffmpeg\r\n")
            .and_then(|()| body.chunks(0x8000).try_for_each(|c| chunk(&mut s, c)));
        if sent.is_err() {
            return;
        }
    }
    let _ = s.write_all(b"0\r\n\r\n");
}

/// Whether the request carries `user:pass` as basic auth.
fn authorised(headers: &[(String, String)]) -> bool {
    headers
        .iter()
        .any(|(k, v)| k == "authorization" && v == "Basic dXNlcjpwYXNz")
}

/// What a camera that wants a password answers.
fn refuse(s: &mut TcpStream) {
    let _ = write!(
        s,
        "HTTP/1.1 401 Unauthorized\r\nWWW-Authenticate: Basic realm=\"cam\"\r\nContent-Length: 0\r\n\r\n"
    );
}

fn spawn(name: &str, f: impl FnOnce() + Send + 'static) -> std::thread::JoinHandle<()> {
    std::thread::Builder::new()
        .name(name.into())
        .spawn(f)
        .unwrap()
}

/// ffmpeg's server with and without `-content_type`: chunked, and sniffed when generic.
#[test]
fn ffmpeg_mpjpeg_server_with_and_without_content_type() {
    let (img, jpeg) = frame(3, 640, 360);
    assert!(jpeg.len() > 0x8000, "the JPEG spans several chunks");
    for ctype in [None, Some("multipart/x-mixed-replace;boundary=ffmpeg")] {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let url = format!("http://{}/feed.mjpg", listener.local_addr().unwrap());
        let j = jpeg.clone();
        let server = spawn("ffmpeg-like", move || {
            let (s, _) = listener.accept().unwrap();
            read_request(&s);
            serve_like_ffmpeg(s, ctype, &j, 3);
        });
        let mut src = MjpegSource::connect(&url).unwrap_or_else(|e| panic!("{ctype:?}: {e}"));
        for k in 0..3 {
            let f = src
                .next_frame()
                .unwrap_or_else(|e| panic!("{ctype:?}, frame {k}: {e}"));
            assert!(close(&f, &img), "{ctype:?}: frame {k} is the served one");
        }
        assert_eq!(src.reconnects, 0, "{ctype:?}: {}", src.describe());
        drop(src);
        server.join().unwrap();
    }
}

/// A camera that asks for a password: 401 without one (said in words, with the way to give
/// it), the stream with `user:pass@` in the URL; a redirect to the stream is followed.
#[test]
fn password_and_redirect() {
    let (img, jpeg) = frame(4, 640, 360);
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let server = spawn("camera-with-password", move || {
        for _ in 0..3 {
            let Ok((mut s, _)) = listener.accept() else {
                return;
            };
            let (line, headers) = read_request(&s);
            if line.starts_with("GET /old ") {
                let _ = write!(
                    s,
                    "HTTP/1.1 302 Found\r\nLocation: /video\r\nContent-Length: 0\r\n\r\n"
                );
                // The client follows on this connection or a new one: serve it there.
                let (line, headers) = read_request(&s);
                if line.is_empty() {
                    continue;
                }
                assert!(line.starts_with("GET /video "), "{line}");
                assert!(headers.iter().all(|(k, _)| k != "authorization"));
                serve_like_ffmpeg(s, None, &jpeg, 1);
                continue;
            }
            if !authorised(&headers) {
                refuse(&mut s);
                continue;
            }
            serve_like_ffmpeg(
                s,
                Some("multipart/x-mixed-replace; boundary=ffmpeg"),
                &jpeg,
                1,
            );
        }
    });
    let e = MjpegSource::connect(&format!("http://{addr}/video")).unwrap_err();
    assert!(matches!(e, SourceError::Network { .. }), "{e}");
    let words = e.to_string();
    assert!(
        words.contains("401") && words.contains("user:pass@"),
        "{words}"
    );
    let mut src = MjpegSource::connect(&format!("http://user:pass@{addr}/video")).unwrap();
    assert!(close(&src.next_frame().unwrap(), &img));
    // The password is not repeated in what the source says of itself.
    assert!(!src.describe().contains("pass@"), "{}", src.describe());
    drop(src);
    let mut src = MjpegSource::connect(&format!("http://{addr}/old")).unwrap();
    assert!(close(&src.next_frame().unwrap(), &img));
    drop(src);
    server.join().unwrap();
}

/// An https URL speaks TLS: against a plain-HTTP port the handshake fails with a network error
/// in words (no panic), and a URL that does not parse is a bad source.
#[test]
fn https_is_tls_and_bad_urls_are_refused() {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let server = spawn("not-tls", move || {
        if let Ok((mut s, _)) = listener.accept() {
            let _ = s.write_all(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n");
        }
    });
    let e = MjpegSource::connect(&format!("https://{addr}/video")).unwrap_err();
    assert!(matches!(e, SourceError::Network { .. }), "{e}");
    server.join().unwrap();
    let e = MjpegSource::connect("http://exa mple/").unwrap_err();
    assert!(matches!(e, SourceError::BadSpec(_)), "{e}");
}

/// `ballboy analyze --source` against ffmpeg's framing (chunked, no content type) behind a
/// password: the still is calibrated with the password in the URL; without it the command
/// exits 2 with one line that says 401 and how to give it.
#[test]
fn analyze_from_a_passworded_ffmpeg_stream() {
    let (_, jpeg) = frame(5, 1280, 720);
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let server = spawn("ffmpeg-like-with-password", move || {
        for _ in 0..2 {
            let Ok((mut s, _)) = listener.accept() else {
                return;
            };
            let (_, headers) = read_request(&s);
            if authorised(&headers) {
                serve_like_ffmpeg(s, None, &jpeg, 20);
            } else {
                refuse(&mut s);
            }
        }
    });
    let run = |url: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_ballboy"))
            .args(["analyze", "--source", url, "--json"])
            .output()
            .unwrap()
    };
    let out = run(&format!("http://{addr}/feed.mjpg"));
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("401") && err.contains("user:pass@"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    let out = run(&format!("http://user:pass@{addr}/feed.mjpg"));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["image"]["width"], 1280);
    assert!(v["calibration"].is_object(), "calibrated from the stream");
    server.join().unwrap();
}
