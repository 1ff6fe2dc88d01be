"""The swarm's fitness (eq. 3.6-3.7 and the obstacle handling) and the fast segment-clearance lookup.

F for a candidate next waypoint p of a robot at x (all robots' candidates as one (R, P) array):

* ``lambda_goal * d(p, goal)``: eq. 3.6-3.7 (Euclidean; geodesic for epso-safe);
* the unstated term of the thesis' fitness totals (``unstated_term``): ``constant`` adds
  ``unstated_weight`` per robot (it shifts the totals, not the search), ``inverse-clearance``
  adds ``unstated_weight / clearance(p)`` (the chapter 4 reading: a longer distance to the
  surrounding obstacles is better), ``hinge`` adds ``unstated_weight * max(0, 1/clearance(p) -
  1/hinge_range_m)`` (the same repulsion felt only inside a short range), ``none`` adds nothing
  (docs/planners.md "Readings" has the passages each rests on);
* the tuned variants' soft terms: ``lambda_obstacle * max(0, radius + margin + influence -
  clearance(x->p))``, ``lambda_margin`` per metre short of the clearance margin and the
  repulsion from the robot's own earlier waypoints (``lambda_revisit``);
* ``PENALTY_COLLISION`` when the inflated robot would touch an obstacle on the segment x->p
  (an infeasible particle is kept in the swarm but never chosen while a free one exists).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from epso.maps.occupancy import GridQueries
from epso.planners.pso.config import SwarmParams

PENALTY_COLLISION = 1.0e6
"""Fitness added when the inflated robot would touch an obstacle along the segment."""
MIN_CLEARANCE_M = 0.05
"""Floor of the clearance in the inverse-clearance term (keeps it finite at a surface)."""

DistanceFn = Callable[[np.ndarray], np.ndarray]
"""Distance-to-goal of candidate points (R, P, 2) -> (R, P), one goal per robot row."""


def euclidean_distance(goals: np.ndarray) -> DistanceFn:
    """Eq. 3.6's straight-line distance from candidates to each robot's goal."""
    g = np.asarray(goals, dtype=float)

    def distance(points: np.ndarray) -> np.ndarray:
        return np.linalg.norm(points - g[:, None, :], axis=-1)

    return distance


def segment_clearance(grid: GridQueries, origins: np.ndarray, points: np.ndarray, max_len: float) -> np.ndarray:
    """A lower bound (R, P) on the clearance along segments origins[r] -> points[r, p], each at most ``max_len``.

    Samples every segment at ≤ one cell (the sample count is fixed by ``max_len``, so the
    whole swarm is one array operation) and reads the cell value of the distance field.
    Since a distance field changes by at most 1 m per metre, the true minimum is at least
    the sampled one minus half a sample step minus half a cell diagonal; that is
    subtracted, so a segment judged free is free.
    """
    res = grid.resolution
    n = max(int(np.ceil(max_len / res)), 1) + 1
    t = np.linspace(0.0, 1.0, n)
    ny, nx = grid.shape
    ox = origins[:, 0][:, None, None]
    oy = origins[:, 1][:, None, None]
    sx = ox + t * (points[..., 0:1] - ox)
    sy = oy + t * (points[..., 1:2] - oy)
    col = _cell(sx, 1.0 / res, nx)
    flat = _cell(sy, 1.0 / res, ny)
    flat *= nx
    flat += col
    d = grid.flat_distance(flat).min(axis=-1)
    step = max_len / (n - 1)
    return d - 0.5 * step - 0.5 * res * np.sqrt(2.0)


def _cell(coord: np.ndarray, inv: float, n: int) -> np.ndarray:
    """Cell index of each coordinate, clipped to 0..n-1 (in place: np.clip costs more on these small arrays)."""
    idx = (coord * inv).astype(np.intp)
    np.maximum(idx, 0, out=idx)
    np.minimum(idx, n - 1, out=idx)
    return idx


def point_clearance(grid: GridQueries, points: np.ndarray) -> np.ndarray:
    """Distance (..., ) from points (..., 2) to the nearest obstacle surface: the distance field's cell value."""
    res = grid.resolution
    ny, nx = grid.shape
    col = np.clip((points[..., 0] * (1.0 / res)).astype(np.intp), 0, nx - 1)
    row = np.clip((points[..., 1] * (1.0 / res)).astype(np.intp), 0, ny - 1)
    return grid.flat_distance(row * nx + col)


