"""Marks added to a rendered MuJoCo scene: planned paths, goal targets and top-view robot discs.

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
    return sum(len(p) for p in paths.values()) + 3 * len(scenario.robots)


def _add_geom(scn: mujoco.MjvScene) -> mujoco.MjvGeom:
    if scn.ngeom >= scn.maxgeom:
        raise RuntimeError("render scene is out of geoms")  # sized by extra_geoms, so a bug if reached
    g = scn.geoms[scn.ngeom]
    scn.ngeom += 1
    return g


def draw_marks(
    scn: mujoco.MjvScene,
    scenario: Scenario,
    poses: np.ndarray,
    paths: Mapping[str, np.ndarray],
    goals: bool,
    top: bool,
    metres_per_px: float = 0.0,
) -> None:
    """Paths as capsule chains, goals as target discs and (top view) robot position discs."""
    size = max(scenario.world.width, scenario.world.height)
    width = max(PATH_WIDTH_FRACTION * size, MIN_PATH_PX * metres_per_px)
    mark = max(GOAL_RADIUS_FRACTION * size, 1.5 * scenario.robot.radius, MIN_MARK_PX * metres_per_px)
    tallest = max((o.height for o in scenario.all_obstacles), default=0.0)
    z = tallest + 0.05 if top else 0.5 * width  # top view: drawn above shelves, so cut corners show
    for i, r in enumerate(scenario.robots):
        rgba = np.array(rgba01(robot_rgb(i)), dtype=np.float32)
        if r.name in paths:
            p = paths[r.name]
            pts = np.column_stack([p, np.full(len(p), z)])
            for a, b in zip(pts[:-1], pts[1:], strict=True):
                if np.allclose(a, b):
                    continue
                g = _add_geom(scn)
                mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3), np.zeros(9), rgba)
                mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_CAPSULE, 0.5 * width, a, b)
        if goals:  # a target: robot-coloured disc with a white centre
            base = z + 0.02 if top else 0.02
            _disc(scn, r.goal, base, mark, rgba)
            _disc(scn, r.goal, base + 0.02, 0.45 * mark, np.array([1.0, 1.0, 1.0, 1.0], dtype=np.float32))
        if top:  # robots are a few pixels wide from above: mark where each one is
            _disc(scn, poses[i, :2], z + 0.01, mark, rgba * np.array([1, 1, 1, 0.45], dtype=np.float32))


def _disc(scn: mujoco.MjvScene, xy, z: float, radius: float, rgba: np.ndarray) -> None:  # noqa: ANN001
    """A flat, 2 cm thick disc of ``radius`` centred at (x, y, z)."""
    g = _add_geom(scn)
    pos = np.array([xy[0], xy[1], z])
    mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_CYLINDER, np.array([radius, 0.01, 0.0]), pos, np.eye(3).ravel(), rgba)
