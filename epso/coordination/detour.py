"""Side-step detours: the planned path shifted sideways (keep right first), as candidates for a
robot whose conflict waiting cannot resolve (two robots head-on on one line).

The shift ramps in over the first and out over the last few metres, so start and goal stay
where they are; a candidate is kept only when it clears the shelves on the occupancy grid
by the robot radius plus a margin. Each candidate is then timed like the original path
(epso.coordination.profile); only when none works does the space-time search run.
"""

from __future__ import annotations

import numpy as np

from epso.coordination.trajectory import along
from epso.geometry import arc_lengths
from epso.maps.occupancy import OccupancyGrid

SHIFTS = (-1.0, 1.0, -2.0, 2.0)
"""Lateral shifts in separations (negative: to the right of the direction of travel)."""


def detours(path: np.ndarray, grid: OccupancyGrid, separation: float, clearance: float,
            ramp_m: float = 3.0, ds: float = 0.1) -> list[np.ndarray]:
    """Shifted copies of ``path`` (right, left, further right, further left) that stay clear."""
    pts = along(path, ds)
    if len(pts) < 3:
        return []
    arc = arc_lengths(pts)
    total = arc[-1]
    ramp = min(ramp_m, total / 3.0)
    weight = np.clip(np.minimum(arc, total - arc) / max(ramp, 1e-9), 0.0, 1.0)
    weight = weight * weight * (3.0 - 2.0 * weight)  # smoothstep: no kink where the shift begins
    normal = _left_normals(pts, window=max(1, int(round(1.0 / ds))))
    out = []
    for k in SHIFTS:
        cand = pts + (k * separation * weight)[:, None] * normal
        if grid.signed_distance(cand).min() >= clearance:
            out.append(cand)
    return out


def _left_normals(pts: np.ndarray, window: int) -> np.ndarray:
    """Unit left normals (N, 2) of the path direction averaged over ``window`` points each way."""
    n = len(pts)
    idx = np.arange(n)
    ahead = pts[np.minimum(idx + window, n - 1)] - pts[np.maximum(idx - window, 0)]
    length = np.linalg.norm(ahead, axis=1, keepdims=True)
    t = ahead / np.maximum(length, 1e-12)
    return np.column_stack([-t[:, 1], t[:, 0]])
