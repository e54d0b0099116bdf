//! Imperfect sensing (the paper's future work: "imprecise state information, e.g., due to sensor
//! errors"): bounded errors in what an agent observes of the bodies around it, and the margin
//! that keeps the cell's guarantee for every error within the bounds.

use vrvo_dynamics::{DynamicsKind, Limits};

use crate::{AgentState, DVec2, PlanError, Surroundings, MAX_MAGNITUDE};

/// Bounds on the error of an agent's observation of another body: the position observed is
/// within `position` (m) of the true one, the velocity within `velocity` (m/s); and whether the
/// planner's inputs get the [margin](SensingError::uncertainty) that keeps the guarantee.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensingError {
    /// Bound on the position error (m), finite and non-negative.
    pub position: f64,
    /// Bound on the velocity error (m/s), finite and non-negative.
    pub velocity: f64,
    /// Whether each observed body is grown by how far what the cell is built from may be from
    /// the truth.
    pub margin: bool,
}

impl SensingError {
    /// Bounds of `position` m and `velocity` m/s, with the margin on. Errors name a bound that is
    /// negative, not finite, or above [`MAX_MAGNITUDE`].
    pub fn new(position: f64, velocity: f64) -> Result<Self, PlanError> {
        for (what, v) in [
            ("position error (m)", position),
            ("velocity error (m/s)", velocity),
        ] {
            if !(0.0..=MAX_MAGNITUDE).contains(&v) {
                return Err(PlanError::OutOfRange {
                    what: what.into(),
                    value: v,
                    min: 0.0,
                    max: MAX_MAGNITUDE,
                });
            }
        }
        Ok(Self {
            position,
            velocity,
            margin: true,
        })
    }

    /// How far (m) the part of a body that the cell of an agent with `dynamics` is built from may
    /// be from the same part of the body as observed (with velocity `observed_velocity` and
    /// acceleration bound `max_accel`), for errors within the bounds: its centre by `e_p`; for a double
    /// integrator's braking-segment cell, the end of its braking segment `v |v| / (2 a)` by
    /// `e_p + (2 |v| + e_v) e_v / (2 a)` too (the segment is within the larger of the two of the
    /// observed one); for a moving obstacle, which keeps going (`horizon`: how long the cell
    /// allows for it, s), also its stopping distance or its path over the horizon, whichever
    /// moves more.
    pub fn uncertainty(
        &self,
        dynamics: DynamicsKind,
        observed_velocity: DVec2,
        max_accel: f64,
        obstacle_horizon: Option<f64>,
    ) -> f64 {
        let (ep, ev) = (self.position, self.velocity);
        let braking = (2.0 * observed_velocity.length() + ev) * ev / (2.0 * max_accel);
        match (dynamics, obstacle_horizon) {
            (DynamicsKind::Single | DynamicsKind::DifferentialDrive, None) => ep,
            (DynamicsKind::Double, None)
            | (DynamicsKind::Single | DynamicsKind::DifferentialDrive, Some(_)) => ep + braking,
            (DynamicsKind::Double, Some(t)) => ep + braking.max(ev * t),
        }
    }
}

/// How much (m) to grow a cooperating body's radius when what its cell is built from is known
/// only within `u` m, at distance `d` m from the planning agent, which travels at most
/// `own_travel` m in the step: `u`, so the cell's line keeps half the gap to every position it
/// may have, plus `2 s · 2 sin(θ / 2)` with `θ = asin(u / d)`, the most the direction to it can
/// turn, so that no point of the agent's reachable part of its cell is beyond the bisector of any
/// of those positions. Zero for `u = 0`. Used by fleets for states of an uncertain age, and by
/// [`Surroundings::observe`] for sensing errors.
pub fn uncertain_growth(u: f64, d: f64, own_travel: f64) -> f64 {
    let turn = if u <= 0.0 {
        0.0
    } else if u >= d {
        std::f64::consts::FRAC_PI_2
    } else {
        (u / d).asin()
    };
    u + 4.0 * own_travel * (0.5 * turn).sin()
}

/// The time (s) a cell of an agent allows a moving obstacle to keep going: until the agent can
/// stand still, a step and then the braking from the fastest speed it can have after it.
pub(crate) fn obstacle_horizon(agent: &AgentState, dt: f64) -> f64 {
    let speed = (agent.velocity.length() + agent.max_accel * dt)
        .min(agent.max_speed.max(agent.velocity.length()));
    dt + speed / agent.max_accel
}

