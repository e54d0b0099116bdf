"""Type stubs of the Rust extension `vrvo._vrvo` (re-exported as `vrvo` and `vrvo.rvo2`).

Units: metres, seconds, m/s, m/s². Points and vectors are pairs `(x, y)`; arrays are float64.
"""

import os
from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

Vec2 = Union[Tuple[float, float], Sequence[float], npt.NDArray[np.floating[Any]]]
Array = npt.ArrayLike
Planner = Literal["vrvo", "orca", "bvc", "none"]
Dynamics = Literal["single", "double", "differential-drive"]
CommandKind = Literal["velocity", "acceleration", "unicycle", "brake"]
Fallback = Literal["all_blocked", "degenerate_cell", "no_cell", "no_safe_plan", "orca_infeasible"]
Command = Tuple[CommandKind, Tuple[float, float]]

class _Neighbour(TypedDict):
    """Another agent around the planning one, at the same instant: every key is required."""

    position: Vec2  # m
    velocity: Vec2  # m/s
    radius: float  # m
    max_speed: float  # its own, m/s
    max_accel: float  # its own, m/s²
    dynamics: Dynamics  # its own
    planner: Planner  # its own: whether it cooperates, or is a moving obstacle to V-RVO and BVC

class _MovingObstacle(TypedDict):
    """A body that avoids no one, at the same instant: every key is required."""

    position: Vec2  # m
    velocity: Vec2  # m/s
    radius: float  # m
    max_accel: float  # its own, m/s²: the planner keeps its stopping distance free

__version__: str

