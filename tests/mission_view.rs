//! The retrieval stays where the camera can follow the robot: a re-plan after a halt waits for a
//! route inside the view rather than drive out of it (a blind robot out of view is lost for
//! good), and goes on once one exists.

use ballboy::camera::Camera;
use ballboy::court::CourtPoint;
use ballboy::robot::mission::{Action, HaltReason, Mission, MissionConfig, Observation};
use ballboy::robot::view::{out_of_view_discs, trackable};
use ballboy::world::{Person, Pose};

/// A long lens behind the near baseline, 4 m up, looking down the centre line: it sees a strip
/// of court 4 m wide round the centre service line, 12.5 m away.
fn narrow_camera() -> Camera {
    Camera::new(1280, 720, [16.0, 0.0, 4.0], 180.0, 18.0, 4000.0)
}

fn obs(t_s: f64, pose: Pose, players: &[Person]) -> Observation<'_> {
    Observation::seen(t_s, pose, players)
}

#[test]
fn a_halted_robot_waits_for_a_route_in_view() {
    let cam = narrow_camera();
    let (start, ball) = (CourtPoint::new(6.0, 0.0), CourtPoint::new(1.0, 0.0));
    assert!(trackable(&cam, start) && trackable(&cam, ball));
    assert!(
        !trackable(&cam, CourtPoint::new(3.5, 2.0)),
        "the strip is narrow"
    );
    assert!(!out_of_view_discs(&cam).is_empty());
    let pose = Pose {
        x_m: start.x,
        y_m: start.y,
        heading_rad: std::f64::consts::PI,
    };
    let mut m = Mission::new(ball, start, MissionConfig::default()).with_view(&cam);
    // Nobody about: straight down the strip.
    assert!(matches!(
        m.step(&obs(0.0, pose, &[]))[..],
        [Action::Drive { .. }]
    ));
    assert!(m.path().iter().all(|p| trackable(&cam, *p)));
    assert_eq!(m.status(), "driving to the ball");
    // Someone steps into the strip: halted, and the only ways round leave the view.
    let blocker = [Person::standing(CourtPoint::new(3.5, 0.0))];
    assert_eq!(m.step(&obs(0.1, pose, &blocker)), vec![Action::Stop]);
    assert_eq!(m.halted(), Some(HaltReason::PlayerInPath));
    let mut t = 0.1;
    while t < 5.0 {
        t += 1.0 / 30.0;
        assert!(
            m.step(&obs(t, pose, &blocker)).is_empty(),
            "waits at {t:.2} s"
        );
    }
    assert_eq!(m.halted(), Some(HaltReason::PlayerInPath));
    // The operator is told why it waits.
    assert_eq!(
        m.status(),
        "halted, a player in the path: waiting for a safe route the camera can follow"
    );
    // They walk off: the robot goes on down the strip.
    let mut drove = false;
    while t < 8.0 && !drove {
        t += 1.0 / 30.0;
        drove = m
            .step(&obs(t, pose, &[]))
            .iter()
            .any(|a| matches!(a, Action::Drive { .. }));
    }
    assert!(drove && m.halted().is_none(), "resumed by {t:.2} s");
    assert!(m.path().iter().all(|p| trackable(&cam, *p)));
    assert_eq!(m.status(), "driving to the ball");
}

/// When no route in view exists as the leg starts, the leg is still planned (the lost-tracking
/// rule stops the robot where it vanishes), and a re-plan of that leg may leave the view too.
#[test]
fn a_leg_with_no_route_in_view_is_planned_through_the_blind_ground() {
    let cam = narrow_camera();
    let start = CourtPoint::new(6.0, 0.0);
    let pose = Pose {
        x_m: start.x,
        y_m: start.y,
        heading_rad: std::f64::consts::PI,
    };
    let blocker = [Person::standing(CourtPoint::new(3.5, 0.0))];
    let mut m =
        Mission::new(CourtPoint::new(1.0, 0.0), start, MissionConfig::default()).with_view(&cam);
    assert!(matches!(
        m.step(&obs(0.0, pose, &blocker))[..],
        [Action::Drive { .. }]
    ));
    assert!(
        m.path().iter().any(|p| !trackable(&cam, *p)),
        "round the blocker, out of view"
    );
}
