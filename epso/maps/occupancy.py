"""Occupancy raster and Euclidean distance field of a scenario, for fast vectorised queries.

The planner asks ~10^5 clearance and segment questions per plan; answering them from a
precomputed distance field (bilinear lookup) is far cheaper than from the primitives.
Exact answers stay available on the Scenario itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from epso.errors import ParameterError
from epso.maps.field_cache import cached_field
from epso.scenario.model import Box, Obstacle, Scenario

MAX_CELLS = 40_000_000
"""Raster size limit (cells); a finer resolution on a big world is refused, not swapped to death."""


class GridQueries:
    """The queries every raster answers (points, segments, polylines), from per-cell signed distances.

    Subclasses give ``resolution``, ``width``, ``height``, ``shape`` and ``cell_distance``:
    ``OccupancyGrid`` holds the whole field, ``epso.maps.tiled.TiledGrid`` computes it in
    tiles where it is asked (worlds too big for one raster).
    """

    resolution: float
    width: float
    height: float

    @property
    def shape(self) -> tuple[int, int]:
        raise NotImplementedError

    def cell_distance(self, row: np.ndarray, col: np.ndarray) -> np.ndarray:
        """Signed distance (m) at the centres of cells (row, col), arrays of any one shape."""
        raise NotImplementedError

    def flat_distance(self, flat: np.ndarray) -> np.ndarray:
        """Signed distance at cells given by flat (row-major) indices."""
        return self.cell_distance(*np.divmod(flat, self.shape[1]))

    def cell_occupied(self, row: np.ndarray, col: np.ndarray) -> np.ndarray:
        """True for cells whose centre lies in raw geometry (their signed distance is negative)."""
        return self.cell_distance(row, col) < 0.0

    def graph_grid(self, resolution: float) -> GridQueries:
        """The raster a coarse free-space graph at ``resolution`` reads its clearances from: this one."""
        return self

    def cell_centers(self) -> np.ndarray:
        """World coordinates (ny, nx, 2) of every cell centre."""
        return _cell_centers(self.shape, self.resolution)

    def to_index(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Row and column of the cell containing each point (clipped to the raster)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        ny, nx = self.shape
        col = np.clip(np.floor(pts[:, 0] / self.resolution).astype(int), 0, nx - 1)
        row = np.clip(np.floor(pts[:, 1] / self.resolution).astype(int), 0, ny - 1)
        return row, col

    def is_occupied(self, points: np.ndarray) -> np.ndarray:
        """Raster answer: the cell holding each point is occupied (points outside count as occupied)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        row, col = self.to_index(pts)
        outside = ~self._inside(pts)
        return self.cell_occupied(row, col) | outside

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """Bilinear lookup of the signed distance field; outside the world is -inf-like (-1 m per m out)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        res = self.resolution
        ny, nx = self.shape
        fx = np.clip(pts[:, 0] / res - 0.5, 0.0, nx - 1.0)
        fy = np.clip(pts[:, 1] / res - 0.5, 0.0, ny - 1.0)
        x0 = np.minimum(fx.astype(int), nx - 2) if nx > 1 else np.zeros(len(fx), int)
        y0 = np.minimum(fy.astype(int), ny - 2) if ny > 1 else np.zeros(len(fy), int)
        tx = fx - x0
        ty = fy - y0
        x1 = np.minimum(x0 + 1, nx - 1)
        y1 = np.minimum(y0 + 1, ny - 1)
        d = self.cell_distance
        val = (
            d(y0, x0) * (1 - tx) * (1 - ty)
            + d(y0, x1) * tx * (1 - ty)
            + d(y1, x0) * (1 - tx) * ty
            + d(y1, x1) * tx * ty
        )
        out = self._outside_distance(pts)
        return np.where(out > 0, -out, val)

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Metres to the nearest obstacle surface (0 inside obstacles or outside the world)."""
        return np.maximum(self.signed_distance(points), 0.0)

    def points_free(self, points: np.ndarray, radius: float) -> np.ndarray:
        """True where a disc of ``radius`` at each point touches no obstacle (per the field)."""
        return self.signed_distance(points) > radius

    def segment_free(self, a: np.ndarray, b: np.ndarray, radius: float = 0.0) -> np.ndarray:
        """For segments a[k]→b[k] (arrays (N, 2) or (2,)), True where a disc of ``radius`` swept along stays free.

        Samples every segment at ≤ half a cell (all segments in one array operation).
        """
        a2 = np.asarray(a, dtype=float).reshape(-1, 2)
        b2 = np.asarray(b, dtype=float).reshape(-1, 2)
        a2, b2 = np.broadcast_arrays(a2, b2)
        length = np.linalg.norm(b2 - a2, axis=1)
        steps = int(np.ceil(length.max() / (0.5 * self.resolution))) if len(length) else 0
        t = np.linspace(0.0, 1.0, max(steps, 1) + 1)
        samples = a2[:, None, :] + t[None, :, None] * (b2 - a2)[:, None, :]
        free = self.points_free(samples.reshape(-1, 2), radius).reshape(len(a2), len(t))
        return free.all(axis=1)

    def path_free(self, path: np.ndarray, radius: float = 0.0) -> bool:
        """True when every segment of a polyline is free for a disc of ``radius``."""
        p = np.asarray(path, dtype=float).reshape(-1, 2)
        if len(p) < 2:
            return bool(self.points_free(p, radius).all())
        return bool(self.segment_free(p[:-1], p[1:], radius).all())

    def _inside(self, pts: np.ndarray) -> np.ndarray:
        return (pts[:, 0] >= 0) & (pts[:, 0] <= self.width) & (pts[:, 1] >= 0) & (pts[:, 1] <= self.height)

    def _outside_distance(self, pts: np.ndarray) -> np.ndarray:
        dx = np.maximum(np.maximum(-pts[:, 0], pts[:, 0] - self.width), 0.0)
        dy = np.maximum(np.maximum(-pts[:, 1], pts[:, 1] - self.height), 0.0)
        return np.hypot(dx, dy)


