"""Sensors a scene can fit to each chassis for sim.realism: a MuJoCo gyro (the IMU) and a localisation scanner
(a circle of rangefinders), only when the settings ask for them (the perfect robot's model is unchanged)."""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np

GYRO = "gyro"


def add_gyro(robot: mujoco.MjSpec) -> None:
    """A site at the axle midpoint and a gyro on it, in the robot spec (before its prefix)."""
    site = robot.body("base").add_site(name=GYRO, pos=[0.0, 0.0, 0.0], size=[0.01, 0.0, 0.0], group=4)
    robot.add_sensor(name=GYRO, type=mujoco.mjtSensor.mjSENS_GYRO, objtype=mujoco.mjtObj.mjOBJ_SITE,
                     objname=site.name)


def gyro_rows(model: mujoco.MjModel, robots: tuple[str, ...]) -> np.ndarray:
    """(R,) sensordata rows of each robot's gyro z component (the yaw rate in the chassis frame)."""
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, f"{n}/{GYRO}") for n in robots]
    return np.array([model.sensor_adr[i] + 2 for i in ids], dtype=int)


def lidar_angles(n: int) -> np.ndarray:
    """(n,) angles of the scanner's rays in the robot frame, a full circle from straight ahead."""
    return np.arange(n) * (2 * math.pi / n)


def add_lidar(robot: mujoco.MjSpec, n: int, radius: float, height: float) -> None:
    """``n`` rangefinders on the chassis rim at ``height`` above the axle, pointing outwards."""
    base = robot.body("base")
    for k, a in enumerate(lidar_angles(n)):
        c, s = math.cos(a), math.sin(a)
        name = f"lidar{k:03d}"
        base.add_site(name=name, pos=[radius * c, radius * s, height], zaxis=[c, s, 0.0], size=[0.01, 0.0, 0.0],
                      group=4)
        robot.add_sensor(name=name, type=mujoco.mjtSensor.mjSENS_RANGEFINDER, objtype=mujoco.mjtObj.mjOBJ_SITE,
                         objname=name, intprm=[1, 0, 0])


def lidar_rows(model: mujoco.MjModel, robots: tuple[str, ...], n: int) -> np.ndarray:
    """(R, n) sensordata rows of each robot's scanner."""
    S = mujoco.mjtObj.mjOBJ_SENSOR
    return np.array([[model.sensor_adr[mujoco.mj_name2id(model, S, f"{r}/lidar{k:03d}")] for k in range(n)]
                     for r in robots], dtype=int).reshape(len(robots), n)


def fit_sensors(robot: mujoco.MjSpec, geo: Any, gyro: bool, lidar_rays: int) -> None:
    """The sensors the settings ask for, on one robot spec (nothing when neither is asked for)."""
    if gyro:
        add_gyro(robot)
    if lidar_rays:
        add_lidar(robot, lidar_rays, geo.radius, geo.ray_height - geo.wheel_radius)


def sensor_rows(model: mujoco.MjModel, robots: tuple[str, ...], gyro: bool, lidar_rays: int) -> dict[str, Any]:
    """SceneIndex fields ``gyro_rows`` / ``lidar_rows`` of the sensors ``fit_sensors`` added."""
    out: dict[str, Any] = {}
    if gyro:
        out["gyro_rows"] = gyro_rows(model, robots)
    if lidar_rays:
        out["lidar_rows"] = lidar_rows(model, robots, lidar_rays)
    return out
