"""Prioritized planning in space-time: robots are timed one after another, each against the
trajectories of those before it, with a priority-swap repair when one cannot be planned.

For each robot in priority order: first a velocity profile along its planned path with waits
(epso.coordination.profile); where waiting alone cannot resolve the conflict, the same on
side-stepped copies of the path (epso.coordination.detour), then a cooperative A* route on
the occupancy raster (epso.coordination.spacetime). When neither works the
robot is moved ahead of the robots that block it and planning starts over (the repair of
priority-based search); an order tried before means the robots deadlock, and the failure
names them.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from epso.coordination.detour import detours
from epso.coordination.profile import Blocked, time_along_path
from epso.coordination.spacetime import search
from epso.coordination.trajectory import Trajectory, min_separation
from epso.maps.geodesic import FreeSpaceGraph, free_space
from epso.maps.occupancy import OccupancyGrid, build_grid
from epso.params import param
from epso.registry import unknown_name
from epso.scenario.model import Scenario

PRIORITIES = ("scenario", "longest-first")


@dataclass(frozen=True)
class CoordinationParams:
    """Tuning: the reference speed (a share of cruise, so the tracker can catch up), the
    margin on top of two radii, clock and raster steps, and how many repairs to try."""

    speed_fraction: float = param(0.7, 0.05, 1.0)
    margin_m: float = param(0.4, 0.0, 10.0)
    dt_s: float = param(0.1, 0.01, 10.0)
    grid_resolution_m: float = param(0.25, 0.02, 10.0)
    static_margin_m: float = param(0.1, 0.0, 10.0)
    """Space-time search cells must clear shelves by radius + this."""
    max_repairs: int = param(32, 0, 10000)
    spacetime_expansions: int = param(200_000, 1000, 100_000_000)
    """States the space-time search may expand; a failed search is retried once with 5x as many and the
    exact step heuristic (a robot that must wait long for another to pass its goal on a 40 x 30 m floor:
    issue 25, floor 2)."""


@dataclass(frozen=True, eq=False)
class Coordination:
    """The outcome: per robot (scenario order) its trajectory or None, how it was planned
    (``profile``, ``detour``, ``spacetime`` or ``failed``), the order used, and the summary figures."""

    ok: bool
    message: str
    trajectories: tuple[Trajectory | None, ...]
    methods: tuple[str, ...]
    order: tuple[int, ...]
    conflict: tuple[str, ...]
    """Names of the robots in conflict when planning failed (empty when ok)."""
    repairs: int
    planning_time_s: float
    separation_m: float
    """The separation every planned pair keeps (2 r + margin)."""
    min_separation_m: float
    makespan_s: float
    sum_of_travel_s: float


def priority_order(paths: Sequence[np.ndarray], priority: str) -> list[int]:
    """Robot indices in planning order: scenario order, or the longest path first (ties: scenario order)."""
    if priority not in PRIORITIES:
        raise unknown_name("priority", priority, PRIORITIES)
    if priority == "scenario":
        return list(range(len(paths)))
    lengths = [float(np.linalg.norm(np.diff(np.asarray(p).reshape(-1, 2), axis=0), axis=1).sum()) for p in paths]
    return sorted(range(len(paths)), key=lambda i: (-lengths[i], i))


def coordinate(
    scenario: Scenario, paths: Sequence[np.ndarray], *, priority: str = "scenario",
    params: CoordinationParams | None = None,
) -> Coordination:
    """Time every robot's path (or re-route it in space-time) so all pairs keep 2 r + margin."""
    p = params or CoordinationParams()
    t0 = time.perf_counter()
    names = [r.name for r in scenario.robots]
    order = priority_order(paths, priority)
    speed = p.speed_fraction * scenario.robot.cruise_speed
    sep = 2.0 * scenario.robot.radius + p.margin_m
    tried: set[tuple[int, ...]] = set()
    space = _Space(scenario, p)
    repairs = 0
    while True:
        tried.add(tuple(order))
        done, failed = _plan_in_order(scenario, paths, order, speed, sep, p, space)
        if failed is None:
            return _summary(True, "", done, order, (), repairs, t0, sep, names)
        i, blocked = failed
        blockers = [order[k] for k in blocked.robots]
        new = _promote(order, i, blockers)
        if new is None or tuple(new) in tried or repairs >= p.max_repairs:
            conflict = tuple(names[k] for k in [i, *blockers])
            return _summary(False, _deadlock(names[i], blockers, names, blocked), done, order, conflict, repairs,
                            t0, sep, names)
        order, repairs = new, repairs + 1


