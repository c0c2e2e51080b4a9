//! Tests of the people tracker: the search schedule and the association rules.

use super::assign::{same_pixels, ESTABLISHED_HITS, YOUNG_UNSEEN_S};
use super::looks::{EARLY_LOOKS, NEARER_TALLER, RESTING_DETECTOR_HITS};
use super::track::MAX_SPEED_MPS;
use super::*;
use crate::camera::ImagePoint;
use crate::vision::background::Blob;

/// While nobody is followed the whole frame is searched at least every
/// `search_when_empty_s` (a camera that was covered finds everyone again at once), not
/// only every `full_search_every` frames.
#[test]
fn an_empty_view_is_searched_often() {
    let cam = Camera::looking_at(320, 180, [17.0, 6.5, 4.0], [2.0, 0.0, 0.0], 220.0);
    let mut tr = PlayerTracker::new(cam, TrackerConfig::default());
    let svm = LinearSvm::default_people();
    let black = RgbImage::new(320, 180);
    assert!(tr.since_full_search_s().is_infinite());
    let dt = 0.1;
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        assert!(tr.step(&black, dt, &svm).is_empty());
        worst = worst.max(tr.since_full_search_s());
    }
    let every = TrackerConfig::default().search_when_empty_s;
    assert!(
        worst < every + 1e-9,
        "searched {worst} s ago, want under {every}"
    );
    assert!(
        (TrackerConfig::default().full_search_every as f64) * dt > 3.0 * every,
        "the empty-view rule is what keeps it short"
    );
}

/// A detector's person at the feet `g` (court metres) as seen by `cam`.
fn seen_at(cam: &Camera, g: CourtPoint) -> Player {
    let f = cam.project_ground(g).unwrap();
    Player {
        window_px: [f.u - 20.0, f.v - 90.0, 40.0, 100.0],
        bbox_px: [f.u - 15.0, f.v - 80.0, 30.0, 80.0],
        feet_px: [f.u, f.v],
        feet_court_m: Some([g.x, g.y]),
        height_m: Some(1.8),
        score: 1.0,
        support: 8,
    }
}

/// A person whose track's prediction drifted (a lunge: the filter ran on while the detector
/// missed them) is seen again 1.5 m away, beyond the gate: the same track takes them, no new
/// id is born; a person seen beyond `recover_m` of every track is somebody new.
#[test]
fn a_drifted_track_takes_its_person_back() {
    let cam = Camera::looking_at(1280, 720, [20.0, 2.0, 5.0], [0.0, 0.0, 0.0], 1000.0);
    let mut tr = PlayerTracker::new(cam, TrackerConfig::default());
    let start = CourtPoint::new(8.0, 0.0);
    tr.associate(vec![seen_at(&cam, start)], true);
    for t in &mut tr.tracks {
        t.predict(1.0 / 15.0, 4.0);
    }
    let gate = (tr.cfg.gate_sigmas * tr.tracks[0].sigma_m()).max(tr.cfg.gate_min_m);
    let back = CourtPoint::new(8.0, 1.5);
    assert!(back.distance(start) > gate, "beyond the gate ({gate} m)");
    tr.associate(vec![seen_at(&cam, back)], true);
    assert_eq!(tr.tracks.len(), 1, "no new track");
    assert_eq!(tr.tracks[0].id, 1);
    assert_eq!(tr.tracks[0].hits, 2);
    for t in &mut tr.tracks {
        t.predict(1.0 / 15.0, 4.0);
    }
    let far = CourtPoint::new(8.0, 1.5 + tr.cfg.recover_m + 0.5);
    tr.associate(vec![seen_at(&cam, far)], true);
    assert_eq!(tr.tracks.len(), 2, "somebody new");
    assert_eq!(tr.tracks[1].id, 2);
}

