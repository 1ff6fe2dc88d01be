"""An extended Kalman filter fusing wheel encoders and the chassis gyro, per robot, batched.

State: pose (x, y, θ) and the gyro bias b, with covariances. Each tick the yaw rate is the
variance-weighted fusion of the gyro (minus the bias estimate) and the encoders' differential
rate (whose σ grows with speed and turn rate by the calibration uncertainty); while the encoders
say the robot stands still the gyro reading is its bias (a zero-velocity update, scalar Kalman);
in motion the bias is not corrected from the encoders, whose yaw rate is itself biased by
unequal wheel radii (an earlier version did, and converged on the encoders' drift). The pose is
propagated with the encoders' travel and the fused rate (EKF prediction with the unicycle
Jacobian). Without a gyro it is dead reckoning with a covariance. A state with v and ω in it
was tried first: with a near-perfect gyro its tiny measurement variance made the cross terms
ill-conditioned and turns in place moved the position estimate by metres.
"""

from __future__ import annotations

import numpy as np

from sim.estimation.base import EstimatorContext, Measurements, body_increments, move

SLIP = 0.01
"""Encoder yaw-rate σ per m/s of speed (wheel slip and scrub, rad/s per m/s)."""
BIAS_WALK = 1e-6
"""Gyro bias random walk (rad/s per √s): a calibrated MEMS gyro's bias instability."""
STILL_M, STILL_RAD = 2e-4, 1e-3
"""Encoder travel and turn per tick under which the robot stands still (zero-velocity update)."""
TRAVEL_SIGMA = 0.01
"""Relative σ of the encoders' travel in the pose covariance."""


class Ekf:
    """Encoder + gyro EKF for every robot at once."""

    def __init__(self, ctx: EstimatorContext) -> None:
        R = len(ctx.start)
        self.ctx = ctx
        self.pose = np.array(ctx.start, dtype=float)
        self.P = np.zeros((R, 3, 3))
        self.bias = np.zeros(R)
        self.P_bias = np.full(R, max(ctx.noise.get("gyro_bias", 0.0), 1e-4) ** 2)

    def update(self, m: Measurements) -> np.ndarray:
        """Fuse this tick's encoder and gyro readings into the yaw rate (and bias), then propagate the pose."""
        ctx, n, dt = self.ctx, self.ctx.noise, m.dt
        ds, dth = body_increments(ctx, m.wheel_delta)
        v, w_enc = ds / dt, dth / dt
        enc = n.get("encoder", 0.0) * float(np.mean(ctx.wheel_radius)) / dt
        calib = n.get("calibration", 0.0)
        var_e = (2 * enc / ctx.track + 2 * calib * np.abs(w_enc) + (SLIP + 2 * calib / ctx.track) * np.abs(v)) ** 2
        var_e = var_e + 1e-8
        w = w_enc
        var_w = var_e
        if m.gyro is not None:
            var_g = max(n.get("gyro", 0.0), 1e-4) ** 2
            still = (np.abs(ds) < STILL_M) & (np.abs(dth) < STILL_RAD)
            gain = np.where(still, self.P_bias / (self.P_bias + var_g), 0.0)
            self.bias = self.bias + gain * (m.gyro - self.bias)  # zero-velocity update: the gyro reads its bias
            self.P_bias = (1 - gain) * self.P_bias + BIAS_WALK ** 2 * dt
            w_g = m.gyro - self.bias
            var_gb = var_g + self.P_bias
            w = np.where(still, 0.0, (w_g / var_gb + w_enc / var_e) / (1 / var_gb + 1 / var_e))
            var_w = 1 / (1 / var_gb + 1 / var_e)
        self._propagate(ds, w * dt, var_w * dt * dt)
        return self.pose.copy()

    def _propagate(self, ds: np.ndarray, dth: np.ndarray, var_dth: np.ndarray) -> None:
        """Move the poses and their covariances by travel ds and turn dθ (σ² of the turn ``var_dth``)."""
        mid = self.pose[:, 2] + 0.5 * dth
        c, s = np.cos(mid), np.sin(mid)
        F = np.broadcast_to(np.eye(3), self.P.shape).copy()
        F[:, 0, 2], F[:, 1, 2] = -ds * s, ds * c
        G = np.zeros((len(ds), 3, 2))
        G[:, 0, 0], G[:, 1, 0], G[:, 2, 1] = c, s, 1.0
        Qu = np.zeros((len(ds), 2, 2))
        Qu[:, 0, 0], Qu[:, 1, 1] = (TRAVEL_SIGMA * ds) ** 2, var_dth
        self.P = F @ self.P @ F.transpose(0, 2, 1) + G @ Qu @ G.transpose(0, 2, 1)
        self.pose = move(self.pose, ds, dth)
