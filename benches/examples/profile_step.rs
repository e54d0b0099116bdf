//! Steps a crowd of N agents (for profiling): `cargo run --release -p vrvo-benches --example profile_step -- N STEPS [vrvo|orca]`.
#![allow(clippy::unwrap_used, clippy::expect_used)]
use vrvo_scenario::{AgentSpec, PlannerKind};
use vrvo_sim::{crowd, World, WorldConfig};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let steps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10);
    let planner: PlannerKind = args
        .get(3)
        .and_then(|s| s.parse().ok())
        .unwrap_or(PlannerKind::Vrvo);
    let mut w = World::new(WorldConfig::default()).unwrap();
    w.add_agents(
        crowd(n, 1)
            .into_iter()
            .map(|(position, goal)| AgentSpec {
                position,
                goal,
                planner,
                ..AgentSpec::default()
            })
            .collect(),
    )
    .unwrap();
    let t = std::time::Instant::now();
    for _ in 0..steps {
        w.step().unwrap();
    }
    let el = t.elapsed().as_secs_f64();
    let m = w.metrics();
    println!(
        "{n} agents, {steps} steps: {:.2} µs per agent-step (planning {:.2})",
        el * 1e6 / (n * steps) as f64,
        m.us_per_agent_step
    );
}
