"""vrvo.rvo2: non-cooperating agents, removal, the avoidance share and the acceleration bound;
and the drop-in's promise for a simulator rebuilt every step (as CrowdNav builds them) with one
agent that does not avoid."""

import math
import random

import pytest

import vrvo.rvo2 as rvo2

# CrowdNav's humans: time step 0.25 s, neighborDist 10 m, maxNeighbors 10, timeHorizon 5 s,
# timeHorizonObst 5 s, radius 0.3 m, maxSpeed 1 m/s.
DT = 0.25
RADIUS = 0.3
SPEED = 1.0
PARAMS = (DT, 10.0, 10, 5.0, 5.0, RADIUS, SPEED)
#: A pair-step is a collision when the discs overlap by more than this (m), at any instant.
COLLISION_TOLERANCE = 1e-9
#: An agent is at fault when it moves towards the other faster than this (m/s) at first contact.
FAULT_SPEED = 1e-6
SEEDS = range(100)
HUMANS = 5
STEPS = 40


def first_contact(p, v, q, w, radii, dt):
    """The first instant (s, in [0, dt]) at which discs moving from `p` at `v` and from `q` at
    `w` overlap by more than the tolerance, or None; and their least gap over the step (m)."""
    dp = (q[0] - p[0], q[1] - p[1])
    dv = (w[0] - v[0], w[1] - v[1])
    a = dv[0] ** 2 + dv[1] ** 2
    b = dp[0] * dv[0] + dp[1] * dv[1]
    t_min = 0.0 if a == 0.0 else min(max(-b / a, 0.0), dt)
    closest = math.hypot(dp[0] + dv[0] * t_min, dp[1] + dv[1] * t_min)
    gap = closest - radii
    if gap >= -COLLISION_TOLERANCE:
        return None, gap
    c = dp[0] ** 2 + dp[1] ** 2 - radii**2
    if c <= 0.0:
        return 0.0, gap
    # The smaller root of |dp + dv t| = radii: the discs touch, then overlap.
    return (-b - math.sqrt(max(b * b - a * c, 0.0))) / a, gap


def moving_towards(p, v, q, w, t):
    """Whether the disc from `p` at `v` moves towards the one from `q` at `w` at time `t`."""
    d = (q[0] + w[0] * t - p[0] - v[0] * t, q[1] + w[1] * t - p[1] - v[1] * t)
    n = math.hypot(*d)
    if n == 0.0:
        return False
    return (v[0] * d[0] + v[1] * d[1]) / n > FAULT_SPEED


def crossing(seed):
    """CrowdNav's circle crossing: `HUMANS` humans on a circle of radius 3 m (random angles, at
    least a disc apart), each going to its antipode, and a robot that goes straight from (0, -4)
    to (0, 4) at 1 m/s, a little off the centre line. Returns positions, goals and velocities, the
    robot last."""
    rng = random.Random(seed)
    positions = []
    while len(positions) < HUMANS:
        angle = rng.uniform(0.0, 2.0 * math.pi)
        noise = (rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5))
        p = (3.0 * math.cos(angle) + noise[0], 3.0 * math.sin(angle) + noise[1])
        if all(math.dist(p, o) > 2 * RADIUS + 0.2 for o in positions):
            positions.append(p)
    goals = [(-p[0], -p[1]) for p in positions]
    x = rng.uniform(-0.5, 0.5)
    positions.append((x, -4.0))
    goals.append((x, 4.0))
    velocities = [(0.0, 0.0)] * HUMANS + [(0.0, SPEED)]
    return positions, goals, velocities


def preferred(p, goal):
    """The velocity towards `goal` at `SPEED`, slower within a step of it."""
    d = (goal[0] - p[0], goal[1] - p[1])
    n = math.hypot(*d)
    if n < 1e-9:
        return (0.0, 0.0)
    s = min(SPEED, n / DT)
    return (d[0] / n * s, d[1] / n * s)


