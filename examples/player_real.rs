//! Dev tool: players found on one real image with the calibration fitted to it, under a few
//! option sets (defaults; smaller scales; no figure filter; weaker support), near a pixel.
//! `player_real IMAGE U V`
use ballboy::calibration::{analyze, CalibrationOptions};
use ballboy::vision::hog::LinearSvm;
use ballboy::vision::people::{detect_players, PlayerOptions};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let img = image::open(&a[1]).unwrap().to_rgb8();
    let (u, v): (f64, f64) = (a[2].parse().unwrap(), a[3].parse().unwrap());
    let cam = analyze(&img, &CalibrationOptions::default())
        .calibration
        .ok()
        .map(|c| c.camera);
    let svm = LinearSvm::default_people();
    let d = PlayerOptions::default();
    let sets = [
        ("default", d),
        (
            "min_scale 0.35",
            PlayerOptions {
                min_scale: 0.35,
                ..d
            },
        ),
        (
            "no figure",
            PlayerOptions {
                min_figure_rows: 0.0,
                ..d
            },
        ),
        (
            "support 1, thr -2.5",
            PlayerOptions {
                min_support: 1,
                threshold: -2.5,
                ..d
            },
        ),
        (
            "all",
            PlayerOptions {
                min_scale: 0.35,
                min_figure_rows: 0.0,
                min_support: 1,
                threshold: -2.5,
                ..d
            },
        ),
    ];
    for (name, o) in sets {
        let ps = detect_players(&img, cam.as_ref(), &svm, &o);
        let near: Vec<_> = ps
            .iter()
            .filter(|p| (p.feet_px[0] - u).abs() < 60.0 && (p.feet_px[1] - v).abs() < 80.0)
            .map(|p| (p.bbox_px.map(|x| x.round()), p.score, p.support))
            .collect();
        println!("{name}: {} players; near: {near:?}", ps.len());
    }
}
