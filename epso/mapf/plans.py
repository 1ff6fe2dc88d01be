"""MAPF plans made elsewhere: SMART's text format and our plan JSON, read, checked against the map, and
turned into a timed Plan (the plan JSON of docs/design.md) that the trial executes.

SMART (Yan et al. 2025) writes one line per agent, ``Agent i:(a,b)->(a,b)->...`` or with the time
step ``(a,b,t)``; (a, b) is (x, y) = (column, row), or (row, column) with ``flip``. A time that skips
steps means the agent waited at the earlier cell. The check (``check_grid_plan``) wants every cell
on the map and free, each step to a 4-neighbour or a wait, agent i starting at robot i's start and
ending at its goal, and no vertex conflict (two agents in one cell at one step; an agent that has
finished stays in its goal cell) or edge conflict (two agents swapping cells); the error names the
agents, the cell and the step.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from epso.errors import InputError
from epso.mapf.grid import Cell, Grid, grid_of
from epso.metrics import path_length, turn_points
from epso.planners.result import Plan, RobotPlan
from epso.registry import unknown_name
from epso.scenario import Scenario

FORMATS = ("smart", "json")
STEP_S = 1.5
"""Seconds per plan step when a grid plan is given a clock (time at step k = k · STEP_S): a 1 m cell at
1 m/s plus a quarter turn in place. ADG execution does not use it; ``--execution clock`` does."""
_AGENT = re.compile(r"^\s*Agent\s+(\d+)\s*:(.*)$")
_STATE = re.compile(r"\(\s*(-?\d+)\s*,\s*(-?\d+)\s*(?:,\s*(-?\d+)\s*)?\)")


@dataclass(frozen=True, eq=False)
class GridPlan:
    """Each agent's cell at every step 0..len-1 (waits repeat the cell); agents in scenario order."""

    cells: tuple[tuple[Cell, ...], ...]

    @property
    def cost(self) -> int:
        """Sum of costs in steps: each agent's steps until it reaches its last cell for good."""
        return int(sum(arrival_step(c) for c in self.cells))

    @property
    def makespan(self) -> int:
        """Steps until the last agent has arrived for good."""
        return int(max((arrival_step(c) for c in self.cells), default=0))


def arrival_step(cells: tuple[Cell, ...]) -> int:
    """The step from which the agent stays in its last cell."""
    k = len(cells) - 1
    while k > 0 and cells[k - 1] == cells[-1]:
        k -= 1
    return k


def parse_smart(text: str, where: str, flip: bool = False) -> GridPlan:
    """A SMART path file as a GridPlan (agents ordered by their number, which must be 0..n-1)."""
    agents: dict[int, tuple[Cell, ...]] = {}
    for n, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        m = _AGENT.match(line)
        if m is None:
            raise InputError(f"{where}: line {n}: expected 'Agent i:(x,y)->...' (got {line[:40]!r})")
        i = int(m.group(1))
        states = _STATE.findall(m.group(2))
        if not states or len(states) != m.group(2).count("("):
            raise InputError(f"{where}: line {n}: agent {i}: cannot read its states ('(x,y)' or '(x,y,t)')")
        agents[i] = _timeline(states, flip, f"{where}: line {n}: agent {i}")
    if sorted(agents) != list(range(len(agents))):
        missing = sorted(set(range(max(agents, default=-1) + 1)) - set(agents))
        raise InputError(f"{where}: agents: numbered 0..{len(agents) - 1} expected (missing {missing[:5]})")
    return GridPlan(tuple(agents[i] for i in range(len(agents))))


def _timeline(states: list[tuple[str, str, str]], flip: bool, where: str) -> tuple[Cell, ...]:
    """One agent's cells at steps 0, 1, ... from its (a, b[, t]) states; a skipped step is a wait."""
    out: list[Cell] = []
    for a, b, t in states:
        cell = (int(b), int(a)) if flip else (int(a), int(b))
        step = len(out) if t == "" else int(t)
        if step < len(out) or (not out and step != 0):
            raise InputError(f"{where}: time {step}: times must start at 0 and increase (after {len(out) - 1})")
        while out and len(out) < step:
            out.append(out[-1])
        out.append(cell)
    return tuple(out)


def check_grid_plan(plan: GridPlan, grid: Grid, scenario: Scenario, where: str) -> None:
    """InputError naming the first problem: agent count, off-map or blocked cells, jumps, wrong
    starts or goals, then the earliest vertex or edge conflict (agents, cell, step)."""
    R = len(scenario.robots)
    if len(plan.cells) != R:
        raise InputError(f"{where}: agents: {len(plan.cells)} in the plan, the scenario has {R} robots")
    for i, (cells, r) in enumerate(zip(plan.cells, scenario.robots, strict=True)):
        for key, c in (("start", cells[0]), ("goal", cells[-1])):
            want = grid.cell_of(getattr(r, key))
            if c != want:
                raise InputError(f"{where}: agent {i}: {key}: plan cell {c}, robot {r.name}'s {key} is cell {want}"
                                 f" (try --plan-flip if the plan is (row, column))" if key == "start" else
                                 f"{where}: agent {i}: {key}: plan ends at cell {c}, robot {r.name}'s goal is {want}")
        for t, c in enumerate(cells):
            if not grid.free(c):
                what = "off the map" if not grid.inside(c) else "blocked"
                raise InputError(f"{where}: agent {i}: step {t}: cell {c} is {what}")
            if t and abs(c[0] - cells[t - 1][0]) + abs(c[1] - cells[t - 1][1]) > 1:
                raise InputError(f"{where}: agent {i}: step {t}: {cells[t - 1]} -> {c} is not a move to a "
                                 f"4-neighbour or a wait")
    conflict = first_conflict(plan)
    if conflict:
        raise InputError(f"{where}: {conflict}")


