"""epso: multi-robot path planning without any physics dependency.

Owns scenarios (schema, loading, dumping), generated families, geometry, occupancy grids and
geodesic fields, the planner registry (MPSO, EPSO, epso-safe, OMPL baselines), path metrics,
space-time coordination, the robot palette and plan figures. May import numpy, scipy,
pydantic, pyyaml, matplotlib (figures) and ompl (baselines); never mujoco, rerun or ``sim``.
"""

__version__ = "0.1.0"
