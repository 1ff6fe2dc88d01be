"""Pure-pursuit path tracking for differential-drive robots, vectorised over robots.

Pure functions over numpy arrays (no MuJoCo): the trial loop feeds poses read from MuJoCo
(or from the kinematic twin) and gets wheel speeds back. Features follow Nav2's Regulated
Pure Pursuit: look-ahead scaled with speed and clamped, curvature κ = 2·sin(α)/L_d,
curvature-regulated speed, approach slow-down with a minimum speed, rotate-to-heading in
place when the path lies behind, a latched stop inside the goal tolerance, and wheel speeds
from the inverted thesis eq. 3.9 with saturation that keeps the curvature.

Paths are resampled at a uniform arc-length step and packed into one padded (R, N, 2)
array, so progress along a path is an index and the nearest-point search looks only at a
short window ahead of the last progress: a path that loops back near itself cannot make
the tracker jump to its later part.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PursuitParams:
    """Tuning of the tracker (SI units). Defaults suit the 1 m/s warehouse AMR."""

    cruise_speed: float = 1.0
    max_speed: float = 1.5
    lookahead_time: float = 1.2
    """Look-ahead distance = lookahead_time x current speed, clamped to [min, max]."""
    lookahead_min: float = 0.6
    lookahead_max: float = 2.0
    min_turn_radius: float = 1.5
    """Below this radius of the pursuit arc the speed is scaled down by radius / min_turn_radius."""
    regulated_min_speed: float = 0.25
    approach_distance: float = 1.5
    """Within this distance of the path end the speed ramps down linearly ..."""
    min_approach_speed: float = 0.1
    """... but not below this speed, so the robot does arrive."""
    goal_tolerance: float = 0.2
    """Distance to the path end at which the robot stops for good (latched)."""
    rotate_enter_rad: float = 0.785
    """Rotate in place when the look-ahead point is further than this off the heading ..."""
    rotate_exit_rad: float = 0.15
    """... until it is within this angle again (hysteresis, no chattering)."""
    rotate_speed: float = 1.2
    """Yaw rate (rad/s) of the in-place rotation, reduced near the target angle."""
    max_accel: float = 1.0
    max_decel: float = 2.0
    window_back: float = 0.5
    """The nearest-point search looks this far behind the last progress ..."""
    window_ahead: float = 3.0
    """... and this far ahead of it (arc length, metres)."""


@dataclass(frozen=True)
class PathSet:
    """Paths of R robots resampled at step ``ds``, padded with their last point to a common length."""

    points: np.ndarray  # (R, N, 2)
    tangents: np.ndarray  # (R, N, 2) unit direction of travel at each point
    arc: np.ndarray  # (R, N) arc length at each point (constant over the padding)
    length: np.ndarray  # (R,) total length
    last: np.ndarray  # (R,) index of the last real point
    ds: float

    @property
    def n_robots(self) -> int:
        return int(self.points.shape[0])

    @property
    def end(self) -> np.ndarray:
        """(R, 2) path end points."""
        return self.points[np.arange(self.n_robots), self.last]


@dataclass(frozen=True)
class ControllerState:
    """What the tracker remembers between ticks, per robot."""

    progress: np.ndarray  # (R,) arc length reached along the path
    rotating: np.ndarray  # (R,) bool: rotating in place
    arrived: np.ndarray  # (R,) bool: stopped at the path end (latched)
    v_cmd: np.ndarray  # (R,) last commanded forward speed


@dataclass(frozen=True)
class Command:
    """One tick's output per robot: body twist and diagnostics."""

    v: np.ndarray  # (R,) forward speed m/s
    omega: np.ndarray  # (R,) yaw rate rad/s
    cross_track: np.ndarray  # (R,) distance to the nearest path point in the window, m
    target: np.ndarray  # (R, 2) look-ahead point
    alpha: np.ndarray  # (R,) angle of the look-ahead point off the heading, rad
    remaining: np.ndarray  # (R,) arc length left to the path end


