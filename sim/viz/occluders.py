"""Shelves and walls that hide a robot from a 3D camera are drawn see-through.

A follow camera behind a robot in a 1.5 m corridor between 2 m shelves looks at shelf tops;
a perspective view of a 100 m map hides robots behind stations. ``fade_occluders`` finds the
static obstacles whose box cuts the line from the camera's eye to a robot (a slab test,
numpy over all obstacles; circles by their bounding box) and lowers their scene geoms'
alpha, so the robot shows through while the obstacle stays visible as a tint.
"""

from __future__ import annotations

import mujoco
import numpy as np

from epso.scenario.model import Box, Scenario

FADED_ALPHA = 0.22
"""Opacity of an obstacle between the camera and a robot."""


def obstacle_boxes(scenario: Scenario) -> np.ndarray:
    """(N, 6) x0 y0 z0 x1 y1 z1 of the walls then the shelves (circles by their bounding box)."""
    rows = []
    for o in scenario.walls + scenario.obstacles:
        if isinstance(o, Box):
            rows.append((o.min[0], o.min[1], 0.0, o.max[0], o.max[1], o.height))
        else:
            (cx, cy), r = o.center, o.radius
            rows.append((cx - r, cy - r, 0.0, cx + r, cy + r, o.height))
    return np.array(rows, dtype=float).reshape(-1, 6)


def occluding(boxes: np.ndarray, eye: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """(N,) bool: box n cuts a segment from ``eye`` (3,) to one of ``targets`` (T, 3)."""
    hit = np.zeros(len(boxes), dtype=bool)
    if not len(boxes):
        return hit
    lo, hi = boxes[:, None, :3], boxes[:, None, 3:]
    d = np.broadcast_to(targets[None, :, :] - eye, (len(boxes), len(targets), 3))  # (N, T, 3)
    moving = d != 0.0
    safe = np.where(moving, d, 1.0)
    t0 = np.where(moving, (lo - eye) / safe, -np.inf)  # parallel to a slab: no bound from it...
    t1 = np.where(moving, (hi - eye) / safe, np.inf)
    near = np.minimum(t0, t1).max(axis=2)
    far = np.maximum(t0, t1).min(axis=2)
    within = (moving | ((eye >= lo) & (eye <= hi))).all(axis=2)  # ...if the eye lies inside it
    # stop short of the robot: an obstacle the robot's own centre touches does not hide it
    hits = within & (near <= far) & (far >= 0.0) & (near <= 0.97)
    hit |= hits.any(axis=1)
    return hit


def fade_occluders(scn: mujoco.MjvScene, geom_ids: np.ndarray, boxes: np.ndarray, targets: np.ndarray) -> int:
    """Make the scene geoms of obstacles between the camera and ``targets`` see-through; returns how many.

    ``geom_ids`` (N,) are the model geom ids of ``boxes``' rows (walls then shelves).
    """
    eye = 0.5 * (np.array(scn.camera[0].pos) + np.array(scn.camera[1].pos))
    hidden = set(geom_ids[occluding(boxes, eye, np.asarray(targets, dtype=float).reshape(-1, 3))].tolist())
    if not hidden:
        return 0
    kind = int(mujoco.mjtObj.mjOBJ_GEOM)
    for i in range(scn.ngeom):
        g = scn.geoms[i]
        if g.objtype == kind and g.objid in hidden:
            g.rgba[3] = min(g.rgba[3], FADED_ALPHA)
    return len(hidden)
