"""Pure-pursuit path tracking for differential-drive robots, vectorised over robots.

Pure functions over numpy arrays (no MuJoCo): the trial loop feeds poses read from MuJoCo
(or from the kinematic twin) and gets wheel speeds back. Features follow Nav2's Regulated
Pure Pursuit: look-ahead scaled with speed and clamped, curvature κ = 2·sin(α)/L_d,
curvature-regulated speed, approach slow-down with a minimum speed, rotate-to-heading in
place when the path lies behind, and a latched stop inside the goal tolerance. The wheel
speeds for a twist (the inverted thesis eq. 3.9) come from sim.diffdrive.

Paths are resampled at a uniform arc-length step and packed into one padded (R, N, 2)
array, so progress along a path is an index and the nearest-point search looks only at a
short window ahead of the last progress: a path that loops back near itself cannot make
the tracker jump to its later part.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from epso.geometry import resample_arc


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
    window_back: float = 0.3
    """The nearest-point search looks this far behind the last progress ..."""
    window_ahead: float = 1.5
    """... and this far ahead of it (arc length, metres)."""


@dataclass(frozen=True, eq=False)
class PathSet:
    """Paths of R robots resampled at step ``ds``, padded with their last point to a common length.

    ``table`` (R, N, 8) holds, per point i: x, y, the segment to point i+1 (dx, dy, squared
    length, floored at 1e-12), the arc length at i and the unit tangent (tx, ty), so one
    gather fetches everything the tracker needs for a window of points.
    """

    points: np.ndarray  # (R, N, 2)
    tangents: np.ndarray  # (R, N, 2) unit direction of travel at each point
    arc: np.ndarray  # (R, N) arc length at each point (constant over the padding)
    length: np.ndarray  # (R,) total length
    last: np.ndarray  # (R,) index of the last real point
    ds: float
    table: np.ndarray  # (R, N, 8)
    end: np.ndarray  # (R, 2) path end points
    columns: np.ndarray  # (8, R*N): the table's fields, each contiguous, for fast gathers
    row_base: np.ndarray  # (R,) offset of robot r's first point in a column
    z: np.ndarray  # (R*N,) complex points x + iy (fewer numpy calls per tick than x and y apart)
    dz: np.ndarray  # (R*N,) complex segment to the next point
    tz: np.ndarray  # (R*N,) complex unit tangent
    end_z: np.ndarray  # (R,) complex path end points
    rows: np.ndarray  # arange(R)
    row_end: np.ndarray  # (R,) flat index of robot r's last real point (row_base + last)
    row_base_col: np.ndarray  # (R, 1) row_base as a column, for clamping (R, W) windows
    row_end_col: np.ndarray  # (R, 1) row_end as a column
    seg2: np.ndarray  # (R*N,) squared segment length to the next point (the table's column 4)
    arc_flat: np.ndarray  # (R*N,) arc length at each point (column 5)
    seg_len: np.ndarray  # (R*N,) segment length, 0 where the segment is degenerate (seg2 <= 1e-11)
    seg_div: np.ndarray  # (R*N,) segment length, inf where degenerate (x / inf == x * 0 for finite x)
    windows: dict = field(default_factory=dict, repr=False)
    """Search-window offsets per (window_back, window_ahead), filled by the tracker."""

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
    seg = np.zeros((R, n_max, 2))
    seg[:, :-1] = pts[:, 1:] - pts[:, :-1]
    table = np.concatenate(
        [pts, seg, np.maximum((seg**2).sum(axis=2), 1e-12)[..., None], arc[..., None], tan], axis=2
    )
    ends = pts[np.arange(R), last].copy()
    columns = np.ascontiguousarray(table.reshape(-1, 8).T)
    z = columns[0] + 1j * columns[1]
    dz = columns[2] + 1j * columns[3]
    tz = columns[6] + 1j * columns[7]
    seg2 = columns[4]
    seg_ok = (seg2 > 1e-11).astype(float)
    base = np.arange(R) * n_max
    return PathSet(pts, tan, arc, arc[np.arange(R), last].copy(), last, float(ds), table, ends, columns,
                   base, z, dz, tz, ends[:, 0] + 1j * ends[:, 1], np.arange(R), base + last, base[:, None],
                   (base + last)[:, None], seg2, columns[5],
                   np.sqrt(seg2) * seg_ok, np.where(seg_ok > 0, np.sqrt(seg2), np.inf))


def initial_state(paths: PathSet) -> ControllerState:
    """Start of a trial: no progress, not rotating, not arrived, standing still."""
    R = paths.n_robots
    return ControllerState(np.zeros(R), np.zeros(R, bool), np.zeros(R, bool), np.zeros(R))


def track_progress(
    paths: PathSet, pos: np.ndarray, progress: np.ndarray, params: PursuitParams, max_advance: float
) -> tuple[np.ndarray, np.ndarray]:
    """New progress (R,) and cross-track distance (R,): nearest path point in a window around
    the last progress; progress never goes back and advances at most ``max_advance`` per call."""
    return _track(paths, pos[:, 0] + 1j * pos[:, 1], progress, params, max_advance)


def _window(paths: PathSet, params: PursuitParams) -> tuple[np.ndarray, np.ndarray]:
    """Offsets (W,) of the search window in points and each robot's row start in a flattened
    (R, W) window, cached on the path set per window size."""
    key = (params.window_back, params.window_ahead)
    cache = paths.windows.get(key)
    if cache is None:
        ds = paths.ds
        back = math.ceil(params.window_back / ds)
        width = back + math.ceil(params.window_ahead / ds) + 1
        cache = paths.windows[key] = (np.arange(width) - back, paths.rows * width)
    return cache


def _track(
    paths: PathSet, pz: np.ndarray, progress: np.ndarray, params: PursuitParams, max_advance: float
) -> tuple[np.ndarray, np.ndarray]:
    """track_progress with the positions as complex numbers (R,)."""
    offsets, window_rows = _window(paths, params)
    # flat point indices (R, W) of the window, clamped to each robot's own points
    start = (progress * (1.0 / paths.ds)).astype(int) + paths.row_base
    idx = np.minimum(np.maximum(start[:, None] + offsets, paths.row_base_col), paths.row_end_col)
    ab = paths.dz.take(idx)
    ap = pz[:, None] - paths.z.take(idx)
    t = np.minimum(np.maximum((ap * ab.conj()).real / paths.seg2.take(idx), 0.0), 1.0)
    err = np.abs(ap - t * ab)
    k = err.argmin(axis=1) + window_rows  # the nearest window point, as a flat index into (R, W)
    best = idx.take(k)
    s_near = paths.arc_flat.take(best) + t.take(k) * paths.seg_len.take(best)
    new = np.minimum(np.maximum(s_near, progress), progress + max_advance)
    return np.minimum(new, paths.length), err.take(k)


def reacquire(paths: PathSet, state: ControllerState, pose: np.ndarray, mask: np.ndarray) -> ControllerState:
    """Progress of the ``mask`` robots moved back to the nearest path point not beyond it: for a
    robot that avoidance drove back along its path (the windowed search never goes back)."""
    progress = state.progress.copy()
    for r in np.flatnonzero(mask):
        n = int(paths.last[r]) + 1
        pts, arc = paths.points[r, :n], paths.arc[r, :n]
        d2 = ((pts - pose[r, :2]) ** 2).sum(axis=1)
        d2[arc > progress[r]] = np.inf
        progress[r] = float(arc[int(np.argmin(d2))])
    return ControllerState(progress, state.rotating, state.arrived, state.v_cmd)


def point_at(paths: PathSet, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Point (R, 2) and unit tangent (R, 2) at arc length s (R,) along each path."""
    z, tz = _point_at(paths, s)
    return np.column_stack([z.real, z.imag]), np.column_stack([tz.real, tz.imag])


