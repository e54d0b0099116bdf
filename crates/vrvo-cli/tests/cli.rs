//! The `vrvo` binary end to end: every command and flag, every invalid scenario file, exit codes,
//! and Ctrl-C.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn vrvo(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vrvo"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap()
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exited normally, not by a signal")
}

fn metrics(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn run_writes_every_output_with_the_documented_layout() {
    let dir = common::fresh_dir("run-outputs");
    let o = vrvo(&["run", "scenarios/paper/circle-4.toml", "--out", s(&dir)]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("circle-4 (vrvo, single): 4/4 arrived"),
        "{stdout}"
    );
    assert!(stdout.contains(&format!("outputs in {}", dir.display())));
    assert_eq!(
        common::file_names(&dir),
        [
            "events.csv",
            "metrics.json",
            "plot.svg",
            "replay.html",
            "trajectory.csv"
        ]
    );
    let m = metrics(&dir);
    for key in [
        "scenario",
        "planner",
        "dynamics",
        "agents",
        "steps",
        "sim_time_s",
        "all_arrived",
        "arrived",
        "makespan_s",
        "collisions",
        "colliding_pairs",
        "at_fault_collisions",
        "obstacle_collisions",
        "min_clearance_m",
        "deadlocks_detected",
        "swaps_completed",
        "fallbacks",
        "mean_path_length_m",
        "us_per_agent_step",
    ] {
        assert!(m.get(key).is_some(), "metrics.json lacks {key}");
    }
    assert_eq!(m["agents"], 4);
    assert_eq!(m["collisions"], 0);
    assert_eq!(m["interrupted"], false);
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    assert!(
        csv.starts_with("step,time,agent,x,y,vx,vy\n0,0.0000,0,2,0,0,0\n"),
        "{}",
        &csv[..80]
    );
    let steps = m["steps"].as_u64().unwrap() as usize;
    assert_eq!(csv.lines().count(), 1 + 4 * (steps + 1));
}

#[test]
fn default_output_directory_is_named_after_scenario_planner_and_dynamics() {
    let o = vrvo(&[
        "run",
        "scenarios/paper/three-agents.toml",
        "--planner",
        "orca",
        "--dynamics",
        "double",
        "--max-steps",
        "3",
        "--quiet",
    ]);
    assert_eq!(code(&o), 0);
    assert!(o.stdout.is_empty(), "--quiet prints nothing");
    let dir = root().join("runs/three-agents-orca-double");
    let m = metrics(&dir);
    assert_eq!(
        (
            m["planner"].as_str(),
            m["dynamics"].as_str(),
            m["steps"].as_u64()
        ),
        (Some("orca"), Some("double"), Some(3))
    );
}

#[test]
fn flags_override_the_file() {
    let dir = common::fresh_dir("flags");
    let out = |name: &str| dir.join(name);
    let run = |name: &str, extra: &[&str]| {
        let target = out(name);
        let mut args = vec![
            "run",
            "scenarios/paper/formation-16.toml",
            "--quiet",
            "--out",
            s(&target),
        ];
        args.extend_from_slice(extra);
        let o = vrvo(&args);
        assert_eq!(
            code(&o),
            0,
            "{extra:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        metrics(&target)
    };
    assert_eq!(
        run("bvc", &["--planner", "bvc", "--max-steps", "7"])["planner"],
        "bvc"
    );
    assert_eq!(run("steps", &["--max-steps", "7"])["steps"], 7);
    assert_eq!(
        run("double", &["--dynamics", "double", "--max-steps", "7"])["dynamics"],
        "double"
    );
    // Deadlock resolution off and on are both accepted (the formation file turns it on).
    run("off", &["--deadlock", "off", "--max-steps", "7"]);
    run("on", &["--deadlock", "on", "--max-steps", "7"]);
    // Threads change nothing but the speed.
    run("t1", &["--threads", "1", "--max-steps", "40"]);
    run("t2", &["--threads", "2", "--max-steps", "40"]);
    let t1 = std::fs::read_to_string(out("t1").join("trajectory.csv")).unwrap();
    let t2 = std::fs::read_to_string(out("t2").join("trajectory.csv")).unwrap();
    assert_eq!(t1, t2);
    assert_eq!(
        run("t2", &["--threads", "2", "--max-steps", "40"])["threads"],
        2
    );
}

#[test]
fn seed_changes_the_random_generators() {
    let dir = common::fresh_dir("seed");
    let start = |seed: &str| {
        let target = dir.join(seed);
        let o = vrvo(&[
            "run",
            "scenarios/crowd/random-swap-200.toml",
            "--seed",
            seed,
            "--max-steps",
            "1",
            "--quiet",
            "--out",
            s(&target),
        ]);
        assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(target.join("trajectory.csv"))
            .unwrap()
            .lines()
            .nth(1)
            .unwrap()
            .to_owned()
    };
    assert_ne!(start("1"), start("2"));
    assert_eq!(start("3"), start("3"));
}

#[test]
fn compare_runs_each_planner_and_writes_the_table() {
    let dir = common::fresh_dir("compare");
    let o = vrvo(&[
        "compare",
        "scenarios/paper/head-on-4-pairs.toml",
        "--planners",
        "vrvo,orca,bvc",
        "--max-steps",
        "300",
        "--quiet",
        "--out",
        s(&dir),
    ]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8_lossy(&o.stdout);
    for p in ["| vrvo | single |", "| orca | single |", "| bvc | single |"] {
        assert!(table.contains(p), "{table}");
    }
    assert_eq!(
        std::fs::read_to_string(dir.join("compare.md")).unwrap(),
        table
            .lines()
            .take(5)
            .map(|l| format!("{l}\n"))
            .collect::<String>()
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("compare.json")).unwrap()).unwrap();
    assert_eq!(json["vrvo-single"]["planner"], "vrvo");
    assert!(dir.join("orca-single/metrics.json").exists());
}

#[test]
fn check_accepts_every_shipped_scenario() {
    let mut files: Vec<String> = Vec::new();
    for d in ["scenarios/paper", "scenarios/crowd"] {
        for e in std::fs::read_dir(root().join(d)).unwrap() {
            files.push(format!("{d}/{}", e.unwrap().file_name().to_string_lossy()));
        }
    }
    let mut args = vec!["check"];
    args.extend(files.iter().map(String::as_str));
    let o = vrvo(&args);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .filter(|l| l.contains(": ok ("))
            .count(),
        files.len()
    );
}

#[test]
fn every_invalid_scenario_exits_2_with_its_exact_message_for_check_and_run() {
    let dir = root().join("scenarios/invalid");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        let rel = format!("scenarios/invalid/{name}");
        let text = std::fs::read_to_string(dir.join(&name)).unwrap();
        let expected = text
            .lines()
            .next()
            .unwrap()
            .strip_prefix("# expect: ")
            .unwrap();
        for cmd in ["check", "run"] {
            let o = vrvo(&[cmd, &rel, "--quiet"][..if cmd == "check" { 2 } else { 3 }]);
            assert_eq!(code(&o), 2, "{cmd} {rel}");
            assert_eq!(
                String::from_utf8_lossy(&o.stderr).trim_end(),
                expected,
                "{cmd} {rel}"
            );
        }
        n += 1;
    }
    assert!(n >= 30, "only {n} invalid files");
}