def rebuilt_step(positions, goals, velocities, planner, robot_cooperates):
    """One step of a simulator made for it alone, as CrowdNav does: every agent added with its
    position and velocity, the robot (the last) declared non-cooperating unless
    `robot_cooperates`. Returns the new positions and velocities."""
    sim = rvo2.PyRVOSimulator(*PARAMS, planner=planner)
    robot = len(positions) - 1
    for p, v in zip(positions, velocities):
        sim.addAgent(p, 10.0, 10, 5.0, 5.0, RADIUS, SPEED, v)
    if not robot_cooperates:
        sim.setAgentCooperating(robot, False)
    for i, (p, g) in enumerate(zip(positions, goals)):
        sim.setAgentPrefVelocity(i, preferred(p, g))
    sim.doStep()
    n = len(positions)
    return [sim.getAgentPosition(i) for i in range(n)], [sim.getAgentVelocity(i) for i in range(n)]


def run_crossings(planner, robot_cooperates=False):
    """Every seed's crossing, checked over each step for every pair (linear motions: exact).

    Returns (collisions, at fault of a human, least gap between a human and the robot in m,
    seeds where the robot came within 0.5 m of a human's disc)."""
    collisions = at_fault = close_seeds = 0
    least = math.inf
    for seed in SEEDS:
        positions, goals, velocities = crossing(seed)
        robot = HUMANS
        close = False
        for _ in range(STEPS):
            new_positions, velocities = rebuilt_step(
                positions, goals, velocities, planner, robot_cooperates
            )
            for i in range(HUMANS):
                for j in range(i + 1, HUMANS + 1):
                    p, v, q, w = positions[i], velocities[i], positions[j], velocities[j]
                    t, gap = first_contact(p, v, q, w, 2 * RADIUS, DT)
                    if j == robot:
                        least = min(least, gap)
                        close = close or gap < 0.5
                    if t is None:
                        continue
                    collisions += 1
                    # A human is at fault when it moves towards the other at first contact (in a
                    # pair of humans, either one).
                    if moving_towards(p, v, q, w, t) or (
                        j != robot and moving_towards(q, w, p, v, t)
                    ):
                        at_fault += 1
            positions = new_positions
        close_seeds += close
    return collisions, at_fault, least, close_seeds


def test_vrvo_agents_never_run_into_a_non_cooperating_agent_in_simulators_rebuilt_every_step():
    """Issue 31's done-when. Measured on the commit that added it: 1,015 pair-steps of overlap
    in 99 of the 100 seeds, none at fault of a V-RVO agent (each one at rest: its cell empty
    within the robot's stopping distance, it holds and the robot, which never brakes, runs into
    it; least gap -0.599 m). The README of crates/vrvo-py says more."""
    collisions, at_fault, least, close_seeds = run_crossings("vrvo")
    measured = (
        f"{len(SEEDS)} seeds x {STEPS} steps: {collisions} collisions, {at_fault} at fault of a "
        f"V-RVO agent, least gap to the robot {least:.4f} m, robot within 0.5 m in "
        f"{close_seeds} seeds"
    )
    # The crossings do test something: in most seeds the robot passes close to a human.
    assert close_seeds >= len(SEEDS) // 2, measured
    assert at_fault == 0, measured


def test_a_non_cooperating_agent_goes_straight_at_its_preferred_velocity():
    sim = rvo2.PyRVOSimulator(*PARAMS, planner="vrvo")
    human = sim.addAgent((0.0, 0.0))
    robot = sim.addAgent((0.0, -2.0))
    assert sim.isAgentCooperating(robot)
    sim.setAgentCooperating(robot, False)
    assert not sim.isAgentCooperating(robot) and sim.isAgentCooperating(human)
    sim.setAgentPrefVelocity(robot, (0.0, 3.0))  # beyond maxSpeed: 1 m/s
    for step in range(1, 9):
        sim.doStep()
        x, y = sim.getAgentPosition(robot)
        assert x == 0.0 and abs(y - (-2.0 + SPEED * DT * step)) < 1e-12
        assert sim.getAgentNumAgentNeighbors(robot) == 0


