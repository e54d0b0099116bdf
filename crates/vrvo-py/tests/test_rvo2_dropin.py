"""vrvo.rvo2.PyRVOSimulator: Python-RVO2's API, RVO2's trajectories with ORCA, and V-RVO."""

import csv
import math
import struct

import pytest

import vrvo.rvo2 as rvo2
from conftest import CONFORMANCE_TOLERANCE, RVO2_DATA, import_pyrvo, releases_the_gil

# RVO2's example program, in our words: four agents on the corners of a unit square, each asked to
# cross to the opposite corner, and a small triangle near the first one.
PARAMS = (1 / 60.0, 1.5, 5, 1.5, 2, 0.4, 2)
CORNERS = [(0, 0), (1, 0), (1, 1), (0, 1)]
PREFERRED = [(1, 1), (-1, 1), (-1, -1), (1, -1)]
TRIANGLE = [(0.1, 0.1), (-0.1, 0.1), (-0.1, -0.1)]


def example_program(sim, steps, snake_case=False):
    """Sets up the four agents and the obstacle on `sim` and returns the positions after each step.

    `snake_case` drives pyrvo's API (`add_agent`, `do_step`, ...) instead of Python-RVO2's.
    """

    def call(name, *args):
        if snake_case:
            name = "".join("_" + c.lower() if c.isupper() else c for c in name)
        return getattr(sim, name)(*args)

    agents = [call("addAgent", p) for p in CORNERS[:3]]
    # The fourth with every parameter spelled out, equal to the defaults.
    agents.append(call("addAgent", CORNERS[3], 1.5, 5, 1.5, 2, 0.4, 2, (0, 0)))
    call("addObstacle", TRIANGLE)
    call("processObstacles")
    for a, v in zip(agents, PREFERRED):
        call("setAgentPrefVelocity", a, v)
    out = []
    for _ in range(steps):
        call("doStep")
        row = []
        for a in agents:
            p = call("getAgentPosition", a)
            row.append(p.to_tuple() if hasattr(p, "to_tuple") else p)
        out.append(row)
    return out


def test_example_program_runs_with_only_the_import_changed():
    sim = rvo2.PyRVOSimulator(*PARAMS)
    trajectory = example_program(sim, 20)
    assert sim.getNumAgents() == 4
    assert sim.getNumObstacleVertices() == 3
    assert sim.getGlobalTime() == pytest.approx(20 / 60.0)
    assert sim.getTimeStep() == pytest.approx(1 / 60.0)
    assert sim.getAgentRadius(3) == 0.4
    # Every agent moved towards the opposite corner.
    for start, pref, end in zip(CORNERS, PREFERRED, trajectory[-1]):
        progress = (end[0] - start[0]) * pref[0] + (end[1] - start[1]) * pref[1]
        assert progress > 0.0


def test_orca_gives_pyrvo_trajectories_on_the_example_program():
    pyrvo = import_pyrvo()
    ours = example_program(rvo2.PyRVOSimulator(*PARAMS), 300)
    theirs = example_program(pyrvo.RVOSimulator(*PARAMS), 300, snake_case=True)
    worst = max(
        math.dist(p, q) for a, b in zip(ours, theirs) for p, q in zip(a, b)
    )
    assert worst < CONFORMANCE_TOLERANCE, worst


def f32(x):
    return struct.unpack("f", struct.pack("f", x))[0]


def load_reference(n):
    frames = {}
    with open(RVO2_DATA / f"circle_N{n}.csv", newline="") as f:
        for row in csv.DictReader(f):
            frames.setdefault(int(row["step"]), []).append(
                (float(row["x"]), float(row["y"]))
            )
    return [frames[k] for k in sorted(frames)]


