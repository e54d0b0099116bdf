//! Cross-check of the two velocity solvers on random programs (seeded, reproducible).
//!
//! * Feasible programs: random half-planes that all admit a random point strictly inside the speed
//!   disc (some pass exactly through it), a random preferred velocity (often outside the disc).
//!   The optimum of a feasible program is unique (strictly convex objective), so both must call the
//!   program feasible and the two velocities must agree within [`FEASIBLE_AGREEMENT`] (1e-6 m/s).
//!   The clarabel velocity is polished on the constraints clarabel finds active (see
//!   `ClarabelSolver`); its unpolished interior-point optimum must agree within [`RAW_AGREEMENT`]
//!   (1e-4 m/s) on every fourth program, and the test prints how many unpolished optima are beyond 1e-6 m/s (those where
//!   the preferred velocity lies almost on a constraint, so the interior-point error is about the
//!   square root of the duality gap).
//! * Exactly concurrent programs: agent lines of which about a fifth pass exactly through the drawn
//!   point. When the optimum is that point, rounding can make RVO2's `linearProgram1` see
//!   `t_left > t_right` by an ulp and call the program infeasible, exactly as RVO2 does; its
//!   fallback must then still return the optimum (every line satisfied to 1e-12 m/s, clarabel's
//!   velocity within 1e-6 m/s). With concurrent *obstacle* lines RVO2's fallback cannot recover
//!   (it keeps them hard and fails on the same rounding); that limitation is pinned by the unit test
//!   `rounding_infeasible_concurrent_obstacle_lines_defeat_the_fallback_as_in_rvo2` and is not
//!   drawn here.
//! * Infeasible programs: half-planes whose normals surround a point, each missing it by a margin
//!   (no velocity satisfies them all), or a half-plane that excludes the whole speed disc; plus
//!   random extra agent lines and obstacle lines that are jointly feasible with the disc. Both
//!   solvers must report infeasibility. The fallback's minimiser is in general not unique (any point
//!   with the least largest violation solves the minimax program, and RVO2's `linearProgram3` picks
//!   one by its own rule), so the comparison is on the objective: the largest violation of the agent
//!   lines, which must agree within [`FALLBACK_AGREEMENT`] (1e-4 m/s). Both fallbacks must keep the
//!   obstacle lines and the speed disc.
//!
//! Programs where two lines are within 1e-3 rad of parallel are not drawn: RVO2's `linearProgram1`
//! treats lines with `|det| <= RVO_EPSILON` as parallel and may then return a point that violates
//! one of them by up to ~1e-5 m/s (pinned by the unit test
//! `nearly_parallel_lines_are_treated_as_parallel_as_rvo2_does`), which is RVO2's behaviour, not a
//! disagreement to average away.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::DVec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vrvo_vo::{ClarabelSolver, IncrementalLp, Line, VelocitySolver};

/// Agreement of the two optima on feasible programs (m/s).
const FEASIBLE_AGREEMENT: f64 = 1e-6;
/// Agreement of clarabel's unpolished interior-point optimum (m/s): the polish searches this far.
const RAW_AGREEMENT: f64 = 1e-4;
/// Agreement of the two fallbacks' largest agent-line violation on infeasible programs (m/s).
const FALLBACK_AGREEMENT: f64 = 1e-4;
/// How far a solution may violate a hard constraint (obstacle line or speed disc) (m/s).
const HARD_SLACK: f64 = 1e-6;
/// Minimum angle between any two line directions of a drawn program (rad).
const MIN_ANGLE: f64 = 1e-3;
const FEASIBLE_PROGRAMS: usize = 10_000;
const INFEASIBLE_PROGRAMS: usize = 2_000;
const CONCURRENT_PROGRAMS: usize = 1_000;
/// The unpolished clarabel optimum is compared on every `RAW_EVERY`-th feasible program.
const RAW_EVERY: usize = 4;

