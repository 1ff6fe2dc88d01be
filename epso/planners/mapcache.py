"""Per-geometry planning data (occupancy raster, free-space graphs, geodesic fields), cached in the process.

Sweeps call ``plan`` many times on one map; the cache holds only deterministic data derived
from the geometry, so a plan still depends only on scenario, planner, parameters and seed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

from epso.maps.geodesic import FreeSpaceGraph, GeodesicField, free_space, geodesic_field
from epso.maps.occupancy import GridQueries
from epso.maps.tiled import planning_grid
from epso.scenario.model import Scenario


@dataclass
class MapCache:
    """Per-geometry data shared by every plan on the same map (built lazily, then reused)."""

    grid: GridQueries
    """Dense for ordinary worlds, tiled for huge ones (epso.maps.tiled.planning_grid)."""
    spaces: dict[tuple[float, float], FreeSpaceGraph] = field(default_factory=dict)
    fields: dict[tuple[float, float, float, float], GeodesicField] = field(default_factory=dict)

    def space(self, clearance: float, resolution: float) -> FreeSpaceGraph:
        """Free cells for a robot needing ``clearance`` at ``resolution`` (built once)."""
        key = (round(clearance, 6), round(resolution, 6))
        if key not in self.spaces:
            self.spaces[key] = free_space(self.grid, clearance, resolution)
        return self.spaces[key]

    def field(self, clearance: float, resolution: float, goal: tuple[float, float]) -> GeodesicField:
        """Geodesic distance-to-``goal`` field in that free space (built once)."""
        key = (round(clearance, 6), round(resolution, 6), float(goal[0]), float(goal[1]))
        if key not in self.fields:
            self.fields[key] = geodesic_field(self.space(clearance, resolution), goal)
        return self.fields[key]


def map_cache(scenario: Scenario, resolution: float) -> MapCache:
    """The cached grid (and geodesic fields) of this scenario's geometry at ``resolution``."""
    return _cached(scenario.world, scenario.obstacles, float(resolution), scenario.name)


@lru_cache(maxsize=8)
def _cached(world: Any, obstacles: tuple, resolution: float, name: str) -> MapCache:
    stub = Scenario(name=name, world=world, obstacles=obstacles, robots=())
    return MapCache(planning_grid(stub, resolution))
