//! Following a camera that turns and zooms: on rendered frames against the renderer's truth, and
//! through the pan and zoom of the Rome broadcast clip against a full calibration of its last
//! frame.

mod common;

use ballboy::calibration::follow::{line_support, CameraFollower, Follow};
use ballboy::calibration::{analyze, CalibrationOptions};
use ballboy::camera::Camera;
use ballboy::court::{Court, CourtPoint};
use ballboy::sim::render::render;
use ballboy::sim::scene::{RandomSceneOptions, Scene};

/// The largest image distance between where two cameras see the court's corners and centre.
fn image_gap_px(a: &Camera, b: &Camera) -> f64 {
    let pts = [
        (11.885, 5.485),
        (11.885, -5.485),
        (-11.885, 5.485),
        (-11.885, -5.485),
        (0.0, 0.0),
        (6.4, 0.0),
    ];
    pts.iter()
        .filter_map(|&(x, y)| {
            let p = CourtPoint::new(x, y);
            let (pa, pb) = (a.project_ground(p)?, b.project_ground(p)?);
            a.contains(pa).then(|| pa.distance(pb))
        })
        .fold(0.0, f64::max)
}

/// Rendered scenes: an unmoved frame is `Still`; the same scene from the camera turned by
/// 0.4° in pan, 0.15° in tilt and zoomed 2 % is `Moved`, with a camera that sees the court
/// within 1 px of the truth (a full calibration of the turned frame: 0.03–0.85 px) where the
/// old one was 6–20 px off. The follower knows the baseline width (a first frame's
/// calibration measures it).
#[test]
fn turned_and_zoomed_rendered_cameras_are_followed() {
    let mut followed = 0;
    let mut tried = 0;
    for seed in 1..=12u64 {
        let mut scene = Scene::random(seed, 1280, 720, RandomSceneOptions::default());
        let img = render(&scene);
        let Some(mut f) = CameraFollower::new(
            &img,
            scene.camera,
            scene.court,
            CalibrationOptions::default(),
        ) else {
            continue;
        };
        tried += 1;
        assert!(
            f.reference_support() > 0.8,
            "seed {seed}: support {:.2} on the truth camera",
            f.reference_support()
        );
        assert_eq!(f.update(&img), Follow::Still, "seed {seed}: unmoved frame");
        let old = scene.camera;
        scene.camera.pan_deg += 0.4;
        scene.camera.tilt_deg += 0.15;
        scene.camera.focal_px *= 1.02;
        let turned = render(&scene);
        let gap_before = image_gap_px(&old, &scene.camera);
        assert!(
            gap_before > 5.0,
            "seed {seed}: the move is {gap_before:.1} px"
        );
        match f.update(&turned) {
            Follow::Moved(c) => {
                let gap = image_gap_px(&c, &scene.camera);
                assert!(
                    gap < 1.0,
                    "seed {seed}: {gap:.2} px from the truth after the move"
                );
                followed += 1;
            }
            other => panic!("seed {seed}: {other:?} after a {gap_before:.0} px move"),
        }
        assert_eq!(
            f.update(&turned),
            Follow::Still,
            "seed {seed}: after the move"
        );
    }
    assert!(tried >= 8, "only {tried} scenes had the court in view");
    assert_eq!(followed, tried);
}

/// The Rome clip's camera pans by about 2.8° and zooms out by 3 % over frames 0084–0122: followed
/// frame by frame from the first frame's calibration, its camera on the last frame sees the
/// court within 3 px (2.4 measured) of a full calibration of that frame (the first frame's camera is
/// 141 px off there), and the court's lines are on its lines.
#[test]
fn rome_pan_and_zoom_are_followed() {
    let Some(dir) = common::shared("scenes/real_video/artlabss_broadcast_rome-clay") else {
        return;
    };
    let frames = common::files_ending(&dir, ".jpg");
    let load = |p: &std::path::Path| image::open(p).expect("frame").to_rgb8();
    let opts = CalibrationOptions::default();
    let first = load(&frames[0]);
    let cal = analyze(&first, &opts)
        .calibration
        .expect("court on frame 0");
    let court = Court {
        baseline_width_m: cal.baseline_width_m,
        ..Court::default()
    };
    let mut f = CameraFollower::new(&first, cal.camera, court, opts).expect("lines in view");
    let mut moved = 0;
    let mut last = first;
    for p in frames.iter().skip(1).filter(|p| {
        p.file_name()
            .is_some_and(|n| n.to_string_lossy().as_ref() <= "0122.jpg")
    }) {
        last = load(p);
        if let Follow::Moved(_) = f.update(&last) {
            moved += 1;
        }
    }
    let truth = analyze(&last, &opts)
        .calibration
        .expect("court on 0122")
        .camera;
    let stale = image_gap_px(&cal.camera, &truth);
    let gap = image_gap_px(f.camera(), &truth);
    assert!(
        stale > 50.0,
        "the first camera is {stale:.0} px off on 0122"
    );
    assert!(
        gap < 3.0,
        "followed camera {gap:.1} px from 0122's own ({moved} moves)"
    );
    let support = line_support(&last, f.camera(), &court).expect("lines in view");
    assert!(
        support >= 0.8 * f.reference_support(),
        "support {support:.2} against {:.2} on frame 0",
        f.reference_support()
    );
}
