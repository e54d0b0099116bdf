//! Validates scenario files and prints a one-line summary or the error of each.
//!
//! ```sh
//! cargo run -p vrvo-scenario --example check -- scenarios/paper/circle-25.toml
//! ```

use std::process::ExitCode;

use vrvo_scenario::Scenario;

fn main() -> ExitCode {
    let mut status = ExitCode::SUCCESS;
    for path in std::env::args().skip(1) {
        match Scenario::load(&path) {
            Ok(s) => println!(
                "{path}: ok: `{}`, {} agents, {} obstacles, {} moving obstacles, {} steps of {} s",
                s.name,
                s.agents.len(),
                s.obstacles.len(),
                s.moving_obstacles.len(),
                s.max_steps,
                s.dt
            ),
            Err(e) => {
                println!("{e}");
                status = ExitCode::FAILURE;
            }
        }
    }
    status
}
