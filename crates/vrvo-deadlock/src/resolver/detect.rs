//! Settling the swaps that ended, and detecting deadlocks.

use super::*;

impl Resolver {
    /// Swaps that finished, stopped, lost an agent, or ran out of time.
    pub(super) fn settle_swaps(&mut self, frame: &Frame<'_, '_>) {
        let mut s = 0;
        while s < self.swaps.len() {
            let swap = &self.swaps[s];
            let members = swap.pair.iter().chain(&swap.held);
            if members.clone().any(|id| !frame.index.contains_key(id)) {
                self.release(frame, s, Cause::Aborted);
                continue;
            }
            let Some(pair) = Self::pair_indices(frame, swap) else {
                s += 1;
                continue;
            };
            let rest = pair
                .iter()
                .all(|&i| at_rest(frame.agents[i].dynamics, frame.agents[i].velocity));
            match swap.stage {
                Stage::Finished => {
                    self.release(frame, s, Cause::SwapCompleted);
                    continue;
                }
                Stage::Stopping { cause } if rest => {
                    self.release(frame, s, cause);
                    continue;
                }
                Stage::Stopping { .. } => {}
                _ if frame.step >= swap.deadline => {
                    self.swaps[s].stage = Stage::Stopping {
                        cause: Cause::TimedOut,
                    };
                }
                _ => {}
            }
            s += 1;
        }
    }

    /// Detection, and the end of episodes whose agent moved on.
    pub(super) fn detect(&mut self, frame: &Frame<'_, '_>) {
        let p = self.params;
        let k = p.detect_steps as usize;
        for &i in &frame.order {
            let a = &frame.agents[i];
            let Some(r) = self.records.get_mut(&a.id) else {
                continue;
            };
            if !a.takes_part {
                r.reset();
                continue;
            }
            if r.status.claimed() {
                continue;
            }
            let away = a.position.distance(a.goal) >= p.eps_p;
            let on_boundary =
                !a.cell.is_empty() && a.cell.boundary_distance(a.position) <= p.boundary_tolerance;
            // Slow for the whole window (`detected`), and still slow (`still`, for an agent that
            // waits in `Deadlock` mode): by the speed itself (the paper's test), or by the mean
            // speed over the window.
            let test = match a.dynamics {
                DynamicsKind::Single | DynamicsKind::DifferentialDrive => p.single_integrator_test,
                DynamicsKind::Double => p.double_integrator_test,
            };
            let (detected, still) = match test {
                SpeedTest::Instantaneous => {
                    let slow = a.velocity.length() <= p.eps_v;
                    r.stuck = if away && slow { r.stuck + 1 } else { 0 };
                    (r.stuck as usize >= k, away && slow)
                }
                SpeedTest::WindowMean | SpeedTest::NoProgress => {
                    let k = if test == SpeedTest::NoProgress {
                        p.progress_steps as usize
                    } else {
                        k
                    };
                    r.push(a.position, a.position.distance(a.goal), away, k + 1);
                    let budget = p.eps_v * k as f64 * frame.env.dt;
                    let within = match (r.trail.front(), r.trail.back()) {
                        (Some(first), Some(last)) if r.trail.len() == k + 1 => {
                            Some(if test == SpeedTest::WindowMean {
                                first.0.distance(last.0) <= budget
                            } else {
                                let best =
                                    r.trail.iter().map(|t| t.1).fold(f64::INFINITY, f64::min);
                                let before = r.best_before.min(first.1);
                                before - best <= budget
                            })
                        }
                        _ => None,
                    };
                    (within == Some(true), away && within != Some(false))
                }
            };
            let change = match r.status {
                Status::Waiting { .. } if !still => {
                    r.reset();
                    self.counts.cleared += 1;
                    Some((Status::Free { cooldown: 0 }, Cause::Cleared))
                }
                Status::Free { cooldown } if cooldown > 0 => {
                    r.status = Status::Free {
                        cooldown: cooldown - 1,
                    };
                    r.reset();
                    None
                }
                Status::Free { .. } if detected && on_boundary => {
                    self.counts.detected += 1;
                    let waiting = Status::Waiting {
                        waited: 0,
                        next_try: frame.step,
                    };
                    Some((waiting, Cause::Detected))
                }
                // Waiting and still stuck, free and not stuck, or given up: nothing changes.
                // (Swapping and held agents were skipped above.)
                _ => None,
            };
            if let Some((to, cause)) = change {
                self.set_status(frame.step, a.id, to, None, cause);
            }
        }
    }
}
