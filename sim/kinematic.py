"""The kinematic twin: an ideal unicycle per robot driven by the same wheel commands.

Thesis eq. 3.9 integrated exactly over each control tick (constant wheel speeds give a
circular arc): no contacts, no slip, no actuator lag. Comparing a trial on the twin with
the same trial under MuJoCo shows the physics gap. Pure numpy, vectorised over robots.
"""

from __future__ import annotations

import numpy as np

from sim.controller import body_twist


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
    """Advance the twin by one tick under wheel speeds (R, 2) = (left, right) rad/s; returns
    the new poses and the body twist (v, ω) that was driven."""
    v, omega = body_twist(wheels, wheel_radius, track)
    return unicycle_step(pose, v, omega, dt), v, omega


def twist_work(
    v_old: np.ndarray, w_old: np.ndarray, v_new: np.ndarray, w_new: np.ndarray, mass: float, inertia: float
) -> np.ndarray:
    """Ideal mechanical work (R,) to change the twist: |ΔKE| of translation plus rotation.

    The twin has no friction, so this is all the energy it spends; it stands in for the
    ∫|τ·ω|dt that MuJoCo measures at the wheels (which also pays rolling and contact losses).
    """
    return 0.5 * mass * np.abs(v_new**2 - v_old**2) + 0.5 * inertia * np.abs(w_new**2 - w_old**2)


def quaternion_from_yaw(yaw: np.ndarray) -> np.ndarray:
    """MuJoCo-order (w, x, y, z) quaternions (R, 4) of a rotation by ``yaw`` about +z."""
    h = 0.5 * np.asarray(yaw, dtype=float)
    q = np.zeros((len(h), 4))
    q[:, 0] = np.cos(h)
    q[:, 3] = np.sin(h)
    return q
