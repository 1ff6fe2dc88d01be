"""Can each robot get from its start to its goal? Connected free space of the inflated robot.

A scenario can load fine and still be unsolvable: a goal walled in, a start in a closed
room. This answers it on the occupancy grid: the free cells for a disc of the robot's radius
(plus an optional margin) are labelled into 4-connected regions, and a goal is reachable when
its cell's region is the start's. It costs a raster and a distance transform, so plain
loading does not run it: ``epso-sim validate`` and the scenario generators do (a deliberate
trap scenario still loads, plans and runs).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy import ndimage

from epso.errors import ScenarioError
from epso.occupancy import OccupancyGrid, build_grid
from epso.scenario import Obstacle, Scenario, World

RESOLUTION_M = 0.1
"""Raster cell size for the check on ordinary worlds (the planners' resolution)."""
MAX_CHECK_CELLS = 4_000_000
"""Bigger worlds are checked on a coarser raster so validation stays around a second."""


def check_resolution(scenario: Scenario) -> float:
    """The raster cell size for the check: 0.1 m, coarser on huge worlds (at most MAX_CHECK_CELLS cells)."""
    area = scenario.world.width * scenario.world.height
    return max(RESOLUTION_M, math.sqrt(area / MAX_CHECK_CELLS))


def grid_for(scenario: Scenario, resolution: float) -> OccupancyGrid:
    """The occupancy grid of the scenario's floor, cached by its geometry (robots do not matter).

    Generators check many task sets on one floor (thesis-pairs on a 100 m map): the raster and
    distance field are built once per floor, not once per check.
    """
    return _cached_grid(scenario.world, scenario.obstacles, resolution)


@lru_cache(maxsize=4)
def _cached_grid(world: World, obstacles: tuple[Obstacle, ...], resolution: float) -> OccupancyGrid:
    return build_grid(Scenario(name="floor", world=world, obstacles=obstacles, robots=()), resolution)


def free_regions(grid: OccupancyGrid, clearance: float) -> np.ndarray:
    """Label raster (ny, nx): 0 where a disc of ``clearance`` hits an obstacle, else its 4-connected region id."""
    labels, _ = ndimage.label(grid.distance > clearance)
    return labels


def region_ids(grid: OccupancyGrid, labels: np.ndarray, point: tuple[float, float]) -> set[int]:
    """Free regions touching the point's cell or its 8 neighbours (a start may sit under a cell from free ones)."""
    row, col = grid.to_index(np.array([point]))
    r, c = int(row[0]), int(col[0])
    window = labels[max(r - 1, 0) : r + 2, max(c - 1, 0) : c + 2]
    return {int(v) for v in np.unique(window) if v}


def unreachable_robots(scenario: Scenario, margin: float = 0.0, grid: OccupancyGrid | None = None) -> list[str]:
    """Names of robots whose goal is not connected to their start for a disc of radius + ``margin``."""
    grid = grid or grid_for(scenario, check_resolution(scenario))
    labels = free_regions(grid, scenario.robot.radius + margin)
    out = []
    for r in scenario.robots:
        if not region_ids(grid, labels, r.start) & region_ids(grid, labels, r.goal):
            out.append(r.name)
    return out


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