@dataclass(frozen=True)
class OccupancyGrid(GridQueries):
    """A raster of a scenario. Row i, column j is the cell centred at ((j+.5)·res, (i+.5)·res).

    ``occupied`` marks cells whose centre lies in raw (uninflated) geometry; ``distance`` is
    the signed distance in metres from each cell centre to the nearest obstacle surface
    (negative inside), computed with two Euclidean distance transforms.
    """

    resolution: float
    width: float
    height: float
    occupied: np.ndarray
    distance: np.ndarray

    @property
    def shape(self) -> tuple[int, int]:
        return self.occupied.shape  # type: ignore[return-value]

    def cell_distance(self, row: np.ndarray, col: np.ndarray) -> np.ndarray:
        """The field at cells (row, col) (one flat take: the swarm's hot path)."""
        return np.take(self.distance, row * self.distance.shape[1] + col)

    def flat_distance(self, flat: np.ndarray) -> np.ndarray:
        """The field at flat (row-major) cell indices: one take (the swarm's hot path)."""
        return self.distance.ravel()[flat]

    def cell_occupied(self, row: np.ndarray, col: np.ndarray) -> np.ndarray:
        """The raster at cells (row, col)."""
        return self.occupied[row, col]

    def inflate(self, radius: float) -> np.ndarray:
        """Boolean raster of cells within ``radius`` of an obstacle (the robot's configuration space)."""
        return self.distance <= radius


def _cell_centers(shape: tuple[int, int], res: float) -> np.ndarray:
    ny, nx = shape
    xs = (np.arange(nx) + 0.5) * res
    ys = (np.arange(ny) + 0.5) * res
    gx, gy = np.meshgrid(xs, ys)
    return np.stack([gx, gy], axis=-1)


