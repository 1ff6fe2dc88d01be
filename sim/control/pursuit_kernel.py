"""The pure-pursuit tracker's per-robot arithmetic, compiled with numba (plain loops over robots).

sim.control.pursuit owns the tracker's values and set-up (PursuitParams, PathSet, Command) and calls
these kernels once per tick. They work on a path set's plain arrays: points (R, N, 2), unit
tangents (R, N, 2), arc length (R, N), total length (R,), last real point (R,), the resampling
step ``ds``, and the tuning as one float vector in the order of PARAM_NAMES (index constants
below). The segment to the next point is computed where it is needed, not stored.

The points lie every ``ds`` of the *original* polyline's arc length, but the packed arc is the
cumulative sum of the chords between them, which falls behind ``i * ds`` at every curve (a
quarter of a metre over a 45 m thesis path). So the segment holding an arc length is looked up in
``arc`` (``segment_at``), never computed as ``s / ds``: that picked a segment too early on curved
paths and extrapolated past its end, off the path.

The arithmetic follows the numpy tracker this replaced, operation by operation (the clamps are
``np.minimum(np.maximum(...))``, so NaN propagates as it did); only cos, sin, atan2 and hypot
come from libm instead of numpy's SVML kernels, an ulp at most. Imports numpy and numba only.
"""

from __future__ import annotations

import math

import numba
import numpy as np

PARAM_NAMES = (
    "cruise_speed", "max_speed", "lookahead_time", "lookahead_min", "lookahead_max", "min_turn_radius",
    "regulated_min_speed", "approach_distance", "min_approach_speed", "goal_tolerance", "rotate_enter_rad",
    "rotate_exit_rad", "rotate_speed", "max_accel", "max_decel", "window_back", "window_ahead",
)
"""The PursuitParams fields in the order of the kernels' parameter vector."""
(CRUISE, MAX_SPEED, LA_TIME, LA_MIN, LA_MAX, R_MIN, V_REG_MIN, D_APPROACH, V_APPROACH_MIN, TOL,
 ROT_ENTER, ROT_EXIT, ROT_SPEED, ACCEL, DECEL, WIN_BACK, WIN_AHEAD) = range(len(PARAM_NAMES))
DEGENERATE = 1e-11
"""A segment whose squared length is at most this counts as a point (no length, no direction)."""


@numba.njit(cache=True)
def segment(points: np.ndarray, r: int, j: int) -> tuple[float, float, float]:
    """Robot r's segment from point j to the next, (dx, dy, squared length floored at 1e-12);
    zero after the last stored point (the padding repeats the end point, so also past ``last``)."""
    dx = dy = 0.0
    if j + 1 < points.shape[1]:
        dx = points[r, j + 1, 0] - points[r, j, 0]
        dy = points[r, j + 1, 1] - points[r, j, 1]
    return dx, dy, np.maximum(dx * dx + dy * dy, 1e-12)


@numba.njit(cache=True)
def segment_at(arc: np.ndarray, r: int, last: int, s: float) -> int:
    """Index of robot r's segment holding arc length s: the last point i in [0, last] with
    arc[r, i] <= s (binary search; 0 before the start or for NaN), so the fraction along it is in
    [0, 1] for s on the path. A zero-length segment is skipped (its successor starts at the same s)."""
    lo, hi = 0, last
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if arc[r, mid] <= s:
            lo = mid
        else:
            hi = mid - 1
    return lo


@numba.njit(cache=True)
def window(prm: np.ndarray, ds: float) -> tuple[int, int]:
    """The nearest-point search window in points: (how many behind the progress, width)."""
    back = math.ceil(prm[WIN_BACK] / ds)
    return back, back + math.ceil(prm[WIN_AHEAD] / ds) + 1


@numba.njit(cache=True)
def nearest(points: np.ndarray, arc: np.ndarray, last: int, r: int, px: float, py: float,
            progress: float, back: int, width: int) -> tuple[float, float]:
    """Nearest point to (px, py) on robot r's segments starting in the window around ``progress``:
    (its arc length, its distance). The first of equal distances wins (and a NaN, as argmin)."""
    i0 = segment_at(arc, r, last, progress)
    best_err, best_t, best_j = np.inf, 0.0, 0
    for w in range(width):
        j = min(max(i0 + w - back, 0), last)
        dx, dy, seg2 = segment(points, r, j)
        ax = px - points[r, j, 0]
        ay = py - points[r, j, 1]
        t = np.minimum(np.maximum((ax * dx + ay * dy) / seg2, 0.0), 1.0)
        err = math.hypot(ax - t * dx, ay - t * dy)
        if w == 0 or err < best_err or (math.isnan(err) and not math.isnan(best_err)):
            best_err, best_t, best_j = err, t, j
    seg2 = segment(points, r, best_j)[2]
    seg_len = math.sqrt(seg2) if seg2 > DEGENERATE else 0.0
    return arc[r, best_j] + best_t * seg_len, best_err


