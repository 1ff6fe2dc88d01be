"""The physics-backend protocol: the five calls the trial loop makes on whatever moves the robots.

Every array is whole-fleet, robot axis first (R robots, K rays); the loop never calls a
backend per robot or per physics substep and never sees MjData. A batched backend (several
worlds per call, as MuJoCo Warp steps them) implements the same calls with a leading world
axis (W, R, ...) on every array, so the loop's stages need no other change than to accept it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple, Protocol

import numpy as np

STATIC, ROBOT = 0, 1
"""Columns of the (R, 2) touch flags: shelf or wall, another robot."""

TouchFn = Callable[[np.ndarray, float], np.ndarray]
"""Called with touch flags (R, 2) at sim time t, in time order; returns the touches that began (the
monitor's debouncer). A backend may skip calls whose flags are all false: they begin nothing and
change nothing (a flag going on is what counts)."""


class Observation(NamedTuple):
    """What one tick observes (a NamedTuple: built every tick, so it must be cheap)."""

    pose: np.ndarray
    """(R, 3) planar x, y, yaw."""
    speed: np.ndarray
    """(R,) forward speed along the heading."""
    qpos: np.ndarray
    """(R, 7) free-joint position and (w, x, y, z) quaternion, what observers draw."""
    rays: np.ndarray
    """(R, K) rangefinder readings from the chassis rim, -1 = nothing within range."""


class Backend(Protocol):
    """A physics engine behind the trial loop (registered by name in sim.backends.registry).

    Constructed as ``cls(scene, field, substeps)``: a compiled sim.scene.build.Scene, the
    StaticField of shelves and walls, and the physics steps per control tick.
    """

    name: str
    n_robots: int
    dt: float
    """Control tick (s)."""
    steps: int
    """Steps taken so far (the result's sim_steps)."""
    sim_time: float
    model: Any
    """The MuJoCo model the backend draws from (for observers: sim.trial.observer.on_attach)."""
    data: Any
    """The MuJoCo data that holds the robots' current poses."""

    def observe(self) -> Observation:
        """Poses, speeds, free-joint rows and ray readings now."""

    def warning(self) -> str | None:
        """Why the physics can no longer be trusted (a MuJoCo warning), or None."""

    def check_commands(self, wheels: np.ndarray) -> str | None:
        """Why the wheel commands (R, 2) cannot be driven (NaN on the twin), or None."""

    def advance(self, wheels: np.ndarray, touch: TouchFn, clearance: np.ndarray | None = None) -> np.ndarray | None:
        """Drive the wheel commands (R, 2) rad/s for one tick; feed contacts to ``touch``.

        Returns the touches that began in the tick, or None when none were possible.
        ``clearance`` (R,) is this tick's static clearance of the robot centres if the loop has it.
        """

    def measured_wheel_rates(self, commanded: np.ndarray) -> np.ndarray:
        """(R, 2) wheel rates the robots actually turn (for observers)."""

    def ray_frames(self) -> tuple[np.ndarray, np.ndarray]:
        """Ray origins and unit directions (R, K, 3) of the last observation."""

    def energy(self) -> np.ndarray:
        """(R,) energy spent so far (J); call at the end."""
