"""vrvo.VRvo, vrvo.Orca, vrvo.Bvc: one agent's command from its state and its neighbours."""

import math

import numpy as np
import pytest

import vrvo
import vrvo.rvo2 as rvo2


def body(x, y, vx, vy, radius=0.25, max_speed=2.0, max_accel=1.0, dynamics="single", planner="vrvo"):
    """A neighbour as the planners take it: its state, its own limits, dynamics and planner."""
    return {
        "position": (x, y),
        "velocity": (vx, vy),
        "radius": radius,
        "max_speed": max_speed,
        "max_accel": max_accel,
        "dynamics": dynamics,
        "planner": planner,
    }


@pytest.mark.parametrize("cls", [vrvo.VRvo, vrvo.Orca, vrvo.Bvc])
def test_free_agent_heads_for_its_goal_at_full_speed(cls):
    kind, (vx, vy) = cls().plan((0.0, 0.0), (0.0, 0.0), (5.0, 0.0))
    assert kind == "velocity"
    assert (vx, vy) == pytest.approx((2.0, 0.0), abs=1e-9)


def test_vrvo_swerves_right_round_a_neighbour_ahead():
    p = vrvo.VRvo()
    ahead = [body(1.0, 0.0, -2.0, 0.0)]
    kind, (vx, vy) = p.plan((0.0, 0.0), (2.0, 0.0), (5.0, 0.0), ahead)
    assert kind == "velocity"
    assert vy < 0.0  # right of the goal direction: the right-hand preference
    assert math.hypot(vx, vy) <= 2.0 + 1e-9


def test_orca_planner_equals_the_drop_in_step():
    # One ORCA velocity both ways: the planner towards a goal, the drop-in with the preferred
    # velocity the planner derives from it (2 m/s towards the goal).
    p = vrvo.Orca(radius=0.25, max_speed=2.0, dt=0.1, time_horizon=2.0)
    kind, v = p.plan((0.0, 0.0), (1.0, 0.0), (5.0, 0.0), [body(1.0, 0.1, -1.0, 0.0, planner="orca")])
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
    kind, v = p.plan((0.0, 0.0), (0.0, 0.0), (5.0, 0.0), [body(0.3, 0.0, 0.0, 0.0)])
    assert kind in ("brake", "velocity") and p.fallback == "no_cell"
    assert v == (0.0, 0.0)


def test_obstacles_bound_the_cell():
    wall = [(1.0, -2.0), (1.5, -2.0), (1.5, 2.0), (1.0, 2.0)]
    p = vrvo.Bvc(obstacles=[wall])
    kind, (vx, _) = p.plan((0.0, 0.0), (0.0, 0.0), (5.0, 0.0))
    # The pure cell stops short of the wall: at most the gap minus the radius in one step.
    assert kind == "velocity" and vx * 0.1 <= 1.0 - 0.25 + 1e-9


def test_a_neighbour_row_without_its_reach_inputs_is_refused_naming_them():
    p = vrvo.VRvo()
    # The old rows: x, y, vx, vy, radius, without the neighbour's own limits and dynamics.
    with pytest.raises(
        ValueError,
        match=r"^neighbours row 1 is not a dict: .* lacks max_speed, max_accel, dynamics, planner$",
    ):
        p.plan((0.0, 0.0), (0.0, 0.0), (5.0, 0.0), [body(2.0, 0.0, 0.0, 0.0), [1.0, 0.0, 0.0, 0.0, 0.25]])
    with pytest.raises(ValueError, match=r"^neighbours row 0 is not a dict: "):
        p.plan((0.0, 0.0), (0.0, 0.0), (5.0, 0.0), np.array([[1.0, 0.0, -2.0, 0.0, 0.25]]))
    partial = body(1.0, 0.0, -2.0, 0.0)
    del partial["max_accel"], partial["dynamics"]
    with pytest.raises(ValueError, match=r"^neighbours row 0 lacks max_accel, dynamics \("):
        p.plan((0.0, 0.0), (0.0, 0.0), (5.0, 0.0), [partial])


def test_a_moving_obstacle_without_its_max_accel_is_refused():
    p = vrvo.VRvo()
    with pytest.raises(ValueError, match=r"^moving_obstacles row 0 is not a dict: .* lacks max_accel$"):
        p.plan((0.0, 0.0), (0.0, 0.0), (5.0, 0.0), None, [[1.0, 0.0, -1.0, 0.0, 0.25]])
    with pytest.raises(ValueError, match=r"^moving_obstacles row 0 lacks max_accel \("):
        p.plan((0.0, 0.0), (0.0, 0.0), (5.0, 0.0), None, [{"position": (1, 0), "velocity": (0, 0), "radius": 0.25}])