def crowd(n: int, seed: int = 1) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Starts and goals, two `(n, 2)` arrays, of the benchmark crowd: one agent per 1.5 m², each
    goal at most 8 m from its start; the same for the same seed."""

class World:
    """A simulated world: agents with their planners and dynamics, and static obstacles.

    Agents are numbered 0, 1, ... in order of addition; every array has one row per agent in that
    order. Bad input raises `ValueError` or `TypeError` with the message `vrvo run` prints.
    Parameters left `None` take the Rust defaults: `vrvo_sim::WorldConfig::default()`'s for the
    world, `vrvo_sim::AgentSpec::default()`'s for agents.
    """

    def __init__(
        self,
        dt: Optional[float] = None,
        threads: int = 0,
        goal_tolerance: Optional[float] = None,
        guidance: Optional[bool] = None,
        bounds: Optional[Tuple[Vec2, Vec2]] = None,
        name: Optional[str] = None,
    ) -> None:
        """An empty world with time step `dt` (s), planning on `threads` threads (0: one per core;
        the results are the same for any count), agents arrived within `goal_tolerance` (m) of
        their goals, global guidance round static obstacles, and optional walls
        `bounds = ((x_min, y_min), (x_max, y_max))` (m) that clip V-RVO and BVC cells. `None`:
        `vrvo_sim::WorldConfig::default()`'s value."""

    @staticmethod
    def from_scenario(path: Union[str, os.PathLike[str]], threads: int = 0) -> "World":
        """The world of a scenario file (`docs/scenario-format.md`). A bad file raises
        `ValueError("file:line:col: message")`, an unreadable one `OSError`."""

    @staticmethod
    def crowd(n: int, planner: Optional[Planner] = None, threads: int = 0) -> "World":
        """The Rust step benchmarks' crowd of `n` agents (see `crowd`), deadlock resolution off,
        already 5 steps in; `planner=None`: `vrvo_sim::PlannerKind::default()`."""

    def add_agent(
        self,
        position: Vec2,
        goal: Vec2,
        radius: Optional[float] = None,
        max_speed: Optional[float] = None,
        max_accel: Optional[float] = None,
        planner: Optional[Planner] = None,
        dynamics: Optional[Dynamics] = None,
        velocity: Optional[Vec2] = None,
        neighbor_dist: Optional[float] = None,
        max_neighbors: Optional[int] = None,
        time_horizon: Optional[float] = None,
        time_horizon_obst: Optional[float] = None,
        deadlock: Optional[bool] = None,
    ) -> int:
        """Adds an agent (m, m/s, m/s², s); returns its number. Refused when it overlaps one.
        Every parameter left `None` is `vrvo_sim::AgentSpec::default()`'s (velocity: at rest)."""

    def add_agents(
        self,
        positions: Array,
        goals: Array,
        radius: Optional[float] = None,
        max_speed: Optional[float] = None,
        max_accel: Optional[float] = None,
        planner: Optional[Planner] = None,
        dynamics: Optional[Dynamics] = None,
        neighbor_dist: Optional[float] = None,
        max_neighbors: Optional[int] = None,
        time_horizon: Optional[float] = None,
        time_horizon_obst: Optional[float] = None,
        deadlock: Optional[bool] = None,
    ) -> List[int]:
        """Adds agents at rest at the rows of the `(N, 2)` arrays `positions` and `goals`, all or
        none, with the parameters (and defaults) of `add_agent`; returns their numbers."""

    def add_obstacle(self, vertices: Array) -> int:
        """Adds a convex polygon obstacle (its vertices, `(K, 2)`, either orientation); returns
        its number."""

    def step(self, n: int = 1) -> None:
        """Advances the world by `n` steps of `dt`, with the GIL released."""

    def run(self, max_steps: int) -> Dict[str, Any]:
        """Steps until every agent has arrived or the world has run `max_steps` steps in all;
        returns `metrics()`. The GIL is released while it runs."""

    def __len__(self) -> int:
        """Number of agents."""

    @property
    def step_count(self) -> int:
        """Steps taken."""

    @property
    def time(self) -> float:
        """Simulated time (s)."""

    @property
    def dt(self) -> float:
        """The time step (s)."""

    @property
    def last_step_s(self) -> float:
        """Wall time of the last step (s), measured in Rust around the world's step alone (a
        `step()` from Python takes this plus the binding's overhead); NaN before the first."""

    def positions(self) -> npt.NDArray[np.float64]:
        """Positions (m), `(N, 2)`."""

    def velocities(self) -> npt.NDArray[np.float64]:
        """Velocities (m/s), `(N, 2)`."""

    def headings(self) -> npt.NDArray[np.float64]:
        """Headings (rad, in `(-π, π]`, counter-clockwise from +x), `(N,)`: a differential
        drive's own, for the integrators the direction they last moved in."""

    def goals(self) -> npt.NDArray[np.float64]:
        """Goals (m), `(N, 2)`."""

    def commands(self) -> List[Command]:
        """The command each agent's planner gave in the last step, as `VRvo.plan` returns it;
        `("brake", (0, 0))` before the first step and for an agent whose planner refused."""

    def arrived(self) -> npt.NDArray[np.bool_]:
        """Whether each agent is within the goal tolerance of its goal, `(N,)`."""

    def set_goals(self, goals: Array) -> None:
        """New goals, an `(N, 2)` array (m). Agents keep their states, parameters, path lengths
        and deadlock records; their routes and arrival times start afresh. Refused, changing
        nothing, when a goal is not finite."""

    def remove_agent(self, agent: int) -> None:
        """Removes agent number `agent`; every later agent's number goes down by one. The
        per-agent figures then cover the agents present; collisions so far stay counted.
        `IndexError` for a number out of range."""

    def set_planner(self, agent: int, planner: Planner) -> None:
        """Agent number `agent` plans with `planner` from the next step on. `"none"` declares it
        non-cooperating: it drives straight to its goal, and V-RVO and BVC agents plan around it
        as a moving obstacle, so they are never at fault if it runs into them (ORCA agents, as in
        RVO2, still take only half). `IndexError` for a number out of range, `ValueError` for an
        unknown planner."""

    def set_avoidance_share(self, agent: int, share: float) -> None:
        """Agent number `agent`'s share, in (0, 1], of each pair's avoidance when it plans with
        ORCA (RVO2's 0.5 by default; the scenario key `avoidance_share`): ORCA's guarantee for a
        pair holds while the two shares add up to at least 1. V-RVO and BVC do not use it.
        `IndexError` for a number out of range, `ValueError` for a share outside (0, 1]."""

    def metrics(self) -> Dict[str, Any]:
        """The run's figures, with the keys of `metrics.json`."""

    def events(self) -> List[Dict[str, Any]]:
        """Events since the last call, each a dict with "kind" ("collision", "mode" or
        "fallback"), "step" and "agent" (its number). Collisions add "time", "other"
        (("agent" | "static_obstacle" | "moving_obstacle", number)), "clearance" (m, negative),
        "point" and "at_fault"; mode changes "from", "to", "partner" and "cause"; fallbacks
        "fallback"."""