def resample_uniform(path: np.ndarray, ds: float) -> np.ndarray:
    """Points every ``ds`` metres of arc length along a polyline, plus its end point."""
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    keep = np.concatenate([[True], seg > 1e-12])
    p = p[keep]
    if len(p) < 2:
        return p[:1].copy()
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    total = s[-1]
    s_new = np.arange(0.0, total, ds)
    if total - s_new[-1] > 1e-9:
        s_new = np.append(s_new, total)
    return np.column_stack([np.interp(s_new, s, p[:, 0]), np.interp(s_new, s, p[:, 1])])


def pack_paths(paths: Sequence[np.ndarray], ds: float = 0.05) -> PathSet:
    """Resample each (N_i, 2) path at ``ds`` and pack them; a one-point path is a zero-length path."""
    res = [resample_uniform(p, ds) for p in paths]
    n_max = max(max(len(r) for r in res), 2)
    R = len(res)
    pts = np.empty((R, n_max, 2))
    arc = np.empty((R, n_max))
    tan = np.zeros((R, n_max, 2))
    last = np.empty(R, dtype=int)
    for i, r in enumerate(res):
        n = len(r)
        pts[i, :n] = r
        pts[i, n:] = r[-1]
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(r, axis=0), axis=1))])
        arc[i, :n] = s
        arc[i, n:] = s[-1]
        last[i] = n - 1
        if n >= 2:
            d = np.diff(r, axis=0)
            d /= np.linalg.norm(d, axis=1, keepdims=True)
            tan[i, : n - 1] = d
            tan[i, n - 1 :] = d[-1]
        else:
            tan[i, :, 0] = 1.0
    return PathSet(pts, tan, arc, arc[np.arange(R), last].copy(), last, float(ds))


def initial_state(paths: PathSet) -> ControllerState:
    """Start of a trial: no progress, not rotating, not arrived, standing still."""
    R = paths.n_robots
    return ControllerState(np.zeros(R), np.zeros(R, bool), np.zeros(R, bool), np.zeros(R))


def track_progress(
    paths: PathSet, pos: np.ndarray, progress: np.ndarray, params: PursuitParams, max_advance: float
) -> tuple[np.ndarray, np.ndarray]:
    """New progress (R,) and cross-track distance (R,): nearest path point in a window around
    the last progress; progress never goes back and advances at most ``max_advance`` per call."""
    R = paths.n_robots
    ds = paths.ds
    back = int(np.ceil(params.window_back / ds))
    width = back + int(np.ceil(params.window_ahead / ds)) + 1
    start = np.floor(progress / ds).astype(int) - back
    idx = np.clip(start[:, None] + np.arange(width)[None, :], 0, paths.last[:, None])
    nxt = np.minimum(idx + 1, paths.last[:, None])
    rows = np.arange(R)[:, None]
    a = paths.points[rows, idx]
    ab = paths.points[rows, nxt] - a
    ap = pos[:, None, :] - a
    ab2 = np.einsum("rwk,rwk->rw", ab, ab)
    t = np.clip(np.einsum("rwk,rwk->rw", ap, ab) / np.maximum(ab2, 1e-12), 0.0, 1.0)
    diff = ap - t[..., None] * ab
    d2 = np.einsum("rwk,rwk->rw", diff, diff)
    k = np.argmin(d2, axis=1)
    r1 = np.arange(R)
    s_near = paths.arc[r1, idx[r1, k]] + t[r1, k] * np.sqrt(ab2[r1, k])
    new = np.clip(s_near, progress, progress + max_advance)
    return np.minimum(new, paths.length), np.sqrt(d2[r1, k])