/// One person passing in front of another: their boxes cover each other but their feet are
/// apart in the picture. Two people followed for a while both stay (the hidden one coasts on
/// its filter); a young track born of a window on both goes; two tracks with the same feet
/// are one person and merge.
#[test]
fn a_hidden_person_keeps_their_track() {
    let cam = Camera::looking_at(1280, 720, [20.0, 0.0, 3.0], [0.0, 0.0, 0.0], 1000.0);
    let mut tr = PlayerTracker::new(cam, TrackerConfig::default());
    // The near player stands 3 m in front of the far one, on the camera's line of sight.
    let (near, far) = (CourtPoint::new(11.0, 0.0), CourtPoint::new(8.0, 0.0));
    let mut a = seen_at(&cam, near);
    let mut b = seen_at(&cam, far);
    a.bbox_px = [600.0, 300.0, 80.0, 200.0];
    b.bbox_px = [610.0, 310.0, 60.0, 150.0];
    assert!(overlap(&a.bbox_px, &b.bbox_px) > 0.5 && !same_pixels(&a, &b));
    tr.associate(vec![a, b], true);
    for t in &mut tr.tracks {
        t.hits = ESTABLISHED_HITS;
    }
    tr.tracks[1].unseen_s = 0.3; // hidden: the detector no longer sees them
    tr.prune();
    assert_eq!(tr.tracks.len(), 2, "both people stay");
    // A young track between them on the same pixels goes; the two people stay.
    tr.tracks[1].unseen_s = 0.0; // seen again (else the detection would be theirs, drifted)
    let mut c = seen_at(&cam, CourtPoint::new(9.5, 0.0));
    c.bbox_px = [605.0, 305.0, 70.0, 180.0];
    tr.associate(vec![c], true);
    assert_eq!(tr.tracks.len(), 3);
    tr.prune();
    let ids: Vec<u32> = tr.tracks.iter().map(|t| t.id).collect();
    assert_eq!(ids, vec![1, 2], "the young track went");
    // A blob on both boxes places neither.
    let before: Vec<CourtPoint> = tr.tracks.iter().map(Track::position).collect();
    let g = CourtPoint::new(10.5, 0.0);
    let f = cam.project_ground(g).unwrap();
    tr.follow_motion(vec![Blob {
        bbox_px: [598.0, 298.0, 84.0, 204.0],
        feet_px: [f.u, f.v],
        feet_court_m: g,
        height_m: 1.8,
        cells: 200,
    }]);
    let after: Vec<CourtPoint> = tr.tracks.iter().map(Track::position).collect();
    assert_eq!(before, after[..2], "neither track moved");
    assert_eq!(tr.tracks.len(), 2, "and the blob started no track");
}

/// A measurement far off the track (someone else's feet) cannot give it a speed no person runs.
#[test]
fn no_track_runs_faster_than_a_person() {
    let cam = Camera::looking_at(1280, 720, [20.0, 2.0, 5.0], [0.0, 0.0, 0.0], 1000.0);
    let mut tr = PlayerTracker::new(cam, TrackerConfig::default());
    tr.associate(vec![seen_at(&cam, CourtPoint::new(8.0, 0.0))], true);
    let t = &mut tr.tracks[0];
    t.predict(1.0 / 15.0, 4.0);
    t.update(
        CourtPoint::new(8.0, 3.0),
        0.05,
        seen_at(&cam, CourtPoint::new(8.0, 3.0)),
    );
    let speed = t.x[2].hypot(t.x[3]);
    assert!(speed <= MAX_SPEED_MPS + 1e-9, "{speed} m/s");
}

/// A tracker following one established person 6 m from the camera, their box `w` × `h`
/// pixels standing on their feet: the tracker, their detection and their feet in the image.
fn followed_near(w: f64, h: f64) -> (PlayerTracker, Player, ImagePoint) {
    let cam = Camera::looking_at(1280, 720, [20.0, 0.0, 3.0], [0.0, 0.0, 0.0], 1000.0);
    let mut tr = PlayerTracker::new(cam, TrackerConfig::default());
    let near = CourtPoint::new(14.0, 0.0);
    let mut a = seen_at(&cam, near);
    let f = cam.project_ground(near).unwrap();
    a.bbox_px = [f.u - w / 2.0, f.v - h, w, h];
    tr.associate(vec![a], true);
    tr.tracks[0].hits = ESTABLISHED_HITS;
    (tr, a, f)
}