@dataclass(frozen=True)
class Fitness:
    """F of the module docstring for one outer step: robots at ``origins`` choosing their next waypoint."""

    grid: GridQueries
    distance: DistanceFn
    origins: np.ndarray
    radius: float
    params: SwarmParams
    visited: np.ndarray | None = None
    """(R, K, 2) earlier waypoints per robot (padded far away), for the revisit repulsion."""

    def segment_length(self, points: np.ndarray) -> float:
        """The longest segment to sample: the search radius, or more where particles left their disc."""
        radius = self.params.search_radius_m
        if self.params.confine_to_disc:
            return radius
        longest = float(np.sqrt(((points - self.origins[:, None, :]) ** 2).sum(-1).max(initial=0.0)))
        return longest if longest > radius * (1 + 1e-9) else radius

    def components(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(fitness without penalties, segment clearance), both (R, P)."""
        p = self.params
        clear = segment_clearance(self.grid, self.origins, points, self.segment_length(points))
        base = p.lambda_goal * self.distance(points) + self.unstated(points)
        if p.lambda_obstacle:
            wanted = self.radius + p.clearance_margin_m + p.obstacle_influence_m
            base = base + p.lambda_obstacle * np.maximum(wanted - clear, 0.0)
        return base, clear

    def unstated(self, points: np.ndarray) -> np.ndarray | float:
        """The reading of the thesis' unstated fitness term (module docstring) at candidates (R, P)."""
        p = self.params
        if p.unstated_term == "constant":
            return p.unstated_weight
        if p.unstated_term == "inverse-clearance":
            return p.unstated_weight / np.maximum(point_clearance(self.grid, points), MIN_CLEARANCE_M)
        if p.unstated_term == "hinge":
            inv = 1.0 / np.maximum(point_clearance(self.grid, points), MIN_CLEARANCE_M)
            return p.unstated_weight * np.maximum(inv - 1.0 / p.hinge_range_m, 0.0)
        return 0.0

    def revisit(self, points: np.ndarray) -> np.ndarray | float:
        """Repulsion (R, P) from earlier waypoints (0 without any or with lambda_revisit 0)."""
        p = self.params
        if self.visited is None or p.lambda_revisit == 0 or self.visited.shape[1] == 0:
            return 0.0
        d = np.linalg.norm(points[:, :, None, :] - self.visited[:, None, :, :], axis=-1)
        return p.lambda_revisit * np.maximum(1.0 - d / p.revisit_radius_m, 0.0).sum(axis=-1)

    def __call__(self, points: np.ndarray) -> np.ndarray:
        base, clear = self.components(points)
        base = base + self.revisit(points)
        shortfall = np.maximum(self.radius + self.params.clearance_margin_m - clear, 0.0)
        penalty = np.where(clear > self.radius, self.params.lambda_margin * shortfall, PENALTY_COLLISION)
        return base + penalty

    def at_waypoints(self, pos: np.ndarray) -> np.ndarray:
        """Each robot's fitness (without penalties) at its current waypoint (R, 2): what the figures plot."""
        p = self.params
        pts = pos[:, None, :]
        out = p.lambda_goal * self.distance(pts)[:, 0] + np.broadcast_to(self.unstated(pts), (len(pos), 1))[:, 0]
        if p.lambda_obstacle:
            wanted = self.radius + p.clearance_margin_m + p.obstacle_influence_m
            out = out + p.lambda_obstacle * np.maximum(wanted - self.grid.signed_distance(pos), 0.0)
        return out
