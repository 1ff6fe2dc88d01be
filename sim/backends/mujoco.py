"""The MuJoCo backend: the only module that knows MjData's layout.

``MjView`` reads the robots' free joints and rangefinders out of MjData and places poses
into it (the kinematic twin casts its rays through it). ``MujocoBackend`` steps the scene:
wheel commands go to the velocity actuators, then one compiled call
(sim.backends.mujoco_kernel) runs the tick's ``substeps`` mj_step calls with the rangefinders
computed only on the last one (mjDSBL_SENSOR on the others: nothing reads them in between)
and writes the actuator power τ·ω of every substep into a preallocated buffer, summed into
∫|τ·ω|dt every ENERGY_BATCH_TICKS ticks. Only in ticks where the ContactGate says a touch is
possible ("near" ticks) does the kernel also turn each substep's contact list into touch
flags, which are then fed to the monitor in substep order.
"""

from __future__ import annotations

import mujoco
import numpy as np

from sim.backends.base import Observation, TouchFn
from sim.backends.mujoco_kernel import StepViews, observe_state, substeps_far, substeps_near
from sim.backends.proximity import ContactGate, StaticField
from sim.backends.registry import register_backend
from sim.scene.build import GEOM_SHELF, GEOM_WALL, Scene
from sim.scene.robot import RayFrameIndex, ray_distances

ENERGY_BATCH_TICKS = 25
"""Ticks of per-substep actuator power buffered before they are summed into the energy."""
PHYSICS_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADCTRL,
    mujoco.mjtWarning.mjWARN_CONTACTFULL,
    mujoco.mjtWarning.mjWARN_CNSTRFULL,
)
"""MuJoCo warnings after which a trial is ``unstable``."""


class MjView:
    """Fresh MjData of a scene with the flat indices every tick reads through."""

    def __init__(self, scene: Scene) -> None:
        m, d, ix = scene.model, scene.make_data(), scene.index
        self.model, self.data, self.index = m, d, ix
        self.n_robots = ix.n_robots
        self.qidx = ix.qpos_adr[:, None] + np.arange(7)
        self.qpos, self.qvel, self.ctrl, self.sensordata = d.qpos, d.qvel, d.ctrl, d.sensordata
        self.ray_rows, self.ray_range = ix.ray_rows, ix.ray_range
        self.frame_index = RayFrameIndex.of(ix.ray_site)
        self.site_xpos, self.site_xmat = d.site_xpos, d.site_xmat

    def free_joints(self) -> np.ndarray:
        """(R, 7) free-joint rows: position, then the (w, x, y, z) quaternion."""
        return self.qpos.take(self.qidx)

    def rays(self) -> np.ndarray:
        """(R, K) rangefinder readings, -1 where nothing is within range."""
        return ray_distances(self.sensordata, self.ray_rows, self.ray_range)

    def ray_frames(self) -> tuple[np.ndarray, np.ndarray]:
        """Ray origins and unit directions (R, K, 3) as of the last kinematics."""
        return self.frame_index.frames(self.site_xpos, self.site_xmat)

    def place(self, q: np.ndarray) -> None:
        """Put the free joints at ``q`` (R, 7) and recompute kinematics and the rangefinders."""
        self.qpos[self.qidx] = q
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_sensorPos(self.model, self.data)


