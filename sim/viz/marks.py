"""Marks added to a rendered MuJoCo scene: planned paths, goal targets and robot marks.

They are scene geoms (capsules via ``mjv_connector``, flat discs), so they are part of the
3D image, occluded and lit like the rest. Each robot's marks take its palette colour.
"""

from __future__ import annotations

from collections.abc import Mapping

import mujoco
import numpy as np

from epso.errors import InputError
from epso.palette import rgba01, robot_rgb
from epso.scenario.model import Scenario

MAX_PATH_SEGMENTS = 150
"""Per robot; longer paths are resampled (keeping their ends): each segment is a capsule, and
capsules are much of what a frame costs on llvmpipe (videos render hundreds of frames)."""
PATH_WIDTH_FRACTION = 0.004
"""Path line width as a fraction of the larger world side (0.4 m on the 100 m maps)."""
MIN_PATH_PX = 3.0
"""Top view: paths are at least this many pixels wide, so small snapshots still show them."""
GOAL_RADIUS_FRACTION = 0.012
"""Radius of goal targets and (top view) robot marks, as a fraction of the larger world side."""
MIN_MARK_PX = 4.0
ROBOT_MARK = 0.8
"""Top view: a robot's disc radius as a fraction of the goal target's, so the target's ring shows round it."""
PIN_HEIGHT = 0.05
"""Perspective view: height of the pin over each robot, as a fraction of the larger world side."""
FOLLOW_PATH_WIDTH = 0.3
FOLLOW_MARK_RADIUS = 1.5
"""Follow view: path width and goal radius as multiples of the robot radius."""
TOP_LIGHT_GAIN = 0.35 + 0.55 + 0.45 / np.sqrt(1.13)
"""How much brighter than its colour a face-up surface renders under sim.scene.build's lights (headlight
ambient + diffuse, the sun's diffuse at its angle): 1.32. Top-view marks are dimmed by it, so robot discs,
goals and paths show the palette's own colours (the colours of the labels and the recordings)."""
WHITE = np.array([1.0, 1.0, 1.0, 1.0], dtype=np.float32)
RIM = np.array([0.08, 0.08, 0.08, 1.0], dtype=np.float32)


