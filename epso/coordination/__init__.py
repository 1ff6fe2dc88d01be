"""Planned multi-robot coordination: after the planners give each robot its path, time the
robots in space-time so every pair keeps two radii plus a margin at every time.

Owns: timed trajectories (``trajectory``), path-velocity decomposition with waits
(``profile``), cooperative A* in space-time on the occupancy raster (``spacetime``) and
prioritized planning with priority-swap repair (``priority``). It may import numpy, scipy
and other ``epso`` modules (scenario, occupancy, geodesic, errors); never ``sim``, mujoco
or rerun.
"""

from epso.coordination.priority import PRIORITIES, Coordination, CoordinationParams, coordinate, priority_order
from epso.coordination.trajectory import Trajectory, min_separation

__all__ = ["PRIORITIES", "Coordination", "CoordinationParams", "Trajectory", "coordinate", "min_separation",
           "priority_order"]
