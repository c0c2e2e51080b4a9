//! Dev tool: player detection on rendered scenes against the truth (found, feet error, false
//! detections, time). `cargo run --release --no-default-features --example player_probe [N]`
use ballboy::calibration::{analyze, CalibrationOptions};
use ballboy::sim::{render, RandomSceneOptions, Scene};
use ballboy::vision::hog::LinearSvm;
use ballboy::vision::people::{detect_players, PlayerOptions};
use std::time::Instant;

/// Save the part `[x, y, w, h]` of `img` (clipped to it).
fn save_crop(img: &image::RgbImage, b: [f64; 4], path: &str) {
    let (cx, cy) = (b[0].max(0.0) as u32, b[1].max(0.0) as u32);
    let cw = (b[2] as u32).min(img.width().saturating_sub(cx));
    let ch = (b[3] as u32).min(img.height().saturating_sub(cy));
    image::imageops::crop_imm(img, cx, cy, cw, ch)
        .to_image()
        .save(path)
        .unwrap();
}

fn main() {
    let n: u32 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let sizes = [(1280, 720), (1600, 900), (1920, 1080), (2304, 1536)];
    let svm = LinearSvm::default_people();
    let opts = RandomSceneOptions {
        net_and_player: Some(true),
        ..Default::default()
    };
    let (mut total, mut found, mut falses, mut errs) = (0, 0, 0, Vec::new());
    for k in 0..n {
        let (w, h) = sizes[(k % 4) as usize];
        let seed0: u64 = std::env::var("SEED0")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(301);
        let scene = Scene::random(u64::from(k) + seed0, w, h, opts);
        let truth = scene.truth();
        let img = render(&scene);
        let a = analyze(&img, &CalibrationOptions::default());
        let cam = a.calibration.as_ref().ok().map(|c| c.camera);
        let t = Instant::now();
        let mut po = PlayerOptions::default();
        if let Some(v) = std::env::var("STEP").ok().and_then(|s| s.parse().ok()) {
            po.scale_step = v;
        }
        if let Some(v) = std::env::var("SLACK").ok().and_then(|s| s.parse().ok()) {
            po.height_slack = v;
        }
        if let Some(v) = std::env::var("THR").ok().and_then(|s| s.parse().ok()) {
            po.threshold = v;
        }
        if let Some(v) = std::env::var("SUP").ok().and_then(|s| s.parse().ok()) {
            po.min_support = v;
        }
        if let Some(v) = std::env::var("FIG").ok().and_then(|s| s.parse().ok()) {
            po.min_figure_rows = v;
        }
        let ps = detect_players(
            &img,
            if std::env::var("NOCAM").is_ok() {
                None
            } else {
                cam.as_ref()
            },
            &svm,
            &po,
        );
        let ms = t.elapsed().as_secs_f64() * 1e3;
        if std::env::var("DUMP").is_ok() {
            let mut im = img.clone();
            for p in &ps {
                let [x, y, bw, bh] = p.window_px;
                for (a, b) in [
                    ([x, y], [x + bw, y]),
                    ([x + bw, y], [x + bw, y + bh]),
                    ([x + bw, y + bh], [x, y + bh]),
                    ([x, y + bh], [x, y]),
                ] {
                    ballboy::cli::overlay::line(&mut im, a, b, [255, 0, 0], 1.0);
                }
                ballboy::cli::overlay::circle(&mut im, p.feet_px, 3.0, [0, 0, 255], 1.0);
            }
            for tp in &truth.players {
                ballboy::cli::overlay::circle(&mut im, tp.feet_px, 3.0, [0, 255, 0], 1.0);
                let [x, y, bw, bh] = tp.bbox_px;
                save_crop(
                    &im,
                    [x - bw, y - bh * 0.3, bw * 3.0, bh * 1.6],
                    &format!("/tmp/pp_{k}.png"),
                );
            }
        }
        for tp in &truth.players {
            total += 1;
            let m = ps.iter().find(|p| {
                (p.feet_px[0] - tp.feet_px[0]).abs() < tp.bbox_px[2].max(10.0)
                    && (p.feet_px[1] - tp.feet_px[1]).abs() < tp.bbox_px[3] * 0.3
            });
            match m {
                Some(p) => {
                    found += 1;
                    let e = p
                        .feet_court_m
                        .map(|g| (g[0] - tp.feet_court_m[0]).hypot(g[1] - tp.feet_court_m[1]));
                    if let Some(e) = e {
                        errs.push(e);
                    }
                    println!(
                        "{k} {w}x{h}: found support {} score {:.2} feet px err ({:.1},{:.1}) ground {:?} cm h {:?} truth h {:.0}px  box {:?} win {:?} {ms:.0} ms",
                        p.support,
                        p.score,
                        p.feet_px[0] - tp.feet_px[0],
                        p.feet_px[1] - tp.feet_px[1],
                        e.map(|e| (e * 100.0).round()),
                        p.height_m.map(|h| (h * 100.0).round() / 100.0),
                        tp.bbox_px[3],
                        p.bbox_px.map(|x| x.round()),
                        p.window_px.map(|x| x.round()),
                    );
                }
                None => println!(
                    "{k} {w}x{h}: MISSED truth box {:?} ({} detections, best {:?}) {ms:.0} ms",
                    tp.bbox_px.map(|x| x.round()),
                    ps.len(),
                    ps.first()
                        .map(|p| (p.window_px.map(|x| x.round()), p.score))
                ),
            }
        }
        let f = ps
            .iter()
            .filter(|p| {
                !truth.players.iter().any(|tp| {
                    (p.feet_px[0] - tp.feet_px[0]).abs() < tp.bbox_px[2].max(10.0)
                        && (p.feet_px[1] - tp.feet_px[1]).abs() < tp.bbox_px[3] * 0.3
                })
            })
            .count();
        if std::env::var("DUMP").is_ok() {
            for (i, p) in ps.iter().enumerate() {
                if truth.players.iter().any(|tp| {
                    (p.feet_px[0] - tp.feet_px[0]).abs() < tp.bbox_px[2].max(10.0)
                        && (p.feet_px[1] - tp.feet_px[1]).abs() < tp.bbox_px[3] * 0.3
                }) {
                    continue;
                }
                let [x, y, bw, bh] = p.window_px;
                save_crop(
                    &img,
                    [x - bw * 0.2, y, bw * 1.4, bh * 1.5],
                    &format!("/tmp/pf_{k}_{i}.png"),
                );
            }
        }
        if f > 0 {
            println!(
                "   {f} false: {:?}",
                ps.iter()
                    .map(|p| (
                        p.window_px.map(|x| x.round()),
                        p.score,
                        p.support,
                        p.feet_px.map(|x| x.round())
                    ))
                    .collect::<Vec<_>>()
            );
        }
        falses += f;
    }
    errs.sort_by(f64::total_cmp);
    let pct = |p: f64| {
        errs.get(((errs.len() as f64 - 1.0) * p).round() as usize)
            .copied()
            .unwrap_or(f64::NAN)
    };
    println!(
        "found {found}/{total}, false {falses} in {n} images, feet error median {:.1} cm 90th {:.1} cm",
        pct(0.5) * 100.0,
        pct(0.9) * 100.0
    );
}
