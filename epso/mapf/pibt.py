"""PIBT, Priority Inheritance with Backtracking (Okumura et al., "Priority inheritance with backtracking
for iterative multi-agent path finding", AIJ 310, 2022; IJCAI 2019), registered as ``mapf-pibt``.

Every step each robot, in order of priority, takes the free neighbour (or its own cell) closest to its
goal; a robot in the way inherits the priority and must move first, and backtracks when it cannot.
No two robots share a cell or swap in a step; a robot may follow another into the cell it leaves
(the ADG executor orders those moves). A robot's priority grows each step it is not at its goal and
drops below one when it is, so robots far from home win. Planning ends when every robot stands at its
goal (or after ``max_steps``). Follows the authors' reference code (github.com/Kei18/pypibt, MIT).
Pure Python and numpy; no MuJoCo.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from epso.mapf.grid import DEFAULT_CELL_M
from epso.mapf.plans import STEP_S, GridPlan, first_conflict, grid_plan_to_plan
from epso.mapf.prioritized import INF, distances, neighbours, task_cells, unplanned
from epso.params import param
from epso.planners.registry import Planner, PlannerOutput
from epso.scenario import Scenario

NIL = -1


@dataclass(frozen=True)
class PibtConfig:
    """The grid, the plan's clock and the step budget."""

    grid_cell_m: float = param(DEFAULT_CELL_M, 0.2, 20.0)
    """Cell size of the MAPF grid (imported MovingAI scenarios set it)."""
    step_s: float = param(STEP_S, 0.1, 60.0)
    """Seconds per plan step (the clock of --execution clock; ADG ignores it)."""
    max_steps: int = param(5000, 10, 1_000_000)
    """Steps before planning gives up (the robots not home then: plan_failed)."""


class Pibt:
    """One PIBT instance: the grid's neighbours, each robot's distance field, the occupancy scratch."""

    def __init__(self, nbr: list[list[int]], dist: list[np.ndarray], rng: np.random.Generator) -> None:
        self.nbr, self.dist, self.rng = nbr, dist, rng
        self.now = np.full(len(nbr), NIL, dtype=np.int64)
        self.nxt = np.full(len(nbr), NIL, dtype=np.int64)

    def move(self, q_from: list[int], q_to: list[int], i: int) -> bool:
        """Robot i's next cell (priority inheritance; False when it must stay)."""
        here = q_from[i]
        cand = [here, *self.nbr[here]]
        self.rng.shuffle(cand)
        d = self.dist[i]
        cand.sort(key=lambda u: d[u])
        for v in cand:
            if self.nxt[v] != NIL:
                continue
            j = int(self.now[v])
            if j != NIL and q_to[j] == here:
                continue  # no swap
            q_to[i] = v
            self.nxt[v] = i
            if j != NIL and j != i and q_to[j] == NIL and not self.move(q_from, q_to, j):
                continue
            return True
        q_to[i] = here
        self.nxt[here] = i
        return False

    def step(self, q_from: list[int], priority: np.ndarray) -> list[int]:
        """The next configuration."""
        q_to = [NIL] * len(q_from)
        for i, v in enumerate(q_from):
            self.now[v] = i
        for i in np.argsort(-priority, kind="stable").tolist():
            if q_to[i] == NIL:
                self.move(q_from, q_to, i)
        for a, b in zip(q_from, q_to, strict=True):
            self.now[a] = NIL
            self.nxt[b] = NIL
        return q_to


def run_pibt(nbr: list[list[int]], starts: list[int], goals: list[int], max_steps: int,
             rng: np.random.Generator) -> tuple[list[list[int]], bool]:
    """Configurations from the starts until all robots are home (True) or ``max_steps`` (False)."""
    dist = [distances(nbr, g) for g in goals]
    solver = Pibt(nbr, dist, rng)
    size = float(len(nbr))
    priority = np.array([float(dist[i][s]) / size for i, s in enumerate(starts)])
    goal = np.array(goals)
    configs = [list(starts)]
    while len(configs) <= max_steps:
        q = solver.step(configs[-1], priority)
        configs.append(q)
        away = np.array(q) != goal
        if not away.any():
            return configs, True
        priority = np.where(away, priority + 1.0, priority - np.floor(priority))
    return configs, False


class PibtPlanner(Planner):
    """PIBT on the scenario's grid (module docstring)."""

    name = "mapf-pibt"  # registered lazily in epso.planners (no package import cycle)

    description = "MAPF: PIBT, priority inheritance with backtracking (Okumura et al. 2022), timed, run with the ADG"
    Config = PibtConfig

    def solve(self, scenario: Scenario, seed: int) -> PlannerOutput:
        cfg = self.config
        grid, starts, goals = task_cells(scenario, cfg.grid_cell_m)
        W = grid.width
        nbr = neighbours(grid)
        dist0 = [distances(nbr, g)[s] for s, g in zip(starts, goals, strict=True)]
        if any(d >= INF for d in dist0):
            return PlannerOutput(unplanned(scenario, grid, starts, W))
        configs, done = run_pibt(nbr, starts, goals, cfg.max_steps, np.random.default_rng(seed))
        if not done:
            return PlannerOutput(unplanned(scenario, grid, starts, W))
        gp = GridPlan(tuple(tuple((q[i] % W, q[i] // W) for q in configs) for i in range(len(starts))))
        assert first_conflict(gp) is None, first_conflict(gp)
        plan = grid_plan_to_plan(gp, grid, scenario, self.name, cfg.step_s)
        return PlannerOutput(plan.robots, evaluations=len(configs))


__all__ = ["Pibt", "PibtConfig", "PibtPlanner", "run_pibt"]
