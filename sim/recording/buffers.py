"""Per-step and per-ray-tick buffers, and how a full buffer is sent as rerun columns.

The trial loop hands the recorder arrays it already has; they are copied into preallocated
arrays (a few microseconds a step) and sent with ``send_columns``, one send per entity per
block, so memory stays flat and a step costs no rerun call. A sent block is never reused:
rerun may still read the arrays (zero copy) after ``send_columns`` returns.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import rerun as rr

from sim.recording.names import entity_name


class StepBuffer:
    """Preallocated per-step columns: step, sim_time, poses and named per-robot scalars."""

    def __init__(self, capacity: int, n_robots: int) -> None:
        self.capacity = capacity
        self.n_robots = n_robots
        self.steps = np.empty(capacity, dtype=np.int64)
        self.times = np.empty(capacity, dtype=np.float64)
        self.positions = np.empty((capacity, n_robots, 3), dtype=np.float64)
        self.quaternions = np.empty((capacity, n_robots, 4), dtype=np.float64)
        self.metrics: dict[str, np.ndarray] = {}
        self.n = 0

    def add(
        self, step: int, sim_time: float, positions: np.ndarray, quaternions: np.ndarray, metrics: Mapping[str, Any]
    ) -> None:
        """Copy one step in (a metric missing this step is NaN)."""
        n = self.n
        self.steps[n] = step
        self.times[n] = sim_time
        self.positions[n] = positions
        self.quaternions[n] = quaternions
        columns = self.metrics
        for name, value in metrics.items():
            column = columns.get(name)
            if column is None:
                column = columns[name] = np.full((self.capacity, self.n_robots), np.nan)
            column[n] = value
        if len(columns) != len(metrics):
            for name, column in columns.items():
                if name not in metrics:
                    column[n] = np.nan
        self.n = n + 1

    @property
    def full(self) -> bool:
        return self.n >= self.capacity

    def last(self) -> tuple[int, float]:
        """Step and sim time of the last buffered step (the buffer must not be empty)."""
        return int(self.steps[self.n - 1]), float(self.times[self.n - 1])


class RayBuffer:
    """Preallocated per-tick rays (R, K): origins, unit directions and distances (< 0: no hit).

    Same-dtype copies only; hits and vectors are worked out for the whole block when sent."""

    def __init__(self, capacity: int, n_robots: int, n_rays: int) -> None:
        self.capacity = capacity
        self.shape = (n_robots, n_rays)
        self.steps = np.empty(capacity, dtype=np.int64)
        self.times = np.empty(capacity, dtype=np.float64)
        self.origins = np.empty((capacity, n_robots, n_rays, 3), dtype=np.float64)
        self.directions = np.empty((capacity, n_robots, n_rays, 3), dtype=np.float64)
        self.distances = np.empty((capacity, n_robots, n_rays), dtype=np.float64)
        self.n = 0

    def add(self, step: int, sim_time: float, origins: Any, directions: Any, distances: Any) -> None:
        """Copy one control tick of rays in."""
        n = self.n
        self.steps[n] = step
        self.times[n] = sim_time
        self.origins[n] = origins
        self.directions[n] = directions
        self.distances[n] = distances
        self.n = n + 1

    @property
    def full(self) -> bool:
        return self.n >= self.capacity


def _time_columns(steps: np.ndarray, times: np.ndarray) -> list[rr.TimeColumn]:
    return [rr.TimeColumn("step", sequence=steps), rr.TimeColumn("sim_time", duration=times)]


def send_steps(rec: rr.RecordingStream, buf: StepBuffer, robots: Sequence[str]) -> dict[str, tuple[float, float]]:
    """Send the buffered steps (pose, trail, metrics of each robot); returns each metric's
    (min, max) over the block, for the plots' axis ranges."""
    n = buf.n
    times = _time_columns(buf.steps[:n], buf.times[:n])
    for i, name in enumerate(robots):
        pos = buf.positions[:n, i]
        rec.send_columns(
            f"/world/{name}/pose",
            indexes=times,
            columns=rr.Transform3D.columns(translation=pos, quaternion=buf.quaternions[:n, i][:, [1, 2, 3, 0]]),
        )
        rec.send_columns(f"/world/{name}/trail", indexes=times, columns=rr.Points3D.columns(positions=pos))
        for metric, column in buf.metrics.items():
            entity = f"/metrics/{entity_name(metric)}/{name}"
            rec.send_columns(entity, indexes=times, columns=rr.Scalars.columns(scalars=column[:n, i]))
    extent = {}
    for metric, column in buf.metrics.items():
        finite = column[:n][np.isfinite(column[:n])]
        if len(finite):
            extent[metric] = (float(finite.min()), float(finite.max()))
    return extent


def send_rays(rec: rr.RecordingStream, buf: RayBuffer, robots: Sequence[str]) -> None:
    """Send the buffered ray ticks: per robot one Arrows3D batch (hits only) per tick."""
    n = buf.n
    times = _time_columns(buf.steps[:n], buf.times[:n])
    dist = buf.distances[:n]
    hits = dist >= 0.0
    vectors = buf.directions[:n] * dist[..., None]
    for i, name in enumerate(robots[: buf.shape[0]]):
        hit = hits[:, i]
        columns = rr.Arrows3D.columns(origins=buf.origins[:n, i][hit], vectors=vectors[:, i][hit]).partition(
            hit.sum(axis=1)
        )
        rec.send_columns(f"/world/{name}/rays", indexes=times, columns=columns)
