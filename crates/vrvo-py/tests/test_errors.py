"""Bad input raises ValueError or TypeError with the CLI's message, and never crashes."""

import numpy as np
import pytest

import vrvo
import vrvo.rvo2 as rvo2


def test_scenario_error_is_the_clis_file_line_col_message(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\ndt = -1\n')
    with pytest.raises(ValueError) as e:
        vrvo.World.from_scenario(bad)
    # What `vrvo check` prints for this file.
    assert str(e.value) == f"{bad}:2:6: `dt` must be positive, got -1 s"


def test_missing_scenario_file_is_an_os_error(tmp_path):
    missing = tmp_path / "missing.toml"
    with pytest.raises(OSError, match=f"^{missing}: cannot read the file"):
        vrvo.World.from_scenario(missing)


def test_overlapping_agent_is_refused_with_the_clis_message():
    w = vrvo.World()
    w.add_agent((0.0, 0.0), (1.0, 1.0))
    with pytest.raises(ValueError) as e:
        w.add_agent((0.1, 0.0), (1.0, 1.0))
    assert str(e.value) == "simulation: agent 1 at [0.1, 0.0] overlaps agent 0"
    assert len(w) == 1


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"radius": -1.0}, "simulation: agent radius must be finite and positive, got -1"),
        ({"max_speed": 0.0}, "simulation: agent max_speed must be finite and positive, got 0"),
        ({"planner": "rvo"}, "unknown planner `rvo`, expected one of: vrvo, orca, bvc, none"),
        ({"dynamics": "triple"},
         "unknown dynamics `triple`, expected one of: single, double, differential-drive"),
        ({"goal": (np.nan, 0.0)}, "simulation: agent goal is not finite"),
    ],
)
def test_bad_agent_parameters_are_value_errors(kwargs, message):
    w = vrvo.World()
    args = {"position": (0.0, 0.0), "goal": (1.0, 0.0), **kwargs}
    with pytest.raises(ValueError) as e:
        w.add_agent(**args)
    assert str(e.value) == message


def test_non_numbers_are_type_errors():
    w = vrvo.World()
    with pytest.raises(TypeError, match=r"position must be a pair of numbers \(x, y\)"):
        w.add_agent("ab", (1.0, 0.0))
    with pytest.raises(TypeError, match=r"position must be a pair of numbers"):
        w.add_agent((1.0, 2.0, 3.0), (1.0, 0.0))
    with pytest.raises(TypeError, match=r"goals must be an \(N, 2\) array of numbers"):
        w.add_agents([[0.0, 0.0]], "nonsense")


def test_bad_world_settings_are_value_errors():
    with pytest.raises(ValueError, match=r"^simulation: dt must be finite and positive, got 0$"):
        vrvo.World(dt=0.0)
    with pytest.raises(ValueError, match=r"goal_tolerance must be finite and positive"):
        vrvo.World(goal_tolerance=-1.0)


def test_bad_obstacle_names_the_obstacle():
    w = vrvo.World()
    with pytest.raises(ValueError, match=r"^static obstacle 0: .*at least 3"):
        w.add_obstacle([(0.0, 0.0), (1.0, 0.0)])
    with pytest.raises(TypeError, match=r"obstacle vertices must be an \(N, 2\) array"):
        w.add_obstacle("square")


