"""Can each robot get from its start to its goal? Connected free space of the inflated robot.

A scenario can load fine and still be unsolvable: a goal walled in, a start in a closed
room. This answers it on an occupancy grid: a cell is free when its centre is more than the
robot radius (plus an optional margin) from every wall and obstacle (exact at cell centres:
each primitive is painted inflated over its own window), free cells are joined into
4-connected regions, and a goal is reachable when its region is the start's.

Numpy only (no scipy): ``epso-sim validate`` runs it and must start fast. Regions come from
runs of free cells per row, joined row to row with a union-find over runs. Plain loading
does not run it (a deliberate trap scenario still loads, plans and runs); ``validate`` and
the scenario generators do.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from epso.errors import ScenarioError
from epso.scenario.model import Box, Obstacle, Scenario, World, wall_boxes

RESOLUTION_M = 0.1
"""Raster cell size for the check on ordinary worlds (the planners' resolution)."""
MAX_CHECK_CELLS = 4_000_000
"""Bigger worlds are checked on a coarser raster so validation stays around a second."""


def check_resolution(world: World) -> float:
    """The raster cell size for the check: 0.1 m, coarser on huge worlds (at most MAX_CHECK_CELLS cells)."""
    return max(RESOLUTION_M, math.sqrt(world.width * world.height / MAX_CHECK_CELLS))


def blocked_cells(world: World, obstacles: tuple[Obstacle, ...], resolution: float, clearance: float) -> np.ndarray:
    """Raster (ny, nx): True where the cell centre lies within ``clearance`` of a wall or obstacle (or in one)."""
    nx, ny = max(1, round(world.width / resolution)), max(1, round(world.height / resolution))
    xs, ys = (np.arange(nx) + 0.5) * resolution, (np.arange(ny) + 0.5) * resolution
    out = np.zeros((ny, nx), dtype=bool)
    for o in wall_boxes(world) + obstacles:
        if isinstance(o, Box):
            (x0, y0), (x1, y1) = o.min, o.max
        else:
            (cx, cy), r = o.center, o.radius
            x0, y0, x1, y1 = cx - r, cy - r, cx + r, cy + r
        cols = np.flatnonzero((xs >= x0 - clearance) & (xs <= x1 + clearance))
        rows = np.flatnonzero((ys >= y0 - clearance) & (ys <= y1 + clearance))
        if not (len(cols) and len(rows)):
            continue
        gx, gy = xs[cols][None, :], ys[rows][:, None]
        if isinstance(o, Box):
            dx, dy = np.maximum(np.maximum(x0 - gx, gx - x1), 0.0), np.maximum(np.maximum(y0 - gy, gy - y1), 0.0)
            hit = dx**2 + dy**2 <= clearance**2
        else:
            hit = (gx - cx) ** 2 + (gy - cy) ** 2 <= (r + clearance) ** 2
        out[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1] |= hit
    return out


def region_labels(free: np.ndarray) -> np.ndarray:
    """Label raster: 0 on blocked cells, else an id shared by exactly the 4-connected free cells."""
    free = np.asarray(free, dtype=bool)
    ny, nx = free.shape
    padded = np.zeros((ny, nx + 2), dtype=np.int8)
    padded[:, 1:-1] = free
    edges = np.flatnonzero(np.diff(padded, axis=1))  # row-major: each run's start, then the end it stops before
    r0, c0 = np.divmod(edges[0::2], nx + 1)
    c1 = edges[1::2] % (nx + 1)
    parent = list(range(len(r0)))

    def find(k: int) -> int:
        """Root of run k's set (with path halving)."""
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    row_start = np.searchsorted(r0, np.arange(ny + 1)).tolist()
    lo, hi = c0.tolist(), c1.tolist()  # Python ints: the loop below indexes them one by one
    for row in range(ny - 1):
        i, i_end = row_start[row], row_start[row + 1]
        j, j_end = i_end, row_start[row + 2]
        while i < i_end and j < j_end:
            if lo[i] < hi[j] and lo[j] < hi[i]:  # the runs share a column: join them
                a, b = find(i), find(j)
                if a != b:
                    parent[b] = a
            if hi[i] < hi[j]:
                i += 1
            else:
                j += 1
    roots = np.array([find(k) for k in range(len(r0))], dtype=np.int32) + 1
    labels = np.zeros(ny * nx, dtype=np.int32)
    labels[free.ravel()] = np.repeat(roots, c1 - c0)  # the runs, in row-major order, are the free cells
    return labels.reshape(ny, nx)


@lru_cache(maxsize=4)
def free_regions(world: World, obstacles: tuple[Obstacle, ...], resolution: float, clearance: float) -> np.ndarray:
    """Region labels of a floor for a disc of ``clearance`` (cached: generators check many task sets per floor)."""
    labels = region_labels(~blocked_cells(world, obstacles, resolution, clearance))
    labels.setflags(write=False)
    return labels


def region_ids(labels: np.ndarray, resolution: float, point: tuple[float, float]) -> set[int]:
    """Free regions touching the point's cell or its 8 neighbours (a start may sit under a cell from free ones)."""
    ny, nx = labels.shape
    c = min(max(int(point[0] / resolution), 0), nx - 1)
    r = min(max(int(point[1] / resolution), 0), ny - 1)
    window = labels[max(r - 1, 0) : r + 2, max(c - 1, 0) : c + 2]
    return {int(v) for v in window.flat if v}  # not np.unique: it imports numpy.ma (~15 ms at start-up)


def unreachable_robots(scenario: Scenario, margin: float = 0.0) -> list[str]:
    """Names of robots whose goal is not connected to their start for a disc of radius + ``margin``."""
    res = check_resolution(scenario.world)
    labels = free_regions(scenario.world, scenario.obstacles, res, scenario.robot.radius + margin)
    return [
        r.name
        for r in scenario.robots
        if not region_ids(labels, res, r.start) & region_ids(labels, res, r.goal)
    ]


def check_reachable(scenario: Scenario, where: str | None = None, margin: float = 0.0) -> None:
    """Raise ScenarioError naming the first robot whose goal cannot be reached (and how many more)."""
    bad = unreachable_robots(scenario, margin)
    if not bad:
        return
    where = where or str(scenario.source or scenario.name)
    i = scenario.robot_index(bad[0])
    r = scenario.robots[i]
    more = f" ({len(bad) - 1} more robot(s) too: {', '.join(bad[1:])})" if len(bad) > 1 else ""
    raise ScenarioError(
        f"{where}: robots[{i}].goal: {r.name}'s goal {list(r.goal)} cannot be reached from its start "
        f"{list(r.start)} by a robot of radius {scenario.robot.radius + margin:g} m{more}"
    )
