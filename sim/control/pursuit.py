"""Pure-pursuit path tracking for differential-drive robots: one compiled call per tick for all robots.

No MuJoCo here: the trial loop feeds poses read from MuJoCo (or from the kinematic twin) and
gets a body twist back. This module holds the values and the set-up; the per-robot arithmetic
is sim.control.pursuit_kernel (numba, plain loops over robots). Features follow Nav2's Regulated Pure
Pursuit: look-ahead scaled with speed and clamped, curvature κ = 2·sin(α)/L_d,
curvature-regulated speed, approach slow-down with a minimum speed, rotate-to-heading in
place when the path lies behind, and a latched stop inside the goal tolerance. The wheel
speeds for a twist (the inverted thesis eq. 3.9) come from sim.scene.diffdrive.

Paths are resampled at a uniform arc-length step and packed into one padded (R, N, 2)
array with the arc length at each point (the cumulative chord length: at most i·ds, short of it
after every curve, so the segment at a progress is looked up in it, never computed as s / ds);
the nearest-point search looks only at a short window of points around the last progress: a
path that loops back near itself cannot make the tracker jump to its later part.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

import sim.control.pursuit_kernel as kernel
from epso.geometry import arc_lengths, resample_arc
from epso.params import param


@dataclass(frozen=True)
class PursuitParams:
    """Tuning of the tracker (SI units). Defaults suit the 1 m/s warehouse AMR."""

    cruise_speed: float = param(1.0, 0.05, 10.0)
    max_speed: float = param(1.5, 0.05, 10.0)
    lookahead_time: float = param(1.2, 0.0, 10.0)
    """Look-ahead distance = lookahead_time x current speed, clamped to [min, max]."""
    lookahead_min: float = param(0.6, 0.05, 50.0)
    lookahead_max: float = param(2.0, 0.05, 50.0)
    min_turn_radius: float = param(1.5, 0.0, 50.0)
    """Below this radius of the pursuit arc the speed is scaled down by radius / min_turn_radius."""
    regulated_min_speed: float = param(0.25, 0.0, 10.0)
    approach_distance: float = param(1.5, 0.0, 50.0)
    """Within this distance of the path end the speed ramps down linearly ..."""
    min_approach_speed: float = param(0.1, 0.0, 10.0)
    """... but not below this speed, so the robot does arrive."""
    goal_tolerance: float = param(0.2, 0.0, 10.0)
    """Distance to the path end at which the robot stops for good (latched)."""
    rotate_enter_rad: float = param(0.785, 0.0, 3.1416)
    """Rotate in place when the look-ahead point is further than this off the heading ..."""
    rotate_exit_rad: float = param(0.15, 0.0, 3.1416)
    """... until it is within this angle again (hysteresis, no chattering)."""
    rotate_speed: float = param(1.2, 0.0, 20.0)
    """Yaw rate (rad/s) of the in-place rotation, reduced near the target angle."""
    max_accel: float = param(1.0, 0.01, 100.0)
    max_decel: float = param(2.0, 0.01, 100.0)
    window_back: float = param(0.3, 0.0, 50.0)
    """The nearest-point search looks this far behind the last progress ..."""
    window_ahead: float = param(1.5, 0.0, 50.0)
    """... and this far ahead of it (arc length, metres)."""

    @cached_property
    def vector(self) -> np.ndarray:
        """The fields as the compiled kernels' parameter vector (sim.control.pursuit_kernel.PARAM_NAMES order),
        built once per instance (a frozen dataclass: the values cannot change under it)."""
        return np.array([float(getattr(self, name)) for name in kernel.PARAM_NAMES])


@dataclass(frozen=True, eq=False)
class PathSet:
    """Paths of R robots resampled at step ``ds``, padded with their last point to a common length N."""

    points: np.ndarray  # (R, N, 2)
    tangents: np.ndarray  # (R, N, 2) unit direction of travel at each point
    arc: np.ndarray  # (R, N) cumulative chord length at each point (<= i * ds; constant over the padding)
    length: np.ndarray  # (R,) total length
    last: np.ndarray  # (R,) index of the last real point
    ds: float

    @property
    def n_robots(self) -> int:
        return int(self.points.shape[0])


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
    """Points every ``ds`` metres of arc length along a polyline, plus its end point, after
    dropping repeated points (epso.geometry.resample_arc)."""
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    return resample_arc(p[np.concatenate([[True], seg > 1e-12])], ds)


def unit_directions(r: np.ndarray) -> np.ndarray:
    """Unit direction of each segment of an (n >= 2, 2) polyline. A zero-length segment (a path that
    doubles back between two samples lands twice on one point) takes its predecessor's direction
    (the first non-zero one at the start; +x when all are zero) instead of 0/0 = NaN."""
    d = np.diff(r, axis=0)
    norm = np.linalg.norm(d, axis=1)
    ok = norm > 0
    if ok.all():
        return d / norm[:, None]
    if not ok.any():
        return np.tile([1.0, 0.0], (len(d), 1))
    d[ok] /= norm[ok, None]
    src = np.maximum.accumulate(np.where(ok, np.arange(len(d)), -1))
    src[src < 0] = int(np.flatnonzero(ok)[0])
    return d[src]


def pack_paths(paths: Sequence[np.ndarray], ds: float = 0.1) -> PathSet:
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
        s = arc_lengths(r)
        arc[i, :n] = s
        arc[i, n:] = s[-1]
        last[i] = n - 1
        if n >= 2:
            d = unit_directions(r)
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
    out = np.empty((2, paths.n_robots))
    kernel.track_all(paths.points, paths.arc, paths.length, paths.last, paths.ds, params.vector,
                     np.ascontiguousarray(pos, dtype=float), np.asarray(progress, dtype=float), float(max_advance), out)
    return out[0], out[1]


def reacquire(paths: PathSet, state: ControllerState, pose: np.ndarray, mask: np.ndarray) -> ControllerState:
    """Progress of the ``mask`` robots moved back to the nearest path point not beyond it: for a
    robot that avoidance drove back along its path (the windowed search never goes back)."""
    progress = state.progress.copy()
    kernel.rewind(paths.points, paths.arc, paths.last, pose, np.asarray(mask, dtype=np.bool_), progress)
    return ControllerState(progress, state.rotating, state.arrived, state.v_cmd)


def point_at(paths: PathSet, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Point (R, 2) and unit tangent (R, 2) at arc length s (R,) along each path."""
    pts, tan = np.empty((paths.n_robots, 2)), np.empty((paths.n_robots, 2))
    kernel.points_at(paths.points, paths.tangents, paths.arc, paths.length, paths.last, np.asarray(s, dtype=float),
                     pts, tan)
    return pts, tan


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
    (negative: right), which is how avoidance steps aside without editing the path.
    One compiled call (sim.control.pursuit_kernel.tick) writes every output into fresh arrays."""
    R = paths.n_robots
    out, target, flags = np.empty((6, R)), np.empty((R, 2)), np.empty((2, R), dtype=np.bool_)
    offset = np.zeros(R) if lateral_offset is None else lateral_offset
    kernel.tick(paths.points, paths.tangents, paths.arc, paths.length, paths.last, paths.ds, params.vector,
                float(dt), pose, speed, offset, state.progress, state.rotating, state.arrived, state.v_cmd,
                out, target, flags)
    v = out[0]
    return Command(v, out[1], out[2], target, out[3], out[4]), ControllerState(out[5], flags[0], flags[1], v)
