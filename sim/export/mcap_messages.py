"""Foxglove messages (protobuf, foxglove-schemas-protobuf) for a trial: the static scene, the robots'
frames and poses, their rangefinder scans, events; plus the JSON channels' schemas.

Frames: ``world`` (the map, x right, y up, z up, metres; docs/design.md) and one frame per robot
(its name), moved by ``/tf``. Times are simulated time in nanoseconds from the trial's start.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.CubePrimitive_pb2 import CubePrimitive
from foxglove_schemas_protobuf.CylinderPrimitive_pb2 import CylinderPrimitive
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.LaserScan_pb2 import LaserScan
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.Point3_pb2 import Point3
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.PosesInFrame_pb2 import PosesInFrame
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf.timestamp_pb2 import Timestamp

from epso.palette import FLOOR_RGB, rgba01, robot_rgb
from epso.scenario import wall_boxes
from sim.scene import ray_layout, robot_geometry

WORLD = "world"
LEVELS = {"DEBUG": Log.DEBUG, "INFO": Log.INFO, "WARN": Log.WARNING, "WARNING": Log.WARNING, "ERROR": Log.ERROR}
METRICS_SCHEMA = {"type": "object", "title": "epso-sim metrics", "description": "per robot scalars of one tick",
                  "additionalProperties": {"type": "object", "additionalProperties": {"type": "number"}}}
RESULT_SCHEMA = {"type": "object", "title": "epso-sim result", "description": "the trial result JSON (docs/design.md)"}


def ns(t: float) -> int:
    """Simulated seconds as integer nanoseconds."""
    return int(round(float(t) * 1e9))


def stamp(t_ns: int) -> Timestamp:
    """A protobuf Timestamp at ``t_ns``."""
    return Timestamp(seconds=t_ns // 1_000_000_000, nanos=t_ns % 1_000_000_000)


def _color(rgb: Any, a: float = 1.0) -> Color:
    r, g, b = (float(c) for c in rgb[:3])
    return Color(r=r, g=g, b=b, a=a)


def _pose(x: float, y: float, z: float, q_wxyz: Any = (1.0, 0.0, 0.0, 0.0)) -> Pose:
    w, qx, qy, qz = (float(v) for v in q_wxyz)
    return Pose(position=Vector3(x=float(x), y=float(y), z=float(z)), orientation=Quaternion(x=qx, y=qy, z=qz, w=w))


def _line(points: Any, rgb: Any, width: float, z: float) -> LinePrimitive:
    pts = [Point3(x=float(p[0]), y=float(p[1]), z=z) for p in np.asarray(points, float).reshape(-1, 2)]
    return LinePrimitive(type=LinePrimitive.LINE_STRIP, pose=_pose(0, 0, 0), thickness=width, scale_invariant=False,
                         points=pts, color=_color(rgb))


def scene_update(scenario: Any, plan_dicts: list[dict[str, Any]] | None, t_ns: int = 0) -> SceneUpdate:
    """The map (floor, shelves, walls), each robot's body (locked to its frame), planned and smoothed paths, goal."""
    ts, world = stamp(t_ns), scenario.world
    grey, shelf = rgba01(FLOOR_RGB[0]), (0.55, 0.45, 0.35)
    floor = SceneEntity(timestamp=ts, frame_id=WORLD, id="floor", cubes=[CubePrimitive(
        pose=_pose(world.width / 2, world.height / 2, -0.01), size=Vector3(x=world.width, y=world.height, z=0.02),
        color=_color(grey))])
    cubes, cylinders = [], []
    for ob in (*scenario.obstacles, *wall_boxes(world)):
        h = float(getattr(ob, "height", 2.0))
        if ob.kind == "box":
            (x0, y0), (x1, y1) = ob.min, ob.max
            cubes.append(CubePrimitive(pose=_pose((x0 + x1) / 2, (y0 + y1) / 2, h / 2),
                                       size=Vector3(x=x1 - x0, y=y1 - y0, z=h), color=_color(shelf)))
        else:
            d = 2 * float(ob.radius)
            cylinders.append(CylinderPrimitive(pose=_pose(ob.center[0], ob.center[1], h / 2),
                                               size=Vector3(x=d, y=d, z=h), bottom_scale=1, top_scale=1,
                                               color=_color(shelf)))
    entities = [floor, SceneEntity(timestamp=ts, frame_id=WORLD, id="shelves", cubes=cubes, cylinders=cylinders)]
    geo = robot_geometry(scenario.robot)
    for i, r in enumerate(scenario.robots):
        rgb = rgba01(robot_rgb(i))
        d, h = 2 * geo.radius, geo.chassis_top
        entities.append(SceneEntity(timestamp=ts, frame_id=r.name, id=f"{r.name}/body", frame_locked=True,
                                    cylinders=[CylinderPrimitive(pose=_pose(0, 0, h / 2), size=Vector3(x=d, y=d, z=h),
                                                                 bottom_scale=1, top_scale=1, color=_color(rgb, 0.9))]))
        lines = []
        if plan_dicts:
            p = plan_dicts[i]
            lines.append(_line(p.get("waypoints") or p.get("path") or [r.start], rgb, 0.05, 0.02))
            lines.append(_line(p.get("path") or [r.start], rgb, 0.12, 0.03))
        entities.append(SceneEntity(timestamp=ts, frame_id=WORLD, id=f"{r.name}/plan", lines=lines, spheres=[
            SpherePrimitive(pose=_pose(r.goal[0], r.goal[1], 0.2), size=Vector3(x=0.4, y=0.4, z=0.4),
                            color=_color(rgb))]))
    return SceneUpdate(entities=entities)


