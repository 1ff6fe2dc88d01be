"""The observer stage of a tick: step metrics and rays for sim.trial.observer (events come from the monitor)."""

from __future__ import annotations

from typing import Any

import numpy as np

from sim.backends import Backend, Observation, StaticField
from sim.control.pursuit import Command


class ObserverFeed:
    """Tells a TrialObserver about each tick with arrays the loop already has."""

    def __init__(self, obs: Any, backend: Backend, field: StaticField) -> None:
        self.obs, self.backend, self.field = obs, backend, field

    def event(self, text: str, level: str = "INFO") -> None:
        """An event at the backend's current step and time."""
        self.obs.on_event(self.backend.steps, self.backend.sim_time, text, level)

    def tick(self, o: Observation, cmd: Command, wheels: np.ndarray) -> np.ndarray:
        """on_step and on_rays; returns the robots' static clearance (R,), which the backend's
        contact gate reuses instead of computing it again."""
        obs, b = self.obs, self.backend
        measured = b.measured_wheel_rates(wheels)
        clearance = self.field.signed_distance(o.pose[:, :2])
        q = o.qpos
        obs.on_step(b.steps, b.sim_time, q[:, :3], q[:, 3:7], {
            "speed": o.speed, "tracking_error": cmd.cross_track, "clearance": clearance,
            "wheel_speed_left": measured[:, 0], "wheel_speed_right": measured[:, 1],
        })
        origins, directions = b.ray_frames()
        obs.on_rays(b.steps, b.sim_time, origins, directions, o.rays)
        return clearance

    def realism(self, estimate: np.ndarray, real: Any) -> None:
        """A realism trial's extras for observers that want them (``on_realism``): the estimated
        poses (R, 3) beside the truth, and the actors' positions (A, 2) and headings (A,)."""
        fn = getattr(self.obs, "on_realism", None)
        if fn is None:
            return
        actors = real.actors
        pos = np.zeros((0, 2)) if actors is None else actors.positions
        yaw = np.zeros(0) if actors is None else actors.yaw.copy()
        fn(self.backend.steps, self.backend.sim_time, estimate, pos, yaw)