fn unit(angle: f64) -> DVec2 {
    DVec2::new(angle.cos(), angle.sin())
}

/// The line whose permitted half-plane is `{ v : n · v <= h }` for a unit outward normal `n`.
fn half_plane(n: DVec2, h: f64, rng: &mut ChaCha8Rng) -> Line {
    let direction = DVec2::new(-n.y, n.x);
    Line {
        point: h * n + rng.random_range(-2.0..2.0) * direction,
        direction,
    }
}

/// A line that admits `x` with slack `c >= 0` (passes through `x` when `c = 0`).
fn line_admitting(x: DVec2, c: f64, rng: &mut ChaCha8Rng) -> Line {
    let n = unit(rng.random_range(0.0..std::f64::consts::TAU));
    half_plane(n, n.dot(x) + c, rng)
}

fn random_in_disc(radius: f64, rng: &mut ChaCha8Rng) -> DVec2 {
    unit(rng.random_range(0.0..std::f64::consts::TAU)) * radius * rng.random::<f64>().sqrt()
}

fn well_separated(lines: &[Line]) -> bool {
    lines.iter().enumerate().all(|(i, a)| {
        lines[..i].iter().all(|b| {
            let s = a.direction.perp_dot(b.direction).abs();
            s > MIN_ANGLE.sin()
        })
    })
}

fn max_violation(lines: &[Line], v: DVec2) -> f64 {
    lines
        .iter()
        .map(|l| l.violation(v))
        .fold(f64::NEG_INFINITY, f64::max)
}

fn slack(rng: &mut ChaCha8Rng) -> f64 {
    if rng.random::<f64>() < 0.2 {
        0.0
    } else {
        rng.random_range(0.0..1.5)
    }
}

#[test]
fn both_solvers_find_the_same_optimum_on_10000_random_feasible_programs() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x0bca_2024);
    let (mut lp, mut cl) = (IncrementalLp::new(), ClarabelSolver::new());
    let mut raw = ClarabelSolver::new();
    raw.set_polish(false);
    let (mut worst_raw, mut raw_beyond) = (0.0_f64, 0);
    let mut worst = 0.0_f64;
    let mut active = 0;
    let mut done = 0;
    while done < FEASIBLE_PROGRAMS {
        let max_speed = rng.random_range(0.5..3.0);
        let x = random_in_disc(0.95 * max_speed, &mut rng);
        let m = rng.random_range(1..=20);
        let lines: Vec<Line> = (0..m)
            .map(|_| {
                let c = rng.random_range(0.0..1.5);
                line_admitting(x, c, &mut rng)
            })
            .collect();
        if !well_separated(&lines) {
            continue;
        }
        let pref = random_in_disc(2.0 * max_speed, &mut rng);
        let num_obstacle_lines = rng.random_range(0..=m);
        let a = lp
            .solve(&lines, num_obstacle_lines, max_speed, pref)
            .unwrap();
        let b = cl
            .solve(&lines, num_obstacle_lines, max_speed, pref)
            .unwrap();
        assert!(b.feasible, "program {done}: clarabel {b:?}");
        assert!(a.feasible, "program {done}: incremental {a:?}");
        let diff = (a.velocity - b.velocity).length();
        assert!(
            diff <= FEASIBLE_AGREEMENT,
            "program {done}: incremental {:?}, clarabel {:?}, |diff| {diff:.3e}",
            a.velocity,
            b.velocity
        );
        // clarabel's own interior-point optimum, before the polish, is the same point to ~sqrt(gap)
        // (checked on every RAW_EVERY-th program to keep the debug run short).
        if done % RAW_EVERY == 0 {
            let r = raw
                .solve(&lines, num_obstacle_lines, max_speed, pref)
                .unwrap();
            let raw_diff = (a.velocity - r.velocity).length();
            assert!(
                raw_diff <= RAW_AGREEMENT,
                "program {done}: unpolished |diff| {raw_diff:.3e}"
            );
            worst_raw = worst_raw.max(raw_diff);
            raw_beyond += usize::from(raw_diff > FEASIBLE_AGREEMENT);
        }
        // The incremental optimum is feasible to rounding.
        assert!(max_violation(&lines, a.velocity) <= 1e-12);
        assert!(a.velocity.length() <= max_speed * (1.0 + 1e-12));
        active += usize::from((a.velocity - pref).length() > 1e-9);
        worst = worst.max(diff);
        done += 1;
    }
    println!(
        "{FEASIBLE_PROGRAMS} feasible programs: worst |v_incremental - v_clarabel| = {worst:.3e} m/s; \
         {active} with the preferred velocity cut off; unpolished clarabel (every {RAW_EVERY}th \
         program): worst {worst_raw:.3e} m/s, {raw_beyond} beyond {FEASIBLE_AGREEMENT} m/s"
    );
    // Most programs must actually constrain the optimum, or the check would be vacuous.
    assert!(active > FEASIBLE_PROGRAMS / 2);
}

