"""The IMU: a MuJoCo gyro sensor on each robot's chassis (added only when the realism settings fit one)."""

from __future__ import annotations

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
