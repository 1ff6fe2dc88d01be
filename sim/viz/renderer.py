"""Offscreen renders of a scenario's MuJoCo scene: PNG snapshots and the frames of a video.

``SceneRenderer`` holds one GL context, MuJoCo render context and scene for a ``Scene``, so
a video renders frame after frame without setting up GL again; ``render_image`` renders one
(H, W, 3) uint8 image and ``render_snapshot`` writes it as PNG (Pillow). Cameras: ``top``
(orthographic, straight down, the whole world in frame, world +y up in the image;
``sim.scene.cameras.top_view_pixels`` maps world points to its pixels), ``perspective`` and ``follow:<robot>``
(tracks one robot from behind, along its heading). Paths, goals and robot marks are scene
geoms (``sim.viz.marks``); in 3D views shelves between the camera and a robot turn
see-through (``sim.viz.occluders``); top views also get robot labels and a scale bar drawn on
(``sim.viz.annotate``).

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
from epso.registry import unknown_name
from epso.scenario.model import Scenario, load_scenario
from sim.scene.build import Scene, build_scene
from sim.scene.cameras import top_camera_fovy
from sim.viz.annotate import annotate_top_view
from sim.viz.marks import check_paths, draw_marks, extra_geoms
from sim.viz.occluders import fade_occluders, obstacle_boxes

CAMERAS = ("top", "perspective", "follow:<robot>")
DEFAULT_WIDTH = 1280
MAX_SIDE = 4096
FOLLOW_DISTANCE_M = 6.0
FOLLOW_ELEVATION_DEG = -40.0
"""The follow camera sits this far behind the robot (along its heading), looking down this much."""


ROBOT_SIGHT_HEIGHT_M = 0.5
"""Twice the height (m) of the point of a robot a 3D camera must see (the chassis top is ~0.25 m)."""


def fitted_height(scenario: Scenario, camera: str, width: int) -> int:
    """The default image height: the world's own aspect for the top view (no empty side
    margins), 3:4 of the width otherwise; even, for video encoders."""
    if camera == "top":
        h = width * scenario.world.height / scenario.world.width
    else:
        h = 0.75 * width
    return int(min(MAX_SIDE, max(16, 2 * round(h / 2))))


def parse_camera(camera: str, scenario: Scenario) -> tuple[str, int]:
    """(kind, robot index) of a camera name: ``top``, ``perspective`` or ``follow:<robot>``."""
    if camera in ("top", "perspective"):
        return camera, -1
    if camera.startswith("follow:"):
        names = [r.name for r in scenario.robots]
        name = camera[len("follow:") :]
        if name not in names:
            raise unknown_name("camera: follow", name, names)
        return "follow", names.index(name)
    raise unknown_name("camera", camera, CAMERAS)


class SceneRenderer:
    """Renders a ``Scene`` offscreen again and again (a context manager; ``close`` frees GL).

    ``paths`` maps robot name -> (N, 2) world path drawn in its colour; ``goals`` draws goal
    targets (default: when paths are given); ``annotate`` draws robot labels and a scale bar
    on top views (default True).
    """

    def __init__(
        self,
        scene: Scene,
        width: int,
        height: int,
        *,
        camera: str = "top",
        paths: Mapping[str, np.ndarray] | None = None,
        goals: bool | None = None,
        annotate: bool = True,
    ) -> None:
        _check_size(width, height)
        self.scene, self.width, self.height = scene, width, height
        self.kind, self.follow = parse_camera(camera, scene.scenario)
        self.paths = check_paths(scene.scenario, paths or {})
        self.goals = bool(self.paths) if goals is None else goals
        self.annotate = annotate and self.kind == "top"
        model = scene.model
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        self.cam = _camera(scene, self.kind, self.follow, width / height)
        self._gl = _gl_context_class()(width, height)
        self._gl.make_current()
        self._ctx = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._ctx)
        self._scn = mujoco.MjvScene(model, maxgeom=model.ngeom + extra_geoms(scene.scenario, self.paths) + 100)
        self._opt = mujoco.MjvOption()
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._pixels = np.empty((height, width, 3), dtype=np.uint8)
        self._boxes = obstacle_boxes(scene.scenario) if self.kind != "top" else np.zeros((0, 6))
        self._box_geoms = np.concatenate([scene.index.wall_geoms, scene.index.shelf_geoms]).astype(int)
        self._closed = False

    def render(self, data: mujoco.MjData) -> np.ndarray:
        """One image of ``data``'s current state (forward-computed), as a fresh (H, W, 3) array."""
        scene, scn = self.scene, self._scn
        self._gl.make_current()
        poses = scene.index.poses(data)
        if self.kind == "follow":  # from behind: the camera looks along the robot's heading
            self.cam.azimuth = float(np.degrees(poses[self.follow, 2]))
        mujoco.mjv_updateScene(scene.model, data, self._opt, None, self.cam, mujoco.mjtCatBit.mjCAT_ALL, scn)
        px = top_camera_fovy(scene.scenario, self.width / self.height) / self.height if self.kind == "top" else 0.0
        if self.kind != "top":  # shelves and walls between the camera and a robot turn see-through
            shown = poses[[self.follow]] if self.kind == "follow" else poses
            targets = np.column_stack([shown[:, :2], np.full(len(shown), 0.5 * ROBOT_SIGHT_HEIGHT_M)])
            fade_occluders(scn, self._box_geoms, self._boxes, targets)
        draw_marks(scn, scene.scenario, poses, self.paths, self.goals, self.kind, px)
        mujoco.mjr_render(self._rect, scn, self._ctx)
        mujoco.mjr_readPixels(self._pixels, None, self._rect, self._ctx)
        image = np.flipud(self._pixels).copy()
        if self.annotate:
            image = annotate_top_view(image, scene.scenario, poses[:, :2])
        return image

    def close(self) -> None:
        """Free the MuJoCo render context and the GL context (idempotent)."""
        if not self._closed:
            self._closed = True
            self._ctx.free()
            self._gl.free()

    def __enter__(self) -> SceneRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def pose_data(scene: Scene, data: mujoco.MjData, positions: np.ndarray, quaternions: np.ndarray) -> None:
    """Put the robots of a render-only scene copy at ``positions`` (R, 3) and ``quaternions`` (R, 4, w x y z)
    and compute what drawing needs (kinematics; the follow camera's subtree centres): no physics step."""
    for i, adr in enumerate(scene.index.qpos_adr):
        data.qpos[adr : adr + 3] = positions[i]
        data.qpos[adr + 3 : adr + 7] = quaternions[i]
    mujoco.mj_kinematics(scene.model, data)
    mujoco.mj_comPos(scene.model, data)


