"""Maps of a scenario's free space: occupancy rasters, distance fields, geodesics and reachability.

Owns: ``occupancy`` (the raster and signed distance field every planner queries; ``field_cache``
keeps that field, and ``shortest``'s searched lengths, on disk for the next fresh process), ``tiled``
(the same field computed in tiles for big worlds), ``geodesic`` (distance-to-goal around
inflated obstacles), ``reachability`` (connected free space: can each robot reach its goal) and
``shortest`` (the any-angle shortest free length start to goal: the optimum of SPL).
May import epso.scenario, epso.errors, epso.geometry and numpy (scipy inside functions only, so
``validate`` starts without it); never epso.planners, mujoco or sim.
"""

from epso.maps.geodesic import FreeSpaceGraph, GeodesicField, free_space, geodesic_field, graph_resolution
from epso.maps.occupancy import GridQueries, OccupancyGrid, build_grid, grid_shape, rasterize, signed_field
from epso.maps.reachability import check_reachable, free_regions, unreachable_robots
from epso.maps.shortest import VisibilityGraph, shortest_free_length
from epso.maps.tiled import TiledGrid, planning_grid

__all__ = [
    "FreeSpaceGraph", "GeodesicField", "GridQueries", "OccupancyGrid", "TiledGrid", "build_grid", "check_reachable",
    "free_regions", "free_space", "geodesic_field", "graph_resolution", "grid_shape", "planning_grid", "rasterize",
    "signed_field", "shortest_free_length", "unreachable_robots", "VisibilityGraph",
]  # fmt: skip