impl Surroundings {
    /// Replaces the chosen inputs by what `agent` (with `dynamics`, planning steps of `dt` s)
    /// observes of them: `error(k)` is the (position m, velocity m/s) error of the `k`-th, the
    /// [`neighbours`](Surroundings::neighbours) first and then the
    /// [`moving`](Surroundings::moving) obstacles, each scaled down onto its bound when longer.
    /// With the margin, each neighbour grows by [`uncertain_growth`] of its
    /// [`uncertainty`](SensingError::uncertainty), each moving obstacle by its uncertainty
    /// (it gets no half of the gap, so no turn either): the agent's cell then keeps its guarantee
    /// for every error within the bounds. Without it, the inputs are as observed.
    ///
    /// Bodies are chosen by their true positions before this (a sensor that sees every body in
    /// range); acceleration bounds and radii are taken as known.
    pub fn observe(
        &mut self,
        agent: &AgentState,
        dynamics: DynamicsKind,
        dt: f64,
        sensing: &SensingError,
        mut error: impl FnMut(usize) -> (DVec2, DVec2),
    ) {
        let clamp = |e: DVec2, bound: f64| {
            let l = e.length();
            if l > bound && l > 0.0 {
                e * (bound / l)
            } else {
                e
            }
        };
        let limits = Limits {
            max_speed: agent.max_speed,
            max_accel: agent.max_accel,
        };
        let own_travel = dynamics.reach(agent.velocity.length(), &limits, dt).1;
        let horizon = obstacle_horizon(agent, dt);
        let n = self.neighbours.len();
        for (k, b) in self.neighbours.iter_mut().enumerate() {
            let (ep, ev) = error(k);
            b.position += clamp(ep, sensing.position);
            b.velocity += clamp(ev, sensing.velocity);
            if sensing.margin {
                let u = sensing.uncertainty(dynamics, b.velocity, b.max_accel, None);
                let d = b.position.distance(agent.position);
                b.radius += uncertain_growth(u, d, own_travel);
            }
        }
        for (k, m) in self.moving.iter_mut().enumerate() {
            let (ep, ev) = error(n + k);
            m.position += clamp(ep, sensing.position);
            m.velocity += clamp(ev, sensing.velocity);
            if sensing.margin {
                m.radius += sensing.uncertainty(dynamics, m.velocity, m.max_accel, Some(horizon));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Body, Cooperation, Selection};

    fn bounds() -> SensingError {
        SensingError::new(0.05, 0.1).unwrap()
    }

    #[test]
    fn bounds_must_be_finite_and_not_negative() {
        assert!(SensingError::new(-0.01, 0.0).is_err());
        assert!(SensingError::new(0.0, f64::NAN).is_err());
        assert!(SensingError::new(0.0, 0.0).unwrap().margin);
    }

    #[test]
    fn a_double_integrators_braking_segment_moves_with_the_velocity_error() {
        let e = bounds();
        let v = DVec2::new(2.0, 0.0);
        assert_eq!(e.uncertainty(DynamicsKind::Single, v, 1.0, None), 0.05);
        // (2 |v| + e_v) e_v / (2 a) = 4.1 · 0.1 / 2.
        let di = e.uncertainty(DynamicsKind::Double, v, 1.0, None);
        assert!((di - (0.05 + 0.205)).abs() < 1e-12, "{di}");
        // A moving obstacle may keep going 3 s: its path moves by e_v · 3 = 0.3 m.
        let mo = e.uncertainty(DynamicsKind::Double, v, 1.0, Some(3.0));
        assert!((mo - 0.35).abs() < 1e-12, "{mo}");
    }

    #[test]
    fn growth_is_the_uncertainty_plus_the_turn_of_the_direction() {
        assert_eq!(uncertain_growth(0.0, 1.0, 0.2), 0.0);
        let g = uncertain_growth(0.05, 1.0, 0.2);
        assert!((g - (0.05 + 0.8 * (0.5 * 0.05f64.asin()).sin())).abs() < 1e-12);
        // Within its uncertainty of the agent, the direction may be any.
        let g = uncertain_growth(2.0, 1.0, 0.2);
        assert!((g - (2.0 + 0.8 * std::f64::consts::FRAC_PI_4.sin())).abs() < 1e-12);
    }

    #[test]
    fn observed_inputs_move_within_the_bounds_and_grow_by_the_margin() {
        let agent = AgentState {
            heading: 0.0,
            angular_speed: 0.0,
            position: DVec2::ZERO,
            velocity: DVec2::ZERO,
            radius: 0.25,
            max_speed: 2.0,
            max_accel: 1.0,
            goal: DVec2::new(5.0, 0.0),
        };
        let limits = Limits::new(2.0, 1.0).unwrap();
        let me = Body::new(
            agent.position,
            agent.velocity,
            0.25,
            DynamicsKind::Single,
            limits,
            Cooperation::Cell,
            0.1,
        );
        let other = Body {
            position: DVec2::new(1.0, 0.0),
            ..me
        };
        for margin in [true, false] {
            let mut s = Surroundings::new();
            s.select(&me, &Selection::default(), &[other], &[]).unwrap();
            let sensing = SensingError { margin, ..bounds() };
            // An error of 1 m is brought onto the 5 cm bound.
            s.observe(&agent, DynamicsKind::Single, 0.1, &sensing, |_| {
                (DVec2::new(1.0, 0.0), DVec2::new(0.0, 0.05))
            });
            let n = s.neighbours()[0];
            assert!((n.position.x - 1.05).abs() < 1e-12, "{n:?}");
            assert_eq!(n.velocity, DVec2::new(0.0, 0.05));
            let grown = if margin {
                uncertain_growth(0.05, 1.05, 0.2)
            } else {
                0.0
            };
            assert!((n.radius - 0.25 - grown).abs() < 1e-12, "{n:?}");
        }
    }
}
