"""vrvo.VRvo, vrvo.Orca, vrvo.Bvc: one agent's command from its state and its neighbours."""

import math

import numpy as np
import pytest

import vrvo
import vrvo.rvo2 as rvo2


@pytest.mark.parametrize("cls", [vrvo.VRvo, vrvo.Orca, vrvo.Bvc])
def test_free_agent_heads_for_its_goal_at_full_speed(cls):
    kind, (vx, vy) = cls().plan((0.0, 0.0), (0.0, 0.0), (5.0, 0.0))
    assert kind == "velocity"
    assert (vx, vy) == pytest.approx((2.0, 0.0), abs=1e-9)


def test_vrvo_swerves_right_round_a_neighbour_ahead():
    p = vrvo.VRvo()
    ahead = np.array([[1.0, 0.0, -2.0, 0.0, 0.25]])
    kind, (vx, vy) = p.plan((0.0, 0.0), (2.0, 0.0), (5.0, 0.0), ahead)
    assert kind == "velocity"
    assert vy < 0.0  # right of the goal direction: the right-hand preference
    assert math.hypot(vx, vy) <= 2.0 + 1e-9


def test_orca_planner_equals_the_drop_in_step():
    # One ORCA velocity both ways: the planner towards a goal, the drop-in with the preferred
    # velocity the planner derives from it (2 m/s towards the goal).
    p = vrvo.Orca(radius=0.25, max_speed=2.0, dt=0.1, time_horizon=2.0)
    kind, v = p.plan((0.0, 0.0), (1.0, 0.0), (5.0, 0.0), [[1.0, 0.1, -1.0, 0.0, 0.25]])
    sim = rvo2.PyRVOSimulator(0.1, 5.0, 20, 2.0, 2.0, 0.25, 2.0)
    a = sim.addAgent((0.0, 0.0), 5.0, 20, 2.0, 2.0, 0.25, 2.0, (1.0, 0.0))
    b = sim.addAgent((1.0, 0.1), 5.0, 20, 2.0, 2.0, 0.25, 2.0, (-1.0, 0.0))
    sim.setAgentPrefVelocity(a, (2.0, 0.0))
    sim.setAgentPrefVelocity(b, (-2.0, 0.0))
    sim.doStep()
    assert kind == "velocity"
    assert v == pytest.approx(sim.getAgentVelocity(a), abs=1e-12)


def test_double_integrator_gets_an_acceleration_within_its_bound():
    p = vrvo.VRvo(dynamics="double", max_accel=1.0)
    kind, (ax, ay) = p.plan((0.0, 0.0), (0.0, 0.0), (5.0, 0.0))
    assert kind == "acceleration"
    assert ax > 0.0 and math.hypot(ax, ay) <= 1.0 + 1e-9


def test_overlapping_neighbour_makes_vrvo_stop_with_a_fallback():
    p = vrvo.VRvo()
    kind, v = p.plan((0.0, 0.0), (0.0, 0.0), (5.0, 0.0), np.array([[0.3, 0.0, 0.0, 0.0, 0.25]]))
    assert kind in ("brake", "velocity") and p.fallback == "no_cell"
    assert v == (0.0, 0.0)


def test_obstacles_bound_the_cell():
    wall = [(1.0, -2.0), (1.5, -2.0), (1.5, 2.0), (1.0, 2.0)]
    p = vrvo.Bvc(obstacles=[wall])
    kind, (vx, _) = p.plan((0.0, 0.0), (0.0, 0.0), (5.0, 0.0))
    # The pure cell stops short of the wall: at most the gap minus the radius in one step.
    assert kind == "velocity" and vx * 0.1 <= 1.0 - 0.25 + 1e-9
