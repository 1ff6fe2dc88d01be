"""The two simplest estimators: ``truth`` (today's: MuJoCo's pose) and ``odometry`` (dead reckoning).

Odometry integrates the wheel encoders with the robot's believed calibration; heading comes
from the encoders too (the gyro is the ekf's), so track and radius errors make it drift as a
real fleet's wheel odometry does.
"""

from __future__ import annotations

import numpy as np

from sim.estimation.base import EstimatorContext, Measurements, body_increments, move


class Truth:
    """The true pose (what every trial used before estimation existed)."""

    def __init__(self, ctx: EstimatorContext) -> None:
        self.ctx = ctx

    def update(self, m: Measurements) -> np.ndarray:
        """The true pose, unchanged."""
        return m.truth


class Odometry:
    """Dead reckoning from the encoders from the known start."""

    def __init__(self, ctx: EstimatorContext) -> None:
        self.ctx, self.pose = ctx, np.array(ctx.start, dtype=float)

    def update(self, m: Measurements) -> np.ndarray:
        """The start pose moved by every encoder increment so far."""
        ds, dth = body_increments(self.ctx, m.wheel_delta)
        self.pose = move(self.pose, ds, dth)
        return self.pose