def _camera(scene: Scene, kind: str, follow: int, aspect: float) -> mujoco.MjvCamera:
    """The MjvCamera of a camera kind; the top camera's extent is fitted to ``aspect``."""
    cam = mujoco.MjvCamera()
    if kind == "follow":
        cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        cam.trackbodyid = int(scene.index.body[follow])
        cam.distance, cam.elevation, cam.azimuth = FOLLOW_DISTANCE_M, FOLLOW_ELEVATION_DEG, 90.0
        return cam
    cam_id = mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_CAMERA, kind)
    if kind == "top":
        scene.model.cam_fovy[cam_id] = top_camera_fovy(scene.scenario, aspect)
    cam.type, cam.fixedcamid = mujoco.mjtCamera.mjCAMERA_FIXED, cam_id
    return cam


def render_image(
    scenario: Scenario | Scene | str,
    *,
    camera: str = "top",
    width: int = DEFAULT_WIDTH,
    height: int | None = None,
    paths: Mapping[str, np.ndarray] | None = None,
    goals: bool | None = None,
    time: float | None = None,
    data: mujoco.MjData | None = None,
    annotate: bool = True,
) -> np.ndarray:
    """Render one view of the scenario's scene to an (height, width, 3) uint8 image.

    ``height`` defaults to ``fitted_height``. ``time`` > 0 first simulates that many seconds
    with every wheel held still (no controller: the robots stand where they start), otherwise
    the robots are shown at their start poses. Pass a ``Scene`` and its ``data`` to render a
    running simulation's current state instead (``time`` must be unset).
    """
    scene = scenario if isinstance(scenario, Scene) else build_scene(load_scenario(scenario), with_rays=False)
    height = fitted_height(scene.scenario, camera, width) if height is None else height
    if time is not None and not 0 <= time <= 3600:
        raise InputError(f"time: must be 0..3600 s (got {time})")
    if data is not None:
        if not isinstance(scenario, Scene) or time:
            raise InputError("data: pass it with the Scene it belongs to, and without time")
    with SceneRenderer(scene, width, height, camera=camera, paths=paths, goals=goals, annotate=annotate) as r:
        if data is None:
            data = scene.make_data()
            for _ in range(round((time or 0.0) / scene.model.opt.timestep)):
                mujoco.mj_step(scene.model, data)
        return r.render(data)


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
    width: int = DEFAULT_WIDTH,
    height: int | None = None,
    paths: Mapping[str, np.ndarray] | None = None,
    goals: bool | None = None,
    time: float | None = None,
    annotate: bool = True,
) -> Path:
    """Render one view (see ``render_image``) and write it to ``out_png``; returns the path."""
    out = Path(out_png)
    if out.suffix.lower() != ".png":
        raise InputError(f"{out}: output must be a .png file")
    image = render_image(scenario, camera=camera, width=width, height=height, paths=paths, goals=goals,
                         time=time, annotate=annotate)  # fmt: skip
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


def _check_size(width: int, height: int) -> None:
    for name, value in (("width", width), ("height", height)):
        if not 16 <= value <= MAX_SIDE:
            raise InputError(f"{name}: must be 16..{MAX_SIDE} pixels (got {value})")
