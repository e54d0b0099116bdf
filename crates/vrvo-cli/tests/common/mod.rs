//! Recordings shared by the integration tests.

#![allow(dead_code)]

use std::process::{Child, ExitStatus};
use std::time::{Duration, Instant};

use vrvo_cli::{
    AgentFrame, AgentId, AgentInfo, Collision, DVec2, Frame, Mode, MovingObstacleFrame, Other,
    Recording,
};

/// A fresh, empty directory for one test (`vrvo-cli-test-<test>-<random>` in the system's
/// temporary directory), removed with its content when dropped, whether the test passed or not.
pub fn fresh_dir(test: &str) -> TestDir {
    TestDir(
        tempfile::Builder::new()
            .prefix(&format!("vrvo-cli-test-{test}-"))
            .tempdir()
            .unwrap(),
    )
}

/// The directory of [`fresh_dir`], used as a `Path`.
pub struct TestDir(tempfile::TempDir);

impl std::ops::Deref for TestDir {
    type Target = std::path::Path;

    fn deref(&self) -> &std::path::Path {
        self.0.path()
    }
}

impl AsRef<std::path::Path> for TestDir {
    fn as_ref(&self) -> &std::path::Path {
        self.0.path()
    }
}

/// How long a test waits for a process or an event before it fails: minutes, far beyond what the
/// awaited thing takes on a loaded machine, so that it only ends a test that hangs. The waits
/// below return as soon as what they wait for has happened.
pub const WATCHDOG: Duration = Duration::from_secs(600);

/// Waits for `child` at most `limit`; kills it and fails, naming `what`, if it takes longer.
pub fn wait_or_kill(child: &mut Child, limit: Duration, what: &str) -> ExitStatus {
    let since = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if since.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what} took more than {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Polls `done` until it holds, for at most `limit`; returns whether it held.
pub fn eventually(limit: Duration, mut done: impl FnMut() -> bool) -> bool {
    let since = Instant::now();
    loop {
        if done() {
            return true;
        }
        if since.elapsed() > limit {
            return false;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Whether `dir` holds a temporary file of the streamed output `name` (`.<name>.<random>.tmp`,
/// as the atomic writers create them) with at least `bytes` bytes written to it.
pub fn streaming(dir: &std::path::Path, name: &str, bytes: u64) -> bool {
    let prefix = format!(".{name}.");
    std::fs::read_dir(dir).unwrap().flatten().any(|e| {
        let file = e.file_name().to_string_lossy().into_owned();
        file.starts_with(&prefix)
            && file.ends_with(".tmp")
            && e.metadata().is_ok_and(|m| m.len() >= bytes)
    })
}

/// The names of the files in `dir`, sorted.
pub fn file_names(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

pub fn info(id: usize, radius: f64, start: DVec2, goal: DVec2, colour: usize) -> AgentInfo {
    AgentInfo {
        id,
        radius,
        start,
        goal,
        colour,
    }
}

pub fn at(id: usize, position: DVec2, velocity: DVec2) -> AgentFrame {
    AgentFrame {
        id,
        position,
        velocity,
        heading: velocity.y.atan2(velocity.x),
        cell: None,
        mode: None,
    }
}

pub fn empty_recording() -> Recording {
    Recording {
        scenario: "empty".into(),
        planner: "vrvo".into(),
        dynamics: "single_integrator".into(),
        dt: 0.1,
        obstacles: vec![],
        agents: vec![],
        frames: vec![],
        collisions: vec![],
    }
}

/// Three agents on straight lines at constant velocity, `frames` frames of `dt` = 0.1 s: agent 0
/// from (-4, 0) to the east at 1 m/s, agent 1 from (4, 1) to the west at 1 m/s, agent 2 from
/// (0, -3) to the north at 0.5 m/s; radii 0.5, 0.4, 0.3; colours 0, 1, 2. A square obstacle at
/// (1..2, -2..-1), a moving obstacle going from (-3, 3) east, cells around each agent and modes.
pub fn three_agents(frames: usize) -> Recording {
    let dt = 0.1;
    let starts = [
        DVec2::new(-4.0, 0.0),
        DVec2::new(4.0, 1.0),
        DVec2::new(0.0, -3.0),
    ];
    let velocities = [
        DVec2::new(1.0, 0.0),
        DVec2::new(-1.0, 0.0),
        DVec2::new(0.0, 0.5),
    ];
    let radii = [0.5, 0.4, 0.3];
    let goals = [
        DVec2::new(4.0, 0.0),
        DVec2::new(-4.0, 1.0),
        DVec2::new(0.0, 3.0),
    ];
    let agents = (0..3)
        .map(|i| info(i, radii[i], starts[i], goals[i], i))
        .collect();
    let frames = (0..frames)
        .map(|k| {
            let t = k as f64 * dt;
            Frame {
                step: k as u64,
                time: t,
                agents: (0..3)
                    .map(|i| {
                        let p = starts[i] + velocities[i] * t;
                        AgentFrame {
                            cell: Some(vec![
                                p + DVec2::new(-1.0, -1.0),
                                p + DVec2::new(1.0, -1.0),
                                p + DVec2::new(1.0, 1.0),
                                p + DVec2::new(-1.0, 1.0),
                            ]),
                            mode: Some(if i == 2 && k > 3 {
                                Mode::Hold
                            } else {
                                Mode::Default
                            }),
                            ..at(i, p, velocities[i])
                        }
                    })
                    .collect(),
                moving_obstacles: vec![MovingObstacleFrame {
                    position: DVec2::new(-3.0 + 0.8 * t, 3.0),
                    radius: 0.3,
                }],
            }
        })
        .collect();
    Recording {
        scenario: "three".into(),
        planner: "vrvo".into(),
        dynamics: "single_integrator".into(),
        dt,
        obstacles: vec![vec![
            DVec2::new(1.0, -2.0),
            DVec2::new(2.0, -2.0),
            DVec2::new(2.0, -1.0),
            DVec2::new(1.0, -1.0),
        ]],
        agents,
        frames,
        collisions: vec![],
    }
}

/// A collision of agent `agent` with agent `other` at `position`.
pub fn collision(step: u64, agent: usize, other: usize, position: DVec2) -> Collision {
    Collision {
        step,
        time: step as f64 * 0.1,
        agent,
        other: Other::Agent(AgentId(other as u64)),
        position,
        clearance: -0.02,
    }
}

/// `2nd`, `3rd`, `12th`, `21st`: how a thinned replay names its step.
pub fn ordinal(n: u64) -> String {
    let suffix = match (n % 10, n % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{n}{suffix}")
}
