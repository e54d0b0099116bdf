//! "Nothing lost": runs scenarios through `vrvo_cli::app::run` (which steps the `World` and writes
//! `trajectory.csv` with `write_trajectory_csv` and `metrics.json`), reads the CSV back, and
//! re-derives from its positions and velocities (and the scenario file: radii, goals, obstacles)
//! every metric that depends only on them, then checks it against `metrics.json`.
//!
//! What the CSV determines, and how well:
//!
//! | metric | single integrator | double integrator |
//! |---|---|---|
//! | `steps`, `sim_time_s`, `agents`, `arrived`, `all_arrived`, `makespan_s` | exactly (arrival is a sample rule) | exactly |
//! | `mean_path_length_m`, `mean_speed_mps`, `path_length_ratio` | exactly: the motion in a step is the straight segment between samples | no: the path within a step is curved; the chords between samples are a lower bound |
//! | `min_clearance_m`, `collisions`, `colliding_pairs`, `at_fault_collisions` | exactly: the in-step motion is linear, so the continuous-time closest approach follows from the samples, and the velocity at contact is the step's velocity | no: the monitor's continuous-time minimum needs the in-step motion (constant acceleration, or braking to a stop and holding); the sample minimum is an upper bound of `min_clearance_m` |
//! | `min_obstacle_clearance_m`, `obstacle_collisions` (static obstacles) | exactly, with the scenario's obstacles | no (as above) |
//!
//! Not in the CSV at all: `moving_obstacle_collisions` and moving obstacles in
//! `min_obstacle_clearance_m` (the CSV has agents only), `fallbacks`, `fallbacks_by_kind`,
//! `deadlocks_detected`, `swaps_completed` (planner internals: see `events.csv`), and
//! `us_per_agent_step`, `threads`, `interrupted`, `planner`, `dynamics`, `scenario`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::too_many_lines)]

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use vrvo_cli::app::{run, RunOptions};
use vrvo_cli::DVec2;
use vrvo_scenario::{DynamicsKind, PlannerKind, Scenario};
use vrvo_sim::{Metrics, COLLISION_TOLERANCE, FAULT_SPEED, MONITOR_MARGIN};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// One CSV row.
#[derive(Debug, Clone, Copy)]
struct Sample {
    step: u64,
    time: f64,
    agent: usize,
    position: DVec2,
    velocity: DVec2,
    /// rad
    heading: f64,
}

/// Reads `trajectory.csv` into frames (by step), each the agents in the file's order.
fn read_trajectory(path: &Path) -> Vec<Vec<Sample>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    assert_eq!(
        reader.headers().unwrap(),
        vec!["step", "time", "agent", "x", "y", "vx", "vy", "heading"]
    );
    let mut frames: BTreeMap<u64, Vec<Sample>> = BTreeMap::new();
    for record in reader.records() {
        let r = record.unwrap();
        let f = |k: usize| -> f64 { r[k].parse().unwrap() };
        let s = Sample {
            step: r[0].parse().unwrap(),
            time: f(1),
            agent: r[2].parse().unwrap(),
            position: DVec2::new(f(3), f(4)),
            velocity: DVec2::new(f(5), f(6)),
            heading: f(7),
        };
        let pi = std::f64::consts::PI;
        assert!(s.heading > -pi && s.heading <= pi, "{s:?}");
        frames.entry(s.step).or_default().push(s);
    }
    let frames: Vec<Vec<Sample>> = frames.into_values().collect();
    for (k, f) in frames.iter().enumerate() {
        assert_eq!(f[0].step, k as u64, "frames are consecutive from step 0");
    }
    frames
}

/// Closest approach of two linear motions over `[0, dt]`: `(distance, time)`.
fn closest_linear(dp: DVec2, dv: DVec2, dt: f64) -> (f64, f64) {
    let speed2 = dv.length_squared();
    let t = if speed2 > 0.0 {
        (-dp.dot(dv) / speed2).clamp(0.0, dt)
    } else {
        0.0
    };
    ((dp + dv * t).length(), t)
}

/// Distance from a point to a segment.
fn point_segment(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 {
        ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + ab * t)
}

fn segments_cross(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let side = |p: DVec2, q: DVec2, r: DVec2| (q - p).perp_dot(r - p);
    let (d1, d2) = (side(c, d, a), side(c, d, b));
    let (d3, d4) = (side(a, b, c), side(a, b, d));
    d1 * d2 <= 0.0 && d3 * d4 <= 0.0
}

