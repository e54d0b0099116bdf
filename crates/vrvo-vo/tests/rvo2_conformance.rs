//! Conformance of the ORCA baseline with RVO2 on the V-RVO paper's antipodal circle.
//!
//! The reference is `tests/data/rvo2/` (RVO2 commit 1c25b27, f32; see its README): N = 4, 10, 25 and
//! 70 agents on circles of radius 2, 3, 5 and 8 m, dt 0.1 s, radius 0.25 m, max speed 2 m/s,
//! neighbour distance 5 m, at most 20 neighbours, time horizons 2 s. The harness here reproduces
//! RVO2's `doStep`: the agent kd-tree ([`AgentKdTree`], RVO2's visiting order and tie rules), new
//! velocities for all agents from the current state, then `p += v dt`. Start positions are
//! computed in f64 and cast to f32, as the driver did; everything else is f64.
//!
//! What is checked, and the tolerance reached:
//! * N = 4 and N = 10, all 2000 steps: every position within [`CONFORMANCE_TOLERANCE`] (1e-5 m) of
//!   RVO2's; measured worst 8.6e-7 m (N = 4) and 1.1e-6 m (N = 10). Both deadlock as RVO2 does: no
//!   agent arrives, no collision.
//! * One-step replay: from every recorded RVO2 state (positions and velocities exactly as RVO2
//!   stored them), one step of this port lands within [`CONFORMANCE_TOLERANCE`] of RVO2's next
//!   position: all 2000 steps for N = 4 and 10, and up to and including the first infeasible LP
//!   (step 12) for N = 25 and 70. This checks every decision of the port against RVO2 without
//!   accumulated drift. Measured worst: 5.8e-8, 1.2e-7, 2.4e-7 and 3.4e-7 m, the resolution of
//!   RVO2's f32 positions.
//! * N = 25 and N = 70, free run up to the first infeasible LP: the scene amplifies rounding noise
//!   (about ten-fold per step at N = 70 in steps 1-5). A second run of this port whose start differs
//!   from the first by at most 0.4 f32 ulp per coordinate (a difference RVO2, storing f32, cannot
//!   represent) departs from the first by 1.7e-2 m at step 9 (N = 25) and 0.2 m at step 5 (N = 70).
//!   The deviation from RVO2 is therefore required to be within `max(FREE_RUN_TOLERANCE, that
//!   sensitivity)` at each step; measured, it is within 1e-3 m up to step 9 (N = 25: 4.3e-4 m) and
//!   step 4 (N = 70: 4.7e-5 m), and at most 4.9e-2 m and 1.4e-2 m up to step 12, always well below
//!   the sensitivity. Both runs meet the first infeasible LP at the same step as RVO2 (12), and,
//!   continued, both collide only after infeasible LPs and then arrive, as RVO2 does (N = 25: 127
//!   steps and 154 colliding pair-steps against RVO2's 110 and 110; N = 70: 239 and 2738 against
//!   248 and 2726).
//!
//! All of it runs in well under a second in a debug build.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::DVec2;
use vrvo_vo::{
    compute_new_velocity, AgentKdTree, AgentNeighbors, AgentState, IncrementalLp, ObstacleSet,
    OrcaAgent, OrcaParams, CONFORMANCE_TOLERANCE,
};

const DT: f64 = 0.1;
const RADIUS: f64 = 0.25;
const MAX_SPEED: f64 = 2.0;
const NEIGHBOR_DIST: f64 = 5.0;
const MAX_NEIGHBORS: usize = 20;
const TIME_HORIZON: f64 = 2.0;
const GOAL_RADIUS: f64 = 0.05;
const MAX_STEPS: usize = 2000;
/// The free-run agreement aimed for (m) where rounding noise is not amplified beyond it.
const FREE_RUN_TOLERANCE: f64 = 1e-3;
/// RVO2's collision metric of summary.json: centre distance < 2 R - 1e-9 (m).
const COLLISION_DIST: f64 = 2.0 * RADIUS - 1e-9;