def check_paths(scenario: Scenario, paths: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Robot name -> (N >= 2, 2) finite path, resampled to at most MAX_PATH_SEGMENTS segments."""
    names = [r.name for r in scenario.robots]
    out = {}
    for name, path in paths.items():
        if name not in names:
            raise InputError(f"paths: no robot {name!r} in scenario {scenario.name} (robots: {', '.join(names)})")
        arr = np.asarray(path, dtype=float)
        if arr.ndim != 2 or arr.shape[1] != 2 or len(arr) < 2 or not np.isfinite(arr).all():
            raise InputError(f"paths.{name}: need an (N >= 2, 2) array of finite points (got shape {arr.shape})")
        out[name] = _resample(arr, MAX_PATH_SEGMENTS)
    return out


def _resample(path: np.ndarray, max_segments: int) -> np.ndarray:
    """Keep at most max_segments + 1 points, evenly by index, always keeping both ends."""
    if len(path) <= max_segments + 1:
        return path
    keep = np.unique(np.linspace(0, len(path) - 1, max_segments + 1).round().astype(int))
    return path[keep]


def extra_geoms(scenario: Scenario, paths: Mapping[str, np.ndarray]) -> int:
    """How many geoms ``draw_marks`` may add (to size the MjvScene)."""
    return sum(len(p) for p in paths.values()) + 4 * len(scenario.robots)


def _add_geom(scn: mujoco.MjvScene) -> mujoco.MjvGeom:
    if scn.ngeom >= scn.maxgeom:
        raise RuntimeError("render scene is out of geoms")  # sized by extra_geoms, so a bug if reached
    g = scn.geoms[scn.ngeom]
    scn.ngeom += 1
    return g


def mark_sizes(scenario: Scenario, view: str, metres_per_px: float = 0.0) -> tuple[float, float]:
    """(path width, goal/robot mark radius) in metres for a view: top and perspective scale with
    the world (and top with the pixel size); a follow camera sees one robot close up, so its
    marks scale with the robot and never cover it."""
    size = max(scenario.world.width, scenario.world.height)
    radius = scenario.robot.radius
    width = max(PATH_WIDTH_FRACTION * size, MIN_PATH_PX * metres_per_px)
    mark = max(GOAL_RADIUS_FRACTION * size, 1.5 * radius, MIN_MARK_PX * metres_per_px)
    if view == "follow":
        width, mark = min(width, FOLLOW_PATH_WIDTH * radius), min(mark, FOLLOW_MARK_RADIUS * radius)
    return width, mark


def draw_marks(
    scn: mujoco.MjvScene,
    scenario: Scenario,
    poses: np.ndarray,
    paths: Mapping[str, np.ndarray],
    goals: bool,
    view: str,
    metres_per_px: float = 0.0,
) -> None:
    """Paths as capsule chains, goals as target discs, and robot marks (``view`` top or perspective).

    Top view: every mark lies above the tallest shelf, and each robot's disc (dark rim) lies above
    all paths and goal targets, so no other robot's goal ring hides it. Perspective: a disc and a
    short pin in the robot's colour stand at each robot (a 0.35 m robot is a dot on a 100 m map).
    Follow: paths lie flat on the floor, thin, and goals are small, so the robot stays in view.
    """
    top = view == "top"
    width, mark = mark_sizes(scenario, view, metres_per_px)
    tallest = max((o.height for o in scenario.all_obstacles), default=0.0)
    z = tallest + 0.05 if top else 0.5 * width  # top view: drawn above shelves, so cut corners show
    base = z + 0.5 * width + 0.01 if top else 0.01  # goal discs: above the path tubes from above
    for i, r in enumerate(scenario.robots):
        rgba = np.array(rgba01(robot_rgb(i)), dtype=np.float32)
        if top:
            rgba[:3] /= TOP_LIGHT_GAIN
        if r.name in paths:
            _path(scn, paths[r.name], z, width, rgba)
        if goals:  # a target: robot-coloured disc with a white centre
            _disc(scn, r.goal, base, mark, rgba)
            _disc(scn, r.goal, base + 0.02, 0.45 * mark, WHITE)
        if top:  # robots are a few pixels wide from above: a solid disc with a dark rim, above every mark
            _disc(scn, poses[i, :2], base + 0.04, ROBOT_MARK * mark + 1.5 * metres_per_px, RIM)
            _disc(scn, poses[i, :2], base + 0.06, ROBOT_MARK * mark, rgba)
        elif view == "perspective":
            _disc(scn, poses[i, :2], 0.015, 1.3 * mark, rgba)
            _pin(scn, poses[i, :2], PIN_HEIGHT * max(scenario.world.width, scenario.world.height), 0.35 * mark, rgba)


def _path(scn: mujoco.MjvScene, path: np.ndarray, z: float, width: float, rgba: np.ndarray) -> None:
    """A chain of capsules along ``path`` at height ``z``."""
    pts = np.column_stack([path, np.full(len(path), z)])
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        if np.allclose(a, b):
            continue
        g = _add_geom(scn)
        mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3), np.zeros(9), rgba)
        mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_CAPSULE, 0.5 * width, a, b)


def _pin(scn: mujoco.MjvScene, xy, height: float, radius: float, rgba: np.ndarray) -> None:  # noqa: ANN001
    """A vertical capsule from the floor to ``height`` at (x, y): a robot's marker in perspective views."""
    g = _add_geom(scn)
    mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3), np.zeros(9), rgba)
    mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_CAPSULE, radius, np.array([xy[0], xy[1], 0.0]),
                         np.array([xy[0], xy[1], height]))  # fmt: skip


def _disc(scn: mujoco.MjvScene, xy, z: float, radius: float, rgba: np.ndarray) -> None:  # noqa: ANN001
    """A flat, 2 cm thick disc of ``radius`` centred at (x, y, z)."""
    g = _add_geom(scn)
    pos = np.array([xy[0], xy[1], z])
    mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_CYLINDER, np.array([radius, 0.01, 0.0]), pos, np.eye(3).ravel(), rgba)
    g.specular = 0.0