/// Whether `p` is in the closed convex polygon (counter-clockwise, as the scenario stores it).
fn inside(p: DVec2, poly: &[DVec2]) -> bool {
    (0..poly.len()).all(|k| {
        let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
        (b - a).perp_dot(p - a) >= 0.0
    })
}

/// Distance from the segment `[a, b]` to a convex polygon; zero when they touch or cross.
fn segment_polygon(a: DVec2, b: DVec2, poly: &[DVec2]) -> f64 {
    if inside(a, poly) || inside(b, poly) {
        return 0.0;
    }
    let n = poly.len();
    let mut best = f64::INFINITY;
    for k in 0..n {
        let (c, d) = (poly[k], poly[(k + 1) % n]);
        if segments_cross(a, b, c, d) {
            return 0.0;
        }
        best = best
            .min(point_segment(a, c, d))
            .min(point_segment(b, c, d))
            .min(point_segment(c, a, b));
    }
    best
}

/// What the samples say.
#[derive(Debug, Default)]
struct Derived {
    steps: u64,
    sim_time: f64,
    agents: usize,
    arrived: usize,
    makespan: Option<f64>,
    mean_path: f64,
    mean_speed: f64,
    path_ratio: Option<f64>,
    /// Continuous-time minimum over the monitor's pairs, for linear in-step motion.
    min_clearance: Option<f64>,
    /// Minimum at the sample instants only, over the same pairs.
    min_sample_clearance: Option<f64>,
    collisions: u64,
    colliding_pairs: usize,
    at_fault: u64,
    min_obstacle_clearance: Option<f64>,
    obstacle_collisions: u64,
}

fn min_opt(a: Option<f64>, b: f64) -> Option<f64> {
    Some(a.map_or(b, |a| a.min(b)))
}

/// Re-derives the metrics from the frames, with the monitor's rules (see `vrvo_sim::World`):
/// an agent has arrived at the first sample within the goal tolerance; a pair is checked in a step
/// when its centres are within the radii plus both travels; a collision is a clearance below
/// `-COLLISION_TOLERANCE`; it is at fault when an agent moved towards the other faster than
/// `FAULT_SPEED` at first contact. The in-step motion is taken as linear, from the sample to the
/// next with the next sample's velocity: exact for single integrators.
fn derive(frames: &[Vec<Sample>], scenario: &Scenario, dynamics: DynamicsKind) -> Derived {
    let dt = scenario.dt;
    let tol = scenario.goal_tolerance;
    let spec = |id: usize| &scenario.agents[id];
    let last = frames.last().unwrap();
    let mut d = Derived {
        steps: last[0].step,
        sim_time: last[0].time,
        agents: last.len(),
        ..Derived::default()
    };
    d.arrived = last
        .iter()
        .filter(|s| s.position.distance(spec(s.agent).goal) <= tol)
        .count();
    let mut arrived_at: BTreeMap<usize, f64> = BTreeMap::new();
    let mut path: BTreeMap<usize, f64> = BTreeMap::new();
    let mut pairs = BTreeSet::new();
    for (k, w) in frames.windows(2).enumerate() {
        let (now, next) = (&w[0], &w[1]);
        for (a, b) in now.iter().zip(next) {
            assert_eq!(a.agent, b.agent, "the same agents in the same order");
            *path.entry(a.agent).or_default() += a.position.distance(b.position);
            if b.position.distance(spec(b.agent).goal) <= tol {
                arrived_at.entry(b.agent).or_insert((k + 1) as f64 * dt);
            }
        }
        // The monitor's bound on a step's travel: the larger speed at its ends times dt. For a
        // single integrator the speed is the next sample's throughout.
        let travel: Vec<f64> = now
            .iter()
            .zip(next)
            .map(|(a, b)| match dynamics {
                DynamicsKind::Single | DynamicsKind::DifferentialDrive => b.velocity.length() * dt,
                DynamicsKind::Double => a.velocity.length().max(b.velocity.length()) * dt,
            })
            .collect();
        for i in 0..now.len() {
            let (pi, vi, ri) = (now[i].position, next[i].velocity, spec(now[i].agent).radius);
            for j in i + 1..now.len() {
                let (pj, vj, rj) = (now[j].position, next[j].velocity, spec(now[j].agent).radius);
                if pi.distance(pj) > ri + rj + travel[i] + travel[j] + MONITOR_MARGIN {
                    continue;
                }
                let (dist, t) = closest_linear(pj - pi, vj - vi, dt);
                let clearance = dist - ri - rj;
                d.min_clearance = min_opt(d.min_clearance, clearance);
                let sampled = pi
                    .distance(pj)
                    .min(next[i].position.distance(next[j].position));
                d.min_sample_clearance = min_opt(d.min_sample_clearance, sampled - ri - rj);
                if clearance < -COLLISION_TOLERANCE {
                    d.collisions += 1;
                    pairs.insert((now[i].agent, now[j].agent));
                    // First contact: the smallest root of |dp + dv s| = R in [0, t].
                    let (dp, dv, r) = (pj - pi, vj - vi, ri + rj);
                    let contact = if dp.length() <= r {
                        0.0
                    } else {
                        let (a, b, c) = (
                            dv.length_squared(),
                            2.0 * dp.dot(dv),
                            dp.length_squared() - r * r,
                        );
                        ((-b - (b * b - 4.0 * a * c).max(0.0).sqrt()) / (2.0 * a)).clamp(0.0, t)
                    };
                    let n = (dp + dv * contact).normalize_or_zero();
                    d.at_fault += u64::from(vi.dot(n) > FAULT_SPEED || vj.dot(-n) > FAULT_SPEED);
                }
            }
            for o in &scenario.obstacles {
                if segment_polygon(pi, pi, o) > ri + travel[i] + MONITOR_MARGIN {
                    continue;
                }
                // Touching or crossing gives -radius, as the monitor counts it.
                let clearance = segment_polygon(pi, next[i].position, o) - ri;
                d.min_obstacle_clearance = min_opt(d.min_obstacle_clearance, clearance);
                if clearance < -COLLISION_TOLERANCE {
                    d.obstacle_collisions += 1;
                }
            }
        }
    }
    d.colliding_pairs = pairs.len();
    let n = d.agents as f64;
    let total: f64 = path.values().sum();
    d.mean_path = total / n;
    d.mean_speed = if d.sim_time > 0.0 {
        total / (n * d.steps as f64 * dt)
    } else {
        0.0
    };
    let ratios: Vec<f64> = last
        .iter()
        .map(|s| (s.agent, spec(s.agent)))
        .filter(|(_, a)| a.position.distance(a.goal) > tol)
        .map(|(id, a)| path.get(&id).copied().unwrap_or(0.0) / a.position.distance(a.goal))
        .collect();
    d.path_ratio = (!ratios.is_empty()).then(|| ratios.iter().sum::<f64>() / ratios.len() as f64);
    if d.arrived == d.agents {
        // An agent that starts at its goal arrived at time 0.
        d.makespan = Some(
            last.iter()
                .map(|s| arrived_at.get(&s.agent).copied().unwrap_or(0.0))
                .fold(0.0, f64::max),
        );
    }
    d
}

