"""Actuation between the wheel command and the motors: latency, an acceleration limit and the
motor's torque-speed droop, applied to the whole fleet's wheel commands (R, 2) each tick."""

from __future__ import annotations

from collections import deque

import numpy as np

from sim.realism.settings import ActuationSettings
from sim.scene.robot import RobotGeometry


class Actuator:
    """Turns commanded wheel rates into what reaches the velocity servos (in place, every tick)."""

    def __init__(self, s: ActuationSettings, geometry: RobotGeometry, n_robots: int, dt: float) -> None:
        self.s, self.dt, self.geo = s, dt, geometry
        self.queue: deque[np.ndarray] = deque(np.zeros((n_robots, 2)) for _ in range(s.latency_ticks))
        self.last = np.zeros((n_robots, 2))

    def __call__(self, wheels: np.ndarray, measured: np.ndarray) -> None:
        """Replace ``wheels`` (R, 2) by the delayed, rate-limited, torque-limited command;
        ``measured`` (R, 2) are the wheel rates the motors turn now."""
        cmd = wheels.copy()
        if self.s.latency_ticks:
            self.queue.append(cmd)
            cmd = self.queue.popleft()
        if self.s.max_wheel_accel > 0:
            step = self.s.max_wheel_accel * self.dt
            cmd = self.last + np.clip(cmd - self.last, -step, step)
        if self.s.torque_speed > 0:
            g = self.geo
            droop = 1.0 - self.s.torque_speed * np.minimum(np.abs(measured) / g.max_wheel_speed, 1.0)
            reach = g.max_wheel_torque * droop / g.kv  # the servo's torque kv·(cmd - rate) at most this
            cmd = np.clip(cmd, measured - reach, measured + reach)
        self.last = cmd
        wheels[:] = cmd
