//! Starting swaps: the Voronoi neighbours, the partner, the plan and the agents it holds.

use super::*;

impl Resolver {
    /// Agents in `Deadlock` mode without a swap try to start one, lowest id first.
    pub(super) fn start_swaps(&mut self, frame: &Frame<'_, '_>) {
        for &i in &frame.order {
            let id = frame.agents[i].id;
            let step = frame.step;
            let waiting = self.records.get(&id).is_some_and(
                |r| matches!(r.status, Status::Waiting { next_try, .. } if next_try <= step),
            );
            if !waiting {
                continue;
            }
            match self.try_start(frame, i) {
                Attempt::Started => {}
                Attempt::Wait { counted } => {
                    let max_wait = self.params.max_wait_steps;
                    let over = self.records.get_mut(&id).is_some_and(|r| {
                        let Status::Waiting { waited, .. } = r.status else {
                            return false;
                        };
                        let waited = waited + if counted { WAIT_RETRY_STEPS as u32 } else { 0 };
                        r.status = Status::Waiting {
                            waited,
                            next_try: step + WAIT_RETRY_STEPS,
                        };
                        waited > max_wait
                    });
                    if over {
                        self.end_unresolved(frame.step, id, Cause::WaitedTooLong);
                    }
                }
                Attempt::Infeasible => self.end_unresolved(frame.step, id, Cause::NoFeasibleSwap),
            }
        }
    }

    /// The Voronoi neighbours `N̄` of agent `i` (indices): the agents whose half-plane carries part
    /// of the boundary of its buffered Voronoi cell among its neighbours, at their positions now.
    fn voronoi(&self, frame: &Frame<'_, '_>, i: usize) -> Option<Vec<usize>> {
        let a = &frame.agents[i];
        let mut nbs: Vec<usize> = a.neighbours.iter().copied().filter(|&j| j != i).collect();
        nbs.sort_unstable();
        nbs.dedup();
        let discs: Vec<Disc> = nbs
            .iter()
            .map(|&j| Disc::new(frame.agents[j].position, frame.agents[j].radius))
            .collect();
        let range = self.params.plan_range;
        let cell = bvc(
            &Disc::new(a.position, a.radius),
            &discs,
            &frame.statics_near(a.position, range),
            &frame.bounds(range),
        )
        .ok()?;
        let mut out: Vec<usize> = cell
            .touching(TOUCH_TOLERANCE)
            .filter_map(|s| match s {
                ConstraintSource::Neighbour(n) => nbs.get(n).copied(),
                _ => None,
            })
            .collect();
        out.sort_unstable();
        out.dedup();
        Some(out)
    }

    fn mover(frame: &Frame<'_, '_>, i: usize) -> Mover {
        let a = &frame.agents[i];
        Mover {
            radius: a.radius,
            limits: a.limits,
            dynamics: a.dynamics,
            max_angular_speed: a.max_angular_speed,
        }
    }

    /// What a swap of `i` and `k` must keep clear of, from where everyone stops if braking now.
    fn context(&self, frame: &Frame<'_, '_>, i: usize, k: usize) -> Option<PlanContext> {
        let start = [frame.stop(i), frame.stop(k)];
        let movers = [Self::mover(frame, i), Self::mover(frame, k)];
        if start[0].distance(start[1]) < movers[0].radius + movers[1].radius - EPSILON {
            return None;
        }
        let m = 0.5 * (start[0] + start[1]);
        let range = self.params.plan_range;
        let statics = frame.statics_near(m, range);
        let bounds = frame.bounds(range);
        let cell = |me: usize, other: usize, at: DVec2| {
            let discs: Vec<Disc> = frame.agents[me]
                .neighbours
                .iter()
                .filter(|&&j| j != me && j != other)
                .map(|&j| Disc::new(frame.stop(j), frame.agents[j].radius))
                .collect();
            bvc(
                &Disc::new(at, frame.agents[me].radius),
                &discs,
                &statics,
                &bounds,
            )
            .ok()
        };
        let cells = [cell(i, k, start[0])?, cell(k, i, start[1])?];
        let mut others: Vec<Capsule> = (0..frame.agents.len())
            .filter(|&j| j != i && j != k)
            .map(|j| frame.capsule(j))
            .collect();
        others.extend(frame.obstacles.iter().map(|o| {
            Capsule::braking(&MovingDisc {
                center: o.position,
                velocity: o.velocity,
                radius: o.radius,
                max_accel: o.max_accel,
            })
        }));
        others.retain(|c| point_segment_distance(m, c.a, c.b) <= range + c.radius);
        Some(PlanContext {
            movers,
            start,
            cells,
            others,
            statics,
            walls: frame.env.walls,
            dt: frame.env.dt,
            rotation_vertices: self.params.rotation_vertices,
        })
    }