class _Space:
    """The occupancy grid and the free-space raster of the fallbacks, each built on first use."""

    def __init__(self, scenario: Scenario, p: CoordinationParams) -> None:
        self._args = (scenario, p)
        self._grid: OccupancyGrid | None = None
        self._space: FreeSpaceGraph | None = None

    @property
    def clearance(self) -> float:
        scenario, p = self._args
        return scenario.robot.radius + p.static_margin_m

    def grid(self) -> OccupancyGrid:
        """The scenario's 0.1 m occupancy grid (for checking detours)."""
        if self._grid is None:
            self._grid = build_grid(self._args[0], resolution=0.1)
        return self._grid

    def get(self) -> FreeSpaceGraph:
        """The raster of cells clearing shelves by radius + static margin."""
        if self._space is None:
            self._space = free_space(self.grid(), self.clearance, self._args[1].grid_resolution_m)
        return self._space


def _plan_in_order(
    scenario: Scenario, paths: Sequence[np.ndarray], order: Sequence[int], speed: float, sep: float,
    p: CoordinationParams, space: _Space,
) -> tuple[dict[int, tuple[Trajectory, str]], tuple[int, Blocked] | None]:
    """Plan robots in ``order``; stop at the first that cannot be planned (its index and why)."""
    done: dict[int, tuple[Trajectory, str]] = {}
    for i in order:
        others = [done[k][0] for k in order if k in done]
        out = time_along_path(paths[i], others, speed=speed, dt=p.dt_s, separation=sep)
        method = "profile"
        if isinstance(out, Blocked):
            out, method = _detour(paths[i], others, speed, sep, p, space) or (out, method)
        if isinstance(out, Blocked):
            r = scenario.robots[i]
            alt = search(space.get(), np.asarray(r.start), np.asarray(path_end(paths[i])), others, speed=speed,
                         separation=sep, max_expansions=p.spacetime_expansions)
            if isinstance(alt, Blocked):  # the exact step heuristic, with 5x the budget (spacetime._heuristic)
                alt = search(space.get(), np.asarray(r.start), np.asarray(path_end(paths[i])), others, speed=speed,
                             separation=sep, max_expansions=5 * p.spacetime_expansions, exact=True)
            if isinstance(alt, Blocked):
                return done, (i, out if out.robots else alt)
            out, method = alt, "spacetime"
        done[i] = (out, method)
    return done, None


def _detour(path: np.ndarray, others: Sequence[Trajectory], speed: float, sep: float, p: CoordinationParams,
            space: _Space) -> tuple[Trajectory, str] | None:
    """The first side-stepped copy of the path that can be timed, or None."""
    for cand in detours(path, space.grid(), sep, space.clearance):
        out = time_along_path(cand, others, speed=speed, dt=p.dt_s, separation=sep)
        if isinstance(out, Trajectory):
            return out, "detour"
    return None


def path_end(path: np.ndarray) -> np.ndarray:
    """The last point of a path (where its robot parks)."""
    return np.asarray(path, dtype=float).reshape(-1, 2)[-1]


def _promote(order: list[int], i: int, blockers: Sequence[int]) -> list[int] | None:
    """The order with robot i moved just ahead of the earliest robot blocking it (None: no blocker)."""
    before = [k for k in blockers if order.index(k) < order.index(i)]
    if not before:
        return None
    first = min(order.index(k) for k in before)
    new = [k for k in order if k != i]
    new.insert(first, i)
    return new


def _deadlock(name: str, blockers: Sequence[int], names: Sequence[str], blocked: Blocked) -> str:
    """One line naming the robots that cannot be coordinated and where."""
    x, y = blocked.where
    where = f"{name}: {blocked.reason}, near [{x:.1f}, {y:.1f}]"
    if not blockers:
        return f"plan failed: {name} cannot be timed or routed ({where})"
    robots = " and ".join([name, ", ".join(names[k] for k in blockers)])
    return f"deadlock: {robots} block each other in every priority order tried ({where})"


def _summary(
    ok: bool, message: str, done: dict[int, tuple[Trajectory, str]], order: Sequence[int],
    conflict: tuple[str, ...], repairs: int, t0: float, sep: float, names: Sequence[str],
) -> Coordination:
    """The Coordination value with makespan, sum of travel times and the minimum separation."""
    trajs = tuple(done[i][0] if i in done else None for i in range(len(names)))
    methods = tuple(done[i][1] if i in done else "failed" for i in range(len(names)))
    planned = [t for t in trajs if t is not None]
    min_sep = min_separation(planned)[0] if len(planned) > 1 else float("inf")
    makespan = max((t.arrival for t in planned), default=0.0)
    travel = float(sum(t.arrival for t in planned))
    return Coordination(ok, message, trajs, methods, tuple(order), conflict, repairs, time.perf_counter() - t0,
                        sep, min_sep, makespan, travel)
