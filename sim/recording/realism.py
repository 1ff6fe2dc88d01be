"""What a realism trial adds to a recording: each robot's estimated pose as a ghost beside the truth,
and the actors (people, forklifts) as bodies in their own colours (sim.actors.scene.actor_rgb).

Logged every ``keep_every``-th tick as it comes (a few points per tick): ``/world/<robot>/estimate``
(a translucent disc and heading line in the robot's colour) and ``/world/actors`` (boxes for
vehicles, cylinders drawn as discs for people).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import rerun as rr

from epso.palette import rgba01
from sim.recording.names import entity_name
from sim.recording.style import robot_color

GHOST_ALPHA = 0.35


def log_estimate(rec: rr.RecordingStream, robots: list[str], radius: float, estimate: np.ndarray) -> None:
    """The estimated poses (R, 3) as ghost discs with a heading line, one entity per robot."""
    for i, name in enumerate(robots[: len(estimate)]):
        x, y, yaw = (float(v) for v in estimate[i])
        rgba = [*(int(c) for c in robot_color(i)), int(GHOST_ALPHA * 255)]
        z = 0.05
        rec.log(f"/world/{name}/estimate", rr.Points3D([[x, y, z]], radii=[radius], colors=[rgba]))
        tip = [x + radius * np.cos(yaw), y + radius * np.sin(yaw), z]
        rec.log(f"/world/{name}/estimate/heading", rr.LineStrips3D([[[x, y, z], tip]], colors=[rgba]))


def log_actors(rec: rr.RecordingStream, actors: Any, positions: np.ndarray, yaw: np.ndarray) -> None:
    """Actors (A, 2) at their headings: boxes for vehicles, discs for people, in their own colours."""
    from sim.actors.scene import actor_rgb

    for j, a in enumerate(actors[: len(positions)]):
        b = a.body
        rgba = [int(255 * c) for c in rgba01(actor_rgb(a))]
        x, y = (float(v) for v in positions[j])
        path = f"/world/actors/{entity_name(a.name)}"
        if b.is_box:
            half = 0.5 * float(yaw[j])
            rec.log(path, rr.Boxes3D(centers=[[x, y, 0.5 * b.height]], half_sizes=[[0.5 * b.length, 0.5 * b.width,
                                                                                     0.5 * b.height]],
                                     quaternions=[rr.Quaternion(xyzw=[0.0, 0.0, np.sin(half), np.cos(half)])],
                                     colors=[rgba], fill_mode="solid"))
        else:
            rec.log(path, rr.Points3D([[x, y, 0.5 * b.height]], radii=[b.radius], colors=[rgba]))