#: Agents of the equivalence test: (start, goal, parameters). Crossing paths near the origin, with
#: different radii, limits, dynamics, planners and neighbour counts (max_neighbors=1: the others
#: reach its cell by the reach rule alone). Deadlock resolution off: the world's yielding moves a
#: stuck agent's goal, which a planner called with the goal does not do.
CROSSING = [
    ((-2.0, 0.1), (2.0, 0.0), dict(radius=0.3, max_speed=1.5, max_accel=0.8, planner="vrvo",
                                   dynamics="single")),
    ((2.0, -0.1), (-2.0, 0.2), dict(radius=0.25, max_speed=2.0, max_accel=1.5, planner="vrvo",
                                    dynamics="double", max_neighbors=1)),
    ((0.1, -2.0), (0.0, 2.0), dict(radius=0.2, max_speed=1.2, max_accel=1.0, planner="bvc",
                                   dynamics="single")),
    ((-0.2, 2.1), (0.3, -2.0), dict(radius=0.35, max_speed=1.8, max_accel=2.0, planner="orca",
                                    dynamics="single", neighbor_dist=3.0)),
]


#: What a neighbour's dict takes of an agent's parameters.
BODY_KEYS = ("radius", "max_speed", "max_accel", "dynamics", "planner")


def crossing_world():
    world = vrvo.World(dt=0.1, threads=1)
    for start, goal, params in CROSSING:
        world.add_agent(start, goal, deadlock=False, **params)
    return world


def test_planners_given_the_worlds_bodies_command_what_the_world_commands():
    world = crossing_world()
    classes = {"vrvo": vrvo.VRvo, "bvc": vrvo.Bvc, "orca": vrvo.Orca}
    planners = [
        classes[params["planner"]](dt=0.1, **{k: v for k, v in params.items() if k != "planner"})
        for _, _, params in CROSSING
    ]
    goals = [goal for _, goal, _ in CROSSING]
    interacting = 0
    for step in range(40):
        positions, velocities = world.positions(), world.velocities()
        bodies = [
            body(*positions[j], *velocities[j], **{k: CROSSING[j][2][k] for k in BODY_KEYS})
            for j in range(len(CROSSING))
        ]
        planned = [
            p.plan(positions[i], velocities[i], goals[i], bodies[:i] + bodies[i + 1:])
            for i, p in enumerate(planners)
        ]
        world.step()
        # Exactly: the same inputs through the same rule and the same planner code.
        assert planned == world.commands(), step
        gaps = [np.linalg.norm(positions[i] - positions[j]) for i in range(4) for j in range(i)]
        interacting += min(gaps) < 1.5
    # The agents came close enough for their neighbours to shape the commands.
    assert interacting > 5
    assert world.metrics()["collisions"] == 0


@pytest.mark.parametrize("cls, planner", [(vrvo.VRvo, "vrvo"), (vrvo.Orca, "orca"), (vrvo.Bvc, "bvc")])
def test_default_planner_commands_what_a_default_world_agent_is_commanded(cls, planner):
    # Both take their defaults from the same Rust values (AgentSpec's, WorldConfig's dt): a goal
    # nearer than one step at full speed makes the command depend on dt and max_speed.
    world = vrvo.World(threads=1)
    world.add_agent((0.0, 0.0), (0.13, 0.04), planner=planner)
    world.step()
    command = cls().plan((0.0, 0.0), (0.0, 0.0), (0.13, 0.04))
    assert [command] == world.commands()
    kind, (vx, vy) = command
    assert kind == "velocity" and (vx, vy) != (0.0, 0.0)


def test_max_neighbors_does_not_drop_a_body_that_could_reach_the_cell():
    # Two neighbours within reach (0.25 + 0.25 m radii, 0.2 m each per step): a count of one
    # keeps both, as the world's rule does, so the plan is the one with the full count.
    near = body(0.7, 0.0, -1.0, 0.0)
    also_near = body(0.3, 0.65, 0.0, -1.0)
    start, velocity, goal = (0.0, 0.0), (1.0, 0.0), (5.0, 0.0)
    capped = vrvo.VRvo(max_neighbors=1).plan(start, velocity, goal, [near, also_near])
    full = vrvo.VRvo(max_neighbors=20).plan(start, velocity, goal, [near, also_near])
    nearest_only = vrvo.VRvo(max_neighbors=20).plan(start, velocity, goal, [near])
    assert capped == full
    # The second neighbour matters: without it the plan differs.
    assert full != nearest_only
