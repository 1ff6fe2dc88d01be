"""The built-in MAPF planner: prioritized planning with space-time A* (Silver 2005, "Cooperative
pathfinding"; Erdmann & Lozano-Pérez 1987), registered as ``mapf-prioritized``.

Robots are planned one at a time in priority order on the scenario's grid (epso.mapf.grid); each
runs A* over (cell, step) with moves to 4-neighbours and waits, cost one per step, the exact
distance-to-goal (a breadth-first search) as the heuristic, around the cells and moves the robots
before it reserved: no vertex conflict, no swap, and no one through a finished robot's goal. A robot
may only stop for good at its goal once no earlier robot passes there later. When a robot finds no
path within the expansion budget, planning restarts with that robot first (and, every fifth
restart, the others in a seeded shuffle; at most ``restarts`` times). The first order plans robots
that start in a corridor first and robots whose goal is in one last. The plan is timed at ``step_s``
per step and executed by the trial (``--execution adg`` by default). Pure Python and numpy; no MuJoCo.
"""

from __future__ import annotations

import heapq
from collections import deque
from dataclasses import dataclass

import numpy as np

from epso.errors import ParameterError
from epso.mapf.grid import DEFAULT_CELL_M, Grid, grid_of
from epso.mapf.plans import STEP_S, GridPlan, first_conflict, grid_plan_to_plan
from epso.params import param
from epso.planners.registry import Planner, PlannerOutput
from epso.planners.result import RobotPlan
from epso.scenario import Scenario

INF = 1 << 60


@dataclass(frozen=True)
class PrioritizedConfig:
    """The grid, the plan's clock and the search budget."""

    grid_cell_m: float = param(DEFAULT_CELL_M, 0.2, 20.0)
    """Cell size of the MAPF grid (imported MovingAI scenarios set it)."""
    step_s: float = param(STEP_S, 0.1, 60.0)
    """Seconds per plan step (the clock of --execution clock; ADG ignores it)."""
    max_expansions: int = param(50_000, 100, 100_000_000)
    """A* expansions per robot before it counts as failed."""
    restarts: int = param(20, 0, 1000)
    """Re-plans with the failed robot first before the plan gives up."""


class Reservations:
    """Cells (vertex), moves (edge) and goals taken by the robots planned so far; cells are y·W + x."""

    def __init__(self) -> None:
        self.vertex: set[tuple[int, int]] = set()
        self.edge: set[tuple[int, int, int]] = set()
        self.goal_from: dict[int, int] = {}
        self.last_visit: dict[int, int] = {}

    def add(self, path: list[int]) -> None:
        """Reserve a planned path (the robot stays at its last cell for good)."""
        for t, c in enumerate(path):
            self.vertex.add((c, t))
            self.last_visit[c] = max(self.last_visit.get(c, -1), t)
            if t:
                self.edge.add((path[t - 1], c, t))
        self.goal_from[path[-1]] = len(path) - 1

    def free(self, a: int, b: int, t: int) -> bool:
        """True when moving from cell a (step t-1) to cell b (step t) conflicts with nobody."""
        return ((b, t) not in self.vertex and t < self.goal_from.get(b, INF) and (b, a, t) not in self.edge)


def neighbours(grid: Grid) -> list[list[int]]:
    """Each free cell's free 4-neighbours (and nothing for blocked cells)."""
    H, W = grid.height, grid.width
    free = ~grid.blocked
    out: list[list[int]] = [[] for _ in range(H * W)]
    for y, x in zip(*np.nonzero(free), strict=True):
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            u, v = x + dx, y + dy
            if 0 <= u < W and 0 <= v < H and free[v, u]:
                out[y * W + x].append(int(v * W + u))
    return out


def distances(nbr: list[list[int]], goal: int) -> np.ndarray:
    """Steps from every cell to ``goal`` (breadth-first; INF where unreachable)."""
    d = np.full(len(nbr), INF, dtype=np.int64)
    d[goal] = 0
    q = deque([goal])
    while q:
        c = q.popleft()
        for n in nbr[c]:
            if d[n] == INF:
                d[n] = d[c] + 1
                q.append(n)
    return d


def space_time_astar(nbr: list[list[int]], h: np.ndarray, start: int, goal: int, res: Reservations,
                     budget: int) -> list[int] | None:
    """The shortest conflict-free path (a cell per step) from start to goal around ``res``; None if none in budget."""
    if h[start] >= INF:
        return None
    stay_from = res.last_visit.get(goal, -1) + 1
    open_: list[tuple[int, int, int, int]] = [(int(h[start]), 0, start, -1)]
    parent: dict[tuple[int, int], int] = {}
    expanded = 0
    while open_ and expanded < budget:
        f, negt, c, p = heapq.heappop(open_)
        t = -negt
        if (c, t) in parent:
            continue
        parent[(c, t)] = p
        expanded += 1
        if c == goal and t >= stay_from:
            path = [c]
            while t > 0:
                c = parent[(c, t)]
                t -= 1
                path.append(c)
            return path[::-1]
        for n in (*nbr[c], c):
            if (n, t + 1) not in parent and h[n] < INF and res.free(c, n, t + 1):
                heapq.heappush(open_, (t + 1 + int(h[n]), -(t + 1), n, c))
    return None