/// One recorded step: per agent, position (m) and velocity (m/s).
type Frame = Vec<(DVec2, DVec2)>;

fn data_dir() -> String {
    format!("{}/tests/data/rvo2", env!("CARGO_MANIFEST_DIR"))
}

fn load_csv(n: usize) -> Vec<Frame> {
    let text = std::fs::read_to_string(format!("{}/circle_N{n}.csv", data_dir())).unwrap();
    let mut frames: Vec<Frame> = Vec::new();
    for row in text.lines().skip(1) {
        let f: Vec<&str> = row.split(',').collect();
        let step: usize = f[0].parse().unwrap();
        let agent: usize = f[2].parse().unwrap();
        let num = |k: usize| f[k].parse::<f64>().unwrap();
        if frames.len() <= step {
            frames.push(Vec::new());
        }
        assert_eq!(frames[step].len(), agent, "CSV rows out of order");
        frames[step].push((DVec2::new(num(3), num(4)), DVec2::new(num(5), num(6))));
    }
    frames
}

fn summary(n: usize) -> serde_json::Value {
    let text = std::fs::read_to_string(format!("{}/summary.json", data_dir())).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    json["paper_circle"]["runs"][n.to_string()].clone()
}

fn circle_radius(n: usize) -> f64 {
    match n {
        4 => 2.0,
        10 => 3.0,
        25 => 5.0,
        70 => 8.0,
        _ => unreachable!("no reference for N = {n}"),
    }
}

/// `R_c (cos(2 pi i / N), sin(2 pi i / N))` in f64, cast to f32 as the driver did.
fn start_positions(n: usize) -> Vec<DVec2> {
    let rc = circle_radius(n);
    (0..n)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            DVec2::new((rc * a.cos()) as f32 as f64, (rc * a.sin()) as f32 as f64)
        })
        .collect()
}

/// The README's rule: full speed towards the goal, or reach it in one step when closer than 0.2 m.
fn pref_velocity(position: DVec2, goal: DVec2) -> DVec2 {
    let to_goal = goal - position;
    let dist = to_goal.length();
    if dist > MAX_SPEED * DT {
        to_goal * (MAX_SPEED / dist)
    } else {
        to_goal / DT
    }
}

/// RVO2's `doStep` composed from the crate's per-agent functions.
struct Sim {
    goals: Vec<DVec2>,
    pos: Vec<DVec2>,
    vel: Vec<DVec2>,
    tree: AgentKdTree,
    neighbors: AgentNeighbors,
    lines: Vec<vrvo_vo::Line>,
    lp: IncrementalLp,
    obstacles: ObstacleSet,
    new_vel: Vec<DVec2>,
}

impl Sim {
    fn new(n: usize, start: Vec<DVec2>) -> Self {
        Self {
            goals: start_positions(n).iter().map(|p| -*p).collect(),
            vel: vec![DVec2::ZERO; start.len()],
            pos: start,
            tree: AgentKdTree::new(),
            neighbors: AgentNeighbors::new(MAX_NEIGHBORS),
            lines: Vec::new(),
            lp: IncrementalLp::new(),
            obstacles: ObstacleSet::new(),
            new_vel: Vec::new(),
        }
    }

    fn all_arrived(&self) -> bool {
        self.pos
            .iter()
            .zip(&self.goals)
            .all(|(p, g)| (*g - *p).length() <= GOAL_RADIUS)
    }

    /// New velocities of all agents from the current state; returns the number of infeasible LPs.
    fn compute_velocities(&mut self) -> usize {
        let params = OrcaParams {
            time_horizon: TIME_HORIZON,
            time_horizon_obst: TIME_HORIZON,
            time_step: DT,
        };
        self.tree.build(&self.pos);
        self.new_vel.clear();
        let mut infeasible = 0;
        for i in 0..self.pos.len() {
            self.tree.query(
                &self.pos,
                i,
                NEIGHBOR_DIST * NEIGHBOR_DIST,
                &mut self.neighbors,
            );
            let agent = OrcaAgent {
                position: self.pos[i],
                velocity: self.vel[i],
                radius: RADIUS,
                max_speed: MAX_SPEED,
                pref_velocity: pref_velocity(self.pos[i], self.goals[i]),
            };
            let (pos, vel) = (&self.pos, &self.vel);
            let others = self.neighbors.indices().map(|j| AgentState {
                position: pos[j],
                velocity: vel[j],
                radius: RADIUS,
            });
            let sol = compute_new_velocity(
                &agent,
                others,
                &self.obstacles,
                &[],
                &params,
                &mut self.lines,
                &mut self.lp,
            )
            .unwrap();
            infeasible += usize::from(!sol.feasible);
            self.new_vel.push(sol.velocity);
        }
        infeasible
    }