def test_removing_an_agent_moves_the_later_ones_down_by_one():
    sim = rvo2.PyRVOSimulator(*PARAMS)
    for x in range(4):
        sim.addAgent((float(x), 0.0))
    sim.setAgentCooperating(3, False)
    sim.removeAgent(1)
    assert sim.getNumAgents() == 3
    assert [sim.getAgentPosition(i)[0] for i in range(3)] == [0.0, 2.0, 3.0]
    assert not sim.isAgentCooperating(2)
    with pytest.raises(ValueError, match="agent 3 does not exist: the simulator has 3 agents"):
        sim.removeAgent(3)
    with pytest.raises(OverflowError):
        sim.removeAgent(-1)
    assert sim.getNumAgents() == 3


def test_the_avoidance_share_reads_back_and_is_refused_outside_zero_to_one():
    sim = rvo2.PyRVOSimulator(*PARAMS)
    a = sim.addAgent((0.0, 0.0))
    assert sim.getAgentAvoidanceShare(a) == 0.5
    sim.setAgentAvoidanceShare(a, 0.8)
    assert sim.getAgentAvoidanceShare(a) == 0.8
    for bad in (0.0, 1.5, math.nan):
        with pytest.raises(ValueError, match=r"avoidanceShare must be in \(0, 1\]"):
            sim.setAgentAvoidanceShare(a, bad)
    assert sim.getAgentAvoidanceShare(a) == 0.8
    with pytest.raises(ValueError, match="does not exist"):
        sim.setAgentCooperating(1, False)


def test_a_bounded_acceleration_bounds_each_velocity_change_in_simulators_rebuilt_every_step():
    accel = 2.0
    positions, goals, velocities = crossing(7)
    positions, goals, velocities = positions[:HUMANS], goals[:HUMANS], velocities[:HUMANS]
    start = list(positions)
    for _ in range(STEPS):
        sim = rvo2.PyRVOSimulator(*PARAMS, planner="vrvo")
        for i, (p, v, g) in enumerate(zip(positions, velocities, goals)):
            sim.addAgent(p, 10.0, 10, 5.0, 5.0, RADIUS, SPEED, v)
            assert sim.getAgentMaxAcceleration(i) == math.inf
            sim.setAgentMaxAcceleration(i, accel)
            sim.setAgentPrefVelocity(i, preferred(p, g))
        sim.doStep()
        new = [sim.getAgentVelocity(i) for i in range(HUMANS)]
        for v, w in zip(velocities, new):
            assert math.dist(v, w) <= accel * DT + 1e-12
        positions = [sim.getAgentPosition(i) for i in range(HUMANS)]
        velocities = new
    for p, s, g in zip(positions, start, goals):
        assert math.dist(p, g) < math.dist(s, g) - 1.0, "each human went some way to its goal"


def test_an_acceleration_bound_reads_back_and_is_refused_unless_positive():
    sim = rvo2.PyRVOSimulator(*PARAMS, planner="vrvo")
    a = sim.addAgent((0.0, 0.0))
    sim.setAgentMaxAcceleration(a, 1.5)
    assert sim.getAgentMaxAcceleration(a) == 1.5
    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(ValueError, match="maxAcceleration must be finite and positive"):
            sim.setAgentMaxAcceleration(a, bad)
    assert sim.getAgentMaxAcceleration(a) == 1.5
    sim.setAgentMaxAcceleration(a, math.inf)
    assert sim.getAgentMaxAcceleration(a) == math.inf
    with pytest.raises(ValueError, match="does not exist"):
        sim.setAgentMaxAcceleration(1, 1.0)
