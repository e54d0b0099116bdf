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

/// The README's first command: its summary reads a touching pair as touching (within the monitor's
/// tolerance), not as a collision, and names the kinds of its fallbacks.
#[test]
fn run_summary_of_the_readme_circle_says_touching_and_names_the_fallbacks() {
    let dir = common::fresh_dir("run-summary");
    let o = vrvo(&[
        "run",
        "scenarios/paper/circle-25.toml",
        "--out",
        s(&dir),
        "--no-replay",
        "--no-plot",
    ]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let m = metrics(&dir);
    // The run's least clearance is a rounding-level overlap, within the tolerance.
    let c = m["min_clearance_m"].as_f64().unwrap();
    assert!(c.abs() <= vrvo_sim::COLLISION_TOLERANCE, "{c}");
    assert_eq!(m["collisions"], 0);
    assert!(
        stdout.contains(
            "0 collisions (0 at fault, 0 with obstacles), min clearance 0.0000 m (touching, within the monitor's 1e-9 m tolerance), "
        ),
        "{stdout}"
    );
    assert!(!stdout.contains("-0.0000"), "{stdout}");
    let kinds: Vec<String> = m["fallbacks_by_kind"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, n)| format!("{k} {n}"))
        .collect();
    assert!(!kinds.is_empty());
    assert!(
        stdout.contains(&format!(
            "{} fallback agent-steps ({}: the planner's safe substitute where its main rule has no answer)",
            m["fallbacks"],
            kinds.join(", ")
        )),
        "{stdout}"
    );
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
        csv.starts_with(
            "step,time,agent,x,y,vx,vy,heading\n0,0.0000,0,2,0,0,0,3.141592653589793\n"
        ),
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
        &[
            "run",
            "scenarios/paper/circle-4.toml",
            "--position-error=-0.1",
        ],
        &["suite", "--suite", "single", "--velocity-error", "inf"],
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
    let blocked = common::fresh_dir("blocked");
    let blocker = blocked.join("file");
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
#[cfg(not(feature = "parquet"))]
fn format_parquet_without_the_feature_is_a_usage_error_saying_how_to_build_with_it() {
    let dir = common::fresh_dir("parquet-missing");
    let o = vrvo(&[
        "run",
        "scenarios/paper/circle-4.toml",
        "--format",
        "parquet",
        "--out",
        s(&dir),
    ]);
    assert_eq!(code(&o), 2, "{}", String::from_utf8_lossy(&o.stderr));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("cargo feature `parquet`") && stderr.contains("--features parquet"),
        "{stderr}"
    );
    assert!(common::file_names(&dir).is_empty(), "nothing is written");
}

#[test]
fn unknown_format_is_a_usage_error_naming_the_formats() {
    let o = vrvo(&["run", "scenarios/paper/circle-4.toml", "--format", "xml"]);
    assert_eq!(code(&o), 2);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("unknown trajectory format `xml`: expected csv or parquet"),
        "{stderr}"
    );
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
    // Interrupted once steps have run, however long the start takes: the streamed trajectory has
    // reached its file, past the header and the first frame (200 rows of at most about 110 bytes;
    // it is buffered in 64 KiB).
    assert!(
        common::eventually(common::WATCHDOG, || common::streaming(
            &dir,
            "trajectory.csv",
            32 << 10
        )),
        "no step written"
    );
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status = common::wait_or_kill(&mut child, common::WATCHDOG, "vrvo run after Ctrl-C");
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
    // Each streamed file was renamed into place: no temporary file is left.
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
    let replay = std::fs::read_to_string(dir.join("replay.html")).unwrap();
    assert!(replay.trim_end().ends_with("</html>"));
}

/// The steps of a trajectory CSV's rows, each once, in order, and the rows by step.
fn csv_steps(csv: &str) -> (Vec<u64>, std::collections::BTreeMap<u64, Vec<&str>>) {
    let mut rows: std::collections::BTreeMap<u64, Vec<&str>> = Default::default();
    let mut steps = Vec::new();
    for line in csv.lines().skip(1) {
        let step: u64 = line.split(',').next().unwrap().parse().unwrap();
        if steps.last() != Some(&step) {
            steps.push(step);
        }
        rows.entry(step).or_default().push(line);
    }
    (steps, rows)
}

