#![allow(clippy::unwrap_used, clippy::expect_used)]
//! `vrvo suite`: the table row says what `vrvo_sim::safety` measures for the same configuration.

use std::process::Command;

use vrvo_scenario::PlannerKind;
use vrvo_sim::safety::{run_suite_with, summarise, Suite, SuiteConfig};

fn vrvo(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_vrvo"))
        .args(args)
        .output()
        .expect("vrvo runs")
}

#[test]
fn suite_prints_the_arrivals_and_collisions_that_the_suite_measures() {
    for (planner, flag, suite, name) in [
        (PlannerKind::Orca, "orca", Suite::SingleIntegrator, "single"),
        (PlannerKind::Vrvo, "vrvo", Suite::DoubleIntegrator, "double"),
    ] {
        let out = vrvo(&[
            "suite",
            "--suite",
            name,
            "--planner",
            flag,
            "--seeds",
            "3..6",
            "--steps",
            "60",
            "--deadlock",
            "on",
        ]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        let config = SuiteConfig {
            planner,
            deadlock: true,
            steps: 60,
            resolution: None,
            sensing: None,
        };
        assert_eq!(
            config.resolution_in(suite),
            if suite == Suite::SingleIntegrator {
                vrvo_sim::Resolution::YieldAndSwap
            } else {
                vrvo_sim::Resolution::Yield
            }
        );
        let s = summarise(&run_suite_with(suite, &config, 3..6, 1).unwrap());
        let percent = 100.0 * s.arrived as f64 / s.agents as f64;
        // With the defaults, double-integrator V-RVO yields.
        let resolution = if planner == PlannerKind::Orca {
            "–"
        } else {
            "on: yield"
        };
        let row = format!(
            "| {flag} | {name} | {resolution} | 60 | 3..6 | {percent:.1} % ({} / {}) | {} / 3 | {} | {} | {} |",
            s.arrived, s.agents, s.all_arrived, s.collisions, s.at_fault_with_agents,
            s.at_fault_with_moving
        );
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3, "{text}");
        assert!(lines[0].starts_with("| planner | dynamics | deadlock resolution |"));
        assert_eq!(lines[2], row);
        // 60 steps are too few for everyone: the row is not trivially "all arrived".
        assert!(s.arrived < s.agents, "{text}");
    }
}

#[test]
fn suite_rows_follow_the_planner_list_and_the_plot_has_a_line_for_each() {
    let dir = tempfile::Builder::new()
        .prefix("vrvo-suite-plot-")
        .tempdir()
        .unwrap();
    let plot = dir.path().join("arrival.svg");
    let out = vrvo(&[
        "suite",
        "--suite",
        "single",
        "--planner",
        "vrvo,orca,bvc",
        "--seeds",
        "0..2",
        "--steps",
        "30",
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let planners: Vec<&str> = text
        .lines()
        .skip(2)
        .map(|l| l.split('|').nth(1).unwrap().trim())
        .collect();
    assert_eq!(planners, ["vrvo", "orca", "bvc"], "{text}");
    let svg = std::fs::read_to_string(&plot).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let texts: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text())
        .map(str::trim)
        .collect();
    for name in ["vrvo", "orca", "bvc"] {
        assert!(texts.contains(&name), "no legend entry {name}: {texts:?}");
    }
}

#[test]
fn suite_rejects_bad_seeds_and_suites_with_exit_code_2() {
    for (args, message) in [
        (
            vec!["suite", "--suite", "single", "--seeds", "5..5"],
            "the range is empty",
        ),
        (
            vec!["suite", "--suite", "single", "--seeds", "x..5"],
            "`x` is not a seed",
        ),
        (
            vec!["suite", "--suite", "triple"],
            "unknown suite `triple`, expected one of: single, double",
        ),
    ] {
        let out = vrvo(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(message), "{args:?}: {err}");
    }
}
