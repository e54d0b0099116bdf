//! One robot's planning step, without the simulator: its neighbours come from a sensor list.
use vrvo_planner::{AgentState, Body, Cooperation as C, DVec2, DynamicsKind as D, Limits, Planner};
use vrvo_planner::{Selection, StaticObstacles, Surroundings, VRvo, VRvoConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (dt, v, limits) = (0.1, DVec2::new, Limits::new(1.0, 2.0)?); // s, m, (m/s, m/s²)
    let me = AgentState::new(v(0.0, 0.0), v(0.5, 0.0), 0.3, limits, v(5.0, 0.0));
    let mut planner = VRvo::new(VRvoConfig::default())?;
    // What the sensors report: two robots running V-RVO, and a person, who avoids no one.
    let body = |p, vel, coop| Body::new(p, vel, 0.3, D::Single, limits, coop, dt);
    let sensed = [
        body(v(1.2, 0.1), v(-0.5, 0.0), C::Cell),
        body(v(0.0, 1.0), v(0.0, 0.0), C::Cell),
        body(v(2.0, -1.0), v(0.0, 1.0), C::None),
    ];
    // The planner's inputs: the nearest, and every body that could reach its cell this step.
    let mut around = Surroundings::new();
    let itself = Body::of_agent(&me, D::Single, planner.cooperation(), dt);
    around.select(&itself, &Selection::default(), &sensed, &[])?;
    let (neighbours, moving) = (around.neighbours(), around.moving());
    let none = StaticObstacles::none();
    let (command, report) = planner.plan(&me, neighbours, none, moving, dt)?;
    println!("{command:?} towards {:?}", report.target);
    Ok(())
}