    fn step(&mut self) -> usize {
        let infeasible = self.compute_velocities();
        self.vel.clone_from(&self.new_vel);
        for (p, v) in self.pos.iter_mut().zip(&self.vel) {
            *p += *v * DT;
        }
        infeasible
    }
}

/// `(colliding pairs, minimum centre distance)` of one frame.
fn collisions(pos: &[DVec2]) -> (usize, f64) {
    let (mut count, mut min) = (0, f64::INFINITY);
    for i in 0..pos.len() {
        for j in i + 1..pos.len() {
            let d = (pos[i] - pos[j]).length();
            min = min.min(d);
            count += usize::from(d < COLLISION_DIST);
        }
    }
    (count, min)
}

fn max_deviation(ours: &[DVec2], frame: &Frame) -> f64 {
    ours.iter()
        .zip(frame)
        .map(|(p, (q, _))| (*p - *q).length())
        .fold(0.0, f64::max)
}

/// A free run with the README's stopping rule. `trajectory[k]` is the state after step k.
struct Run {
    trajectory: Vec<Vec<DVec2>>,
    first_infeasible_step: Option<usize>,
    infeasible_agent_steps: usize,
    collision_pair_steps: usize,
    first_collision_step: Option<usize>,
    min_pair_dist: f64,
    all_arrived: bool,
}

fn run(n: usize, start: Vec<DVec2>, max_steps: usize) -> Run {
    let mut sim = Sim::new(n, start);
    let mut out = Run {
        trajectory: vec![sim.pos.clone()],
        first_infeasible_step: None,
        infeasible_agent_steps: 0,
        collision_pair_steps: 0,
        first_collision_step: None,
        min_pair_dist: collisions(&sim.pos).1,
        all_arrived: false,
    };
    for step in 1..=max_steps {
        if sim.all_arrived() {
            out.all_arrived = true;
            break;
        }
        let infeasible = sim.step();
        if infeasible > 0 && out.first_infeasible_step.is_none() {
            out.first_infeasible_step = Some(step);
        }
        out.infeasible_agent_steps += infeasible;
        let (count, min) = collisions(&sim.pos);
        out.collision_pair_steps += count;
        if count > 0 && out.first_collision_step.is_none() {
            out.first_collision_step = Some(step);
        }
        out.min_pair_dist = out.min_pair_dist.min(min);
        out.trajectory.push(sim.pos.clone());
    }
    out.all_arrived |= sim.all_arrived();
    out
}

/// One step of the port from each recorded RVO2 state `0..last`; returns, per step k, the largest
/// distance between the port's position after step k and RVO2's, and whether the port met an
/// infeasible LP.
fn replay(n: usize, reference: &[Frame], last: usize) -> Vec<(f64, bool)> {
    let mut sim = Sim::new(n, start_positions(n));
    (1..=last)
        .map(|k| {
            sim.pos = reference[k - 1].iter().map(|s| s.0).collect();
            sim.vel = reference[k - 1].iter().map(|s| s.1).collect();
            let infeasible = sim.step() > 0;
            (max_deviation(&sim.pos, &reference[k]), infeasible)
        })
        .collect()
}