@pytest.mark.parametrize("n,radius", [(4, 2.0), (10, 3.0)])
def test_orca_gives_rvo2_reference_trajectories_on_the_circle(n, radius):
    # The driver of the reference data (its README): starts computed in double, cast to float;
    # preferred velocity 2 m/s towards the antipode, or the step that reaches it within 0.2 m.
    reference = load_reference(n)
    sim = rvo2.PyRVOSimulator(0.1, 5.0, 20, 2.0, 2.0, 0.25, 2.0)
    goals = []
    for i in range(n):
        a = 2 * math.pi * i / n
        p = (f32(radius * math.cos(a)), f32(radius * math.sin(a)))
        sim.addAgent(p)
        goals.append((-p[0], -p[1]))
    worst = 0.0
    for step in range(1, len(reference)):
        for i, g in enumerate(goals):
            x, y = sim.getAgentPosition(i)
            d = math.hypot(g[0] - x, g[1] - y)
            if d > 0.2:
                v = (2 * (g[0] - x) / d, 2 * (g[1] - y) / d)
            else:
                v = ((g[0] - x) / 0.1, (g[1] - y) / 0.1)
            sim.setAgentPrefVelocity(i, v)
        sim.doStep()
        for i in range(n):
            worst = max(worst, math.dist(sim.getAgentPosition(i), reference[step][i]))
    assert len(reference) == 2001
    assert worst < CONFORMANCE_TOLERANCE, worst


def test_vrvo_moves_a_free_agent_at_its_preferred_velocity():
    sim = rvo2.PyRVOSimulator(0.1, 5.0, 10, 2.0, 2.0, 0.25, 2.0, planner="vrvo")
    a = sim.addAgent((0.0, 0.0))
    sim.setAgentPrefVelocity(a, (1.0, 0.5))
    sim.doStep()
    vx, vy = sim.getAgentVelocity(a)
    assert vx == pytest.approx(1.0, abs=1e-9)
    assert vy == pytest.approx(0.5, abs=1e-9)
    assert sim.getAgentPosition(a) == pytest.approx((0.1, 0.05), abs=1e-9)


def test_vrvo_caps_a_preferred_velocity_beyond_max_speed():
    sim = rvo2.PyRVOSimulator(0.1, 5.0, 10, 2.0, 2.0, 0.25, 2.0, planner="vrvo")
    a = sim.addAgent((0.0, 0.0))
    sim.setAgentPrefVelocity(a, (0.0, 5.0))
    sim.doStep()
    assert sim.getAgentVelocity(a) == pytest.approx((0.0, 2.0), abs=1e-9)


def test_vrvo_agent_with_zero_preferred_velocity_stays():
    sim = rvo2.PyRVOSimulator(0.1, 5.0, 10, 2.0, 2.0, 0.25, 2.0, planner="vrvo")
    a = sim.addAgent((1.0, 2.0))
    sim.doStep()
    assert sim.getAgentPosition(a) == (1.0, 2.0)


def min_distance(sim):
    n = sim.getNumAgents()
    pos = [sim.getAgentPosition(i) for i in range(n)]
    return min(math.dist(pos[i], pos[j]) for i in range(n) for j in range(i + 1, n))


def test_vrvo_keeps_the_example_agents_apart():
    sim = rvo2.PyRVOSimulator(*PARAMS, planner="vrvo")
    trajectory = example_program(sim, 300)
    closest = min(
        math.dist(row[i], row[j]) for row in trajectory for i in range(4) for j in range(i + 1, 4)
    )
    assert closest >= 2 * 0.4 - 1e-9
    # Agent 0 starts on the triangle: V-RVO builds it no cell and holds it (RVO2's ORCA pushes
    # it off). The other three go round it and cross the square.
    assert trajectory[-1][0] == (0.0, 0.0)
    for start, pref, end in list(zip(CORNERS, PREFERRED, trajectory[-1]))[1:]:
        progress = (end[0] - start[0]) * pref[0] + (end[1] - start[1]) * pref[1]
        assert progress > 1.0


def circle_sim(planner, threads, n=60):
    sim = rvo2.PyRVOSimulator(0.1, 5.0, 10, 2.0, 2.0, 0.25, 2.0, planner=planner, threads=threads)
    radius = 8.0
    for i in range(n):
        a = 2 * math.pi * i / n
        sim.addAgent((radius * math.cos(a), radius * math.sin(a)))
    return sim


