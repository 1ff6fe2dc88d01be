"""The estimator interface: what every pose estimator is given each tick and what it answers.

One small protocol, ``Estimator.update(Measurements) -> (R, 3) pose estimate``, built by a
factory ``make(EstimatorContext)`` registered in ``ESTIMATORS`` (``--localisation NAME``).
The context says what the robot knows (its believed calibration, start pose, ray fan, map);
the measurements are what its sensors read this tick. Pure numpy; no MuJoCo.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple, Protocol

import numpy as np

from epso.registry import Registry


class Measurements(NamedTuple):
    """One tick's sensor readings for the whole fleet (R robots, K rays)."""

    dt: float
    wheel_delta: np.ndarray
    """(R, 2) measured wheel-angle increments (rad), left and right."""
    gyro: np.ndarray | None
    """(R,) measured yaw rates (rad/s), or None without a gyro."""
    rays: np.ndarray
    """(R, K) measured rangefinder readings (NO_HIT = -1)."""
    truth: np.ndarray
    """(R, 3) true pose: only the ``truth`` estimator may read it."""
    scan: np.ndarray | None = None
    """(R, L) measured localisation-scanner readings (NO_HIT = -1), or None without a scanner."""


@dataclass(frozen=True, eq=False)
class EstimatorContext:
    """What a robot knows before it moves."""

    start: np.ndarray
    """(R, 3) known initial poses."""
    wheel_radius: np.ndarray
    """(R, 2) believed wheel radii (the truth times the calibration error)."""
    track: np.ndarray
    """(R,) believed track."""
    robot_radius: float
    ray_angle: np.ndarray
    """(K,) ray angles in the robot frame (rays start on the rim, pointing outwards)."""
    ray_range: float
    scenario: Any
    """The scenario (its static map is what amcl matches the rays against)."""
    rng: np.random.Generator
    noise: dict[str, float]
    """Sensor σ's the filters weigh readings by (range, encoder, gyro, calibration)."""
    scan_angle: np.ndarray | None = None
    """(L,) angles of the localisation scanner's rays (robot frame, from the rim), or None."""
    scan_range: float = 0.0


class Estimator(Protocol):
    """A pose estimator for the whole fleet."""

    def update(self, m: Measurements) -> np.ndarray:
        """The pose estimate (R, 3) after this tick's measurements."""


ESTIMATORS: Registry[Any] = Registry("localisation")
"""Name -> factory ``(EstimatorContext) -> Estimator``."""
ESTIMATORS.register("truth", "sim.estimation.odometry:Truth")
ESTIMATORS.register("odometry", "sim.estimation.odometry:Odometry")
ESTIMATORS.register("ekf", "sim.estimation.ekf:Ekf")
ESTIMATORS.register("amcl", "sim.estimation.amcl:Amcl")


def body_increments(ctx: EstimatorContext, wheel_delta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Believed travel ds (R,) and heading change dθ (R,) from wheel increments (eq. 3.9, integrated)."""
    arc = wheel_delta * ctx.wheel_radius
    return 0.5 * (arc[:, 0] + arc[:, 1]), (arc[:, 1] - arc[:, 0]) / ctx.track


def move(pose: np.ndarray, ds: np.ndarray, dtheta: np.ndarray) -> np.ndarray:
    """Poses (..., 3) moved by ds along the mid-step heading and turned by dθ."""
    mid = pose[..., 2] + 0.5 * dtheta
    out = pose.copy()
    out[..., 0] += ds * np.cos(mid)
    out[..., 1] += ds * np.sin(mid)
    out[..., 2] = wrap(pose[..., 2] + dtheta)
    return out


def wrap(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to (-π, π]."""
    return np.arctan2(np.sin(a), np.cos(a))
