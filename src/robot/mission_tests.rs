//! Unit tests of [`super`] (the mission's rules, step by step).

use super::*;
use crate::robot::drive::DiffDrive;

fn obs(t: f64, pose: Pose, players: &[Person]) -> Observation<'_> {
    Observation::seen(t, pose, players)
}

/// A person placed less surely is kept further from: the halt for a person too close and
/// the planned path both use the keep-out grown by twice the σ; a tracker's jitter within
/// that σ is not a person moving, so a halted retrieval resumes.
#[test]
fn keep_out_grows_with_sigma_and_jitter_is_standing() {
    let start = Pose {
        x_m: 1.0,
        y_m: 1.0,
        heading_rad: 0.0,
    };
    let near = |sigma_m: f64| Person {
        id: 4,
        feet_m: CourtPoint::new(1.0, 3.6),
        velocity_mps: [0.0; 2],
        sigma_m,
    };
    // 2.6 m away: outside a sure person's 2 m keep-out (+5 cm), inside an unsure one's.
    for (sigma, halts) in [(0.0, false), (0.4, true)] {
        let mut m = Mission::new(
            CourtPoint::new(9.0, 1.5),
            start.point(),
            MissionConfig::default(),
        );
        let acts = m.step(&obs(0.0, start, &[near(sigma)]));
        assert_eq!(
            m.halted() == Some(HaltReason::PlayerTooClose),
            halts,
            "σ {sigma}: {acts:?}"
        );
    }
    // The plan keeps the grown disc's distance from an unsure person.
    let mut m = Mission::new(
        CourtPoint::new(9.0, 1.0),
        start.point(),
        MissionConfig::default(),
    );
    let unsure = Person {
        id: 1,
        feet_m: CourtPoint::new(5.0, 1.0),
        velocity_mps: [0.0; 2],
        sigma_m: 0.3,
    };
    m.step(&obs(0.0, start, &[unsure]));
    let path = m.path().to_vec();
    assert!(path.len() > 1);
    let grown = [Disc {
        centre: unsure.feet_m,
        radius_m: 2.0 + 2.0 * 0.3,
    }];
    assert!(check_path(&path, &grown).ok(), "the path clears 2 m + 2σ");
    // Jitter of a standing person (within 2σ + still_m) is standing; a step is not.
    let mut m = Mission::new(
        CourtPoint::new(9.0, 1.0),
        start.point(),
        MissionConfig::default(),
    );
    let at = |x: f64| Person {
        feet_m: CourtPoint::new(x, 6.0),
        ..unsure
    };
    m.note_players(&[at(5.0)], 0.0);
    m.note_players(&[at(5.3)], 1.0);
    assert_eq!(m.players_moved_at_s, 0.0, "0.3 m of jitter at σ 0.3 m");
    m.note_players(&[at(6.0)], 2.0);
    assert_eq!(m.players_moved_at_s, 2.0, "a 1 m step is moving");
    m.note_players(&[at(6.0), Person { id: 9, ..at(0.0) }], 3.0);
    assert_eq!(m.players_moved_at_s, 3.0, "someone new");
}