/// Runs `file` with the options, and returns the scenario as run, the frames and the metrics.
fn run_and_read(
    test: &str,
    file: &str,
    planner: PlannerKind,
    dynamics: DynamicsKind,
) -> (Scenario, Vec<Vec<Sample>>, Metrics) {
    let dir = tempfile::Builder::new()
        .prefix(&format!("vrvo-rederive-{test}-"))
        .tempdir()
        .unwrap();
    let out = dir.path().join("out");
    let options = RunOptions {
        planner: Some(planner),
        dynamics: Some(dynamics),
        out: Some(out.clone()),
        quiet: true,
        ..RunOptions::default()
    };
    let path = root().join(file);
    let outcome = run(&path, &options, &AtomicBool::new(false)).unwrap();
    let scenario = vrvo_cli::app::load(&path, &options).unwrap();
    let frames = read_trajectory(&out.join("trajectory.csv"));
    let metrics: Metrics =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(
        metrics, outcome.metrics,
        "metrics.json is what the run returned"
    );
    (scenario, frames, metrics)
}

/// The difference `b - a` of two angles (rad), wrapped into `(-π, π]`.
fn turn(a: f64, b: f64) -> f64 {
    vrvo_planner::wrap_angle(b - a)
}

/// Every moving agent's heading is the direction of its velocity: the direction an integrator
/// last moved in, a (forward-only) differential drive's own.
fn assert_headings_follow_the_velocities(frames: &[Vec<Sample>]) -> usize {
    let mut moving = 0;
    for s in frames.iter().flatten() {
        if s.velocity.length() > 1e-9 {
            let direction = s.velocity.y.atan2(s.velocity.x);
            assert!(turn(direction, s.heading).abs() < 1e-9, "{s:?}");
            moving += 1;
        }
    }
    moving
}

fn close(a: f64, b: f64, tolerance: f64) -> bool {
    (a - b).abs() <= tolerance
}

