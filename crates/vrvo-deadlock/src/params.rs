//! The parameters of deadlock detection and resolution, with their defaults.

use serde::{Deserialize, Serialize};

use crate::{DeadlockError, YieldParams};

/// How an agent with deadlock resolution on gets out of a deadlock.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Resolution {
    /// Nothing: the flag has no effect for these agents.
    Off,
    /// Yielding ([`crate::yield_goal`]): stuck agents ask for way and agents in their way plan
    /// towards goals moved aside. Only goals change, so the planner's guarantees hold as they are.
    Yield,
    /// The paper's Algorithm 2: detection, hold sets and swaps ([`crate::Resolver`]), commands
    /// that override the planner's.
    Swap,
    /// Both: yielding clears the way where there is room beside it, and swaps trade places where
    /// there is none (the paper's Fig. 4: a row of agents closing a corridor).
    YieldAndSwap,
}

impl Resolution {
    /// Whether agents yield ([`Resolution::Yield`] or [`Resolution::YieldAndSwap`]).
    pub fn yields(self) -> bool {
        matches!(self, Resolution::Yield | Resolution::YieldAndSwap)
    }

    /// Whether agents swap ([`Resolution::Swap`] or [`Resolution::YieldAndSwap`]).
    pub fn swaps(self) -> bool {
        matches!(self, Resolution::Swap | Resolution::YieldAndSwap)
    }

    /// This resolution for agents that cannot swap (acceleration-limited differential drives: a
    /// swap's legs change speed at once): [`Resolution::Swap`] becomes [`Resolution::Off`],
    /// [`Resolution::YieldAndSwap`] becomes [`Resolution::Yield`].
    pub fn without_swaps(self) -> Self {
        match self {
            Resolution::Swap => Resolution::Off,
            Resolution::YieldAndSwap => Resolution::Yield,
            r => r,
        }
    }
}

/// How detection tests that an agent is not getting anywhere (Algorithm 2, line 1:
/// `|v_i| <= eps_v`), over a window of steps (`detect_steps`, or `progress_steps` for the progress
/// test) in which it is never within `eps_p` of its goal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum SpeedTest {
    /// The paper's test: speed at most `eps_v` in every step of the window.
    Instantaneous,
    /// The mean velocity over the window: the distance between the positions at its two ends,
    /// over its duration, at most `eps_v`.
    WindowMean,
    /// Progress towards the goal over a window of `progress_steps`: the agent got closer to its
    /// goal during the window than it had been before it (in this stretch away from the goal) by
    /// at most `eps_v` times the window's duration. Measured, V-RVO agents blocked by arrived neighbours rarely come to rest: they
    /// oscillate in place (single integrators at up to full speed; `docs/results.md`, section
    /// "Deadlock resolution"), which neither speed test sees, while their
    /// distance to the goal stops improving.
    #[default]
    NoProgress,
}

