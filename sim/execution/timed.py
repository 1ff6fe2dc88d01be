"""The two executors of a timed plan, as registry factories: ``make_adg`` and ``make_clock``; and the
execution summary of a finished trial (plan cost in steps, makespan and sum of costs in sim seconds,
throughput, waiting time per robot).

A grid plan (its parameters carry ``grid_cell_m``) builds its ADG on cells (locations within half a
cell are one) and is cut into pieces at every turn; any other timed plan (``--coordination
priority``) is resampled every 0.2 m, locations within two robot radii plus 0.35 m count as one
(the margin covers the points' spacing and the tracking error), and it is cut only at cusps.
"""

from __future__ import annotations

from dataclasses import asdict
from typing import Any

import numpy as np

from epso.mapf.adg import build_adg, compress
from sim.control.pursuit import Command, ControllerState, PursuitParams
from sim.control.timed import TimedTracker, TimingParams
from sim.execution.adg import AdgTracker
from sim.execution.context import ExecutionContext

RESAMPLE_M = 0.2
CONTINUOUS_MARGIN_M = 0.35


def timed_paths(tracks: Any) -> tuple[list[np.ndarray], list[np.ndarray], float | None]:
    """Each robot's path and times, and the grid cell (None for a continuous plan)."""
    plan = tracks.plan
    cell = plan.parameters.get("grid_cell_m") if plan.parameters.get("step_s") is not None else None
    paths = [np.asarray(r.path, dtype=float).reshape(-1, 2) for r in plan.robots]
    times = [np.asarray(r.timing, dtype=float) for r in plan.robots]
    return paths, times, None if cell is None else float(cell)


def resample_timed(path: np.ndarray, times: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray]:
    """A timed path with points at most ``step`` apart (times interpolated; waits kept)."""
    pts, ts = [path[:1]], [times[:1]]
    for k in range(1, len(path)):
        n = max(1, int(np.ceil(np.linalg.norm(path[k] - path[k - 1]) / step)))
        f = np.arange(1, n + 1) / n
        pts.append(path[k - 1] + f[:, None] * (path[k] - path[k - 1]))
        ts.append(times[k - 1] + f * (times[k] - times[k - 1]))
    return np.concatenate(pts), np.concatenate(ts)


def make_adg(pp: PursuitParams, tracks: Any, dt: float, ctx: ExecutionContext) -> tuple[AdgTracker, dict[str, Any]]:
    """The ADG executor for the tracks' timed plan."""
    paths, times, cell = timed_paths(tracks)
    if cell is None:
        pairs = [resample_timed(p, t, RESAMPLE_M) for p, t in zip(paths, times, strict=True)]
        paths, times = [p for p, _ in pairs], [t for _, t in pairs]
        radius, turn = 2 * ctx.robot_radius + CONTINUOUS_MARGIN_M, 100.0
    else:
        radius, turn = 0.5 * cell, 30.0
    names = [r.name for r in tracks.plan.robots]
    adg = build_adg(paths, times, radius, names)
    stalls = ctx.delays.draw([len(p) for p in adg.points], ctx.seed)
    tracker = AdgTracker(pp, adg, dt, np.concatenate(stalls), turn)
    return tracker, {"execution": {"mode": "adg", "delays": [ctx.delays.p, ctx.delays.seconds],
                                   "adg_radius_m": radius, "adg_precedences": adg.n_edges,
                                   "stalls": int(sum(np.count_nonzero(s) for s in stalls))}}