/// A window inside a much taller followed person's box (their top half, which looks like
/// someone further back) and a window beside them whose feet came out on them (legs followed
/// down into the nearer person) place nobody; a window clear of them stands.
#[test]
fn a_window_on_a_nearer_person_places_nobody() {
    let (tr, _, f) = followed_near(120.0, 340.0);
    let cam = tr.camera;
    // Its top half, as a person further back.
    let mut top = seen_at(&cam, CourtPoint::new(9.0, 0.0));
    top.bbox_px = [f.u - 40.0, f.v - 330.0, 80.0, 170.0];
    top.feet_px = [f.u, f.v - 160.0];
    assert!(tr.hidden_by_nearer(&top), "a part of the nearer person");
    // Someone beside and behind, their feet found on the nearer person's arm.
    let mut beside = top;
    beside.bbox_px = [f.u - 150.0, f.v - 300.0, 70.0, 150.0];
    beside.feet_px = [f.u - 70.0, f.v - 150.0];
    assert!(tr.hidden_by_nearer(&beside), "feet on the nearer person");
    // Clear of them.
    let clear = seen_at(&cam, CourtPoint::new(9.0, 4.0));
    assert!(!tr.hidden_by_nearer(&clear));
}

/// Someone behind a followed person of about their own size in the picture: a window round the
/// nearer person that reaches well above their head, its feet on their legs, is the one behind
/// with the nearer one's legs, and places nobody; a window of the one behind beside the nearer
/// person, its feet their own, stands, and so does a window round the nearer person alone.
#[test]
fn a_window_over_a_nearer_persons_head_places_nobody() {
    let (tr, a, f) = followed_near(40.0, 115.0);
    // The head of someone behind 50 px over theirs, the feet at their knees: taller than them.
    let mut over = a;
    over.bbox_px = [f.u - 24.0, f.v - 165.0, 48.0, 130.0];
    over.feet_px = [f.u, f.v - 35.0];
    assert!(
        over.bbox_px[3] * NEARER_TALLER > a.bbox_px[3],
        "not the taller rule"
    );
    assert!(
        tr.hidden_by_nearer(&over),
        "the one behind on the nearer one's legs"
    );
    // The one behind beside them, their own feet between the nearer one's box and its margin.
    let mut beside = over;
    beside.bbox_px = [f.u + 8.0, f.v - 165.0, 30.0, 90.0];
    beside.feet_px = [f.u + 23.0, f.v - 75.0];
    assert!(!tr.hidden_by_nearer(&beside), "beside, not on them");
    // A window round the nearer person alone, its top a little above theirs.
    let mut round = a;
    round.bbox_px = [f.u - 22.0, f.v - 122.0, 44.0, 120.0];
    round.feet_px = [f.u, f.v - 2.0];
    assert!(!tr.hidden_by_nearer(&round), "the nearer person themselves");
}

