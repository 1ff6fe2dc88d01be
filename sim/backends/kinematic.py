"""The kinematic twin backend: an ideal unicycle per robot driven by the same wheel commands.

Thesis eq. 3.9 integrated exactly over each control tick (sim.scene.diffdrive: constant wheel
speeds give a circular arc): no contacts, no slip, no actuator lag. The MuJoCo scene is used
only to cast the same rangefinder rays from the twin's poses (sim.backends.mujoco.MjView).
Touches are geometric overlaps; the energy is the wheels' ∫|τ·ω|dt from a drive model of the
same MuJoCo robot (sim.backends.drive_energy), the quantity the MuJoCo backend measures.
"""

from __future__ import annotations

import numpy as np

from sim.backends.base import Observation, TouchFn
from sim.backends.drive_energy import drive_model
from sim.backends.kinematic_kernel import place_quaternions, unicycle_into
from sim.backends.mujoco import MjView
from sim.backends.proximity import ContactGate, StaticField
from sim.backends.registry import register_backend
from sim.scene.build import Scene
from sim.scene.diffdrive import body_twist, yaw_from_quaternion


@register_backend("kinematic")
class KinematicBackend:
    """The ideal unicycle twin (see the module docstring); ``steps`` counts control ticks."""

    name = "kinematic"

    def __init__(self, scene: Scene, field: StaticField, substeps: int) -> None:
        self.view = view = MjView(scene)
        m, ix = view.model, view.index
        self.model, self.data = m, view.data
        R = self.n_robots = ix.n_robots
        self.dt = substeps * m.opt.timestep
        self.steps = 0
        self.sim_time = 0.0
        geo = self.geometry = ix.geometry
        self.gate = ContactGate(field, geo.radius, geo.max_speed, self.dt, R)
        q = view.free_joints()
        self.z0 = q[:, 2].copy()
        self.pose = np.column_stack([q[:, 0], q[:, 1], yaw_from_quaternion(q[:, 3:7])])
        self.v = np.zeros(R)
        self.w = np.zeros(R)
        self.energy_j = np.zeros(R)
        self.wheels = np.zeros((R, 2))
        self.drive = drive_model(m, int(ix.body[0]), ix.wheel_dof_adr[0], geo.wheel_radius, geo.track,
                                 geo.max_wheel_torque)
        self._place()

    def _place(self) -> None:
        """Put the twin's poses into the MuJoCo data and cast the rays from there."""
        q = np.zeros((self.n_robots, 7))
        place_quaternions(q, self.pose, self.z0)  # compiled, as the fused tick's (libm's cos/sin)
        self.q = q
        self.view.place(q)

    def observe(self) -> Observation:
        return Observation(self.pose, self.v, self.q, self.view.rays())

    def warning(self) -> str | None:
        return None

    def check_commands(self, wheels: np.ndarray) -> str | None:
        if np.count_nonzero(np.isfinite(wheels)) < wheels.size:
            return "NaN in the wheel commands"
        return None

    def advance(self, wheels: np.ndarray, touch: TouchFn, clearance: np.ndarray | None = None) -> np.ndarray | None:
        geo = self.geometry
        v, w = body_twist(wheels, geo.wheel_radius, geo.track)
        self.energy_j += self.drive.tick_work(self.wheels, wheels, self.dt)
        self.wheels = np.array(wheels, dtype=float)
        pose = self.pose.copy()
        unicycle_into(pose, v, w, self.dt)  # diffdrive.unicycle_step, compiled: the fused tick's arithmetic
        self.pose = pose
        self.v, self.w = v, w
        self.steps += 1
        self.sim_time = self.steps * self.dt
        self._place()
        if not self.gate.near(self.pose):
            return None
        return touch(self.gate.overlaps(self.pose), self.sim_time)

    def measured_wheel_rates(self, commanded: np.ndarray) -> np.ndarray:
        return commanded  # the twin's wheels turn exactly as commanded

    def ray_frames(self) -> tuple[np.ndarray, np.ndarray]:
        return self.view.ray_frames()

    def energy(self) -> np.ndarray:
        return self.energy_j