class StalledClock:
    """The clock executor with injected stalls: a robot that reaches a point whose next action stalls
    stands still that long (the clock runs on; nobody waits for it)."""

    def __init__(self, inner: TimedTracker, paths: list[np.ndarray], times: list[np.ndarray],
                 stalls: list[np.ndarray], dt: float) -> None:
        self.inner, self.dt, self.ticks = inner, dt, 0
        comp = [compress(p, t)[0] for p, t in zip(paths, times, strict=True)]
        self.arcs = [np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(c, axis=0), axis=1))]) for c in comp]
        self.stalls = stalls
        self.next = np.ones(len(paths), dtype=int)
        self.hold_until = np.zeros(len(paths))
        self.waiting_s = np.zeros(len(paths))

    def __call__(self, pose: np.ndarray, speed: np.ndarray, offset: np.ndarray | None = None) -> Command:
        t = self.ticks * self.dt
        self.ticks += 1
        cmd = self.inner(pose, speed, offset)
        prog = self.inner.state.progress
        for i, arcs in enumerate(self.arcs):
            while self.next[i] < len(arcs) and prog[i] + 0.05 >= arcs[self.next[i] - 1]:
                stall = self.stalls[i][self.next[i]]
                if stall > 0:
                    self.hold_until[i] = max(self.hold_until[i], t + stall)
                self.next[i] += 1
        held = t < self.hold_until
        self.waiting_s += held * self.dt
        return Command(np.where(held, 0.0, cmd.v), np.where(held, 0.0, cmd.omega), cmd.cross_track, cmd.target,
                       cmd.alpha, cmd.remaining)

    @property
    def state(self) -> ControllerState:
        return self.inner.state

    def excused(self) -> np.ndarray:
        return self.inner.excused() | (max(self.ticks - 1, 0) * self.dt < self.hold_until)


def make_clock(pp: PursuitParams, tracks: Any, dt: float, ctx: ExecutionContext) -> tuple[Any, dict[str, Any]]:
    """Today's timed tracker (absolute clock), with stalls when delays are asked for."""
    paths, times, _ = timed_paths(tracks)
    tp = TimingParams()
    tracker: Any = TimedTracker(tp, pp, paths, times, dt)
    params: dict[str, Any] = {"timing": asdict(tp), "execution": {"mode": "clock",
                                                                  "delays": [ctx.delays.p, ctx.delays.seconds]}}
    if ctx.delays.active:
        stalls = ctx.delays.draw([len(compress(p, t)[0]) for p, t in zip(paths, times, strict=True)], ctx.seed)
        tracker = StalledClock(tracker, paths, times, stalls, dt)
        params["execution"]["stalls"] = int(sum(np.count_nonzero(s) for s in stalls))
    return tracker, params


def execution_summary(track: Any, tracks: Any, times_to_goal: list[float | None]) -> dict[str, Any] | None:
    """The MAPF numbers of a trial executed from a timed plan; None for an untimed one."""
    waiting = getattr(track, "waiting_s", None)
    if waiting is None or tracks.plan is None:
        return None
    paths, times, _ = timed_paths(tracks)
    step = tracks.plan.parameters.get("step_s")
    arrive = [float(compress(p, t)[1][-1]) for p, t in zip(paths, times, strict=True)]
    done = [t for t in times_to_goal if t is not None]
    makespan = max(done) if done else None
    out: dict[str, Any] = {
        "plan_cost_steps": None if step is None else int(round(sum(arrive) / float(step))),
        "plan_makespan_steps": None if step is None else int(round(max(arrive) / float(step))),
        "plan_sum_of_costs_s": round(sum(arrive), 6), "plan_makespan_s": round(max(arrive), 6),
        "makespan_s": makespan, "sum_of_costs_s": round(sum(done), 6) if len(done) == len(times_to_goal) else None,
        "goals_reached": len(done),
        "throughput_goals_per_min": None if not makespan else round(60.0 * len(done) / makespan, 4),
        "waiting_s_mean": round(float(np.mean(waiting)), 4), "waiting_s_max": round(float(np.max(waiting)), 4),
        "waiting_s": [round(float(w), 3) for w in waiting],
    }
    return out


__all__ = ["StalledClock", "execution_summary", "make_adg", "make_clock", "resample_timed", "timed_paths"]