#[test]
fn exactly_concurrent_agent_lines_give_the_same_optimum_even_when_rounding_trips_the_lp() {
    let mut rng = ChaCha8Rng::seed_from_u64(0xc0c0_2024);
    let (mut lp, mut cl) = (IncrementalLp::new(), ClarabelSolver::new());
    let (mut done, mut rounding_infeasible, mut at_the_point) = (0, 0, 0);
    while done < CONCURRENT_PROGRAMS {
        let max_speed = rng.random_range(0.5..3.0);
        let x = random_in_disc(0.95 * max_speed, &mut rng);
        let m = rng.random_range(2..=20);
        let lines: Vec<Line> = (0..m)
            .map(|_| {
                let c = slack(&mut rng);
                line_admitting(x, c, &mut rng)
            })
            .collect();
        if !well_separated(&lines) {
            continue;
        }
        let pref = random_in_disc(2.0 * max_speed, &mut rng);
        let a = lp.solve(&lines, 0, max_speed, pref).unwrap();
        let b = cl.solve(&lines, 0, max_speed, pref).unwrap();
        assert!(b.feasible, "program {done}: clarabel {b:?}");
        let violation = max_violation(&lines, a.velocity);
        assert!(
            violation <= 1e-12,
            "program {done}: {a:?} violates a line by {violation:.3e}"
        );
        let diff = (a.velocity - b.velocity).length();
        assert!(
            diff <= FEASIBLE_AGREEMENT,
            "program {done}: {a:?} {b:?} |diff| {diff:.3e}"
        );
        rounding_infeasible += usize::from(!a.feasible);
        at_the_point += usize::from((a.velocity - x).length() < 1e-9);
        done += 1;
    }
    println!(
        "{CONCURRENT_PROGRAMS} concurrent programs: optimum at the common point in {at_the_point}, \
         reported infeasible through rounding in {rounding_infeasible}"
    );
    assert!(at_the_point > 0, "the degenerate case was never drawn");
}

