"""vrvo.World: built by hand or from a scenario, stepped, read as numpy arrays."""

import time

import numpy as np
import pytest

import vrvo
from conftest import SCENARIOS, releases_the_gil

#: The keys of metrics.json (vrvo_sim::Metrics).
METRICS_KEYS = {
    "scenario", "planner", "dynamics", "agents", "steps", "sim_time_s", "all_arrived", "arrived",
    "makespan_s", "collisions", "colliding_pairs", "at_fault_collisions", "obstacle_collisions",
    "moving_obstacle_collisions", "min_clearance_m", "min_obstacle_clearance_m",
    "deadlocks_detected", "deadlocks_resolved", "deadlocks_cleared", "deadlocks_unresolved",
    "swaps_started", "swaps_completed", "fallbacks", "fallbacks_by_kind", "mean_path_length_m",
    "mean_speed_mps", "path_length_ratio", "us_per_agent_step", "threads", "interrupted",
}


def head_on(planner="vrvo"):
    w = vrvo.World(dt=0.1, threads=1)
    w.add_agent((-3.0, 0.0), (3.0, 0.0), planner=planner)
    w.add_agent((3.0, 0.0), (-3.0, 0.0), planner=planner)
    return w


def test_head_on_pair_arrives_without_collision():
    w = head_on()
    m = w.run(500)
    assert m["all_arrived"] and m["collisions"] == 0
    assert w.arrived().tolist() == [True, True]
    np.testing.assert_allclose(w.positions(), w.goals(), atol=0.05)


def test_metrics_have_the_keys_of_metrics_json():
    w = head_on()
    w.step(3)
    m = w.metrics()
    assert set(m) == METRICS_KEYS
    assert m["steps"] == 3 and m["agents"] == 2 and m["planner"] == "vrvo"


def test_arrays_are_n_by_2_float64_in_order_of_addition():
    w = head_on()
    for a in (w.positions(), w.velocities(), w.goals()):
        assert a.shape == (2, 2) and a.dtype == np.float64
    np.testing.assert_array_equal(w.positions(), [[-3, 0], [3, 0]])
    np.testing.assert_array_equal(w.goals(), [[3, 0], [-3, 0]])
    w.step()
    # Full speed towards the goal in the first step (2 m/s, dt 0.1 s).
    assert np.linalg.norm(w.velocities(), axis=1) == pytest.approx([2.0, 2.0])
    assert w.step_count == 1 and w.time == pytest.approx(0.1) and len(w) == 2


def test_step_n_equals_n_single_steps():
    a, b = head_on(), head_on()
    a.step(7)
    for _ in range(7):
        b.step()
    np.testing.assert_array_equal(a.positions(), b.positions())


def test_add_agents_from_arrays_and_obstacle():
    w = vrvo.World(threads=2)
    starts = np.array([[-4.0, y] for y in (-1.0, 0.0, 1.0)])
    ids = w.add_agents(starts, starts * [-1, 1], planner="orca")
    assert ids == [0, 1, 2]
    assert w.add_obstacle([(-0.5, -3.0), (0.5, -3.0), (0.5, -2.0), (-0.5, -2.0)]) == 0
    m = w.run(400)
    assert m["all_arrived"] and m["obstacle_collisions"] == 0


def test_from_scenario_runs_the_paper_circle_collision_free():
    w = vrvo.World.from_scenario(SCENARIOS / "paper" / "circle-25.toml", threads=2)
    assert len(w) == 25 and w.dt == 0.1
    m = w.run(2000)
    assert m["scenario"] == "circle-25"
    assert m["all_arrived"] and m["collisions"] == 0


def test_set_goals_sends_agents_to_new_goals():
    w = head_on()
    w.step(5)
    before = w.positions()
    new = np.array([[0.0, 3.0], [0.0, -3.0]])
    w.set_goals(new)
    np.testing.assert_array_equal(w.goals(), new)
    np.testing.assert_array_equal(w.positions(), before)
    m = w.run(600)
    assert m["all_arrived"] and m["collisions"] == 0
    np.testing.assert_allclose(w.positions(), new, atol=0.05)


def test_set_goals_refuses_a_wrong_shape_and_changes_nothing():
    w = head_on()
    with pytest.raises(ValueError, match=r"goals must have shape \(2, 2\), got \(3, 2\)"):
        w.set_goals(np.zeros((3, 2)))
    with pytest.raises(ValueError, match=r"goals must have shape \(N, 2\), got \(2, 3\)"):
        w.set_goals(np.zeros((2, 3)))
    np.testing.assert_array_equal(w.goals(), [[3, 0], [-3, 0]])


def test_events_report_collisions_of_non_reactive_agents():
    w = vrvo.World(threads=1)
    w.add_agent((-1.0, 0.0), (1.0, 0.0), planner="none")
    w.add_agent((1.0, 0.0), (-1.0, 0.0), planner="none")
    w.step(10)
    events = w.events()
    collisions = [e for e in events if e["kind"] == "collision"]
    assert collisions, events
    e = collisions[0]
    assert e["agent"] == 0 and e["other"] == ("agent", 1)
    assert e["clearance"] < 0 and isinstance(e["at_fault"], bool)
    assert w.events() == []  # taken
    assert w.metrics()["collisions"] == len(collisions)