def run_circle(sim, steps):
    n = sim.getNumAgents()
    for _ in range(steps):
        for i in range(n):
            # Towards the centre and beyond, at 2 m/s (1 m/s within a metre of it).
            x, y = sim.getAgentPosition(i)
            d = max(math.hypot(x, y), 1.0)
            sim.setAgentPrefVelocity(i, (-2 * x / d, -2 * y / d))
        sim.doStep()
    return [sim.getAgentPosition(i) for i in range(n)]


@pytest.mark.parametrize("planner", ["orca", "vrvo"])
def test_any_thread_count_gives_the_same_trajectories(planner):
    one = run_circle(circle_sim(planner, 1), 40)
    two = run_circle(circle_sim(planner, 2), 40)
    assert one == two


def test_vrvo_circle_has_no_collision():
    sim = circle_sim("vrvo", 2)
    for _ in range(20):
        run_circle(sim, 5)
        assert min_distance(sim) >= 0.5 - 1e-9


def test_do_step_releases_the_gil():
    sim = circle_sim("vrvo", 1, n=400)
    run_circle(sim, 1)
    # While doStep holds the GIL no other thread can run Python code; released, it can.
    assert releases_the_gil(sim.doStep)


def test_setters_and_getters_round_trip():
    sim = rvo2.PyRVOSimulator(*PARAMS)
    a = sim.addAgent((0, 0))
    sim.setAgentPosition(a, (2.0, 3.0))
    sim.setAgentVelocity(a, (0.5, -0.5))
    sim.setAgentRadius(a, 0.3)
    sim.setAgentMaxSpeed(a, 1.5)
    sim.setAgentMaxNeighbors(a, 7)
    sim.setAgentNeighborDist(a, 4.0)
    sim.setAgentTimeHorizon(a, 3.0)
    sim.setAgentTimeHorizonObst(a, 1.0)
    assert sim.getAgentPosition(a) == (2.0, 3.0)
    assert sim.getAgentVelocity(a) == (0.5, -0.5)
    assert sim.getAgentRadius(a) == 0.3
    assert sim.getAgentMaxSpeed(a) == 1.5
    assert sim.getAgentMaxNeighbors(a) == 7
    assert sim.getAgentNeighborDist(a) == 4.0
    assert sim.getAgentTimeHorizon(a) == 3.0
    assert sim.getAgentTimeHorizonObst(a) == 1.0
    sim.setAgentDefaults(2.0, 3, 1.0, 1.0, 0.2, 1.0, (0.1, 0.0))
    b = sim.addAgent((5, 5))
    assert sim.getAgentRadius(b) == 0.2
    assert sim.getAgentVelocity(b) == (0.1, 0.0)


def test_neighbours_and_orca_lines_of_the_last_step():
    sim = rvo2.PyRVOSimulator(*PARAMS)
    example_program(sim, 1)
    # Agent 0 sees the other three (within 1.5 m). It stands on the triangle's long edge, so it
    # sees no edge from outside (RVO2's rule); agent 1 sees that edge.
    assert sim.getAgentNumAgentNeighbors(0) == 3
    assert sorted(sim.getAgentAgentNeighbor(0, k) for k in range(3)) == [1, 2, 3]
    assert sim.getAgentNumObstacleNeighbors(0) == 0
    assert sim.getAgentNumObstacleNeighbors(1) > 0
    assert sim.getAgentObstacleNeighbor(1, 0) in (0, 1, 2)
    assert sim.getAgentNumORCALines(0) >= 3
    px, py, dx, dy = sim.getAgentORCALine(0, 0)
    assert math.hypot(dx, dy) == pytest.approx(1.0)
    assert sim.getNextObstacleVertexNo(0) == 1
    assert sim.getPrevObstacleVertexNo(0) == 2
    assert sim.getObstacleVertex(1) == (-0.1, 0.1)


def test_query_visibility_sees_round_the_triangle_only():
    sim = rvo2.PyRVOSimulator(*PARAMS)
    sim.addObstacle(TRIANGLE)
    # Before processObstacles the agents see no obstacle, as in RVO2.
    assert sim.queryVisibility((-1, 0), (1, 0))
    sim.processObstacles()
    assert not sim.queryVisibility((-1, 0), (1, 0))
    assert sim.queryVisibility((-1, 1), (1, 1))
    assert sim.queryVisibility((-1, 0.5), (1, 0.5))
    assert not sim.queryVisibility((-1, 0.5), (1, 0.5), 0.5)


