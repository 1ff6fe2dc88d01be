"""Rangefinder, encoder and gyro models: the readings a real robot gets from MuJoCo's exact ones.

Pure numpy on whole-fleet arrays; every draw comes from the trial's generator (seeded from the
trial seed), so a seed gives the same readings with any realism level.
"""

from __future__ import annotations

import math

import numpy as np

from sim.realism.settings import GyroSettings, OdometrySettings, RangefinderNoise
from sim.scene.robot import NO_HIT


def noisy_rays(true: np.ndarray, s: RangefinderNoise, ray_range: float, rng: np.random.Generator) -> np.ndarray:
    """Measured readings (R, K) from exact ones (NO_HIT = nothing within range).

    A hit gets Gaussian noise of σ(d) = range_sigma_m + range_sigma_per_m·d, plus the range error
    an angular jitter δ causes on a surface met at 45° (d·δ); then quantisation; a dropout reads
    NO_HIT, a spurious return reads ray_range; readings outside [0, ray_range] read NO_HIT.
    """
    shape = true.shape
    hit = true >= 0
    d = np.where(hit, true, 0.0)
    sigma = s.range_sigma_m + s.range_sigma_per_m * d
    noise = rng.standard_normal(shape) * sigma
    if s.jitter_deg > 0:
        noise += d * math.radians(s.jitter_deg) * rng.standard_normal(shape)
    out = d + noise
    if s.quantum_m > 0:
        out = np.round(out / s.quantum_m) * s.quantum_m
    out = np.where(hit & (out >= 0) & (out <= ray_range), out, NO_HIT)
    u = rng.random(shape)
    out = np.where(u < s.dropout, NO_HIT, out)
    out = np.where((u >= s.dropout) & (u < s.dropout + s.spurious), ray_range, out)
    return out


class Encoders:
    """Wheel encoders: the joint angles (R, 2) quantised to counts, with white noise per tick;
    ``scale`` (R, 2) is what the robot believes each wheel's radius is, relative to the truth."""

    def __init__(self, s: OdometrySettings, n_robots: int, rng: np.random.Generator) -> None:
        self.s, self.rng = s, rng
        self.scale = 1.0 + s.radius_error * rng.standard_normal((n_robots, 2))
        self.track_scale = 1.0 + s.track_error * rng.standard_normal(n_robots)
        self.quantum = 2 * math.pi / s.encoder_ticks if s.encoder_ticks else 0.0
        self.noise = np.zeros((n_robots, 2))
        self.last: np.ndarray | None = None

    def increments(self, angles: np.ndarray) -> np.ndarray:
        """Measured wheel-angle increments (R, 2) since the last call (zero on the first)."""
        if self.s.encoder_sigma_rad > 0:
            self.noise = self.noise + self.s.encoder_sigma_rad * self.rng.standard_normal(angles.shape)
        read = angles + self.noise
        if self.quantum:
            read = np.floor(read / self.quantum) * self.quantum
        delta = np.zeros_like(read) if self.last is None else read - self.last
        self.last = read
        return delta


class Gyro:
    """Chassis yaw rate from the MuJoCo gyro sensor plus a per-robot constant bias and white noise."""

    def __init__(self, s: GyroSettings, n_robots: int, rng: np.random.Generator) -> None:
        self.s, self.rng = s, rng
        self.bias = s.gyro_bias_sigma * rng.standard_normal(n_robots)

    def read(self, true_rate: np.ndarray) -> np.ndarray:
        """Measured yaw rates (R,) (rad/s)."""
        return true_rate + self.bias + self.s.gyro_noise * self.rng.standard_normal(true_rate.shape)
