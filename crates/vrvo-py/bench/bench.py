"""Timing of the Python package (crates/vrvo-py/README.md, "Measured").

1. `World.step()` from Python on the Rust step benchmarks' crowd (`vrvo_sim::crowd_world`, its
   sixth step, a fresh world each time), and in the same call the Rust world's own step, timed
   in Rust around `vrvo_sim::World::step` (`World.last_step_s`): the difference is the binding's
   overhead. `cargo bench -p vrvo-benches --bench step -- 'step/(vrvo|orca)_(1|2)t/(1000|10000)$'`
   times the same step of the same world in a Rust process.
2. The drop-in `vrvo.rvo2.PyRVOSimulator` (ORCA) against pyrvo's `RVOSimulator.do_step` (RVO2
   itself), the same crowd, the same parameters, in the same process, alternating.

Usage: python bench/bench.py [--sizes 1000,10000] [--reps 15]
Prints Markdown tables. Times are medians, in ms per step and µs per agent-step.
"""

import argparse
import math
import os
import statistics
import time

import vrvo
import vrvo.rvo2 as rvo2

# The paper's parameters, RVO2's argument order.
DT, NEIGHBOR_DIST, MAX_NEIGHBORS, HORIZON, HORIZON_OBST, RADIUS, MAX_SPEED = (
    0.1, 5.0, 20, 2.0, 2.0, 0.25, 2.0,
)
WARMUP_STEPS = 5


def world_steps(n, planner, threads, reps):
    """Seconds of the sixth step of a fresh crowd world, `reps` times: as seen from Python, and
    as timed in Rust around the world's step in the same call."""
    python, rust = [], []
    for _ in range(reps):
        w = vrvo.World.crowd(n, planner, threads)
        t0 = time.perf_counter()
        w.step()
        python.append(time.perf_counter() - t0)
        rust.append(w.last_step_s)
    return python, rust


class Crowd:
    """The crowd in an RVO2-style simulator; `snake` for pyrvo's method names."""

    def __init__(self, sim, n, snake):
        self.sim, self.snake = sim, snake
        starts, goals = vrvo.crowd(n)
        add = sim.add_agent if snake else sim.addAgent
        self.agents = [add((float(x), float(y))) for x, y in starts]
        self.goals = [(float(x), float(y)) for x, y in goals]
        self.pos = sim.get_agent_position if snake else sim.getAgentPosition
        self.set_pref = sim.set_agent_pref_velocity if snake else sim.setAgentPrefVelocity
        self.do_step = sim.do_step if snake else sim.doStep

    def prefer(self):
        """RVO2's example rule: full speed towards the goal, or the step that reaches it."""
        for a, (gx, gy) in zip(self.agents, self.goals):
            p = self.pos(a)
            x, y = p.to_tuple() if self.snake else p
            dx, dy = gx - x, gy - y
            d = math.hypot(dx, dy)
            if d > MAX_SPEED * DT:
                self.set_pref(a, (MAX_SPEED * dx / d, MAX_SPEED * dy / d))
            else:
                self.set_pref(a, (dx / DT, dy / DT))

    def timed_step(self):
        self.prefer()
        t0 = time.perf_counter()
        self.do_step()
        return time.perf_counter() - t0


def dropin_vs_pyrvo(n, reps):
    """Per-step seconds of our drop-in (1 and 2 threads) and of pyrvo, steps 6 to 5 + reps."""
    import pyrvo

    params = (DT, NEIGHBOR_DIST, MAX_NEIGHBORS, HORIZON, HORIZON_OBST, RADIUS, MAX_SPEED)
    sims = {
        "pyrvo (RVO2)": Crowd(pyrvo.RVOSimulator(*params), n, True),
        "vrvo.rvo2, 1 thread": Crowd(rvo2.PyRVOSimulator(*params, threads=1), n, False),
        "vrvo.rvo2, 2 threads": Crowd(rvo2.PyRVOSimulator(*params, threads=2), n, False),
    }
    for c in sims.values():
        for _ in range(WARMUP_STEPS):
            c.prefer()
            c.do_step()
    times = {k: [] for k in sims}
    for _ in range(reps):
        for k, c in sims.items():
            times[k].append(c.timed_step())
    # The same trajectories (ORCA is RVO2's): the worst gap after the timed steps, m.
    ours, theirs = sims["vrvo.rvo2, 1 thread"], sims["pyrvo (RVO2)"]
    gap = max(
        math.dist(ours.pos(a), theirs.pos(a).to_tuple()) for a in ours.agents
    )
    return times, gap


def ms(ts):
    return 1e3 * statistics.median(ts)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="1000,10000")
    ap.add_argument("--reps", type=int, default=15)
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    print(f"load average before: {os.getloadavg()[0]:.2f}, cores: {os.cpu_count()}\n")
    print(
        "| agents | planner | threads | `World.step()` from Python (ms) | µs per agent-step "
        "| the Rust world's step in it (ms) | binding overhead (median, µs) | overhead |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for n in sizes:
        for planner in ("vrvo", "orca"):
            for threads in (1, 2):
                python, rust = world_steps(n, planner, threads, args.reps)
                over = statistics.median(p - r for p, r in zip(python, rust))
                t, r = ms(python), ms(rust)
                print(
                    f"| {n} | {planner} | {threads} | {t:.2f} | {1e3 * t / n:.2f} | {r:.2f} "
                    f"| {1e6 * over:.1f} | {100 * over / statistics.median(rust):.3f} % |"
                )
    print()
    print("| agents | simulator | `doStep` (ms) | µs per agent-step |")
    print("| --- | --- | --- | --- |")
    for n in sizes:
        times, gap = dropin_vs_pyrvo(n, args.reps)
        for k, ts in times.items():
            t = ms(ts)
            print(f"| {n} | {k} | {t:.2f} | {1e3 * t / n:.2f} |")
        print(f"| {n} | largest position gap, ours vs pyrvo, after {WARMUP_STEPS + args.reps} steps | {gap:.2e} m | |")
    print(f"\nload average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