#[test]
fn both_solvers_report_infeasibility_and_agree_on_the_least_largest_violation() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x1fea_51b1);
    let (mut lp, mut cl) = (IncrementalLp::new(), ClarabelSolver::new());
    let mut worst = 0.0_f64;
    let mut done = 0;
    while done < INFEASIBLE_PROGRAMS {
        let max_speed = rng.random_range(0.5..3.0);
        // Obstacle lines: jointly feasible with the disc around a point x_o.
        let x_o = random_in_disc(0.5 * max_speed, &mut rng);
        let num_obstacle_lines = rng.random_range(0..=3);
        let mut lines: Vec<Line> = (0..num_obstacle_lines)
            .map(|_| {
                let c = rng.random_range(0.1..1.0);
                line_admitting(x_o, c, &mut rng)
            })
            .collect();
        let mut agent_lines = Vec::new();
        if rng.random::<f64>() < 0.8 {
            // Normals that surround a point q, each half-plane missing q by a margin.
            let q = random_in_disc(max_speed, &mut rng);
            let k = rng.random_range(3..=6);
            let base = rng.random_range(0.0..std::f64::consts::TAU);
            let spread = std::f64::consts::TAU / k as f64;
            for i in 0..k {
                let n = unit(base + spread * (i as f64 + rng.random_range(-0.3..0.3)));
                let margin = rng.random_range(0.05..0.5);
                agent_lines.push(half_plane(n, n.dot(q) - margin, &mut rng));
            }
        } else {
            // A half-plane that excludes the whole speed disc.
            let n = unit(rng.random_range(0.0..std::f64::consts::TAU));
            agent_lines.push(half_plane(
                n,
                -max_speed - rng.random_range(0.05..1.0),
                &mut rng,
            ));
        }
        let extra = rng.random_range(0..=10);
        let y = random_in_disc(max_speed, &mut rng);
        for _ in 0..extra {
            let c = slack(&mut rng);
            agent_lines.push(line_admitting(y, c, &mut rng));
        }
        // Shuffle the agent lines so that the infeasible core is not always first.
        for i in (1..agent_lines.len()).rev() {
            let j = rng.random_range(0..=i);
            agent_lines.swap(i, j);
        }
        lines.extend(agent_lines);
        if !well_separated(&lines) {
            continue;
        }
        let pref = random_in_disc(2.0 * max_speed, &mut rng);
        let a = lp
            .solve(&lines, num_obstacle_lines, max_speed, pref)
            .unwrap();
        let b = cl
            .solve(&lines, num_obstacle_lines, max_speed, pref)
            .unwrap();
        assert!(!a.feasible && !b.feasible, "program {done}: {a:?} {b:?}");
        for s in [a, b] {
            let hard = max_violation(&lines[..num_obstacle_lines], s.velocity);
            assert!(
                num_obstacle_lines == 0 || hard <= HARD_SLACK,
                "program {done}: {hard:.3e}"
            );
            assert!(s.velocity.length() <= max_speed + HARD_SLACK);
        }
        let da = max_violation(&lines[num_obstacle_lines..], a.velocity);
        let db = max_violation(&lines[num_obstacle_lines..], b.velocity);
        assert!(da > 0.0 && db > 0.0);
        assert!(
            (da - db).abs() <= FALLBACK_AGREEMENT,
            "program {done}: largest violation incremental {da:.6e}, clarabel {db:.6e}"
        );
        worst = worst.max((da - db).abs());
        done += 1;
    }
    println!(
        "{INFEASIBLE_PROGRAMS} infeasible programs: worst |largest violation difference| = {worst:.3e} m/s"
    );
}

#[test]
fn clarabel_rebuilds_when_the_number_of_lines_changes_and_reuses_otherwise() {
    // Alternate line counts and repeat a size; the answers must not depend on the history.
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut fresh_each_time = Vec::new();
    let mut programs = Vec::new();
    for m in [3, 3, 5, 3, 5, 5, 1] {
        let x = random_in_disc(1.0, &mut rng);
        let lines: Vec<Line> = (0..m)
            .map(|_| {
                let c = rng.random_range(0.0..0.5);
                line_admitting(x, c, &mut rng)
            })
            .collect();
        let pref = random_in_disc(3.0, &mut rng);
        fresh_each_time.push(ClarabelSolver::new().solve(&lines, 0, 2.0, pref).unwrap());
        programs.push((lines, pref));
    }
    let mut reused = ClarabelSolver::new();
    for ((lines, pref), fresh) in programs.iter().zip(&fresh_each_time) {
        let s = reused.solve(lines, 0, 2.0, *pref).unwrap();
        assert!((s.velocity - fresh.velocity).length() <= FEASIBLE_AGREEMENT);
        assert_eq!(s.feasible, fresh.feasible);
    }
}
