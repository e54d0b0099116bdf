//! This step of every swap: the pair's commands, the guards that hold free agents, and the
//! continuous-time checks that let a swap go on, pause it, or stop it.

use super::*;
use crate::exec::Leg;

impl Resolver {
    /// This step of every swap, in three phases: commands, guards, continuous-time checks. Each
    /// writes the directives the next reads.
    pub(super) fn drive_swaps(&mut self, frame: &Frame<'_, '_>) -> Result<(), DeadlockError> {
        self.command_swaps(frame);
        self.guard_swaps(frame)?;
        self.check_swaps(frame)
    }

    /// The commands of each swap's two agents for this step (entering the next phase when its
    /// agents are ready), and `Hold` for its held agents.
    fn command_swaps(&mut self, frame: &Frame<'_, '_>) {
        let dt = frame.env.dt;
        for swap in &mut self.swaps {
            let Some(pair) = Self::pair_indices(frame, swap) else {
                continue;
            };
            let states = pair.map(|i| frame.agents[i].state());
            let rest = pair
                .iter()
                .all(|&i| at_rest(frame.agents[i].dynamics, frame.agents[i].velocity));
            let positions = [states[0].position, states[1].position];
            match swap.stage {
                Stage::Settling if rest => {
                    swap.stage = enter(&swap.plan, &swap.movers, 0, positions, dt);
                }
                Stage::Paused { phase } if rest => {
                    swap.stage = enter(&swap.plan, &swap.movers, phase, positions, dt);
                }
                Stage::Moving { phase, leg: None } => {
                    swap.stage = enter(&swap.plan, &swap.movers, phase, positions, dt);
                }
                _ => {}
            }
            let cmd = match &mut swap.stage {
                Stage::Moving {
                    phase,
                    leg: Some(leg),
                } => match swap.plan.waypoints.get(*phase) {
                    Some(to) => {
                        // At a phase's start, a differential drive not facing its leg turns in
                        // place while the other waits, and the step does not count.
                        let turns = [0, 1].map(|w| {
                            let m = &swap.movers[w];
                            (m.dynamics == DynamicsKind::DifferentialDrive && leg.done == 0)
                                .then(|| {
                                    facing_turn(
                                        states[w].heading,
                                        to[w] - states[w].position,
                                        m.max_angular_speed,
                                        dt,
                                    )
                                })
                                .flatten()
                        });
                        leg.turning = turns.iter().any(Option::is_some);
                        if leg.turning {
                            turns.map(|t| t.unwrap_or(Command::Brake))
                        } else {
                            [
                                leg_command(&swap.movers[0], &states[0], leg, to[0], dt, 0),
                                leg_command(&swap.movers[1], &states[1], leg, to[1], dt, 1),
                            ]
                        }
                    }
                    None => [Command::Brake, Command::Brake],
                },
                Stage::Settling => [Command::Brake, Command::Brake],
                _ => [Command::Brake, Command::Brake],
            };
            for (w, &i) in pair.iter().enumerate() {
                self.directives[i] = Directive::Swap(cmd[w]);
            }
            for id in &swap.held {
                if let Some(&h) = frame.index.get(id) {
                    self.directives[h] = Directive::Hold;
                }
            }
        }
    }

    /// Guards: a free agent that takes part and would not stop clear of a swap's paths is held.
    fn guard_swaps(&mut self, frame: &Frame<'_, '_>) -> Result<(), DeadlockError> {
        for s in 0..self.swaps.len() {
            let (swap_id, initiator) = (self.swaps[s].id, self.swaps[s].pair[0]);
            for &j in &frame.order {
                let b = &frame.agents[j];
                let free =
                    b.takes_part && self.records.get(&b.id).is_some_and(|r| !r.status.claimed());
                if !free {
                    continue;
                }
                let motion = frame.motion(j, &self.directives[j].apply(b.command))?;
                let end = motion.end_state();
                let stop = stopping_point(b.dynamics, &end, b.limits.max_accel);
                let intrudes = self.swaps[s].zone.iter().any(|z| {
                    let reach = z.radius + b.radius + GUARD_MARGIN;
                    let along = match motion {
                        StepMotion::Linear { start, .. } => {
                            segment_distance(start, end.position, z.a, z.b)
                        }
                        _ => motion_segment_distance_lower(&motion, z.a, z.b),
                    };
                    along < reach || segment_distance(end.position, stop, z.a, z.b) < reach
                });
                if intrudes {
                    self.hold(frame.step, b.id, swap_id, initiator);
                    self.swaps[s].held.push(b.id);
                    self.directives[j] = Directive::Hold;
                }
            }
        }
        Ok(())
    }

