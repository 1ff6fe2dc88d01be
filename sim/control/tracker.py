"""The trial loop's tracking stage: the ``Tracker`` protocol and the choice between pure and timed pursuit.

The loop calls a tracker once per tick (``tracker(pose, speed, offset) -> Command``), reads its
``state`` (progress, arrivals), asks which robots' standing still is planned (``excused``) and
tells it which robots avoidance drove back along their path (``reacquire``). ``PursuitTracker``
is pure pursuit (sim.control.pursuit); ``TimedTracker`` (sim.control.timed) holds it to a
coordinated plan's timing. ``make_tracker`` picks one from whether the plan carries timings.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict
from typing import Any, Protocol

import numpy as np

from sim.control.pursuit import (
    Command,
    ControllerState,
    PathSet,
    PursuitParams,
    initial_state,
    pack_paths,
    pursuit_step,
    reacquire,
)
from sim.control.timed import TimedTracker, TimingParams


class Tracker(Protocol):
    """What the trial loop calls on its tracking stage each tick."""

    @property
    def state(self) -> ControllerState:
        """Per-robot progress along the path and arrival flags after the last call."""
        ...

    def __call__(self, pose: np.ndarray, speed: np.ndarray, offset: np.ndarray) -> Command:
        """The command of every robot for this tick (``offset``: lateral offsets from avoidance)."""
        ...

    def reacquire(self, pose: np.ndarray, mask: np.ndarray) -> None:
        """Robots in ``mask`` were driven back along their path: find their progress again."""
        ...

    def excused(self) -> np.ndarray | None:
        """(R,) robots whose standing still is planned, or None for none."""
        ...


class PursuitTracker:
    """Pure pursuit of every robot's path (sim.control.pursuit), one compiled call per tick."""

    def __init__(self, params: PursuitParams, paths: PathSet, dt: float) -> None:
        self.params, self.paths, self.dt = params, paths, dt
        self.state: ControllerState = initial_state(paths)

    def __call__(self, pose: np.ndarray, speed: np.ndarray, offset: np.ndarray) -> Command:
        cmd, self.state = pursuit_step(self.params, self.paths, self.state, pose, speed, self.dt, offset)
        return cmd

    def reacquire(self, pose: np.ndarray, mask: np.ndarray) -> None:
        """Robots that avoidance drove back along their path: find their progress again."""
        self.state = reacquire(self.paths, self.state, pose, mask)

    def excused(self) -> np.ndarray | None:
        """Robots whose standing still is planned (None: none; the timed tracker's waits are)."""
        return None


def make_tracker(pp: PursuitParams, paths: Sequence[np.ndarray], timings: Sequence[Sequence[float]] | None,
                 dt: float) -> tuple[Tracker, dict[str, Any]]:
    """Pure pursuit, or the timed tracker when the plan gives ``timings``; plus the parameters to record."""
    if timings is None:
        return PursuitTracker(pp, pack_paths(paths), dt), {}
    tp = TimingParams()
    return TimedTracker(tp, pp, paths, timings, dt), {"timing": asdict(tp)}