def rasterize(
    scenario: Scenario,
    resolution: float = 0.1,
    window: tuple[int, int, int, int] | None = None,
    obstacles: tuple[Obstacle, ...] | None = None,
) -> np.ndarray:
    """Boolean raster (ny, nx): a cell is occupied when its centre lies in raw geometry.

    Painted primitive by primitive over each one's bounding window, with the same closed
    inequalities as ``Scenario.is_occupied``, so the two agree exactly at cell centres.
    ``window`` (row0, row1, col0, col1) paints only that block of the world's raster (the same
    cells, bit for bit); ``obstacles`` replaces the scenario's (a caller's pre-filtered list).
    """
    ny, nx = grid_shape(scenario, resolution, limit=MAX_CELLS if window is None else None)
    r0, r1, c0, c1 = window or (0, ny, 0, nx)
    xs = (np.arange(c0, c1) + 0.5) * resolution
    ys = (np.arange(r0, r1) + 0.5) * resolution
    occ = np.zeros((r1 - r0, c1 - c0), dtype=bool)
    for o in scenario.all_obstacles if obstacles is None else obstacles:
        if isinstance(o, Box):
            cols = np.flatnonzero((xs >= o.min[0]) & (xs <= o.max[0]))
            rows = np.flatnonzero((ys >= o.min[1]) & (ys <= o.max[1]))
            if len(cols) and len(rows):
                occ[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1] = True
        else:
            (cx, cy), r = o.center, o.radius
            cols = np.flatnonzero((xs >= cx - r) & (xs <= cx + r))
            rows = np.flatnonzero((ys >= cy - r) & (ys <= cy + r))
            if len(cols) and len(rows):
                gx, gy = np.meshgrid(xs[cols], ys[rows])
                disc = np.hypot(gx - cx, gy - cy) - r <= 0.0
                occ[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1] |= disc
    return occ


def signed_field(occ: np.ndarray, resolution: float, cap: float | None = None) -> np.ndarray:
    """Signed distance (m) at cell centres of a raster: two Euclidean distance transforms.

    Outside distance: EDT to the nearest occupied centre minus half a cell (the surface lies
    between centres); inside: minus the EDT to the nearest free centre plus half a cell.
    ``cap`` limits both EDTs (a tile computed with a halo of ``cap`` is exact below it).
    """
    from scipy import ndimage  # local: keeps scipy out of `validate` and `--help` start-up

    outside = ndimage.distance_transform_edt(~occ, sampling=resolution) if occ.any() else None
    if outside is None:
        outside = np.full(occ.shape, np.inf)
    inside = ndimage.distance_transform_edt(occ, sampling=resolution) if not occ.all() else np.full(occ.shape, np.inf)
    if cap is not None:
        outside = np.minimum(outside, cap)
        inside = np.minimum(inside, cap)
    half = 0.5 * resolution
    return np.where(occ, -(inside - half), outside - half)


def build_grid(scenario: Scenario, resolution: float = 0.1) -> OccupancyGrid:
    """Rasterise a whole scenario and compute its signed distance field (``signed_field``).

    The field is accurate to about one cell, which the planner's margins absorb.
    """
    occ = rasterize(scenario, resolution)
    if occ.all():
        raise ParameterError(f"{scenario.name}: the whole world is occupied at resolution {resolution} m")
    dist = cached_field(occ, resolution, lambda: signed_field(occ, resolution))
    return OccupancyGrid(resolution, scenario.world.width, scenario.world.height, occ, dist)


def grid_shape(scenario: Scenario, resolution: float, limit: int | None = MAX_CELLS) -> tuple[int, int]:
    """(rows, columns) of the scenario's raster at ``resolution``; over ``limit`` cells is refused."""
    if not (np.isfinite(resolution) and resolution > 0):
        raise ParameterError(f"resolution: must be a positive number of metres (got {resolution})")
    nx = max(1, int(round(scenario.world.width / resolution)))
    ny = max(1, int(round(scenario.world.height / resolution)))
    if limit is not None and nx * ny > limit:
        raise ParameterError(
            f"resolution: {resolution} m gives {nx} x {ny} cells for {scenario.name}, "
            f"over the limit of {limit:,}; use a coarser resolution"
        )
    return ny, nx