@register_backend("mujoco")
class MujocoBackend:
    """MuJoCo contact dynamics (see the module docstring)."""

    name = "mujoco"

    def __init__(self, scene: Scene, field: StaticField, substeps: int) -> None:
        self.view = view = MjView(scene)
        m, d, ix = view.model, view.data, view.index
        self.model, self.data = m, d
        R = self.n_robots = ix.n_robots
        self.substeps = substeps
        self.timestep = float(m.opt.timestep)
        self.dt = substeps * m.opt.timestep
        self.steps = 0
        self.sim_time = 0.0
        geo = ix.geometry
        self.gate = ContactGate(field, geo.radius, geo.max_speed, self.dt, R)
        self.pose = np.zeros((R, 3))
        self.flags = int(m.opt.disableflags)
        self.flags_nosensor = self.flags | int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
        self.warn_ids = np.array([int(w) for w in PHYSICS_WARNINGS])
        self.warn_number = d.warning.number
        kinds = ix.geom_kind
        self.geom_static = (kinds == GEOM_SHELF) | (kinds == GEOM_WALL)
        self.geom_robot = ix.geom_robot
        self.touching = np.zeros((substeps, R, 2), bool)
        """Touch flags (R, 2) after each substep of the last near tick."""
        self.touched = np.zeros(substeps, bool)
        """Whether any flag of ``touching[k]`` is set."""
        self.step_views = StepViews.of(m, d)
        act = ix.actuator
        self.act_flat = act.ravel()
        self.act_robot = np.zeros(m.nu, dtype=int)
        self.act_robot[self.act_flat] = np.repeat(np.arange(R), act.shape[1])
        self.wheel_dof = ix.wheel_dof_adr
        self._energy_buffers(m.nu)

    def _energy_buffers(self, nu: int) -> None:
        self.energy_sum = np.zeros(nu)
        self.power = np.zeros((ENERGY_BATCH_TICKS * self.substeps, nu))
        """|τ·ω| of every substep of the last ticks, summed into ``energy_sum`` every ENERGY_BATCH_TICKS."""
        self.power_tick = 0

    # ------------------------------------------------------------------ the protocol

    def observe(self) -> Observation:
        v, ix = self.view, self.view.index
        pose, speed, q, rays = observe_state(v.qpos, v.qvel, ix.qpos_adr, ix.qvel_adr, v.sensordata, v.ray_rows,
                                             v.ray_range)
        self.pose = pose
        return Observation(pose, speed, q, rays)

    def warning(self) -> str | None:
        if np.count_nonzero(self.warn_number):  # any warning at all: which?
            n = self.warn_number.take(self.warn_ids)
            if np.count_nonzero(n):
                return f"MuJoCo warning {PHYSICS_WARNINGS[int(np.flatnonzero(n)[0])].name}"
        return None

    def check_commands(self, wheels: np.ndarray) -> str | None:
        return None  # MuJoCo reports bad controls itself (mjWARN_BADCTRL, seen by warning())

    def advance(self, wheels: np.ndarray, touch: TouchFn, clearance: np.ndarray | None = None) -> np.ndarray | None:
        self.view.ctrl.put(self.act_flat, wheels)
        v, n = self.step_views, self.substeps
        row0 = self.power_tick * n
        if not self.gate.near(self.pose, clearance):
            substeps_far(v.model, v.data, v.disableflags, self.flags, self.flags_nosensor, v.force, v.velocity,
                         self.power, row0, n)
            began = None
        else:
            substeps_near(v.model, v.data, v.disableflags, self.flags, self.flags_nosensor, v.force, v.velocity,
                          self.power, row0, n, v.ncon, v.contacts, v.geom_col, self.geom_robot, self.geom_static,
                          self.touching, self.touched)
            began = self._feed_touches(touch)
        self.power_tick += 1
        if self.power_tick == ENERGY_BATCH_TICKS:
            self._sum_energy()
        self.steps += n
        self.sim_time = self.steps * self.timestep
        return began

    def measured_wheel_rates(self, commanded: np.ndarray) -> np.ndarray:
        return self.view.qvel.take(self.wheel_dof)

    def ray_frames(self) -> tuple[np.ndarray, np.ndarray]:
        return self.view.ray_frames()

    def energy(self) -> np.ndarray:
        self._sum_energy()
        return np.bincount(self.act_robot, weights=self.energy_sum, minlength=self.n_robots)

    # ------------------------------------------------------------------ stepping

    def _sum_energy(self) -> None:
        """Add the buffered ticks' ∫|τ·ω|dt to ``energy_sum`` and empty the buffer."""
        n = self.power_tick * self.substeps
        self.energy_sum += np.abs(self.power[:n]).sum(axis=0) * self.timestep
        self.power_tick = 0

    def _feed_touches(self, touch: TouchFn) -> np.ndarray:
        """Feed the near tick's touch flags to ``touch`` in substep order; the touches that began.

        Substeps without any flag are skipped: all-false flags begin nothing and change no state
        of the monitor's debouncer (sim.backends.base.TouchFn)."""
        began = np.zeros((self.n_robots, 2), bool)
        h = self.timestep
        for k in np.flatnonzero(self.touched).tolist():
            began |= touch(self.touching[k].copy(), self.sim_time + (k + 1) * h)
        return began
