//! A differential-drive robot's planning loop, without the simulator: V-RVO commands a unicycle
//! (`Command::Unicycle`, a speed along the heading and an angular speed), the base follows it
//! exactly (`vrvo_dynamics::DifferentialDrive`, an arc per step), and the robot, facing away from
//! its goal, turns round and arrives. It passes a parked robot on the way.
use vrvo_dynamics::{DifferentialDrive, Dynamics, KinematicState};
use vrvo_planner::{AgentState, Body, Command, Cooperation, DVec2, DynamicsKind, Limits, Planner};
use vrvo_planner::{Selection, StaticObstacles, Surroundings, Turning, VRvo, VRvoConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (dt, radius, limits) = (0.1, 0.3, Limits::new(1.0, 2.0)?); // s, m, (m/s, m/s²)
    let turning = Turning::new(2.0, 0.0)?; // at most 2 rad/s, never reversing
    let config = VRvoConfig {
        dynamics: DynamicsKind::DifferentialDrive,
        turning,
        ..VRvoConfig::default()
    };
    let mut planner = VRvo::new(config)?;
    let goal = DVec2::new(-4.0, 0.5);
    // The base: at the origin, at rest, facing +x, away from the goal behind it.
    let mut base = KinematicState {
        heading: 0.0,
        ..KinematicState::new(DVec2::ZERO, DVec2::ZERO)
    };
    // A robot parked on the way, which avoids no one.
    let parked = Body::new(
        DVec2::new(-2.0, 0.3),
        DVec2::ZERO,
        0.3,
        DynamicsKind::Single,
        limits,
        Cooperation::None,
        dt,
    );
    let mut around = Surroundings::new();
    let mut turned_in_place = false;
    for step in 0..300 {
        if base.position.distance(goal) < 0.05 {
            println!(
                "arrived at step {step}: {:?}, heading {:.2} rad",
                base.position, base.heading
            );
            assert!(turned_in_place, "the goal was behind it: it turned first");
            return Ok(());
        }
        let me = AgentState {
            heading: base.heading,
            ..AgentState::new(base.position, base.velocity, radius, limits, goal)
        };
        let itself = Body::of_agent(&me, config.dynamics, planner.cooperation(), dt);
        around.select(&itself, &Selection::default(), &[parked], &[])?;
        let (neighbours, moving) = (around.neighbours(), around.moving());
        let (command, _) = planner.plan(&me, neighbours, StaticObstacles::none(), moving, dt)?;
        if let Command::Unicycle {
            speed,
            angular_speed,
        } = command
        {
            turned_in_place |= speed == 0.0 && angular_speed != 0.0;
        }
        base = DifferentialDrive.step(&base, &command, &limits, dt)?;
        let clearance = base.position.distance(parked.position) - radius - 0.3;
        assert!(clearance > 0.0, "step {step}: it touched the parked robot");
    }
    Err(format!("no arrival within 300 steps: at {:?}", base.position).into())
}