/// Start positions moved by a deterministic fraction (at most 0.4) of one f32 ulp per coordinate:
/// a start that RVO2, storing f32, cannot tell from the original.
fn sub_ulp_perturbed_start(n: usize) -> Vec<DVec2> {
    let nudge = |x: f64, s: f64| {
        let xf = x as f32;
        let ulp = f64::from(xf.next_up()) - f64::from(xf);
        x + 0.4 * s * ulp
    };
    start_positions(n)
        .into_iter()
        .enumerate()
        .map(|(i, p)| {
            let sx = ((i * 7919) % 13) as f64 / 6.0 - 1.0;
            let sy = ((i * 104_729) % 11) as f64 / 5.0 - 1.0;
            DVec2::new(nudge(p.x, sx), nudge(p.y, sy))
        })
        .collect()
}

fn check_deadlock_circle(n: usize) {
    let reference = load_csv(n);
    let summary = summary(n);
    assert_eq!(reference.len(), MAX_STEPS + 1);
    let ours = run(n, start_positions(n), MAX_STEPS);
    assert_eq!(
        ours.trajectory.len(),
        MAX_STEPS + 1,
        "the run stopped early"
    );

    let mut worst = (0.0, 0);
    for (k, (pos, frame)) in ours.trajectory.iter().zip(&reference).enumerate() {
        let dev = max_deviation(pos, frame);
        assert!(
            dev <= CONFORMANCE_TOLERANCE,
            "N = {n}, step {k}: {dev:.3e} m from RVO2"
        );
        if dev > worst.0 {
            worst = (dev, k);
        }
    }
    println!(
        "N = {n}: worst deviation {:.3e} m at step {}",
        worst.0, worst.1
    );

    // RVO2's outcome: a deadlock, no agent at its goal after 2000 steps, no collision, no fallback.
    let last = &ours.trajectory[MAX_STEPS];
    let goals: Vec<DVec2> = start_positions(n).iter().map(|p| -*p).collect();
    let arrived = last
        .iter()
        .zip(&goals)
        .filter(|(p, g)| (**g - **p).length() <= GOAL_RADIUS)
        .count();
    assert!(!ours.all_arrived);
    assert_eq!(arrived as u64, summary["arrived_count"].as_u64().unwrap());
    assert_eq!(arrived, 0);
    assert_eq!(
        ours.collision_pair_steps as u64,
        summary["collision_pair_steps"].as_u64().unwrap()
    );
    assert_eq!(ours.collision_pair_steps, 0);
    assert_eq!(ours.first_infeasible_step, None);
    assert!(summary["first_lp_infeasible_step"].is_null());
    let mean_speed: f64 = last
        .iter()
        .zip(&ours.trajectory[MAX_STEPS - 1])
        .map(|(a, b)| (*a - *b).length() / DT)
        .sum::<f64>()
        / n as f64;
    assert!(
        mean_speed < 1e-3,
        "the agents still move at {mean_speed} m/s"
    );

    // Every single step from RVO2's own state.
    let mut worst_replay = 0.0_f64;
    for (k, (dev, infeasible)) in replay(n, &reference, MAX_STEPS).into_iter().enumerate() {
        assert!(
            dev <= CONFORMANCE_TOLERANCE,
            "N = {n}, replayed step {}: {dev:.3e} m",
            k + 1
        );
        assert!(!infeasible);
        worst_replay = worst_replay.max(dev);
    }
    println!("N = {n}: worst one-step replay deviation {worst_replay:.3e} m");
}

#[test]
fn circle_n4_deadlocks_without_collision_and_matches_rvo2_for_2000_steps() {
    check_deadlock_circle(4);
}

#[test]
fn circle_n10_deadlocks_without_collision_and_matches_rvo2_for_2000_steps() {
    check_deadlock_circle(10);
}

