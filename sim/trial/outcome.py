"""The status rules: each robot's status and reason, and the trial's status and message.

Robot, first match wins: ``collision`` (any touch event), ``success`` (stopped within the
goal tolerance), ``unstable`` (the physics failed before it was done), ``plan_failed`` (its
plan does not reach the goal: not driven, or driven anyway and short), ``stuck`` (given up
after no progress, or stopped at its path end outside the tolerance), ``timeout``.
Trial, first match wins: unstable, collision, success (every robot), plan_failed, stuck,
timeout. The trial's message names every robot that did not succeed.
"""

from __future__ import annotations

import math

import numpy as np

from sim.backends import ROBOT, STATIC
from sim.trial.monitor import Monitor

TRIAL_ORDER = ("unstable", "collision", "plan_failed", "stuck", "timeout")
"""After success, which robot status decides the trial's status (first present wins)."""


def robot_outcomes(
    monitor: Monitor, final_pose: np.ndarray, path_ends: np.ndarray, drive_anyway: bool
) -> list[tuple[str, str]]:
    """(status, reason) per robot."""
    return [_robot(monitor, i, final_pose, path_ends, drive_anyway) for i in range(monitor.n_robots)]


def _robot(monitor: Monitor, i: int, pose: np.ndarray, path_ends: np.ndarray, drive_anyway: bool) -> tuple[str, str]:
    s = monitor.settings
    ev = monitor.touches.events[i]
    goal = monitor.goals[i]
    off = float(math.hypot(pose[i, 0] - goal[0], pose[i, 1] - goal[1]))
    if ev.sum() > 0:
        t, xy = monitor.first_contact[i] or (float("nan"), (float("nan"), float("nan")))
        return "collision", (f"{int(ev[STATIC])} shelf/wall and {int(ev[ROBOT])} robot contact event(s), "
                             f"the first at {t:.2f} s at ({xy[0]:.2f}, {xy[1]:.2f})")
    if monitor.reached[i]:
        return "success", f"reached its goal at {monitor.time_to_goal[i]:.2f} s"
    if monitor.failure:
        return "unstable", f"the physics failed before it was done ({monitor.failure})"
    if monitor.plan_failed[i]:
        if monitor.plan_failed_msg:  # the planning side says the plan cannot be executed (coordination)
            return "plan_failed", f"{monitor.plan_failed_msg}: not driven"
        short = float(math.hypot(*(path_ends[i] - goal)))
        if not drive_anyway:
            return "plan_failed", f"its plan ends {short:.2f} m from the goal: not driven (--drive-anyway drives it)"
        return "plan_failed", f"its plan ends {short:.2f} m from the goal; driven anyway, it ended {off:.2f} m from it"
    if monitor.stuck_reason[i]:
        return "stuck", monitor.stuck_reason[i]
    if monitor.stopped_short[i]:
        return "stuck", (f"stopped at its path end {off:.2f} m from the goal "
                         f"(tolerance {s.goal_tolerance_m:g} m)")
    return "timeout", f"still driving at the time limit ({s.time_limit_s:g} s), {off:.2f} m from its goal"


MESSAGE_ROBOTS = 16
"""The trial message names at most this many failing robots (then a count)."""


def trial_outcome(monitor: Monitor, robots: list[tuple[str, str]]) -> tuple[str, str]:
    """(status, message): the first rule that matches; the message names every robot that failed."""
    names = monitor.names
    failing = [f"{names[i]} {st}: {why}" for i, (st, why) in enumerate(robots) if st != "success"]
    if len(failing) > MESSAGE_ROBOTS:  # a fleet: the first ones and a count
        failing = [*failing[:MESSAGE_ROBOTS], f"and {len(failing) - MESSAGE_ROBOTS} more robot(s) did not succeed"]
    if monitor.failure:
        return "unstable", "; ".join([monitor.failure, *failing])
    statuses = {st for st, _ in robots}
    if statuses == {"success"}:
        return "success", "every robot reached its goal"
    ev = monitor.touches.events
    if "collision" in statuses:
        head = (f"{int(ev[:, STATIC].sum())} shelf/wall and {int(ev[:, ROBOT].sum())} robot contact "
                "event(s) (counted per robot)")
        return "collision", "; ".join([head, *failing])
    status = next(st for st in TRIAL_ORDER if st in statuses)
    return status, "; ".join(failing)