def transforms(names: list[str], positions: np.ndarray, quats: np.ndarray, t_ns: int) -> FrameTransforms:
    """``world`` -> each robot's frame (positions (R, 3), quaternions wxyz (R, 4))."""
    ts = stamp(t_ns)
    return FrameTransforms(transforms=[FrameTransform(
        timestamp=ts, parent_frame_id=WORLD, child_frame_id=n,
        translation=Vector3(x=float(p[0]), y=float(p[1]), z=float(p[2])),
        rotation=Quaternion(w=float(q[0]), x=float(q[1]), y=float(q[2]), z=float(q[3])))
        for n, p, q in zip(names, positions, quats, strict=True)])


def poses(positions: np.ndarray, quats: np.ndarray, t_ns: int) -> PosesInFrame:
    """Every robot's pose in ``world`` (scenario order)."""
    return PosesInFrame(timestamp=stamp(t_ns), frame_id=WORLD,
                        poses=[_pose(p[0], p[1], p[2], q) for p, q in zip(positions, quats, strict=True)])


def yaw_poses(xy_yaw: np.ndarray, t_ns: int, z: float = 0.0) -> PosesInFrame:
    """Poses (x, y, yaw) (N, 3) in ``world``: a realism trial's estimated robot poses."""
    half = 0.5 * np.asarray(xy_yaw, float)[:, 2]
    return PosesInFrame(timestamp=stamp(t_ns), frame_id=WORLD, poses=[
        _pose(p[0], p[1], z, (np.cos(h), 0.0, 0.0, np.sin(h))) for p, h in zip(xy_yaw, half, strict=True)])


def actors_update(actors: Any, positions: np.ndarray, yaw: np.ndarray, rgbs: list[Any], t_ns: int) -> SceneUpdate:
    """Each actor (A, 2) at its heading, one entity per actor replaced every tick: a box for a vehicle, a
    cylinder for a person, in its colour."""
    ts, entities = stamp(t_ns), []
    for a, (x, y), h, rgb in zip(actors, positions, yaw, rgbs, strict=False):
        b, q = a.body, (np.cos(0.5 * h), 0.0, 0.0, np.sin(0.5 * h))
        pose = _pose(x, y, 0.5 * b.height, q)
        if b.is_box:
            shape = {"cubes": [CubePrimitive(pose=pose, size=Vector3(x=b.length, y=b.width, z=b.height),
                                             color=_color(rgb))]}
        else:
            d = 2 * float(b.radius)
            shape = {"cylinders": [CylinderPrimitive(pose=pose, size=Vector3(x=d, y=d, z=b.height), bottom_scale=1,
                                                     top_scale=1, color=_color(rgb))]}
        entities.append(SceneEntity(timestamp=ts, frame_id=WORLD, id=f"actor/{a.name}", **shape))
    return SceneUpdate(entities=entities)


def scan_geometry(scenario: Any) -> tuple[float, float, float, float]:
    """(start_angle, end_angle, rim radius, ray height) of the rangefinder fan, evenly spaced (sim.scene.ray_layout)."""
    lay, geo = ray_layout(scenario.robot), robot_geometry(scenario.robot)
    return float(lay.angles[0]), float(lay.angles[-1]), float(geo.radius), float(geo.ray_height)


def scan(name: str, fan: tuple[float, float, float, float], distances: np.ndarray, t_ns: int) -> LaserScan:
    """One robot's rays as a LaserScan in its frame: ranges from the centre (rim + reading), inf for no hit."""
    start, end, rim, height = fan
    d = np.asarray(distances, float)
    ranges = np.where(d < 0, np.inf, d + rim)
    return LaserScan(timestamp=stamp(t_ns), frame_id=name, pose=_pose(0, 0, height), start_angle=start,
                     end_angle=end, ranges=ranges.tolist())


def log(text: str, level: str, t_ns: int) -> Log:
    """An event line (goal reached, avoidance on/off, contact, status)."""
    return Log(timestamp=stamp(t_ns), level=LEVELS.get(str(level).upper(), Log.INFO), message=str(text),
               name="epso-sim")
