"""The trial monitor: goals, progress, stuck robots, touch events, the end conditions and the status.

It judges the state each tick observed (before the backend advances past it), keeps the
per-tick buffers the metrics come from and the per-robot event list of the result
(avoid_on/avoid_off, contact, stop, goal), and owns the status rules of docs/trials.md
(sim.trial.outcome turns its records into per-robot and trial statuses). Robots whose plan
does not reach the goal are held still from the start unless the settings say drive_anyway.

The per-tick bookkeeping (record the tick, progress clocks, which robots changed avoidance,
arrived or went idle) is one compiled loop over robots (``bookkeep``, numba); the rare
events it flags (and only those) are handled in Python.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numba
import numpy as np

from sim.avoidance import AvoidanceState
from sim.backends import STATIC, Backend, Observation
from sim.control.pursuit import ControllerState
from sim.trial.metrics import TouchCounter, TrialBuffers
from sim.trial.settings import TrialSettings

Emit = Callable[[str, str], None]
"""Tell the observer about an event: (text, level)."""
AVOIDANCE_CHANGED, ARRIVED, IDLE, ALL_DONE = 1, 2, 4, 8
"""Flags ``bookkeep`` returns: some robot's avoidance went on/off, a robot newly arrived, one is
idle, every robot is arrived or stuck."""


class Monitor:
    """Per-robot bookkeeping of a running trial (arrays over robots, scenario order)."""

    def __init__(  # noqa: PLR0913
        self, names: tuple[str, ...], goals: np.ndarray, plan_failed: list[bool], settings: TrialSettings,
        capacity: int, emit: Emit | None, mode: str = "",
    ) -> None:
        R = len(names)
        self.names, self.goals, self.settings, self.emit, self.mode = names, goals, settings, emit, mode
        self.n_robots = R
        self.plan_failed = np.array(plan_failed, dtype=bool)
        self.held = self.plan_failed & (not settings.drive_anyway)
        """Robots not driven: their plan does not reach the goal (status plan_failed before physics)."""
        self.buffers = TrialBuffers.allocate(capacity, R)
        self.touches = TouchCounter(R, 2, release_s=0.1)
        self.touch = self.touches.update
        """What a backend calls with touch flags (R, 2) at time t; returns the touches that began."""
        self.reached = np.zeros(R, bool)
        self.stuck = self.held.copy()
        """Robots standing still for good without their goal: given up as stuck, or held."""
        self.time_to_goal = np.full(R, np.inf)
        self.best = np.zeros(R)
        self.last_progress_t = np.zeros(R)
        self.active = np.zeros(R, bool)
        self.stopped_short = np.zeros(R, bool)
        """Robots that stopped at their path end outside the goal tolerance."""
        self.events: list[list[dict[str, Any]]] = [[] for _ in range(R)]
        self.stuck_reason = [""] * R
        self.first_contact: list[tuple[float, tuple[float, float]] | None] = [None] * R
        self.failure: str | None = None
        """Why the physics can no longer be trusted (status unstable), or None."""
        self.plan_failed_msg: str | None = None
        """Why the plan cannot be executed when the planning side says so (a coordination deadlock)."""
        self._started = False
        self._no_excuse = np.zeros(R, bool)
        self._active_now = np.zeros(R, bool)
        self._idle = np.zeros(R, bool)
        """Scratch (R,) arrays ``bookkeep`` writes: this tick's avoidance flags and idle robots."""
        self._any_stuck = bool(self.stuck.any())
        self._all_done = False
        """Every robot arrived or stuck as of the last ``update``."""

    def _event(self, text: str, level: str = "INFO") -> None:
        if self.emit is not None:
            self.emit(text, level)

    def _record(self, i: int, t: float, kind: str, pose: np.ndarray, **extra: Any) -> None:
        self.events[i].append({"t": round(float(t), 6), "kind": kind,
                               "xy": [round(float(pose[i, 0]), 4), round(float(pose[i, 1]), 4)], **extra})

    def unstable(self, o: Observation, backend: Backend) -> bool:
        """NaN in the observed state, or a physics warning: the trial ends ``unstable``."""
        pose = o.pose
        msg = "NaN in the robot state" if np.count_nonzero(np.isfinite(pose)) < pose.size else backend.warning()
        if msg:
            self.failure = msg
        return bool(msg)

    def fail(self, msg: str) -> None:
        """The backend refused the commands: the trial ends ``unstable``."""
        self.failure = msg

    def hold(self, wheels: np.ndarray) -> None:
        """Robots given up as stuck, and robots not driven, stand still."""
        if self._any_stuck:
            wheels[self.stuck] = 0.0

    def update(  # noqa: PLR0913
        self, t: float, pose: np.ndarray, cross_track: np.ndarray, ctrl: ControllerState, av: AvoidanceState,
        speed: np.ndarray, excused: np.ndarray | None = None,
    ) -> None:
        """Record the tick, then avoidance on/off, goals reached, progress and robots now stuck
        (robots ``excused`` are waiting as planned: that counts as progress)."""
        b = self.buffers
        row = self.next_row()
        flags = bookkeep(t, pose, cross_track, ctrl.progress, ctrl.arrived, av.active, av.giving_way, speed,
                          self._no_excuse if excused is None else excused, b.positions[row], b.cross_track[row],
                          b.yaw[row], b.speed[row], self.reached, self.stuck, self.best, self.last_progress_t,
                          self.active, self._active_now, self._idle, self.settings.progress_epsilon_m,
                          self.settings.stuck_time_s)
        self.handle(flags, row, t, pose, ctrl.arrived, av)

    def next_row(self) -> int:
        """The buffers' row this tick's ``bookkeep`` writes (grown to fit; the last row again when full)."""
        b = self.buffers
        b.reserve(b.count + 1)
        return min(b.count, len(b.positions) - 1)

    def handle(self, flags: int, row: int, t: float, pose: np.ndarray, arrived: np.ndarray,
               av: AvoidanceState | None) -> None:
        """After ``bookkeep`` filled ``row`` and returned ``flags``: count the row, then the rare events in
        Python (``av`` is needed only when ``flags`` has IDLE; the fused tick builds it only then)."""
        self.buffers.count = row + 1
        if not self._started:
            self._start(pose)
        if flags & AVOIDANCE_CHANGED:
            self._avoidance(self._active_now.copy(), t, pose)
        if flags & ARRIVED:
            self._goals(arrived & ~self.reached, pose, t)
        self._all_done = bool(flags & ALL_DONE)
        if flags & IDLE:
            self._stuck(arrived, self._idle, t, pose, av)
            self._all_done = bool((arrived | self.stuck).all())

    def finished(self, t: float) -> bool:
        """Every robot arrived, stuck or not driven (as of this tick's ``update``), or the time limit passed."""
        return self._all_done or t >= self.settings.time_limit_s - 1e-9

    def contacts(self, began: np.ndarray, t: float, pose: np.ndarray) -> None:
        """Touch events that began in the last advance (already counted by ``touch``)."""
        if np.count_nonzero(began):
            for i, k in zip(*np.nonzero(began), strict=True):
                what = "shelf" if k == STATIC else "robot"
                self._record(int(i), t, "contact", pose, **{"with": what})
                if self.first_contact[i] is None:
                    self.first_contact[i] = (t, (float(pose[i, 0]), float(pose[i, 1])))
                self._event(f"{self.names[i]}: contact with {'a shelf or wall' if k == STATIC else 'another robot'}",
                            "WARN")

    def _start(self, pose: np.ndarray) -> None:
        """Robots not driven get their stop event at the start."""
        self._started = True
        for i in np.flatnonzero(self.held):
            self._record(int(i), 0.0, "stop", pose)
            self._event(f"{self.names[i]}: not driven (its plan does not reach the goal)", "WARN")

    def _avoidance(self, active: np.ndarray, t: float, pose: np.ndarray) -> None:
        for i in np.flatnonzero(active != self.active):
            self._record(int(i), t, "avoid_on" if active[i] else "avoid_off", pose)
            self._event(f"{self.names[i]}: avoidance ({self.mode}) {'on' if active[i] else 'off'}")
        self.active = active

    def _goals(self, now_arrived: np.ndarray, pose: np.ndarray, t: float) -> None:
        """Robots stopped at their path end: reached if within the goal tolerance (checked every
        tick while they stand there); a stop outside it is recorded once."""
        near = np.hypot(*(pose[:, :2] - self.goals).T) <= self.settings.goal_tolerance_m
        for i in np.flatnonzero(now_arrived):
            if near[i]:
                self.reached[i] = True
                self.time_to_goal[i] = t
                self._record(int(i), t, "goal", pose)
                self._event(f"{self.names[i]}: goal reached at {t:.2f} s")
            elif not self.stopped_short[i]:
                self.stopped_short[i] = True
                self._record(int(i), t, "stop", pose)

    def _stuck(self, arrived: np.ndarray, idle: np.ndarray, t: float, pose: np.ndarray, av: AvoidanceState) -> None:
        """Give up on robots ``idle`` (no progress for stuck_time_s) that have not arrived (they
        stand still from now on), saying what held them."""
        limit = self.settings.stuck_time_s
        newly_stuck = ~arrived & ~self.stuck & idle
        for i in np.flatnonzero(newly_stuck):
            self.stuck[i] = self._any_stuck = True
            self.stuck_reason[i] = f"made no progress for {limit:g} s, given up at {t:.1f} s at " \
                                   f"({pose[i, 0]:.2f}, {pose[i, 1]:.2f}){av.why_held(int(i), self.names, self.stuck)}"
            self._record(int(i), t, "stop", pose)
            self._event(f"{self.names[i]}: stuck (no progress for {limit:g} s)", "WARN")


