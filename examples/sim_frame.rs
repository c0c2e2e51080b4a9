//! Dev tool: render a simulator scenario's first frame with the robot and report the marker.
use ballboy::sim::closed_loop::scenario;
use ballboy::sim::render::render;
use ballboy::vision::tracker::{find_marker, MarkerConfig};

fn main() {
    let seed: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let min_leg: f64 = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(3.0);
    let sc = scenario(seed, 1280, 720, 2.0, min_leg).expect("scenario");
    let mut s = sc.scene.clone();
    s.robot = Some(sc.start);
    let img = render(&s);
    img.save(format!("/tmp/sim/frame{seed}.png")).unwrap();
    let d = find_marker(&img, None, Some(&s.camera), &MarkerConfig::default());
    println!(
        "start {:?} ball {:?} cam {:?}",
        sc.start, s.balls, s.camera.position_m
    );
    println!("marker {d:?}");
    if let Some(p) = s.camera.project([sc.start.x_m, sc.start.y_m, 0.14]) {
        println!("robot px {:.1} {:.1}", p.u, p.v);
        for dy in -6i32..=6 {
            let mut line = String::new();
            for dx in -8i32..=8 {
                let px = img.get_pixel((p.u as i32 + dx) as u32, (p.v as i32 + dy) as u32);
                line += &format!("{:02x}{:02x}{:02x} ", px[0], px[1], px[2]);
            }
            println!("{line}");
        }
        let r = [
            p.u as u32 - 30,
            p.v as u32 - 20,
            p.u as u32 + 30,
            p.v as u32 + 20,
        ];
        let t0 = std::time::Instant::now();
        for i in 0..100 {
            let _ = ballboy::sim::render::render_region(&s, r, i);
        }
        println!("region 60x40: {:.3} ms", t0.elapsed().as_secs_f64() * 10.0);
        let r1 = [r[0], r[1], r[0] + 1, r[1] + 1];
        let t0 = std::time::Instant::now();
        for i in 0..100 {
            let _ = ballboy::sim::render::render_region(&s, r1, i);
        }
        println!("region 1x1: {:.3} ms", t0.elapsed().as_secs_f64() * 10.0);
    }
}

#[allow(dead_code)]
fn unused() {}
