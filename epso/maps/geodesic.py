"""Geodesic distance-to-goal fields: shortest-path distance around inflated obstacles.

Values are metres along the path, weighted up near obstacles (CENTRE_WEIGHT), so they
rank candidates by "how far is the goal the way a careful robot would go".

epso-safe's fitness uses this instead of the straight-line distance of eq. 3.6, so a
swarm never prefers a point behind a wall because it is closer "as the crow flies" (the
U-shaped-shelf trap). The field is Dijkstra on an 8-connected raster of the free space
for the inflated robot (scipy.sparse.csgraph), coarser than the occupancy grid because it
only ranks candidate waypoints; acceptance of a waypoint is still checked on the fine grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from epso.geometry import arc_lengths
from epso.maps.occupancy import GridQueries

CENTRE_WEIGHT = 2.0
"""Extra cost per metre, at zero spare clearance, of cells near obstacles (falls to 0 at
CENTRE_RANGE_M spare): shortest paths then run down the middle of passages instead of
grazing shelf corners, so the geodesic seed of epso-safe can reach far through a gap."""
CENTRE_RANGE_M = 1.0

MAX_GRAPH_CELLS = 250_000
"""The free-space graph is coarsened to at most this many cells (huge worlds: Dijkstra and its
sparse graph stay around a second and tens of MB; the thesis maps at 0.25 m have 160,000)."""

UNREACHABLE = 1.0e6
"""Field value (metres) of cells with no free path to the goal: finite, so swarms still rank them."""


@dataclass(frozen=True)
class FreeSpaceGraph:
    """The free cells of a raster (cells whose centre clears the obstacles by ``clearance``)."""

    resolution: float
    clearance: float
    free: np.ndarray
    nearest_free: np.ndarray
    """For every cell, the flat index of the nearest free cell (itself when free)."""
    gap: np.ndarray
    """For every cell, metres to that nearest free cell (0 when free)."""
    graph: object

    @property
    def shape(self) -> tuple[int, int]:
        return self.free.shape  # type: ignore[return-value]

    def cell_of(self, points: np.ndarray) -> np.ndarray:
        """Flat index of the cell holding each point (clipped to the raster)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        ny, nx = self.shape
        col = np.clip((pts[:, 0] / self.resolution).astype(int), 0, nx - 1)
        row = np.clip((pts[:, 1] / self.resolution).astype(int), 0, ny - 1)
        return row * nx + col

    def center_of(self, flat: np.ndarray) -> np.ndarray:
        """World coordinates of cell centres given flat indices."""
        ny, nx = self.shape
        row, col = np.divmod(np.asarray(flat), nx)
        return np.stack([(col + 0.5) * self.resolution, (row + 0.5) * self.resolution], axis=-1)


@dataclass(frozen=True)
class GeodesicField:
    """Metres along the shortest free path from every cell to one goal, with the path tree."""

    space: FreeSpaceGraph
    goal: tuple[float, float]
    distance: np.ndarray
    """Flat array: geodesic metres from each cell's nearest free cell to the goal (UNREACHABLE if none)."""
    predecessor: np.ndarray
    """Flat array: next cell towards the goal (-9999 at the goal and where unreachable)."""
    source: int = -1
    """The goal's cell: points in it are valued by their straight distance to the goal."""

    def reachable(self, point: np.ndarray) -> bool:
        """True when a free path joins the point's cell to the goal."""
        cell = int(self.space.nearest_free[self.space.cell_of(point)[0]])
        return bool(self.distance[cell] < UNREACHABLE)

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """Geodesic distance estimate for points (..., 2): cell value plus offset to its free cell centre."""
        pts = np.asarray(points, dtype=float)
        flat = pts.reshape(-1, 2)
        cell = self.space.cell_of(flat)
        free_cell = self.space.nearest_free[cell]
        centre = self.space.center_of(free_cell)
        offset = np.linalg.norm(flat - centre, axis=1)
        # Points in blocked cells pay twice their way out, so swarms drift back to free space.
        value = self.distance[free_cell] + offset + self.space.gap[cell]
        at_goal = free_cell == self.source
        value[at_goal] = np.linalg.norm(flat[at_goal] - np.asarray(self.goal), axis=1) + self.space.gap[cell[at_goal]]
        return value.reshape(pts.shape[:-1])

    def path_from(self, point: np.ndarray, max_length: float) -> np.ndarray:
        """Cell centres (K, 2) along the shortest path from the point's cell towards the goal, up to max_length."""
        cell = int(self.space.nearest_free[self.space.cell_of(point)[0]])
        cells = [cell]
        limit = int(np.ceil(max_length / self.space.resolution)) + 1
        for _ in range(limit):
            nxt = int(self.predecessor[cells[-1]])
            if nxt < 0:
                break
            cells.append(nxt)
        pts = self.space.center_of(np.array(cells))
        along = arc_lengths(pts)
        pts = pts[along <= max_length]
        if self.predecessor[cells[len(pts) - 1]] < 0 and self.distance[cells[len(pts) - 1]] < UNREACHABLE:
            pts = np.vstack([pts, np.asarray(self.goal)[None]])  # the chain ended at the goal cell
        return pts


