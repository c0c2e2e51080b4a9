//! Dev tool: the simulator scenario's first frame, the ball detector's candidates and the truth.
use ballboy::sim::closed_loop::{ball_radius_px, scenario};
use ballboy::sim::render::render;
use ballboy::vision::ball::{detect_balls, BallOptions};

fn main() {
    let seed: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let sc = scenario(seed, 1280, 720, 2.0, 3.0).expect("scenario");
    let mut s = sc.scene.clone();
    s.robot = Some(sc.start);
    let img = render(&s);
    img.save(format!("/tmp/sim/ball{seed}.png")).unwrap();
    let b = s.balls[0];
    let px = s.camera.project([b.x, b.y, 0.0335]).unwrap();
    println!(
        "truth ball {b:?} at ({:.1}, {:.1}) r {:.1} px surface {:?}",
        px.u,
        px.v,
        ball_radius_px(&s.camera, b),
        s.surface
    );
    for c in detect_balls(&img, Some(&s.camera), &BallOptions::default())
        .iter()
        .take(5)
    {
        println!("candidate {c:?}");
    }
}
