"""sim: the physical side of epso-sim and its experiments.

Owns the robot model, MuJoCo scenes, physics backends, tracking and avoidance, the trial loop,
recordings, rendering and video, sweeps and the results store, reports, the bench and the CLI.
May import ``epso`` and mujoco, rerun, matplotlib, ray (sweep executor only); ``epso`` never
imports back.
"""

import os as _os

# MuJoCo chooses its GL backend when first imported; without a display, render headless with EGL.
if not _os.environ.get("DISPLAY"):
    _os.environ.setdefault("MUJOCO_GL", "egl")

# Before any kernel module imports numba: its cache keyed by the kernel sources (sim.jit.cache).
from sim.jit import cache as _kernel_cache  # noqa: E402

_kernel_cache.configure()

# Cached kernels load without numba's whole lowering library (and the scipy it imports): sim.jit.light.
from sim.jit import light as _light_load  # noqa: E402

_light_load.install()