/// The sample-rule metrics, the same for both dynamics.
fn assert_sample_metrics_agree(d: &Derived, m: &Metrics) {
    assert_eq!(d.steps, m.steps);
    // Times are written with 4 decimals.
    assert!(
        close(d.sim_time, m.sim_time_s, 5e-5),
        "{} vs {}",
        d.sim_time,
        m.sim_time_s
    );
    assert_eq!(d.agents, m.agents);
    assert_eq!(d.arrived, m.arrived);
    assert_eq!(d.arrived == d.agents, m.all_arrived);
    match (d.makespan, m.makespan_s) {
        (Some(a), Some(b)) => assert!(close(a, b, 1e-9), "makespan {a} vs {b}"),
        (a, b) => assert_eq!(a, b),
    }
}

/// Single integrators: everything the samples determine agrees to rounding.
fn assert_single_integrator_metrics_agree(d: &Derived, m: &Metrics) {
    assert_sample_metrics_agree(d, m);
    // Relative 1e-12: the world sums 16 chords of each straight step, the CSV gives one.
    assert!(close(
        d.mean_path,
        m.mean_path_length_m,
        1e-12 * m.mean_path_length_m.max(1.0)
    ));
    assert!(close(
        d.mean_speed,
        m.mean_speed_mps,
        1e-12 * m.mean_speed_mps.max(1.0)
    ));
    match (d.path_ratio, m.path_length_ratio) {
        (Some(a), Some(b)) => assert!(close(a, b, 1e-12 * b.max(1.0)), "{a} vs {b}"),
        (a, b) => assert_eq!(a, b),
    }
    match (d.min_clearance, m.min_clearance_m) {
        // The world finds the minimum of the same linear motions as roots of a cubic.
        (Some(a), Some(b)) => assert!(close(a, b, 1e-12), "min clearance {a} vs {b}"),
        (a, b) => assert_eq!(a, b),
    }
    assert_eq!(d.collisions, m.collisions);
    assert_eq!(d.colliding_pairs, m.colliding_pairs);
    assert_eq!(d.at_fault, m.at_fault_collisions);
    assert_eq!(d.obstacle_collisions, m.obstacle_collisions);
    match (d.min_obstacle_clearance, m.min_obstacle_clearance_m) {
        (Some(a), Some(b)) => assert!(close(a, b, 1e-12), "obstacle clearance {a} vs {b}"),
        (a, b) => assert_eq!(a, b),
    }
}

#[test]
fn vrvo_single_integrator_metrics_are_rederived_from_the_trajectory_csv() {
    let (scenario, frames, m) = run_and_read(
        "vrvo-circle-10",
        "scenarios/paper/circle-10.toml",
        PlannerKind::Vrvo,
        DynamicsKind::Single,
    );
    let d = derive(&frames, &scenario, DynamicsKind::Single);
    assert!(m.all_arrived && m.steps > 10);
    assert_single_integrator_metrics_agree(&d, &m);
    assert!(assert_headings_follow_the_velocities(&frames) > 100);
}

/// A differential drive's step is an arc, whose chord bisects the turn: from two consecutive rows
/// the heading column gives the direction the agent moved in, and the velocity column lies along
/// the heading.
#[test]
fn differential_drive_headings_in_the_trajectory_csv_give_each_steps_arc() {
    let (_, frames, m) = run_and_read(
        "vrvo-dd-circle-10",
        "scenarios/paper/circle-10.toml",
        PlannerKind::Vrvo,
        DynamicsKind::DifferentialDrive,
    );
    assert!(m.all_arrived && m.collisions == 0, "{m:?}");
    assert!(assert_headings_follow_the_velocities(&frames) > 100);
    let (mut chords, mut turning) = (0, 0);
    for pair in frames.windows(2) {
        for (a, b) in pair[0].iter().zip(&pair[1]) {
            assert_eq!(a.agent, b.agent);
            let moved = b.position - a.position;
            let half_turn = turn(a.heading, b.heading) / 2.0;
            if moved.length() > 1e-6 {
                let chord = moved.y.atan2(moved.x);
                let bisector = a.heading + half_turn;
                assert!(turn(bisector, chord).abs() < 1e-6, "{a:?} -> {b:?}");
                chords += 1;
            }
            turning += usize::from(half_turn.abs() > 1e-3);
        }
    }
    assert!(
        chords > 100 && turning > 10,
        "{chords} chords, {turning} turns"
    );
}