def first_rotation(plan: GridPlan) -> str | None:
    """The earliest step at which agents move in a cycle (each into the cell the next leaves): allowed in
    MAPF, but no ADG can order it (epso.mapf.adg names the cycle); None when there is none."""
    T = max(len(c) for c in plan.cells)
    at = lambda cells, t: cells[min(t, len(cells) - 1)]  # noqa: E731
    for t in range(1, T):
        was = {at(c, t - 1): i for i, c in enumerate(plan.cells)}
        nxt = {i: was.get(at(c, t)) for i, c in enumerate(plan.cells) if at(c, t) != at(c, t - 1)}
        for s in nxt:
            seen, i = [], s
            while i is not None and i not in seen:
                seen.append(i)
                i = nxt.get(i)
            if i == s:
                return f"rotation: agents {', '.join(map(str, seen))} move in a cycle at step {t}"
    return None


def first_conflict(plan: GridPlan) -> str | None:
    """The earliest vertex or edge conflict, worded with agents, cell and step; None when there is none."""
    T = max(len(c) for c in plan.cells)
    at = lambda cells, t: cells[min(t, len(cells) - 1)]  # noqa: E731  (finished agents stay put)
    for t in range(T):
        seen: dict[Cell, int] = {}
        for i, cells in enumerate(plan.cells):
            c = at(cells, t)
            if c in seen:
                return f"vertex conflict: agents {seen[c]} and {i} both in cell {c} at step {t}"
            seen[c] = i
        if t == 0:
            continue
        for i, cells in enumerate(plan.cells):
            a, b = at(cells, t - 1), at(cells, t)
            j = seen.get(a)
            if a != b and j is not None and j != i and at(plan.cells[j], t - 1) == b:
                return f"edge conflict: agents {min(i, j)} and {max(i, j)} swap cells {a} and {b} at step {t}"
    return None


def grid_plan_to_plan(plan: GridPlan, grid: Grid, scenario: Scenario, planner: str, step_s: float = STEP_S,
                      planning_time_s: float = 0.0, extra: dict | None = None) -> Plan:
    """The timed Plan of a checked grid plan: each robot's path the cell centres at every step (a wait
    repeats a point), timing k · step_s; metrics measured cheaply from the cells (they are free)."""
    robots = []
    for cells, r in zip(plan.cells, scenario.robots, strict=True):
        pts = grid.centres(np.array(cells))
        moving = np.concatenate([[True], np.any(np.diff(pts, axis=0) != 0, axis=1)])
        way = pts[moving]
        robots.append(RobotPlan(
            name=r.name, reached_goal=grid.cell_of(r.goal) == cells[-1], collision_free=True, waypoints=way,
            path=pts, length_m=path_length(way), turn_points=turn_points(way) if len(way) > 2 else 0,
            min_clearance_m=0.5 * grid.cell, max_curvature_1pm=0.0, aol_rad_per_m=0.0, convergence=(),
            timing=tuple(float(k * step_s) for k in range(len(cells))),
        ))
    params = {"grid_cell_m": grid.cell, "step_s": step_s, "plan_cost_steps": plan.cost,
              "plan_makespan_steps": plan.makespan, **(extra or {})}
    return Plan(scenario.name, planner, 0, planning_time_s, params, tuple(robots))


def read_plan_file(path: Path, fmt: str, scenario: Scenario, flip: bool = False) -> Plan:
    """A plan file as a checked, timed Plan: SMART text (checked on the scenario's grid) or our plan JSON."""
    if fmt not in FORMATS:
        raise unknown_name("--plan-format", fmt, FORMATS)
    where = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise InputError(f"--plan-file: {path}: cannot read ({exc.strerror})") from None
    if fmt == "smart":
        grid = grid_of(scenario)
        gp = parse_smart(text, where, flip)
        check_grid_plan(gp, grid, scenario, where)
        return grid_plan_to_plan(gp, grid, scenario, "plan-file", extra={"plan_file": Path(path).name})
    return _read_json_plan(text, where, scenario)


def _read_json_plan(text: str, where: str, scenario: Scenario) -> Plan:
    """Our plan JSON (``epso-sim plan --json``), its robots matched to the scenario's by name."""
    try:
        plan = Plan.from_dict(json.loads(text))
    except (ValueError, KeyError, TypeError) as exc:
        raise InputError(f"{where}: not a plan JSON ({type(exc).__name__}: {str(exc)[:80]})") from None
    names = [r.name for r in scenario.robots]
    if [r.name for r in plan.robots] != names:
        raise InputError(f"{where}: robots: the plan's robots {[r.name for r in plan.robots][:5]}... are not the "
                         f"scenario's {names[:5]}...")
    if any(r.timing is None for r in plan.robots):
        return plan
    for r in plan.robots:
        if len(r.timing) != len(r.path):
            raise InputError(f"{where}: robots.{r.name}.timing: {len(r.timing)} times for {len(r.path)} points")
    return plan


__all__ = ["FORMATS", "STEP_S", "GridPlan", "arrival_step", "check_grid_plan", "first_conflict",
           "grid_plan_to_plan", "parse_smart", "read_plan_file"]
