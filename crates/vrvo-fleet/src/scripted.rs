//! A scenario's scripted moving obstacles, as every process of a fleet knows them: each node and
//! the monitor run the same script (`vrvo_sim::MovingObstacleState`) on the fleet clock, so all
//! see an obstacle where the world would at the same step. A real deployment would sense them;
//! here they are known exactly.

use vrvo_dynamics::StepMotion;
use vrvo_planner::MovingObstacle;
use vrvo_scenario::MovingObstacleSpec;
use vrvo_sim::{MovingObstacleState, SimError};

use crate::MovingObstacleSource;

/// The moving obstacles at some step of the fleet clock.
#[derive(Debug, Clone)]
pub struct ScriptedObstacles {
    dt: f64,
    start: Vec<MovingObstacleState>,
    now: Vec<MovingObstacleState>,
    step: u64,
}

impl ScriptedObstacles {
    /// The obstacles of `specs` at step 0, stepped by `dt` (s). Errors as the world does for an
    /// obstacle it refuses.
    pub fn new(specs: &[MovingObstacleSpec], dt: f64) -> Result<Self, SimError> {
        let start = specs
            .iter()
            .map(|s| MovingObstacleState::new(s.clone()))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            dt,
            now: start.clone(),
            start,
            step: 0,
        })
    }

    /// None.
    pub fn none(dt: f64) -> Self {
        Self {
            dt,
            start: Vec::new(),
            now: Vec::new(),
            step: 0,
        }
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.start.is_empty()
    }

    /// Moves the script to the start of step `step` (from step 0 again if `step` is earlier).
    pub fn seek(&mut self, step: u64) {
        if step < self.step {
            self.now.clone_from(&self.start);
            self.step = 0;
        }
        while self.step < step {
            for o in &mut self.now {
                let m = o.motion(self.dt);
                o.advance(&m, self.dt);
            }
            self.step += 1;
        }
    }

    /// The obstacles at the start of the current step, as planners take them.
    pub fn planner_inputs(&self, out: &mut Vec<MovingObstacle>) {
        out.clear();
        out.extend(self.now.iter().map(|m| MovingObstacle {
            position: m.position,
            velocity: m.velocity,
            radius: m.spec.radius,
            max_accel: m.spec.max_accel,
        }));
    }

    /// Each obstacle's motion over the current step and its radius (m).
    pub fn motions(&self) -> impl Iterator<Item = (StepMotion, f64)> + '_ {
        self.now.iter().map(|m| (m.motion(self.dt), m.spec.radius))
    }
}

impl MovingObstacleSource for ScriptedObstacles {
    fn at_tick(&mut self, tick: u64, out: &mut Vec<MovingObstacle>) {
        self.seek(tick);
        self.planner_inputs(out);
    }
}
