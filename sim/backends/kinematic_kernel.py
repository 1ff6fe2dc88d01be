"""The kinematic twin's advance as one compiled call (the fused tick's backend half, sim.trial.fused).

Operation for operation what ``KinematicBackend.advance`` does with numpy: the body twist of
thesis eq. 3.9, the drive model's tick work (sim.backends.drive_energy.wheel_work, shared with
the plain twin), the exact unicycle arc, the free joints with the yaw's quaternion, and the
rays cast from MuJoCo (sim.backends.mujoco_kernel.place_state). The plain twin calls the same
compiled ``unicycle_into`` and ``place_quaternions``: numba's sin, cos and arctan2 are libm's,
while numpy's float64 ones take their own SIMD code on AVX-512 machines and differ by ulps
(tests/sim/trial/test_fused_tick.py holds the two paths to the same ticks).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from sim.backends.drive_energy import wheel_work
from sim.backends.mujoco_kernel import place_state


@njit(cache=True)
def unicycle_into(pose: np.ndarray, v: np.ndarray, omega: np.ndarray, dt: float) -> None:
    """sim.scene.diffdrive.unicycle_step in place, robot by robot (its np.where branches as ifs)."""
    for i in range(pose.shape[0]):
        x, y, th = pose[i, 0], pose[i, 1], pose[i, 2]
        dth = omega[i] * dt
        if abs(dth) < 1e-9:
            sx, sy = v[i] * dt * np.cos(th + 0.5 * dth), v[i] * dt * np.sin(th + 0.5 * dth)
        else:
            sx = v[i] / omega[i] * (np.sin(th + dth) - np.sin(th))
            sy = -v[i] / omega[i] * (np.cos(th + dth) - np.cos(th))
        pose[i, 0], pose[i, 1], pose[i, 2] = x + sx, y + sy, np.arctan2(np.sin(th + dth), np.cos(th + dth))


@njit(cache=True)
def finite(wheels: np.ndarray) -> bool:
    """No NaN or inf in the wheel commands (``KinematicBackend.check_commands``)."""
    for i in range(wheels.shape[0]):
        if not (math.isfinite(wheels[i, 0]) and math.isfinite(wheels[i, 1])):
            return False
    return True


@njit(cache=True)
def twin_advance(  # noqa: PLR0913
    wheels: np.ndarray, last_wheels: np.ndarray, pose: np.ndarray, v: np.ndarray, w: np.ndarray, q: np.ndarray,
    z0: np.ndarray, energy: np.ndarray, inertia: np.ndarray, drive: np.ndarray, radius: float, track: float,
    dt: float, m: int, d: int, qpos: np.ndarray, qpos_adr: np.ndarray,
) -> None:
    """One tick of the twin in place: twist, energy (``drive`` = damping, rolling, max torque), the
    poses, the free joints ``q`` (R, 7) and MuJoCo's kinematics and rangefinders at them."""
    work = wheel_work(last_wheels, wheels, inertia, drive[0], drive[1], drive[2], dt)
    for i in range(pose.shape[0]):
        left, right = wheels[i, 0], wheels[i, 1]
        v[i], w[i] = 0.5 * radius * (right + left), radius * (right - left) / track
        energy[i] += work[i]
        last_wheels[i, 0], last_wheels[i, 1] = left, right
    unicycle_into(pose, v, w, dt)
    place_quaternions(q, pose, z0)
    place_state(m, d, qpos, qpos_adr, q)


@njit(cache=True)
def place_quaternions(q: np.ndarray, pose: np.ndarray, z0: np.ndarray) -> None:
    """The free joints ``q`` (R, 7) at the poses in place: x, y, the resting height, the yaw's quaternion."""
    for i in range(pose.shape[0]):
        h = 0.5 * pose[i, 2]
        q[i, 0], q[i, 1], q[i, 2] = pose[i, 0], pose[i, 1], z0[i]
        q[i, 3], q[i, 4], q[i, 5], q[i, 6] = np.cos(h), 0.0, 0.0, np.sin(h)