@numba.njit(cache=True)
def advance(points: np.ndarray, arc: np.ndarray, length: np.ndarray, last: np.ndarray, r: int, px: float,
            py: float, progress: float, max_advance: float, back: int, width: int) -> tuple[float, float]:
    """Robot r's new progress and cross-track distance: the nearest window point's arc length,
    never behind ``progress``, at most ``max_advance`` ahead of it and not past the path end."""
    s_near, cross = nearest(points, arc, last[r], r, px, py, progress, back, width)
    new = np.minimum(np.maximum(s_near, progress), progress + max_advance)
    return np.minimum(new, length[r]), cross


@numba.njit(cache=True)
def point_on_path(points: np.ndarray, tangents: np.ndarray, arc: np.ndarray, length: np.ndarray,
                  last: np.ndarray, r: int, s: float) -> tuple[float, float, float, float]:
    """Point (x, y) and unit tangent (tx, ty) at arc length s along robot r's path (clamped to it);
    on a degenerate segment the point itself."""
    s = np.minimum(np.maximum(s, 0.0), length[r])
    i = segment_at(arc, r, last[r], s)
    dx, dy, seg2 = segment(points, r, i)
    div = math.sqrt(seg2) if seg2 > DEGENERATE else np.inf
    frac = (s - arc[r, i]) / div
    return points[r, i, 0] + frac * dx, points[r, i, 1] + frac * dy, tangents[r, i, 0], tangents[r, i, 1]


@numba.njit(cache=True)
def flags(prm: np.ndarray, was_rotating: bool, was_arrived: bool, abs_alpha: float, d_end: float,
          remaining: float, ds: float) -> tuple[bool, bool]:
    """(rotating in place, arrived): arrival latches, near the end in space and along the path (a
    closed loop starts at its own end point); rotation has hysteresis between enter and exit angles."""
    tol = prm[TOL]
    arrived = was_arrived or (d_end < tol and remaining < prm[LA_MAX] + tol) or (remaining < ds and d_end < 2.0 * tol)
    if was_rotating:
        rotating = abs_alpha > prm[ROT_EXIT]
    else:
        rotating = abs_alpha > prm[ROT_ENTER] and d_end >= 2.0 * tol
    return rotating and not arrived, arrived


@numba.njit(cache=True)
def forward_speed(prm: np.ndarray, kappa: float, remaining: float, d_end: float, v_last: float, dt: float,
                  moving: bool, arrived: bool) -> float:
    """Curvature-regulated speed cruise * min(1, r / r_min) (at least the regulated minimum), the
    approach slow-down (at least its minimum), zero unless moving, then the accel/decel limits."""
    cruise = prm[CRUISE]
    v = np.maximum(cruise / np.maximum(abs(kappa) * prm[R_MIN], 1.0), prm[V_REG_MIN])
    v = np.minimum(v, np.maximum(np.maximum(remaining, d_end) * (cruise / prm[D_APPROACH]), prm[V_APPROACH_MIN]))
    v = v * (1.0 if moving else 0.0)
    v = np.maximum(np.minimum(np.maximum(v, v_last - prm[DECEL] * dt), v_last + prm[ACCEL] * dt), 0.0)
    return v * (0.0 if arrived else 1.0)


@numba.njit(cache=True)
def steer(prm: np.ndarray, px: float, py: float, yaw: float, tx: float, ty: float) -> tuple[float, float]:
    """Angle of the look-ahead point (tx, ty) off the heading and the pursuit curvature
    2 sin(alpha) / L_d (its denominator floored at (lookahead_min / 2)^2)."""
    c, s = math.cos(yaw), math.sin(yaw)
    ax, ay = tx - px, ty - py
    xr = ax * c + ay * s  # the look-ahead point in the robot frame
    yr = ay * c - ax * s
    return math.atan2(yr, xr), 2.0 * yr / np.maximum(xr * xr + yr * yr, (0.5 * prm[LA_MIN]) ** 2)


