"""Headings: World.headings() and the planners' differential drives."""

import math

import numpy as np
import pytest

import vrvo


def angle_gap(a, b):
    """The absolute difference of two angles (rad), wrapped into [0, π]."""
    return np.abs((np.asarray(a) - np.asarray(b) + math.pi) % (2 * math.pi) - math.pi)


#: Differential drives crossing near the origin, one per planner, each starting off its goal's
#: direction (it must turn first): (start, goal, planner).
CROSSING_DRIVES = [
    ((-2.0, 0.1), (2.0, 0.0), "vrvo"),
    ((2.0, -0.1), (-2.0, 0.2), "vrvo"),
    ((0.1, -2.0), (0.0, 2.0), "bvc"),
    ((-0.2, 2.1), (0.3, -2.0), "orca"),
]


def drives_world():
    world = vrvo.World(dt=0.1, threads=1)
    for start, goal, planner in CROSSING_DRIVES:
        world.add_agent(start, goal, planner=planner, dynamics="differential-drive", deadlock=False)
    return world


def test_headings_are_one_float_per_agent_in_the_half_open_circle():
    world = drives_world()
    headings = world.headings()
    assert headings.shape == (len(CROSSING_DRIVES),)
    assert headings.dtype == np.float64
    # A differential drive without a heading starts facing its goal.
    for h, (start, goal, _) in zip(headings, CROSSING_DRIVES):
        assert h == pytest.approx(math.atan2(goal[1] - start[1], goal[0] - start[0]))
    world.step(30)
    headings = world.headings()
    assert np.all((headings > -math.pi) & (headings <= math.pi))


def test_differential_drive_headings_turn_and_follow_the_velocity_when_moving():
    world = drives_world()
    start = world.headings()
    turned = np.zeros(len(CROSSING_DRIVES))
    moving_checked = 0
    for _ in range(60):
        before = world.headings()
        world.step()
        headings, velocities = world.headings(), world.velocities()
        turned = np.maximum(turned, angle_gap(headings, start))
        speeds = np.linalg.norm(velocities, axis=1)
        moving = speeds > 1e-6
        # A unicycle moves along its heading (none of these may reverse).
        directions = np.arctan2(velocities[:, 1], velocities[:, 0])
        assert np.all(angle_gap(directions[moving], headings[moving]) < 1e-9)
        moving_checked += int(moving.sum())
        # No heading jumps by more than a step of the default turning rate allows.
        assert np.all(angle_gap(headings, before) <= 0.1 * math.pi + 1e-9)
    assert moving_checked > 100
    # Crossing, each drive turned away from its start heading to pass the others.
    assert np.all(turned > 0.05), turned
    assert world.metrics()["collisions"] == 0


def test_integrator_headings_are_the_direction_of_motion():
    world = vrvo.World(dt=0.1, threads=1)
    world.add_agent((0.0, 0.0), (0.0, 3.0))
    world.add_agent((0.0, 5.0), (-3.0, 2.0), dynamics="double")
    world.step(5)
    velocities = world.velocities()
    directions = np.arctan2(velocities[:, 1], velocities[:, 0])
    assert np.all(angle_gap(world.headings(), directions) < 1e-9)
    # Going north, roughly (V-RVO's cell and cones bend it a little).
    assert world.headings()[0] == pytest.approx(math.pi / 2, abs=0.05)


def test_planners_given_the_worlds_headings_command_what_the_world_commands_its_drives():
    world = drives_world()
    classes = {"vrvo": vrvo.VRvo, "bvc": vrvo.Bvc, "orca": vrvo.Orca}
    planners = [classes[p](dt=0.1, dynamics="differential-drive") for _, _, p in CROSSING_DRIVES]
    goals = [goal for _, goal, _ in CROSSING_DRIVES]
    unicycles = 0
    for step in range(40):
        positions, velocities, headings = world.positions(), world.velocities(), world.headings()
        bodies = [
            {"position": tuple(positions[j]), "velocity": tuple(velocities[j]), "radius": 0.25,
             "max_speed": 2.0, "max_accel": 1.0, "dynamics": "differential-drive",
             "planner": CROSSING_DRIVES[j][2]}
            for j in range(len(CROSSING_DRIVES))
        ]
        planned = [
            p.plan(positions[i], velocities[i], goals[i], bodies[:i] + bodies[i + 1:],
                   heading=float(headings[i]))
            for i, p in enumerate(planners)
        ]
        world.step()
        assert planned == world.commands(), step
        unicycles += sum(kind == "unicycle" for kind, _ in planned)
    assert unicycles > 100


def test_a_differential_drive_turns_towards_a_goal_behind_it():
    planner = vrvo.VRvo(dynamics="differential-drive", max_angular_speed=1.5)
    kind, (speed, angular_speed) = planner.plan((0.0, 0.0), (0.0, 0.0), (-3.0, 0.5), heading=0.0)
    assert kind == "unicycle"
    # The goal is behind and to the left: it turns left, as fast as it may.
    assert angular_speed == pytest.approx(1.5)
    assert 0.0 <= speed <= 2.0


def test_a_differential_drive_plan_needs_its_heading():
    with pytest.raises(ValueError, match="heading"):
        vrvo.Orca(dynamics="differential-drive").plan((0.0, 0.0), (0.0, 0.0), (1.0, 0.0))
    # The integrators ignore it.
    assert vrvo.Orca().plan((0.0, 0.0), (0.0, 0.0), (1.0, 0.0), heading=2.0)[0] == "velocity"


def test_differential_drive_turning_limits_are_checked():
    with pytest.raises(ValueError, match="max_angular_speed"):
        vrvo.VRvo(dynamics="differential-drive", max_angular_speed=0.0)
    with pytest.raises(ValueError, match="max_reverse_speed"):
        vrvo.Bvc(dynamics="differential-drive", max_speed=1.0, max_reverse_speed=1.5)