/// A young track that goes unseen while a person confirmed in the frame stands in front of it
/// (their feet lower in the picture, their box taller than its and on its predicted one) is
/// hidden, not gone: it coasts up to `max_unseen_s` as an established one does, and goes as
/// soon as nobody hides it.
#[test]
fn a_young_track_hidden_behind_someone_coasts() {
    let (mut tr, _, _) = followed_near(80.0, 230.0);
    let cam = tr.camera;
    tr.associate(vec![seen_at(&cam, CourtPoint::new(8.0, 0.2))], true);
    assert_eq!(tr.tracks.len(), 2);
    tr.tracks[1].hits = 2;
    tr.tracks[1].unseen_s = YOUNG_UNSEEN_S + 0.05;
    assert!(tr.behind_someone(1), "in front of it: the nearer person");
    assert!(
        !tr.behind_someone(0),
        "nobody in front of the nearer person"
    );
    tr.prune();
    assert_eq!(tr.tracks.len(), 2, "hidden, it coasts");
    // The nearer person steps aside.
    let aside = CourtPoint::new(14.0, 3.0);
    let g = cam.project_ground(aside).unwrap();
    tr.tracks[0].last.bbox_px = [g.u - 40.0, g.v - 230.0, 80.0, 230.0];
    tr.tracks[0].last.feet_px = [g.u, g.v];
    tr.tracks[0].x[1] = aside.y;
    assert!(!tr.behind_someone(1));
    tr.prune();
    let ids: Vec<u32> = tr.tracks.iter().map(|t| t.id).collect();
    assert_eq!(ids, vec![1], "in view and unseen, the young one went");
}

/// A young track that goes unseen goes soon; an established one coasts up to `max_unseen_s`.
#[test]
fn a_young_unseen_track_goes_soon() {
    let cam = Camera::looking_at(1280, 720, [20.0, 2.0, 5.0], [0.0, 0.0, 0.0], 1000.0);
    let mut tr = PlayerTracker::new(cam, TrackerConfig::default());
    tr.associate(
        vec![
            seen_at(&cam, CourtPoint::new(8.0, -3.0)),
            seen_at(&cam, CourtPoint::new(8.0, 3.0)),
        ],
        true,
    );
    tr.tracks[0].hits = ESTABLISHED_HITS - 1;
    tr.tracks[1].hits = ESTABLISHED_HITS;
    for t in &mut tr.tracks {
        t.unseen_s = YOUNG_UNSEEN_S + 0.05;
    }
    assert!(YOUNG_UNSEEN_S + 0.05 < tr.cfg.max_unseen_s);
    tr.prune();
    let ids: Vec<u32> = tr.tracks.iter().map(|t| t.id).collect();
    assert_eq!(ids, vec![2], "the young one went");
}

/// A person walking at the camera looks taller frame after frame: where the filter predicts
/// them nearer, their box is taller by as much as a person standing there (so a window on the
/// upper body of someone walking out of the frame's bottom is told from a person behind
/// them), anchored at the predicted feet; where it predicts them where they were seen, the box
/// is the one seen.
#[test]
fn the_predicted_box_grows_as_a_person_nears() {
    let cam = Camera::looking_at(1280, 720, [20.0, 0.0, 3.0], [0.0, 0.0, 0.0], 1000.0);
    let mut tr = PlayerTracker::new(cam, TrackerConfig::default());
    let seen = CourtPoint::new(10.0, 0.0);
    let det = seen_at(&cam, seen);
    tr.associate(vec![det], true);
    let same = tr.predicted_box(&tr.tracks[0]);
    for (a, b) in same.iter().zip(det.bbox_px) {
        assert!((a - b).abs() < 1e-6, "{same:?} against {:?}", det.bbox_px);
    }
    // The filter now puts them 4 m nearer the camera.
    let near = CourtPoint::new(14.0, 0.0);
    tr.tracks[0].x[0] = near.x;
    let b = tr.predicted_box(&tr.tracks[0]);
    let tall = |g: CourtPoint| {
        let f = cam.project_ground(g).unwrap();
        f.distance(cam.project([g.x, g.y, 1.8]).unwrap())
    };
    let want = det.bbox_px[3] * tall(near) / tall(seen);
    assert!(want > 1.3 * det.bbox_px[3], "the test walks far enough");
    assert!((b[3] - want).abs() < 1e-6, "height {} against {want}", b[3]);
    let f = cam.project_ground(near).unwrap();
    let k = b[3] / det.bbox_px[3];
    assert!((b[1] - (f.v - 80.0 * k)).abs() < 1e-6, "top {} px", b[1]);
    assert!((b[0] - (f.u - 15.0 * k)).abs() < 1e-6, "left {} px", b[0]);
}

