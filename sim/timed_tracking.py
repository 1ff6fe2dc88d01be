"""Timed tracking: pure pursuit regulated to a coordinated plan's timing, for every robot.

A coordinated plan gives each robot a reference progress s_ref(t) along its path (arc
length, flat while the plan waits). Pure pursuit still steers and still limits the speed
for curvature, the path end and acceleration; on top, the forward speed is held to

    v = clamp(v_ref(t) + gain · (s_ref(t) - s), 0, catch_up_speed)

so a robot that lags catches up within ``catch_up_speed``, one at a wait point slows to a
stop there (the lag decays exponentially, no overshoot), and one ahead of its reference
waits for it. Pure numpy, no MuJoCo.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TimingParams:
    """How hard the tracker holds to the reference's progress."""

    gain: float = 1.5
    """1/s: extra speed per metre of lag behind the reference."""
    catch_up_speed: float = 1.3
    """m/s: the most a lagging robot may drive (the pursuit's cruise speed while timed)."""
    lag_tolerance: float = 0.75
    """m: a robot within this of its reference is on schedule (waiting is not being stuck)."""


@dataclass(frozen=True, eq=False)
class Reference:
    """Per robot the plan's times (N_r,) and the arc length (N_r,) reached at each of them."""

    times: tuple[np.ndarray, ...]
    arcs: tuple[np.ndarray, ...]

    @classmethod
    def from_timed_paths(cls, paths: Sequence[np.ndarray], timings: Sequence[Sequence[float]]) -> Reference:
        """From each robot's path points and the time at each point (a repeated point waits)."""
        times, arcs = [], []
        for p, t in zip(paths, timings, strict=True):
            pts = np.asarray(p, dtype=float).reshape(-1, 2)
            tt = np.asarray(t, dtype=float)
            if len(tt) != len(pts):
                raise ValueError(f"timing: {len(tt)} times for {len(pts)} path points")
            seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
            times.append(tt + np.arange(len(tt)) * 1e-9)  # strictly increasing for interpolation
            arcs.append(np.concatenate([[0.0], np.cumsum(seg)]))
        return cls(tuple(times), tuple(arcs))

    @property
    def makespan(self) -> float:
        return float(max(t[-1] for t in self.times))

    def progress(self, t: float) -> np.ndarray:
        """s_ref (R,) at time t."""
        return np.array([np.interp(t, tt, s) for tt, s in zip(self.times, self.arcs, strict=True)])

    def speed(self, t: float, dt: float) -> np.ndarray:
        """v_ref (R,): the reference's progress rate over the next ``dt``."""
        return (self.progress(t + dt) - self.progress(t)) / dt


def timed_speed(
    params: TimingParams, s_ref: np.ndarray, v_ref: np.ndarray, progress: np.ndarray, v_pursuit: np.ndarray,
    omega_pursuit: np.ndarray, rotating: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The pursuit's (v, omega) held to the schedule; curvature kept (omega scaled with v),
    except an in-place rotation, which goes on (a disc turning on the spot touches nothing)."""
    v_sched = np.clip(v_ref + params.gain * (s_ref - progress), 0.0, params.catch_up_speed)
    v = np.minimum(v_pursuit, v_sched)
    scale = np.where(v_pursuit > 1e-9, v / np.maximum(v_pursuit, 1e-9), 1.0)
    omega = np.where(rotating, omega_pursuit, omega_pursuit * scale)
    return v, omega


def on_schedule(params: TimingParams, s_ref: np.ndarray, progress: np.ndarray) -> np.ndarray:
    """(R,) bool: within the lag tolerance of the reference (a planned wait, not a stuck robot)."""
    return s_ref - progress < params.lag_tolerance
