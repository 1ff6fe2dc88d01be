"""Offscreen snapshots of a scenario's MuJoCo scene as PNG, with planned paths drawn into the scene.

``render_image`` returns an (H, W, 3) uint8 array; ``render_snapshot`` writes it as PNG
(Pillow). Two cameras: ``top`` (orthographic, straight down, the whole world in frame, world
+y up in the image; ``top_view_pixels`` maps world points to its pixels) and ``perspective``.
Paths and goals are added as scene geoms (capsules via ``mjv_connector``, goal discs), so the
overlay is part of the rendered 3D image, occluded and lit like the rest.

Headless: MuJoCo picks its GL backend when first imported; ``sim/__init__`` sets
``MUJOCO_GL=egl`` when no ``DISPLAY`` is present and the user has not chosen a backend, and
``_gl_context_class`` still picks EGL if mujoco was imported earlier and chose GLFW. EGL
renders on the CPU with Mesa (llvmpipe).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

import mujoco
import numpy as np
from PIL import Image

from epso.errors import InputError
from epso.palette import rgba01, robot_rgb
from epso.scenario import Scenario, load_scenario
from sim.scene import Scene, build_scene, top_camera_fovy

CAMERAS = ("top", "perspective")
DEFAULT_SIZE = (1280, 960)
MAX_SIDE = 4096
MAX_PATH_SEGMENTS = 600
"""Per robot; longer paths are resampled (keeping their ends) to bound the scene's geoms."""
PATH_WIDTH_FRACTION = 0.004
"""Path line width as a fraction of the larger world side (0.4 m on the 100 m maps)."""
MIN_PATH_PX = 3.0
"""Top view: paths are at least this many pixels wide, so small snapshots still show them."""
GOAL_RADIUS_FRACTION = 0.012
"""Radius of goal targets and (top view) robot marks, as a fraction of the larger world side."""
MIN_MARK_PX = 4.0


