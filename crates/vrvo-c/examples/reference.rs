//! The examples' scenarios through the Rust API (`vrvo_sim::rvo2::Simulator`), checked against a
//! C or C++ example's output on standard input: `reference SCENARIO PLANNER < output`, where
//! SCENARIO is `circle`, `blocks` (the C examples, doubles) or `roadmap` (the C++ example, floats
//! as RVO2's API has them) and PLANNER `orca`, `vrvo` or `bvc`. Exits 0 when every printed number
//! equals the Rust run's (bit for bit: the C programs print every digit), else 1 with the first
//! difference. Run by `crates/vrvo-c/examples/check`.

use std::io::Read;
use std::process::ExitCode;

use vrvo_sim::rvo2::{AgentParams, Engine, Rvo2Error, Simulator};
use vrvo_sim::DVec2;

const STEPS: usize = 100;
const SIGNS: [[f64; 2]; 4] = [[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]];

fn params(radius: f64, horizon: f64) -> AgentParams {
    AgentParams {
        neighbor_dist: 15.0,
        max_neighbors: 10,
        time_horizon: horizon,
        time_horizon_obst: horizon,
        radius,
        max_speed: 2.0,
        velocity: DVec2::ZERO,
    }
}

/// common.h's `towards`: to the goal at 1 m/s, slower within 1 m.
fn towards(p: DVec2, goal: DVec2) -> DVec2 {
    let v = goal - p;
    let length = (v.x * v.x + v.y * v.y).sqrt();
    if length > 1.0 {
        v * (1.0 / length)
    } else {
        v
    }
}

/// Each step's printed numbers: the time, then every agent's x and y.
type Rows = Vec<Vec<f64>>;

/// A scenario: its run with a planner.
type Scenario = fn(Engine) -> Result<Rows, Rvo2Error>;

fn row(sim: &Simulator, as_float: bool) -> Result<Vec<f64>, Rvo2Error> {
    let round = |x: f64| if as_float { f64::from(x as f32) } else { x };
    let mut out = vec![round(sim.global_time())];
    for i in 0..sim.num_agents() {
        let p = sim.agent_position(i)?;
        out.extend([round(p.x), round(p.y)]);
    }
    Ok(out)
}

fn steer(sim: &mut Simulator, goals: &[DVec2]) -> Result<Rows, Rvo2Error> {
    let mut rows = Vec::new();
    for _ in 0..STEPS {
        for (i, &g) in goals.iter().enumerate() {
            let p = sim.agent_position(i)?;
            sim.set_agent_pref_velocity(i, towards(p, g))?;
        }
        sim.do_step()?;
        rows.push(row(sim, false)?);
    }
    Ok(rows)
}

/// circle.c.
fn circle(engine: Engine) -> Result<Rows, Rvo2Error> {
    let mut sim = Simulator::with_defaults(0.25, params(1.5, 10.0))?;
    sim.set_default_planner(engine);
    let mut goals = Vec::new();
    for i in 0..24 {
        let angle = i as f64 * 2.0 * std::f64::consts::PI / 24.0;
        let p = DVec2::new(20.0 * angle.cos(), 20.0 * angle.sin());
        sim.add_agent(p)?;
        goals.push(-p);
    }
    steer(&mut sim, &goals)
}

/// The four blocks of blocks.c and roadmap.cpp, counter-clockwise.
fn blocks(sim: &mut Simulator) -> Result<(), Rvo2Error> {
    for [sx, sy] in SIGNS {
        let (x0, x1, y0, y1) = (sx * 4.0, sx * 20.0, sy * 4.0, sy * 20.0);
        let mut square = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)].map(|(x, y)| DVec2::new(x, y));
        if sx * sy < 0.0 {
            square.swap(1, 3);
        }
        sim.add_obstacle(&square)?;
    }
    sim.process_obstacles()
}

/// The sixteen agents of blocks.c and roadmap.cpp and their goals.
fn corners(sim: &mut Simulator) -> Result<Vec<DVec2>, Rvo2Error> {
    let mut goals = Vec::new();
    for [sx, sy] in SIGNS {
        for k in 0..4 {
            let (dx, dy) = (f64::from(k % 2) * 4.0, f64::from(k / 2) * 4.0);
            sim.add_agent(DVec2::new(sx * (30.0 + dx), sy * (30.0 + dy)))?;
            goals.push(DVec2::new(-sx * 30.0, -sy * 30.0));
        }
    }
    Ok(goals)
}

/// blocks.c.
fn blocks_scenario(engine: Engine) -> Result<Rows, Rvo2Error> {
    let mut sim = Simulator::with_defaults(0.25, params(1.0, 5.0))?;
    sim.set_default_planner(engine);
    let goals = corners(&mut sim)?;
    blocks(&mut sim)?;
    steer(&mut sim, &goals)
}

/// A float vector, as RVO::Vector2.
type F2 = [f32; 2];