@numba.njit(cache=True)
def bookkeep(  # noqa: PLR0913
    t, pose, cross, progress, arrived, av_active, giving_way, speed, excused, pos_row, cross_row,
    yaw_row, speed_row, reached, stuck, best, last_t, active, active_now, idle, eps, stuck_time,
):  # pragma: no cover (compiled)
    """One tick for every robot: store its position, cross-track error, heading and speed in the buffers' row, move
    its best progress and last-progress time on (progress beyond ``eps``, arrived, a narrow-passage
    robot giving way (the mode's flag) driving out of the way, or ``excused``), and flag what Python must handle."""
    flags = ALL_DONE
    for i in range(len(progress)):
        pos_row[i, 0], pos_row[i, 1] = pose[i, 0], pose[i, 1]
        cross_row[i] = cross[i]
        yaw_row[i], speed_row[i] = pose[i, 2], speed[i]
        active_now[i] = av_active[i]
        if active_now[i] != active[i]:
            flags |= AVOIDANCE_CHANGED
        if arrived[i] and not reached[i]:
            flags |= ARRIVED
        moved = progress[i] > best[i] + eps
        if moved:
            best[i] = progress[i]
        if moved or arrived[i] or (giving_way[i] and abs(speed[i]) > 0.05) or excused[i]:
            last_t[i] = t
        idle[i] = t - last_t[i] > stuck_time
        if idle[i]:
            flags |= IDLE
        if not (arrived[i] or stuck[i]):
            flags &= ~ALL_DONE
    return flags
