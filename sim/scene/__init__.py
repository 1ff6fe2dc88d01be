"""The MuJoCo world of a scenario: the scene, its cameras, the robot model and its kinematics.

Owns: ``build`` (``build_scene``: floor, walls, shelves, robots; the ``SceneIndex`` name map a
trial reads all robots through), ``cameras`` (the ``top`` and ``perspective`` cameras and the
top view's pixel mapping), ``robot`` (models/diffdrive.xml tuned from the scenario's robot block,
its rangefinders) and ``diffdrive`` (eq. 3.9 and planar poses, the one home of the kinematics).
May import epso.scenario, epso.errors, epso.palette, epso.paths, mujoco, numba and numpy; never
sim.trial, sim.backends or sim.viz.

    from sim.scene import build_scene
    scene = build_scene(load_scenario("thesis-env1"))
"""

from sim.scene.build import (
    DEFAULT_TIMESTEP,
    GEOM_FLOOR,
    GEOM_OTHER,
    GEOM_ROBOT,
    GEOM_SHELF,
    GEOM_WALL,
    MAX_TIMESTEP,
    Scene,
    SceneIndex,
    build_scene,
)
from sim.scene.cameras import OFFSCREEN_SIZE, top_camera_fovy, top_view_pixels
from sim.scene.diffdrive import body_twist, quaternion_from_yaw, wheel_speeds, yaw_from_quaternion
from sim.scene.robot import RobotGeometry, check_buildable, ray_layout, robot_geometry

__all__ = [
    "DEFAULT_TIMESTEP", "GEOM_FLOOR", "GEOM_OTHER", "GEOM_ROBOT", "GEOM_SHELF", "GEOM_WALL", "MAX_TIMESTEP",
    "OFFSCREEN_SIZE", "RobotGeometry", "Scene", "SceneIndex", "body_twist", "build_scene", "check_buildable",
    "quaternion_from_yaw", "ray_layout", "robot_geometry", "top_camera_fovy", "top_view_pixels", "wheel_speeds",
    "yaw_from_quaternion",
]  # fmt: skip
