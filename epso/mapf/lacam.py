"""LaCAM, lazy constraints addition search (Okumura, "LaCAM: search-based algorithm for quick multi-agent
pathfinding", AAAI 2023), registered as ``mapf-lacam``: complete where PIBT alone may cycle.

A depth-first search over configurations (all robots' cells). Each configuration's successors come
from one PIBT step (epso.mapf.pibt) under a *constraint*: some robots' next cells fixed. Constraints
are added lazily, breadth-first over the robots in the node's priority order (the robot first, every
next cell of it, then the second robot, ...), so a configuration PIBT keeps returning to gets other
successors until the search finds the goal configuration. Follows the paper's Algorithm 1 and the
authors' reference code (github.com/Kei18/lacam, MIT); the PIBT inside has LaCAM3's swap (epso.mapf.pibt),
which is what makes warehouse-10-20-10-2-1 random-1 at 500 robots plan in seconds (without it the
search ran > 4 CPU-min and 2.3 GB). Pure Python and numpy; no MuJoCo.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from epso.mapf.grid import DEFAULT_CELL_M
from epso.mapf.pibt import NIL, Pibt
from epso.mapf.plans import STEP_S, GridPlan, first_conflict, grid_plan_to_plan
from epso.mapf.prioritized import INF, distances, neighbours, task_cells, unplanned
from epso.params import param
from epso.planners.registry import Planner, PlannerOutput
from epso.scenario import Scenario


@dataclass(frozen=True)
class LacamConfig:
    """The grid, the plan's clock and the search budget."""

    grid_cell_m: float = param(DEFAULT_CELL_M, 0.2, 20.0)
    """Cell size of the MAPF grid (imported MovingAI scenarios set it)."""
    step_s: float = param(STEP_S, 0.1, 60.0)
    """Seconds per plan step (the clock of --execution clock; ADG ignores it)."""
    max_nodes: int = param(200_000, 10, 100_000_000)
    """Low-level expansions (PIBT calls) before planning gives up."""


class Constraint:
    """Low-level node: robot ``who`` must go to ``where`` next, on top of its parent's constraints."""

    __slots__ = ("depth", "parent", "where", "who")

    def __init__(self, parent: Constraint | None, who: int, where: int) -> None:
        self.parent, self.who, self.where = parent, who, where
        self.depth = 0 if parent is None else parent.depth + 1

    def pairs(self) -> list[tuple[int, int]]:
        """(robot, cell) of this constraint and its ancestors (the root has none)."""
        out, c = [], self
        while c is not None and c.depth > 0:
            out.append((c.who, c.where))
            c = c.parent
        return out[::-1]


class Node:
    """High-level node: a configuration, its parent, robot order, priorities and pending constraints."""

    __slots__ = ("config", "order", "parent", "priority", "tree")

    def __init__(self, config: tuple[int, ...], parent: Node | None, priority: np.ndarray) -> None:
        self.config, self.parent, self.priority = config, parent, priority
        self.order = np.argsort(-priority, kind="stable").tolist()
        self.tree: deque[Constraint] = deque([Constraint(None, NIL, NIL)])


class ConstrainedPibt(Pibt):
    """PIBT whose step first places the constrained robots (None when they clash)."""

    def constrained_step(self, q_from: list[int], order: list[int], fixed: list[tuple[int, int]]) -> list[int] | None:
        q_to = [NIL] * len(q_from)
        for i, v in enumerate(q_from):
            self.now[v] = i
        ok = True
        for i, v in fixed:
            j = int(self.now[v])
            if self.nxt[v] != NIL or (j != NIL and j != i and q_to[j] == q_from[i]):
                ok = False
                break
            q_to[i] = v
            self.nxt[v] = i
        if ok:
            for i in order:
                if q_to[i] == NIL and not self.move(q_from, q_to, i):
                    ok = False  # as the reference code: its cell may be a constrained robot's next cell
                    break
        if ok:
            self.hold_rotations(q_from, q_to)
            ok = all(q_to[i] == v for i, v in fixed)  # a held rotation may undo a constraint
        for a, b in zip(q_from, q_to, strict=True):
            self.now[a] = NIL
            if b != NIL:
                self.nxt[b] = NIL
        return q_to if ok else None


def run_lacam(nbr: list[list[int]], starts: list[int], goals: list[int], max_nodes: int,
              rng: np.random.Generator, swap: bool = True) -> list[tuple[int, ...]] | None:
    """Configurations from the starts to the goals, or None when the budget runs out."""
    dist = [distances(nbr, g) for g in goals]
    pibt = ConstrainedPibt(nbr, dist, rng, goals, swap)
    goal = tuple(goals)
    size = float(len(nbr))
    start = tuple(starts)
    root = Node(start, None, np.array([float(dist[i][s]) / size for i, s in enumerate(starts)]))
    stack, seen = [root], {start: root}
    for _ in range(max_nodes):
        if not stack:
            return None
        node = stack[-1]
        if node.config == goal:
            path = []
            while node is not None:
                path.append(node.config)
                node = node.parent
            return path[::-1]
        if not node.tree:
            stack.pop()
            continue
        c = node.tree.popleft()
        if c.depth < len(starts):
            i = node.order[c.depth]
            cand = [node.config[i], *nbr[node.config[i]]]
            rng.shuffle(cand)
            node.tree.extend(Constraint(c, i, u) for u in cand)
        q = pibt.constrained_step(list(node.config), node.order, c.pairs())
        if q is None:
            continue
        key = tuple(q)
        if key in seen:
            stack.append(seen[key])
            continue
        away = np.array(q) != np.array(goals)
        pr = np.where(away, node.priority + 1.0, node.priority - np.floor(node.priority))
        new = Node(key, node, pr)
        seen[key] = new
        stack.append(new)
    return None


class LacamPlanner(Planner):
    """LaCAM on the scenario's grid (module docstring)."""

    name = "mapf-lacam"  # registered lazily in epso.planners (no package import cycle)

    description = "MAPF: LaCAM, PIBT under lazily added constraints (Okumura 2023), timed, run with the ADG"
    Config = LacamConfig

    def solve(self, scenario: Scenario, seed: int) -> PlannerOutput:
        cfg = self.config
        grid, starts, goals = task_cells(scenario, cfg.grid_cell_m)
        W = grid.width
        nbr = neighbours(grid)
        if any(distances(nbr, g)[s] >= INF for s, g in zip(starts, goals, strict=True)):
            return PlannerOutput(unplanned(scenario, grid, starts, W))
        configs = run_lacam(nbr, starts, goals, cfg.max_nodes, np.random.default_rng(seed))
        if configs is None:
            return PlannerOutput(unplanned(scenario, grid, starts, W))
        gp = GridPlan(tuple(tuple((q[i] % W, q[i] // W) for q in configs) for i in range(len(starts))))
        assert first_conflict(gp) is None, first_conflict(gp)
        plan = grid_plan_to_plan(gp, grid, scenario, self.name, cfg.step_s)
        return PlannerOutput(plan.robots, evaluations=len(configs))


__all__ = ["LacamConfig", "LacamPlanner", "run_lacam"]
