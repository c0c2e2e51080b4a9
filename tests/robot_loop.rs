//! Closed loop without a camera: plan, then drive the simulated brick over the EV3 protocol
//! (dead-man timed drive commands at 30 Hz), the motor model moving the robot; grab the ball,
//! bring it back; STOP and a cut link stop the motors.

use ballboy::court::CourtPoint;
use ballboy::planning::{check_path, plan, GaConfig, Problem};
use ballboy::robot::brick::{Brick, SimLink};
use ballboy::robot::drive::{DiffDrive, FollowerConfig, PathFollower};
use ballboy::world::Pose;

const DT: f64 = 1.0 / 30.0;

/// Drive `path` from `robot`'s pose through the brick; returns the trail.
fn drive(
    brick: &mut Brick<SimLink>,
    robot: &mut DiffDrive,
    path: Vec<CourtPoint>,
) -> Vec<CourtPoint> {
    let mut f = PathFollower::new(path, FollowerConfig::default());
    let mut trail = vec![robot.pose.point()];
    for _ in 0..(120.0 / DT) as usize {
        let cmd = f.step(&robot.pose, DT);
        if cmd.done {
            brick.stop(true).unwrap();
            break;
        }
        // Time-limited: three control periods, refreshed every cycle.
        brick.drive_for(cmd.left, cmd.right, 100).unwrap();
        let sim = &mut brick.get_mut().brick;
        let power = [sim.output_power(1), sim.output_power(2)];
        robot.step(power, DT, [0.0; 2]);
        sim.advance(DT * 1000.0);
        trail.push(robot.pose.point());
    }
    trail
}

/// The paper's scene: to the ball within 10 cm, gripper closed, back to the start; the keep-out is
/// never entered.
#[test]
fn retrieve_and_return_over_the_protocol() {
    let p = Problem::paper_example();
    let out = plan(&p, &GaConfig::default()).unwrap();
    let mut brick = Brick::new(SimLink::default());
    brick.beep().unwrap();
    let (s, n) = (out.path_m[0], out.path_m[1]);
    let mut robot = DiffDrive::ev3(Pose {
        x_m: s.x,
        y_m: s.y,
        heading_rad: (n.y - s.y).atan2(n.x - s.x),
    });
    let trail = drive(&mut brick, &mut robot, out.path_m.clone());
    assert!(
        robot.pose.point().distance(p.goal) < 0.10,
        "pickup error {:.3} m",
        robot.pose.point().distance(p.goal)
    );
    brick.gripper(true, 40, 400).unwrap();
    assert_eq!(brick.get_mut().brick.output_power(0), 40, "gripper closing");
    // Back to the parking spot around the player (the ball lies outside the disc here).
    let back = Problem {
        start: p.goal,
        goal: p.start,
        ..p.clone()
    };
    let ret = plan(
        &back,
        &GaConfig {
            seed: 2,
            ..GaConfig::default()
        },
    )
    .unwrap();
    let trail2 = drive(&mut brick, &mut robot, ret.path_m.clone());
    assert!(
        robot.pose.point().distance(p.start) < 0.10,
        "returned within 10 cm"
    );
    for t in [&trail, &trail2] {
        let s = check_path(t, &p.discs());
        assert!(
            s.min_clearance_m > 1.9,
            "closest approach {:.2} m",
            s.min_clearance_m
        );
    }
    assert!(brick.battery().unwrap().percent > 0, "link supervised");
}

/// When the program stops refreshing (it died), the dead-man timeout stops the wheels within
/// 100 ms; STOP stops them at once; a cut link is reported as an error.
#[test]
fn stops_on_faults() {
    let mut brick = Brick::new(SimLink::default());
    brick.drive_for(60, 60, 100).unwrap();
    brick.get_mut().brick.advance(99.0);
    assert_eq!(brick.get_mut().brick.output_power(1), 60);
    brick.get_mut().brick.advance(2.0);
    assert_eq!(
        brick.get_mut().brick.output_power(1),
        0,
        "stopped by the timeout"
    );
    brick.drive(60, 60).unwrap();
    brick.stop(false).unwrap();
    assert_eq!(brick.get_mut().brick.output_power(2), 0, "STOP stops");
    brick.get_mut().cut = true;
    assert!(brick.drive(10, 10).is_err(), "cut link reported");
}
