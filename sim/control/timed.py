"""Timed tracking: pure pursuit regulated to a coordinated plan's timing, for every robot.

A coordinated plan gives each robot a reference progress s_ref(t) along its path (arc
length, flat while the plan waits). Pure pursuit still steers and still limits the speed
for curvature, the path end and acceleration; on top, the forward speed is held to

    v = clamp(v_ref(t) + gain · (s_ref(t) - s), 0, catch_up_speed)

so a robot that lags catches up within ``catch_up_speed``, one at a wait point slows to a
stop there (the lag decays exponentially, no overshoot), and one ahead of its reference
waits for it. Pure numpy, no MuJoCo.

A space-time route may double back (into a passing bay and out again). Pure pursuit would
cut such a cusp short (its look-ahead and nearest-point search see the leg back), so the
path is cut at its cusps and each piece is tracked to its end like a path end, precisely;
the next piece starts once the robot stands there and the reference has moved past it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from epso.geometry import arc_lengths
from epso.params import param
from sim.control.pursuit import Command, ControllerState, PursuitParams, initial_state, pack_paths, pursuit_step


@dataclass(frozen=True)
class TimingParams:
    """How hard the tracker holds to the reference's progress."""

    gain: float = param(1.5, 0.0, 100.0)
    """1/s: extra speed per metre of lag behind the reference."""
    catch_up_speed: float = param(1.3, 0.05, 10.0)
    """m/s: the most a lagging robot may drive (the pursuit's cruise speed while timed)."""
    lag_tolerance: float = param(0.75, 0.0, 50.0)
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
            times.append(tt + np.arange(len(tt)) * 1e-9)  # strictly increasing for interpolation
            arcs.append(arc_lengths(pts))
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


def cusp_indices(points: np.ndarray, angle_deg: float = 100.0, reach: float = 0.3) -> list[int]:
    """Indices of the points where the path turns back by more than ``angle_deg``, judged
    between the directions over ``reach`` metres before and after (grid steps do not count)."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    arc = arc_lengths(pts)
    out: list[int] = []
    cos_max = np.cos(np.radians(angle_deg))

    def at(s: float) -> np.ndarray:
        return np.array([np.interp(s, arc, pts[:, 0]), np.interp(s, arc, pts[:, 1])])

    for i in range(1, len(pts) - 1):
        if arc[i + 1] - arc[i] < 1e-9:
            continue  # inside a wait: judged at its last point
        a = pts[i] - at(arc[i] - reach)
        b = at(arc[i] + reach) - pts[i]
        na, nb = np.linalg.norm(a), np.linalg.norm(b)
        if na > 1e-9 and nb > 1e-9 and a @ b / (na * nb) < cos_max and (not out or arc[i] - arc[out[-1]] > reach):
            out.append(i)
    return out


class TimedTracker:
    """Pure pursuit of every robot held to its plan's timing, piece by piece between cusps.

    ``step`` returns the command, each robot's progress along its whole path and whether it
    stopped at the end of its last piece (arrived for good). As a trial-loop stage it is
    called once per tick of ``dt`` (``tracker(pose, speed, offset)``, keeping its own clock)
    and its ``state`` tells the loop the progress along the whole path and the arrivals."""

    def __init__(self, params: TimingParams, pursuit: PursuitParams, paths: Sequence[np.ndarray],
                 timings: Sequence[Sequence[float]], dt: float = 0.04) -> None:
        self.params, self.dt, self.ticks = params, dt, 0
        self.progress = np.zeros(len(paths))
        self.arrived = np.zeros(len(paths), bool)
        self.pursuit = replace(pursuit, cruise_speed=max(pursuit.cruise_speed, params.catch_up_speed))
        self.ref = Reference.from_timed_paths(paths, timings)
        self.pieces: list[list[np.ndarray]] = []
        self.offsets: list[np.ndarray] = []
        for p in paths:
            pts = np.asarray(p, dtype=float).reshape(-1, 2)
            cuts = [0, *cusp_indices(pts), len(pts) - 1]
            arc = arc_lengths(pts)
            self.pieces.append([pts[a:b + 1] for a, b in zip(cuts[:-1], cuts[1:], strict=True)])
            self.offsets.append(arc[cuts])
        self.piece = np.zeros(len(paths), dtype=int)
        self.paths = pack_paths([pc[0] for pc in self.pieces])
        self.inner: ControllerState = initial_state(self.paths)

    def _base(self) -> np.ndarray:
        """Arc length (R,) of the whole path at the start of each robot's current piece."""
        return np.array([off[k] for off, k in zip(self.offsets, self.piece, strict=True)])

    def _last(self) -> np.ndarray:
        return np.array([k == len(pc) - 1 for pc, k in zip(self.pieces, self.piece, strict=True)])

    def step(self, pose: np.ndarray, speed: np.ndarray, dt: float, t: float,
             lateral_offset: np.ndarray | None = None) -> tuple[Command, np.ndarray, np.ndarray]:
        """One tick at sim time t: (command, progress along the whole path, arrived for good)."""
        cmd, st = pursuit_step(self.pursuit, self.paths, self.inner, pose, speed, dt, lateral_offset)
        base = self._base()
        progress = base + st.progress
        s_ref = self.ref.progress(t)
        v, w = timed_speed(self.params, s_ref, self.ref.speed(t, dt), progress, cmd.v, cmd.omega, st.rotating)
        st = replace(st, v_cmd=v)
        last = self._last()
        piece_end = base + self.paths.length
        switch = st.arrived & ~last & (s_ref >= piece_end - 1e-6)
        if np.count_nonzero(switch):
            self.piece = self.piece + switch
            self.paths = pack_paths([pc[k] for pc, k in zip(self.pieces, self.piece, strict=True)])
            z = np.zeros(len(v))
            st = ControllerState(np.where(switch, z, st.progress), np.where(switch, False, st.rotating),
                                 np.where(switch, False, st.arrived), np.where(switch, z, st.v_cmd))
            last = self._last()
        self.inner = st
        self.progress, self.arrived = progress, st.arrived & last
        return replace(cmd, v=v, omega=w), progress, self.arrived

    def __call__(self, pose: np.ndarray, speed: np.ndarray, offset: np.ndarray | None = None) -> Command:
        """One loop tick (the tick count is the clock)."""
        cmd, _, _ = self.step(pose, speed, self.dt, self.ticks * self.dt, offset)
        self.ticks += 1
        return cmd

    @property
    def state(self) -> ControllerState:
        """What the loop reads: progress along the whole path, arrived for good at the last piece."""
        st = self.inner
        return ControllerState(self.progress, st.rotating, self.arrived, st.v_cmd)

    def reacquire(self, pose: np.ndarray, mask: np.ndarray) -> None:
        """Nothing to refind: progress follows the plan's reference, piece by piece (the Tracker protocol)."""

    def excused(self) -> np.ndarray:
        """(R,) bool: robots on schedule as of the last tick (a planned wait is not being stuck)."""
        t = max(self.ticks - 1, 0) * self.dt
        return on_schedule(self.params, self.ref.progress(t), self.progress)