def point_at(paths: PathSet, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Point (R, 2) and unit tangent (R, 2) at arc length s (R,) along each path."""
    R = paths.n_robots
    s = np.clip(s, 0.0, paths.length)
    f = s / paths.ds
    i0 = np.minimum(np.floor(f).astype(int), paths.last)
    i1 = np.minimum(i0 + 1, paths.last)
    r = np.arange(R)
    seg = paths.arc[r, i1] - paths.arc[r, i0]
    t = np.where(seg > 1e-12, (s - paths.arc[r, i0]) / np.maximum(seg, 1e-12), 0.0)
    p = paths.points[r, i0] + t[:, None] * (paths.points[r, i1] - paths.points[r, i0])
    return p, paths.tangents[r, i0]


def pursuit_step(
    params: PursuitParams,
    paths: PathSet,
    state: ControllerState,
    pose: np.ndarray,
    speed: np.ndarray,
    dt: float,
    lateral_offset: np.ndarray | None = None,
) -> tuple[Command, ControllerState]:
    """One control tick for all robots: pose (R, 3) = x, y, yaw; speed (R,) measured forward
    speed. ``lateral_offset`` (R,) shifts the look-ahead point to the left of the path
    (negative: right), which is how avoidance steps aside without editing the path."""
    pos = pose[:, :2]
    yaw = pose[:, 2]
    max_adv = 2.0 * params.max_speed * dt + paths.ds
    progress, cross = track_progress(paths, pos, state.progress, params, max_adv)

    lookahead = np.clip(params.lookahead_time * np.abs(speed), params.lookahead_min, params.lookahead_max)
    target, tangent = point_at(paths, progress + lookahead)
    if lateral_offset is not None:
        target = target + lateral_offset[:, None] * np.column_stack([-tangent[:, 1], tangent[:, 0]])
    c, s = np.cos(yaw), np.sin(yaw)
    dx, dy = target[:, 0] - pos[:, 0], target[:, 1] - pos[:, 1]
    xr = c * dx + s * dy
    yr = -s * dx + c * dy
    alpha = np.arctan2(yr, xr)
    dist2 = np.maximum(xr * xr + yr * yr, (0.5 * params.lookahead_min) ** 2)
    kappa = 2.0 * yr / dist2  # = 2 sin(alpha) / L_d

    end = paths.end
    d_end = np.hypot(end[:, 0] - pos[:, 0], end[:, 1] - pos[:, 1])
    remaining = paths.length - progress
    arrived = state.arrived | (d_end < params.goal_tolerance) | (
        (remaining < paths.ds) & (d_end < 2.0 * params.goal_tolerance)
    )

    abs_a = np.abs(alpha)
    near_end = d_end < 2.0 * params.goal_tolerance
    enter = (abs_a > params.rotate_enter_rad) & ~near_end
    rotating = np.where(state.rotating, abs_a > params.rotate_exit_rad, enter) & ~arrived

    radius = 1.0 / np.maximum(np.abs(kappa), 1e-9)
    v = params.cruise_speed * np.minimum(1.0, radius / params.min_turn_radius)
    v = np.maximum(v, params.regulated_min_speed)
    ramp = np.maximum(remaining, d_end)
    v_app = np.maximum(params.cruise_speed * ramp / params.approach_distance, params.min_approach_speed)
    v = np.minimum(v, v_app)
    v = np.where(rotating | arrived, 0.0, v)
    v = np.clip(v, state.v_cmd - params.max_decel * dt, state.v_cmd + params.max_accel * dt)
    v = np.where(arrived, 0.0, np.maximum(v, 0.0))

    w_rot = np.sign(alpha) * np.minimum(params.rotate_speed, np.maximum(0.3, 2.0 * abs_a))
    omega = np.where(rotating, w_rot, v * kappa)
    omega = np.where(arrived, 0.0, omega)

    cmd = Command(v, omega, cross, target, alpha, remaining)
    return cmd, ControllerState(progress, rotating, arrived, v)


def wheel_speeds(
    v: np.ndarray, omega: np.ndarray, wheel_radius: float, track: float, max_wheel_speed: float
) -> np.ndarray:
    """Wheel angular velocities (R, 2) = (left, right) in rad/s from the inverted eq. 3.9:
    ω_r,l = (v ± ω·D/2)/r. Both wheels are scaled by the same factor when one saturates,
    so the commanded curvature ω/v is kept."""
    half = 0.5 * track
    right = (v + omega * half) / wheel_radius
    left = (v - omega * half) / wheel_radius
    peak = np.maximum(np.abs(left), np.abs(right))
    scale = np.where(peak > max_wheel_speed, max_wheel_speed / np.maximum(peak, 1e-12), 1.0)
    return np.column_stack([left * scale, right * scale])


def body_twist(wheels: np.ndarray, wheel_radius: float, track: float) -> tuple[np.ndarray, np.ndarray]:
    """Forward speed and yaw rate (R,) from wheel speeds (R, 2) = (left, right): thesis eq. 3.9."""
    left, right = wheels[:, 0], wheels[:, 1]
    return 0.5 * wheel_radius * (right + left), wheel_radius * (right - left) / track

