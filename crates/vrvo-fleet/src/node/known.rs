//! What a neighbour's state tells of it at a planning time, and the body a node plans around.

use vrvo_dynamics::KinematicState;
use vrvo_planner::{uncertain_growth, Body, Cooperation, DVec2, DynamicsKind};

use crate::gate::RosterEntry;
use crate::wire::StateMessage;

/// What a neighbour's state tells of it at a planning time: its state at the last instant
/// known exactly (the end of the motion it published, or else the state itself), and how long
/// before the planning time that instant is.
#[derive(Debug, Clone, Copy)]
pub(super) struct Known {
    pub(super) state: KinematicState,
    /// Planning time minus the instant of `state` (s): negative when the state is from after the
    /// planning time (a node running behind), and then as uncertain backwards as forwards.
    pub(super) age: f64,
}

impl Known {
    /// `m` must be [validated](StateMessage::validate) (its motion of positive duration,
    /// starting at the state).
    pub(super) fn of(m: &StateMessage, time: f64) -> Self {
        match m.motion {
            Some(mo) if m.time <= time && time <= m.time + mo.duration() => {
                let t = time - m.time;
                Known {
                    state: KinematicState::new(mo.position_at(t), mo.velocity_at(t)),
                    age: 0.0,
                }
            }
            Some(mo) if time > m.time => Known {
                state: mo.end_state(),
                age: time - m.time - mo.duration(),
            },
            _ => Known {
                state: KinematicState::new(m.position, m.velocity),
                age: time - m.time,
            },
        }
    }

    /// A cooperating neighbour known `age` s ago, as the planner is given it. Where it is now is
    /// uncertain: a single integrator is within `v_max · age` of where it was known (its velocity
    /// can change at once); a double integrator within `a_max · age² / 2` of its constant-velocity
    /// extrapolation, and the end of its braking segment within that plus
    /// `(|v| + a_max · age) · age`. Its radius grows by [`uncertain_growth`] of that uncertainty
    /// `u` plus `spread` (m: how far the neighbour's centre, as given, may be from where it is
    /// for another reason). With `u = 0` (its motion to now was published) it is the exact
    /// neighbour of the world.
    pub(super) fn neighbour(
        &self,
        m: &StateMessage,
        entry: &RosterEntry,
        me: DVec2,
        own_travel: f64,
        spread: f64,
        dt: f64,
    ) -> Body {
        let limits = entry.limits;
        let (p, v, a) = (self.state.position, self.state.velocity, self.age);
        let (centre, u) = match entry.dynamics {
            DynamicsKind::Single | DynamicsKind::DifferentialDrive => {
                (p, limits.max_speed * a.abs())
            }
            // Its velocity too is uncertain, by `a_max · age`, and its braking segment (the cell's
            // input) ends where that velocity stops it: `v |v| / (2 a_max)` moves by at most
            // `(|v| + a_max · age) · age` when `v` moves by `a_max · age`.
            DynamicsKind::Double => {
                let a = a.abs();
                let stop = (v.length() + limits.max_accel * a) * a;
                (p + v * self.age, 0.5 * limits.max_accel * a * a + stop)
            }
        };
        let grown = uncertain_growth(u + spread, centre.distance(me), own_travel);
        Body::new(
            centre,
            v,
            entry.radius + grown,
            entry.dynamics,
            limits,
            m.cooperation,
            dt,
        )
    }

    /// A neighbour not heard from for longer than the timeout (and not said gone), as the
    /// planner is given it: a non-reactive
    /// body at its last known position, with its last velocity, whose radius covers everywhere
    /// its limits let it get by the end of this step ([`DynamicsKind::reach`], which includes a
    /// double integrator's braking distance). Its watchdog bounds nothing here: a robot whose
    /// states are lost may be alive and commanded since.
    pub(super) fn stale(&self, entry: &RosterEntry, dt: f64) -> Body {
        let limits = entry.limits;
        let v = self.state.velocity;
        let (grown, _) = entry
            .dynamics
            .reach(v.length(), &limits, self.age.abs() + dt);
        Body::new(
            self.state.position,
            v,
            entry.radius + grown,
            entry.dynamics,
            limits,
            Cooperation::None,
            dt,
        )
    }
}