/// A track the motion started (someone the whole-frame search missed) is looked at by the
/// detector on its first frames, even off its turn, so that it is confirmed at once; a track
/// the motion started on someone else's box (a limb of theirs moving) waits for its turn, and
/// so does one confirmed by the motion `EARLY_LOOKS` times.
#[test]
fn a_track_from_motion_is_looked_at_at_once_unless_on_someone() {
    let cam = Camera::looking_at(1280, 720, [20.0, 0.0, 3.0], [0.0, 0.0, 0.0], 1000.0);
    let mut tr = PlayerTracker::new(cam, TrackerConfig::default());
    let (person, alone, beside) = (
        CourtPoint::new(10.0, 0.0),
        CourtPoint::new(10.0, 4.0),
        CourtPoint::new(10.0, 1.0),
    );
    tr.associate(vec![seen_at(&cam, person)], true);
    tr.associate(vec![seen_at(&cam, alone), seen_at(&cam, beside)], false);
    assert_eq!(tr.tracks.len(), 3);
    let bg = Background::new(1280, 720);
    let fg = vec![false; 1280 * 720];
    let motion = Motion {
        background: &bg,
        fg: &fg,
        blobs: &[],
    };
    let every = tr.cfg.detector_every;
    // A frame off the turn of both motion tracks (ids 2 and 3).
    let frame = (0..every * 3)
        .find(|f| (0..2).all(|i| !(f + 2 + i).is_multiple_of(every)))
        .expect("a frame off both turns");
    let dt = 1.0 / 15.0;
    assert_eq!(
        tr.motion_vouches(1, &motion, frame, dt),
        Vouch::Due,
        "alone"
    );
    assert_eq!(
        tr.motion_vouches(2, &motion, frame, dt),
        Vouch::Later,
        "beside"
    );
    tr.tracks[1].hits = EARLY_LOOKS;
    assert_eq!(
        tr.motion_vouches(1, &motion, frame, dt),
        Vouch::Later,
        "later"
    );
}

