"""Path smoothing: the thesis' global Bezier curve, and our free-space corner rounding.

``global_bezier`` is Appendix A's bezierCurve, kept faithful: one Bezier curve whose
control points are all the waypoints (Bernstein basis of degree n-1), sampled at
``num_points`` parameter values. It is smooth but may cut corners through obstacles.

``round_corners`` is epso-safe's smoother: each interior corner of a free polyline is
replaced by a cubic Bezier whose ends lie on the two adjacent segments and whose end
tangents are those segments (so joins are G1). A corner curve that is not free is
shrunk, and where even a small one is not free the sharp corner is kept: the path
falls back to the (already free) polyline only where it has to.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from math import comb

import numpy as np

from epso.params import param

SMOOTHERS = ("none", "global-bezier", "corners")


@dataclass(frozen=True)
class SmootherParams:
    """The smoother's part of a PSO planner's config: which smoother and its knobs."""

    smoothing: str = param("none", choices=SMOOTHERS)
    """'none' (mpso: the waypoint polyline), 'global-bezier' (epso), 'corners' (epso-safe)."""
    bezier_points: int = param(100, 2, 100_000)
    corner_cut_m: float = param(3.0, 0.0, 100.0)
    path_step_m: float = param(1.0, 0.01, 100.0)
    shortcut: bool = param(True)
    """epso-safe: prune waypoints by line of sight (with the margin) before rounding corners."""

FreeCheck = Callable[[np.ndarray], bool]
"""Answers whether a polyline (N, 2) is free for the (inflated) robot."""


def bernstein_basis(n_control: int, t: np.ndarray) -> np.ndarray:
    """Bernstein basis (n_control, len(t)) of degree n_control-1, as in Appendix A."""
    t = np.asarray(t, dtype=float)
    deg = n_control - 1
    i = np.arange(n_control)[:, None]
    coeff = np.array([comb(deg, k) for k in range(n_control)], dtype=float)[:, None]
    return coeff * t[None, :] ** i * (1.0 - t[None, :]) ** (deg - i)


def global_bezier(waypoints: np.ndarray, num_points: int = 100) -> np.ndarray:
    """One Bezier curve over all waypoints (the thesis' EPSO smoothing), sampled at num_points."""
    w = np.asarray(waypoints, dtype=float).reshape(-1, 2)
    if len(w) == 1:
        return np.repeat(w, num_points, axis=0)
    t = np.linspace(0.0, 1.0, num_points)
    return bernstein_basis(len(w), t).T @ w


def cubic_bezier(p0: np.ndarray, p1: np.ndarray, p2: np.ndarray, p3: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Points of the cubic Bezier curve with control points p0..p3 at parameters t (eq. 3.10)."""
    t = np.asarray(t, dtype=float)[:, None]
    u = 1.0 - t
    return u**3 * p0 + 3 * u**2 * t * p1 + 3 * u * t**2 * p2 + t**3 * p3


def shortcut(waypoints: np.ndarray, is_segment_free: Callable[[np.ndarray, np.ndarray], np.ndarray]) -> np.ndarray:
    """Greedy line-of-sight pruning: from each kept point jump to the farthest later point in view.

    ``is_segment_free(a, b)`` answers for segments a[k]→b[k] at once. Consecutive waypoints
    are assumed connectable (the swarm accepted them), so the result is never worse.
    """
    w = np.asarray(waypoints, dtype=float).reshape(-1, 2)
    if len(w) <= 2:
        return w.copy()
    keep = [0]
    i = 0
    while i < len(w) - 1:
        later = w[i + 1 :]
        free = np.asarray(is_segment_free(np.repeat(w[i : i + 1], len(later), axis=0), later))
        ok = np.flatnonzero(free)
        j = i + 1 + (int(ok.max()) if len(ok) else 0)
        keep.append(j)
        i = j
    return w[keep]


def corner_curve(prev: np.ndarray, corner: np.ndarray, nxt: np.ndarray, cut: float, step: float) -> np.ndarray:
    """Cubic Bezier replacing the corner at ``corner`` by a curve from ``cut`` metres before to after it.

    Control points are the degree-raised quadratic (p0, corner, p3): end tangents follow the
    two segments (G1), and the curve stays inside the triangle p0-corner-p3.
    """
    u_in = (corner - prev) / np.linalg.norm(corner - prev)
    u_out = (nxt - corner) / np.linalg.norm(nxt - corner)
    p0 = corner - cut * u_in
    p3 = corner + cut * u_out
    p1 = p0 + (2.0 / 3.0) * (corner - p0)
    p2 = p3 + (2.0 / 3.0) * (corner - p3)
    chord = float(np.linalg.norm(p1 - p0) + np.linalg.norm(p2 - p1) + np.linalg.norm(p3 - p2))
    n = max(int(np.ceil(chord / step)), 2)
    return cubic_bezier(p0, p1, p2, p3, np.linspace(0.0, 1.0, n + 1))


def _line(a: np.ndarray, b: np.ndarray, step: float) -> np.ndarray:
    """Points from a to b (both included) at most ``step`` apart."""
    n = max(int(np.ceil(np.linalg.norm(b - a) / step)), 1)
    return a + np.linspace(0.0, 1.0, n + 1)[:, None] * (b - a)


def round_corners(
    polyline: np.ndarray,
    is_free: FreeCheck,
    max_cut: float = 3.0,
    min_cut: float = 0.1,
    step: float = 1.0,
    turn_threshold_deg: float = 0.5,
) -> np.ndarray:
    """Piecewise cubic (G1) smoothing of a free polyline that stays free; sampled at ≤ ``step``.

    Each corner sharper than ``turn_threshold_deg`` gets the largest cut ≤ max_cut (and ≤ half
    of each adjacent interior segment, the whole of an end segment) whose curve is free;
    the cut halves until it is free or below ``min_cut``, where the sharp corner stays.
    """
    p = _dedupe(np.asarray(polyline, dtype=float).reshape(-1, 2))
    if len(p) < 3:
        return _line(p[0], p[-1], step) if len(p) == 2 else p.copy()
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    share = np.full(len(seg), 0.5)
    share[0] = share[-1] = 1.0
    if len(seg) == 2:
        share[:] = 1.0
    # Interior corners share their segments; an end segment belongs to one corner only.
    curves: list[np.ndarray | None] = []
    for k in range(1, len(p) - 1):
        curves.append(_free_corner(p, k, seg, share, is_free, max_cut, min_cut, step, turn_threshold_deg))
    pieces: list[np.ndarray] = []
    cursor = p[0]
    for k in range(1, len(p) - 1):
        curve = curves[k - 1]
        if curve is None:
            pieces.append(_line(cursor, p[k], step))
            cursor = p[k]
        else:
            pieces.append(_line(cursor, curve[0], step))
            pieces.append(curve)
            cursor = curve[-1]
    pieces.append(_line(cursor, p[-1], step))
    return _dedupe(np.concatenate(pieces))


def _free_corner(
    p: np.ndarray,
    k: int,
    seg: np.ndarray,
    share: np.ndarray,
    is_free: FreeCheck,
    max_cut: float,
    min_cut: float,
    step: float,
    turn_threshold_deg: float,
) -> np.ndarray | None:
    """The free corner curve at vertex k, or None where the sharp corner must stay."""
    v1 = p[k] - p[k - 1]
    v2 = p[k + 1] - p[k]
    cos = float(v1 @ v2 / (np.linalg.norm(v1) * np.linalg.norm(v2)))
    if np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))) <= turn_threshold_deg:
        return None
    # Interior segments are split between their two corners; a tiny overlap guard keeps order.
    cut = min(max_cut, share[k - 1] * seg[k - 1] * 0.999, share[k] * seg[k] * 0.999)
    fine = min(step, 0.25)
    while cut >= min_cut:
        # Check the curve itself (finely) and the polyline that will be tracked (at step).
        tracked = corner_curve(p[k - 1], p[k], p[k + 1], cut, step)
        if is_free(corner_curve(p[k - 1], p[k], p[k + 1], cut, fine)) and is_free(tracked):
            return tracked
        cut *= 0.5
    return None


def _dedupe(p: np.ndarray, eps: float = 1e-9) -> np.ndarray:
    """Drop consecutive duplicate points (they carry no direction)."""
    if len(p) < 2:
        return p
    keep = np.concatenate([[True], np.linalg.norm(np.diff(p, axis=0), axis=1) > eps])
    return p[keep]
