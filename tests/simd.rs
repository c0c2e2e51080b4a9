//! The hot loops give the same results bit for bit whether they run on AVX2 or on baseline
//! x86-64 instructions (`ballboy::simd`): the gradients, the people search with and without a
//! camera, the balls and the people tracker, on rendered scenes from several viewpoints (a high
//! camera's leaning people included) and on a real broadcast frame. Each pipeline runs on a
//! one-thread pool, so that every `fast` of it is on the thread `baseline` covers.

mod common;

use ballboy::camera::Camera;
use ballboy::sim::render::render;
use ballboy::sim::{RandomSceneOptions, Scene};
use ballboy::simd::{baseline, wide};
use ballboy::vision::ball::{detect_balls, BallOptions};
use ballboy::vision::hog::{self, DetectOptions, LinearSvm};
use ballboy::vision::people::{detect_players, PlayerOptions};
use ballboy::vision::player_tracker::{PlayerTracker, TrackerConfig};
use image::RgbImage;

/// `f()` on a pool of one thread, once as it runs and once on baseline instructions: both
/// results as their debug text (equal text is equal bits: floats print exactly), and the first.
fn both<R: std::fmt::Debug + Send>(f: impl Fn() -> R + Sync) -> (String, String, R) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
    let fast = pool.install(&f);
    let slow = pool.install(|| baseline(|| format!("{:?}", f())));
    (format!("{fast:?}"), slow, fast)
}

/// Everything the frame goes through: the gradients, the players found with the camera and on
/// the whole image, the balls, and a tracker's steps over the frame and its shifted copies. Returns
/// how many people were tracked on the last step (the checks compared something).
fn check_frame(name: &str, img: &RgbImage, cam: &Camera, svm: &LinearSvm) -> usize {
    let g = both(|| {
        let g = hog::gradients(img);
        (g.weights, g.bins)
    });
    assert_eq!(g.0, g.1, "{name}: gradients");
    let players = both(|| detect_players(img, Some(cam), svm, &PlayerOptions::default()));
    assert_eq!(players.0, players.1, "{name}: players");
    let balls = both(|| detect_balls(img, Some(cam), &BallOptions::default()));
    assert_eq!(balls.0, balls.1, "{name}: balls");
    // The whole-image scan (no camera) on a corner: the pyramid's resized levels.
    let corner = image::imageops::crop_imm(img, 0, 0, 400.min(img.width()), 300.min(img.height()))
        .to_image();
    let whole = both(|| hog::detect_multiscale(&corner, svm, &DetectOptions::default()));
    assert_eq!(whole.0, whole.1, "{name}: whole-image scan");
    // Three steps, the frame moving a few pixels each: the crops round the people.
    let frames: Vec<RgbImage> = (0..3)
        .map(|k| {
            let mut f = img.clone();
            image::imageops::overlay(&mut f, img, 3 * k, k);
            f
        })
        .collect();
    let tracked = both(|| {
        let mut t = PlayerTracker::new(*cam, TrackerConfig::default());
        frames
            .iter()
            .map(|f| t.step(f, 1.0 / 15.0, svm))
            .collect::<Vec<_>>()
    });
    assert_eq!(tracked.0, tracked.1, "{name}: tracked people");
    tracked.2.last().map_or(0, Vec::len)
}

#[test]
fn wide_and_baseline_instructions_agree_on_rendered_scenes() {
    eprintln!("this CPU runs the fast paths on AVX2: {}", wide());
    let svm = LinearSvm::default_people();
    let mut people = 0;
    for seed in [3u64, 11, 27] {
        let scene = Scene::random(
            seed,
            960,
            540,
            RandomSceneOptions {
                net_and_player: Some(true),
                balls: Some(3),
                ..RandomSceneOptions::default()
            },
        );
        people += check_frame(
            &format!("seed {seed}"),
            &render(&scene),
            &scene.camera,
            &svm,
        );
    }
    assert!(people >= 2, "{people} people tracked in the three scenes");
}

#[test]
fn wide_and_baseline_instructions_agree_on_a_real_frame() {
    let Some(dir) = common::shared("scenes/real_video/artlabss_broadcast_rome-clay") else {
        return;
    };
    let load = |f: &str| {
        image::open(dir.join(f))
            .unwrap_or_else(|e| panic!("{f}: {e}"))
            .to_rgb8()
    };
    let first = load("0000.jpg");
    let cam = ballboy::calibration::analyze(&first, &Default::default())
        .calibration
        .expect("Rome's first frame calibrates")
        .camera;
    let svm = LinearSvm::default_people();
    let people = check_frame("Rome 0060", &load("0060.jpg"), &cam, &svm);
    assert!(people >= 2, "{people} people tracked on Rome");
}
