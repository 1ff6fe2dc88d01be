"""The scene's two cameras and the top camera's pixel mapping: one home for where the camera looks.

``add_cameras`` puts ``top`` (orthographic, straight down, framing the whole world) and
``perspective`` into a scene spec; ``top_camera_fovy`` is the top view's extent and
``top_view_pixels`` maps world points to its pixels (used by sim.viz to draw labels and by tests).
"""

from __future__ import annotations

import mujoco
import numpy as np

from epso.scenario.model import Scenario

OFFSCREEN_SIZE = (1920, 1440)
"""Offscreen framebuffer (width, height) written into the model (and its MJCF); sim.viz.renderer
enlarges the compiled model's buffer for bigger snapshots."""


def top_camera_fovy(scenario: Scenario, aspect: float, margin: float = 1.02) -> float:
    """Vertical extent (m) of the orthographic top camera that shows the whole world at ``aspect`` (w/h)."""
    w, h = scenario.world.width, scenario.world.height
    return margin * max(h, w / aspect)


MAX_COMPILED_FOVY = 179.0
"""MuJoCo's compiler refuses a camera fovy of 180 or more even for an orthographic camera, where it is
metres of view, not degrees; the model's ``cam_fovy`` takes any extent at run time."""


def add_cameras(spec: mujoco.MjSpec, scenario: Scenario) -> None:
    """``top``: orthographic, straight down, image up = world +y. ``perspective``: from above the south wall.

    Worlds over ~176 m: the top camera compiles at MAX_COMPILED_FOVY and ``build_scene`` sets
    the full extent on the compiled model (sim.viz.renderer sets it again for each image's aspect).
    """
    w, h = scenario.world.width, scenario.world.height
    size = max(w, h)
    spec.worldbody.add_camera(
        name="top",
        pos=[0.5 * w, 0.5 * h, 2.0 * size],
        quat=[1.0, 0.0, 0.0, 0.0],
        proj=mujoco.mjtProjection.mjPROJ_ORTHOGRAPHIC,
        fovy=min(top_camera_fovy(scenario, OFFSCREEN_SIZE[0] / OFFSCREEN_SIZE[1]), MAX_COMPILED_FOVY),
    )
    target = np.array([0.5 * w, 0.47 * h, 0.0])
    eye = np.array([0.5 * w - 0.06 * size, -0.46 * size, 0.78 * size])
    spec.worldbody.add_camera(name="perspective", pos=eye.tolist(), quat=look_at(eye, target), fovy=45.0)


def look_at(eye: np.ndarray, target: np.ndarray) -> list[float]:
    """Camera quaternion looking from ``eye`` at ``target`` with world z up (camera looks along -z)."""
    back = eye - target
    back /= np.linalg.norm(back)
    right = np.cross([0.0, 0.0, 1.0], back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    mat = np.column_stack([right, up, back]).ravel()
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, mat)
    return quat.tolist()


def top_view_pixels(scenario: Scenario, points: np.ndarray, width: int, height: int) -> np.ndarray:
    """(N, 2) pixel (column, row) of world points (N, 2) in the ``top`` camera's image."""
    w, h = scenario.world.width, scenario.world.height
    metres_per_px = top_camera_fovy(scenario, width / height) / height
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    col = width / 2 + (pts[:, 0] - w / 2) / metres_per_px
    row = height / 2 - (pts[:, 1] - h / 2) / metres_per_px
    return np.column_stack([col, row])
