"""Established sampling-based baselines from OMPL: ``rrt-star``, ``bit-star``, ``prm-star``, ``rrt-connect``.

Each robot is planned alone in R² (a disc robot that turns in place) against the scenario's
occupancy raster inflated by the robot radius plus ``clearance_margin_m`` (and half a cell
diagonal, so a free cell is free everywhere inside), then OMPL's path simplifier
(``simplifyMax``: vertex reduction, shortcutting, B-spline smoothing) runs. Planning is
bounded by ``iterations`` (calls of the termination condition, one per planner iteration),
never by wall time, and OMPL's seed generator is seeded from the plan seed, so one seed
gives one plan. PRM*'s own ``solve`` grows its roadmap in timed slices with a solution
thread; here the roadmap is grown by iterations only and queried with Dijkstra (scipy),
which keeps it deterministic. Robots meet only at run time (the reactive avoidance), as
for the swarm planners. ``ompl`` is imported when a baseline plans, not at import time.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from epso.errors import InputError
from epso.maps.occupancy import OccupancyGrid
from epso.metrics import MetricParams
from epso.params import param
from epso.planners.mapcache import map_cache
from epso.planners.registry import Planner, PlannerOutput, register_planner
from epso.planners.result import measure_robot
from epso.scenario.model import Scenario


@dataclass(frozen=True)
class OmplParams:
    """How an OMPL baseline searches: its iteration budget, the inflation and the collision-check step."""

    iterations: int = param(1000, 1, 1_000_000)
    """Planner iterations (termination-condition calls) per robot: the deterministic budget."""
    clearance_margin_m: float = param(0.2, 0.0, 10.0)
    """Inflation beyond the robot radius (as mpso-tuned keeps where space allows)."""
    check_step_m: float = param(0.1, 0.005, 5.0)
    """Spacing of the validity checks along a motion (the raster's cell: the inflation's half-diagonal covers it)."""
    range_m: float = param(10.0, 0.0, 1000.0)
    """Longest tree edge for RRT*/RRT-Connect (0: OMPL's default, a fifth of the world diagonal)."""
    simplify: bool = param(True)
    resolution_m: float = param(0.1, 0.01, 5.0)
    """Occupancy raster cell size of the collision checks."""


@dataclass(frozen=True)
class OmplConfig:
    """An OMPL baseline's config: the search part and the metrics part (shared with every planner)."""

    ompl: OmplParams = field(default_factory=OmplParams)
    metrics: MetricParams = field(default_factory=MetricParams)


def _ompl() -> tuple[Any, Any, Any]:
    """The ompl modules, or one clear InputError when the package is missing."""
    try:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou
    except ImportError:  # pragma: no cover - ompl is a core dependency
        raise InputError("planner: the OMPL baselines need the ompl package (pip install 'ompl>=2.0')") from None
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    return ob, og, ou


class FreeCells:
    """Point validity for OMPL from the raster: a state is valid when its cell clears the inflated robot."""

    def __init__(self, grid: OccupancyGrid, need: float) -> None:
        self.inv = 1.0 / grid.resolution
        self.ny, self.nx = grid.distance.shape
        self.free = (grid.distance > need + 0.5 * grid.resolution * np.sqrt(2.0)).ravel().tolist()

    def __call__(self, state: Any) -> bool:
        j = int(state[0] * self.inv)
        i = int(state[1] * self.inv)
        return 0 <= i < self.ny and 0 <= j < self.nx and self.free[i * self.nx + j]


class OmplPlanner(Planner):
    """One OMPL planner per robot on R², bounded by iterations; subclasses name the OMPL class."""

    Config = OmplConfig
    ompl_class: str = ""

    def prepare_map(self, scenario: Scenario) -> None:
        """The map's occupancy and distance raster (cached per geometry)."""
        map_cache(scenario, self.config.ompl.resolution_m)

    def solve(self, scenario: Scenario, seed: int) -> PlannerOutput:
        ob, og, ou = _ompl()
        c: OmplConfig = self.config
        grid = map_cache(scenario, c.ompl.resolution_m).grid
        ou.RNG.setSeed(int(seed) + 1)  # OMPL ignores seed 0; every RNG made after this is seeded from it
        valid = FreeCells(grid, scenario.robot.radius + c.ompl.clearance_margin_m)
        robots, checks = [], 0
        for i, r in enumerate(scenario.robots):
            path, conv, n = self.plan_one(ob, og, scenario, valid, r.start, r.goal)
            checks += n
            waypoints = path if len(path) else np.array([r.start], dtype=float)
            robots.append(measure_robot(scenario, i, waypoints, waypoints.copy(), c.metrics, conv))
        return PlannerOutput(tuple(robots), checks)

    def setup(self, ob: Any, og: Any, scenario: Scenario, valid: FreeCells, start: Any, goal: Any) -> Any:
        """A SimpleSetup on the world rectangle with the raster validity checker and path-length objective."""
        space = ob.RealVectorStateSpace(2)
        bounds = ob.RealVectorBounds(2)
        bounds.setLow(0, 0.0)
        bounds.setLow(1, 0.0)
        bounds.setHigh(0, float(scenario.world.width))
        bounds.setHigh(1, float(scenario.world.height))
        space.setBounds(bounds)
        ss = og.SimpleSetup(space)
        ss.setStateValidityChecker(valid)
        si = ss.getSpaceInformation()
        si.setStateValidityCheckingResolution(self.config.ompl.check_step_m / space.getMaximumExtent())
        s, g = space.allocState(), space.allocState()
        s[0], s[1] = float(start[0]), float(start[1])
        g[0], g[1] = float(goal[0]), float(goal[1])
        ss.setStartAndGoalStates(s, g, 1e-6)
        ss.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
        return ss

    def plan_one(
        self, ob: Any, og: Any, scenario: Scenario, valid: FreeCells, start: Any, goal: Any
    ) -> tuple[np.ndarray, list[float], int]:
        """One robot: (path (N, 2), best cost every budget/30 iterations, validity checks made)."""
        ss = self.setup(ob, og, scenario, valid, start, goal)
        planner = getattr(og, self.ompl_class)(ss.getSpaceInformation())
        if self.config.ompl.range_m > 0 and hasattr(planner, "setRange"):
            planner.setRange(self.config.ompl.range_m)
        ss.setPlanner(planner)
        ss.setup()
        budget = IterationBudget(self.config.ompl.iterations, planner)
        ss.solve(ob.PlannerTerminationCondition(budget))
        if not ss.haveExactSolutionPath():
            return np.zeros((0, 2)), budget.costs, ss.getSpaceInformation().getCheckedMotionCount()
        if self.config.ompl.simplify:
            ss.simplifySolution(0.0)
        return _points(ss.getSolutionPath()), budget.costs, ss.getSpaceInformation().getCheckedMotionCount()


class IterationBudget:
    """Termination condition: true after ``n`` calls from the planning thread; records the best cost as it goes."""

    def __init__(self, n: int, planner: Any = None) -> None:
        self.n, self.calls, self.planner = n, 0, planner
        self.thread = threading.get_ident()
        self.every = max(n // 30, 1)
        self.costs: list[float] = []

    def __call__(self) -> bool:
        if threading.get_ident() != self.thread:
            return self.calls >= self.n  # other threads only read the budget
        self.calls += 1
        if self.calls % self.every == 0 and hasattr(self.planner, "bestCost"):
            cost = float(self.planner.bestCost().value())
            if np.isfinite(cost):
                self.costs.append(cost)
        return self.calls > self.n


def _points(path: Any) -> np.ndarray:
    """An OMPL PathGeometric as an (N, 2) array."""
    return np.array([[path.getState(k)[0], path.getState(k)[1]] for k in range(path.getStateCount())], dtype=float)


@register_planner("rrt-star")
class RrtStar(OmplPlanner):
    """OMPL's RRT* (asymptotically optimal tree)."""

    description = "baseline: OMPL RRT* on the inflated map, simplified"
    ompl_class = "RRTstar"


@register_planner("bit-star")
class BitStar(OmplPlanner):
    """OMPL's BIT* (batch informed trees)."""

    description = "baseline: OMPL BIT* on the inflated map, simplified"
    ompl_class = "BITstar"


@register_planner("rrt-connect")
class RrtConnect(OmplPlanner):
    """OMPL's RRT-Connect (bidirectional, not optimising: the fast feasible baseline)."""

    description = "baseline: OMPL RRT-Connect on the inflated map, simplified"
    ompl_class = "RRTConnect"


@register_planner("prm-star")
class PrmStar(OmplPlanner):
    """OMPL's PRM* roadmap, grown by iterations, queried with Dijkstra (deterministic; module docstring)."""

    description = "baseline: OMPL PRM* roadmap on the inflated map, Dijkstra query, simplified"
    ompl_class = "PRMstar"

    @classmethod
    def default_config(cls) -> OmplConfig:
        """250 milestones: each costs about 30 motion checks, and 250 connect the thesis maps."""
        return OmplConfig(ompl=OmplParams(iterations=250))

    def plan_one(
        self, ob: Any, og: Any, scenario: Scenario, valid: FreeCells, start: Any, goal: Any
    ) -> tuple[np.ndarray, list[float], int]:
        ss = self.setup(ob, og, scenario, valid, start, goal)
        si = ss.getSpaceInformation()
        planner = og.PRMstar(si)
        ss.setPlanner(planner)
        ss.setup()
        ss.solve(ob.plannerAlwaysTerminatingCondition())  # adds start and goal, allocates the samplers
        planner.growRoadmapPtc(ob.PlannerTerminationCondition(IterationBudget(self.config.ompl.iterations)))
        data = ob.PlannerData(si)
        planner.getPlannerData(data)
        states = [data.getVertex(k).getState() for k in range(data.numVertices())]
        pts = np.array([[st[0], st[1]] for st in states], dtype=float).reshape(-1, 2)
        edges = [(k, j) for k in range(len(states)) for j in data.getEdges(k)]
        ends = [states[data.getStartIndex(0)], states[data.getGoalIndex(0)]]
        order = _roadmap_query(si, pts, states, edges, ends)
        checks = si.getCheckedMotionCount()
        if order is None:
            return np.zeros((0, 2)), [], checks
        path = og.PathGeometric(si, [ends[0], *[states[k] for k in order], ends[1]])
        if self.config.ompl.simplify:
            og.PathSimplifier(si, ss.getGoal(), ss.getOptimizationObjective()).simplifyMax(path)
        return _points(path), [], checks


def _roadmap_query(si: Any, pts: np.ndarray, states: list, edges: list, ends: list) -> list[int] | None:
    """Roadmap vertices from start to goal (start and goal joined to their nearest visible vertices), or None."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    n = len(pts)
    if n == 0:
        return None
    rows, cols, w = [], [], []
    for a, b in edges:
        rows.append(a)
        cols.append(b)
        w.append(float(np.linalg.norm(pts[a] - pts[b])))
    k_near = int(np.ceil(2 * np.e * np.log(max(n, 2))))
    for slot, end in enumerate(ends):
        xy = np.array([end[0], end[1]])
        d = np.linalg.norm(pts - xy, axis=1)
        for k in np.argsort(d, kind="stable")[:k_near]:
            if si.checkMotion(end, states[k]):
                rows.append(n + slot)
                cols.append(int(k))
                w.append(max(float(d[k]), 1e-9))
    graph = coo_matrix((w, (rows, cols)), shape=(n + 2, n + 2)).tocsr()
    dist, prev = dijkstra(graph, directed=False, indices=n, return_predecessors=True)
    if not np.isfinite(dist[n + 1]):
        return None
    order, v = [], int(prev[n + 1])
    while v != n and v >= 0:
        order.append(v)
        v = int(prev[v])
    return order[::-1]