def graph_resolution(width: float, height: float, resolution: float) -> float:
    """``resolution``, coarsened where the world would need more than MAX_GRAPH_CELLS cells."""
    return max(float(resolution), math.sqrt(width * height / MAX_GRAPH_CELLS))


def free_space(grid: GridQueries, clearance: float, resolution: float) -> FreeSpaceGraph:
    """Raster of cells whose centre has more than ``clearance`` to obstacles (fine-grid lookup), as a graph.

    The cell size is ``graph_resolution`` of ``resolution``; clearances come from
    ``grid.graph_grid`` (the fine grid itself, or a raster at the graph's size for tiled grids).
    Not cached here (arrays are not hashable keys); epso.planners caches it per scenario.
    """
    from scipy import ndimage  # local: scipy stays out of start-up (scenario checks import this module)

    resolution = graph_resolution(grid.width, grid.height, resolution)
    source = grid.graph_grid(resolution)
    nx = max(1, int(round(grid.width / resolution)))
    ny = max(1, int(round(grid.height / resolution)))
    xs = (np.arange(nx) + 0.5) * resolution
    ys = (np.arange(ny) + 0.5) * resolution
    gx, gy = np.meshgrid(xs, ys)
    centres = np.stack([gx.ravel(), gy.ravel()], axis=1)
    clear = source.signed_distance(centres).reshape(ny, nx)
    free = clear > clearance
    spare = np.clip((clear - clearance) / CENTRE_RANGE_M, 0.0, 1.0)
    cost = 1.0 + CENTRE_WEIGHT * (1.0 - spare)
    if free.any():
        gap, (ir, ic) = ndimage.distance_transform_edt(~free, sampling=resolution, return_indices=True)
        nearest = (ir * nx + ic).ravel()
    else:
        gap = np.zeros(free.shape)
        nearest = np.arange(free.size)
    return FreeSpaceGraph(resolution, clearance, free, nearest, gap.ravel(), _grid_graph(free, cost, resolution))


def _grid_graph(free: np.ndarray, cost: np.ndarray, res: float) -> object:
    """Sparse 8-connected graph over free cells (undirected edges stored once), length x mean cell cost."""
    from scipy.sparse import coo_matrix

    ny, nx = free.shape
    idx = np.arange(free.size).reshape(ny, nx)
    rows, cols, weights = [], [], []
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        r0 = slice(0, ny - dr)
        r1 = slice(dr, ny)
        c0 = slice(max(0, -dc), nx - max(0, dc))
        c1 = slice(max(0, dc), nx + min(0, dc))
        both = free[r0, c0] & free[r1, c1]
        if dr and dc:
            # No diagonal squeeze between two blocked orthogonal neighbours.
            both &= free[r0, c1] & free[r1, c0]
        a = idx[r0, c0][both]
        b = idx[r1, c1][both]
        rows.append(a)
        cols.append(b)
        mean_cost = 0.5 * (cost[r0, c0][both] + cost[r1, c1][both])
        weights.append(res * np.hypot(dr, dc) * mean_cost)
    r = np.concatenate(rows)
    c = np.concatenate(cols)
    w = np.concatenate(weights)
    return coo_matrix((w, (r, c)), shape=(free.size, free.size)).tocsr()


def geodesic_field(space: FreeSpaceGraph, goal: tuple[float, float]) -> GeodesicField:
    """Shortest free-path distance from every cell to ``goal`` (Dijkstra from the goal's free cell)."""
    from scipy.sparse.csgraph import dijkstra

    goal = (float(goal[0]), float(goal[1]))
    source = int(space.nearest_free[space.cell_of(np.asarray(goal))[0]])
    dist, pred = dijkstra(space.graph, directed=False, indices=source, return_predecessors=True)
    dist = np.where(np.isfinite(dist), dist, UNREACHABLE)
    # The source cell's centre is not the goal itself: add that offset to every value.
    dist = np.where(dist < UNREACHABLE, dist + float(np.linalg.norm(space.center_of(source) - goal)), dist)
    return GeodesicField(space, goal, dist, pred, source)


__all__ = ["FreeSpaceGraph", "GeodesicField", "UNREACHABLE", "free_space", "geodesic_field"]