def test_bad_neighbours_name_the_row_and_what_is_wrong():
    p = vrvo.VRvo()

    def neighbour(**change):
        row = {"position": (1.0, 0.0), "velocity": (0.0, 0.0), "radius": 0.25, "max_speed": 2.0,
               "max_accel": 1.0, "dynamics": "single", "planner": "vrvo"}
        row.update(change)
        return row

    with pytest.raises(ValueError, match=r"^neighbours row 0 is not a dict: "):
        p.plan((0, 0), (0, 0), (1, 0), np.zeros((1, 4)))
    with pytest.raises(ValueError, match=r"^neighbours row 1: position is not finite$"):
        p.plan((0, 0), (0, 0), (1, 0), [neighbour(), neighbour(position=(np.inf, 0))])
    with pytest.raises(ValueError, match=r"^neighbours row 0: max_accel must be finite and positive, got 0"):
        p.plan((0, 0), (0, 0), (1, 0), [neighbour(max_accel=0.0)])
    with pytest.raises(ValueError, match=r"^neighbours row 0: unknown dynamics `triple`"):
        p.plan((0, 0), (0, 0), (1, 0), [neighbour(dynamics="triple")])
    with pytest.raises(ValueError, match=r"^neighbours row 0: unknown key `max_acc`, expected: "):
        p.plan((0, 0), (0, 0), (1, 0), [neighbour(max_acc=1.0)])
    with pytest.raises(ValueError, match=r"agent position is not finite"):
        p.plan((np.nan, 0), (0, 0), (1, 0))
    with pytest.raises(ValueError, match=r"radius must be finite and positive, got 0"):
        vrvo.Orca(radius=0.0)


def test_drop_in_refuses_bad_input():
    with pytest.raises(ValueError, match=r"timeStep must be finite and positive, got 0"):
        rvo2.PyRVOSimulator(0.0, 1.5, 5, 1.5, 2, 0.4, 2)
    with pytest.raises(ValueError, match=r"unknown planner `none`, expected one of: orca, vrvo, bvc"):
        rvo2.PyRVOSimulator(0.1, 1.5, 5, 1.5, 2, 0.4, 2, planner="none")
    sim = rvo2.PyRVOSimulator(0.1, 1.5, 5, 1.5, 2, 0.4, 2)
    with pytest.raises(ValueError, match=r"agent 0 does not exist: the simulator has 0 agents"):
        sim.getAgentPosition(0)
    with pytest.raises(TypeError, match=r"addAgent takes the position alone"):
        sim.addAgent((0, 0), 1.5)
    with pytest.raises(ValueError, match=r"radius must be finite and positive, got -1"):
        sim.addAgent((0, 0), 1.5, 5, 1.5, 2, -1.0, 2, (0, 0))
    a = sim.addAgent((0, 0))
    with pytest.raises(ValueError, match=r"velocity is not finite"):
        sim.setAgentPrefVelocity(a, (np.nan, 0))
    with pytest.raises(ValueError, match=r"maxSpeed must be finite and positive, got 0"):
        sim.setAgentMaxSpeed(a, 0.0)
    with pytest.raises(ValueError, match=r"obstacle: .*2"):
        sim.addObstacle([(0, 0)])
    with pytest.raises(ValueError, match=r"obstacle vertex 5 does not exist"):
        sim.getObstacleVertex(5)
    with pytest.raises(OverflowError):
        sim.setAgentMaxNeighbors(a, -1)


def test_drop_in_vrvo_refuses_a_segment_obstacle_at_process_time():
    sim = rvo2.PyRVOSimulator(0.1, 1.5, 5, 1.5, 2, 0.4, 2, planner="vrvo")
    sim.addObstacle([(0, 0), (1, 0)])
    with pytest.raises(ValueError, match=r"^obstacle for V-RVO: static obstacle 0"):
        sim.processObstacles()


def test_planning_error_in_a_step_is_a_value_error_and_the_simulator_stays_usable():
    # V-RVO refuses coordinates beyond 1e6 m (vrvo_planner::MAX_MAGNITUDE).
    sim = rvo2.PyRVOSimulator(0.1, 1.5, 5, 1.5, 2, 0.4, 2, planner="vrvo")
    a = sim.addAgent((0, 0))
    sim.setAgentPosition(a, (1e300, 0.0))
    with pytest.raises(ValueError, match=r"^agent 0: agent position"):
        sim.doStep()
    sim.setAgentPosition(a, (0.0, 0.0))
    sim.doStep()
    assert sim.getGlobalTime() == pytest.approx(0.1)