    /// Agent `i` (in `Deadlock` mode) tries its Voronoi neighbours, closest to its goal direction
    /// first.
    fn try_start(&mut self, frame: &Frame<'_, '_>, i: usize) -> Attempt {
        let a = &frame.agents[i];
        let Some(vor_i) = self.voronoi(frame, i) else {
            return Attempt::Infeasible;
        };
        let goal_dir = a.goal - a.position;
        let (mut blocked, mut moving) = (false, false);
        let mut candidates: Vec<(f64, u64, usize)> = Vec::new();
        for &j in &vor_i {
            let b = &frame.agents[j];
            let Some(r) = self.records.get(&b.id) else {
                continue;
            };
            if !b.takes_part || r.status.gave_up() {
                continue;
            }
            let angle = angle_between(goal_dir, b.position - a.position);
            if angle > self.params.max_goal_angle {
                continue;
            }
            if r.status.claimed() {
                blocked = true;
                continue;
            }
            if b.velocity.length() > self.params.eps_v {
                moving = true;
                continue;
            }
            candidates.push((angle, b.id, j));
        }
        candidates.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        for &(_, _, k) in &candidates {
            let Some(ctx) = self.context(frame, i, k) else {
                continue;
            };
            let Some(plan) = ctx.best() else {
                continue;
            };
            let zone = ctx.zone(&plan);
            // Held: the Voronoi neighbours of both (the paper), and every other agent that takes
            // part and could not stop clear of the swap's paths.
            let vor_k = self.voronoi(frame, k).unwrap_or_default();
            let mut held: BTreeSet<usize> = vor_i
                .iter()
                .chain(&vor_k)
                .copied()
                .filter(|&j| j != i && j != k && frame.agents[j].takes_part)
                .collect();
            for j in 0..frame.agents.len() {
                if j != i && j != k && frame.agents[j].takes_part {
                    let c = frame.capsule(j);
                    if zone.iter().any(|z| !z.clear_of(&c)) {
                        held.insert(j);
                    }
                }
            }
            // Claims: lower ids first, swaps under way first.
            let conflict = std::iter::once(k).chain(held.iter().copied()).any(|j| {
                let b = &frame.agents[j];
                self.records.get(&b.id).is_some_and(|r| {
                    r.status.claimed() || (r.status.mode() == Mode::Deadlock && b.id < a.id)
                })
            }) || self
                .swaps
                .iter()
                .any(|s| s.zone.iter().any(|z| zone.iter().any(|y| !z.clear_of(y))));
            if conflict {
                return Attempt::Wait { counted: false };
            }
            let steps = ctx.steps(&plan);
            self.start(frame, i, k, ctx, plan, zone, held, steps);
            return Attempt::Started;
        }
        if blocked || moving {
            Attempt::Wait { counted: !blocked }
        } else {
            Attempt::Infeasible
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn start(
        &mut self,
        frame: &Frame<'_, '_>,
        i: usize,
        k: usize,
        ctx: PlanContext,
        plan: SwapPlan,
        zone: Vec<Capsule>,
        held: BTreeSet<usize>,
        steps: u64,
    ) {
        let id = self.next_swap;
        self.next_swap += 1;
        let (ia, ka) = (&frame.agents[i], &frame.agents[k]);
        let dt = frame.env.dt;
        let rest = at_rest(ia.dynamics, ia.velocity) && at_rest(ka.dynamics, ka.velocity);
        let stage = if rest {
            Stage::Moving {
                phase: 0,
                leg: None,
            }
        } else {
            Stage::Settling
        };
        let budget = self.params.timeout_factor * steps as f64 + self.params.timeout_margin / dt;
        let deadline = frame.step + budget.ceil() as u64 + 1;
        let step = frame.step;
        if let Some(r) = self.records.get_mut(&ia.id) {
            r.status = Status::Swapping {
                swap: id,
                resume: r.status.resume(),
            };
            r.swaps += 1;
        }
        self.event(
            step,
            ia.id,
            Mode::Deadlock,
            Mode::Deadlock,
            Some(ka.id),
            Cause::SwapStarted,
        );
        if let Some(resume) = self.records.get(&ka.id).map(|r| r.status.resume()) {
            let to = Status::Swapping { swap: id, resume };
            self.set_status(step, ka.id, to, Some(ia.id), Cause::SwapStarted);
        }
        let mut held_ids = Vec::with_capacity(held.len());
        for j in held {
            let hid = frame.agents[j].id;
            self.hold(step, hid, id, ia.id);
            held_ids.push(hid);
        }
        self.counts.swaps_started += 1;
        self.swaps.push(Swap {
            id,
            pair: [ia.id, ka.id],
            movers: ctx.movers,
            held: held_ids,
            plan,
            cells: ctx.cells,
            zone,
            stage,
            started: step,
            deadline,
        });
    }
}
