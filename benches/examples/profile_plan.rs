//! Calls one planner over and over on the planner bench's input (agent 16 of RVO2's circle-25 run
//! at step 25, 20 neighbours), for profiling one call:
//! `cargo run --release -p vrvo-benches --example profile_plan -- [vrvo_si|vrvo_di|bvc] [CALLS]`.
#![allow(clippy::unwrap_used, clippy::expect_used)]
use vrvo_benches::planner_input;
use vrvo_planner::{Bvc, DynamicsKind, PlanReport, Planner, StaticObstacles, VRvo, VRvoConfig};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("vrvo_si", String::as_str);
    let calls: usize = args
        .get(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let vrvo = |dynamics| {
        VRvo::new(VRvoConfig {
            dynamics,
            ..VRvoConfig::default()
        })
        .unwrap()
    };
    let mut planner: Box<dyn Planner> = match name {
        "vrvo_si" => Box::new(vrvo(DynamicsKind::Single)),
        "vrvo_di" => Box::new(vrvo(DynamicsKind::Double)),
        "bvc" => Box::new(Bvc::new(VRvoConfig::default()).unwrap()),
        other => panic!("unknown planner {other}: vrvo_si, vrvo_di or bvc"),
    };
    let (agent, neighbours) = planner_input(25, 16, 20);
    let obstacles = StaticObstacles::new();
    let mut report = PlanReport::default();
    let t = std::time::Instant::now();
    for _ in 0..calls {
        let command = planner.plan_into(&agent, &neighbours, &obstacles, &[], 0.1, &mut report);
        std::hint::black_box(command.unwrap());
    }
    let el = t.elapsed().as_secs_f64();
    println!("{name}: {:.3} µs per call", el * 1e6 / calls as f64);
}
