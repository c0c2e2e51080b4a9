//! Robot tracking speed on a 1280×720 frame: the marker search over the whole frame, the tracker's
//! windowed search once locked on, and JPEG decoding plus tracking (a camera or stream frame).

use ballboy::sim::render::render;
use ballboy::sim::scene::{RandomSceneOptions, Scene};
use ballboy::vision::tracker::{find_marker, MarkerConfig, RobotTracker};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench_tracking(c: &mut Criterion) {
    let scene = Scene::random(
        2,
        1280,
        720,
        RandomSceneOptions {
            robot: Some(true),
            ..RandomSceneOptions::default()
        },
    );
    let img = render(&scene);
    let cfg = MarkerConfig::default();
    assert!(find_marker(&img, None, Some(&scene.camera), &cfg).is_some());
    c.bench_function("marker whole frame 1280x720", |b| {
        b.iter(|| find_marker(black_box(&img), None, Some(&scene.camera), &cfg));
    });
    let mut tracker = RobotTracker::new(scene.camera);
    tracker.track(&img, 1.0 / 30.0);
    c.bench_function("tracker step 1280x720 (window)", |b| {
        b.iter(|| tracker.track(black_box(&img), 1.0 / 30.0));
    });
    let mut jpeg = Vec::new();
    img.write_with_encoder(image::codecs::jpeg::JpegEncoder::new_with_quality(
        &mut jpeg, 85,
    ))
    .expect("encode");
    let mut tracker = RobotTracker::new(scene.camera);
    c.bench_function("jpeg decode + tracker step 1280x720", |b| {
        b.iter(|| {
            let frame =
                image::load_from_memory_with_format(black_box(&jpeg), image::ImageFormat::Jpeg)
                    .expect("decode")
                    .to_rgb8();
            tracker.track(&frame, 1.0 / 30.0)
        });
    });
}

/// Frames through real HTTP on loopback: an MJPEG server thread sends 1280×720 JPEGs as fast as
/// the client reads; one iteration is one received and decoded frame.
fn bench_mjpeg(c: &mut Criterion) {
    use std::io::{BufRead, BufReader, Write};
    let scene = Scene::random(2, 1280, 720, RandomSceneOptions::default());
    let img = render(&scene);
    let mut jpeg = Vec::new();
    img.write_with_encoder(image::codecs::jpeg::JpegEncoder::new_with_quality(
        &mut jpeg, 85,
    ))
    .expect("encode");
    let listener = std::net::TcpListener::bind("127.0.0.1:0").expect("bind");
    let url = format!("http://{}/video", listener.local_addr().expect("addr"));
    std::thread::Builder::new()
        .name("mjpeg-server".into())
        .spawn(move || {
            let Ok((mut s, _)) = listener.accept() else {
                return;
            };
            let mut r = BufReader::new(s.try_clone().expect("clone"));
            let mut line = String::new();
            while r.read_line(&mut line).is_ok_and(|n| n > 2) {
                line.clear();
            }
            let _ = write!(
                s,
                "HTTP/1.1 200 OK\r\nContent-Type: multipart/x-mixed-replace; boundary=f\r\n\r\n"
            );
            loop {
                let head = format!(
                    "--f\r\nContent-Type: image/jpeg\r\nContent-Length: {}\r\n\r\n",
                    jpeg.len()
                );
                if s.write_all(head.as_bytes()).is_err()
                    || s.write_all(&jpeg).is_err()
                    || s.write_all(b"\r\n").is_err()
                {
                    return;
                }
            }
        })
        .expect("server thread");
    let mut src = ballboy::source::mjpeg::MjpegSource::connect(&url).expect("connect");
    c.bench_function("mjpeg loopback frame 1280x720 (receive + decode)", |b| {
        b.iter(|| ballboy::source::FrameSource::next_frame(&mut src).expect("frame"));
    });
}

criterion_group!(benches, bench_tracking, bench_mjpeg);
criterion_main!(benches);
