"""Timed trajectories: a path with the time at each of its points (waits are a point repeated
with a later time), sampled on a common clock, and the separation between them.

This is the value planned coordination produces and the timed tracker follows: positions
are linear in time between consecutive points; before the first time a robot stands at its
start, after the last it stands (parked) at its end.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from epso.geometry import arc_lengths


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Points (N, 2) and non-decreasing times (N,) in seconds from the trial start."""

    points: np.ndarray
    times: np.ndarray

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float).reshape(-1, 2)
        t = np.asarray(self.times, dtype=float).reshape(-1)
        if len(pts) != len(t) or len(t) == 0:
            raise ValueError("trajectory: points and times must have the same, non-zero length")
        if np.any(np.diff(t) < -1e-9):
            raise ValueError("trajectory: times must not decrease")
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "times", t)

    @property
    def arrival(self) -> float:
        """Time at which the robot reaches its end point for good."""
        return float(self.times[-1])

    @property
    def departure(self) -> float:
        """Time at which the robot first leaves its start point."""
        moved = np.flatnonzero(np.linalg.norm(self.points - self.points[0], axis=1) > 1e-9)
        return float(self.times[moved[0] - 1]) if len(moved) else self.arrival

    @property
    def arc(self) -> np.ndarray:
        """Arc length (N,) at each point (waits add nothing)."""
        return arc_lengths(self.points)

    @property
    def length(self) -> float:
        return float(self.arc[-1])

    @property
    def wait_s(self) -> float:
        """Total time spent standing still between departure and arrival or before departure."""
        seg = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
        return float(np.diff(self.times)[seg <= 1e-9].sum()) + float(self.times[0])

    def at(self, t: np.ndarray | float) -> np.ndarray:
        """Positions (len(t), 2) at the times t (clamped to the start before, the end after)."""
        tq = np.atleast_1d(np.asarray(t, dtype=float))
        times = self.times + np.arange(len(self.times)) * 1e-12  # strictly increasing for interp
        return np.column_stack([np.interp(tq, times, self.points[:, 0]), np.interp(tq, times, self.points[:, 1])])

    def progress_at(self, t: np.ndarray | float) -> np.ndarray:
        """Reference arc length along the path at the times t (what the timed tracker follows)."""
        tq = np.atleast_1d(np.asarray(t, dtype=float))
        times = self.times + np.arange(len(self.times)) * 1e-12
        return np.interp(tq, times, self.arc)

    def to_dict(self) -> dict[str, list]:
        """JSON-ready: the path and the time at each of its points."""
        return {"path": np.round(self.points, 6).tolist(), "timing": np.round(self.times, 4).tolist()}


def along(path: np.ndarray, ds: float) -> np.ndarray:
    """Points every ``ds`` metres of arc length along a polyline, plus its end point."""
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    s = arc_lengths(p)
    if s[-1] <= 1e-12:
        return p[:1].copy()
    q = np.arange(0.0, s[-1], ds)
    q = np.append(q, s[-1]) if s[-1] - q[-1] > 1e-9 else q
    return np.column_stack([np.interp(q, s, p[:, 0]), np.interp(q, s, p[:, 1])])


def sample(trajectories: Sequence[Trajectory], dt: float, t_end: float | None = None) -> np.ndarray:
    """Positions (T, R, 2) of every robot at times 0, dt, 2dt, ... up to the last arrival."""
    end = max(tr.arrival for tr in trajectories) if t_end is None else t_end
    t = np.arange(0.0, end + dt, dt)
    return np.stack([tr.at(t) for tr in trajectories], axis=1)


def min_separation(trajectories: Sequence[Trajectory], dt: float = 0.05) -> tuple[float, tuple[int, int], float]:
    """Smallest centre distance between any two robots over time (sampled every dt), the pair
    and the time it happens; (inf, (-1, -1), 0) for fewer than two robots."""
    if len(trajectories) < 2:
        return float("inf"), (-1, -1), 0.0
    pos = sample(trajectories, dt)
    d = np.linalg.norm(pos[:, :, None] - pos[:, None], axis=3)
    d += np.eye(len(trajectories))[None] * 1e18
    k = int(d.argmin())
    n, i, j = np.unravel_index(k, d.shape)
    return float(d.flat[k]), (int(min(i, j)), int(max(i, j))), float(n * dt)
