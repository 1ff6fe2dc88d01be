"""Differential-drive kinematics: the one home of thesis eq. 3.9, its inverse and planar poses.

Eq. 3.9 maps wheel rates (left, right) to the body twist, v = r(ω_r + ω_l)/2 and
ω = r(ω_r − ω_l)/D; its inverse gives wheel rates for a twist, with saturation that keeps
the curvature. The unicycle step integrates a twist exactly over a tick (the kinematic
twin), and yaw <-> quaternion converts MuJoCo's (w, x, y, z) free-joint orientation to the
planar heading and back. Pure numpy, vectorised over robots; imports nothing from the project.
The inverse of eq. 3.9 runs every control tick, so its per-robot arithmetic is a numba loop
(``wheel_rates``) behind the numpy-shaped ``wheel_speeds``.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np


def wheel_speeds(
    v: np.ndarray, omega: np.ndarray, wheel_radius: float, track: float, max_wheel_speed: float = math.inf
) -> np.ndarray:
    """Wheel angular velocities (..., 2) = (left, right) in rad/s from the inverted eq. 3.9:
    ω_r,l = (v ± ω·D/2)/r. Both wheels are scaled by the same factor when one saturates,
    so the commanded curvature ω/v is kept. ``v`` and ``ω`` broadcast (one robot each entry)."""
    v, omega = np.asarray(v, dtype=float), np.asarray(omega, dtype=float)
    if v.ndim == 1 and v.shape == omega.shape:  # the trial loop's case: (R,) twists
        return wheel_rates(v, omega, wheel_radius, track, max_wheel_speed)
    vb, wb = np.broadcast_arrays(v, omega)
    flat = wheel_rates(np.ascontiguousarray(vb).reshape(-1), np.ascontiguousarray(wb).reshape(-1),
                        wheel_radius, track, max_wheel_speed)
    return flat.reshape(*vb.shape, 2)


@numba.njit(cache=True)
def wheel_rates(v: np.ndarray, omega: np.ndarray, wheel_radius: float, track: float,
                 max_wheel_speed: float) -> np.ndarray:  # pragma: no cover (compiled)
    """wheel_speeds for (R,) twists, robot by robot: a wheel over the limit scales both; NaN stays NaN
    (np.maximum's peak of a NaN is NaN, which no limit exceeds)."""
    out = np.empty((v.shape[0], 2))
    for i in range(v.shape[0]):
        turn = omega[i] * (0.5 * track)
        right = (v[i] + turn) / wheel_radius
        left = (v[i] - turn) / wheel_radius
        al, ar = abs(left), abs(right)
        peak = math.nan if (math.isnan(al) or math.isnan(ar)) else max(al, ar)
        if peak > max_wheel_speed:
            scale = max_wheel_speed / max(peak, 1e-12)
            left, right = left * scale, right * scale
        out[i, 0], out[i, 1] = left, right
    return out


def body_twist(wheels: np.ndarray, wheel_radius: float, track: float) -> tuple[np.ndarray, np.ndarray]:
    """Forward speed and yaw rate (...,) from wheel speeds (..., 2) = (left, right): thesis eq. 3.9."""
    left, right = wheels[..., 0], wheels[..., 1]
    return 0.5 * wheel_radius * (right + left), wheel_radius * (right - left) / track


def unicycle_step(pose: np.ndarray, v: np.ndarray, omega: np.ndarray, dt: float) -> np.ndarray:
    """Poses (R, 3) = x, y, yaw after driving the twist (v, ω) for ``dt`` seconds (exact arcs)."""
    x, y, th = pose[:, 0], pose[:, 1], pose[:, 2]
    dth = omega * dt
    small = np.abs(dth) < 1e-9
    safe_w = np.where(small, 1.0, omega)
    sx = np.where(small, v * dt * np.cos(th + 0.5 * dth), v / safe_w * (np.sin(th + dth) - np.sin(th)))
    sy = np.where(small, v * dt * np.sin(th + 0.5 * dth), -v / safe_w * (np.cos(th + dth) - np.cos(th)))
    yaw = np.arctan2(np.sin(th + dth), np.cos(th + dth))
    return np.column_stack([x + sx, y + sy, yaw])


def wheel_step(
    pose: np.ndarray, wheels: np.ndarray, wheel_radius: float, track: float, dt: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Advance poses (R, 3) by one tick under wheel speeds (R, 2) = (left, right) rad/s; returns
    the new poses and the body twist (v, ω) that was driven."""
    v, omega = body_twist(wheels, wheel_radius, track)
    return unicycle_step(pose, v, omega, dt), v, omega


def yaw_from_wxyz(w: Any, x: Any, y: Any, z: Any) -> Any:
    """Heading about +z of the quaternion (w, x, y, z): arrays or scalars, so numba compiles it too
    (sim.backends.mujoco_kernel: there np.arctan2 is libm's, here numpy's; they may differ by an ulp)."""
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def yaw_from_quaternion(quat: np.ndarray) -> np.ndarray:
    """Heading (...,) about +z of MuJoCo-order (w, x, y, z) quaternions (..., 4)."""
    return yaw_from_wxyz(quat[..., 0], quat[..., 1], quat[..., 2], quat[..., 3])


def quaternion_from_yaw(yaw: np.ndarray) -> np.ndarray:
    """MuJoCo-order (w, x, y, z) quaternions (R, 4) of a rotation by ``yaw`` (R,) about +z."""
    h = 0.5 * np.asarray(yaw, dtype=float).reshape(-1)
    q = np.zeros((len(h), 4))
    q[:, 0] = np.cos(h)
    q[:, 3] = np.sin(h)
    return q
