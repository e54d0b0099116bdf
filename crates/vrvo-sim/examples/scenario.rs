//! Runs a scenario file and prints its metrics (a development aid; the `vrvo` CLI is the tool).
//!
//! `cargo run --release -p vrvo-sim --example scenario -- FILE [vrvo|orca|bvc] [single|double] [threads]`

use vrvo_scenario::Scenario;
use vrvo_sim::World;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let mut s = Scenario::load(args.get(1).ok_or("need a scenario file")?)?;
    if let Some(p) = args.get(2) {
        s.set_planner(p.parse()?);
    }
    if let Some(d) = args.get(3) {
        s.set_dynamics(d.parse()?);
    }
    let threads = args.get(4).and_then(|t| t.parse().ok()).unwrap_or(1);
    let mut w = World::from_scenario(&s, threads)?;
    let m = w.run(s.max_steps)?;
    println!("{}", serde_json::to_string_pretty(&m)?);
    Ok(())
}
