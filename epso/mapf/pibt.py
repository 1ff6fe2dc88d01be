"""PIBT, Priority Inheritance with Backtracking (Okumura et al., "Priority inheritance with backtracking
for iterative multi-agent path finding", AIJ 310, 2022; IJCAI 2019), registered as ``mapf-pibt``.

Every step each robot, in order of priority, takes the free neighbour (or its own cell) closest to its
goal; a robot in the way inherits the priority and must move first, and backtracks when it cannot.
No two robots share a cell or swap in a step; a robot may follow another into the cell it leaves
(the ADG executor orders those moves). A robot's priority grows each step it is not at its goal and
drops below one when it is, so robots far from home win. Planning ends when every robot stands at its
goal (or after ``max_steps``). Follows the authors' reference code (github.com/Kei18/pypibt, MIT),
with LaCAM3's swap (robots meeting head-on in a one-cell aisle back off to a branch and pass there):
without it PIBT leaves such pairs stuck, and warehouse-10-20-10-2-1 at 500 robots never finishes.
Pure Python and numpy; no MuJoCo.
"""

from __future__ import annotations

import random
from array import array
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
    """One PIBT instance: the grid's neighbours, each robot's distance field and goal, the occupancy scratch.

    With ``swap`` (LaCAM3's PIBT, Okumura AAMAS 2024, after github.com/Kei18/lacam3, MIT) a robot that
    meets another head-on in a corridor backs off and pulls it along until they reach a branch where
    they can pass; plain PIBT leaves such pairs facing each other for ever."""

    def __init__(self, nbr: list[list[int]], dist: list[np.ndarray], rng: np.random.Generator,
                 goals: list[int] | None = None, swap: bool = False) -> None:
        self.nbr, self.rng, self.swap = nbr, rng, swap
        self.dist = [array("l", d.tolist()) for d in dist]  # array indexing is several times faster
        self.goals = goals or []
        self.now = [NIL] * len(nbr)
        self.nxt = [NIL] * len(nbr)
        self.ties = random.Random(int(rng.integers(1 << 31)))

    def move(self, q_from: list[int], q_to: list[int], i: int) -> bool:
        """Robot i's next cell (priority inheritance; False when it must stay)."""
        here = q_from[i]
        cand = [here, *self.nbr[here]]
        self.ties.shuffle(cand)
        cand.sort(key=self.dist[i].__getitem__)
        partner = self.swap_partner(i, cand[0], q_from, q_to) if self.swap else NIL
        if partner != NIL:
            cand.reverse()
        nxt, now = self.nxt, self.now
        for k, v in enumerate(cand):
            if nxt[v] != NIL:
                continue
            j = now[v]
            if j != NIL and q_to[j] == here:
                continue  # no swap
            q_to[i] = v
            nxt[v] = i
            if j != NIL and j != i and q_to[j] == NIL and not self.move(q_from, q_to, j):
                continue
            if k == 0 and partner != NIL and q_to[partner] == NIL and nxt[here] == NIL:
                nxt[here] = partner  # pull the partner into the cell i leaves
                q_to[partner] = here
            return True
        q_to[i] = here
        nxt[here] = i
        return False

    def swap_partner(self, i: int, best: int, q_from: list[int], q_to: list[int]) -> int:
        """The robot i should pull (swap with) this step, or NIL (lacam3's is_swap_required_and_possible)."""
        here = q_from[i]
        j = self.now[best]
        if (j != NIL and j != i and q_to[j] == NIL and self.swap_required(i, j, here, q_from[j])
                and self.swap_possible(q_from[j], here)):
            return j
        if best != here:  # clear operation: one step ahead, as push and swap does
            for u in self.nbr[here]:
                k = self.now[u]
                if (k != NIL and best != q_from[k] and self.swap_required(k, i, here, best)
                        and self.swap_possible(best, here)):
                    return k
        return NIL

    def _ways(self, at: int, back: int) -> tuple[int, int]:
        """How many cells a robot at ``at`` could be pulled to (not ``back``, not a dead end whose robot is
        home), and the last such cell."""
        n, last = 0, NIL
        for u in self.nbr[at]:
            k = self.now[u]
            if u == back or (len(self.nbr[u]) == 1 and k != NIL and self.goals[k] == u):
                continue
            n, last = n + 1, u
        return n, last

    def swap_required(self, pusher: int, puller: int, v_pusher: int, v_puller: int) -> bool:
        """True when the two robots face each other in a corridor and must pass at its far end."""
        d = self.dist[pusher]
        while d[v_puller] < d[v_pusher]:
            n, last = self._ways(v_puller, v_pusher)
            if n >= 2:
                return False  # a branch: they can pass without a swap
            if n <= 0:
                break
            v_pusher, v_puller = v_puller, last
        e = self.dist[puller]
        return e[v_pusher] < e[v_puller] and (d[v_pusher] == 0 or d[v_puller] < d[v_pusher])

    def swap_possible(self, v_pusher: int, v_puller: int) -> bool:
        """True when pulling along the corridor reaches a branch (room to pass) before a dead end."""
        origin = v_pusher
        while v_puller != origin:
            n, last = self._ways(v_puller, v_pusher)
            if n >= 2:
                return True
            if n <= 0:
                return False
            v_pusher, v_puller = v_puller, last
        return False

    def hold_rotations(self, q_from: list[int], q_to: list[int]) -> None:
        """Robots moving in a cycle (each into the cell the next leaves, PIBT allows it) stay, and so does
        every robot following one that stays. The ADG (epso.mapf.adg) orders a robot's entry after the
        previous occupant's exit, which a rotation makes a dependency cycle the executor refuses."""
        state = [0] * len(q_from)  # 0 new, 1 on the walk, 2 done
        held: list[int] = []
        for s in range(len(q_from)):
            walk, i = [], s
            while state[i] == 0:  # follow who moves into whose cell
                state[i] = 1
                walk.append(i)
                j = self.now[q_to[i]] if q_to[i] != q_from[i] else NIL
                if j == NIL:
                    break
                i = j
            else:
                if state[i] == 1:  # the walk came back to i: a rotation
                    held.extend(walk[walk.index(i):])
            for k in walk:
                state[k] = 2
        nxt = self.nxt
        while held:
            c = held.pop()
            if q_to[c] == q_from[c]:
                continue
            if nxt[q_to[c]] == c:
                nxt[q_to[c]] = NIL
            q_to[c] = q_from[c]
            f = nxt[q_from[c]]
            nxt[q_from[c]] = c
            if f != NIL and f != c:
                held.append(f)  # it was following c into c's cell

    def step(self, q_from: list[int], priority: np.ndarray) -> list[int]:
        """The next configuration."""
        q_to = [NIL] * len(q_from)
        for i, v in enumerate(q_from):
            self.now[v] = i
        for i in np.argsort(-priority, kind="stable").tolist():
            if q_to[i] == NIL:
                self.move(q_from, q_to, i)
        self.hold_rotations(q_from, q_to)
        for a, b in zip(q_from, q_to, strict=True):
            self.now[a] = NIL
            self.nxt[b] = NIL
        return q_to


def run_pibt(nbr: list[list[int]], starts: list[int], goals: list[int], max_steps: int,
             rng: np.random.Generator, swap: bool = True) -> tuple[list[list[int]], bool]:
    """Configurations from the starts until all robots are home (True) or ``max_steps`` (False)."""
    dist = [distances(nbr, g) for g in goals]
    solver = Pibt(nbr, dist, rng, goals, swap)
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