#[test]
fn usage_errors_exit_2_and_other_errors_exit_1() {
    for args in [
        &["run"][..],
        &["run", "scenarios/paper/circle-4.toml", "--planner", "rvo3"],
        &["run", "scenarios/paper/circle-4.toml", "--threads", "0"],
        &["run", "scenarios/paper/circle-4.toml", "--max-steps", "0"],
        &["frobnicate"],
        &["check"],
        &["run", "does/not/exist.toml"],
    ] {
        let o = vrvo(args);
        assert_eq!(
            code(&o),
            2,
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(!o.stderr.is_empty());
    }
    // An output directory that cannot be created is not the input's fault.
    let blocker = common::fresh_dir("blocked").join("file");
    std::fs::write(&blocker, "").unwrap();
    let o = vrvo(&[
        "run",
        "scenarios/paper/circle-4.toml",
        "--quiet",
        "--out",
        s(&blocker.join("sub")),
    ]);
    assert_eq!(code(&o), 1, "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).starts_with("vrvo: cannot create"));
}

#[test]
fn ctrl_c_stops_the_run_writes_what_it_has_and_exits_130() {
    let dir = common::fresh_dir("sigint");
    let mut child = Command::new(env!("CARGO_BIN_EXE_vrvo"))
        .args([
            "run",
            "scenarios/crowd/random-swap-200.toml",
            "--quiet",
            // Double integrators: single ones all arrive within a second or two of wall time.
            "--dynamics",
            "double",
            "--max-steps",
            "100000",
            "--out",
            s(&dir),
        ])
        .current_dir(root())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    let m = metrics(&dir);
    assert_eq!(m["interrupted"], true);
    let steps = m["steps"].as_u64().unwrap();
    assert!(steps > 0 && steps < 100_000);
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    assert_eq!(
        csv.lines().count() as u64,
        1 + 200 * (steps + 1),
        "the trajectory has every step run"
    );
}