class _Planner:
    """One agent's planner; its `plan` selects the neighbours by the world's rule.

    The guarantee (two V-RVO or BVC agents planned so never collide within the step) holds when
    the caller gives every body within `r + reach + max_j (r_j + reach_j)` of the agent (radii,
    plus how far each can get within the step and for a double integrator its braking distance),
    each body's true limits and dynamics, every state from the same instant, and the other agents
    plan by the same rule (`vrvo_planner::Surroundings`). Given fewer, it is gone.
    """

    def __init__(
        self,
        radius: Optional[float] = None,
        max_speed: Optional[float] = None,
        max_accel: Optional[float] = None,
        dt: Optional[float] = None,
        dynamics: Optional[Dynamics] = None,
        neighbor_dist: Optional[float] = None,
        max_neighbors: Optional[int] = None,
        time_horizon: Optional[float] = None,
        time_horizon_obst: Optional[float] = None,
        obstacles: Optional[Sequence[Array]] = None,
        max_angular_speed: Optional[float] = None,
        max_reverse_speed: Optional[float] = None,
    ) -> None:
        """A planner for an agent of `radius` (m), `max_speed` (m/s) and `max_accel` (m/s²), for
        steps of `dt` (s); a `"differential-drive"` one turns at most `max_angular_speed` (rad/s)
        and reverses at most `max_reverse_speed` (m/s, at most `max_speed`). It selects neighbours by `neighbor_dist` (m) and `max_neighbors`, as
        the world does; cells are bounded by a square of half-side `neighbor_dist`; `obstacles`
        are convex polygons, each `(K, 2)`. `None`: `vrvo_sim::AgentSpec::default()`'s value,
        `dt` `vrvo_sim::WorldConfig::default()`'s."""

    def plan(
        self,
        position: Vec2,
        velocity: Vec2,
        goal: Vec2,
        neighbours: Optional[Sequence[Union[_Neighbour, Dict[str, Any]]]] = None,
        moving_obstacles: Optional[Sequence[Union[_MovingObstacle, Dict[str, Any]]]] = None,
        heading: Optional[float] = None,
    ) -> Command:
        """The command for the next step: `("velocity", v)`, `("acceleration", a)`,
        `("unicycle", (speed, angular_speed))` (m/s, rad/s; differential drives) or
        `("brake", (0, 0))`. `heading` (rad): the agent's own, required of a differential drive,
        ignored by the integrators. `neighbours`: every other agent around, each with its own limits,
        dynamics and planner; `moving_obstacles`: bodies that avoid no one. The planner's inputs
        are the `max_neighbors` nearest within `neighbor_dist`, plus for V-RVO and BVC every body
        that could reach the cell within the step. A row without a key (the old 5-column rows)
        raises `ValueError` naming the row and what it lacks."""

    @property
    def fallback(self) -> Optional[Fallback]:
        """The fallback of the last plan, or None."""

class VRvo(_Planner):
    """V-RVO: the buffered Voronoi cell and the RVO cones."""

class Orca(_Planner):
    """ORCA as RVO2 computes it, towards the goal at RVO2's example preferred velocity."""

class Bvc(_Planner):
    """The pure buffered Voronoi cell: the point of the cell closest to the goal."""

def set_default_planner(planner: Literal["orca", "vrvo", "bvc"]) -> None:
    """The planner of `PyRVOSimulator`s made from now on without `planner=` ("orca" until set)."""

def default_planner() -> Literal["orca", "vrvo", "bvc"]: ...

