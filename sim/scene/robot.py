"""The differential-drive robot: models/diffdrive.xml tuned from the scenario's ``robot:`` block.

``robot_spec(config)`` loads the MJCF, rewrites dimensions, masses and actuator limits from
``RobotConfig`` and adds the rangefinder fan. ``RobotGeometry`` is the single source of the
numbers the model actually uses (wheel radius and track for eq. 3.9, ray layout), and the
array helpers read all robots' planar state from MjData buffers at once (``ray_distances``, run
every tick, is a numba loop that the MuJoCo backend's compiled observe calls too).

Conventions: body origin = axle midpoint; yaw measured from world +x, counter-clockwise.
Rangefinder rays start on the chassis rim, so a reading is the gap from the robot's surface;
MuJoCo reports -1 for no hit and ``ray_distances`` maps readings beyond ``ray_range`` to -1
too: ``NO_HIT`` (-1) always means "nothing within range".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numba import njit

from epso.errors import ScenarioError
from epso.paths import MODELS_DIR
from epso.scenario.model import RobotConfig
from sim.scene.diffdrive import body_twist, quaternion_from_yaw, wheel_speeds, yaw_from_quaternion

DIFFDRIVE_XML = MODELS_DIR / "diffdrive.xml"
NO_HIT = -1.0
"""Ray reading meaning nothing within range (MuJoCo's own no-hit value)."""

WHEEL_WIDTH = 0.05
CHASSIS_BOTTOM = 0.04
"""Ground clearance of the chassis underside (m)."""
MIN_RAY_HEIGHT = 0.25
CHASSIS_ABOVE_RAYS = 0.09
WHEEL_MASS_FRACTION = 0.05
CASTER_RADIUS_FRACTION = 0.4
CASTER_X_FRACTION = 5.0 / 7.0
COM_X_FRACTION = 0.32
"""CoM ahead of the axle as a fraction of the caster's x: keeps weight on the caster."""
ANTI_TIP_GAP = 0.01
"""Height of the rear anti-tip caster above the floor (m): touches only when pitched back."""
MAX_ACCEL = 3.0
"""Forward acceleration (m/s^2) at the wheel torque limit: sets forcerange from mass."""
MIN_RADIUS = 0.15
MIN_TRACK = 0.2
MAX_WHEEL_TO_RADIUS = 0.75
"""The envelope in which the model is tested not to tip under random full-range wheel commands."""
SERVO_TIME_CONSTANT = 0.01
"""Velocity-servo time constant (s) at the robot's rolling inertia: sets kv."""
ARMATURE = 0.01


@dataclass(frozen=True)
class RobotGeometry:
    """The robot's dimensions and limits as built into the MuJoCo model (SI units)."""

    radius: float
    wheel_radius: float
    track: float
    mass: float
    max_speed: float
    max_wheel_speed: float
    max_wheel_torque: float
    kv: float
    ray_height: float
    ray_range: float
    chassis_top: float
    caster_radius: float
    caster_x: float

    def wheel_speeds(self, v: np.ndarray | float, omega: np.ndarray | float) -> np.ndarray:
        """Wheel rates (..., 2) = (left, right) in rad/s for body speed v and yaw rate omega
        (eq. 3.9 inverted, unsaturated; sim.scene.diffdrive)."""
        return wheel_speeds(np.asarray(v, dtype=float), np.asarray(omega, dtype=float), self.wheel_radius, self.track)

    def twist(self, wheels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Body speed and yaw rate from wheel rates (..., 2) = (left, right) (eq. 3.9; sim.scene.diffdrive)."""
        return body_twist(np.asarray(wheels, dtype=float), self.wheel_radius, self.track)


@dataclass(frozen=True)
class RayLayout:
    """The rangefinder fan in the robot frame: one angle (rad, 0 = ahead, CCW) and sector per ray.

    Sector 0 is the right-most (clockwise-most); with 3 sectors they are right, front, left.
    Rays sit at the centres of equal slices of their sector, ray k of sector s at index
    ``s * rays_per_sector + k``.
    """

    angles: np.ndarray
    sectors: np.ndarray
    n_sectors: int
    ray_range: float

    @property
    def n_rays(self) -> int:
        return len(self.angles)


def robot_geometry(config: RobotConfig) -> RobotGeometry:
    """Derive every model dimension and limit from the scenario's robot block.

    ScenarioError for a block outside the envelope the model is tested in (such a robot tips).
    """
    check_buildable(config)
    r = config.wheel_radius
    ray_height = max(MIN_RAY_HEIGHT, 2.0 * r + 0.05)
    max_torque = MAX_ACCEL * config.mass * r / 2.0
    kv = (config.mass * r * r / 4.0 + ARMATURE) / SERVO_TIME_CONSTANT
    return RobotGeometry(
        radius=config.radius,
        wheel_radius=r,
        track=config.track,
        mass=config.mass,
        max_speed=config.max_speed,
        max_wheel_speed=config.max_speed / r,
        max_wheel_torque=max_torque,
        kv=kv,
        ray_height=ray_height,
        ray_range=config.ray_range,
        chassis_top=ray_height + CHASSIS_ABOVE_RAYS,
        caster_radius=CASTER_RADIUS_FRACTION * r,
        caster_x=CASTER_X_FRACTION * config.radius,
    )


def check_buildable(config: RobotConfig) -> None:
    """Reject robot blocks the MuJoCo model cannot stand on (tested envelope; see MIN_RADIUS)."""
    if config.radius < MIN_RADIUS:
        raise ScenarioError(
            f"robot.radius: the MuJoCo robot model needs at least {MIN_RADIUS} m (got {config.radius})"
        )
    if config.track < MIN_TRACK:
        raise ScenarioError(
            f"robot.track: the MuJoCo robot model needs at least {MIN_TRACK} m or it tips in turns "
            f"(got {config.track})"
        )
    if config.wheel_radius > MAX_WHEEL_TO_RADIUS * config.radius:
        raise ScenarioError(
            f"robot.wheel_radius: at most {MAX_WHEEL_TO_RADIUS} x radius = "
            f"{MAX_WHEEL_TO_RADIUS * config.radius:g} m, or the robot tips (got {config.wheel_radius})"
        )


def ray_layout(config: RobotConfig) -> RayLayout:
    """Ray angles and sectors: ``sectors`` slices of ``sector_deg`` centred on the heading."""
    n, s = config.rays_per_sector, config.sectors
    width = math.radians(config.sector_deg)
    start = -0.5 * s * width
    sector = np.repeat(np.arange(s), n)
    slot = np.tile(np.arange(n), s)
    angles = start + sector * width + (slot + 0.5) * width / n
    return RayLayout(angles=angles, sectors=sector, n_sectors=s, ray_range=config.ray_range)


def ray_name(k: int) -> str:
    """Name of ray k's site and rangefinder inside the robot spec (before the robot prefix)."""
    return f"ray{k:02d}"


def robot_spec(
    config: RobotConfig | None = None,
    *,
    with_rays: bool = True,
    rgba: tuple[float, float, float, float] | None = None,
) -> mujoco.MjSpec:
    """A fresh MjSpec of the robot with ``config`` applied (and the ray fan unless ``with_rays=False``)."""
    config = config or RobotConfig()
    spec = mujoco.MjSpec.from_file(str(DIFFDRIVE_XML))
    geo = robot_geometry(config)
    _apply_geometry(spec, geo)
    if rgba is not None:
        spec.geom("chassis").rgba = list(rgba)
    if with_rays:
        _add_rays(spec, geo, ray_layout(config))
    return spec


def _apply_geometry(spec: mujoco.MjSpec, geo: RobotGeometry) -> None:
    """Rewrite the XML's default dimensions, masses and actuator limits with ``geo``."""
    r = geo.wheel_radius
    wheel_mass = WHEEL_MASS_FRACTION * geo.mass
    chassis_mass = geo.mass - 2 * wheel_mass
    half_h = 0.5 * (geo.chassis_top - CHASSIS_BOTTOM)
    zc = 0.5 * (geo.chassis_top + CHASSIS_BOTTOM) - r  # chassis centre relative to the axle

    base = spec.body("base")
    base.pos = [0.0, 0.0, r]
    base.mass = chassis_mass
    base.ipos = [COM_X_FRACTION * geo.caster_x, 0.0, zc]
    ixx = chassis_mass * (3 * geo.radius**2 + (2 * half_h) ** 2) / 12.0
    base.inertia = [ixx, ixx, 0.5 * chassis_mass * geo.radius**2]

    chassis = spec.geom("chassis")
    chassis.size = [geo.radius, half_h, 0.0]
    chassis.pos = [0.0, 0.0, zc]
    caster = spec.geom("caster")
    caster.size = [geo.caster_radius, 0.0, 0.0]
    caster.pos = [geo.caster_x, 0.0, geo.caster_radius - r]
    rear = spec.geom("rear_caster")
    rear.size = [geo.caster_radius, 0.0, 0.0]
    rear.pos = [-geo.caster_x, 0.0, geo.caster_radius - r + ANTI_TIP_GAP]
    marker = spec.geom("heading_marker")
    marker.pos = [0.63 * geo.radius, 0.0, geo.chassis_top - r]

    for side, sign in (("left", 1.0), ("right", -1.0)):
        spec.body(f"{side}_wheel").pos = [0.0, sign * 0.5 * geo.track, 0.0]
        wheel = spec.geom(f"{side}_wheel")
        wheel.size = [r, 0.5 * WHEEL_WIDTH, r]
        wheel.mass = wheel_mass
        spec.geom(f"{side}_wheel_visual").size = [r, 0.5 * WHEEL_WIDTH, 0.0]
        spec.joint(f"{side}_wheel").armature = ARMATURE
        act = spec.actuator(f"{side}_wheel")
        act.ctrlrange = [-geo.max_wheel_speed, geo.max_wheel_speed]
        act.forcerange = [-geo.max_wheel_torque, geo.max_wheel_torque]
        act.gainprm[0] = geo.kv
        act.biasprm[2] = -geo.kv


def _add_rays(spec: mujoco.MjSpec, geo: RobotGeometry, layout: RayLayout) -> None:
    """One site on the chassis rim (above the wheels) and one rangefinder per ray."""
    base = spec.body("base")
    z = geo.ray_height - geo.wheel_radius
    for k, a in enumerate(layout.angles):
        c, s = math.cos(a), math.sin(a)
        base.add_site(
            name=ray_name(k),
            pos=[geo.radius * c, geo.radius * s, z],
            zaxis=[c, s, 0.0],
            size=[0.01, 0.0, 0.0],
            rgba=[1.0, 0.2, 0.2, 0.5],
            group=4,
        )
        spec.add_sensor(
            name=ray_name(k),
            type=mujoco.mjtSensor.mjSENS_RANGEFINDER,
            objtype=mujoco.mjtObj.mjOBJ_SITE,
            objname=ray_name(k),
            intprm=[1, 0, 0],  # data="dist": one number per ray
        )


# --------------------------------------------------------------------------- state readers


def yaw_quat(yaw: float) -> list[float]:
    """MuJoCo quaternion (w, x, y, z) of a rotation by ``yaw`` about +z, as a list (for MjSpec)."""
    return [float(c) for c in quaternion_from_yaw(np.array([yaw]))[0]]


def planar_poses(qpos: np.ndarray, qpos_adr: np.ndarray) -> np.ndarray:
    """(R, 3) x, y, yaw of every robot from the free joints at ``qpos_adr`` (R,)."""
    q = qpos[np.asarray(qpos_adr)[:, None] + np.arange(7)]
    return np.column_stack([q[:, 0], q[:, 1], yaw_from_quaternion(q[:, 3:7])])


def planar_twists(
    qpos: np.ndarray, qvel: np.ndarray, qpos_adr: np.ndarray, qvel_adr: np.ndarray
) -> np.ndarray:
    """(R, 2) forward speed (m/s, along the heading) and yaw rate (rad/s) of every robot.

    A free joint's qvel holds the world-frame linear velocity then the body-frame angular
    velocity; the yaw rate is the body z rate (exact while the robot stays level).
    """
    yaw = planar_poses(qpos, qpos_adr)[:, 2]
    dof = np.asarray(qvel_adr)[:, None] + np.arange(6)
    v = qvel[dof]
    forward = v[:, 0] * np.cos(yaw) + v[:, 1] * np.sin(yaw)
    return np.column_stack([forward, v[:, 5]])


@njit(cache=True)
def ray_distances(sensordata: np.ndarray, rows: np.ndarray, ray_range: float) -> np.ndarray:
    """Readings (R, K) of the rangefinders at sensordata ``rows`` (R, K); NO_HIT where MuJoCo saw
    nothing (< 0) or beyond ray_range. Compiled: called every tick, also from the backend's kernel."""
    out = np.empty(rows.shape)
    for r in range(rows.shape[0]):
        for k in range(rows.shape[1]):
            d = sensordata[rows[r, k]]
            out[r, k] = NO_HIT if d < 0 or d > ray_range else d
    return out


@dataclass(frozen=True, eq=False)
class RayFrameIndex:
    """Flat indices of the ray sites' positions and z axes in MjData.site_xpos / site_xmat,
    so a tick gathers every ray frame with two ``take`` calls."""

    position: np.ndarray  # (R, K, 3) into site_xpos.reshape(-1)
    direction: np.ndarray  # (R, K, 3) into site_xmat.reshape(-1): the z column of each 3x3

    @classmethod
    def of(cls, site_ids: np.ndarray) -> RayFrameIndex:
        ids = np.asarray(site_ids, dtype=int)[..., None]
        return cls(ids * 3 + np.arange(3), ids * 9 + np.array([2, 5, 8]))

    def frames(self, site_xpos: np.ndarray, site_xmat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Ray origins and unit directions, both (R, K, 3)."""
        return site_xpos.reshape(-1).take(self.position), site_xmat.reshape(-1).take(self.direction)


def ray_frames(
    site_xpos: np.ndarray, site_xmat: np.ndarray, site_ids: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Ray origins and unit directions, both (R, K, 3), from the ray sites (R, K) (their z axes)."""
    return RayFrameIndex.of(site_ids).frames(site_xpos, site_xmat)