def _point_at(paths: PathSet, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """point_at as complex numbers (R,)."""
    s = np.minimum(np.maximum(s, 0.0), paths.length)
    i = np.minimum((s * (1.0 / paths.ds)).astype(int) + paths.row_base, paths.row_end)
    frac = (s - paths.arc_flat.take(i)) / paths.seg_div.take(i)  # 0 on a degenerate segment
    return paths.z.take(i) + frac * paths.dz.take(i), paths.tz.take(i)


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
    p = params
    pz = pose[:, 0] + 1j * pose[:, 1]
    heading = np.exp(1j * pose[:, 2])
    max_adv = 2.0 * p.max_speed * dt + paths.ds
    progress, cross = _track(paths, pz, state.progress, p, max_adv)

    lookahead = np.minimum(np.maximum(p.lookahead_time * np.abs(speed), p.lookahead_min), p.lookahead_max)
    target, tangent = _point_at(paths, progress + lookahead)
    if lateral_offset is not None and np.count_nonzero(lateral_offset):
        target = target + lateral_offset * (1j * tangent)
    local = (target - pz) * heading.conj()  # the look-ahead point in the robot frame
    xr, yr = local.real, local.imag
    alpha = np.arctan2(yr, xr)  # np.angle(local) without its wrapper
    kappa = 2.0 * yr / np.maximum(xr * xr + yr * yr, (0.5 * p.lookahead_min) ** 2)  # 2 sin(alpha) / L_d

    d_end = np.abs(paths.end_z - pz)
    remaining = paths.length - progress
    arrived = _arrived(p, paths, state.arrived, d_end, remaining)
    abs_a = np.abs(alpha)
    rotating, moving = _rotation(p, state.rotating, abs_a, d_end, arrived)

    # curvature regulation: v = cruise * min(1, r / r_min) with r = 1 / |kappa|, at least the minimum
    v = np.maximum(p.cruise_speed / np.maximum(np.abs(kappa) * p.min_turn_radius, 1.0), p.regulated_min_speed)
    v = np.minimum(v, np.maximum(np.maximum(remaining, d_end) * (p.cruise_speed / p.approach_distance),
                                 p.min_approach_speed))
    v *= moving
    v = np.maximum(np.minimum(np.maximum(v, state.v_cmd - p.max_decel * dt), state.v_cmd + p.max_accel * dt), 0.0)
    v *= ~arrived

    omega = (v * kappa) * moving
    if np.count_nonzero(rotating):  # else adding w_rot * 0 changes nothing
        w_rot = np.sign(alpha) * np.minimum(p.rotate_speed, np.maximum(0.3, 2.0 * abs_a))
        omega = omega + w_rot * rotating

    cmd = Command(v, omega, cross, _xy(target), alpha, remaining)
    return cmd, ControllerState(progress, rotating, arrived, v)


def _arrived(p: PursuitParams, paths: PathSet, was: np.ndarray, d_end: np.ndarray, remaining: np.ndarray) -> np.ndarray:
    """Robots at their path's end: near it in space and along the path (a closed loop starts at
    its own end point); while every robot is farther along than both bounds nothing changes."""
    tol = p.goal_tolerance
    near_end = p.lookahead_max + tol
    if np.count_nonzero(remaining < max(near_end, paths.ds)):
        return was | ((d_end < tol) & (remaining < near_end)) | ((remaining < paths.ds) & (d_end < 2.0 * tol))
    return was


def _rotation(
    p: PursuitParams, was: np.ndarray, abs_a: np.ndarray, d_end: np.ndarray, arrived: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(rotating in place, moving) masks, with hysteresis between the enter and exit angles."""
    turn = abs_a > p.rotate_enter_rad
    if np.count_nonzero(was) or np.count_nonzero(turn):
        enter = turn & (d_end >= 2.0 * p.goal_tolerance)
        rotating = np.where(was, abs_a > p.rotate_exit_rad, enter) & ~arrived
        return rotating, ~(rotating | arrived)
    return turn, ~arrived  # nobody rotating nor about to start: the same masks with fewer calls


def _xy(z: np.ndarray) -> np.ndarray:
    """Complex points (R,) as an (R, 2) float array of x, y (a view of a contiguous copy)."""
    return np.ascontiguousarray(z).view(np.float64).reshape(-1, 2)
