//! A robot's build of vrvo-fleet (`default-features = false`): two nodes head-on over the
//! in-memory bus, each planning from what it hears, without the simulator, the scenario files
//! or the launcher. Over a real network a robot runs the same node through
//! `vrvo_fleet::agent::run_agent` (with the `zenoh` feature's `ZenohNet`, or its own
//! `Transport + ControlLink`).
//!
//! `cargo run -p vrvo-fleet --no-default-features --example robot`

use vrvo_fleet::{Faults, KinematicState, MemoryBus, Node, NodeConfig, Plausibility, Roster};
use vrvo_fleet::{RosterEntry, SimulatedBody};
use vrvo_planner::{DVec2, DynamicsKind, Limits, Planner, Selection, StaticObstacles};
use vrvo_planner::{VRvo, VRvoConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let bus = MemoryBus::new();
    let limits = Limits::new(1.0, 2.0)?; // m/s, m/s²
    let starts = [DVec2::new(-2.0, 0.0), DVec2::new(2.0, 0.0)];
    let cooperation = VRvo::new(VRvoConfig::default())?.cooperation();
    let roster = Roster {
        fleet: "robots".into(),
        session: "b0b".into(),
        dt: 0.1,
        agents: starts
            .iter()
            .map(|&s| RosterEntry {
                radius: 0.25,
                limits,
                dynamics: DynamicsKind::Single,
                cooperation,
                watchdog_s: None,
                start: KinematicState::new(s, DVec2::ZERO),
            })
            .collect(),
    };
    let mut robots = Vec::new();
    for (id, &start) in (0u32..).zip(&starts) {
        let config = NodeConfig {
            id,
            radius: 0.25,
            limits,
            dynamics: DynamicsKind::Single,
            goal: -start,
            goal_tolerance: 0.05,
            selection: Selection::default(),
            dt: 0.1,
            stale_after: 0.3,
            watchdog_s: None,
            plausibility: Plausibility::default(),
            yielding: None,
        };
        let planner = Box::new(VRvo::new(VRvoConfig::default())?);
        let at = KinematicState::new(start, DVec2::ZERO);
        let obstacles = StaticObstacles::new();
        let node = Node::new(
            config,
            roster.clone(),
            planner,
            obstacles,
            at,
            Faults::none(),
        )?;
        let body = SimulatedBody {
            dynamics: DynamicsKind::Single,
            limits,
        };
        robots.push((node, bus.endpoint("robots", Faults::none())?, body));
    }
    let mut tick = 0;
    while !robots.iter().all(|(node, _, _)| node.arrived()) {
        if tick == 200 {
            return Err("the robots did not arrive within 200 ticks".into());
        }
        for (node, link, body) in &mut robots {
            node.step(tick, 0, link, body)?;
        }
        bus.advance();
        tick += 1;
    }
    println!(
        "both robots home after {tick} ticks ({:.1} s of fleet time)",
        tick as f64 * 0.1
    );
    Ok(())
}
