"""sim: the physical side of epso-sim: MuJoCo scenes, controllers, trials, recordings."""

import os as _os

# MuJoCo chooses its GL backend when first imported; without a display, render headless with EGL.
if not _os.environ.get("DISPLAY"):
    _os.environ.setdefault("MUJOCO_GL", "egl")
