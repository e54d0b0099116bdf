//! Golden runs of the paper's antipodal circle (N = 4, 10, 25, 70) with the parameters of
//! `scenarios/paper/circle-N.toml` (those of the RVO2 reference data).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::DVec2;
use vrvo_scenario::{DynamicsKind, PlannerKind, Scenario};
use vrvo_sim::{Metrics, World};

fn scenario(n: usize) -> Scenario {
    let path = format!(
        "{}/../../scenarios/paper/circle-{n}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    Scenario::load(&path).unwrap()
}

fn run(n: usize, planner: PlannerKind, dynamics: DynamicsKind) -> Metrics {
    let mut s = scenario(n);
    s.set_planner(planner);
    s.set_dynamics(dynamics);
    let mut w = World::from_scenario(&s, 1).unwrap();
    w.run(s.max_steps).unwrap()
}

/// The makespans (steps until the last agent arrived) of V-RVO on the circles, measured with
/// `vrvo run scenarios/paper/circle-N.toml` (single integrators) and the same with
/// `--dynamics double`: the `steps` of their `metrics.json` (the run stops when all have
/// arrived). A run may take up to [`MAKESPAN_BAND_STEPS`] more or fewer, so a change that slows
/// the agents (twice as slow would double these) fails. Single integrators measured at commit
/// 41f0f23; the cone horizon of up to half the way to the goal (issue 34) moves them by at most
/// the band.
const SI_MAKESPAN_STEPS: [(usize, u64); 4] = [(4, 24), (10, 44), (25, 103), (70, 185)];
/// As [`SI_MAKESPAN_STEPS`], double integrators, measured once they tracked the single
/// integrator's velocity (`vrvo_planner::DiControl::Track`) and yielded after 5 s without
/// progress (issue 34); with the paper's braking-aware plan (Eq. 7) they took 101, 245, 313 and
/// 857 steps at 41f0f23. Yielding is not free here: with resolution off N = 25 and 70 take 234
/// and 398 steps (agents that stall for 5 s at the centre ask for way); asking after 2 s took 220
/// and 404, and fewer agents of the randomised suite home in 40 s.
const DI_MAKESPAN_STEPS: [(usize, u64); 4] = [(4, 81), (10, 132), (25, 255), (70, 422)];
/// How far (steps of 0.1 s) a golden circle's makespan may move from the measured one.
const MAKESPAN_BAND_STEPS: u64 = 3;

fn assert_makespan_in_band(n: usize, m: &Metrics, measured: u64) {
    assert!(
        m.all_arrived,
        "N = {n}: {} of {n} arrived in {} steps",
        m.arrived, m.steps
    );
    assert!(
        m.steps.abs_diff(measured) <= MAKESPAN_BAND_STEPS,
        "N = {n}: all arrived after {} steps, measured {measured} ± {MAKESPAN_BAND_STEPS}",
        m.steps
    );
}

#[test]
fn vrvo_single_integrator_circles_are_collision_free_and_arrive_within_the_measured_makespan() {
    for (n, measured) in SI_MAKESPAN_STEPS {
        let m = run(n, PlannerKind::Vrvo, DynamicsKind::Single);
        assert_eq!(m.collisions, 0, "N = {n}: {m:?}");
        assert_eq!(m.obstacle_collisions, 0);
        assert_makespan_in_band(n, &m, measured);
    }
}

#[test]
fn vrvo_double_integrator_circles_have_no_collision_and_arrive_within_the_measured_makespan() {
    for (n, measured) in DI_MAKESPAN_STEPS {
        let m = run(n, PlannerKind::Vrvo, DynamicsKind::Double);
        assert_eq!(m.at_fault_collisions, 0, "N = {n}: {m:?}");
        assert_eq!(m.collisions, 0, "N = {n}: {m:?}");
        assert_makespan_in_band(n, &m, measured);
    }
}

/// The paper: "ORCA cannot compute collision-free trajectories for the 25-agent scenario" (double
/// integrators; our ORCA-DI tracks the ORCA velocity with `|u| <= a_max`). Measured: on the exactly
/// symmetric circle ORCA-DI does not collide, it deadlocks (no agent arrives in 2000 steps, as
/// ORCA-SI does at N = 4 and 10); with the starts jittered by up to 1 cm it collides in every seed
/// tried, and at N = 70 it collides on the exact circle too.
#[test]
fn orca_double_integrator_deadlocks_on_the_exact_25_circle_and_collides_when_jittered() {
    let mut s = scenario(25);
    s.set_planner(PlannerKind::Orca);
    s.set_dynamics(DynamicsKind::Double);
    let m = World::from_scenario(&s, 1)
        .unwrap()
        .run(s.max_steps)
        .unwrap();
    assert_eq!((m.arrived, m.collisions), (0, 0), "{m:?}");
    for seed in 0..3u64 {
        let mut jittered = s.clone();
        for (k, a) in jittered.agents.iter_mut().enumerate() {
            // A fixed, seeded pattern within ±1 cm.
            let phase = (seed * 97 + k as u64 * 31) as f64;
            a.position += 0.01 * DVec2::new(phase.sin(), (1.7 * phase).cos());
        }
        let m = World::from_scenario(&jittered, 1)
            .unwrap()
            .run(s.max_steps)
            .unwrap();
        assert!(m.collisions > 0, "seed {seed}: {m:?}");
        assert!(m.at_fault_collisions > 0);
    }
    let m = run(70, PlannerKind::Orca, DynamicsKind::Double);
    assert!(m.collisions > 0, "{m:?}");
}

/// A world from `s` whose starts are cast to f32 and goals are their antipodes, as the RVO2
/// driver did.
fn rvo2_start_world(s: &Scenario) -> World {
    let mut s = s.clone();
    for a in &mut s.agents {
        a.position = DVec2::new(a.position.x as f32 as f64, a.position.y as f32 as f64);
        a.goal = -a.position;
    }
    World::from_scenario(&s, 1).unwrap()
}

fn rvo2_frames(n: usize) -> Vec<Vec<DVec2>> {
    let path = format!(
        "{}/../vrvo-vo/tests/data/rvo2/circle_N{n}.csv",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut reader = csv::Reader::from_path(path).unwrap();
    let headers = reader.headers().unwrap().clone();
    let column = |name: &str| headers.iter().position(|h| h == name).unwrap();
    let (step, x, y) = (column("step"), column("x"), column("y"));
    let mut frames: Vec<Vec<DVec2>> = Vec::new();
    for record in reader.records() {
        let record = record.unwrap();
        let number = |k: usize| record[k].parse::<f64>().unwrap();
        let step: usize = record[step].parse().unwrap();
        if frames.len() <= step {
            frames.push(Vec::new());
        }
        frames[step].push(DVec2::new(number(x), number(y)));
    }
    frames
}

/// ORCA in the world conforms with RVO2 step by step: N = 4 and 10 over all 2000 steps within
/// `vrvo_vo::CONFORMANCE_TOLERANCE` (1e-5 m; see that crate for why). N = 25 and 70 amplify RVO2's
/// f32 rounding (a start 0.4 f32 ulp away drifts by 1.7e-2 m within 9 steps at N = 25, measured in
/// vrvo-vo's conformance test), so they are compared within 1e-3 m over the steps where the
/// amplification stays below that: 9 steps at N = 25, 4 at N = 70. The outcomes match RVO2's:
/// N = 4 and 10 deadlock without collision, N = 25 and 70 collide.
#[test]
fn orca_single_integrator_world_matches_rvo2_trajectories() {
    for (n, compare_steps, tolerance) in [
        (4, 2000, vrvo_vo::CONFORMANCE_TOLERANCE),
        (10, 2000, vrvo_vo::CONFORMANCE_TOLERANCE),
        (25, 9, 1e-3),
        (70, 4, 1e-3),
    ] {
        let mut s = scenario(n);
        s.set_planner(PlannerKind::Orca);
        let frames = rvo2_frames(n);
        let mut w = rvo2_start_world(&s);
        let mut worst: f64 = 0.0;
        for (k, frame) in frames.iter().enumerate().take(compare_steps + 1) {
            for (a, expected) in w.agents().zip(frame) {
                worst = worst.max(a.position.distance(*expected));
            }
            assert!(
                worst <= tolerance,
                "N = {n}: step {k} is {worst} m from RVO2"
            );
            if k < compare_steps && !w.all_arrived() {
                w.step().unwrap();
            }
        }
        let m = w.run(s.max_steps).unwrap();
        match n {
            4 | 10 => {
                assert_eq!(m.arrived, 0, "N = {n} deadlocks as in RVO2");
                assert_eq!(m.collisions, 0);
            }
            _ => {
                assert!(m.collisions > 0, "N = {n} collides as in RVO2");
                assert!(m.all_arrived);
            }
        }
    }
}
