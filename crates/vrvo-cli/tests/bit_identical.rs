//! Every shipped scenario's trajectory and events, with its own planner and with each planner
//! forced, are byte for byte those of commit 9499bbf. `tests/data/outputs-9499bbf.sha256` holds
//! the SHA-256 of `trajectory.csv` and `events.csv` as that commit's `vrvo run` wrote them
//! (`vrvo run SCENARIO [--planner P] --no-replay --no-plot`). A change that moves any agent by
//! one bit fails here; one that means to change behaviour writes a new file and says why.
//!
//! `trajectory.csv` gained a last column, `heading`, after that commit: it is hashed without it
//! ([`without_heading`]), so the hashes still pin the columns 9499bbf wrote.
//!
//! History: the hashes were those of 41f0f23, the state before the on-board API was refactored
//! (issue 17, which changed no behaviour), until issue 34 changed V-RVO's behaviour on purpose:
//! cones up to half the way to the goal, double integrators tracking the single integrator's
//! velocity, yielding by default and aiming at guidance's waypoints, progress measured along
//! guidance's route. ORCA's runs, and BVC's but on the bottleneck (guided agents that yield), hash
//! as they did at 41f0f23. Issue 30's walls changed one run on purpose: a disc that ends a step
//! on a wall by rounding (beyond it by 1e-16 m) now gets its cell (`vrvo_geometry::Bounds`,
//! within `EPSILON`) instead of holding still for good; `crowd/random-swap-200` with BVC is the
//! only run whose hashes moved (now 200 of 200 home in 444 steps, no collision).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::Command;

use sha2::{Digest, Sha256};

#[test]
fn shipped_scenarios_write_the_same_trajectories_and_events_as_before_the_refactor() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let expected = include_str!("data/outputs-9499bbf.sha256");
    let out = tempfile::tempdir().unwrap();
    let mut runs = 0;
    let mut lines = expected.lines().peekable();
    while let Some(line) = lines.next() {
        let [scenario, planner, _, _] = fields(line);
        let dir = out.path().join(format!("run{runs}"));
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_vrvo"));
        cmd.arg("run")
            .arg(root.join(scenario))
            .arg("--out")
            .arg(&dir);
        cmd.args(["--no-replay", "--no-plot"]);
        if planner != "default" {
            cmd.args(["--planner", planner]);
        }
        let status = cmd.output().unwrap().status;
        assert!(status.success(), "{scenario} {planner}: {status}");
        // This line and the ones after it for the same run.
        let mut checks = vec![line];
        while let Some(next) = lines.peek() {
            let [s, p, _, _] = fields(next);
            if (s, p) != (scenario, planner) {
                break;
            }
            checks.push(next);
            lines.next();
        }
        for check in checks {
            let [_, _, file, hash] = fields(check);
            let mut bytes = std::fs::read(dir.join(file)).unwrap();
            if file == "trajectory.csv" {
                bytes = without_heading(&bytes);
            }
            let got = format!("{:x}", Sha256::digest(&bytes));
            assert_eq!(
                got, hash,
                "{scenario} with planner {planner}: {file} changed"
            );
        }
        runs += 1;
    }
    // Every shipped scenario of paper/, crowd/ and guidance/, four ways each.
    assert_eq!(runs, 4 * 16);
}

/// A `trajectory.csv` without its last column (`heading`): each line cut at its last comma.
fn without_heading(csv: &[u8]) -> Vec<u8> {
    let text = std::str::from_utf8(csv).unwrap();
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let (kept, last) = line.rsplit_once(',').unwrap();
        assert!(last == "heading" || last.parse::<f64>().is_ok(), "{line}");
        out.push_str(kept);
        out.push('\n');
    }
    out.into_bytes()
}

fn fields(line: &str) -> [&str; 4] {
    let v: Vec<&str> = line.split_whitespace().collect();
    v.try_into().expect("scenario planner file sha256")
}
