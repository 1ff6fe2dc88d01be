"""Path quality metrics on any polyline: length, turns, clearance, curvature, goal reach.

Every function takes an (N, 2) array of points in metres and is invariant under rotation
and translation of the plane (clearance excepted: it needs the map). Turn points follow the
thesis' rule (Appendix A, CodeA-2); curvature, angle-over-length and cusps follow Bench-MR's
ideas with the discrete definitions written in each docstring.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from epso.geometry import as_path, densify, resample_arc
from epso.params import param

RESAMPLED_TURN_STEP_M = 1.0
"""Arc spacing of the fixed-spacing turn count (``turn_points_resampled``), as for driven paths."""


@dataclass(frozen=True)
class MetricParams:
    """How a plan is judged, the same for every planner: goal reach and the turn rules."""

    goal_tolerance_m: float = param(0.5, 0.01, 50.0)
    """A path reaches its goal when its last point lies this close (also the swarm's stopping rule)."""
    turn_threshold_deg: float = param(5.0, 0.0, 180.0)
    cusp_threshold_deg: float = param(60.0, 0.0, 180.0)

ArrayLike = Any


class SignedDistanceField(Protocol):
    """Anything that answers signed distances to obstacles (a Scenario or an OccupancyGrid)."""

    def signed_distance(self, points: Any) -> np.ndarray: ...


def segment_lengths(path: ArrayLike) -> np.ndarray:
    """Lengths of the N-1 segments of a polyline."""
    p = as_path(path)
    return np.linalg.norm(np.diff(p, axis=0), axis=1)


def path_length(path: ArrayLike) -> float:
    """Total length of a polyline in metres (0 for fewer than two points)."""
    return float(segment_lengths(path).sum())


def turning_angles(path: ArrayLike) -> np.ndarray:
    """Angle (rad, 0..pi) between consecutive segments at each interior point i = 1..N-2.

    The thesis' rule: arccos of the normalised dot product of p[i-1]-p[i] and p[i]-p[i+1].
    Where a segment has zero length the angle is undefined (MATLAB gives NaN, which never
    exceeds a threshold); here it is 0 so it never counts as a turn either.
    """
    p = as_path(path)
    if len(p) < 3:
        return np.zeros(0)
    v1 = p[:-2] - p[1:-1]
    v2 = p[1:-1] - p[2:]
    n1 = np.linalg.norm(v1, axis=1)
    n2 = np.linalg.norm(v2, axis=1)
    denom = n1 * n2
    ok = denom > 1e-12
    cos = np.ones(len(v1))
    cos[ok] = np.einsum("ij,ij->i", v1[ok], v2[ok]) / denom[ok]
    return np.arccos(np.clip(cos, -1.0, 1.0))


def turn_point_indices(path: ArrayLike, threshold_deg: float = 5.0) -> np.ndarray:
    """Indices of the points where the direction changes by more than ``threshold_deg``."""
    angles = turning_angles(path)
    return np.flatnonzero(angles > np.radians(threshold_deg)) + 1


def turn_points(path: ArrayLike, threshold_deg: float = 5.0) -> int:
    """Number of turn points (thesis: angle between consecutive segments > 5 degrees)."""
    return int(len(turn_point_indices(path, threshold_deg)))


def turn_points_resampled(path: ArrayLike, threshold_deg: float = 5.0, step: float = RESAMPLED_TURN_STEP_M) -> int:
    """Turn points after resampling every ``step`` metres of arc: independent of the planner's own sampling."""
    return turn_points(resample_arc(as_path(path), step), threshold_deg)


def cusps(path: ArrayLike, threshold_deg: float = 60.0) -> int:
    """Number of sharp direction changes: turning angle above ``threshold_deg`` (Bench-MR: 60)."""
    return turn_points(path, threshold_deg)


def curvatures(path: ArrayLike) -> np.ndarray:
    """Discrete curvature (1/m) at interior points: turning angle over the mean adjacent segment length.

    A circle of radius R sampled at any spacing gives about 1/R; a sharp polyline corner
    gives angle / spacing, so sharp corners with short segments score high, as they should.
    """
    p = as_path(path)
    if len(p) < 3:
        return np.zeros(0)
    seg = segment_lengths(p)
    mean_len = 0.5 * (seg[:-1] + seg[1:])
    angles = turning_angles(p)
    out = np.zeros(len(angles))
    ok = mean_len > 1e-12
    out[ok] = angles[ok] / mean_len[ok]
    return out


def max_curvature(path: ArrayLike) -> float:
    """Largest discrete curvature along the path (1/m), 0 for a straight line."""
    k = curvatures(path)
    return float(k.max()) if len(k) else 0.0


def normalized_curvature(path: ArrayLike) -> float:
    """Bending energy per metre: sum of curvature^2 times local arc length, over path length (1/m^2)."""
    p = as_path(path)
    length = path_length(p)
    if len(p) < 3 or length <= 0:
        return 0.0
    seg = segment_lengths(p)
    ds = 0.5 * (seg[:-1] + seg[1:])
    return float((curvatures(p) ** 2 * ds).sum() / length)


def angle_over_length(path: ArrayLike) -> float:
    """AOL (Bench-MR): total absolute heading change over path length (rad/m)."""
    length = path_length(path)
    if length <= 0:
        return 0.0
    return float(turning_angles(path).sum() / length)


def clearances(path: ArrayLike, field: SignedDistanceField, max_step: float = 0.1) -> np.ndarray:
    """Signed distance from the path's centreline to the nearest obstacle surface, sampled at ≤ max_step."""
    return np.asarray(field.signed_distance(densify(path, max_step)), dtype=float)


def min_clearance(path: ArrayLike, field: SignedDistanceField, max_step: float = 0.1) -> float:
    """Smallest centreline-to-obstacle distance along the path (negative: the centreline is inside)."""
    return float(clearances(path, field, max_step).min())


def mean_clearance(path: ArrayLike, field: SignedDistanceField, max_step: float = 0.1) -> float:
    """Mean centreline-to-obstacle distance along the path (samples at ≤ max_step)."""
    return float(clearances(path, field, max_step).mean())


def collision_free(
    path: ArrayLike, field: SignedDistanceField, radius: float, max_step: float = 0.1
) -> bool:
    """True when a disc of ``radius`` swept along the path (sampled at ≤ max_step) touches nothing."""
    return bool(min_clearance(path, field, max_step) > radius)


def reached_goal(path: ArrayLike, goal: ArrayLike, tolerance: float) -> bool:
    """True when the path's last point lies within ``tolerance`` metres of the goal."""
    p = as_path(path)
    if len(p) == 0:
        return False
    return bool(np.linalg.norm(p[-1] - np.asarray(goal, dtype=float)) <= tolerance)


@dataclass(frozen=True)
class PathMetrics:
    """All metrics of one path, as plain numbers (what the plan JSON and reports use)."""

    length_m: float
    turn_points: int
    turn_points_resampled: int
    cusps: int
    min_clearance_m: float
    mean_clearance_m: float
    collision_free: bool
    max_curvature_1pm: float
    """Largest turning angle per metre after resampling every 1 m of arc (independent of the planner's sampling)."""
    normalized_curvature_1pm2: float
    aol_rad_per_m: float
    reached_goal: bool


def evaluate_path(
    path: ArrayLike,
    field: SignedDistanceField,
    radius: float,
    goal: ArrayLike,
    goal_tolerance: float,
    turn_threshold_deg: float = 5.0,
    cusp_threshold_deg: float = 60.0,
) -> PathMetrics:
    """Every metric of a path at once, for a robot of ``radius`` going to ``goal``."""
    p = as_path(path)
    clear = clearances(p, field)
    return PathMetrics(
        length_m=path_length(p),
        turn_points=turn_points(p, turn_threshold_deg),
        turn_points_resampled=turn_points_resampled(p, turn_threshold_deg),
        cusps=cusps(p, cusp_threshold_deg),
        min_clearance_m=float(clear.min()),
        mean_clearance_m=float(clear.mean()),
        collision_free=bool(clear.min() > radius),
        max_curvature_1pm=max_curvature(resample_arc(p, RESAMPLED_TURN_STEP_M)),
        normalized_curvature_1pm2=normalized_curvature(p),
        aol_rad_per_m=angle_over_length(p),
        reached_goal=reached_goal(p, goal, goal_tolerance),
    )
