"""The trial monitor: goals, progress, stuck robots, touch events, the end conditions and the status.

It judges the state each tick observed (before the backend advances past it) and owns the
status rules of docs/trials.md, first match wins: unstable, collision, success, plan_failed,
stuck, timeout. It also keeps the per-tick buffers the metrics are computed from.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from sim.backends import ROBOT, STATIC, Backend, Observation
from sim.controller import ControllerState
from sim.trial.metrics import TouchCounter, TrialBuffers
from sim.trial.settings import TrialSettings

Emit = Callable[[str, str], None]
"""Tell the observer about an event: (text, level)."""


class Monitor:
    """Per-robot bookkeeping of a running trial (arrays over robots, scenario order)."""

    def __init__(
        self, names: tuple[str, ...], goals: np.ndarray, plan_failed: list[bool], settings: TrialSettings,
        capacity: int, emit: Emit | None,
    ) -> None:
        R = len(names)
        self.names, self.goals, self.settings, self.emit = names, goals, settings, emit
        self.n_robots = R
        self.plan_failed = np.array(plan_failed, dtype=bool)
        self.buffers = TrialBuffers.allocate(capacity, R)
        self.touches = TouchCounter(R, 2, release_s=0.1)
        self.touch = self.touches.update
        """What a backend calls with touch flags (R, 2) at time t; returns the touches that began."""
        self.reached = np.zeros(R, bool)
        self.stuck = np.zeros(R, bool)
        self.time_to_goal = np.full(R, np.inf)
        self.best = np.zeros(R)
        self.last_progress_t = np.zeros(R)
        self.stuck_msg = ""
        self.failure: str | None = None
        """Why the physics can no longer be trusted (status unstable), or None."""
        self.plan_failed_msg: str | None = None
        """Why the plan cannot be executed when the planning side says so (a coordination deadlock)."""

    def _event(self, text: str, level: str = "INFO") -> None:
        if self.emit is not None:
            self.emit(text, level)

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
        """Robots given up as stuck stand still."""
        if np.count_nonzero(self.stuck):
            wheels[self.stuck] = 0.0

    def update(
        self, t: float, pose: np.ndarray, cross_track: np.ndarray, ctrl: ControllerState,
        excused: np.ndarray | None = None,
    ) -> None:
        """Record the tick, then goals reached, progress along the path and robots now stuck
        (robots ``excused`` are waiting as planned: that counts as progress)."""
        count = np.count_nonzero  # far cheaper than .any() / .all() on arrays of three
        self.buffers.record(pose[:, :2], cross_track)
        now_reached = ctrl.arrived & ~self.reached
        if count(now_reached):
            self._goals(now_reached, pose, t)
        moved = ctrl.progress > self.best + self.settings.progress_epsilon_m
        np.copyto(self.best, ctrl.progress, where=moved)
        self.last_progress_t[moved | ctrl.arrived] = t
        if excused is not None:
            self.last_progress_t[excused] = t
        # t - min(last) > limit, robot by robot (exact: t - x is monotonic in x), without the reduction
        idle = t - self.last_progress_t > self.settings.stuck_time_s
        if count(idle):
            self._stuck(ctrl.arrived, idle)

    def finished(self, t: float, arrived: np.ndarray) -> bool:
        """Every robot arrived or given up as stuck, or the time limit passed."""
        return np.count_nonzero(arrived | self.stuck) == self.n_robots or t >= self.settings.time_limit_s - 1e-9

    def contacts(self, began: np.ndarray) -> None:
        """Touch events that began in the last advance (already counted by ``touch``)."""
        if self.emit is not None and np.count_nonzero(began):
            for i, k in zip(*np.nonzero(began), strict=True):
                what = "a shelf or wall" if k == STATIC else "another robot"
                self._event(f"{self.names[i]}: contact with {what}", "WARN")

    def _goals(self, now_reached: np.ndarray, pose: np.ndarray, t: float) -> None:
        """Robots that just stopped at their path end: reached if within the goal tolerance."""
        now_reached &= np.hypot(*(pose[:, :2] - self.goals).T) <= self.settings.goal_tolerance_m
        if np.count_nonzero(now_reached):
            self.reached |= now_reached
            self.time_to_goal[now_reached] = t
            for i in np.flatnonzero(now_reached):
                self._event(f"{self.names[i]}: goal reached at {t:.2f} s")

    def _stuck(self, arrived: np.ndarray, idle: np.ndarray) -> None:
        """Give up on robots ``idle`` (no progress for stuck_time_s) that have not arrived (they
        stand still from now on); the first robot given up names the status message."""
        limit = self.settings.stuck_time_s
        newly_stuck = ~arrived & ~self.stuck & idle
        if np.count_nonzero(newly_stuck):
            self.stuck |= newly_stuck
            for i in np.flatnonzero(newly_stuck):
                if not self.stuck_msg:
                    self.stuck_msg = f"{self.names[i]} made no progress for {limit:g} s"
                self._event(f"{self.names[i]}: stuck (no progress for {limit:g} s)", "WARN")

    def status(self, arrived: np.ndarray) -> tuple[str, str]:
        """(status, message) by the rules of docs/trials.md, first match wins."""
        ev = self.touches.events
        if self.failure:
            return "unstable", self.failure
        if ev.sum() > 0:
            who = [self.names[i] for i in np.flatnonzero(ev.sum(axis=1))]
            n_static, n_robot = int(ev[:, STATIC].sum()), int(ev[:, ROBOT].sum())
            return "collision", (
                f"{n_static} shelf/wall and {n_robot} robot contact event(s) (counted per robot): {', '.join(who)}"
            )
        if self.reached.all():
            return "success", "every robot reached its goal"
        if self.plan_failed.any():
            who = [self.names[i] for i in np.flatnonzero(self.plan_failed)]
            return "plan_failed", self.plan_failed_msg or f"the plan does not reach the goal of {', '.join(who)}"
        if self.stuck_msg:
            return "stuck", self.stuck_msg
        short = [self.names[i] for i in np.flatnonzero(arrived & ~self.reached)]
        if short:
            return "stuck", f"{', '.join(short)} stopped at the path end, outside the goal tolerance"
        return "timeout", f"time limit {self.settings.time_limit_s:g} s reached"
