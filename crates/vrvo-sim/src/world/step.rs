//! One step of the world: its stages in order (plan, move, check, record), and the helpers they
//! share.

use super::*;
use vrvo_dynamics::{AcceleratedDrive, Dynamics as _};

impl World {
    /// Advances the world by one step of `dt` (see the type docs for the order).
    ///
    /// With more than one thread, the whole step runs inside the pool, so that its parallel
    /// stages hand the pool one job per step, not one per stage: rayon's queue allocates a block
    /// per 63 jobs handed to it, and this is the step's only allocation in the steady state.
    pub fn step(&mut self) -> Result<(), SimError> {
        match self.pool.clone() {
            Some(pool) => pool.install(|| self.step_stages()),
            None => self.step_stages(),
        }
    }

    /// [`World::step`], in the calling thread or a pool thread.
    fn step_stages(&mut self) -> Result<(), SimError> {
        self.ensure_guides()?;
        let dt = self.config.dt;
        let params = self.deadlock.as_ref().map(|r| *r.params());

        // Plan, every agent from the same frozen state.
        let frozen = &mut self.frozen;
        let shared_pool = self.pool.clone();
        let pool = shared_pool.as_deref();
        frozen.refill(
            pool,
            &mut self.agents,
            &self.scene.moving,
            dt,
            params.as_ref(),
        );
        let frozen = &self.frozen;
        self.index.build(frozen, pool);
        let frame = plan::Frame {
            frozen,
            index: &self.index,
            obstacles: &self.scene.obstacles,
            dt,
            keep_chosen: self.deadlock.is_some(),
            sensing: self.sensing.as_ref().map(|(e, seed)| (e, *seed, self.step)),
            deadlock: params.unwrap_or_default(),
        };
        // Without deadlock resolution nothing changes a command between planning and moving, so
        // each agent moves in the same pass as it plans (one visit of its memory, not two).
        let resolving = self.deadlock.is_some();
        let n = self.agents.len();
        let moved = self.motions.slots(n);
        let failed = AtomicBool::new(false);
        for_each_with(pool, &mut self.agents, moved, |i, a, m| {
            plan::plan_agent(i, a, &frame);
            if !resolving && a.error.is_none() {
                move_agent(a, dt, m);
            }
            note_error(a, &failed);
        });
        first_error(&mut self.agents, &failed)?;

        // Deadlock resolution: after planning, before moving. Held agents brake, swapping agents
        // take the swap's command; the monitor below checks every motion as before.
        let scene = &mut self.scene;
        scene.motions.clear();
        scene
            .motions
            .extend(scene.moving.iter().map(|m| m.motion(dt)));
        if resolving {
            self.resolve_deadlocks()?;
            let moved = self.motions.slots(n);
            for_each_with(pool, &mut self.agents, moved, |_, a, m| {
                move_agent(a, dt, m);
                note_error(a, &failed);
            });
            first_error(&mut self.agents, &failed)?;
        }

        // Check the whole step, and advance each agent once its own checks are done (the others
        // are checked against the frozen state and the step's motions, not against it).
        let end_time = self.time + dt;
        let tol = self.config.goal_tolerance;
        let frame = self.config.monitor.then_some(checks::Frame {
            frozen: &self.frozen,
            index: &self.index,
            scene: &self.scene,
        });
        let then = |a: &mut Agent| advance(a, end_time, tol);
        self.motions
            .check_all(pool, &mut self.agents, frame, &mut self.log.step, then);
        self.log.record(self.step, self.time, &mut self.agents);
        if let Some(p) = params {
            deadlock::observe_progress(&mut self.agents, &self.frozen, tol, &p);
        }
        for (m, motion) in self.scene.moving.iter_mut().zip(&self.scene.motions) {
            m.advance(motion, dt);
        }
        self.step += 1;
        self.time = self.step as f64 * dt;
        Ok(())
    }
}

