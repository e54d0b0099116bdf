//! Steps the scaling crowd of N agents (for profiling), timed from its sixth step like the step bench
//! and the report:
//! `cargo run --release -p vrvo-benches --example profile_step -- N STEPS [vrvo|orca] [THREADS] [unmonitored]`
//! (`unmonitored`: with the world's safety monitor off, `vrvo_sim::WorldConfig::monitor`).
#![allow(clippy::unwrap_used, clippy::expect_used)]
use vrvo_scenario::PlannerKind;
use vrvo_sim::crowd_world;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let steps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10);
    let planner: PlannerKind = args
        .get(3)
        .and_then(|s| s.parse().ok())
        .unwrap_or(PlannerKind::Vrvo);
    let threads: usize = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(1);
    let mut w = crowd_world(n, planner, threads).unwrap();
    w.set_monitor(args.get(5).map(String::as_str) != Some("unmonitored"));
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
