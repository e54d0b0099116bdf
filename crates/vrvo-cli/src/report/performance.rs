//! The performance experiments of `vrvo report`: the paper's scalability runs (5 to 70 agents)
//! and the large crowds (100 to 100,000 agents).

use std::time::Instant;

use vrvo_scenario::{PlannerKind, Scenario};
use vrvo_sim::World;

use super::Ctx;
use crate::app::CliError;
use crate::{write_line_chart, Series};

/// The scaling crowd and its world (defined in `vrvo-sim`, shared with the benches).
pub use vrvo_sim::{crowd, crowd_world};

/// The circle radius for `n` agents: the paper data's radii at 4, 10, 25 and 70 agents, linear in
/// between (m).
pub fn circle_radius(n: usize) -> f64 {
    let known = [(4.0, 2.0), (10.0, 3.0), (25.0, 5.0), (70.0, 8.0)];
    let x = n as f64;
    if x <= known[0].0 {
        return known[0].1;
    }
    for w in known.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        if x <= x1 {
            return y0 + (y1 - y0) * (x - x0) / (x1 - x0);
        }
    }
    8.0 * x / 70.0
}

fn circle_scenario(n: usize, planner: PlannerKind, steps: u64) -> Result<Scenario, CliError> {
    let text = format!(
        "name = \"circle-{n}\"\ndt = 0.1\nmax_steps = {steps}\n[defaults]\nplanner = \"{planner}\"\n[[generators]]\nkind = \"circle\"\ncount = {n}\ncircle_radius = {}\n",
        circle_radius(n)
    );
    Ok(Scenario::from_toml_str(&text, "report")?)
}

pub(super) struct ScalingRow {
    pub(super) n: usize,
    pub(super) vrvo: f64,
    pub(super) orca: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

/// The paper's scalability experiment: planning time per agent-step on circles of 5 to 70 agents,
/// V-RVO and ORCA alternating in the same run, median of the repeats.
pub(super) fn scalability(ctx: &mut Ctx<'_>) -> Result<Vec<ScalingRow>, CliError> {
    ctx.begin("scalability, 5 to 70 agents");
    let sizes: Vec<usize> = if ctx.opts.quick {
        vec![5, 25, 70]
    } else {
        (1..=14).map(|k| 5 * k).collect()
    };
    let (repeats, steps) = if ctx.opts.quick { (1, 100) } else { (3, 300) };
    let mut rows = Vec::new();
    for n in sizes {
        let (mut v, mut o) = (Vec::new(), Vec::new());
        for _ in 0..repeats {
            for (planner, out) in [(PlannerKind::Vrvo, &mut v), (PlannerKind::Orca, &mut o)] {
                let s = circle_scenario(n, planner, steps)?;
                let mut w = World::from_scenario(&s, 1)?;
                out.push(w.run(steps)?.us_per_agent_step);
            }
        }
        rows.push(ScalingRow {
            n,
            vrvo: median(v),
            orca: median(o),
        });
    }
    let chart = |f: fn(&ScalingRow) -> f64| rows.iter().map(|r| (r.n as f64, f(r))).collect();
    write_line_chart(
        ctx.figures.join("scalability.svg"),
        "Planning time per agent, antipodal circles",
        "agents",
        "µs per agent-step",
        &[
            Series {
                name: "V-RVO".into(),
                points: chart(|r| r.vrvo),
            },
            Series {
                name: "ORCA".into(),
                points: chart(|r| r.orca),
            },
        ],
    )?;
    Ok(rows)
}

pub(super) struct CrowdRow {
    pub(super) n: usize,
    pub(super) planner: PlannerKind,
    pub(super) threads: usize,
    pub(super) step_us: f64,
    pub(super) plan_us: f64,
}

/// How many steps of the scaling crowd are timed, after its first [`CROWD_START_STEPS`].
pub(super) const CROWD_STEPS: usize = 5;

pub(super) fn crowd_scaling(ctx: &mut Ctx<'_>) -> Result<Vec<CrowdRow>, CliError> {
    ctx.begin("large-crowd scaling");
    let sizes: &[usize] = if ctx.opts.quick {
        &[100, 1_000]
    } else {
        &[100, 1_000, 10_000, 100_000]
    };
    let mut rows = Vec::new();
    for &n in sizes {
        for planner in [PlannerKind::Vrvo, PlannerKind::Orca] {
            for threads in [1, 2] {
                // The same steps at every size: the crowd's load changes as agents arrive, so
                // per-agent costs compare only over the same steps.
                let mut w = crowd_world(n, planner, threads)?;
                let before = w.metrics();
                let t = Instant::now();
                for _ in 0..CROWD_STEPS {
                    w.step()?;
                }
                let step_us = t.elapsed().as_secs_f64() * 1e6 / (n * CROWD_STEPS) as f64;
                let after = w.metrics();
                // Planning time of the timed steps only.
                let plan_us = (after.us_per_agent_step * (after.steps as f64)
                    - before.us_per_agent_step * (before.steps as f64))
                    / CROWD_STEPS as f64;
                rows.push(CrowdRow {
                    n,
                    planner,
                    threads,
                    step_us,
                    plan_us,
                });
                (ctx.log)(&format!(
                    "  {n} {planner} {threads}t: {step_us:.2} µs per agent-step"
                ));
            }
        }
    }
    Ok(rows)
}