def render_image(
    scenario: Scenario | Scene | str,
    *,
    camera: str = "top",
    width: int = DEFAULT_SIZE[0],
    height: int = DEFAULT_SIZE[1],
    paths: Mapping[str, np.ndarray] | None = None,
    goals: bool | None = None,
    time: float | None = None,
    data: mujoco.MjData | None = None,
) -> np.ndarray:
    """Render one view of the scenario's scene to an (height, width, 3) uint8 image.

    ``paths`` maps robot name -> (N, 2) world path to draw in that robot's colour; ``goals``
    draws each robot's goal disc (default: when paths are given). ``time`` > 0 first simulates
    that many seconds with every wheel held still (no controller: the robots stand where they
    start), otherwise the robots are shown at their start poses. Pass a ``Scene`` and its
    ``data`` to render a running simulation's current state instead (``time`` must be unset).
    Rendering sets the model's offscreen size and top-camera extent to fit the image.
    """
    scene = scenario if isinstance(scenario, Scene) else build_scene(load_scenario(scenario), with_rays=False)
    _check_view(camera, width, height, time)
    model = scene.model
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
    model.vis.global_.offheight = max(model.vis.global_.offheight, height)
    cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
    if camera == "top":
        model.cam_fovy[cam_id] = top_camera_fovy(scene.scenario, width / height)
    if data is not None:
        if not isinstance(scenario, Scene) or time:
            raise InputError("data: pass it with the Scene it belongs to, and without time")
    else:
        data = scene.make_data()
        for _ in range(round((time or 0.0) / model.opt.timestep)):
            mujoco.mj_step(model, data)
    path_arrays = _check_paths(scene.scenario, paths or {})
    show_goals = bool(paths) if goals is None else goals
    n_extra = sum(min(len(p), MAX_PATH_SEGMENTS + 1) for p in path_arrays.values()) + 3 * len(scene.scenario.robots)
    gl = _gl_context_class()(width, height)
    gl.make_current()
    ctx = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
    try:
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, ctx)
        scn = mujoco.MjvScene(model, maxgeom=model.ngeom + n_extra + 100)
        cam = mujoco.MjvCamera()
        cam.type, cam.fixedcamid = mujoco.mjtCamera.mjCAMERA_FIXED, cam_id
        mujoco.mjv_updateScene(model, data, mujoco.MjvOption(), None, cam, mujoco.mjtCatBit.mjCAT_ALL, scn)
        px = model.cam_fovy[cam_id] / height if camera == "top" else 0.0  # metres per pixel
        _draw_overlay(scn, scene.scenario, scene.index.poses(data), path_arrays, show_goals, camera == "top", px)
        rect = mujoco.MjrRect(0, 0, width, height)
        mujoco.mjr_render(rect, scn, ctx)
        image = np.empty((height, width, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(image, None, rect, ctx)
    finally:
        ctx.free()
        gl.free()
    return np.flipud(image).copy()


def _gl_context_class() -> type:
    """MuJoCo's chosen GL context class, or EGL when it chose GLFW and there is no display.

    MuJoCo fixes its backend at first import; a script that imported mujoco before ``sim``
    on a headless machine would otherwise get a GLFW context that cannot open.
    """
    chosen = getattr(mujoco, "GLContext", None)
    if chosen is None or (not os.environ.get("DISPLAY") and chosen.__module__.endswith("glfw")):
        from mujoco.egl import GLContext

        return GLContext
    return chosen


def render_snapshot(
    scenario: Scenario | Scene | str,
    out_png: str | Path,
    *,
    camera: str = "top",
    width: int = DEFAULT_SIZE[0],
    height: int = DEFAULT_SIZE[1],
    paths: Mapping[str, np.ndarray] | None = None,
    goals: bool | None = None,
    time: float | None = None,
) -> Path:
    """Render one view (see ``render_image``) and write it to ``out_png``; returns the path."""
    out = Path(out_png)
    if out.suffix.lower() != ".png":
        raise InputError(f"{out}: output must be a .png file")
    image = render_image(scenario, camera=camera, width=width, height=height, paths=paths, goals=goals, time=time)
    out.parent.mkdir(parents=True, exist_ok=True)
    save_png(image, out)
    return out


def save_png(image: np.ndarray, path: str | Path) -> None:
    """Write an (H, W, 3) uint8 image as PNG."""
    Image.fromarray(np.asarray(image, dtype=np.uint8), mode="RGB").save(path, format="PNG")


def load_png(path: str | Path) -> np.ndarray:
    """Read a PNG as an (H, W, 3) uint8 array."""
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


def top_view_pixels(scenario: Scenario, points: np.ndarray, width: int, height: int) -> np.ndarray:
    """(N, 2) pixel (column, row) of world points (N, 2) in the ``top`` camera's image."""
    w, h = scenario.world.width, scenario.world.height
    metres_per_px = top_camera_fovy(scenario, width / height) / height
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    col = width / 2 + (pts[:, 0] - w / 2) / metres_per_px
    row = height / 2 - (pts[:, 1] - h / 2) / metres_per_px
    return np.column_stack([col, row])


def _check_view(camera: str, width: int, height: int, time: float | None) -> None:
    if camera not in CAMERAS:
        raise InputError(f"camera: unknown camera {camera!r} (known: {', '.join(CAMERAS)})")
    for name, value in (("width", width), ("height", height)):
        if not 16 <= value <= MAX_SIDE:
            raise InputError(f"{name}: must be 16..{MAX_SIDE} pixels (got {value})")
    if time is not None and not 0 <= time <= 3600:
        raise InputError(f"time: must be 0..3600 s (got {time})")


def _check_paths(scenario: Scenario, paths: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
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


def _add_geom(scn: mujoco.MjvScene) -> mujoco.MjvGeom:
    if scn.ngeom >= scn.maxgeom:
        raise RuntimeError("render scene is out of geoms")  # sized above, so a bug if reached
    g = scn.geoms[scn.ngeom]
    scn.ngeom += 1
    return g


def _draw_overlay(
    scn: mujoco.MjvScene,
    scenario: Scenario,
    poses: np.ndarray,
    paths: dict[str, np.ndarray],
    goals: bool,
    top: bool,
    metres_per_px: float = 0.0,
) -> None:
    """Paths as capsule chains, goals as target discs and (top view) robot position marks, in robot colours."""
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
            radius = mark
            base = z + 0.02 if top else 0.02
            _disc(scn, r.goal, base, radius, rgba)
            _disc(scn, r.goal, base + 0.02, 0.45 * radius, np.array([1.0, 1.0, 1.0, 1.0], dtype=np.float32))
        if top:  # robots are a few pixels wide from above: mark where each one is
            xy = poses[i, :2]
            _disc(scn, xy, z + 0.01, mark, rgba * np.array([1, 1, 1, 0.45], dtype=np.float32))


def _disc(scn: mujoco.MjvScene, xy, z: float, radius: float, rgba: np.ndarray) -> None:
    """A flat, 2 cm thick disc of ``radius`` centred at (x, y, z)."""
    g = _add_geom(scn)
    pos = np.array([xy[0], xy[1], z])
    mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_CYLINDER, np.array([radius, 0.01, 0.0]), pos,
                        np.eye(3).ravel(), rgba)
