"""What a trial measured, from buffers the trial loop fills: pure numpy, no MuJoCo.

The loop records, per control tick, every robot's position and cross-track error into
arrays that grow with the run (``TrialBuffers``) and counts touch events as rising edges of per-step
contact flags (``TouchCounter``); at the end ``robot_metrics`` turns them into the
per-robot numbers of the result contract.

Conventions: clearance and separation are measured from robot centres (as the plan's
``min_clearance_m``), so a clearance below the robot radius means the body overlaps a
shelf and a separation below twice the radius means two bodies overlap.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from epso.geometry import resample_arc, signed_distance
from epso.metrics import turn_points
from sim.trial.nav_metrics import column_blocks

EXECUTED_TURN_STEP_M = 1.0
"""Executed paths are resampled at this arc length before counting turn points."""


FIRST_ROWS = 256
"""Ticks the buffers hold at first (about 10 s at 25 Hz); they grow as the run goes on, so memory follows the
ticks run, never the time limit (a 500-robot grid plan's limit of 1610 s is 0.8 GB of rows)."""
GROWTH = 1.25
"""Each growth adds this factor of rows (in place, so it copies nothing: a cheap step, a small slack)."""


@dataclass
class TrialBuffers:
    """Per-tick records for R robots, at most ``capacity`` ticks, grown as they fill."""

    positions: np.ndarray  # (T, R, 2)
    cross_track: np.ndarray  # (T, R)
    yaw: np.ndarray  # (T, R) heading, for the standard metrics' jerk (sim.trial.standard_metrics)
    speed: np.ndarray  # (T, R) forward speed, likewise
    count: int = 0
    capacity: int = 0
    """Rows the buffers may grow to (0: as allocated)."""

    @classmethod
    def allocate(cls, capacity: int, n_robots: int) -> TrialBuffers:
        """Buffers for up to ``capacity`` ticks, FIRST_ROWS of them at first (``reserve`` grows them)."""
        first = min(capacity, FIRST_ROWS)
        return cls(np.zeros((first, n_robots, 2)), np.zeros((first, n_robots)), np.zeros((first, n_robots)),
                   np.zeros((first, n_robots)), 0, capacity)

    def reserve(self, rows: int) -> None:
        """Grow (by GROWTH, up to ``capacity``) so ``rows`` rows fit. In place (ndarray.resize: realloc, which
        moves a big block's pages without copying them), so growing never holds the old and the new rows at
        once (copying did: twice the buffers at the last growth); a copy only if someone holds a view."""
        n = len(self.positions)
        if rows <= n or n >= self.capacity:
            return
        m = min(self.capacity, max(rows, int(n * GROWTH) + 1))
        for name in ("positions", "cross_track", "yaw", "speed"):
            shape = (m, *getattr(self, name).shape[1:])
            try:
                getattr(self, name).resize(shape, refcheck=True)  # no other reference may be held; new rows 0
            except ValueError:  # a view of it is alive: copy
                new = np.zeros(shape)
                new[:n] = getattr(self, name)
                setattr(self, name, new)

    def record(self, positions: np.ndarray, cross_track: np.ndarray, yaw: np.ndarray | float = 0.0,
               speed: np.ndarray | float = 0.0) -> None:
        """Store one tick; silently keeps the last row when full."""
        self.reserve(self.count + 1)
        i = min(self.count, len(self.positions) - 1)
        self.positions[i] = positions
        self.cross_track[i] = cross_track
        self.yaw[i] = yaw
        self.speed[i] = speed
        self.count = i + 1

    def trim(self) -> None:
        """Keep only the ``count`` rows recorded, in place where no view is held (else a copy of them): at the
        trial's end, so its result holds the rows themselves, not a copy plus the growth slack."""
        for name in ("positions", "cross_track", "yaw", "speed"):
            shape = (self.count, *getattr(self, name).shape[1:])
            try:
                getattr(self, name).resize(shape, refcheck=True)  # no local reference: refcheck counts them
            except ValueError:  # a view of it is alive
                setattr(self, name, getattr(self, name)[: self.count].copy())
        self.capacity = self.count

    def trajectory(self) -> np.ndarray:
        """(T, R, 2) positions recorded so far (a view)."""
        return self.positions[: self.count]


class TouchCounter:
    """Counts distinct touch events per robot and kind (R, C): a contact flag going on counts
    once; a touch that resumes within ``release_s`` of the last contact is the same event."""

    def __init__(self, n_robots: int, n_kinds: int, release_s: float = 0.1) -> None:
        self.release_s = release_s
        self.last_touch = np.full((n_robots, n_kinds), -np.inf)
        self.events = np.zeros((n_robots, n_kinds), int)

    def update(self, touching: np.ndarray, t: float) -> np.ndarray:
        """Feed the flags at sim time ``t``; returns the mask (R, C) of touches that just began."""
        began = touching & (t - self.last_touch > self.release_s)
        self.events += began
        self.last_touch = np.where(touching, t, self.last_touch)
        return began


TRAJECTORY_STEP_M = 0.25
"""The result's per-robot trajectory keeps at most one point per this much travel."""


def decimate(points: np.ndarray, step: float = TRAJECTORY_STEP_M) -> list[tuple[float, float]]:
    """Points (T, 2) thinned so consecutive kept points are at least ``step`` apart (the first and
    the final point always kept), rounded to 0.1 mm: the result's ``trajectory``."""
    n = len(points)
    if n == 0:
        return []
    keep = [0]
    lx, ly = float(points[0, 0]), float(points[0, 1])
    step2 = step * step
    for k, (x, y) in enumerate(points.tolist()):
        if (x - lx) ** 2 + (y - ly) ** 2 >= step2:
            keep.append(k)
            lx, ly = x, y
    if keep[-1] != n - 1 and not np.array_equal(points[n - 1], points[keep[-1]]):
        keep.append(n - 1)
    return [(round(float(x), 4), round(float(y), 4)) for x, y in points[keep].tolist()]


def executed_lengths(traj: np.ndarray) -> np.ndarray:
    """Length (R,) driven along the recorded trajectory (T, R, 2)."""
    out = np.zeros(traj.shape[1])
    if len(traj) < 2:
        return out
    for s in column_blocks(traj.shape[1]):  # (T, R, 2) temporaries were +0.7 GB at 500 robots x 36 k ticks
        out[s] = np.linalg.norm(np.diff(traj[:, s], axis=0), axis=2).sum(axis=0)
    return out


def executed_turn_points(traj: np.ndarray, threshold_deg: float = 5.0) -> np.ndarray:
    """Turn points (R,) of each executed path, thesis rule, after resampling at 1 m of arc."""
    return np.array(
        [turn_points(resample_arc(traj[:, r], EXECUTED_TURN_STEP_M), threshold_deg) for r in range(traj.shape[1])],
        dtype=int,
    )


def tracking_errors(cross_track: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """RMS and max (R,) of the cross-track distance series (T, R)."""
    if len(cross_track) == 0:
        z = np.zeros(cross_track.shape[1])
        return z, z
    rms, mx = np.empty(cross_track.shape[1]), np.empty(cross_track.shape[1])
    for s in column_blocks(cross_track.shape[1]):
        rms[s] = np.sqrt(np.mean(cross_track[:, s] ** 2, axis=0))
        mx[s] = cross_track[:, s].max(axis=0)
    return rms, mx


CHUNK_ELEMENTS = 1_000_000
"""Work arrays of the distance metrics hold at most about this many floats (memory linear in ticks x robots)."""


def min_separations(traj: np.ndarray) -> np.ndarray:
    """Smallest centre-to-centre distance (R,) from each robot to any other over the run (inf alone):
    one compiled sweep over ticks and pairs (sim.trial.pair_kernel), memory linear in the robots."""
    from sim.trial.pair_kernel import min_separation_sweep

    return min_separation_sweep(np.ascontiguousarray(traj, dtype=float))


def min_clearances(traj: np.ndarray, field: object) -> np.ndarray:
    """Smallest clearance (R,) of each robot centre to shelves and walls; ``field`` answers
    ``signed_distance(points)`` (a Scenario), negative values clipped to 0. A Scenario's boxes and discs
    are pruned per robot and block of ticks (``_pruned_min``); other fields go in tick chunks, so the
    (points x obstacles) work array stays bounded."""
    T, R, _ = traj.shape
    if T == 0:
        return np.full(R, np.inf)
    arrays = getattr(field, "obstacle_arrays", None)
    if arrays is not None:
        out = np.full(R, np.inf)
        for r in range(R):
            for a in range(0, T, PRUNE_TICKS):
                out[r] = np.minimum(out[r], _pruned_min(traj[a:a + PRUNE_TICKS, r], *arrays))
        return out
    boxes, circles = getattr(field, "boxes", ()), getattr(field, "circles", ())
    n_obs = max(1, len(boxes) + len(circles) if hasattr(field, "boxes") else len(getattr(field, "all_obstacles", ())))
    step = max(1, CHUNK_ELEMENTS // (R * n_obs))
    out = np.full(R, np.inf)
    for a in range(0, T, step):
        c = traj[a:a + step]
        sd = field.signed_distance(c.reshape(-1, 2)).reshape(len(c), R)  # type: ignore[attr-defined]
        out = np.minimum(out, np.maximum(sd, 0.0).min(axis=0))
    return out


PRUNE_TICKS = 256
"""Ticks per block of one robot's clearance: a block's bounding box is a few metres, so few boxes stay."""


def _pruned_min(points: np.ndarray, boxes: np.ndarray, circles: np.ndarray) -> float:
    """max(least signed distance of ``points`` (n, 2), 0) to the boxes and discs, the same float as over all
    of them: an obstacle whose least possible distance from the points' bounding box (its gap; a disc's
    gap less its radius) exceeds the first point's distance (plus 1e-9 for rounding) cannot hold the least
    value, so it is left out (500 robots x 36 k ticks x 204
    boxes took ~100 s unpruned). A block with a non-finite point takes every obstacle (NaN as before)."""
    if not np.isfinite(points).all():
        return float(np.maximum(signed_distance(points, boxes, circles), 0.0).min())
    lo, hi = points.min(axis=0), points.max(axis=0)
    bound = signed_distance(points[:1], boxes, circles)[0] + 1e-9
    gx = np.maximum(np.maximum(boxes[:, 0] - hi[0], lo[0] - boxes[:, 2]), 0.0)
    gy = np.maximum(np.maximum(boxes[:, 1] - hi[1], lo[1] - boxes[:, 3]), 0.0)
    cx = np.maximum(np.maximum(circles[:, 0] - hi[0], lo[0] - circles[:, 0]), 0.0)
    cy = np.maximum(np.maximum(circles[:, 1] - hi[1], lo[1] - circles[:, 1]), 0.0)
    keep_b = np.sqrt(gx * gx + gy * gy) <= max(bound, 0.0)  # a box the bounding box touches may hold a point
    keep_c = np.sqrt(cx * cx + cy * cy) - circles[:, 2] <= bound
    return float(np.maximum(signed_distance(points, boxes[keep_b], circles[keep_c]), 0.0).min())


@dataclass(frozen=True)
class RobotMetrics:
    """Measured per-robot numbers (SI), before they are written into the result JSON."""

    executed_length_m: np.ndarray
    turn_points_executed: np.ndarray
    tracking_error_rms_m: np.ndarray
    tracking_error_max_m: np.ndarray
    min_clearance_m: np.ndarray
    min_robot_separation_m: np.ndarray


def robot_metrics(buffers: TrialBuffers, field: object) -> RobotMetrics:
    """All trajectory-derived metrics at once."""
    traj = buffers.trajectory()
    rms, mx = tracking_errors(buffers.cross_track[: buffers.count])
    return RobotMetrics(
        executed_length_m=executed_lengths(traj),
        turn_points_executed=executed_turn_points(traj),
        tracking_error_rms_m=rms,
        tracking_error_max_m=mx,
        min_clearance_m=min_clearances(traj, field),
        min_robot_separation_m=min_separations(traj),
    )