#[test]
fn record_every_writes_every_nth_step_and_the_last_with_the_full_rows() {
    let full = common::fresh_dir("record-every-full");
    let thin = common::fresh_dir("record-every-7");
    let scenario = "scenarios/paper/circle-4.toml";
    let o = vrvo(&["run", scenario, "--quiet", "--out", s(&full)]);
    assert_eq!(code(&o), 0);
    let o = vrvo(&[
        "run",
        scenario,
        "--quiet",
        "--record-every",
        "7",
        "--out",
        s(&thin),
    ]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let last = metrics(&full)["steps"].as_u64().unwrap();
    assert_ne!(last % 7, 0, "the test needs a last step off the stride");
    let full_csv = std::fs::read_to_string(full.join("trajectory.csv")).unwrap();
    let thin_csv = std::fs::read_to_string(thin.join("trajectory.csv")).unwrap();
    let (_, full_rows) = csv_steps(&full_csv);
    let (steps, thin_rows) = csv_steps(&thin_csv);
    let mut expected: Vec<u64> = (0..=last).step_by(7).collect();
    expected.push(last);
    assert_eq!(steps, expected);
    for (step, rows) in &thin_rows {
        assert_eq!(rows, &full_rows[step], "step {step}");
    }
    assert_eq!(
        thin_csv.lines().next(),
        Some("step,time,agent,x,y,vx,vy,heading")
    );
    // The other outputs are the same as without the flag.
    for file in ["events.csv", "plot.svg", "replay.html"] {
        assert_eq!(
            std::fs::read(full.join(file)).unwrap(),
            std::fs::read(thin.join(file)).unwrap(),
            "{file}"
        );
    }
    let o = vrvo(&["run", scenario, "--record-every", "0"]);
    assert_eq!(code(&o), 2, "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn no_replay_and_no_plot_skip_those_files_and_remove_older_ones() {
    let dir = common::fresh_dir("no-replay-no-plot");
    let scenario = "scenarios/paper/circle-4.toml";
    let o = vrvo(&["run", scenario, "--quiet", "--out", s(&dir)]);
    assert_eq!(code(&o), 0);
    let o = vrvo(&["run", scenario, "--quiet", "--no-replay", "--out", s(&dir)]);
    assert_eq!(code(&o), 0);
    assert_eq!(
        common::file_names(&dir),
        ["events.csv", "metrics.json", "plot.svg", "trajectory.csv"]
    );
    let o = vrvo(&["run", scenario, "--quiet", "--no-plot", "--out", s(&dir)]);
    assert_eq!(code(&o), 0);
    assert_eq!(
        common::file_names(&dir),
        [
            "events.csv",
            "metrics.json",
            "replay.html",
            "trajectory.csv"
        ]
    );
    let o = vrvo(&[
        "run",
        scenario,
        "--quiet",
        "--no-plot",
        "--no-replay",
        "--out",
        s(&dir),
    ]);
    assert_eq!(code(&o), 0);
    assert_eq!(
        common::file_names(&dir),
        ["events.csv", "metrics.json", "trajectory.csv"]
    );
}

#[test]
fn long_orca_run_keeps_the_replay_and_the_plot_under_their_caps_and_says_it_thinned() {
    // ORCA deadlocks on this circle, so the run goes to its step limit: 40,000 steps of 10 agents
    // would make a replay of about 25 MB with every frame.
    let dir = common::fresh_dir("long-orca");
    let o = vrvo(&[
        "run",
        "scenarios/paper/circle-10.toml",
        "--planner",
        "orca",
        "--max-steps",
        "40000",
        "--record-every",
        "1000",
        "--quiet",
        "--out",
        s(&dir),
    ]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(metrics(&dir)["steps"], 40_000);
    let replay = std::fs::read_to_string(dir.join("replay.html")).unwrap();
    let plot = std::fs::read_to_string(dir.join("plot.svg")).unwrap();
    assert!(
        replay.len() <= vrvo_cli::REPLAY_MAX_BYTES,
        "replay {} bytes",
        replay.len()
    );
    assert!(
        replay.len() > vrvo_cli::REPLAY_MAX_BYTES / 4,
        "thinned no more than needed: {} bytes",
        replay.len()
    );
    assert!(
        plot.len() <= vrvo_cli::PLOT_MAX_BYTES,
        "plot {} bytes",
        plot.len()
    );
    // The frames kept are evenly spaced, with the first and the last step.
    let start = replay.find(r#"id="recording">"#).unwrap() + r#"id="recording">"#.len();
    let end = start + replay[start..].find("</script>").unwrap();
    let data: serde_json::Value = serde_json::from_str(&replay[start..end]).unwrap();
    let steps: Vec<u64> = data["recording"]["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["step"].as_u64().unwrap())
        .collect();
    let every = steps[1];
    assert!(every >= 2, "{every}");
    assert_eq!(steps.first(), Some(&0));
    assert_eq!(steps.last(), Some(&40_000));
    for pair in steps[..steps.len() - 1].windows(2) {
        assert_eq!(pair[1] - pair[0], every);
    }
    let note = format!("every {} step shown", common::ordinal(every));
    assert!(replay.contains(&format!("<span id=\"thinned\">{note}</span>")));
    assert!(plot.contains(&note), "the plot's title says it too");
}

/// The rows of the events table in the crate README: kind, other, detail.
fn documented_event_kinds() -> Vec<[String; 3]> {
    let readme = include_str!("../README.md");
    let table = readme
        .split("**Events CSV.**")
        .nth(1)
        .expect("the README documents the events CSV");
    table
        .lines()
        .filter(|l| l.starts_with("| `"))
        .map(|l| {
            let cells: Vec<String> = l
                .trim_matches('|')
                .split(" | ")
                .map(|c| c.trim().to_owned())
                .collect();
            [cells[0].clone(), cells[1].clone(), cells[2].clone()]
        })
        .collect()
}

#[test]
fn events_csv_of_real_runs_has_the_documented_kinds_and_columns() {
    let documented = documented_event_kinds();
    let kinds: Vec<&str> = documented.iter().map(|r| r[0].trim_matches('`')).collect();
    assert_eq!(kinds, ["mode", "fallback", "collision"]);
    let mut seen = std::collections::BTreeSet::new();
    // Between them: mode changes (formation), fallbacks and collisions (moving obstacle).
    for scenario in [
        "scenarios/paper/formation-16.toml",
        "scenarios/crowd/moving-obstacle.toml",
    ] {
        let dir = common::fresh_dir(&format!(
            "events-{}",
            Path::new(scenario).file_stem().unwrap().to_string_lossy()
        ));
        let o = vrvo(&["run", scenario, "--quiet", "--out", s(&dir)]);
        assert_eq!(code(&o), 0);
        let csv = std::fs::read_to_string(dir.join("events.csv")).unwrap();
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some("step,time,kind,agent,other,detail"));
        for line in lines {
            let f: Vec<&str> = line.split(',').collect();
            assert_eq!(f.len(), 6, "{line}");
            f[0].parse::<u64>().unwrap();
            assert_eq!(
                f[1].split_once('.').map(|(_, d)| d.len()),
                Some(4),
                "{line}"
            );
            f[3].parse::<usize>().unwrap();
            let (other, detail) = (f[4], f[5]);
            match f[2] {
                "mode" => {
                    assert!(other.is_empty() || other.parse::<usize>().is_ok(), "{line}");
                    let (from, to) = detail.split_once("->").unwrap();
                    for m in [from, to] {
                        assert!(["default", "hold", "deadlock"].contains(&m), "{line}");
                    }
                }
                "fallback" => {
                    assert!(other.is_empty(), "{line}");
                    assert!(
                        [
                            "all_blocked",
                            "degenerate_cell",
                            "no_cell",
                            "no_safe_plan",
                            "orca_infeasible"
                        ]
                        .contains(&detail),
                        "{line}"
                    );
                }
                "collision" => {
                    let index = other
                        .strip_prefix("static:")
                        .or_else(|| other.strip_prefix("moving:"))
                        .unwrap_or(other);
                    index.parse::<usize>().unwrap();
                    let (clearance, at_fault) = detail.split_once(';').unwrap();
                    clearance
                        .strip_prefix("clearance=")
                        .unwrap()
                        .parse::<f64>()
                        .unwrap();
                    assert!(
                        ["at_fault=true", "at_fault=false"].contains(&at_fault),
                        "{line}"
                    );
                }
                other => panic!("undocumented kind {other}: {line}"),
            }
            seen.insert(f[2].to_owned());
        }
    }
    assert_eq!(seen.len(), 3, "every kind was checked: {seen:?}");
}

#[test]
fn trajectory_example_in_the_readme_has_the_layout_of_a_real_run() {
    let readme = include_str!("../README.md");
    let example = readme
        .split("```text\n")
        .nth(1)
        .and_then(|rest| rest.split("```").next())
        .expect("the README shows a trajectory CSV");
    let dir = common::fresh_dir("readme-trajectory");
    let o = vrvo(&[
        "run",
        "scenarios/paper/circle-4.toml",
        "--quiet",
        "--out",
        s(&dir),
    ]);
    assert_eq!(code(&o), 0);
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    assert_eq!(example.lines().next(), csv.lines().next(), "the header");
    // Every row of both reads as step, time with 4 decimals, agent id and five numbers.
    for line in example.lines().skip(1).chain(csv.lines().skip(1).take(50)) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), 8, "{line}");
        f[0].parse::<u64>().unwrap();
        assert_eq!(
            f[1].split_once('.').map(|(_, d)| d.len()),
            Some(4),
            "{line}"
        );
        f[2].parse::<usize>().unwrap();
        for x in &f[3..] {
            assert!(!x.ends_with(".0"), "{line}");
            x.parse::<f64>().unwrap();
        }
    }
}

/// Writes a scenario of `agents` agents with random starts and goals in a square of 2 m² per
/// agent, for `steps` steps, into `dir`.
fn crowd_file(dir: &Path, agents: usize, steps: u64) -> PathBuf {
    let half = ((agents as f64 * 2.0).sqrt() / 2.0).round();
    let path = dir.join(format!("crowd-{agents}-{steps}.toml"));
    std::fs::write(
        &path,
        format!(
            "name = \"crowd-{agents}\"\ndt = 0.1\nmax_steps = {steps}\nseed = 7\n\n\
             [bounds]\nmin = [-{half}, -{half}]\nmax = [{half}, {half}]\n\n\
             [defaults]\nradius = 0.25\nmax_speed = 2.0\nmax_accel = 1.0\n\n\
             [[generators]]\nkind = \"random\"\ncount = {agents}\n\
             min = [-{half}, -{half}]\nmax = [{half}, {half}]\nmin_spacing = 0.8\n"
        ),
    )
    .unwrap();
    path
}

/// Runs `vrvo run` with `args` and returns the peak memory (bytes) it printed.
fn peak_memory_of_run(args: &[&str]) -> f64 {
    let o = vrvo(args);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let line = stdout
        .lines()
        .find_map(|l| l.strip_prefix("peak memory "))
        .unwrap_or_else(|| panic!("no peak memory line in {stdout}"));
    line.strip_suffix(" MB").unwrap().parse::<f64>().unwrap() * 1e6
}

#[test]
fn peak_memory_does_not_grow_with_the_step_count() {
    // 500 agents: 100 steps fill about a fifth of the replay's frame budget, 2,000 steps would
    // fill it four times over without the keeper.
    let dir = common::fresh_dir("memory-steps");
    let peaks: Vec<f64> = [100, 2_000]
        .into_iter()
        .map(|steps| {
            let file = crowd_file(&dir, 500, steps);
            let out = dir.join(format!("out-{steps}"));
            peak_memory_of_run(&["run", s(&file), "--planner", "orca", "--out", s(&out)])
        })
        .collect();
    assert!(
        peaks[1] <= 1.1 * peaks[0].max(40e6),
        "peak {:.1} MB after 2,000 steps, {:.1} MB after 100",
        peaks[1] / 1e6,
        peaks[0] / 1e6
    );
}

#[test]
#[ignore = "6 to 8 minutes on 2 threads: cargo test -p vrvo-cli --test cli -- --ignored"]
fn hundred_thousand_agents_for_200_steps_run_in_bounded_memory() {
    let dir = common::fresh_dir("memory-100k");
    let file = crowd_file(&dir, 100_000, 200);
    let out = dir.join("out");
    let peak = peak_memory_of_run(&[
        "run",
        s(&file),
        "--threads",
        "2",
        // Planning and stepping only, as measured in docs/performance.md.
        "--deadlock",
        "off",
        "--record-every",
        "50",
        "--out",
        s(&out),
    ]);
    // The world takes about 12.5 kB per agent and the outputs a few tens of MB whatever the
    // length (docs/performance.md, "Outputs and memory": 1,283 MB for this run): 16 kB per agent
    // leaves room for the allocator, and fails if the outputs grow with the run.
    const PEAK_BYTES_PER_AGENT: f64 = 16_000.0;
    assert!(
        peak <= 100_000.0 * PEAK_BYTES_PER_AGENT,
        "peak {:.0} MB",
        peak / 1e6
    );
    let replay = std::fs::metadata(out.join("replay.html")).unwrap().len() as usize;
    let plot = std::fs::metadata(out.join("plot.svg")).unwrap().len() as usize;
    assert!(
        replay <= vrvo_cli::REPLAY_MAX_BYTES,
        "replay {replay} bytes"
    );
    assert!(plot <= vrvo_cli::PLOT_MAX_BYTES, "plot {plot} bytes");
}