/// Parameters of the [`crate::Resolver`]. The paper gives none of them; the defaults are ours,
/// chosen for the paper's agents (radius 0.25 m, 2 m/s, 1 m/s², 0.1 s steps).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DeadlockParams {
    /// `eps_p` of Algorithm 2 (m): an agent within this distance of its goal is never deadlocked.
    /// Default 0.05 m, the simulator's default goal tolerance (the simulator passes its own).
    pub eps_p: f64,
    /// `eps_v` of Algorithm 2 (m/s): the speed (or mean speed, or rate of progress towards the
    /// goal; see [`SpeedTest`]) above which an agent is not deadlocked. A swap partner must be at
    /// most this fast. Default 0.05 m/s.
    pub eps_v: f64,
    /// An agent is "on the boundary of its cell" when its centre is within this distance of the
    /// boundary of the cell its planner used this step (m). Default 0.05 m: a double-integrator
    /// V-RVO agent whose braking-aware plans fail their checks for the last centimetres comes to
    /// rest inside its cell, not on its boundary (the distances measured on the paper's formation:
    /// `docs/results.md`, section "Deadlock resolution").
    pub boundary_tolerance: f64,
    /// Consecutive steps an agent must be stuck (not at its goal, slow, on its cell boundary)
    /// before it is in `Deadlock` mode: the length of the window of the mean speed test. Default 10
    /// (1 s at 0.1 s steps).
    pub detect_steps: u32,
    /// Window of the progress test (steps). Default 30 (3 s): with 10 it also fires on agents
    /// that wait a second in a crowd, and on the paper's formation its swaps then delayed the
    /// last arrival (`docs/results.md`, section "Deadlock resolution", measured at `4315478`).
    pub progress_steps: u32,
    /// How "not getting anywhere" is tested for single integrators. Default
    /// [`SpeedTest::NoProgress`]: measured, blocked single-integrator V-RVO agents oscillate in
    /// place instead of stopping, and on 100 random dense scenes this test left the fewest agents
    /// short of their goals (`docs/results.md`, section "Deadlock resolution", measured at
    /// `4315478`).
    pub single_integrator_test: SpeedTest,
    /// The same for double integrators. Default [`SpeedTest::Instantaneous`] (the paper's):
    /// blocked double-integrator agents come to rest, while the progress test also fires on agents
    /// that are slowly working their way out, and the swaps it starts left more agents short on
    /// the same 100 scenes (same section).
    pub double_integrator_test: SpeedTest,
    /// Only neighbours within this angle of the goal direction are swap partners (rad): a swap
    /// with a neighbour behind the agent would move it away from its goal. Default π/2.
    pub max_goal_angle: f64,
    /// Steps an agent in `Deadlock` mode waits for a partner (all candidates moving, or the
    /// claim overlapping another swap's) before it gives the attempt up. Default 50 (5 s).
    pub max_wait_steps: u32,
    /// After an attempt that ended without a swap, the agent is not detected again for this many
    /// steps. Default 20 (2 s).
    pub retry_steps: u32,
    /// Attempts without a swap after which the agent is never detected again (it gave up; the
    /// count is reported). Default 5.
    pub max_attempts: u32,
    /// Swaps an agent may initiate; after that it is never detected again (a limit on agents that
    /// keep swapping, such as two agents trading places back and forth). Default 5.
    pub max_swaps: u32,
    /// A swap that has not finished after `timeout_factor` times its planned duration plus
    /// `timeout_margin` is stopped and reported. Default 2.
    pub timeout_factor: f64,
    /// See `timeout_factor` (s). Default 2 s.
    pub timeout_margin: f64,
    /// Vertices of the polygon the two agents rotate on (per half turn); more vertices keep the
    /// path closer to the circle of the pair. Default 8.
    pub rotation_vertices: u32,
    /// Bodies within this distance of the pair's midpoint are obstacles for planning a swap (m).
    /// Default 6 m.
    pub plan_range: f64,
    /// How single integrators resolve deadlocks. Default [`Resolution::YieldAndSwap`]: with it
    /// V-RVO takes more agents home than without resolution (`docs/results.md`, section
    /// "Liveness"), and took more than yielding alone or swaps alone when the default was chosen
    /// (commit `85ca10c`, `git show 6a1a36d:docs/results.md`); yielding alone cannot open the paper's Fig. 4,
    /// where a row of agents closes a corridor and there is no room beside it.
    pub single_integrator_resolution: Resolution,
    /// How double integrators resolve deadlocks. Default [`Resolution::Yield`]: with V-RVO's
    /// tracking control (`vrvo_planner::DiControl::Track`) yielding takes more of them home than no
    /// resolution (`docs/results.md`, "Liveness"). Swaps are not the default: a swap's commands
    /// override the planner's, and on the double-integrator suite they were at fault with moving
    /// obstacles.
    pub double_integrator_resolution: Resolution,
    /// Parameters of [`Resolution::Yield`] for single integrators: [`YieldParams::default`],
    /// requesters keeping their goals. Measured on the single-integrator suite (seeds 0..500,
    /// 1500 steps, at `3cd3dd2`), requesters that yield took fewer agents home; their swaps
    /// already open head-on standoffs between requesters.
    pub single_integrator_yielding: YieldParams,
    /// The same for double integrators: requesters yield to the requesters that outrank them
    /// ([`YieldParams::requesters_yield`]), since they do not swap and two double integrators
    /// asking each other for way otherwise wait for each other for good; and an agent asks for
    /// way after 50 steps (5 s) without progress, not 20: a double integrator working its way
    /// round a crowd takes longer to get closer, and the earlier requests displaced agents that
    /// were about to arrive. Both measured on seeds 0..500 of the double-integrator suite (issue
    /// 34), each taking more agents home at 400 and at 1500 steps.
    pub double_integrator_yielding: YieldParams,
}

