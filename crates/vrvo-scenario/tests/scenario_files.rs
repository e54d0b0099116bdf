#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The shipped scenario files: every valid one loads, and every invalid one fails with exactly the
//! message in its `# expect:` line.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use vrvo_scenario::{AgentSpec, DVec2, Motion, PlannerKind, Scenario};

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The `.toml` files of `scenarios/<dir>`, as repo-relative paths, sorted.
fn files(dir: &str) -> Vec<String> {
    let mut out: Vec<String> = std::fs::read_dir(repo_root().join("scenarios").join(dir))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".toml"))
        .map(|n| format!("scenarios/{dir}/{n}"))
        .collect();
    out.sort();
    out
}

fn load(rel: &str) -> Scenario {
    let text = std::fs::read_to_string(repo_root().join(rel)).unwrap();
    Scenario::from_toml_str(&text, rel).unwrap_or_else(|e| panic!("{rel} does not load: {e}"))
}

#[test]
fn every_invalid_file_fails_with_its_expected_message() {
    let files = files("invalid");
    assert!(files.len() >= 30, "only {} invalid files", files.len());
    let mut messages = BTreeSet::new();
    for rel in &files {
        let text = std::fs::read_to_string(repo_root().join(rel)).unwrap();
        let expected = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .unwrap_or_else(|| panic!("{rel} has no `# expect: ` first line"));
        let err = Scenario::from_toml_str(&text, rel)
            .err()
            .unwrap_or_else(|| panic!("{rel} loaded, but it should fail with: {expected}"));
        assert_eq!(err.to_string(), expected, "{rel}");
        assert!(!expected.contains('\n'));
        // One problem per file: no two files give the same message.
        let message = expected.split_once(": ").map_or(expected, |(_, m)| m);
        assert!(
            messages.insert(message.to_owned()),
            "{rel} repeats a message"
        );
    }
}

#[test]
fn every_paper_and_crowd_file_loads() {
    let files: Vec<String> = files("paper").into_iter().chain(files("crowd")).collect();
    assert_eq!(files.len(), 13, "{files:?}");
    for rel in &files {
        let text = std::fs::read_to_string(repo_root().join(rel)).unwrap();
        assert!(text.starts_with("# "), "{rel} must start with a comment");
        let s = load(rel);
        assert!(!s.agents.is_empty(), "{rel}");
        // `load` with a path gives the same scenario as the string loader.
        assert_eq!(Scenario::load(repo_root().join(rel)).unwrap(), s, "{rel}");
    }
}

#[test]
fn circle_files_have_the_rvo2_parameters() {
    for (n, r) in [(4, 2.0), (10, 3.0), (25, 5.0), (70, 8.0)] {
        let s = load(&format!("scenarios/paper/circle-{n}.toml"));
        assert_eq!(s.agents.len(), n);
        assert_eq!((s.dt, s.max_steps, s.goal_tolerance), (0.1, 2000, 0.05));
        for (i, a) in s.agents.iter().enumerate() {
            let angle = std::f64::consts::TAU * i as f64 / n as f64;
            let expected = r * DVec2::new(angle.cos(), angle.sin());
            assert!(
                a.position.distance(expected) < 1e-12,
                "circle-{n} agent {i}"
            );
            assert_eq!(
                a.goal, -a.position,
                "circle-{n} agent {i}: goal is the antipode"
            );
            assert_eq!(
                (a.radius, a.max_speed, a.neighbor_dist, a.max_neighbors),
                (0.25, 2.0, 5.0, 20)
            );
            assert_eq!((a.time_horizon, a.time_horizon_obst), (2.0, 2.0));
        }
    }
}

#[test]
fn circle_25_has_25_agents_with_antipodal_goals() {
    let s = load("scenarios/paper/circle-25.toml");
    assert_eq!(s.agents.len(), 25);
    for a in &s.agents {
        assert!((a.position.length() - 5.0).abs() < 1e-12);
        assert!((a.position + a.goal).length() < 1e-12);
    }
}

