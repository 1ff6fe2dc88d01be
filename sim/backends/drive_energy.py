"""The kinematic twin's wheel energy: ∫|τ·ω|dt of each wheel from a drive model, MuJoCo's quantity.

MuJoCo measures ``energy_j`` as ∫|τ·ω|dt of the velocity servos. The twin turns its wheels
exactly as commanded, so it computes the torque those wheels would need from the same model's
numbers (docs/trials.md "Energy"): per wheel

    τ = M Δω/Δt  (robot mass and yaw inertia seen at the wheels, wheel inertia and rotor armature)
      + b ω      (the wheel joints' damping)
      + c sgn ω  (rolling resistance: the wheel geoms' rolling friction times the wheel's load),

clipped to the motor's force range, and adds |τ·ω̄|Δt each tick (ω̄ the tick's mean wheel rate).
Contacts, slip and the servo's lag are not modelled, so it is a lower estimate of MuJoCo's figure.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

GRAVITY = 9.81


@dataclass(frozen=True)
class DriveModel:
    """The drive's constants, read from the MuJoCo model the trial builds (SI units)."""

    inertia: np.ndarray
    """(2, 2) inertia matrix seen at the (left, right) wheel rates, kg m^2."""
    damping: float
    rolling: float
    """Rolling-resistance torque per wheel, N m."""
    max_torque: float

    def tick_work(self, w_old: np.ndarray, w_new: np.ndarray, dt: float) -> np.ndarray:
        """Work (R,) of both wheels over one tick that moves wheel rates (R, 2) from ``w_old`` to ``w_new``."""
        return wheel_work(np.asarray(w_old, dtype=float), np.asarray(w_new, dtype=float), self.inertia,
                          self.damping, self.rolling, self.max_torque, float(dt))


@numba.njit(cache=True)
def wheel_work(w_old: np.ndarray, w_new: np.ndarray, inertia: np.ndarray, damping: float, rolling: float,
               max_torque: float, dt: float) -> np.ndarray:  # pragma: no cover (compiled)
    """``DriveModel.tick_work`` robot by robot (the twin's plain and fused ticks share it): the 2 x 2
    inertia product written out, so no BLAS kernel (which may fuse multiply-adds) decides its rounding."""
    out = np.empty(w_old.shape[0])
    for i in range(w_old.shape[0]):
        work = 0.0
        for j in range(2):
            mean = 0.5 * (w_old[i, j] + w_new[i, j])
            accel = ((w_new[i, 0] - w_old[i, 0]) * inertia[j, 0] + (w_new[i, 1] - w_old[i, 1]) * inertia[j, 1]) / dt
            tau = np.minimum(np.maximum(accel + damping * mean + rolling * np.sign(mean), -max_torque), max_torque)
            work = abs(tau * mean) * dt if j == 0 else work + abs(tau * mean) * dt
        out[i] = work
    return out


def drive_model(model, root_body: int, wheel_dofs: np.ndarray, wheel_radius: float, track: float,  # noqa: ANN001
                max_torque: float) -> DriveModel:
    """The drive model of one robot (all robots are built alike) from MuJoCo's compiled ``model``."""
    bodies = [b for b in range(model.nbody) if _under(model, b, root_body)]
    mass = float(sum(model.body_mass[b] for b in bodies))
    yaw = 0.0
    for b in bodies:  # yaw inertia about the axle midpoint: own principal z plus the parallel-axis term
        com = _com_in_root(model, b, root_body)
        yaw += float(model.body_inertia[b][2] + model.body_mass[b] * (com[0] ** 2 + com[1] ** 2))
    r, half = wheel_radius, 0.5 * track
    lin, rot = mass * r * r / 4.0, yaw * r * r / (4.0 * half * half)
    dof = int(wheel_dofs[0])
    wheel = float(model.dof_armature[dof] + model.body_inertia[model.dof_bodyid[dof]][1])
    inertia = np.array([[lin + rot + wheel, lin - rot], [lin - rot, lin + rot + wheel]])
    share = _axle_share(model, bodies, root_body)
    geom = int(np.flatnonzero(model.geom_bodyid == model.dof_bodyid[dof])[0])
    rolling = float(model.geom_friction[geom][2] * mass * GRAVITY * share / 2.0)
    return DriveModel(inertia, float(model.dof_damping[dof]), rolling, float(max_torque))


def _under(model, body: int, root: int) -> bool:  # noqa: ANN001
    """Whether ``body`` is ``root`` or one of its descendants."""
    while body > 0:
        if body == root:
            return True
        body = int(model.body_parentid[body])
    return False


def _com_in_root(model, body: int, root: int) -> np.ndarray:  # noqa: ANN001
    """A body's centre of mass in the root body's frame (the robots' bodies are not rotated in it)."""
    pos = np.array(model.body_ipos[body], dtype=float)
    while body != root:
        pos = pos + model.body_pos[body]
        body = int(model.body_parentid[body])
    return pos


def _axle_share(model, bodies: list[int], root: int) -> float:  # noqa: ANN001
    """Share of the weight the wheels carry: the front caster takes the moment of the CoM ahead of the axle."""
    total = sum(model.body_mass[b] for b in bodies)
    x = sum(model.body_mass[b] * _com_in_root(model, b, root)[0] for b in bodies) / total
    casters = [g for g in range(model.ngeom) if model.geom_bodyid[g] == root and model.geom_type[g] == 2
               and model.geom_pos[g][0] > 0]
    if not casters:
        return 1.0
    cx = float(model.geom_pos[casters[0]][0])
    return float(np.clip(1.0 - x / cx, 0.0, 1.0))