/// With perfect tracking: to the ball, grab, back, release; faults halt at once and the
/// mission resumes when they clear.
#[test]
fn retrieves_and_halts() {
    let players = [Person::standing(CourtPoint::new(5.0, 1.0))];
    let start = Pose {
        x_m: 1.0,
        y_m: 1.0,
        heading_rad: 0.0,
    };
    let mut m = Mission::new(
        CourtPoint::new(9.0, 1.5),
        start.point(),
        MissionConfig::default(),
    );
    let mut robot = DiffDrive::ev3(start);
    let dt = 1.0 / 30.0;
    let mut t = 0.0;
    let mut powers = [0, 0];
    let mut halted_link = false;
    while !m.finished() && t < 200.0 {
        let link_ok = !(20.0..21.0).contains(&t);
        let o = Observation {
            link_ok,
            ..obs(t, robot.pose, &players)
        };
        for a in m.step(&o) {
            match a {
                Action::Drive { left, right } => powers = [left, right],
                Action::Stop => {
                    powers = [0, 0];
                    if !link_ok {
                        halted_link = true;
                    }
                }
                Action::Gripper(_) => {}
            }
        }
        if !link_ok {
            assert_eq!(powers, [0, 0], "stopped while the link is down");
        }
        robot.step(powers, dt, [0.0; 2]);
        assert!(
            robot.pose.point().distance(players[0].feet_m) > 2.0,
            "keep-out entered"
        );
        t += dt;
    }
    assert_eq!(m.phase, Phase::Done, "at {t:.1} s");
    assert!(halted_link);
    assert!(robot.pose.point().distance(start.point()) < 0.1);
    assert_eq!(m.halts[0].reason, HaltReason::LinkLost);
    // STOP halts and stays halted.
    let mut m = Mission::new(
        CourtPoint::new(9.0, 1.5),
        start.point(),
        MissionConfig::default(),
    );
    assert!(matches!(
        m.step(&obs(0.0, start, &[]))[0],
        Action::Drive { .. }
    ));
    assert_eq!(m.stop_pressed(0.1), Action::Stop);
    assert!(m.step(&obs(0.2, start, &[])).is_empty());
    assert!(m.step(&obs(5.0, start, &[])).is_empty());
    m.resume();
    assert!(matches!(
        m.step(&obs(5.1, start, &[]))[0],
        Action::Drive { .. }
    ));
    // A player stepping onto the path halts with that reason.
    let blocker = [Person::standing(CourtPoint::new(5.0, 1.2))];
    assert_eq!(m.step(&obs(5.2, start, &blocker)), vec![Action::Stop]);
    assert_eq!(m.halted(), Some(HaltReason::PlayerInPath));
    // In sight of a camera, the plan keeps out of the ground the player hides from it.
    let cam = [20.0, 0.0, 3.0];
    let hidden = super::leg::occlusion_discs(CourtPoint::new(10.0, 0.0), cam, 2.0, 12.0);
    assert!(hidden.len() > 3);
    assert!(hidden
        .iter()
        .all(|d| d.centre.y.abs() < 1e-9 && d.centre.x < 8.5));
    let mut m = Mission::new(
        CourtPoint::new(1.0, 5.0),
        CourtPoint::new(16.0, 1.0),
        MissionConfig::default(),
    )
    .with_camera(cam);
    let here = Pose {
        x_m: 16.0,
        y_m: 1.0,
        heading_rad: 0.0,
    };
    m.step(&obs(
        0.0,
        here,
        &[Person::standing(CourtPoint::new(10.0, 0.0))],
    ));
    let path = m.path().to_vec();
    assert!(check_path(&path, &hidden).ok(), "the path stays in sight");
    // Lost tracking halts.
    let m = halted_by_lost_tracking(start);
    assert_eq!(m.halted(), Some(HaltReason::TrackingLost));
    assert_eq!(m.status(), "halted, the camera lost the robot");
}

/// A mission from `start` whose second step lost the robot (and stopped the wheels).
fn halted_by_lost_tracking(start: Pose) -> Mission {
    let mut m = Mission::new(
        CourtPoint::new(9.0, 1.5),
        start.point(),
        MissionConfig::default(),
    );
    m.step(&obs(0.0, start, &[]));
    let lost = Observation {
        lost_for_s: 0.1,
        ..obs(0.1, start, &[])
    };
    assert_eq!(m.step(&lost), vec![Action::Stop]);
    m
}

/// After the camera lost the robot it may have been blind to people too: seen again, the
/// robot waits until a whole-frame search for people has run since.
#[test]
fn no_resume_before_people_were_looked_for() {
    let start = Pose {
        x_m: 1.0,
        y_m: 1.0,
        heading_rad: 0.0,
    };
    let mut m = halted_by_lost_tracking(start);
    // Seen again, but nobody has been looked for since: it waits, however long.
    let mut t = 0.1;
    while t < 3.0 {
        t += 1.0 / 30.0;
        let stale = Observation {
            people_search_age_s: t,
            ..obs(t, start, &[])
        };
        assert!(m.step(&stale).is_empty(), "no move at {t:.2} s");
    }
    assert_eq!(m.halted(), Some(HaltReason::TrackingLost));
    // A whole-frame search after the robot came back: it goes on.
    let mut resumed = false;
    for k in 0..30 {
        t += 1.0 / 30.0;
        let fresh = Observation {
            people_search_age_s: 0.1 + f64::from(k) / 30.0,
            ..obs(t, start, &[])
        };
        resumed |= m
            .step(&fresh)
            .iter()
            .any(|a| matches!(a, Action::Drive { .. }));
    }
    assert!(resumed && m.halted().is_none());
}