#[test]
fn formation_16_goes_from_a_circle_to_a_4_by_4_grid_with_1_25_m_spacing() {
    let s = load("scenarios/paper/formation-16.toml");
    assert_eq!(s.agents.len(), 16);
    assert!(s.agents.iter().all(|a| a.deadlock));
    let coords = [-1.875, -0.625, 0.625, 1.875];
    for (k, a) in s.agents.iter().enumerate() {
        let angle = std::f64::consts::TAU * k as f64 / 16.0;
        assert!(a.position.distance(5.0 * DVec2::from_angle(angle)) < 1e-12);
        // The documented mapping: goal k is cell k of the grid, row-major from the lower left.
        assert_eq!(
            a.goal,
            DVec2::new(coords[k % 4], coords[k / 4]),
            "agent {k}"
        );
    }
    // The goals are the grid: 16 distinct points, neighbours 1.25 m apart, centred at the origin.
    let centroid = s.agents.iter().map(|a| a.goal).sum::<DVec2>() / 16.0;
    assert!(centroid.length() < 1e-12);
    for a in &s.agents {
        let nearest = s
            .agents
            .iter()
            .filter(|b| b.goal != a.goal)
            .map(|b| a.goal.distance(b.goal))
            .fold(f64::INFINITY, f64::min);
        assert_eq!(nearest, 1.25);
    }
}

#[test]
fn three_agents_and_head_on_pairs_have_the_documented_layout() {
    let s = load("scenarios/paper/three-agents.toml");
    let ends: Vec<(DVec2, DVec2)> = s.agents.iter().map(|a| (a.position, a.goal)).collect();
    assert_eq!(
        ends,
        [
            (DVec2::new(4.0, 0.3), DVec2::new(-4.0, 0.3)),
            (DVec2::new(4.0, -0.3), DVec2::new(-4.0, -0.3)),
            (DVec2::new(-4.0, 0.0), DVec2::new(4.0, 0.0)),
        ]
    );
    let s = load("scenarios/paper/head-on-4-pairs.toml");
    assert_eq!(s.agents.len(), 8);
    for i in 0..4 {
        let (left, right) = (&s.agents[i], &s.agents[i + 4]);
        assert_eq!(left.position, right.goal, "pair {i}");
        assert_eq!(left.goal, right.position, "pair {i}");
        assert_eq!(left.position.x, -4.0);
        assert_eq!(left.goal.y, left.position.y);
    }
}

#[test]
fn crowd_files_have_what_their_comments_say() {
    let s = load("scenarios/crowd/bottleneck.toml");
    assert_eq!((s.agents.len(), s.obstacles.len()), (20, 2));
    assert_eq!(s.max_steps, 600);
    assert!(s
        .agents
        .iter()
        .all(|a| a.position.x < 0.0 && a.goal.x > 0.0));

    let s = load("scenarios/crowd/four-flows.toml");
    assert_eq!(s.agents.len(), 20);
    for flow in s.agents.chunks(5) {
        // The flow lands in the same order at the same distances on the other side: the leader
        // (3 m out) ends 7 m out, the last (7 m out) ends 3 m out.
        for (j, a) in flow.iter().enumerate() {
            assert!((a.position.length() - (3.0 + j as f64)).abs() < 1e-9);
            assert!((a.goal.length() - (7.0 - j as f64)).abs() < 1e-9);
            assert!(a.position.perp_dot(a.goal).abs() < 1e-9 && a.position.dot(a.goal) < 0.0);
        }
    }

    let s = load("scenarios/crowd/random-swap-200.toml");
    assert_eq!((s.agents.len(), s.seed), (200, 42));
    let ends: [fn(&AgentSpec) -> DVec2; 2] = [|a| a.position, |a| a.goal];
    for end in ends {
        for (i, a) in s.agents.iter().enumerate() {
            for b in &s.agents[..i] {
                assert!(end(a).distance(end(b)) >= 0.8);
            }
        }
    }

    let s = load("scenarios/crowd/moving-obstacle.toml");
    assert_eq!(s.moving_obstacles.len(), 1);
    assert_eq!(
        s.moving_obstacles[0].motion,
        Motion::Constant {
            velocity: DVec2::new(0.0, 1.5)
        }
    );

    let s = load("scenarios/crowd/heterogeneous.toml");
    let radii: BTreeSet<u64> = s.agents.iter().map(|a| (a.radius * 100.0) as u64).collect();
    assert_eq!(radii, BTreeSet::from([15, 30, 50]));
    assert!(s.agents.iter().all(|a| a.planner == PlannerKind::Vrvo));
}