def test_step_releases_the_gil():
    w = vrvo.World(threads=1)
    n = 30
    xs = np.arange(n, dtype=float)
    starts = np.array([[x, y] for x in xs for y in xs])
    w.add_agents(starts, starts[::-1])
    # Had step held the GIL, this thread could not have run between its start and its end.
    assert releases_the_gil(lambda: w.step(10))


def fig4(deadlock):
    """The paper's Fig. 4 (as crates/vrvo-sim/tests/deadlock.rs): a corridor closed by four agents
    at their goals, five more standing elsewhere, and agent 9 that must get behind the row."""
    w = vrvo.World(bounds=((-5.0, -1.2), (5.0, 1.2)), threads=1)
    for y in (-0.9, -0.3, 0.3, 0.9):
        w.add_agent((0.0, y), (0.0, y), deadlock=deadlock)
    for p in [(2.5, 0.6), (2.5, -0.6), (3.5, 0.0), (-2.0, 0.8), (-2.0, -0.8)]:
        w.add_agent(p, p, deadlock=deadlock)
    w.add_agent((-3.5, 0.1), (1.5, 0.0), deadlock=deadlock)
    return w


def test_fig4_blocked_agent_gets_through_with_resolution_and_its_modes_are_events():
    w = fig4(deadlock=True)
    m = w.run(1500)
    assert m["all_arrived"] and m["collisions"] == 0
    modes = [e for e in w.events() if e["kind"] == "mode"]
    assert m["deadlocks_detected"] >= 1
    assert modes[0]["agent"] == 9 and modes[0]["to"] == "deadlock"
    assert modes[0]["cause"] == "detected"


def test_fig4_blocked_agent_stays_short_without_resolution():
    w = fig4(deadlock=False)
    m = w.run(1500)
    assert m["arrived"] == 9 and m["collisions"] == 0
    assert w.arrived().tolist() == [True] * 9 + [False]
    assert not [e for e in w.events() if e["kind"] == "mode"]


def test_last_step_time_is_measured_inside_the_python_call():
    w = vrvo.World.crowd(500, "orca", 1)
    assert w.step_count == 5  # the crowd is five steps in
    t0 = time.perf_counter()
    w.step()
    elapsed = time.perf_counter() - t0
    assert 0.0 < w.last_step_s <= elapsed
    assert np.isnan(vrvo.World().last_step_s)


def test_commands_are_the_planners_last_commands():
    w = head_on()
    assert w.commands() == [("brake", (0.0, 0.0))] * 2
    w.step(3)
    commands = w.commands()
    assert [kind for kind, _ in commands] == ["velocity", "velocity"]
    # A single integrator takes its velocity command as its velocity.
    np.testing.assert_array_equal(np.array([v for _, v in commands]), w.velocities())


def test_remove_agent_renumbers_the_later_agents_and_refuses_a_number_out_of_range():
    w = vrvo.World(dt=0.1, threads=1)
    for y in (0.0, 2.0, 4.0):
        w.add_agent((-3.0, y), (3.0, y))
    w.step(3)
    last = w.positions()[2].copy()
    w.remove_agent(1)
    assert len(w) == 2
    np.testing.assert_array_equal(w.positions()[1], last)
    with pytest.raises(IndexError, match="agent 2 out of range"):
        w.remove_agent(2)
    assert w.run(500)["all_arrived"]


def test_an_agent_set_to_none_drives_through_vrvo_agents_who_are_never_at_fault():
    rng = np.random.default_rng(7)
    for _ in range(20):
        w = vrvo.World(dt=0.1, threads=1)
        angles = np.sort(rng.uniform(0.0, 2.0 * np.pi, 8))
        for a in angles:
            p = 4.0 * np.array([np.cos(a), np.sin(a)])
            if all(np.linalg.norm(p - q) > 0.6 for q in w.positions()):
                w.add_agent(tuple(p), tuple(-p))
        w.step(2)
        w.set_planner(0, "none")
        m = w.run(1500)
        assert m["at_fault_collisions"] == 0, m
        assert w.arrived()[0]
    with pytest.raises(ValueError):
        w.set_planner(0, "rvo3")
    with pytest.raises(IndexError):
        w.set_planner(len(w), "orca")


def test_an_orca_agent_with_the_smaller_avoidance_share_gives_way_less():
    def offsets(share):
        w = vrvo.World(dt=0.1, threads=1)
        w.add_agent((-4.0, 0.05), (4.0, 0.05), planner="orca")
        w.add_agent((4.0, -0.05), (-4.0, -0.05), planner="orca")
        w.set_avoidance_share(0, share)
        w.set_avoidance_share(1, 1.0 - share)
        largest = np.zeros(2)
        for _ in range(200):
            w.step()
            largest = np.maximum(largest, np.abs(w.positions()[:, 1] - [0.05, -0.05]))
        return largest, w.metrics()

    (a, b), m = offsets(0.2)
    assert a < 0.5 * b and m["collisions"] == 0 and m["all_arrived"], (a, b, m)
    w = vrvo.World(dt=0.1, threads=1)
    w.add_agent((0.0, 0.0), (1.0, 0.0))
    with pytest.raises(ValueError, match=r"avoidance_share must be in \(0, 1\]"):
        w.set_avoidance_share(0, 1.5)
    with pytest.raises(IndexError):
        w.set_avoidance_share(1, 0.5)