def initial_order(nbr: list[list[int]], starts: list[int], goals: list[int]) -> list[int]:
    """Robots that start in a corridor (at most two free neighbours) first, robots whose goal is in one
    last: a robot parked at its goal seals a corridor for the robots planned after it."""
    narrow = [len(n) <= 2 for n in nbr]
    return sorted(range(len(starts)), key=lambda i: (int(narrow[goals[i]]) - int(narrow[starts[i]]), i))


def plan_prioritized(grid: Grid, starts: list[int], goals: list[int], order: list[int],
                     budget: int, cache: dict[int, np.ndarray] | None = None) -> tuple[list[list[int]] | None, int]:
    """Paths in ``order`` (None and the failing robot when one has no path); ``cache`` keeps the
    distance fields between restarts."""
    nbr = neighbours(grid)
    res = Reservations()
    cache = {} if cache is None else cache
    paths: list[list[int]] = [[] for _ in starts]
    for i in order:
        if goals[i] not in cache:
            cache[goals[i]] = distances(nbr, goals[i])
        path = space_time_astar(nbr, cache[goals[i]], starts[i], goals[i], res, budget)
        if path is None:
            return None, i
        paths[i] = path
        res.add(path)
    return paths, -1


class Prioritized(Planner):
    """Prioritized planning with space-time A* on the scenario's grid (module docstring)."""

    name = "mapf-prioritized"  # registered lazily in epso.planners (no package import cycle)

    description = "MAPF: prioritized space-time A* on the grid (Silver 2005), timed, executed with the ADG"
    Config = PrioritizedConfig

    def solve(self, scenario: Scenario, seed: int) -> PlannerOutput:
        cfg = self.config
        grid, starts, goals = task_cells(scenario, cfg.grid_cell_m)
        W = grid.width
        rng = np.random.default_rng(seed)
        order, cache = initial_order(neighbours(grid), starts, goals), {}
        for attempt in range(cfg.restarts + 1):
            paths, failed = plan_prioritized(grid, starts, goals, order, cfg.max_expansions, cache)
            if paths is not None:
                break
            rest = [i for i in order if i != failed]
            if attempt % 5 == 4:
                rng.shuffle(rest)  # the same failures over and over: shake the order
            order = [failed, *rest]
        if paths is None:
            return PlannerOutput(unplanned(scenario, grid, starts, W))
        gp = GridPlan(tuple(tuple((c % W, c // W) for c in p) for p in paths))
        assert first_conflict(gp) is None, first_conflict(gp)
        plan = grid_plan_to_plan(gp, grid, scenario, self.name, cfg.step_s)
        return PlannerOutput(plan.robots, evaluations=len(starts))


def task_cells(scenario: Scenario, cell_m: float) -> tuple[Grid, list[int], list[int]]:
    """The grid of ``cell_m`` cells and every robot's start and goal as flat cell indices (y * W + x);
    ParameterError naming the robot when its start or goal cell is blocked. Shared by the MAPF planners."""
    grid = grid_of(with_cell(scenario, cell_m))
    W = grid.width
    cells = [(grid.cell_of(r.start), grid.cell_of(r.goal)) for r in scenario.robots]
    for r, (s, g) in zip(scenario.robots, cells, strict=True):
        for key, c in (("start", s), ("goal", g)):
            if not grid.free(c):
                raise ParameterError(f"{scenario.name}: robots.{r.name}.{key}: cell {c} of the "
                                     f"{cell_m:g} m grid is blocked for the robot")
    return grid, [s[1] * W + s[0] for s, _ in cells], [g[1] * W + g[0] for _, g in cells]


def with_cell(scenario: Scenario, cell: float) -> Scenario:
    """The scenario with the grid cell the planner is configured with."""
    from dataclasses import replace

    return replace(scenario, planner={**scenario.planner, "grid_cell_m": cell})


def unplanned(scenario: Scenario, grid: Grid, starts: list[int], W: int) -> tuple[RobotPlan, ...]:
    """Every robot standing at its start, not reaching its goal (the trial says plan_failed)."""
    gp = GridPlan(tuple(((s % W, s // W),) for s in starts))
    robots = grid_plan_to_plan(gp, grid, scenario, "mapf-prioritized").robots
    from dataclasses import replace

    return tuple(replace(r, reached_goal=False, timing=None) for r in robots)


__all__ = ["Prioritized", "PrioritizedConfig", "plan_prioritized", "space_time_astar"]