fn f2(v: DVec2) -> F2 {
    [v.x as f32, v.y as f32]
}

fn d2(v: F2) -> DVec2 {
    DVec2::new(f64::from(v[0]), f64::from(v[1]))
}

fn sub(a: F2, b: F2) -> F2 {
    [a[0] - b[0], a[1] - b[1]]
}

fn abs_sq(v: F2) -> f32 {
    v[0] * v[0] + v[1] * v[1]
}

/// roadmap.cpp's `target`, in floats.
fn target(sim: &Simulator, i: usize, goal: F2, roadmap: &[F2]) -> Result<F2, Rvo2Error> {
    let p = f2(sim.agent_position(i)?);
    let radius = f64::from(sim.agent_params(i)?.radius as f32);
    if sim.query_visibility(d2(p), d2(goal), radius)? {
        return Ok(goal);
    }
    let (mut best, mut shortest) = (p, -1.0f32);
    for &r in roadmap {
        if !sim.query_visibility(d2(p), d2(r), radius)? {
            continue;
        }
        let way = abs_sq(sub(r, p)).sqrt() + abs_sq(sub(goal, r)).sqrt();
        if shortest < 0.0 || way < shortest {
            (shortest, best) = (way, r);
        }
    }
    Ok(best)
}

/// roadmap.cpp.
fn roadmap(engine: Engine) -> Result<Rows, Rvo2Error> {
    let mut sim = Simulator::new();
    sim.set_time_step(0.25)?;
    sim.set_agent_defaults(params(1.0, 5.0))?;
    sim.set_default_planner(engine);
    let goals: Vec<F2> = corners(&mut sim)?.into_iter().map(f2).collect();
    blocks(&mut sim)?;
    let points = [
        [0.0, 0.0],
        [24.0, 0.0],
        [0.0, 24.0],
        [-24.0, 0.0],
        [0.0, -24.0],
    ];
    let mut rows = Vec::new();
    for _ in 0..STEPS {
        for (i, &g) in goals.iter().enumerate() {
            let mut v = sub(target(&sim, i, g, &points)?, f2(sim.agent_position(i)?));
            if abs_sq(v) > 1.0 {
                let inverse = 1.0 / abs_sq(v).sqrt();
                v = [v[0] * inverse, v[1] * inverse];
            }
            sim.set_agent_pref_velocity(i, d2(v))?;
        }
        sim.do_step()?;
        rows.push(row(&sim, true)?);
    }
    Ok(rows)
}

/// The first difference between the printed rows and the Rust run's, if any.
fn compare(printed: &str, expected: &Rows, as_float: bool) -> Result<(), String> {
    let lines: Vec<&str> = printed.lines().collect();
    if lines.len() != expected.len() {
        return Err(format!(
            "{} lines printed, {} expected",
            lines.len(),
            expected.len()
        ));
    }
    for (step, (line, want)) in lines.iter().zip(expected).enumerate() {
        let got: Result<Vec<f64>, _> = line
            .split_whitespace()
            .map(|t| {
                if as_float {
                    t.parse::<f32>().map(f64::from)
                } else {
                    t.parse::<f64>()
                }
            })
            .collect();
        let got = got.map_err(|e| format!("step {}: {e}", step + 1))?;
        if got.len() != want.len() {
            return Err(format!(
                "step {}: {} numbers, {} expected",
                step + 1,
                got.len(),
                want.len()
            ));
        }
        if let Some(k) = (0..got.len()).find(|&k| got[k] != want[k]) {
            return Err(format!(
                "step {}, number {k}: printed {}, Rust {}",
                step + 1,
                got[k],
                want[k]
            ));
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(scenario), Some(planner)) = (args.first(), args.get(1)) else {
        eprintln!("usage: reference circle|blocks|roadmap orca|vrvo|bvc < output");
        return ExitCode::from(2);
    };
    let scenarios: [(&str, Scenario); 3] = [
        ("circle", circle),
        ("blocks", blocks_scenario),
        ("roadmap", roadmap),
    ];
    let Some(&(_, scene)) = scenarios.iter().find(|(name, _)| name == scenario) else {
        eprintln!("unknown scenario `{scenario}`, expected circle, blocks or roadmap");
        return ExitCode::from(2);
    };
    let run = Engine::parse(planner).and_then(scene);
    let mut printed = String::new();
    let checked = match (run, std::io::stdin().read_to_string(&mut printed)) {
        (Ok(rows), Ok(_)) => compare(&printed, &rows, scenario == "roadmap"),
        (Err(e), _) => Err(format!("the Rust run failed: {e}")),
        (_, Err(e)) => Err(format!("cannot read the output: {e}")),
    };
    match checked {
        Ok(()) => {
            println!("{scenario} {planner}: {STEPS} steps, every position equal to the Rust API's");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("{scenario} {planner}: {e}");
            ExitCode::FAILURE
        }
    }
}