/// A seated person's windows jitter, and the filter reads that as speed: with nothing moving
/// in their box for `quiet_s`, nor where the filter predicts them, they are at rest all the
/// same; not before `quiet_s` (the first frames' background holds a walker who sets off), and
/// not with something moving where they are predicted. Once at rest for `long_rest_s`, the
/// detector looks at them on every `rest_detector_every`-th frame only, and anything moving in
/// their box ends the rest.
#[test]
fn a_jittery_track_with_nothing_moving_rests() {
    let cam = Camera::looking_at(1280, 720, [20.0, 0.0, 3.0], [0.0, 0.0, 0.0], 1000.0);
    let mut tr = PlayerTracker::new(cam, TrackerConfig::default());
    tr.associate(vec![seen_at(&cam, CourtPoint::new(10.0, 0.0))], true);
    let cfg = tr.cfg;
    let dt = 1.0 / 15.0;
    let t = &mut tr.tracks[0];
    // Confirmed by the detector a frame ago, its filter reading 1.2 m/s across the view.
    t.since_detector_s = dt;
    t.x[3] = 2.0 * cfg.rest_mps;
    let bg = Background::new(1280, 720);
    let step = f64::from(super::super::background::STEP);
    let cols = (1280.0 / step) as usize;
    let fg = vec![false; cols * (720.0 / step) as usize];
    let motion = Motion {
        background: &bg,
        fg: &fg,
        blobs: &[],
    };
    // A frame off its turn (id 1) for both periods.
    let off = (1..100u64)
        .find(|f| {
            !(f + 1).is_multiple_of(cfg.detector_every)
                && !(f + 1).is_multiple_of(cfg.rest_detector_every)
        })
        .expect("a frame off its turns");
    assert_eq!(
        tr.motion_vouches(0, &motion, off, dt),
        Vouch::No,
        "not quiet yet"
    );
    tr.tracks[0].quiet_s = cfg.quiet_s;
    assert_eq!(
        tr.motion_vouches(0, &motion, off, dt),
        Vouch::AtRest,
        "quiet"
    );
    // Something moves where the filter puts them now, a metre from where they were seen.
    tr.tracks[0].x[1] = 1.0;
    let pred = grown(tr.predicted_box(&tr.tracks[0]));
    let last = grown(tr.tracks[0].last.bbox_px);
    assert!(
        overlap(&pred, &last) < 0.5,
        "the prediction left the last box"
    );
    let mut moved = fg.clone();
    let (c0, r0) = ((pred[0] / step) as usize + 1, (pred[1] / step) as usize + 1);
    for r in r0..r0 + (pred[3] / step) as usize - 2 {
        for c in c0..c0 + (pred[2] / step) as usize - 2 {
            let cell = [c as f64 * step, r as f64 * step, step, step];
            if overlap(&last, &cell) <= 0.0 {
                moved[r * cols + c] = true;
            }
        }
    }
    assert!(bg.moving_share(&moved, last) <= cfg.rest_moving);
    let motion = Motion {
        background: &bg,
        fg: &moved,
        blobs: &[],
    };
    assert_ne!(
        tr.motion_vouches(0, &motion, off, dt),
        Vouch::AtRest,
        "walked on"
    );
    // At rest for long: the old turn passes, the long one comes.
    tr.tracks[0].x[1] = 0.0;
    tr.tracks[0].rest_s = cfg.long_rest_s;
    tr.tracks[0].since_detector_s = 3.0 * dt;
    let motion = Motion {
        background: &bg,
        fg: &fg,
        blobs: &[],
    };
    let old_turn = (1..100u64)
        .find(|f| {
            (f + 1).is_multiple_of(cfg.detector_every)
                && !(f + 1).is_multiple_of(cfg.rest_detector_every)
        })
        .expect("an old turn");
    assert_eq!(tr.motion_vouches(0, &motion, old_turn, dt), Vouch::AtRest);
    let long_turn = cfg.rest_detector_every - 1;
    assert_eq!(tr.motion_vouches(0, &motion, long_turn, dt), Vouch::Due);
}

/// Two tracks of one person merge into the older: a young track (born of a blob beside a player,
/// on their shadow) that drifts onto them and is confirmed there while their own track is not
/// does not take their id; the older track goes on from the younger's sighting.
#[test]
fn two_tracks_of_one_person_keep_the_older_id() {
    let cam = Camera::looking_at(1280, 720, [20.0, 2.0, 5.0], [0.0, 0.0, 0.0], 1000.0);
    let mut tr = PlayerTracker::new(cam, TrackerConfig::default());
    let (player, beside) = (CourtPoint::new(8.0, 0.0), CourtPoint::new(8.0, 1.0));
    tr.associate(vec![seen_at(&cam, player), seen_at(&cam, beside)], true);
    assert_eq!(tr.tracks.len(), 2);
    tr.tracks[0].hits = ESTABLISHED_HITS;
    // The young track's detection lands on the player, whose own track missed this frame.
    let on_player = CourtPoint::new(8.0, 0.2);
    tr.tracks[0].unseen_s = 0.2;
    for _ in 0..4 {
        tr.confirm(1, seen_at(&cam, on_player), on_player, true);
    }
    let newer = tr.tracks[1].position();
    assert!(newer.distance(tr.tracks[0].position()) < tr.cfg.merge_m);
    tr.prune();
    assert_eq!(tr.tracks.len(), 1, "one person, one track");
    let t = &tr.tracks[0];
    assert_eq!(t.id, 1, "the older id");
    assert_eq!(t.position(), newer, "the newer sighting");
    assert_eq!(t.unseen_s, 0.0);
    assert_eq!(t.hits, ESTABLISHED_HITS);
    assert_eq!(t.detector_hits, 6, "both tracks' detections count");
}