fn check_dense_circle_until_first_infeasible_lp(n: usize) {
    let reference = load_csv(n);
    let rvo2_first = summary(n)["first_lp_infeasible_step"].as_u64().unwrap() as usize;

    // Every decision, without accumulated drift.
    let mut worst_replay = 0.0_f64;
    for (k, (dev, infeasible)) in replay(n, &reference, rvo2_first).into_iter().enumerate() {
        let step = k + 1;
        assert!(
            dev <= CONFORMANCE_TOLERANCE,
            "N = {n}, replayed step {step}: {dev:.3e} m"
        );
        assert_eq!(
            infeasible,
            step == rvo2_first,
            "N = {n}, replayed step {step}"
        );
        worst_replay = worst_replay.max(dev);
    }
    println!("N = {n}: worst one-step replay deviation {worst_replay:.3e} m");

    // The free run, against the scene's own sensitivity to sub-ulp changes of the start.
    let ours = run(n, start_positions(n), rvo2_first);
    let twin = run(n, sub_ulp_perturbed_start(n), rvo2_first);
    assert_eq!(ours.first_infeasible_step, Some(rvo2_first), "N = {n}");
    let mut within_free_run_tolerance = 0;
    let steps = ours.trajectory.iter().zip(&twin.trajectory).zip(&reference);
    for (k, ((pos, twin_pos), frame)) in steps.enumerate().take(rvo2_first + 1).skip(1) {
        let dev = max_deviation(pos, frame);
        let sensitivity = pos
            .iter()
            .zip(twin_pos)
            .map(|(a, b)| (*a - *b).length())
            .fold(0.0, f64::max);
        println!("N = {n}, step {k}: {dev:.3e} m from RVO2, sub-ulp twin {sensitivity:.3e} m");
        assert!(
            dev <= FREE_RUN_TOLERANCE.max(sensitivity),
            "N = {n}, step {k}: {dev:.3e} m from RVO2, beyond the sensitivity {sensitivity:.3e} m"
        );
        if dev <= FREE_RUN_TOLERANCE && within_free_run_tolerance == k - 1 {
            within_free_run_tolerance = k;
        }
    }
    println!("N = {n}: within {FREE_RUN_TOLERANCE} m up to step {within_free_run_tolerance}");
}

#[test]
fn circle_n25_matches_rvo2_until_the_first_infeasible_lp() {
    check_dense_circle_until_first_infeasible_lp(25);
}

#[test]
fn circle_n70_matches_rvo2_until_the_first_infeasible_lp() {
    check_dense_circle_until_first_infeasible_lp(70);
}

/// RVO2's first collision step, from its CSV.
fn rvo2_first_collision_step(reference: &[Frame]) -> Option<usize> {
    reference.iter().position(|frame| {
        let pos: Vec<DVec2> = frame.iter().map(|s| s.0).collect();
        collisions(&pos).0 > 0
    })
}

fn check_dense_circle_outcome(n: usize) {
    let reference = load_csv(n);
    let summary = summary(n);
    let rvo2_first_infeasible = summary["first_lp_infeasible_step"].as_u64().unwrap() as usize;
    let rvo2_collision = rvo2_first_collision_step(&reference).unwrap();
    assert!(rvo2_collision > rvo2_first_infeasible);
    assert!(summary["all_arrived"].as_bool().unwrap());

    let ours = run(n, start_positions(n), MAX_STEPS);
    println!(
        "N = {n}: ours {} steps, {} collision pair-steps (first at step {:?}), min distance {:.4} m, \
         {} infeasible agent-steps; RVO2 {} steps, {} collision pair-steps (first at step {rvo2_collision}), \
         {} infeasible agent-steps",
        ours.trajectory.len() - 1,
        ours.collision_pair_steps,
        ours.first_collision_step,
        ours.min_pair_dist,
        ours.infeasible_agent_steps,
        summary["steps"],
        summary["collision_pair_steps"],
        summary["lp_infeasible_agent_steps"],
    );
    assert_eq!(ours.first_infeasible_step, Some(rvo2_first_infeasible));
    assert!(ours.collision_pair_steps > 0);
    assert!(ours.first_collision_step.unwrap() > rvo2_first_infeasible);
    assert!(ours.all_arrived);
}

#[test]
fn circle_n25_collides_after_infeasible_lps_and_arrives_like_rvo2() {
    check_dense_circle_outcome(25);
}

#[test]
fn circle_n70_collides_after_infeasible_lps_and_arrives_like_rvo2() {
    check_dense_circle_outcome(70);
}
