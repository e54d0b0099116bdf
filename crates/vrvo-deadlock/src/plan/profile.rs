//! The time profiles of a swap plan's legs and phases: how many steps each takes, and at what
//! speed or acceleration.

use glam::DVec2;
use vrvo_dynamics::Limits;

use super::{Mover, MIN_LEG};
use crate::DynamicsKind;

/// The time profile of one phase: `steps` steps; single integrator: constant velocity; double
/// integrator: `half` steps at `accel` along the leg, then `half` steps at `-accel` (rest to rest).
/// `length` is the leg it was made for (m); an agent with a shorter leg in the same phase scales
/// the acceleration by its length, so both cover the same fraction of their legs at every instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Profile {
    pub steps: u32,
    pub half: u32,
    pub accel: f64,
    pub length: f64,
}

/// The profile of a leg of `length` m for one agent (or two alike) with `limits`, step `dt`.
pub(crate) fn leg_profile(
    length: f64,
    limits: &Limits,
    dynamics: DynamicsKind,
    dt: f64,
) -> Profile {
    if length <= MIN_LEG {
        return Profile {
            steps: 0,
            half: 0,
            accel: 0.0,
            length: 0.0,
        };
    }
    let (v, a) = (limits.max_speed, limits.max_accel);
    match dynamics {
        DynamicsKind::Single | DynamicsKind::DifferentialDrive => {
            let mut n = (length / (v * dt)).ceil().max(1.0);
            if length / (n * dt) > v {
                n += 1.0;
            }
            Profile {
                steps: n as u32,
                half: 0,
                accel: 0.0,
                length,
            }
        }
        DynamicsKind::Double => {
            // Rest to rest: length = accel (n dt)², peak speed accel n dt = length / (n dt).
            let mut n = ((length / a).sqrt() / dt)
                .ceil()
                .max((length / (v * dt)).ceil())
                .max(1.0);
            while length / (n * dt * n * dt) > a || length / (n * dt) > v {
                n += 1.0;
            }
            Profile {
                steps: 2 * n as u32,
                half: n as u32,
                accel: length / (n * dt * n * dt),
                length,
            }
        }
    }
}

/// The profile of a phase: the common profile of the agents that move in it, or `None` when two
/// agents of different dynamics would have to move at once (their in-step motions differ, so
/// their distance would not be linear in the progress).
pub(crate) fn phase_profile(
    movers: &[Mover; 2],
    from: [DVec2; 2],
    to: [DVec2; 2],
    dt: f64,
) -> Option<Profile> {
    let len = [from[0].distance(to[0]), from[1].distance(to[1])];
    let moving = [len[0] > MIN_LEG, len[1] > MIN_LEG];
    match moving {
        [false, false] => Some(leg_profile(0.0, &movers[0].limits, movers[0].dynamics, dt)),
        [true, false] => Some(leg_profile(
            len[0],
            &movers[0].limits,
            movers[0].dynamics,
            dt,
        )),
        [false, true] => Some(leg_profile(
            len[1],
            &movers[1].limits,
            movers[1].dynamics,
            dt,
        )),
        [true, true] => {
            if movers[0].dynamics != movers[1].dynamics {
                return None;
            }
            let limits = Limits {
                max_speed: movers[0].limits.max_speed.min(movers[1].limits.max_speed),
                max_accel: movers[0].limits.max_accel.min(movers[1].limits.max_accel),
            };
            Some(leg_profile(
                len[0].max(len[1]),
                &limits,
                movers[0].dynamics,
                dt,
            ))
        }
    }
}