def test_vrvo_agent_asked_into_an_obstacle_stops_before_it():
    sim = rvo2.PyRVOSimulator(0.1, 5.0, 10, 2.0, 2.0, 0.25, 2.0, planner="vrvo")
    a = sim.addAgent((-3.0, 0.05))
    sim.addObstacle([(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)])
    sim.processObstacles()
    for _ in range(100):
        sim.setAgentPrefVelocity(a, (2.0, 0.0))
        sim.doStep()
        x, y = sim.getAgentPosition(a)
        # Distance from the centre to the square, at least the radius.
        dx, dy = max(abs(x) - 0.5, 0.0), max(abs(y) - 0.5, 0.0)
        assert math.hypot(dx, dy) >= 0.25 - 1e-9
    # Asked to go straight through, it stops at the cell's point nearest its goal, touching the
    # square: routing round obstacles is the preferred velocity's job, as with RVO2.
    assert sim.getAgentPosition(a)[0] == pytest.approx(-0.75, abs=1e-6)
    assert sim.getAgentVelocity(a) == pytest.approx((0.0, 0.0), abs=1e-6)


def test_planner_getter_names_the_engine_chosen():
    assert rvo2.PyRVOSimulator(*PARAMS).planner == "orca"
    assert rvo2.PyRVOSimulator(*PARAMS, planner="orca").planner == "orca"
    assert rvo2.PyRVOSimulator(*PARAMS, planner="vrvo").planner == "vrvo"
    assert rvo2.PyRVOSimulator(*PARAMS, planner="bvc").planner == "bvc"
    with pytest.raises(ValueError, match=r"^unknown planner `none`, expected one of: orca, vrvo, bvc$"):
        rvo2.PyRVOSimulator(*PARAMS, planner="none")


def test_an_agents_own_planner_replaces_the_simulators_default():
    sim = rvo2.PyRVOSimulator(*PARAMS)
    a = sim.addAgent((0.0, 0.0))
    b = sim.addAgent((5.0, 0.0))
    sim.setAgentPlanner(b, "vrvo")
    assert (sim.getAgentPlanner(a), sim.getAgentPlanner(b)) == ("orca", "vrvo")
    for agent in (a, b):
        sim.setAgentPrefVelocity(agent, (0.5, 0.0))
    sim.doStep()
    # V-RVO plans from the world's neighbour rule, not ORCA's lines: it leaves none.
    assert sim.getAgentNumORCALines(b) == 0
    assert sim.getAgentPosition(b)[0] > 5.0
    with pytest.raises(ValueError, match=r"^unknown planner `rvo`, expected one of: orca, vrvo, bvc$"):
        sim.setAgentPlanner(a, "rvo")
    with pytest.raises(ValueError, match=r"^agent 2 does not exist: the simulator has 2 agents$"):
        sim.getAgentPlanner(2)


def test_the_module_default_planner_serves_simulators_made_without_planner():
    assert rvo2.default_planner() == "orca"
    try:
        rvo2.set_default_planner("vrvo")
        assert rvo2.default_planner() == "vrvo"
        # Positional arguments only, as CrowdNav makes its simulators.
        sim = rvo2.PyRVOSimulator(*PARAMS)
        assert sim.planner == "vrvo"
        assert sim.getAgentPlanner(sim.addAgent((0.0, 0.0))) == "vrvo"
        assert rvo2.PyRVOSimulator(*PARAMS, planner="orca").planner == "orca"
        with pytest.raises(ValueError, match=r"^unknown planner `rvo`, expected one of: orca, vrvo, bvc$"):
            rvo2.set_default_planner("rvo")
        assert rvo2.default_planner() == "vrvo"
    finally:
        rvo2.set_default_planner("orca")
    assert rvo2.PyRVOSimulator(*PARAMS).planner == "orca"
