"""A distance field computed in tiles where the planner asks, so big worlds cost what their paths need.

A 500 x 500 m world at 0.1 m is 25 million cells: one dense field and its two distance
transforms took 20-30 s and 1-2 GB. The planner, however, only asks about a few metres
around each robot's path. ``TiledGrid`` splits the raster into square tiles and computes a
tile (its raster and both distance transforms over the tile plus a halo of ``FAR_M``) the
first time a query lands in it. Inside ``FAR_M`` of an obstacle the values are the dense
field's, bit for bit (the nearest feature lies in the halo); farther away the field reads
``FAR_M`` (every planning test compares clearances of a few metres at most). Computed tiles
live in one pool array, so a query is a single gather; a tile whose halo holds no obstacle
shares the pool's far-field block instead of storing one.

``planning_grid`` picks the dense ``OccupancyGrid`` for ordinary worlds (the thesis maps,
whose plans stay as they were) and a ``TiledGrid`` above ``DENSE_MAX_CELLS``.
May import: numpy, scipy (through epso.maps.occupancy), epso.scenario.model, epso.maps.occupancy.
"""

from __future__ import annotations

import math

import numpy as np

from epso.maps.occupancy import GridQueries, OccupancyGrid, build_grid, grid_shape, rasterize, signed_field
from epso.scenario.model import Box, Scenario

DENSE_MAX_CELLS = 4_000_000
"""Worlds up to this many cells at the planning resolution get one dense field (200 x 200 m at 0.1 m)."""
TILE_CELLS = 256
"""Tile side in cells (25.6 m at 0.1 m)."""
FAR_M = 5.0
"""Halo of each tile: distances below it are exact, distances beyond it read FAR_M."""


def planning_grid(scenario: Scenario, resolution: float = 0.1) -> GridQueries:
    """The planner's raster: dense up to DENSE_MAX_CELLS cells, tiled (computed where asked) above."""
    ny, nx = grid_shape(scenario, resolution, limit=None)
    if nx * ny <= DENSE_MAX_CELLS:
        return build_grid(scenario, resolution)
    return TiledGrid(scenario, resolution)


class TiledGrid(GridQueries):
    """The signed distance field of a scenario, tile by tile on first use (see the module docstring)."""

    def __init__(self, scenario: Scenario, resolution: float) -> None:
        self.resolution = float(resolution)
        self.width = scenario.world.width
        self.height = scenario.world.height
        self._scenario = scenario
        self._shape = grid_shape(scenario, resolution, limit=None)
        self._halo = int(math.ceil(FAR_M / resolution))
        self._tile_cols = -(-self._shape[1] // TILE_CELLS)
        n_tiles = -(-self._shape[0] // TILE_CELLS) * self._tile_cols
        self._slot = np.full(n_tiles, -1, dtype=np.intp)
        """Each tile's block in the pool; -1 until computed. Block 0 is the far-field constant."""
        self._pool = np.full((8, TILE_CELLS, TILE_CELLS), FAR_M - 0.5 * self.resolution)
        self._used = 1
        self._graph_grids: dict[float, OccupancyGrid] = {}
        obstacles = scenario.all_obstacles
        self._obstacles = obstacles
        self._bounds = np.array([_bounds(o) for o in obstacles], dtype=float).reshape(-1, 4)

    @property
    def shape(self) -> tuple[int, int]:
        return self._shape

    @property
    def tiles_computed(self) -> int:
        """How many tiles have been asked for so far (far-field tiles included)."""
        return int((self._slot >= 0).sum())

    @property
    def tiles_stored(self) -> int:
        """How many tiles hold a field of their own (TILE_CELLS² floats each)."""
        return self._used - 1

    def cell_distance(self, row: np.ndarray, col: np.ndarray) -> np.ndarray:
        """The field at cells (row, col): one gather from the tile pool, computing new tiles first."""
        tr, rr = np.divmod(np.asarray(row), TILE_CELLS)
        tc, cc = np.divmod(np.asarray(col), TILE_CELLS)
        tid = tr * self._tile_cols + tc
        slots = self._slot[tid]
        if (slots < 0).any():
            for t in np.unique(tid[slots < 0]):
                self._slot[t] = self._store(self._compute(*divmod(int(t), self._tile_cols)))
            slots = self._slot[tid]
        return self._pool.reshape(-1)[(slots * TILE_CELLS + rr) * TILE_CELLS + cc]

    @property
    def distance(self) -> np.ndarray:
        """The whole field as one dense array: every tile computed. Only for callers that need the
        full raster (the OMPL baselines' validity grid); it costs what a dense grid costs."""
        ny, nx = self._shape
        rows, cols = np.mgrid[0:ny, 0:nx]
        return self.cell_distance(rows, cols)

    def graph_grid(self, resolution: float) -> OccupancyGrid:
        """A dense raster at the (coarse) graph resolution, so the free-space graph never touches every tile."""
        key = round(float(resolution), 9)
        if key not in self._graph_grids:
            self._graph_grids[key] = build_grid(self._scenario, resolution)
        return self._graph_grids[key]

    def _store(self, tile: np.ndarray | None) -> int:
        """Put a computed tile into the pool (growing it by doubling); None is the far-field block 0."""
        if tile is None:
            return 0
        if self._used == len(self._pool):
            grown = np.full((2 * len(self._pool), TILE_CELLS, TILE_CELLS), FAR_M - 0.5 * self.resolution)
            grown[: self._used] = self._pool
            self._pool = grown
        self._pool[self._used, : tile.shape[0], : tile.shape[1]] = tile
        self._used += 1
        return self._used - 1

    def _compute(self, tr: int, tc: int) -> np.ndarray | None:
        """Rasterise the tile plus its halo, take both transforms there, keep the tile's block.

        None when no obstacle lies within the halo (the tile reads FAR_M throughout).
        """
        ny, nx = self._shape
        h, res = self._halo, self.resolution
        r0, c0 = tr * TILE_CELLS, tc * TILE_CELLS
        r1, c1 = min(r0 + TILE_CELLS, ny), min(c0 + TILE_CELLS, nx)
        wr0, wr1, wc0, wc1 = max(r0 - h, 0), min(r1 + h, ny), max(c0 - h, 0), min(c1 + h, nx)
        lo = np.array([wc0 * res, wr0 * res])
        hi = np.array([wc1 * res, wr1 * res])
        near = np.flatnonzero(
            (self._bounds[:, 0] <= hi[0]) & (self._bounds[:, 2] >= lo[0])
            & (self._bounds[:, 1] <= hi[1]) & (self._bounds[:, 3] >= lo[1])
        )
        if len(near) == 0:
            return None
        obstacles = tuple(self._obstacles[i] for i in near)
        occ = rasterize(self._scenario, res, window=(wr0, wr1, wc0, wc1), obstacles=obstacles)
        if not occ.any():
            return None
        return signed_field(occ, res, cap=FAR_M)[r0 - wr0 : r1 - wr0, c0 - wc0 : c1 - wc0]


def _bounds(o: object) -> tuple[float, float, float, float]:
    """Axis-aligned bounds (xmin, ymin, xmax, ymax) of a box or circle obstacle."""
    if isinstance(o, Box):
        return (o.min[0], o.min[1], o.max[0], o.max[1])
    (cx, cy), r = o.center, o.radius  # type: ignore[attr-defined]
    return (cx - r, cy - r, cx + r, cy + r)