class PyRVOSimulator:
    """Python-RVO2's simulator: its method names and argument orders.

    `planner="orca"` gives RVO2's velocities; `planner="vrvo"` (or `"bvc"`) plans with V-RVO
    (BVC) towards `position + prefVelocity * timeHorizon` at no more than `|prefVelocity|`, for
    every agent added unless `setAgentPlanner` chooses its own. Agent and vertex
    numbers that do not exist raise `ValueError`.
    """

    def __init__(
        self,
        timeStep: float,
        neighborDist: float,
        maxNeighbors: int,
        timeHorizon: float,
        timeHorizonObst: float,
        radius: float,
        maxSpeed: float,
        velocity: Optional[Vec2] = None,
        *,
        planner: Optional[Literal["orca", "vrvo", "bvc"]] = None,
        threads: int = 1,
    ) -> None: ...
    @property
    def planner(self) -> Literal["orca", "vrvo", "bvc"]: ...
    def addAgent(
        self,
        pos: Vec2,
        neighborDist: Optional[float] = None,
        maxNeighbors: Optional[int] = None,
        timeHorizon: Optional[float] = None,
        timeHorizonObst: Optional[float] = None,
        radius: Optional[float] = None,
        maxSpeed: Optional[float] = None,
        velocity: Optional[Vec2] = None,
    ) -> int:
        """The position alone (the defaults) or with every parameter; returns the agent's number."""
    def addObstacle(self, vertices: Sequence[Vec2]) -> int:
        """A polygon, counter-clockwise (two vertices: a segment); returns its first vertex's
        number. Agents see it after `processObstacles()`."""
    def processObstacles(self) -> None: ...
    def doStep(self) -> float:
        """One step for every agent, with the GIL released; returns the time step."""
    def setAgentDefaults(
        self,
        neighborDist: float,
        maxNeighbors: int,
        timeHorizon: float,
        timeHorizonObst: float,
        radius: float,
        maxSpeed: float,
        velocity: Optional[Vec2] = None,
    ) -> None: ...
    def queryVisibility(self, point1: Vec2, point2: Vec2, radius: float = 0.0) -> bool: ...
    def setAgentPrefVelocity(self, agent_no: int, velocity: Vec2) -> None: ...
    def setAgentPosition(self, agent_no: int, position: Vec2) -> None: ...
    def setAgentVelocity(self, agent_no: int, velocity: Vec2) -> None: ...
    def setAgentRadius(self, agent_no: int, radius: float) -> None: ...
    def setAgentMaxSpeed(self, agent_no: int, max_speed: float) -> None: ...
    def setAgentMaxNeighbors(self, agent_no: int, max_neighbors: int) -> None: ...
    def setAgentNeighborDist(self, agent_no: int, neighbor_dist: float) -> None: ...
    def setAgentTimeHorizon(self, agent_no: int, time_horizon: float) -> None: ...
    def setAgentTimeHorizonObst(self, agent_no: int, time_horizon_obst: float) -> None: ...
    def setAgentPlanner(self, agent_no: int, planner: Literal["orca", "vrvo", "bvc"]) -> None: ...
    def getAgentPlanner(self, agent_no: int) -> Literal["orca", "vrvo", "bvc"]: ...
    def removeAgent(self, agent_no: int) -> None: ...
    def setAgentCooperating(self, agent_no: int, cooperating: bool) -> None: ...
    def isAgentCooperating(self, agent_no: int) -> bool: ...
    def setAgentAvoidanceShare(self, agent_no: int, share: float) -> None: ...
    def getAgentAvoidanceShare(self, agent_no: int) -> float: ...
    def setAgentMaxAcceleration(self, agent_no: int, max_acceleration: float) -> None: ...
    def getAgentMaxAcceleration(self, agent_no: int) -> float: ...
    def setTimeStep(self, time_step: float) -> None: ...
    def getAgentPosition(self, agent_no: int) -> Tuple[float, float]: ...
    def getAgentVelocity(self, agent_no: int) -> Tuple[float, float]: ...
    def getAgentPrefVelocity(self, agent_no: int) -> Tuple[float, float]: ...
    def getAgentRadius(self, agent_no: int) -> float: ...
    def getAgentMaxSpeed(self, agent_no: int) -> float: ...
    def getAgentMaxNeighbors(self, agent_no: int) -> int: ...
    def getAgentNeighborDist(self, agent_no: int) -> float: ...
    def getAgentTimeHorizon(self, agent_no: int) -> float: ...
    def getAgentTimeHorizonObst(self, agent_no: int) -> float: ...
    def getAgentNumAgentNeighbors(self, agent_no: int) -> int: ...
    def getAgentAgentNeighbor(self, agent_no: int, neighbor_no: int) -> int: ...
    def getAgentNumObstacleNeighbors(self, agent_no: int) -> int: ...
    def getAgentObstacleNeighbor(self, agent_no: int, neighbor_no: int) -> int: ...
    def getAgentNumORCALines(self, agent_no: int) -> int: ...
    def getAgentORCALine(self, agent_no: int, line_no: int) -> Tuple[float, float, float, float]: ...
    def getGlobalTime(self) -> float: ...
    def getTimeStep(self) -> float: ...
    def getNumAgents(self) -> int: ...
    def getNumObstacleVertices(self) -> int: ...
    def getObstacleVertex(self, vertex_no: int) -> Tuple[float, float]: ...
    def getNextObstacleVertexNo(self, vertex_no: int) -> int: ...
    def getPrevObstacleVertexNo(self, vertex_no: int) -> int: ...