/// RVO2's ORCA collides on the 70-agent circle: collisions, colliding pairs and the at-fault count
/// are re-derived from the samples too.
#[test]
fn orca_single_integrator_collisions_are_rederived_from_the_trajectory_csv() {
    let (scenario, frames, m) = run_and_read(
        "orca-circle-70",
        "scenarios/paper/circle-70.toml",
        PlannerKind::Orca,
        DynamicsKind::Single,
    );
    let d = derive(&frames, &scenario, DynamicsKind::Single);
    assert!(
        m.collisions > 0,
        "the scene must exercise the collision count"
    );
    assert_single_integrator_metrics_agree(&d, &m);
}

/// Static obstacles: the least clearance to the walls of the bottleneck.
#[test]
fn obstacle_clearance_is_rederived_from_the_trajectory_csv() {
    let (scenario, frames, m) = run_and_read(
        "vrvo-bottleneck",
        "scenarios/crowd/bottleneck.toml",
        PlannerKind::Vrvo,
        DynamicsKind::Single,
    );
    let d = derive(&frames, &scenario, DynamicsKind::Single);
    assert!(m.min_obstacle_clearance_m.is_some());
    assert_single_integrator_metrics_agree(&d, &m);
}

/// Double integrators: the sample rules agree exactly; the in-step path is curved, so the chords
/// bound the path length from below, and the sample clearances bound the continuous-time minimum
/// from above.
#[test]
fn double_integrator_sample_metrics_agree_and_the_others_are_bounded() {
    // V-RVO's paths curve within steps; ORCA's agents come close enough for the monitor.
    for (test, planner, file) in [
        (
            "vrvo-di-circle-10",
            PlannerKind::Vrvo,
            "scenarios/paper/circle-10.toml",
        ),
        (
            "orca-di-circle-10",
            PlannerKind::Orca,
            "scenarios/paper/circle-10.toml",
        ),
    ] {
        let (scenario, frames, m) = run_and_read(test, file, planner, DynamicsKind::Double);
        let d = derive(&frames, &scenario, DynamicsKind::Double);
        assert_sample_metrics_agree(&d, &m);
        assert!(d.mean_path <= m.mean_path_length_m * (1.0 + 1e-12));
        match (d.min_sample_clearance, m.min_clearance_m) {
            (Some(sampled), Some(continuous)) => {
                assert!(sampled >= continuous - 1e-12, "{sampled} < {continuous}")
            }
            (a, b) => assert_eq!(a.is_some(), b.is_some(), "the same pairs are checked"),
        }
        println!(
            "{test}: {} steps, mean path {} m from chords vs {} m; min clearance {:?} m at \
             samples vs {:?} m in continuous time",
            m.steps, d.mean_path, m.mean_path_length_m, d.min_sample_clearance, m.min_clearance_m
        );
    }
}

/// A fleet's `metrics.json` is the world's computation on the run it recorded: `vrvo fleet` (one
/// process per agent over Zenoh, the monitor checking each step) writes `trajectory.csv` as the
/// world's writer does, and every metric re-derived from it, as for `vrvo run`, equals the
/// monitor's. Single integrators, so the samples determine the clearances and paths exactly.
#[test]
fn a_fleets_metrics_are_the_worlds_computation_over_its_recorded_trajectory() {
    let dir = tempfile::Builder::new()
        .prefix("vrvo-rederive-fleet")
        .tempdir()
        .unwrap();
    let out = dir.path().join("out");
    let opts = vrvo_cli::fleet::FleetOptions {
        run: RunOptions {
            out: Some(out.clone()),
            dynamics: Some(DynamicsKind::Single),
            quiet: true,
            ..Default::default()
        },
        rate: 4.0,
        insecure: true,
        monitor_grace_s: 120.0,
        fleet: Some(format!("t-rederive-{}", std::process::id())),
        executable: Some(PathBuf::from(env!("CARGO_BIN_EXE_vrvo"))),
        ..vrvo_cli::fleet::FleetOptions::new(root().join("scenarios/paper/circle-10.toml"))
    };
    let outcome = vrvo_cli::fleet::fleet(&opts, &AtomicBool::new(false)).unwrap();
    // Every state reached the monitor in time: the recorded motion is the agents' own.
    assert_eq!(outcome.report.missing_states, 0);
    assert_eq!(outcome.report.late_states, 0);
    let scenario = vrvo_cli::fleet::load_fleet_scenario(&opts.scenario, &opts.run, None).unwrap();
    let frames = read_trajectory(&out.join("trajectory.csv"));
    let m: Metrics =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert!(m.all_arrived && m.steps > 10, "{m:?}");
    assert_eq!(m, outcome.report.metrics);
    let d = derive(&frames, &scenario, DynamicsKind::Single);
    assert_single_integrator_metrics_agree(&d, &m);
}