impl Default for DeadlockParams {
    fn default() -> Self {
        Self {
            eps_p: 0.05,
            eps_v: 0.05,
            boundary_tolerance: 0.05,
            detect_steps: 10,
            progress_steps: 30,
            single_integrator_test: SpeedTest::NoProgress,
            double_integrator_test: SpeedTest::Instantaneous,
            max_goal_angle: std::f64::consts::FRAC_PI_2,
            max_wait_steps: 50,
            retry_steps: 20,
            max_attempts: 5,
            max_swaps: 5,
            timeout_factor: 2.0,
            timeout_margin: 2.0,
            rotation_vertices: 8,
            plan_range: 6.0,
            single_integrator_resolution: Resolution::YieldAndSwap,
            double_integrator_resolution: Resolution::Yield,
            single_integrator_yielding: YieldParams::default(),
            double_integrator_yielding: YieldParams {
                stuck_steps: 50,
                requesters_yield: true,
                ..YieldParams::default()
            },
        }
    }
}

impl DeadlockParams {
    /// The resolution of agents with `dynamics`. Differential drives take the single
    /// integrators': a swap's legs are straight lines, which a differential drive follows
    /// exactly once it faces them, so at the start of each phase its robots turn in place first
    /// (the phase's steps wait for them; a turn in place does not move the disc).
    pub fn resolution(&self, dynamics: crate::DynamicsKind) -> Resolution {
        match dynamics {
            crate::DynamicsKind::Single | crate::DynamicsKind::DifferentialDrive => {
                self.single_integrator_resolution
            }
            crate::DynamicsKind::Double => self.double_integrator_resolution,
        }
    }

    /// The yielding parameters of agents with `dynamics` (a differential drive's are the single
    /// integrators').
    pub fn yielding(&self, dynamics: crate::DynamicsKind) -> YieldParams {
        match dynamics {
            crate::DynamicsKind::Single | crate::DynamicsKind::DifferentialDrive => {
                self.single_integrator_yielding
            }
            crate::DynamicsKind::Double => self.double_integrator_yielding,
        }
    }

    /// Checks the parameters: tolerances and times finite and positive (the margin may be zero),
    /// the angle in `(0, π]`, counts at least 1 (two for the rotation's vertices).
    pub fn validate(&self) -> Result<(), DeadlockError> {
        self.single_integrator_yielding.validate()?;
        self.double_integrator_yielding.validate()?;
        for (what, v) in [
            ("eps_p", self.eps_p),
            ("eps_v", self.eps_v),
            ("boundary_tolerance", self.boundary_tolerance),
            ("timeout_factor", self.timeout_factor),
            ("plan_range", self.plan_range),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(DeadlockError::BadParameter { what, value: v });
            }
        }
        if !(self.timeout_margin.is_finite() && self.timeout_margin >= 0.0) {
            return Err(DeadlockError::BadParameter {
                what: "timeout_margin",
                value: self.timeout_margin,
            });
        }
        if !(self.max_goal_angle > 0.0 && self.max_goal_angle <= std::f64::consts::PI) {
            return Err(DeadlockError::BadParameter {
                what: "max_goal_angle",
                value: self.max_goal_angle,
            });
        }
        for (what, v, min) in [
            ("detect_steps", self.detect_steps, 1),
            ("progress_steps", self.progress_steps, 1),
            ("max_attempts", self.max_attempts, 1),
            ("max_swaps", self.max_swaps, 1),
            ("rotation_vertices", self.rotation_vertices, 2),
        ] {
            if v < min {
                return Err(DeadlockError::BadParameter {
                    what,
                    value: f64::from(v),
                });
            }
        }
        Ok(())
    }
}