/// Step 4 for one agent: its exact motion over the step of `dt` (s) under its command, also
/// written to `moved` for the monitor.
fn move_agent(a: &mut Agent, dt: f64, moved: &mut checks::Moved) {
    let state = KinematicState::with_heading(a.position, a.velocity, a.heading)
        .with_angular_speed(a.angular_speed);
    let limits = Limits {
        max_speed: a.spec.max_speed,
        max_accel: a.spec.max_accel,
    };
    let motion = match a.spec.drive_acceleration() {
        Some(acceleration) => {
            AcceleratedDrive { acceleration }.motion(&state, &a.command, &limits, dt)
        }
        None => a.spec.dynamics.motion(&state, &a.command, &limits, dt),
    };
    match motion {
        Ok(m) => {
            a.motion = m;
            *moved = checks::Moved::new(m, a.spec.radius);
        }
        Err(source) => {
            a.error = Some(SimError::Dynamics {
                agent: a.id.0,
                source,
            })
        }
    }
}

/// Step 6 for one agent: it moves to the end of its motion (arriving at `end_time` s if that is
/// within `tol` m of its goal).
fn advance(a: &mut Agent, end_time: f64, tol: f64) {
    let end = a.motion.end_state();
    a.path_length += path_length(&a.motion);
    a.position = end.position;
    a.velocity = end.velocity;
    a.angular_speed = end.angular_speed;
    if a.spec.dynamics == vrvo_dynamics::DynamicsKind::DifferentialDrive
        || end.velocity != DVec2::ZERO
    {
        a.heading = end.heading;
    }
    if a.arrived_at.is_none() && a.position.distance(a.spec.goal) <= tol {
        a.arrived_at = Some(end_time);
    }
}

/// Runs `f` on every agent with its index and its slot of `slots` (one per agent), on the pool's
/// threads when there is one: each parallel stage of a step is one such pass.
pub(super) fn for_each_with<T: Send>(
    pool: Option<&rayon::ThreadPool>,
    agents: &mut [Agent],
    slots: &mut [T],
    f: impl Fn(usize, &mut Agent, &mut T) + Send + Sync,
) {
    use rayon::prelude::*;
    match pool {
        Some(pool) => pool.install(|| {
            (agents, slots)
                .into_par_iter()
                .enumerate()
                .for_each(|(i, (a, t))| f(i, a, t))
        }),
        None => agents
            .iter_mut()
            .zip(slots)
            .enumerate()
            .for_each(|(i, (a, t))| f(i, a, t)),
    }
}

/// `v` with one slot per agent (`n`), each to be overwritten by the next pass: the buffer keeps
/// its memory from step to step; `pad` fills the slots of agents added since the last step.
pub(super) fn slots<T: Clone>(v: &mut Vec<T>, n: usize, pad: T) -> &mut [T] {
    v.resize(n, pad);
    v
}

/// Notes in `failed` whether agent `a` met an error in this pass, so that the serial search of
/// [`first_error`] runs only when one did (it would otherwise read every agent once more).
fn note_error(a: &Agent, failed: &AtomicBool) {
    if a.error.is_some() {
        failed.store(true, Ordering::Relaxed);
    }
}

/// The first error an agent met in the last stage (when `failed` says one did), taken out of it.
fn first_error(agents: &mut [Agent], failed: &AtomicBool) -> Result<(), SimError> {
    if !failed.load(Ordering::Relaxed) {
        return Ok(());
    }
    match agents.iter_mut().find_map(|a| a.error.take()) {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// The length of the path of a motion (m): exact for the straight motions (constant velocity, and
/// braking, which never turns back), from 16 chords for constant acceleration.
pub(super) fn path_length(m: &StepMotion) -> f64 {
    match *m {
        StepMotion::Linear {
            velocity, duration, ..
        } => return velocity.length() * duration,
        StepMotion::Braking { start, .. } => return m.end_state().position.distance(start),
        StepMotion::Arc {
            speed, duration, ..
        } => return speed.abs() * duration,
        _ => {}
    }
    let mut prev = m.position_at(0.0);
    m.sample_positions(16).skip(1).fold(0.0, |sum, p| {
        let d = p.distance(prev);
        prev = p;
        sum + d
    })
}
