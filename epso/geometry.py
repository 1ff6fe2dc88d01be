"""Plane geometry shared by planning and the trial loop: signed distance to boxes and discs, and
polyline resampling (densify at a maximum step, or re-space at a fixed arc length).

One home for each: the scenario's exact queries, the planners' metrics and the trial loop's
clearance all call these, so a distance or a 1 m resampling means the same thing everywhere.
Pure numpy; imports nothing from the project. The per-point distance formulas use numpy ufuncs
only, so sim compiles the very same functions with numba for its per-robot kernels.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def as_points(points: Any) -> np.ndarray:
    """Points as a float (N, 2) array; a single (2,) point becomes (1, 2); ValueError otherwise."""
    pts = np.asarray(points, dtype=float)
    if pts.ndim == 1:
        pts = pts.reshape(1, 2)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"points must have shape (N, 2), got {pts.shape}")
    return pts


def box_point_distance(px: Any, py: Any, cx: Any, cy: Any, hx: Any, hy: Any) -> Any:
    """Signed distance from points (px, py) to boxes of centre (cx, cy) and half-sizes (hx, hy).

    Outside part sqrt(mx² + my²) plus inside part min(max(qx, qy), 0), written out per axis.
    The one home of the formula: numpy ufuncs only, so it broadcasts over arrays (the wrappers
    below) and compiles unchanged for scalars under numba (sim.avoidance's per-robot kernels).
    """
    qx = np.abs(px - cx) - hx
    qy = np.abs(py - cy) - hy
    mx, my = np.maximum(qx, 0.0), np.maximum(qy, 0.0)
    return np.sqrt(mx * mx + my * my) + np.minimum(np.maximum(qx, qy), 0.0)


def circle_point_distance(px: Any, py: Any, cx: Any, cy: Any, r: Any) -> Any:
    """Signed distance from points (px, py) to discs of centre (cx, cy) and radius r (ufuncs, as above)."""
    dx, dy = px - cx, py - cy
    return np.sqrt(dx * dx + dy * dy) - r


def box_centres(boxes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centres and half-sizes (M, 2) of boxes (M, 4) = xmin, ymin, xmax, ymax."""
    return 0.5 * (boxes[:, :2] + boxes[:, 2:]), 0.5 * (boxes[:, 2:] - boxes[:, :2])


def box_signed_distance(
    points: np.ndarray, boxes: np.ndarray, center: np.ndarray | None = None, half: np.ndarray | None = None
) -> np.ndarray:
    """Signed distance (N, M) from points (N, 2) to axis-aligned boxes (M, 4) = xmin, ymin, xmax, ymax.

    ``center`` and ``half`` (M, 2) may be passed precomputed (sim.backends.proximity.StaticField does).
    """
    if center is None or half is None:
        center, half = box_centres(boxes)
    return box_point_distance(points[:, 0:1], points[:, 1:2], center[:, 0], center[:, 1], half[:, 0], half[:, 1])


def circle_signed_distance(points: np.ndarray, circles: np.ndarray) -> np.ndarray:
    """Signed distance (N, K) from points (N, 2) to discs (K, 3) = cx, cy, r."""
    return circle_point_distance(points[:, 0:1], points[:, 1:2], circles[:, 0], circles[:, 1], circles[:, 2])


def signed_distance(points: Any, boxes: np.ndarray, circles: np.ndarray) -> np.ndarray:
    """Signed distance (N,) to the nearest of the boxes and discs (inf when there are none)."""
    pts = as_points(points)
    dist = np.full(len(pts), np.inf)
    if len(boxes):
        dist = np.minimum(dist, box_signed_distance(pts, boxes).min(axis=1))
    if len(circles):
        dist = np.minimum(dist, circle_signed_distance(pts, circles).min(axis=1))
    return dist


def densify(path: Any, max_step: float = 0.1) -> np.ndarray:
    """The same polyline with extra points so no two consecutive points are over ``max_step`` apart.

    Original vertices are kept, so corners are not cut (what clearance checks need).
    """
    p = as_path(path)
    if len(p) < 2:
        return p.copy()
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    counts = np.maximum(np.ceil(seg / max_step).astype(int), 1)
    pieces = [p[:1]]
    for a, b, n in zip(p[:-1], p[1:], counts, strict=True):
        t = np.arange(1, n + 1)[:, None] / n
        pieces.append(a + t * (b - a))
    return np.concatenate(pieces)


def arc_lengths(points: Any) -> np.ndarray:
    """Arc length (N,) at each vertex of an (N, 2) polyline, 0 at the first: the one home of the idiom."""
    p = np.asarray(points, dtype=float)
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])


def resample_arc(path: Any, step: float) -> np.ndarray:
    """Points every ``step`` metres of arc length along a polyline (plus its end point).

    Vertices between samples are dropped: turn counts on the result no longer depend on
    how densely a planner sampled its own path.
    """
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(p) < 2:
        return p.copy()
    s = arc_lengths(p)
    if s[-1] <= 0:
        return p[:1].copy()
    s_new = np.arange(0.0, s[-1], step)
    if s[-1] - s_new[-1] > 1e-9:
        s_new = np.append(s_new, s[-1])
    return np.column_stack([np.interp(s_new, s, p[:, 0]), np.interp(s_new, s, p[:, 1])])


def as_path(path: Any) -> np.ndarray:
    """The path as a float (N, 2) array; ValueError for any other shape."""
    p = np.asarray(path, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"path must have shape (N, 2), got {p.shape}")
    return p