    /// Continuous-time checks of every swap motion against everything else's motion: a swap that
    /// passes goes on, one that fails only against bodies it does not hold pauses, one that fails
    /// against its own stops.
    fn check_swaps(&mut self, frame: &Frame<'_, '_>) -> Result<(), DeadlockError> {
        let motions = frame
            .agents
            .iter()
            .enumerate()
            .map(|(j, b)| frame.motion(j, &self.directives[j].apply(b.command)))
            .collect::<Result<Vec<StepMotion>, DeadlockError>>()?;
        let clear = |m: &StepMotion, r: f64, o: &StepMotion, ro: f64| {
            m.closest_approach(o).0 >= r + ro - EPSILON
        };
        let (after, obstacles_after) = braking_after(frame, &motions);
        for swap in &mut self.swaps {
            let Some(pair) = Self::pair_indices(frame, swap) else {
                continue;
            };
            let Stage::Moving {
                phase,
                leg: Some(leg),
            } = swap.stage
            else {
                if matches!(swap.stage, Stage::Paused { .. }) {
                    self.counts.pause_steps += 1;
                }
                continue;
            };
            let pm = [motions[pair[0]], motions[pair[1]]];
            let radii = [frame.agents[pair[0]].radius, frame.agents[pair[1]].radius];
            let brake_after = |w: usize| after[pair[w]];
            let ours = [brake_after(0), brake_after(1)];
            let held: Vec<usize> = swap
                .held
                .iter()
                .filter_map(|id| frame.index.get(id).copied())
                .collect();
            let own_ok = clear(&pm[0], radii[0], &pm[1], radii[1])
                && ours[0].clear_of(&ours[1])
                && (0..2).all(|w| {
                    motion_in_union(&swap.cells, &pm[w], EPSILON)
                        && segment_in_union(&swap.cells, ours[w].a, ours[w].b, EPSILON)
                })
                && held.iter().all(|&h| {
                    (0..2).all(|w| {
                        clear(&pm[w], radii[w], &motions[h], frame.agents[h].radius)
                            && ours[w].clear_of(&after[h])
                    })
                });
            let others_ok = (0..frame.agents.len())
                .filter(|j| !pair.contains(j) && !held.contains(j))
                .all(|j| {
                    (0..2).all(|w| {
                        clear(&pm[w], radii[w], &motions[j], frame.agents[j].radius)
                            && ours[w].clear_of(&after[j])
                    })
                })
                && frame.obstacles.iter().zip(&obstacles_after).all(|(o, oa)| {
                    (0..2).all(|w| {
                        clear(&pm[w], radii[w], &o.motion, o.radius) && ours[w].clear_of(oa)
                    })
                });
            if own_ok && others_ok {
                swap.stage = advanced(phase, leg, swap.plan.waypoints.len());
                continue;
            }
            swap.stage = if own_ok {
                self.counts.pause_steps += 1;
                Stage::Paused { phase }
            } else {
                Stage::Stopping {
                    cause: Cause::Aborted,
                }
            };
            for &i in &pair {
                self.directives[i] = Directive::Swap(Command::Brake);
            }
        }
        Ok(())
    }
}

/// Where each body goes if it brakes after this step, from the ends of their `motions`: the
/// agents' braking paths (a swap that pauses or stops brakes its agents with `Command::Brake`,
/// straight back along their legs), and the moving obstacles' (`frame.obstacles`, in order).
fn braking_after(frame: &Frame<'_, '_>, motions: &[StepMotion]) -> (Vec<Capsule>, Vec<Capsule>) {
    let after: Vec<Capsule> = frame
        .agents
        .iter()
        .zip(motions)
        .map(|(b, m)| {
            let end = m.end_state();
            Capsule {
                a: end.position,
                b: stopping_point(b.dynamics, &end, b.limits.max_accel),
                radius: b.radius,
            }
        })
        .collect();
    let obstacles_after: Vec<Capsule> = frame
        .obstacles
        .iter()
        .map(|o| {
            let end = o.motion.end_state();
            Capsule::braking(&MovingDisc {
                center: end.position,
                velocity: end.velocity,
                radius: o.radius,
                max_accel: o.max_accel,
            })
        })
        .collect();
    (after, obstacles_after)
}

/// The stage after a step of `leg`, in phase `phase` of a plan of `phases` phases, that passed
/// every check: the leg goes on, the next phase starts, or the swap is finished.
fn advanced(phase: usize, mut leg: Leg, phases: usize) -> Stage {
    if leg.turning {
        leg.turning = false;
        return Stage::Moving {
            phase,
            leg: Some(leg),
        };
    }
    leg.done += 1;
    if leg.done < leg.profile.steps {
        Stage::Moving {
            phase,
            leg: Some(leg),
        }
    } else if phase + 1 < phases {
        Stage::Moving {
            phase: phase + 1,
            leg: None,
        }
    } else {
        Stage::Finished
    }
}