@numba.njit(cache=True)
def tick(points: np.ndarray, tangents: np.ndarray, arc: np.ndarray, length: np.ndarray, last: np.ndarray,
         ds: float, prm: np.ndarray, dt: float, pose: np.ndarray, speed: np.ndarray, offset: np.ndarray,
         progress: np.ndarray, rotating: np.ndarray, arrived: np.ndarray, v_cmd: np.ndarray,
         out: np.ndarray, target: np.ndarray, out_flags: np.ndarray) -> None:
    """One control tick for every robot. Writes out (6, R) = v, omega, cross-track, alpha, remaining,
    progress; target (R, 2) = the look-ahead point shifted ``offset`` to the left of the path; and
    out_flags (2, R) = rotating, arrived."""
    back, width = window(prm, ds)
    max_adv = 2.0 * prm[MAX_SPEED] * dt + ds
    for r in range(pose.shape[0]):
        px, py = pose[r, 0], pose[r, 1]
        s, cross = advance(points, arc, length, last, r, px, py, progress[r], max_adv, back, width)
        lookahead = np.minimum(np.maximum(prm[LA_TIME] * abs(speed[r]), prm[LA_MIN]), prm[LA_MAX])
        tx, ty, ux, uy = point_on_path(points, tangents, arc, length, last, r, s + lookahead)
        tx, ty = tx - offset[r] * uy, ty + offset[r] * ux
        alpha, kappa = steer(prm, px, py, pose[r, 2], tx, ty)
        d_end = math.hypot(points[r, last[r], 0] - px, points[r, last[r], 1] - py)
        remaining = length[r] - s
        abs_a = abs(alpha)
        rot, arr = flags(prm, rotating[r], arrived[r], abs_a, d_end, remaining, ds)
        moving = not (rot or arr)
        v = forward_speed(prm, kappa, remaining, d_end, v_cmd[r], dt, moving, arr)
        omega = (v * kappa) * (1.0 if moving else 0.0)
        if rot:
            omega = omega + np.sign(alpha) * np.minimum(prm[ROT_SPEED], np.maximum(0.3, 2.0 * abs_a))
        out[0, r], out[1, r], out[2, r], out[3, r], out[4, r], out[5, r] = v, omega, cross, alpha, remaining, s
        target[r, 0], target[r, 1] = tx, ty
        out_flags[0, r], out_flags[1, r] = rot, arr


@numba.njit(cache=True)
def track_all(points: np.ndarray, arc: np.ndarray, length: np.ndarray, last: np.ndarray, ds: float,
              prm: np.ndarray, pos: np.ndarray, progress: np.ndarray, max_advance: float, out: np.ndarray) -> None:
    """``advance`` for every robot: out (2, R) = new progress, cross-track distance."""
    back, width = window(prm, ds)
    for r in range(pos.shape[0]):
        out[0, r], out[1, r] = advance(points, arc, length, last, r, pos[r, 0], pos[r, 1], progress[r],
                                       max_advance, back, width)


@numba.njit(cache=True)
def points_at(points: np.ndarray, tangents: np.ndarray, arc: np.ndarray, length: np.ndarray, last: np.ndarray,
              s: np.ndarray, out: np.ndarray, tangent: np.ndarray) -> None:
    """``point_on_path`` for every robot: out (R, 2) points, tangent (R, 2) unit tangents."""
    for r in range(s.shape[0]):
        out[r, 0], out[r, 1], tangent[r, 0], tangent[r, 1] = point_on_path(points, tangents, arc, length, last,
                                                                           r, s[r])


@numba.njit(cache=True)
def rewind(points: np.ndarray, arc: np.ndarray, last: np.ndarray, pose: np.ndarray, mask: np.ndarray,
           progress: np.ndarray) -> None:
    """For each ``mask`` robot r, progress[r] (in place) becomes the arc length of its path point
    nearest its pose among those not beyond progress[r] (the first of equal distances)."""
    for r in range(pose.shape[0]):
        if not mask[r]:
            continue
        best, s = np.inf, 0.0
        for j in range(last[r] + 1):
            dx, dy = points[r, j, 0] - pose[r, 0], points[r, j, 1] - pose[r, 1]
            d2 = np.inf if arc[r, j] > progress[r] else dx * dx + dy * dy
            if j == 0 or d2 < best or (math.isnan(d2) and not math.isnan(best)):
                best, s = d2, arc[r, j]
        progress[r] = s