/// A person at rest the detector missed on their turn: looked at again on the next frame while
/// the detector has found them only a few times (a window on clutter, seen once, soon goes),
/// on their next turn once it has found them time and again (nothing moved: they are there).
#[test]
fn a_proven_person_at_rest_missed_once_waits_for_the_turn() {
    let cam = Camera::looking_at(1280, 720, [20.0, 0.0, 3.0], [0.0, 0.0, 0.0], 1000.0);
    let mut tr = PlayerTracker::new(cam, TrackerConfig::default());
    tr.associate(vec![seen_at(&cam, CourtPoint::new(10.0, 0.0))], true);
    let (cfg, dt) = (tr.cfg, 1.0 / 15.0);
    let t = &mut tr.tracks[0];
    t.quiet_s = cfg.quiet_s;
    // Its turn came a frame ago and the detector did not find it.
    t.since_detector_s = (cfg.detector_every + 1) as f64 * dt;
    let bg = Background::new(1280, 720);
    let step = f64::from(super::super::background::STEP);
    let fg = vec![false; (1280.0 / step) as usize * (720.0 / step) as usize];
    let motion = Motion {
        background: &bg,
        fg: &fg,
        blobs: &[],
    };
    let turn = |f: u64| (f + 1).is_multiple_of(cfg.detector_every);
    let off = (1..100u64)
        .find(|&f| !turn(f))
        .expect("a frame off its turn");
    let on = (1..100u64).find(|&f| turn(f)).expect("its turn");
    let vouch = |tr: &PlayerTracker, f| tr.motion_vouches(0, &motion, f, dt);
    assert_eq!(tr.tracks[0].detector_hits, 1);
    assert_eq!(vouch(&tr, off), Vouch::Due, "seen once");
    tr.tracks[0].detector_hits = RESTING_DETECTOR_HITS;
    assert_eq!(vouch(&tr, off), Vouch::AtRest, "proven");
    assert_eq!(vouch(&tr, on), Vouch::Due, "its turn");
    // Something moves in its box: looked at at once.
    tr.tracks[0].quiet_s = 0.0;
    assert_eq!(vouch(&tr, off), Vouch::Due, "moving");
}

/// A second window on a followed person's other leg (a wide stance: on Shanghai's far player
/// the two windows' feet were 0.9 m apart on the court, on the same row of the picture) starts
/// no track; a window as near but further back (a row higher), or further to the side, does.
#[test]
fn a_window_beside_a_followed_person_is_a_part_of_them() {
    let cam = Camera::looking_at(1280, 720, [20.0, 2.0, 5.0], [0.0, 0.0, 0.0], 1000.0);
    let mut tr = PlayerTracker::new(cam, TrackerConfig::default());
    let player = CourtPoint::new(8.0, 0.0);
    tr.associate(vec![seen_at(&cam, player)], true);
    tr.tracks[0].hits = ESTABLISHED_HITS;
    let step = |tr: &mut PlayerTracker, other: CourtPoint| {
        for t in &mut tr.tracks {
            t.predict(1.0 / 15.0, 4.0);
        }
        tr.associate(vec![seen_at(&cam, player), seen_at(&cam, other)], true);
        tr.tracks.len()
    };
    let leg = CourtPoint::new(8.0, 0.9);
    let gate = (tr.cfg.gate_sigmas * tr.tracks[0].sigma_m()).max(tr.cfg.gate_min_m);
    assert!(leg.distance(player) > gate, "beyond the gate ({gate} m)");
    assert_eq!(step(&mut tr, leg), 1, "the other leg");
    assert_eq!(
        step(&mut tr, CourtPoint::new(8.9, 0.0)),
        2,
        "someone behind"
    );
    tr.tracks.truncate(1);
    assert_eq!(
        step(&mut tr, CourtPoint::new(8.0, 1.3)),
        2,
        "someone beside"
    );
}
